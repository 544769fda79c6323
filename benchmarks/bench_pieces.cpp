// Straight corners and collision pieces per scene (issue 18): each target scene is fitted once,
// then tessellated with its straight corners folded (blocks.straight_corner_deg = 0) and made
// flat (the scene's setting); per variant: blocks, compounds (blocks that collide as several
// convex pieces, sim::collision_pieces) and pieces, corners made flat / left folded, the moves of
// the pattern vertices against the folded pattern (median, p90, max, over the median edge),
// joint twist, lean (max, p95) and the axes' deviation, the joint-axes time. Scenes whose fit
// fails are listed with the error.
//
//   bench_pieces OUT.json SCENE... [--set KEY=VALUE ...]
#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "pipeline/pipeline.h"
#include "sim/shell_physics.h"

using namespace masonry;
using Json = nlohmann::ordered_json;

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_pieces OUT.json SCENE... [--set KEY=VALUE ...]\n";
    return 2;
  }
  std::vector<std::string> scenes, sets;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) sets.push_back(argv[++i]);
    else scenes.push_back(a);
  }
  Json rows = Json::array();
  for (const std::string& path : scenes) {
    Json row = {{"scene", path}};
    std::cerr << "[bench_pieces] " << path << "\n";
    try {
      pipeline::RunOptions ro;
      ro.quiet = true;
      const std::string text = pipeline::scene_text(path, sets);
      const sim::SimulationSpec spec = sim::parse_simulation(text, path);
      pipeline::FitStage fit = pipeline::run_fit(gen::parse_scene(text, path), {}, ro);
      if (fit.failed()) throw std::runtime_error("the fit gave no surface");
      const gen::TessellationOptions flat = fit.scene.blocks;
      Eigen::MatrixX3d folded_points;
      for (const double deg : {0.0, flat.straight_corner_deg}) {
        gen::TessellationOptions to = flat;
        to.straight_corner_deg = deg;
        to.form_spacing = pipeline::form_spacing(fit);
        const pipeline::BlocksStage b = pipeline::run_blocks(fit.scene, *pipeline::fitted_surface(fit), to, fit.scene.print_scale, spec, ro);
        const gen::ShellBlocks& s = b.shell;
        const auto pieces = sim::collision_pieces(s);
        int compounds = 0, n_pieces = 0;
        for (const auto& p : pieces) compounds += !p.empty(), n_pieces += p.empty() ? 1 : int(p.size());
        std::vector<double> edges, moves;
        for (const auto& inf : s.info)
          for (size_t i = 0; i < inf.polygon.size(); ++i)
            edges.push_back((s.points.row(inf.polygon[i]) - s.points.row(inf.polygon[(i + 1) % inf.polygon.size()])).norm());
        const double median_edge = quantile(edges, 0.5);
        if (deg == 0.0) folded_points = s.points;
        else if (folded_points.rows() == s.points.rows())
          for (Eigen::Index v = 0; v < s.points.rows(); ++v)
            if (const double d = (s.points.row(v) - folded_points.row(v)).norm(); d > 0) moves.push_back(d / median_edge);
        const auto& m = s.metrics;
        row[deg == 0.0 ? "folded" : "flat"] = {{"straight_corner_deg", deg},
                                               {"blocks", s.solids.size()},
                                               {"compounds", compounds},
                                               {"shapes", n_pieces},
                                               {"invalid_solids", m.invalid_solids},
                                               {"straight_corners", m.straight_corners},
                                               {"straight_folded", m.straight_folded},
                                               {"straight_fold_max", m.straight_fold_max},
                                               {"median_edge_m", median_edge},
                                               {"moved_vertices", moves.size()},
                                               {"move_over_edge_median", quantile(moves, 0.5)},
                                               {"move_over_edge_p90", quantile(moves, 0.9)},
                                               {"move_over_edge_max", moves.empty() ? 0.0 : *std::max_element(moves.begin(), moves.end())},
                                               {"joint_twist_max", m.joint_twist_max},
                                               {"joint_lean_deg", m.joint_lean_deg},
                                               {"joint_lean_p95_deg", m.joint_lean_p95_deg},
                                               {"joint_axis_deviation_deg", m.joint_axis_deviation_deg},
                                               {"joint_axes_s", m.time_joint_axes_s}};
      }
    } catch (const std::exception& e) {
      row["error"] = e.what();
    }
    rows.push_back(row);
    std::ofstream(argv[1]) << Json{{"sets", sets}, {"rows", rows}}.dump(2) << "\n";  // after every scene
  }
  return 0;
}
