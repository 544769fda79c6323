// Sweep plans (sweep/sweep.h): the expansion against hand-counted products, ranges against their
// arithmetic, seeded draws against the moments of their distributions, verdicts and summaries on
// hand-made results lines.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "generator/core/errors.h"
#include "sweep/sweep.h"

namespace masonry::sweep {
namespace {

const std::string kArch = std::string(MASONRY_SCENES_DIR) + "/arch.json";

Sweep plan(const std::string& body) {
  return parse_sweep("{\"scenes\": [\"" + kArch + "\"], " + body + "}", "test-sweep.json");
}

TEST(SweepPlan, GridIsTheProductLastKeyFastest) {
  const Sweep s = plan(R"("stages": ["verify", {"command": "simulate", "protocol": "tilt"}],
                          "parameters": {"a.x": [1, 2, 3], "b.y": ["p", "q"]})");
  ASSERT_EQ(s.jobs.size(), 2u * 3u * 2u);
  EXPECT_EQ(s.stages[0].name, "verify");
  EXPECT_EQ(s.stages[1].name, "simulate:tilt");
  EXPECT_EQ(s.stages[1].args, (std::vector<std::string>{"--protocol", "tilt"}));
  EXPECT_EQ(s.jobs[0].params.dump(), R"({"a.x":1,"b.y":"p"})");
  EXPECT_EQ(s.jobs[1].params.dump(), R"({"a.x":1,"b.y":"q"})");
  EXPECT_EQ(s.jobs[2].params.dump(), R"({"a.x":2,"b.y":"p"})");
  EXPECT_EQ(s.jobs[6].stage, 1);
  EXPECT_EQ(s.jobs[1].sets, (std::vector<std::string>{"a.x=1", "b.y=q"}));  // bare strings need no quotes
  std::set<std::uint64_t> seeds;
  for (const auto& j : s.jobs) seeds.insert(j.seed);
  EXPECT_EQ(seeds.size(), s.jobs.size());
}

TEST(SweepPlan, SceneEntriesCarryNamesAndFixedOverrides) {
  const Sweep s = parse_sweep(R"({"scenes": [")" + kArch + R"(", {"file": ")" + kArch +
                                  R"(", "name": "thin", "set": {"assembly.arch.thickness": 0.11}, "reference": {"stable": true}}],
                                  "stages": ["verify"], "parameters": {"simulation.friction": [0.5]}})",
                              "test-sweep.json");
  ASSERT_EQ(s.jobs.size(), 2u);
  EXPECT_EQ(s.scenes[0].label, "arch");
  EXPECT_EQ(s.scenes[1].label, "thin");
  EXPECT_EQ(s.jobs[1].sets, (std::vector<std::string>{"assembly.arch.thickness=0.11", "simulation.friction=0.5"}));
  validate_keys(s);
  EXPECT_THROW(parse_sweep(R"({"scenes": [")" + kArch + R"(", ")" + kArch + R"("], "stages": ["verify"]})", "t.json"), InvalidInput);
  try {
    validate_keys(parse_sweep(R"({"scenes": [{"file": ")" + kArch + R"(", "set": {"assembly.arch.thick": 0.1}}], "stages": ["verify"]})",
                              "t.json"));
    ADD_FAILURE() << "a fixed override with an unknown key path was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("t.json: /scenes/0/set/assembly.arch.thick: unknown key path"), std::string::npos) << e.what();
  }
}

TEST(SweepPlan, RangesAreExactDecimals) {
  const Sweep s = plan(R"("stages": ["verify"], "parameters": {"f": {"from": 0.6, "to": 0.9, "step": 0.1}})");
  ASSERT_EQ(s.jobs.size(), 4u);
  EXPECT_EQ(s.jobs[3].sets[0], "f=0.9");  // not 0.9000000000000001
  const Sweep c = plan(R"("stages": ["verify"], "parameters": {"t": {"from": 0.10, "to": 0.11, "count": 5}})");
  ASSERT_EQ(c.jobs.size(), 5u);
  EXPECT_DOUBLE_EQ(c.jobs[2].params["t"].get<double>(), 0.105);
  const Sweep d = plan(R"("stages": ["verify"], "parameters": {"t": {"from": 1, "to": 0, "step": -0.25}})");
  EXPECT_EQ(d.jobs.size(), 5u);
}

