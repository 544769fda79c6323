// The reproducers of hostile and careless input found by fuzzing (tests/data/bad-input, from the
// fuzz campaign on commit e44c220): each must end with its documented exit code, a one-line
// message naming the file (or the option) and the JSON path, and no output folder or staging
// folder left behind — never a signal, never exit 1 ("internal").
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cctype>
#include <cstring>
#include <iterator>
#include <string>

#include "cli/cli_util.h"
#include "generator/core/errors.h"

namespace fs = std::filesystem;

namespace {

using masonry::test::nonfinite_token;
using masonry::test::Result;
Result run(const std::string& args) { return masonry::test::run_cli(args); }

std::string data(const std::string& name) { return std::string(MASONRY_TEST_DATA_DIR) + "/bad-input/" + name; }

struct Repro {
  std::string name;     // test name
  std::string args;     // after `masonry`, {D} = the bad-input folder
  int code;             // expected exit code
  std::string mention;  // part of the message
};
void PrintTo(const Repro& c, std::ostream* os) { *os << c.name; }

class Repro_ : public ::testing::TestWithParam<Repro> {};

TEST_P(Repro_, CleanErrorNoOutput) {
  const Repro c = GetParam();
  const fs::path out = fs::temp_directory_path() / ("masonry-repro-" + std::to_string(::getpid())) / c.name;
  fs::remove_all(out.parent_path());
  fs::create_directories(out.parent_path());
  std::string args = c.args;
  for (size_t at; (at = args.find("{D}")) != std::string::npos;) args.replace(at, 3, data(""));
  const Result r = run(args + " --out " + out.string() + " -q");
  EXPECT_EQ(r.code, c.code) << r.output;
  EXPECT_NE(r.output.find(c.mention), std::string::npos) << r.output;
  if (c.code != 0) {
    EXPECT_FALSE(fs::exists(out)) << "no partial output";
  }
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  fs::remove_all(out.parent_path());
}

INSTANTIATE_TEST_SUITE_P(
    Fuzz, Repro_,
    ::testing::Values(
        Repro{"grid_1x1_no_unknowns", "fit {D}grid_1x1.json", masonry::kExitInvalidInput, "every vertex of the form diagram is supported"},
        Repro{"formfile_all_supported", "fit {D}formfile_all_supported.json", masonry::kExitInvalidInput, "every vertex"},
        Repro{"formfile_bad_index", "fit {D}formfile_bad_index.json", masonry::kExitInvalidInput, "refers to vertex"},
        Repro{"formfile_empty", "fit {D}formfile_empty.json", masonry::kExitInvalidInput, "no vertices or no faces"},
        Repro{"nan_between_vertices", "fit {D}nan_between_vertices.json", masonry::kExitInvalidInput, "/target: height is not finite"},
        Repro{"huge_target", "fit {D}huge_target.json", masonry::kExitInvalidInput, "/target: height"},
        Repro{"heightmap_1x1", "fit {D}heightmap_1x1.json", masonry::kExitInvalidInput, "at least 2 x 2 pixels"},
        Repro{"ply_truncated", "fit {D}ply_truncated.json", masonry::kExitInvalidInput, "/target/mesh"},
        // found by tests/fuzz/fuzz_mesh: assimp 5.2's binary PLY reader reads out of bounds (SIGSEGV)
        Repro{"ply_binary_crash", "fit {D}ply_binary_crash.json", masonry::kExitInvalidInput, "the importer (assimp) crashed"},
        // found by tests/fuzz/fuzz_mesh: a corrupted PLY header makes assimp 5.2 loop forever (stopped after 10 s)
        Repro{"ply_importer_loop", "fit {D}ply_importer_loop.json", masonry::kExitInvalidInput, "did not finish within 10 s"},
        Repro{"number_overflow", "fit {D}number_overflow.json", masonry::kExitInvalidInput, "number overflow"},
        Repro{"set_number_overflow", "fit {D}paraboloid_small.json --set form_diagram.grid.nx=1e400", masonry::kExitInvalidInput,
              "--set form_diagram.grid.nx"},
        Repro{"set_invalid_utf8", "fit {D}paraboloid_small.json --set name=$(printf '\\377')", masonry::kExitInvalidInput, "UTF-8"},
        Repro{"min_force_huge", "fit {D}min_force_huge.json", masonry::kExitInvalidInput, "/fit/min_force_density_rel: must be below 1"},
        Repro{"density_overflow", "fit {D}density_overflow.json", masonry::kExitInvalidInput, "/material"},
        Repro{"heightmap_height_huge", "fit {D}heightmap_height_huge.json", masonry::kExitInvalidInput, "/target/height"},
        Repro{"heightmap_tiny_size", "fit {D}heightmap_tiny_size.json", masonry::kExitInvalidInput, "/target/size/0"},
        Repro{"png_bomb", "fit {D}png_bomb.json", masonry::kExitInvalidInput, "20000 x 20000 pixels"},
        Repro{"tiny_target_is_planar", "fit {D}tiny_target.json", masonry::kExitInvalidInput, "/target: the surface is planar"},
        Repro{"mesh_single_triangle_is_planar", "fit {D}mesh_single_triangle.json", masonry::kExitInvalidInput,
              "/target/mesh: mesh"},
        Repro{"closed_ring_is_a_polygon", "fit {D}closed_ring.json", masonry::kExitOk, ""},
        Repro{"count_negative", "blocks {D}paraboloid_small.json --count -5", masonry::kExitUsage, "--count"},
        Repro{"print_scale_huge", "blocks {D}paraboloid_small.json --print-scale 1e308", masonry::kExitUsage, "--print-scale"},
        Repro{"load_point_negative", "verify " MASONRY_SCENES_DIR "/arch.json --load point:-5", masonry::kExitInvalidInput,
              "point:BLOCK"},
        Repro{"load_point_float", "verify " MASONRY_SCENES_DIR "/arch.json --load point:1e9", masonry::kExitInvalidInput,
              "point:BLOCK"},
        Repro{"load_pointless", "verify " MASONRY_SCENES_DIR "/arch.json --load pointless", masonry::kExitInvalidInput,
              "point:BLOCK"}),
    [](const auto& param_info) { return param_info.param.name; });

// Hard but valid inputs: the run ends with a result (exit 0, a status in report.json), and no
// file of the output holds a non-finite number (the SVG writers once wrote stroke-width="-nan"
// when every force of a network was equal to rounding; friction 0 in the LP was exit 1).
struct Hard {
  std::string name, args, status;
};

void PrintTo(const Hard& c, std::ostream* os) { *os << c.name; }
class Hard_ : public ::testing::TestWithParam<Hard> {};

TEST_P(Hard_, ResultWithFiniteOutputs) {
  const Hard c = GetParam();
  const fs::path out = fs::temp_directory_path() / ("masonry-hard-" + std::to_string(::getpid())) / c.name;
  fs::remove_all(out);
  std::string args = c.args;
  for (size_t at; (at = args.find("{D}")) != std::string::npos;) args.replace(at, 3, data(""));
  const Result r = run(args + " --out " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string report = masonry::test::read_file((out / "report.json").string());
  EXPECT_NE(report.find("\"status\": \"" + c.status + "\""), std::string::npos) << report.substr(0, 400);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file() || e.path().extension() == ".png" || e.path().extension() == ".glb") continue;
    const std::string text = masonry::test::read_file(e.path().string());
    const std::string bad = nonfinite_token(text);
    EXPECT_TRUE(bad.empty()) << e.path() << ": " << bad;
    ++files;
  }
  EXPECT_GT(files, 1);
  fs::remove_all(out.parent_path());
}

