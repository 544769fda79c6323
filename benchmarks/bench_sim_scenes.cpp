// Bullet on generated shells, speed against verdict: the scene's fit and blocks are built once,
// then the point-load protocol (`masonry run`'s simulation) runs for each variant of the
// simulation settings (scene keys under /simulation, as `--set simulation.KEY=VALUE`), `repeats`
// times; per variant: wall time (median), CPU time, simulated time, the release verdict and the
// collapse load factor.
//
//   bench_sim_scenes SCENE OUT.json [--repeats N] [--set KEY=VALUE] ... [--variant NAME KEY=VALUE[,KEY=VALUE...]] ...
//
// Without --variant one variant "default" (the scene's own settings) runs. --set changes the
// scene itself (any key, as `masonry run --set`; e.g. blocks.straight_corner_deg=0), for the fit,
// the blocks and every variant.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "generator/core/errors.h"
#include "pipeline/pipeline.h"

using namespace masonry;
using Json = nlohmann::ordered_json;

namespace {

double cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_sim_scenes SCENE OUT.json [--repeats N] [--set KEY=VALUE] ... [--variant NAME KEY=VALUE,...] ...\n";
    return 2;
  }
  const std::string scene_path = argv[1], out_path = argv[2];
  int repeats = 1;
  std::vector<std::pair<std::string, std::vector<std::string>>> variants;
  std::vector<std::string> scene_sets;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      scene_sets.push_back(argv[++i]);
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--variant" && i + 2 < argc) {
      std::vector<std::string> sets;
      for (const auto& kv : split(argv[i + 2], ',')) sets.push_back("simulation." + kv);
      variants.emplace_back(argv[i + 1], sets);
      i += 2;
    } else {
      std::cerr << "bench_sim_scenes: unknown argument " << a << "\n";
      return 2;
    }
  }
  if (variants.empty()) variants.emplace_back("default", std::vector<std::string>{});
  try {
    pipeline::RunOptions ro;
    ro.tag = "bench_sim_scenes";
    const std::string text = pipeline::scene_text(scene_path, scene_sets);
    sim::SimulationSpec base = sim::parse_simulation(text, scene_path);
    gen::Scene scene = gen::parse_scene(text, scene_path);
    pipeline::FitStage fit = pipeline::run_fit(std::move(scene), {}, ro);
    if (fit.failed()) throw SolverError(scene_path + ": the fit gave no surface");
    gen::TessellationOptions to = fit.scene.blocks;
    to.form_spacing = pipeline::form_spacing(fit);
    const pipeline::BlocksStage blocks =
        pipeline::run_blocks(fit.scene, *pipeline::fitted_surface(fit), to, fit.scene.print_scale, base, ro);
    Json rows = Json::array();
    for (const auto& [name, sets] : variants) {
      std::vector<std::string> all = scene_sets;
      all.insert(all.end(), sets.begin(), sets.end());
      sim::SimulationSpec spec = sim::parse_simulation(pipeline::scene_text(scene_path, all), scene_path);
      if (!spec.verdict_after_ramp_set) spec.settings.verdict_after_ramp = true;  // as run_target
      std::vector<double> wall, cpu;
      Json row;
      for (int r = 0; r < repeats; ++r) {
        pipeline::RunOptions q;
        q.quiet = true;
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_s();
        const pipeline::GeneratedSimulation g = pipeline::run_generated_simulation(fit.scene, blocks, spec, q);
        cpu.push_back(cpu_s() - c0);
        wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        row = {{"variant", name},
               {"sets", sets},
               {"blocks", g.assembly.assembly.blocks.size()},
               {"compound_blocks", g.assembly.compound_blocks},
               {"collision_pieces", g.assembly.collision_pieces},
               {"stands", g.load.release.stable},
               {"release_max_displacement", g.load.release.max_displacement},
               {"collapse_load_factor", g.load.collapse_load_factor},
               {"collapsed", g.load.collapsed},
               {"simulated_s", g.load.release.simulated_s},
               {"startup_push_mm", g.startup_push_m * 1e3},
               {"release_state_hash", std::to_string(g.load.release.state_hash)},
               {"release_sat_tests",
                {{"full", g.load.release.sat_tests.full},
                 {"reused", g.load.release.sat_tests.reused},
                 {"apart", g.load.release.sat_tests.apart},
                 {"apart_bounded", g.load.release.sat_tests.apart_bounded}}}};
        std::cerr << "[bench_sim_scenes] " << name << " run " << r + 1 << "/" << repeats << ": " << wall.back()
                  << " s wall, stands " << g.load.release.stable << ", collapse load factor "
                  << g.load.collapse_load_factor << "\n";
      }
      std::sort(wall.begin(), wall.end());
      std::sort(cpu.begin(), cpu.end());
      row["wall_s_median"] = wall[wall.size() / 2];
      row["cpu_s_median"] = cpu[cpu.size() / 2];
      row["repeats"] = repeats;
      rows.push_back(row);
    }
    Json out = {{"scene", scene_path}, {"sets", scene_sets}, {"rows", rows}};
    std::ofstream(out_path) << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench_sim_scenes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
