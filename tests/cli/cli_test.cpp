// The `masonry` executable: bad input gives a one-line error naming the file, a documented
// exit code and no output; same input gives byte-identical outputs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <stb/stb_image_write.h>

#include "generator/core/errors.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {

struct RunResult {
  int code = -1;
  std::string output;
};

RunResult run(const std::string& args) {
  const std::string cmd = std::string(MASONRY_BINARY) + " " + args + " 2>&1";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("masonry-cli-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

void write(const fs::path& p, const std::string& s) {
  std::ofstream(p) << s;
}

struct BadCase {
  std::string name;
  std::string scene_text;   // written to a temp file (empty: use `scene_file`)
  std::string scene_file;   // existing file under tests/data/scenes
  std::string extra;        // extra CLI arguments
  int code;
  std::string must_mention; // part of the message
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ErrorCodeMessageNoOutput) {
  const BadCase c = GetParam();
  const fs::path out = fresh_dir("bad-" + c.name);
  std::string scene = c.scene_file.empty() ? (out.parent_path() / (c.name + ".json")).string()
                                           : masonry::test::data_path("scenes/" + c.scene_file);
  if (!c.scene_text.empty()) write(scene, c.scene_text);
  const RunResult r = run("fit " + scene + " --out " + out.string() + " " + c.extra);
  EXPECT_EQ(r.code, c.code) << r.output;
  EXPECT_NE(r.output.find("error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(fs::path(scene).filename().string()), std::string::npos) << "names the file: " << r.output;
  EXPECT_NE(r.output.find(c.must_mention), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "no partial output";
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

const std::string kOk = R"j({"target": {"function": "1 - 0.2*(x^2+y^2)"},
  "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]}, "form_diagram": {"grid": {"nx": 6, "ny": 6}}})j";

std::string with(const std::string& key_value) {  // kOk plus one top-level key
  return kOk.substr(0, kOk.size() - 1) + ", " + key_value + "}";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadCase{"missing_file", "", "does_not_exist.json", "", masonry::kExitIo, "cannot open"},
        BadCase{"malformed", "{ \"target\": ", "", "", masonry::kExitInvalidInput, "malformed JSON"},
        BadCase{"wrong_type", with(R"j("material": {"density": "heavy"})j"), "", "", masonry::kExitInvalidInput,
                "/material/density: expected a number"},
        BadCase{"nan_heights",
                R"j({"target": {"function": "sqrt(x)"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]}})j", "", "",
                masonry::kExitInvalidInput, "not finite"},
        BadCase{"inf_heights",
                R"j({"target": {"function": "1/x"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]}, "form_diagram": {"grid": {"nx": 4, "ny": 4}}})j",
                "", "", masonry::kExitInvalidInput, "not finite"},
        BadCase{"not_height_field", "", "folded_mesh.json", "", masonry::kExitInvalidInput, "not a height field"},
        BadCase{"support_outside", with(R"j("supports": [{"point": [5, 5]}])j"), "", "", masonry::kExitInvalidInput,
                "outside the domain"},
        BadCase{"zero_supports", with(R"j("supports": [])j"), "", "", masonry::kExitInvalidInput, "no supports"},
        BadCase{"crossing_edges", "", "crossing.json", "", masonry::kExitInvalidInput, "cross or overlap"},
        BadCase{"island", "", "island.json", "", masonry::kExitInvalidInput, "touches no support"},
        BadCase{"bad_expression", R"j({"target": {"function": "1 + z"}, "domain": {"outer": [[0,0],[1,0],[1,1]]}})j", "",
                "", masonry::kExitInvalidInput, "/target/function"},
        BadCase{"self_intersecting_domain",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[0,0],[1,1],[1,0],[0,1]]}})j", "", "",
                masonry::kExitInvalidInput, "self-intersects"},
        BadCase{"bad_override", kOk, "", "--set fit.beta=7", masonry::kExitInvalidInput, "/fit/beta"},
        BadCase{"generate_thin_domain",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[0,0],[10,0],[10,0.01],[0,0.01]]},
                    "form_diagram": {"generate": {}}})j", "", "", masonry::kExitInvalidInput, "too thin"},
        BadCase{"generate_zero_length_support",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]},
                    "supports": [{"boundary": "outer"}, {"polyline": [[0,0],[0,0]]}],
                    "form_diagram": {"generate": {"vertices": 100, "domain_vertices": 2000}}})j", "", "",
                masonry::kExitInvalidInput, "zero length"},
        BadCase{"generate_hole_outside",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]],
                    "holes": [[[2,2],[3,2],[3,3]]]}, "form_diagram": {"generate": {}}})j", "", "",
                masonry::kExitInvalidInput, "not strictly inside"},
        BadCase{"generate_touching_holes",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]],
                    "holes": [[[-0.5,-0.5],[0,-0.5],[0,0]], [[0,0],[0.5,0],[0.5,0.5]]]}, "form_diagram": {"generate": {}}})j",
                "", "", masonry::kExitInvalidInput, "touches"},
        BadCase{"generate_bad_heuristic",
                R"j({"target": {"function": "1"}, "domain": {"outer": [[-1,-1],[1,-1],[1,1],[-1,1]]},
                    "form_diagram": {"generate": {"heuristics": {"creases": 1}}}})j", "", "",
                masonry::kExitInvalidInput, "/form_diagram/generate/heuristics/creases"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(Cli, UsageErrorsAndVersion) {
  EXPECT_EQ(run("").code, masonry::kExitUsage);
  EXPECT_EQ(run("fit").code, masonry::kExitUsage);
  const RunResult v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("masonry "), std::string::npos);
  EXPECT_EQ(run("fit --help").code, 0);
}

