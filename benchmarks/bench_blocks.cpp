// Block tessellation report (paper §6): block count, pattern figures and tessellation time on
// every bundled target scene (generated form diagram → best fit → blocks), at 250 and 1,000
// target blocks. Writes OUTDIR/blocks.{md,json}. Usage: bench_blocks OUTDIR SCENES_DIR [--quick]
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/pipeline.h"

using namespace masonry::gen;
namespace pipeline = masonry::pipeline;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_blocks OUTDIR SCENES_DIR [--quick]\n";
    return 2;
  }
  const fs::path out = argv[1], scenes = argv[2];
  const int reps = (argc > 3 && std::string(argv[3]) == "--quick") ? 1 : 3;
  fs::create_directories(out);
  Json rows = Json::array();
  std::ostringstream md;
  md << "# Block tessellation (paper §6)\n\n"
     << "Generated form diagram (500 vertices) → best fit → blocks (thickness = material thickness). ShellBlocks time\n"
     << "= quad remesh of S + 2-RoSy field + 2-colouring + solids + CGAL validity checks; median of " << reps
     << " runs, 2-core machine. Paper: 5–69 s for 49–1,164 blocks. Goal: < 1 s for 1,000 blocks.\n\n"
     << "| scene | target | blocks | hexagons | other degrees | conflicts | skipped | sliding chain (blocks / quads) | non-convex | "
        "volume / shell | T_tess s (quad mesh / pattern / solids) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const char* name : {"default.json", "paraboloid.json", "dome.json", "fig6_heuristics.json"}) {
    std::cerr << "[bench_blocks] " << name << ": fit\n";
    const pipeline::RunOptions quiet{true, "bench_blocks"};
    const pipeline::FitStage fit =
        pipeline::run_fit(load_scene((scenes / name).string(), {"form_diagram={\"generate\":{}}"}), {}, quiet);
    const Scene& sc = fit.scene;
    const auto S = pipeline::fitted_surface(fit);
    for (int count : {250, 1000}) {
      std::cerr << "[bench_blocks] " << name << ": " << count << " blocks\n";
      TessellationOptions o = sc.blocks;
      o.count = count;
      o.size = 0;
      std::vector<double> tt;
      ShellBlocks t;
      for (int r = 0; r < reps; ++r) {
        t = pipeline::run_blocks(sc, *S, o, 1.0, masonry::sim::SimulationSpec{}, quiet).shell;
        tt.push_back(t.metrics.time_total_s);
      }
      std::sort(tt.begin(), tt.end());
      const auto& m = t.metrics;
      std::string other;
      for (const auto& [k, n] : m.block_degree_histogram)
        if (k != 6) {
          if (!other.empty()) other.push_back(' ');
          other.append(std::to_string(k)).push_back(':');
          other.append(std::to_string(n));
        }
      char buf[512];
      std::snprintf(buf, sizeof buf, "| %s | %d | %d | %d | %s | %d | %d | %d / %d | %d | %.4f | %.3f (%.3f / %.3f / %.3f) |\n", name,
                    count, m.blocks, m.hexagons, other.c_str(), m.coloring_conflicts, m.conflicts_kept, m.max_sliding_chain,
                    m.max_sliding_chain_quads, m.non_convex_blocks, m.volume_sum / m.shell_volume, tt[tt.size() / 2],
                    m.time_quad_mesh_s, m.time_pattern_s, m.time_solids_s);
      md << buf;
      rows.push_back({{"scene", name}, {"target_blocks", count}, {"blocks", m.blocks}, {"hexagons", m.hexagons},
                      {"coloring_conflicts", m.coloring_conflicts}, {"removals_skipped", m.conflicts_kept},
                      {"max_sliding_chain_blocks", m.max_sliding_chain}, {"max_sliding_chain_quads", m.max_sliding_chain_quads},
                      {"non_convex_blocks", m.non_convex_blocks}, {"invalid_solids", m.invalid_solids},
                      {"volume_ratio", m.volume_sum / m.shell_volume}, {"time_tessellation_s", tt[tt.size() / 2]},
                      {"time_quad_mesh_s", m.time_quad_mesh_s}, {"time_pattern_s", m.time_pattern_s},
                      {"time_solids_s", m.time_solids_s}});
    }
  }
  md << "\nConflicts: G edges whose ends got the same colour (odd cycles around singularities of Q or F); skipped:\n"
        "first-colour edges left in place (boundary, non-quad neighbour, or a removal that would not keep a simple block).\n"
        "Sliding chain: longest straight line of head joints starting on an open edge, in blocks (after staggering) and\n"
        "in quads (before); 0 where a scene has no open edge.\n";
  std::ofstream(out / "blocks.md") << md.str();
  std::ofstream(out / "blocks.json") << rows.dump(2) << "\n";
  std::cout << md.str();
  return 0;
}
