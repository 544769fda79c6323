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
//
// --contacts T[,T...] FILE.json: in each variant's first run, Bullet's contact points (position,
// normal, normal and friction force, μ) at the first samples at or after model times T [s]
// (diagnosis: which joints slide; FILE gets the variant's name before .json).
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
    std::cerr << "usage: bench_sim_scenes SCENE OUT.json [--repeats N] [--set KEY=VALUE] ... [--variant NAME KEY=VALUE,...] ... [--contacts T,... FILE.json]\n";
    return 2;
  }
  const std::string scene_path = argv[1], out_path = argv[2];
  int repeats = 1;
  std::vector<std::pair<std::string, std::vector<std::string>>> variants;
  std::vector<double> contact_times;
  std::string contacts_path;
  std::vector<std::string> scene_sets;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      scene_sets.push_back(argv[++i]);
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--contacts" && i + 2 < argc) {
      for (const auto& t : split(argv[++i], ',')) contact_times.push_back(std::stod(t));
      contacts_path = argv[++i];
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
        // raw contacts per requested time; bodies named by the assembly (the same for every dump)
        struct Dump {
          double t;
          std::string stage;
          std::vector<sim::World::Contact> contacts;
        };
        std::vector<Dump> dumps;
        std::vector<int> block_of, support_of;  // by body index, -1 otherwise
        double scale = 1;
        size_t next = 0;
        spec.settings.observer = nullptr;
        if (r == 0 && !contact_times.empty())
          spec.settings.observer = [&](const sim::SimSettings::Observation& o) {
            if (next >= contact_times.size() || o.model_time_s < contact_times[next]) return;
            if (block_of.empty()) {
              block_of.assign(size_t(o.world.num_bodies()), -1);
              support_of.assign(size_t(o.world.num_bodies()), -1);
              for (size_t b = 0; b < o.blocks.size(); ++b) block_of[o.blocks[b].index] = int(b);
              for (size_t k = 0; k < o.supports.size(); ++k) support_of[o.supports[k].index] = int(k);
              scale = o.scale;
            }
            dumps.push_back({o.model_time_s, o.stage, o.world.contacts()});
            while (next < contact_times.size() && o.model_time_s >= contact_times[next]) ++next;
          };
        const pipeline::GeneratedSimulation g = pipeline::run_generated_simulation(fit.scene, blocks, spec, q);
        if (!dumps.empty()) {
          const auto& as = g.assembly.assembly;
          auto body = [&](sim::BodyId id) -> Json {
            if (!id.valid()) return "ground";
            if (block_of[id.index] >= 0) return {{"block", as.block_id(size_t(block_of[id.index]))}};
            if (support_of[id.index] >= 0)
              return {{"support", support_of[id.index]}, {"model_block", as.support_id(size_t(support_of[id.index]))}};
            return "other";
          };
          auto vec = [](const Eigen::Vector3d& v, double k) { return Json::array({v.x() * k, v.y() * k, v.z() * k}); };
          const double len = 1 / scale, force = 1 / (scale * scale * scale);  // model units
          Json out = Json::array();
          for (const auto& d : dumps) {
            Json cs = Json::array();
            for (const auto& c : d.contacts)
              cs.push_back({{"a", body(c.a)},
                            {"b", body(c.b)},
                            {"point_on_b", vec(c.point_on_b, len)},
                            {"normal_on_b", vec(c.normal_on_b, 1)},
                            {"distance_m", c.distance_m * len},
                            {"normal_N", c.normal_N * force},
                            {"friction_N", vec(c.friction_N, force)},
                            {"mu", c.friction_coefficient}});
            out.push_back({{"model_time_s", d.t}, {"stage", d.stage}, {"contacts", cs}});
          }
          std::string path = contacts_path;
          const auto dot = path.rfind(".json");
          path = (dot == std::string::npos ? path : path.substr(0, dot)) + "_" + name + ".json";
          std::ofstream(path) << out.dump(1) << "\n";
          std::cerr << "[bench_sim_scenes] wrote " << path << "\n";
        }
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