TEST(Cli, UnknownKeyWarnsButRuns) {
  const fs::path out = fresh_dir("unknown-key");
  const fs::path scene = out.parent_path() / "unknown.json";
  write(scene, with(R"j("colour": "red")j"));
  const RunResult r = run("fit " + scene.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: /colour: unknown key"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "report.json"));
}

TEST(Cli, OverrideChangesScene) {
  const fs::path out = fresh_dir("override");
  const RunResult r = run("fit " + masonry::test::data_path("scenes/base.json") + " --out " + out.string() +
                    " --quiet --set form_diagram.grid.nx=6 --set form_diagram.grid.ny=4");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["vertices"].get<int>(), 7 * 5);
}

TEST(Cli, MeshTargetDerivesDomain) {
  const fs::path out = fresh_dir("mesh");
  const RunResult r = run("fit " + masonry::test::data_path("scenes/bumps_mesh.json") + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["vertices"].get<int>(), 81);
  EXPECT_LT(rep["max_relative_residual"].get<double>(), 1e-10);
}

// A 16-bit-free 8-bit grayscale heightmap of a pyramid-like bump; domain from the image extent.
TEST(Cli, HeightmapTarget) {
  const fs::path out = fresh_dir("heightmap");
  const fs::path png = out.parent_path() / "bump.png";
  const int n = 32;
  std::vector<unsigned char> px(n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = (i + 0.5) / n - 0.5, y = (j + 0.5) / n - 0.5;
      px[j * n + i] = static_cast<unsigned char>(255.0 * std::max(0.0, 1.0 - 4.0 * (x * x + y * y)));
    }
  ASSERT_TRUE(stbi_write_png(png.c_str(), n, n, 1, px.data(), n));
  const fs::path scene = out.parent_path() / "heightmap.json";
  write(scene, R"j({"target": {"heightmap": "bump.png", "size": [2, 2], "height": 0.5},
    "form_diagram": {"grid": {"nx": 8, "ny": 8}}, "fit": {"max_iterations": 50}})j");
  const RunResult r = run("fit " + scene.string() + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["vertices"].get<int>(), 81);
  EXPECT_TRUE(rep["self_supporting"].get<bool>());
  EXPECT_LT(rep["max_relative_residual"].get<double>(), 1e-10);
  EXPECT_LT(rep["max_height_error"].get<double>(), 0.05);
}