TEST(SweepPlan, SeededDrawsHaveTheirDistributionsMoments) {
  const std::string body = R"("stages": ["verify"],
      "samples": {"count": 4000, "parameters": {"u": {"uniform": [2, 4]}, "n": {"normal": [10, 0.5]}, "c": {"choice": ["a", "b"]}}})";
  const Sweep s = plan(body + R"(, "seed": 7)");
  ASSERT_EQ(s.jobs.size(), 4000u);
  double su = 0, sn = 0, sn2 = 0, lo = 1e9, hi = -1e9;
  int a = 0;
  for (const auto& j : s.jobs) {
    const double u = j.params["u"].get<double>(), n = j.params["n"].get<double>();
    su += u, sn += n, sn2 += n * n, lo = std::min(lo, u), hi = std::max(hi, u);
    a += j.params["c"] == "a";
  }
  const double N = 4000;
  // uniform on [2, 4]: mean 3, sd 1/sqrt(3); 4 standard errors
  EXPECT_NEAR(su / N, 3.0, 4 * (1 / std::sqrt(3.0)) / std::sqrt(N));
  EXPECT_GE(lo, 2.0);
  EXPECT_LE(hi, 4.0);
  EXPECT_NEAR(sn / N, 10.0, 4 * 0.5 / std::sqrt(N));
  EXPECT_NEAR(std::sqrt(sn2 / N - (sn / N) * (sn / N)), 0.5, 4 * 0.5 / std::sqrt(2 * N));
  EXPECT_NEAR(a / N, 0.5, 4 * 0.5 / std::sqrt(N));
  const Sweep same = plan(body + R"(, "seed": 7)"), other = plan(body + R"(, "seed": 8)");
  EXPECT_EQ(same.jobs[17].params, s.jobs[17].params);
  EXPECT_EQ(same.digest, s.digest);
  EXPECT_NE(other.jobs[17].params, s.jobs[17].params);
  EXPECT_NE(other.digest, s.digest);
}

TEST(SweepPlan, GridDrawsAndSeedKey) {
  const Sweep s = plan(R"("stages": ["verify"], "seed_key": "verify.seed",
                          "parameters": {"d": {"uniform": [1, 2], "samples": 3}, "e": [5, 6]})");
  ASSERT_EQ(s.jobs.size(), 6u);
  EXPECT_EQ(s.jobs[0].params["d"], s.jobs[1].params["d"]);  // a grid axis of 3 drawn values
  EXPECT_NE(s.jobs[0].params["d"], s.jobs[2].params["d"]);
  ASSERT_EQ(s.jobs[0].sets.size(), 3u);
  EXPECT_EQ(s.jobs[0].sets[2], "verify.seed=" + std::to_string(s.jobs[0].seed >> 11));
}

