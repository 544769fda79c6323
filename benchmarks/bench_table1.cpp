// Table 1 of the paper, line by line: runs the whole job (pipeline::run_target, as `masonry run`) on each of the paper's scenes and
// writes OUT/table1.md and OUT/table1.json (one row per scene: `name`, the report.json keys,
// and the paper's figures under `paper`). Beside the paper's columns: the static verdicts of the
// blocks (rigid-block LP feasible; quasi-static contact model stands, its point-load factor) and
// Bullet's (stands after formwork removal, collapse load of the same block, T_sim).
//
//   bench_table1 SCENES_DIR OUT_DIR [--only NAME] [--set KEY=VALUE ...]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "generator/core/errors.h"
#include "pipeline/pipeline.h"
#include "pipeline/report.h"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct PaperRow {
  const char* name;   // our scene file stem
  const char* model;  // the paper's model name
  int unsupported_edges;
  double t_form, t_fit, t_tess;
  int blocks;
  double err, hausdorff;
};

// Table 1 (Panozzo et al. 2013), MATLAB + C++ on an i7 quad-core at 3.4 GHz.
const PaperRow kPaper[] = {
    {"teaser", "Teaser", 1436, 6.8, 24.0, 10.9, 248, 1.2e-6, 0.01},
    {"stairs_top", "Stairs (t)", 518, 2.6, 10.1, 5.0, 131, 5.6e-6, 0.05},
    {"stairs_bottom", "Stairs (b)", 871, 2.9, 13.4, 5.7, 148, 1.4e-8, 0.04},
    {"bumps", "Bumps", 418, 6.3, 14.3, 7.3, 49, 1.1e-4, 0.02},
    {"tristar", "Tristar", 444, 3.1, 17.0, 11.6, 358, 1.3e-9, 0.02},
    {"double_torus", "Db. torus", 1151, 3.6, 25.0, 11.9, 334, 4.7e-10, 0.03},
    {"spiral_stairs", "Spiral", 249, 3.1, 6.3, 8.7, 222, 5.8e-12, 0.01},
    {"jeronimos", "Jerónimos", 1004, 6.8, 20.3, 69.2, 1164, 5.6e-4, 0.02},
};

std::string num(const Json& j, const char* key, const char* fmt) {
  if (!j.contains(key) || !j[key].is_number()) return "—";
  char b[64];
  std::snprintf(b, sizeof b, fmt, j[key].get<double>());
  return b;
}

