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

#include "generator/core/errors.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& args) {
  Result r;
  const std::string cmd = std::string(MASONRY_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), int(buf.size()), p)) r.output += buf.data();
  const int status = p ? pclose(p) : -1;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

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
        Repro{"number_overflow", "fit {D}number_overflow.json", masonry::kExitInvalidInput, "number overflow"},
        Repro{"set_number_overflow", "fit {D}paraboloid_small.json --set form_diagram.grid.nx=1e400", masonry::kExitInvalidInput,
              "--set form_diagram.grid.nx"},
        Repro{"set_invalid_utf8", "fit {D}paraboloid_small.json --set name=$(printf '\\377')", masonry::kExitInvalidInput, "UTF-8"},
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

// The first word "nan", "inf" or "infinity" (any case, any sign) standing alone in `text`, with
// its surroundings; empty when there is none ("infeasible" is a word of its own).
std::string nonfinite_token(const std::string& text) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string low(text);
  for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (size_t i = 0; i < low.size(); ++i) {
    if (i > 0 && word(low[i - 1])) continue;
    for (const char* tok : {"infinity", "inf", "nan"}) {
      const size_t n = std::strlen(tok);
      if (low.compare(i, n, tok) == 0 && (i + n == low.size() || !word(low[i + n])))
        return text.substr(i >= 20 ? i - 20 : 0, n + 40);
    }
  }
  return {};
}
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
  std::ifstream rep(out / "report.json");
  const std::string report((std::istreambuf_iterator<char>(rep)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("\"status\": \"" + c.status + "\""), std::string::npos) << report.substr(0, 400);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file() || e.path().extension() == ".png" || e.path().extension() == ".glb") continue;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string bad = nonfinite_token(text);
    EXPECT_TRUE(bad.empty()) << e.path() << ": " << bad;
    ++files;
  }
  EXPECT_GT(files, 1);
  fs::remove_all(out.parent_path());
}

INSTANTIATE_TEST_SUITE_P(
    Fuzz, Hard_,
    ::testing::Values(Hard{"min_force_huge", "fit {D}min_force_huge.json", "not_reachable_in_compression"},
                      Hard{"interior_wall_only", "fit {D}interior_wall_only.json", "not_reachable_in_compression"},
                      Hard{"friction0_lp", "verify {D}friction0.json", "infeasible"}),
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