TEST(SweepPlan, BadSweepsNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"("stages": [])", "/stages"},
      {R"("stages": ["paint"])", "/stages/0/command"},
      {R"("stages": [{"command": "fit", "load": "tilt"}])", "/stages/0/load"},
      {R"("stages": [{"command": "simulate", "protocol": "wobble"}])", "/stages/0/protocol"},
      {R"("stages": ["verify", "verify"])", "/stages/1"},
      {R"("stages": ["verify"], "parameters": {"x": []})", "/parameters/x"},
      {R"("stages": ["verify"], "parameters": {"x": {"from": 0, "to": 1}})", "/parameters/x"},
      {R"("stages": ["verify"], "parameters": {"x": {"from": 0, "to": 1, "step": 0}})", "/parameters/x"},
      {R"("stages": ["verify"], "parameters": {"x": {"uniform": [0, 1]}})", "/parameters/x/samples"},
      {R"("stages": ["verify"], "parameters": {"x": {"uniform": [1, 0], "samples": 2}})", "/parameters/x/uniform"},
      {R"("stages": ["verify"], "samples": {"count": -1, "parameters": {"x": {"uniform": [0, 1]}}})", "/samples/count"},
      {R"("stages": ["verify"], "samples": {"count": 3, "parameters": {}})", "/samples/parameters"},
      {R"("stages": ["verify"], "job_timeout_s": 0)", "/job_timeout_s"},
      {R"("stages": ["verify"], "parameters": {"x": {"from": 0, "to": 1e9, "step": 1e-3}})", "/parameters/x"},
  };
  for (const auto& [body, key] : cases) {
    try {
      plan(body);
      ADD_FAILURE() << body << ": accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("test-sweep.json: " + key), std::string::npos) << body << " → " << e.what();
    }
  }
  EXPECT_THROW(parse_sweep(R"({"scenes": ["/nonexistent/scene.json"], "stages": ["verify"]})", "s.json"), InvalidInput);
}

TEST(SweepPlan, KeyPathsAreCheckedAgainstTheScene) {
  validate_keys(plan(R"("stages": ["verify"], "parameters": {"assembly.arch.thickness": [0.12], "simulation.friction": [0.5]})"));
  // a bad value is a job's failure, not the sweep's
  validate_keys(plan(R"("stages": ["verify"], "parameters": {"assembly.arch.thickness": [-1]})"));
  for (const std::string key : {"simulation.frictoin", "assembly.arch.thicknes", "materail.density"}) {
    try {
      validate_keys(plan(R"("stages": ["verify"], "parameters": {")" + key + R"(": [0.5]})"));
      ADD_FAILURE() << key << ": accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("/parameters/" + key + ": unknown key path"), std::string::npos) << e.what();
    }
  }
}

Json line(int id, double t, const std::string& stage, bool stable) {
  Json j;
  j["job"] = id;
  j["scene"] = "arch";
  j["stage"] = stage;
  j["params"] = {{"t", t}};
  j["status"] = "ok";
  j["report"] = stage == "verify" ? Json{{"static_equilibrium", stable}} : Json{{"stable", stable}, {"critical_tilt_factor", 0.1 * id}};
  j["wall_s"] = 1.0;
  j["cpu_s"] = 1.0;
  return j;
}

TEST(SweepSummary, FractionCollapsedPerAxisValue) {
  EXPECT_EQ(collapsed(Json{{"stable", false}}), true);
  EXPECT_EQ(collapsed(Json{{"static_equilibrium", true}}), false);
  EXPECT_FALSE(collapsed(Json{{"blocks", 3}}).has_value());
  Sweep s = plan(R"("stages": ["verify", "simulate"], "parameters": {"t": [0.1, 0.2]})");
  std::vector<Json> rs = {line(0, 0.1, "simulate", false), line(1, 0.1, "simulate", true), line(2, 0.1, "simulate", false),
                          line(3, 0.2, "simulate", true),  line(4, 0.1, "verify", false),  line(5, 0.2, "verify", true)};
  rs.push_back(line(6, 0.2, "simulate", false));
  rs.back()["status"] = "failed";  // not judged
  const auto dir = std::filesystem::temp_directory_path() / "masonry-sweep-summary-test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_summaries(s, rs, Json{{"run", 7}}, dir);
  std::ifstream in(dir / "summary.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| arch · simulate | 0.667 (3) | 0 (1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| arch · verify | 1 (1) | 0 (1) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| arch · simulate | 4 | 0 | 0.15 | 0.3 |"), std::string::npos) << md;  // tilt factors 0, .1, .2, .3
  EXPECT_TRUE(std::filesystem::exists(dir / "fragility_t.svg"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace masonry::sweep