INSTANTIATE_TEST_SUITE_P(
    Fuzz, Hard_,
    ::testing::Values(Hard{"min_force_near_one", "fit {D}min_force_near_one.json", "converged"},
                      Hard{"interior_wall_only", "fit {D}interior_wall_only.json", "not_reachable_in_compression"},
                      Hard{"friction0_lp", "verify {D}friction0.json", "infeasible"},
                      // the same paraboloid at 1e-6, 1e4 and 1e6 times the size (SIGSEGV, then diverged before)
                      Hard{"paraboloid_scaled_1e_6", "fit {D}paraboloid_scaled_1e-6.json", "converged"},
                      Hard{"paraboloid_scaled_1e4", "fit {D}paraboloid_scaled_1e4.json", "converged"},
                      Hard{"paraboloid_scaled_1e6", "fit {D}paraboloid_scaled_1e6.json", "converged"},
                      // 20 blocks: the contact model's motion held NaN and std::stable_sort crashed (SIGSEGV)
                      Hard{"contact_nan_motion", "run {D}paraboloid_small.json --set blocks.count=20 --set simulation.settle=1 "
                                                 "--set simulation.max_load_factor=0.2", "converged"}),
    [](const auto& param_info) { return param_info.param.name; });

// Deep JSON (generated: 100,000 levels) used to exhaust the stack in the parser's recursive
// copy and dump; refused at kMaxJsonDepth with the file named.
TEST(Repro_, DeepJsonIsRefusedBeforeItExhaustsTheStack) {
  const fs::path dir = fs::temp_directory_path() / ("masonry-deep-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string deep(100000, '[');
  std::ofstream(dir / "deep_target.json") << R"({"target": {"function": "1"}, "x": )" << deep << std::string(100000, ']') << "}";
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\": ";
  std::ofstream(dir / "deep_assembly.json") << R"({"assembly": {"arch": {}}, "simulation": )" << objects << "1"
                                           << std::string(100000, '}') << "}";
  for (const char* cmd : {"fit", "verify"}) {
    const std::string file = (dir / (std::string(cmd) == "fit" ? "deep_target.json" : "deep_assembly.json")).string();
    const Result r = run(std::string(cmd) + " " + file + " --out " + (dir / "out").string() + " -q --set fit.beta=0.02");
    EXPECT_EQ(r.code, masonry::kExitInvalidInput) << cmd << ": " << r.output.substr(0, 300);
    EXPECT_NE(r.output.find("nested deeper"), std::string::npos) << r.output.substr(0, 300);
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  fs::remove_all(dir);
}

}  // namespace