// masonry simulate: bad input is rejected with its code, no output; verdicts and hashes.
struct SimBad {
  std::string name, sets;
  int code;
  std::string must_mention;
};
void PrintTo(const SimBad& c, std::ostream* os) { *os << c.name; }
class SimulateBadInput : public ::testing::TestWithParam<SimBad> {};
TEST_P(SimulateBadInput, ErrorCodeNoOutput) {
  const SimBad c = GetParam();
  const fs::path out = fresh_dir("sim-bad-" + c.name);
  const RunResult r = run("simulate " + masonry::test::scene_path("arch.json") + " --out " + out.string() + " -q " + c.sets);
  EXPECT_EQ(r.code, c.code) << r.output;
  EXPECT_NE(r.output.find(c.must_mention), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}
INSTANTIATE_TEST_SUITE_P(
    Cases, SimulateBadInput,
    ::testing::Values(SimBad{"time_step", "--set simulation.time_step=0", masonry::kExitInvalidInput, "/simulation/time_step"},
                      SimBad{"friction", "--set simulation.friction=-0.2", masonry::kExitInvalidInput, "/simulation/friction"},
                      SimBad{"thickness", "--set assembly.arch.thickness=-1", masonry::kExitInvalidInput, "/assembly/arch/thickness"},
                      SimBad{"preset", "--set simulation.preset=fastest", masonry::kExitInvalidInput, "/simulation/preset"},
                      SimBad{"no_assembly", "--set assembly=null", masonry::kExitInvalidInput, "/assembly"},
                      SimBad{"block", "--protocol point-load --block 99", masonry::kExitInvalidInput, "out of range"}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(Simulate, TargetSceneNeedsBlocks) {
  const fs::path out = fresh_dir("sim-target");
  const RunResult r = run("simulate " + masonry::test::data_path("scenes/base.json") + " --out " + out.string());
  EXPECT_EQ(r.code, masonry::kExitInvalidInput);
  EXPECT_NE(r.output.find("/assembly"), std::string::npos) << r.output;
}

TEST(Simulate, VerdictsExitCodesAndDeterminism) {
  const std::string scene = masonry::test::scene_path("arch.json");
  const fs::path a = fresh_dir("sim-a"), b = fresh_dir("sim-b"), thin = fresh_dir("sim-thin");
  const std::string small = " -q --set assembly.arch.blocks=10 --set simulation.settle=2";
  ASSERT_EQ(run("simulate " + scene + " --out " + a.string() + small).code, 0);
  ASSERT_EQ(run("simulate " + scene + " --out " + b.string() + small).code, 0);
  const auto ra = nlohmann::json::parse(slurp(a / "report.json")), rb = nlohmann::json::parse(slurp(b / "report.json"));
  EXPECT_TRUE(ra["stable"].get<bool>());
  EXPECT_EQ(ra["release"]["state_hash"], rb["release"]["state_hash"]);
  for (const char* k : {"stable", "max_displacement", "collapse_load_factor", "critical_tilt_factor", "time_simulation_s", "blocks"})
    EXPECT_TRUE(ra.contains(k)) << k;
  const RunResult t = run("simulate " + scene + " --out " + thin.string() + small +
                          " --set assembly.arch.thickness=0.06 --fail-on-collapse");
  EXPECT_EQ(t.code, masonry::kExitCollapsed) << t.output;
  EXPECT_FALSE(nlohmann::json::parse(slurp(thin / "report.json"))["stable"].get<bool>());
}

TEST(Verify, ArchVerdictsAndLoadFactor) {
  const std::string scene = masonry::test::scene_path("arch.json");
  const fs::path ok = fresh_dir("verify-ok"), thin = fresh_dir("verify-thin"), load = fresh_dir("verify-load");
  ASSERT_EQ(run("verify " + scene + " --out " + ok.string() + " -q").code, 0);
  EXPECT_TRUE(nlohmann::json::parse(slurp(ok / "report.json"))["static_equilibrium"].get<bool>());
  EXPECT_TRUE(fs::exists(ok / "equilibrium.svg"));
  const RunResult t = run("verify " + scene + " --out " + thin.string() + " -q --set assembly.arch.thickness=0.09 --fail-on-infeasible");
  EXPECT_EQ(t.code, masonry::kExitCollapsed);
  const auto rt = nlohmann::json::parse(slurp(thin / "report.json"));
  EXPECT_FALSE(rt["static_equilibrium"].get<bool>());
  EXPECT_GT(rt["tension_needed"].get<double>(), 0.0);
  ASSERT_EQ(run("verify " + scene + " --out " + load.string() + " -q --load point:5").code, 0);
  const auto rl = nlohmann::json::parse(slurp(load / "report.json"));
  EXPECT_GT(rl["static_load_factor"].get<double>(), 0.0);
  EXPECT_GE(rl["hinges"].get<int>(), 3);
  // the contact verdict beside the LP: with friction out of play both are the no-tension limit
  // load (the LP's inscribed 8-sided pyramid can only lower it)
  EXPECT_TRUE(rl["contact_stands"].get<bool>());
  EXPECT_EQ(rl["sanity"], "ok");
  EXPECT_GE(rl["contact_load_factor"].get<double>(), rl["static_load_factor"].get<double>() * (1 - 1e-3));
  EXPECT_LT(rl["contact_load_factor"].get<double>(), rl["static_load_factor"].get<double>() * 1.05);
  EXPECT_FALSE(rt["contact_stands"].get<bool>()) << "too thin for the contact model too";
  EXPECT_EQ(run("verify " + scene + " --out " + fresh_dir("verify-bad").string() + " --load point:99").code,
            masonry::kExitInvalidInput);
  // the simplex (CLP) as the user's cross-check: the same load factor as the default interior point
  EXPECT_EQ(rl["lp_solver"], "interior_point");
  const fs::path simplex = fresh_dir("verify-simplex");
  ASSERT_EQ(run("verify " + scene + " --out " + simplex.string() + " -q --load point:5 --lp-solver simplex").code, 0);
  const auto rs = nlohmann::json::parse(slurp(simplex / "report.json"));
  EXPECT_EQ(rs["lp_solver"], "simplex");
  EXPECT_NEAR(rs["static_load_factor"].get<double>(), rl["static_load_factor"].get<double>(),
              1e-6 * rl["static_load_factor"].get<double>());
  EXPECT_EQ(run("verify " + scene + " --out " + fresh_dir("verify-bad-solver").string() + " --lp-solver cplex").code,
            masonry::kExitUsage);  // a command-line error, like any bad option value
}

// interfaces.json against statics: the resultants the supports give the blocks add up to the
// total weight (self-weight) or to (1 + λ) times it (a vertical point load of λ × weight), with
// no net horizontal force; every block's own interfaces balance its share; states match the
// report's hinge and sliding counts. The contact verdict's forces (self-weight) add up to W.
TEST(Verify, InterfacesFileIsAnEquilibriumOfTheWholeArch) {
  const std::string scene = masonry::test::scene_path("arch.json");
  for (const std::string load : {"none", "point:5"}) {
    const fs::path out = fresh_dir("verify-interfaces-" + load.substr(0, 4));
    ASSERT_EQ(run("verify " + scene + " --out " + out.string() + " -q --load " + load).code, 0);
    const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
    const auto j = nlohmann::json::parse(slurp(out / "interfaces.json"));
    ASSERT_EQ(j["interfaces"].size(), rep["interfaces"].get<size_t>());
    ASSERT_TRUE(j["forces_valid"].get<bool>());
    const double W = j["total_weight_N"].get<double>(), lambda = load == "none" ? 0.0 : j["load_factor"].get<double>();
    EXPECT_NEAR(W, rep["total_weight_N"].get<double>(), 1e-9 * W);
    double sum[3] = {0, 0, 0}, contact_sum[3] = {0, 0, 0};
    int hinges = 0, sliding = 0;
    ASSERT_TRUE(j.contains("contact")) << "the contact verdict's forces";
    EXPECT_EQ(j["contact"]["status"], rep["contact"]["status"]);
    for (const auto& f : j["interfaces"]) {
      hinges += f["state"] == "hinge", sliding += f["state"] == "sliding";
      ASSERT_GE(f["polygon"].size(), 3u);
      ASSERT_TRUE(f.contains("contact"));
      EXPECT_GE(f["contact"]["normal_N"].get<double>(), -1e-9 * W) << "no tension";
      if (!f["b"].is_null()) continue;  // a block against a support: the support's push on the block
      for (int k = 0; k < 3; ++k) sum[k] += f["resultant_N"][size_t(k)].get<double>();
      for (int k = 0; k < 3; ++k) contact_sum[k] += f["contact"]["resultant_N"][size_t(k)].get<double>();
    }
    // the contact forces are those under self-weight, whatever load the LP solved
    EXPECT_NEAR(contact_sum[0], 0.0, 1e-6 * W) << load;
    EXPECT_NEAR(contact_sum[1], 0.0, 1e-6 * W) << load;
    EXPECT_NEAR(contact_sum[2], W, 1e-6 * W) << load;
    EXPECT_NEAR(sum[0], 0.0, 1e-6 * W) << load;
    EXPECT_NEAR(sum[1], 0.0, 1e-6 * W) << load;
    EXPECT_NEAR(sum[2], (1 + lambda) * W, 1e-6 * W) << load;
    EXPECT_EQ(hinges, rep["hinges"].get<int>());
    EXPECT_EQ(sliding, rep["sliding"].get<int>());
    if (load != "none") {
      EXPECT_GE(hinges, 3) << "a four-hinge mechanism at the limit load";
    }
  }
}

// A target scene: the pipeline to blocks, then both static verdicts on the generated blocks.
// Planar joints make every shared side face one contact polygon: no block is left without an
// interface, the LP finds an equilibrium, the contact model stands under self-weight and falls
// with gravity reversed (its sanity check), and the twisted joints of the paper's normals are
// refused up front.
TEST(Verify, TargetSceneGetsBothStaticVerdictsOnItsGeneratedBlocks) {
  const std::string scene = masonry::test::data_path("scenes/base.json");
  const fs::path out = fresh_dir("verify-target");
  const std::string small = " -q --set blocks.count=40 --set blocks.thickness=0.08";
  const RunResult r = run("verify " + scene + " --out " + out.string() + small);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["command"], "verify");
  EXPECT_LT(rep["tessellation"]["joint_twist_max"].get<double>(), 1e-9);
  const auto& st = rep["static"];
  ASSERT_FALSE(st.contains("error")) << st["error"];
  EXPECT_TRUE(st["isolated_blocks"].empty());
  ASSERT_TRUE(st["drop_out_blocks"].is_array());
  double last = 0;
  for (const auto& d : st["drop_out_blocks"]) {  // steepest first, all within 60° of straight down
    EXPECT_GE(d["angle_from_vertical_deg"].get<double>(), last);
    last = d["angle_from_vertical_deg"].get<double>();
    EXPECT_LE(last, 60.0 + 1e-9);
  }
  EXPECT_GE(st["interfaces"].get<int>(), rep["blocks"].get<int>()) << "a dome's blocks touch several neighbours each";
  EXPECT_TRUE(rep["static_equilibrium"].get<bool>());
  EXPECT_TRUE(rep["contact_stands"].get<bool>()) << st["contact"]["status"] << " " << st["contact"]["diagnostic"];
  EXPECT_EQ(st["contact_reversed_gravity"]["status"], "collapses");
  EXPECT_EQ(st["sanity"], "ok");
  EXPECT_LT(st["contact"]["max_displacement_rel"].get<double>(), 1e-3);
  // friction margin: stands at the scene's μ, so the smallest workable μ lies in (0, μ]
  ASSERT_TRUE(st["min_friction"].is_number());
  EXPECT_GT(st["min_friction"].get<double>(), 0.0);
  EXPECT_LE(st["min_friction"].get<double>(), 0.8);
  // the viewer's files: every block's force through it (the fit), the LP's interfaces
  const auto forces = nlohmann::json::parse(slurp(out / "block_forces.json"));
  ASSERT_EQ(forces["blocks"].size(), rep["blocks"].get<size_t>());
  for (const auto& b : forces["blocks"]) EXPECT_GT(b["mean_N"].get<double>(), 0.0) << b;
  const auto ifs = nlohmann::json::parse(slurp(out / "interfaces.json"));
  EXPECT_EQ(ifs["interfaces"].size(), st["interfaces"].get<size_t>());
  EXPECT_TRUE(ifs["feasible"].get<bool>());
  const fs::path twisted = fresh_dir("verify-twisted");
  const RunResult t = run("verify " + scene + " --out " + twisted.string() + small + " --set blocks.planar_joints=false");
  EXPECT_EQ(t.code, masonry::kExitInvalidInput);
  EXPECT_NE(t.output.find("/blocks/planar_joints"), std::string::npos) << t.output;
  EXPECT_FALSE(fs::exists(twisted));
}

// Stairs (b), the model the paper 3D-printed and showed standing: the issue's independent
// contact model (twisted joints as planar triangles) has it stand at μ = 0.3 and fall at 0.2, and
// Bullet stands at 0.8. Ours fell at the first gravity step until the friction fixed point stopped
// making contacts frictionless in its intermediate passes (ContactOptions::friction_continuation).
TEST(Verify, StairsBottomStandsInTheContactModelAsPrinted) {
  const fs::path out = fresh_dir("verify-stairs-b");
  const RunResult r = run("verify " + masonry::test::scene_path("stairs_bottom.json") + " --out " + out.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  const auto& st = rep["static"];
  EXPECT_TRUE(rep["contact_stands"].get<bool>()) << st["contact"]["status"] << " " << st["contact"]["first_moving_blocks"];
  EXPECT_EQ(st["contact_reversed_gravity"]["status"], "collapses");
  EXPECT_LT(st["contact"]["max_displacement_rel"].get<double>(), 5e-3);
  ASSERT_TRUE(st["min_friction"].is_number());
  EXPECT_GT(st["min_friction"].get<double>(), 0.2);
  EXPECT_LE(st["min_friction"].get<double>(), 0.8);
}

TEST(Run, AssemblySceneGivesBothVerdicts) {
  const fs::path out = fresh_dir("run-arch");
  const RunResult r = run("run " + masonry::test::scene_path("arch.json") + " --out " + out.string() +
                          " -q --set simulation.load_rate=0.3");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_TRUE(rep["stable"].get<bool>());
  EXPECT_TRUE(rep["static_equilibrium"].get<bool>());
  // Bullet's measured collapse load against the LP's limit load: one screening run scatters from
  // -33 % to +4 % of it over slow load rates (0.02-0.07 W/s; tests/verify/bullet_lp_test.cpp
  // compares the median), and at this fast ramp (0.3 W/s) it overshoots while the mechanism
  // gathers speed: five runs with mu perturbed by 1e-8 gave -6 % ... +17 % with Bullet's own
  // narrow phase and -4 % ... +19 % with the SAT cache (2026-12-24). So a single run is held to
  // that band, not to a tighter one it would meet only by chance.
  const double lp = rep["static_load_factor"].get<double>();
  EXPECT_GT(rep["collapse_load_factor"].get<double>(), 0.6 * lp);
  EXPECT_LT(rep["collapse_load_factor"].get<double>(), 1.25 * lp);
  for (const char* f : {"collapse.glb", "sequence.csv", "equilibrium.svg", "frame_00.png", "frame_05.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST(Run, TargetSceneGoesFromSurfaceToBulletVerdict) {
  // Small dome: form diagram -> fit -> ~40 blocks -> Bullet formwork removal + point load.
  const fs::path out = fresh_dir("run-target");
  const std::string scene = masonry::test::data_path("scenes/base.json");
  const std::string fast = " -q --set blocks.count=40 --set blocks.thickness=0.08 --set simulation.settle=1.5"
                           " --set simulation.load_rate=0.6 --set simulation.gravity_ramp=1.0";
  const RunResult r = run("run " + scene + " --out " + out.string() + fast);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_TRUE(rep["stable"].get<bool>()) << rep["max_displacement"];
  EXPECT_LT(rep["max_displacement"].get<double>(), 0.005);
  EXPECT_GT(rep["collapse_load_factor"].get<double>(), 0.0);
  EXPECT_GT(rep["blocks"].get<int>(), 20);
  // physical law: the weight Bullet carried (its body masses x g) is density x g x the exact
  // polyhedral volume of the dynamic blocks (boundary blocks rest on abutments: all dynamic)
  const auto& simr = rep["simulation"];
  EXPECT_EQ(simr["fixed_springers"].get<int>() + simr["dynamic_blocks"].get<int>(), rep["blocks"].get<int>());
  EXPECT_GT(simr["abutments"].get<int>(), 0);
  EXPECT_LE(simr["dynamic_volume_m3"].get<double>(), rep["tessellation"]["volume_sum_m3"].get<double>() * (1 + 1e-12));
  EXPECT_NEAR(simr["total_weight_N"].get<double>(), 2000.0 * 9.81 * simr["dynamic_volume_m3"].get<double>(),
              1e-6 * simr["total_weight_N"].get<double>());
  for (const char* f : {"form.svg", "force.svg", "pattern.svg", "render.png", "blocks.glb", "parts.json", "collapse.glb",
                        "sequence.csv", "frame_00.png", "frame_05.png", "thrust.obj"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The static verdicts ran beside Bullet on a second thread: one after the other on one thread
  // they give every figure of the report (times and timings aside) and the recorded sequence to
  // the last bit.
  if (std::thread::hardware_concurrency() > 1) {
    ASSERT_TRUE(rep["time_verdicts_wall_s"].is_number());
    EXPECT_NEAR(rep["time_total_s"].get<double>(),
                rep["time_form_diagram_s"].get<double>() + rep["time_best_fit_s"].get<double>() +
                    rep["time_tessellation_s"].get<double>() + rep["time_verdicts_wall_s"].get<double>(),
                1e-9);
  }
  const fs::path seq = fresh_dir("run-target-sequential");
  const RunResult rs = run("run " + scene + " --out " + seq.string() + fast + " --sequential");
  ASSERT_EQ(rs.code, 0) << rs.output;
  const auto reps = nlohmann::json::parse(slurp(seq / "report.json"));
  EXPECT_TRUE(reps["time_verdicts_wall_s"].is_null());
  const auto untimed = [](nlohmann::json j) {
    nlohmann::json flat = j.flatten(), kept;
    for (auto it = flat.begin(); it != flat.end(); ++it)
      if (it.key().find("tim") == std::string::npos && it.key().find("wall") == std::string::npos) kept[it.key()] = it.value();
    return kept;
  };
  EXPECT_EQ(untimed(rep), untimed(reps));
  EXPECT_EQ(slurp(out / "sequence.csv"), slurp(seq / "sequence.csv"));
  // a bad simulation key fails before any work, with no output
  const fs::path none = fresh_dir("run-bad");
  const RunResult bad = run("run " + scene + " --out " + none.string() + " --set simulation.preset=bogus");
  EXPECT_EQ(bad.code, masonry::kExitInvalidInput);
  EXPECT_NE(bad.output.find("/simulation/preset"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(none));
}

// Output folders (issue 15): an earlier run's files never mix with a new run's (the folder is
// swapped whole), a failed run leaves the previous contents untouched, and folders that are not
// earlier outputs, files, or folders holding the input scene are refused before any work.
TEST(Cli, OutputFolderIsReplacedWholeOrLeftUntouched) {
  const fs::path d = fresh_dir("atomic");
  const std::string scene = masonry::test::data_path("scenes/base.json");
  ASSERT_EQ(run("blocks " + scene + " --out " + d.string() + " -q --count 30 --formats stl").code, 0);
  ASSERT_TRUE(fs::exists(d / "stl"));
  ASSERT_TRUE(fs::exists(d / ".masonry-output"));
  // a fit into the same folder: the stale blocks files are gone, the fit's are there
  ASSERT_EQ(run("fit " + scene + " --out " + d.string() + " -q").code, 0);
  EXPECT_FALSE(fs::exists(d / "stl"));
  EXPECT_FALSE(fs::exists(d / "parts.json"));
  EXPECT_TRUE(fs::exists(d / "thrust.obj"));
  const std::string report = slurp(d / "report.json");
  // a failed run (bad key) leaves every file as it was
  const RunResult bad = run("fit " + scene + " --out " + d.string() + " -q --set fit.max_iterations=-3");
  EXPECT_EQ(bad.code, masonry::kExitInvalidInput) << bad.output;
  EXPECT_EQ(slurp(d / "report.json"), report);
  // nothing staged is left next to it
  for (const auto& e : fs::directory_iterator(d.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  // refused before any work: a folder of other files, a file, a folder holding the scene
  const fs::path mine = fresh_dir("atomic-mine");
  fs::create_directories(mine);
  std::ofstream(mine / "thesis.tex") << "precious";
  const RunResult r1 = run("fit " + scene + " --out " + mine.string() + " -q");
  EXPECT_EQ(r1.code, masonry::kExitInvalidInput) << r1.output;
  EXPECT_NE(r1.output.find("not an earlier masonry output"), std::string::npos) << r1.output;
  EXPECT_EQ(slurp(mine / "thesis.tex"), "precious");
  const RunResult r2 = run("fit " + scene + " --out " + (mine / "thesis.tex").string() + " -q");
  EXPECT_EQ(r2.code, masonry::kExitInvalidInput) << r2.output;
  fs::copy_file(scene, d / "scene.json");
  const RunResult r3 = run("fit " + (d / "scene.json").string() + " --out " + d.string() + " -q");
  EXPECT_EQ(r3.code, masonry::kExitInvalidInput) << r3.output;
  EXPECT_NE(r3.output.find("contains the input"), std::string::npos) << r3.output;
  EXPECT_TRUE(fs::exists(d / "scene.json"));
  fs::remove_all(d);
  fs::remove_all(mine);
}

TEST(Cli, OutputsAreDeterministic) {
  const fs::path a = fresh_dir("det-a"), b = fresh_dir("det-b");
  const std::string scene = masonry::test::data_path("scenes/base.json");
  ASSERT_EQ(run("fit " + scene + " --out " + a.string() + " --quiet").code, 0);
  ASSERT_EQ(run("fit " + scene + " --out " + b.string() + " --quiet").code, 0);
  for (const char* f : {"thrust.obj", "diagrams.json", "form.svg", "force.svg"})
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  auto ra = nlohmann::json::parse(slurp(a / "report.json")), rb = nlohmann::json::parse(slurp(b / "report.json"));
  for (auto* r : {&ra, &rb}) {
    for (const char* k : {"time_form_diagram_s", "time_best_fit_s", "timings"}) r->erase(k);
  }
  EXPECT_EQ(ra.dump(), rb.dump());
  // the report carries the contract keys
  for (const char* k : {"unsupported_edges", "max_relative_residual", "max_angle_deg", "hausdorff", "max_height_error",
                        "scale_r", "iterations", "blocks", "stable", "collapse_load_factor"})
    EXPECT_TRUE(ra.contains(k)) << k;
}

TEST(Cli, FormCommandWritesTheNeutralFormatDeterministically) {
  const fs::path a = fresh_dir("form-a"), b = fresh_dir("form-b");
  const std::string scene = masonry::test::data_path("scenes/generate.json");
  const RunResult ra = run("form " + scene + " --out " + a.string());
  ASSERT_EQ(ra.code, 0) << ra.output;
  EXPECT_NE(ra.output.find("[masonry form]"), std::string::npos) << "progress on stderr";
  ASSERT_EQ(run("form " + scene + " --out " + b.string() + " --quiet").code, 0);
  for (const char* f : {"form_diagram.json", "field.svg", "form.svg"}) EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  const auto r = nlohmann::json::parse(slurp(a / "report.json"));
  const auto& fd = r["form_diagram"];
  for (const char* k : {"domain_mesh", "heuristics", "field", "graph", "timings"}) EXPECT_TRUE(fd.contains(k)) << k;
  EXPECT_EQ(fd["graph"]["crossings"], 0);
  EXPECT_TRUE(fd["field"]["poincare_hopf_holds"].get<bool>());
  EXPECT_NEAR(r["vertices"].get<double>(), 300.0, 0.05 * 300);
  EXPECT_EQ(fd["heuristics"]["creases"].size(), 1u);  // the ridge along x = 0
  EXPECT_GT(fd["heuristics"]["anticlastic_vertices"].get<int>(), 0);
  // The neutral file reads back as a valid form diagram with the same counts and supports.
  masonry::gen::FormDiagram f = masonry::gen::read_form_diagram_json((a / "form_diagram.json").string());
  EXPECT_EQ(f.vertices.rows(), r["vertices"].get<int>());
  EXPECT_NO_THROW(masonry::gen::prepare_form_diagram(f, "form_diagram.json"));
  // `fit` consumes the generated diagram.
  const fs::path c = fresh_dir("form-fit");
  const RunResult rf = run("fit " + scene + " --out " + c.string() + " --quiet");
  ASSERT_EQ(rf.code, 0) << rf.output;
  const auto rr = nlohmann::json::parse(slurp(c / "report.json"));
  EXPECT_TRUE(rr.contains("form_diagram"));
  EXPECT_EQ(rr["vertices"], r["vertices"]);
}

TEST(Cli, FormCommandNeedsAGenerateSection) {
  const fs::path out = fresh_dir("form-grid");
  const RunResult r = run("form " + masonry::test::data_path("scenes/base.json") + " --out " + out.string());
  EXPECT_EQ(r.code, masonry::kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find("/form_diagram"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, BlocksCommandWritesEveryExport) {
  const fs::path out = fresh_dir("blocks");
  const std::string scene = masonry::test::data_path("scenes/generate.json");
  const RunResult r = run("blocks " + scene + " --out " + out.string() + " --count 80 --print-scale 0.1");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("[masonry blocks]"), std::string::npos);
  for (const char* f : {"report.json", "blocks.glb", "blocks.obj", "plates/plate_01.3mf", "plates/plate_01.svg", "parts.json",
                        "parts.csv", "pattern.svg", "render.png", "thrust.obj", "form.svg", "force.svg"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  const int blocks = rep["blocks"].get<int>();
  EXPECT_NEAR(blocks, 80, 0.3 * 80);  // one count-correction pass of Q: within ±30 % (notes/blocks.md)
  EXPECT_EQ(rep["tessellation"]["invalid_solids"], 0);
  EXPECT_TRUE(rep["time_tessellation_s"].is_number());
  int stl = 0;
  for (const auto& e : fs::directory_iterator(out / "stl")) stl += e.path().extension() == ".stl";
  EXPECT_EQ(stl, blocks);
  const auto parts = nlohmann::json::parse(slurp(out / "parts.json"));
  EXPECT_EQ(int(parts["parts"].size()), blocks);
  EXPECT_EQ(parts["units"]["print_scale"], 0.1);
}

TEST(Cli, BlocksBadInput) {
  const std::string scene = masonry::test::data_path("scenes/generate.json");
  struct Case {
    std::string args, mention;
  };
  for (const Case& c : {Case{"--thickness -1", "/blocks/thickness"}, Case{"--size 5", "above half the span"},
                        Case{"--formats stl,fbx", "--formats"}, Case{"--thickness 5", "radius of curvature"}}) {
    const fs::path out = fresh_dir("blocks-bad");
    const RunResult r = run("blocks " + scene + " --out " + out.string() + " --quiet " + c.args);
    EXPECT_EQ(r.code, masonry::kExitInvalidInput) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.mention), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

TEST(Cli, BlocksReuseAPreviousFit) {
  const fs::path fitdir = fresh_dir("blocks-fit"), out = fresh_dir("blocks-reuse");
  const std::string scene = masonry::test::data_path("scenes/generate.json");
  ASSERT_EQ(run("fit " + scene + " --out " + fitdir.string() + " --quiet").code, 0);
  const RunResult r = run("blocks " + scene + " --out " + out.string() + " --count 60 --formats glb --fit-from " + fitdir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("reusing the fitted surface"), std::string::npos) << r.output;
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["fit_from"], fitdir.string());
  EXPECT_TRUE(rep.contains("max_relative_residual")) << "the previous fit's figures are carried over";
  EXPECT_GT(rep["blocks"].get<int>(), 30);
  const RunResult bad = run("blocks " + scene + " --out " + (out.string() + "-x") + " --fit-from /nonexistent");
  EXPECT_EQ(bad.code, masonry::kExitIo) << bad.output;
}

}  // namespace

// Issue 19 fallbacks: a thin strip whose generated form diagram cannot be built (too thin for
// the asked vertex count) fails with exit 3 and a message; with --retry the fit goes on with the
// first documented alternative that works (a grid of square cells) and report.json says which.
TEST(Cli, RetryUsesTheFirstAlternativeThatGivesASurface) {
  const std::string scene = masonry::test::data_path("scenes/retry_thin_strip.json");
  const fs::path plain = fresh_dir("retry-plain"), retried = fresh_dir("retry");
  const RunResult a = run("fit " + scene + " --out " + plain.string() + " --quiet");
  EXPECT_EQ(a.code, 3) << a.output;
  EXPECT_NE(a.output.find("too thin"), std::string::npos) << a.output;
  EXPECT_FALSE(fs::exists(plain));
  const RunResult b = run("fit " + scene + " --out " + retried.string() + " --quiet --retry");
  ASSERT_EQ(b.code, 0) << b.output;
  const auto rep = nlohmann::json::parse(slurp(retried / "report.json"));
  EXPECT_EQ(rep["status"], "converged");
  EXPECT_EQ(rep["retry"]["used"], "grid");
  EXPECT_TRUE(rep["self_supporting"].get<bool>());
  ASSERT_EQ(rep["retry"]["attempts"].size(), 2u);
  EXPECT_NE(rep["retry"]["attempts"][0]["outcome"].get<std::string>().find("too thin"), std::string::npos);
  EXPECT_GT(rep["vertices"].get<int>(), 400) << "the grid has square cells (~576), not 24 x 24 slivers";
}
