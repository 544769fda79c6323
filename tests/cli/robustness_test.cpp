// Every command on every file of the bad-input folders (tests/data/bad-input, tests/data/bad) and
// on hostile paths (a folder, devices, a FIFO, a missing file, an over-long path, a binary file),
// with an earlier run's output already in --out. Whatever the input, the contract of README
// "Exit codes" holds:
//  - a documented exit code: 0, 3 (input), 4 (I/O), 6 (not self-supporting), 7 (collapsed) —
//    never a signal, never 1 ("internal"), 2 (usage) or 5 (solver) for a bad file;
//  - on failure (3, 4): exactly one line on stderr besides warnings, starting "error: " and
//    naming the file, and the earlier output untouched (same files, same contents);
//  - on a result (0, 6, 7): the earlier output replaced whole, report.json present, no NaN or
//    Inf in any text output, and JSON null only where the report documents it.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_util.h"
#include "generator/core/errors.h"

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string command;
  std::string input;  // a path, or <folder> <missing> <long> <fifo> (made at test time)
};
std::string name_of(const Case& c) {
  std::string n = c.command + "_" + fs::path(c.input).filename().string();
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}
void PrintTo(const Case& c, std::ostream* os) { *os << name_of(c); }

std::vector<Case> cases() {
  std::vector<std::string> inputs;
  for (const char* dir : {"bad-input", "bad"})
    for (const auto& e : fs::directory_iterator(std::string(MASONRY_TEST_DATA_DIR) + "/" + dir))
      if (e.path().extension() == ".json") inputs.push_back(e.path().string());
  std::sort(inputs.begin(), inputs.end());
  for (const char* special : {"<folder>", "<missing>", "<long>", "<fifo>", "/dev/null", "/dev/zero"}) inputs.emplace_back(special);
  inputs.push_back(std::string(MASONRY_TEST_DATA_DIR) + "/bad-input/heightmap_ok.png");  // not JSON
  std::vector<Case> out;
  for (const char* cmd : {"form", "fit", "blocks", "verify", "simulate", "run"})
    for (const auto& in : inputs) out.push_back({cmd, in});
  return out;
}

std::string read(const fs::path& p) { return masonry::test::read_file(p.string()); }

// Keys of report.json that hold null when their stage did not run or the figure does not exist
// (README "Exit codes": a fit report has no blocks, a verify no Bullet verdict, an infeasible LP
// no load factor). Every other number must be a number: the fit's figures (residual, angles,
// Hausdorff, ...) are written null only if they are not finite, which this test refuses.
const std::set<std::string> kNullable = {
    "blocks", "stable", "max_displacement", "collapse_load_factor", "critical_tilt_factor", "time_tessellation_s",
    "time_simulation_s", "unsupported_edges", "time_form_diagram_s", "time_best_fit_s", "static_equilibrium",
    "static_load_factor", "static_tension_needed", "contact_stands", "contact_load_factor", "load_factor", "load_status",
    "min_friction", "tension_needed", "interface_forces"};

void collect_nulls(const nlohmann::json& j, const std::string& path, std::vector<std::string>& bad) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (v.is_null() && !kNullable.count(k)) bad.push_back(path + "/" + k);
      collect_nulls(v, path + "/" + k, bad);
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      if (j[i].is_null()) bad.push_back(path + "/" + std::to_string(i));
      collect_nulls(j[i], path + "/" + std::to_string(i), bad);
    }
  }
}

class Robustness : public ::testing::TestWithParam<Case> {};

TEST_P(Robustness, DocumentedOutcome) {
  const Case c = GetParam();
  const fs::path tmp = fs::temp_directory_path() / ("masonry-robust-" + std::to_string(::getpid()) + "-" + name_of(c));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  std::string input = c.input;
  if (input == "<folder>") input = (tmp / "a_folder.json").string(), fs::create_directories(input);
  if (input == "<missing>") input = (tmp / "missing.json").string();
  if (input == "<long>") input = (tmp / std::string(5000, 'a')).string() + ".json";
  if (input == "<fifo>") {
    input = (tmp / "fifo.json").string();
    ASSERT_EQ(::mkfifo(input.c_str(), 0600), 0);
  }
  // an earlier run's output: the marker and one file
  const fs::path out = tmp / "out";
  fs::create_directories(out);
  std::ofstream(out / ".masonry-output") << "";
  std::ofstream(out / "previous.txt") << "earlier run";
  // keep the valid scenes' runs short: fewer blocks, a short settle and a low load cap (the files'
  // own keys stay; an assembly scene warns about /blocks)
  std::string extra;
  if (c.command == "run" || c.command == "verify") extra += " --set blocks.count=40";
  if (c.command == "run" || c.command == "simulate")
    extra += " --set simulation.settle=1 --set simulation.max_load_factor=0.2 --set simulation.aftermath=0.5";
  const fs::path err = tmp / "stderr.txt";
  const auto r = masonry::test::run_cli(c.command + " '" + input + "' --out '" + out.string() + "' -q" + extra,
                                        "> /dev/null 2> '" + err.string() + "'");
  const std::string stderr_text = read(err);
  const std::set<int> documented = {masonry::kExitOk, masonry::kExitInvalidInput, masonry::kExitIo, masonry::kExitStrict,
                                    masonry::kExitCollapsed};
  ASSERT_TRUE(documented.count(r.code)) << "exit " << r.code << "\n" << stderr_text.substr(0, 600);
  std::vector<std::string> lines;
  {
    std::istringstream ss(stderr_text);
    for (std::string l; std::getline(ss, l);)
      if (l.find(": warning: ") == std::string::npos) lines.push_back(l);
  }
  if (r.code == masonry::kExitInvalidInput || r.code == masonry::kExitIo) {
    ASSERT_EQ(lines.size(), 1u) << stderr_text.substr(0, 600);
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << lines[0];
    const std::string file = fs::path(input).filename().string();
    EXPECT_NE(lines[0].find(file.substr(0, 40)), std::string::npos) << "names the file: " << lines[0].substr(0, 300);
    std::set<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.insert(e.path().filename().string());
    EXPECT_EQ(left, (std::set<std::string>{".masonry-output", "previous.txt"})) << "earlier output untouched";
    EXPECT_EQ(read(out / "previous.txt"), "earlier run");
  } else {
    EXPECT_FALSE(fs::exists(out / "previous.txt")) << "replaced whole";
    ASSERT_TRUE(fs::exists(out / "report.json")) << stderr_text.substr(0, 600);
    const auto report = nlohmann::json::parse(read(out / "report.json"));
    std::vector<std::string> nulls;
    collect_nulls(report, "", nulls);
    std::string listed;
    for (const auto& n : nulls) listed += " " + n;
    EXPECT_TRUE(nulls.empty()) << "null where a number is promised:" << listed;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || ext == ".png" || ext == ".glb" || ext == ".stl" || ext == ".3mf") continue;
      const std::string bad = masonry::test::nonfinite_token(read(e.path()));
      EXPECT_TRUE(bad.empty()) << e.path() << ": " << bad;
    }
  }
  for (const auto& e : fs::directory_iterator(tmp))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << "staging left: " << e.path();
  fs::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(EveryCommandEveryFile, Robustness, ::testing::ValuesIn(cases()),
                         [](const auto& param_info) { return name_of(param_info.param); });

}  // namespace