std::string yes_no(const Json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_boolean()) return "—";
  return j[key].get<bool>() ? "yes" : "**no**";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_table1 SCENES_DIR OUT_DIR [--only NAME] [--set KEY=VALUE ...]\n";
    return 2;
  }
  const fs::path scenes = argv[1], out = argv[2];
  std::string only;
  std::vector<std::string> sets;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--only") only = argv[i + 1];
    else if (a == "--set") sets.push_back(argv[i + 1]);
  }
  fs::create_directories(out);
  Json rows = Json::array();
  std::ostringstream md;
  md << "# Table 1, side by side\n\n"
     << "Each scene of the paper rebuilt in `scenes/` (see scenes/README.md), run end to end with\n"
     << "`pipeline::run_target`, i.e. `masonry run` (form diagram → best fit → blocks → Bullet formwork removal and point-load\n"
     << "collapse) on this machine (2 cores, one run each; timings are wall times of that run).\n"
     << "Paper: MATLAB + C++ on a 3.4 GHz i7 quad-core. Each cell: ours / paper.\n\n"
     << "Static columns: `LP` = the rigid-block LP finds an equilibrium without tension (no certificate on its own:\n"
     << "it admits locked-in forces); `contact` = the quasi-static contact model (compliant no-tension joints,\n"
     << "Coulomb slip, gravity then the point load ramped) stands, and its load factor `λ_c` (a lower bound of\n"
     << "the collapse load). Bullet columns: stands after formwork removal, max displacement, collapse load\n"
     << "factor of the same block, simulation wall time.\n\n"
     << "| Model | \\|E_U\\| | T_Γ+ [s] | T_bestfit [s] | T_tess [s] | #B | Err | d_H | fit status | LP | contact | λ_c | T_static [s] | Bullet stands | max displ. / span | collapse load / weight | T_sim [s] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : kPaper) {
    if (!only.empty() && only != p.name) continue;
    const fs::path scene = scenes / (std::string(p.name) + ".json");
    Json row;
    row["name"] = p.name;
    row["paper"] = {{"model", p.model},          {"unsupported_edges", p.unsupported_edges}, {"time_form_diagram_s", p.t_form},
                    {"time_best_fit_s", p.t_fit}, {"time_tessellation_s", p.t_tess},          {"blocks", p.blocks},
                    {"max_relative_residual", p.err}, {"hausdorff", p.hausdorff}};
    if (!fs::exists(scene)) {
      std::cerr << "[table1] " << p.name << ": no scene file " << scene << "\n";
      row["error"] = "no scene file";
      rows.push_back(row);
      continue;
    }
    std::cerr << "[table1] " << p.name << " ..." << std::flush;
    const auto t0 = std::chrono::steady_clock::now();
    Json rep;
    int rc = 0;
    try {
      const auto run = masonry::pipeline::run_target(masonry::pipeline::scene_text(scene.string(), sets), scene.string(),
                                                     {true, "table1"});
      if (run.stopped_after_fit) {
        rep = masonry::pipeline::fit_report(run.fit, "run");
        rep["stopped_after"] = "fit";
        rc = masonry::kExitStrict;
      } else {
        rep = masonry::pipeline::run_report(run.fit, *run.blocks, *run.statics, *run.simulation,
                                            run.verdicts_concurrent ? std::optional<double>(run.verdicts_wall_s) : std::nullopt);
      }
    } catch (const std::exception& e) {
      rc = 1;
      row["error"] = e.what();
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << " exit " << rc << ", " << wall << " s\n";
    row["exit_code"] = rc;
    row["wall_s"] = wall;
    for (auto it = rep.begin(); it != rep.end(); ++it) row[it.key()] = it.value();
    row["name"] = p.name;
    auto pair = [&](const char* key, const char* fmt, double paper) {
      char b[64];
      std::snprintf(b, sizeof b, fmt, paper);
      return num(rep, key, fmt) + " / " + b;
    };
    const std::string status = rep.contains("best_fit") && rep["best_fit"].contains("status") ? rep["best_fit"]["status"].get<std::string>()
                               : rep.contains("status") && rep["status"].is_string()            ? rep["status"].get<std::string>()
                                                                                                 : std::string("—");
    md << "| " << p.model << " | " << pair("unsupported_edges", "%.0f", p.unsupported_edges) << " | "
       << pair("time_form_diagram_s", "%.2f", p.t_form) << " | " << pair("time_best_fit_s", "%.2f", p.t_fit) << " | "
       << pair("time_tessellation_s", "%.2f", p.t_tess) << " | " << pair("blocks", "%.0f", p.blocks) << " | "
       << pair("max_relative_residual", "%.1e", p.err) << " | " << pair("hausdorff", "%.4f", p.hausdorff) << " | " << status << " | "
       << yes_no(rep, "static_equilibrium") << " | " << yes_no(rep, "contact_stands") << " | " << num(rep, "contact_load_factor", "%.3f")
       << " | " << num(rep, "time_static_s", "%.1f") << " | " << yes_no(rep, "stable") << " | "
       << num(rep, "max_displacement", "%.2g") << " | " << num(rep, "collapse_load_factor", "%.3f") << " | "
       << num(rep, "time_simulation_s", "%.0f") << " |\n";
    if (row.contains("error")) md << "|  | error: " << row["error"].get<std::string>() << " |||||||||||||||| \n";
    rows.push_back(row);
  }
  // Goals of issue 7, evaluated on the rows.
  md << "\n## Goals\n\n";
  int n = 0, err_ok = 0, dh_ok = 0, fast = 0, stands = 0, contact = 0, agree = 0, within10 = 0, both_finite = 0;
  for (const auto& r : rows) {
    if (!r.contains("max_relative_residual")) continue;
    ++n;
    const auto& p = r["paper"];
    err_ok += r["max_relative_residual"].is_number() && r["max_relative_residual"].get<double>() <= 1e-10;
    dh_ok += r["hausdorff"].is_number() && r["hausdorff"].get<double>() <= p["hausdorff"].get<double>();
    const bool f = r["time_form_diagram_s"].is_number() && r["time_best_fit_s"].is_number() && r["time_tessellation_s"].is_number() &&
                   r["time_form_diagram_s"].get<double>() * 20 <= p["time_form_diagram_s"].get<double>() &&
                   r["time_best_fit_s"].get<double>() * 20 <= p["time_best_fit_s"].get<double>() &&
                   r["time_tessellation_s"].get<double>() * 20 <= p["time_tessellation_s"].get<double>();
    fast += f;
    const bool b = r.contains("stable") && r["stable"].is_boolean() && r["stable"].get<bool>();
    const bool c = r.contains("contact_stands") && r["contact_stands"].is_boolean() && r["contact_stands"].get<bool>();
    stands += b;
    contact += c;
    agree += r.contains("stable") && r["stable"].is_boolean() && r.contains("contact_stands") && r["contact_stands"].is_boolean() && b == c;
    if (r.contains("contact_load_factor") && r["contact_load_factor"].is_number() && r.contains("collapse_load_factor") &&
        r["collapse_load_factor"].is_number() && r["collapse_load_factor"].get<double>() > 0) {
      ++both_finite;
      within10 += std::abs(r["contact_load_factor"].get<double>() / r["collapse_load_factor"].get<double>() - 1) <= 0.10;
    }
  }
  md << "- Err ≤ 1e-10: " << err_ok << " of " << n << " scenes\n"
     << "- d_H at or below the paper's: " << dh_ok << " of " << n << "\n"
     << "- every stage ≥ 20× faster than the paper: " << fast << " of " << n << "\n"
     << "- stands after formwork removal (Bullet): " << stands << " of " << n << "\n"
     << "- stands in the contact verdict: " << contact << " of " << n << "; contact and Bullet verdicts agree: " << agree << " of " << n << "\n"
     << "- contact load factor within 10 % of Bullet's collapse load: " << within10 << " of " << both_finite << " where both are finite\n";
  for (const auto& r : rows)
    if (r["name"] == "teaser" && r.contains("time_form_diagram_s")) {
      const double t = r["time_form_diagram_s"].get<double>() + r["time_best_fit_s"].get<double>() + r["time_tessellation_s"].get<double>();
      char b[128];
      std::snprintf(b, sizeof b, "- Teaser pipeline without simulation: %.2f s (goal < 2 s; paper %.1f s)\n", t, 6.8 + 24.0 + 10.9);
      md << b;
    }
  std::ofstream(out / "table1.json") << rows.dump(2) << "\n";
  std::ofstream(out / "table1.md") << md.str();
  std::cerr << "[table1] wrote " << (out / "table1.md").string() << " and table1.json\n";
  return 0;
}
