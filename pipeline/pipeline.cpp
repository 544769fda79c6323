#include "pipeline/pipeline.h"

#include <functional>
#include <future>
#include <mutex>
#include <optional>
#include <thread>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <fstream>
#include <iostream>
#include <sstream>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"
#include "generator/core/json_reader.h"
#include "generator/tna/metrics.h"
#include "sim/shell_physics.h"
#include "verify/kinematics.h"

namespace masonry::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(4);
  o << x;
  return o.str();
}

}  // namespace

namespace {
std::mutex stderr_lines;  // the static verdicts and Bullet log from two threads in run_target
}

void RunOptions::log(const std::string& line) const {
  if (quiet) return;
  const std::string l = "[masonry " + tag + "] " + line + "\n";
  const std::lock_guard<std::mutex> lock(stderr_lines);
  std::cerr << l;
}

void RunOptions::warn(const std::string& path, const std::vector<std::string>& warnings) const {
  const std::lock_guard<std::mutex> lock(stderr_lines);
  for (const auto& w : warnings) std::cerr << path << ": warning: " << w << "\n";
}

std::string scene_text(const std::string& path, const std::vector<std::string>& sets) {
  return gen::apply_overrides(read_input_file(path, "scene file", kMaxJsonFileBytes), sets, path);
}

FormStage run_form(gen::Scene scene, const RunOptions& ro) {
  if (!scene.generates_form())
    throw InvalidInput(scene.path +
                       ": /form_diagram: `masonry form` needs {\"generate\": {...}} (or --set form_diagram={\"generate\":{}})");
  ro.log("meshing the domain, field, remeshing (target " + std::to_string(scene.generate()->target_vertices) + " vertices)");
  FormStage f;
  f.pf = gen::build_form_diagram(scene);
  const gen::GeneratedForm& g = *f.pf.generated;
  ro.warn(scene.path, g.warnings);
  ro.log("domain mesh " + std::to_string(g.mesh.V.rows()) + " vertices; " + std::to_string(g.field.singularities.size()) +
         " singularities; Γ+ " + std::to_string(f.pf.form.vertices.rows()) + " vertices, " +
         std::to_string(f.pf.form.faces.size()) + " faces, " + std::to_string(f.pf.topo.edges.size()) + " unsupported edges");
  for (Eigen::Index v = 0; v < f.pf.form.vertices.rows(); ++v)
    f.heights.push_back(scene.target->height(f.pf.form.vertices(v, 0), f.pf.form.vertices(v, 1)));
  f.scene = std::move(scene);
  return f;
}

bool FitStage::failed() const { return !gen::gives_surface(net.status) || !net.self_supporting; }

namespace {
FitStage run_fit_once(gen::Scene scene, const FitOptions& fo, const RunOptions& ro);
}  // namespace

FitStage run_fit(gen::Scene scene, const FitOptions& fo, const RunOptions& ro) {
  if (!fo.retry) return run_fit_once(std::move(scene), fo, ro);
  struct Alternative {
    std::string name;
    std::function<void(gen::Scene&)> apply;
  };
  const std::vector<Alternative> alternatives = {
      {"scene", [](gen::Scene&) {}},
      {"grid", [](gen::Scene& s) {  // ~576 square cells over the domain's bounding box
         Eigen::Vector2d lo = s.domain.outer[0], hi = lo;
         for (const auto& p : s.domain.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
         const double aspect = (hi.x() - lo.x()) / std::max(hi.y() - lo.y(), 1e-300);
         const int nx = std::clamp(int(std::lround(std::sqrt(576.0 * aspect))), 2, 288);
         s.form = gen::GridSpec{nx, std::clamp(int(std::lround(576.0 / nx)), 2, 288), 0.0};
       }},
      {"fit.method=reciprocal", [](gen::Scene& s) { s.fit.method = gen::BestFitOptions::Method::Reciprocal; }},
  };
  std::optional<FitStage> first;
  std::string first_error;
  std::vector<std::pair<std::string, std::string>> attempts;
  for (const auto& alt : alternatives) {
    gen::Scene s = scene;
    alt.apply(s);
    if (alt.name != "scene") ro.log("retry: " + alt.name);
    try {
      FitStage f = run_fit_once(std::move(s), fo, ro);
      attempts.emplace_back(alt.name, gen::to_string(f.net.status) + std::string(f.failed() ? " (no surface)" : ""));
      if (!f.failed()) {
        f.alternative = alt.name;
        f.attempts = attempts;
        if (alt.name != "scene") ro.log("retry: used " + alt.name);
        return f;
      }
      if (!first) first.emplace(std::move(f));
    } catch (const InvalidInput& e) {
      if (alt.name == "scene") first_error = e.what();
      attempts.emplace_back(alt.name, std::string("error: ") + e.what());
    }
  }
  if (!first) throw InvalidInput(first_error + " (no alternative of --retry worked either)");
  first->attempts = attempts;
  return std::move(*first);
}

namespace {
FitStage run_fit_once(gen::Scene scene, const FitOptions& fo, const RunOptions& ro) {
  const auto t_start = Clock::now();
  FitStage f;
  auto t0 = Clock::now();
  f.pf = gen::build_form_diagram(scene);
  f.time_form_s = seconds_since(t0);
  ro.log("form diagram: " + std::to_string(f.pf.form.vertices.rows()) + " vertices, " + std::to_string(f.pf.topo.edges.size()) +
         " unsupported edges, " + std::to_string(f.pf.topo.chains.size()) + " open chains");
  gen::Progress progress = [&](const std::string& stage, int it, double v) {
    if (ro.quiet) return;
    if (stage == "reciprocal")
      std::cerr << "[masonry " << ro.tag << "] least-squares diagrams: " << it << " iterations, max angle " << v << " deg\n";
    else if (it % 25 == 0)
      std::cerr << "[masonry " << ro.tag << "] best fit: iteration " << it << ", f = " << v << " m^2\n";
  };
  f.net = gen::fit_thrust_network(f.pf.form, f.pf.topo, *scene.target, scene.fit, progress);
  const gen::ThrustNetwork& net = f.net;
  ro.log(std::string("status: ") + gen::to_string(net.status) + " after " + std::to_string(net.iterations) + " steps (" +
         net.stop_rule + ")");
  // Table 1 metrics
  t0 = Clock::now();
  f.final_form = f.pf.form;
  f.final_form.vertices = net.form;
  f.diagonal = gen::bounding_box_diagonal(net.form, net.z);
  f.max_relative_residual = gen::max_relative_residual(net.form, net.z, net.w, net.loads, f.pf.topo);
  const Eigen::VectorXd angles = gen::edge_angles_deg(net.form, net.dual, f.pf.topo);
  f.max_angle_deg = angles.maxCoeff();
  f.mean_angle_deg = angles.mean();
  const Eigen::VectorXd h = scene.target->heights(net.form);
  f.max_height_error = (net.z - h).cwiseAbs().maxCoeff() / f.diagonal;
  const Eigen::MatrixX3i T = gen::triangulate_faces(f.final_form, net.form);
  const int refine = fo.hausdorff_refine > 0 ? fo.hausdorff_refine : scene.hausdorff_refine.value_or(0);
  f.hausdorff_skipped = fo.skip_hausdorff || !scene.hausdorff;
  if (f.hausdorff_skipped) {
    f.hausdorff.distance = f.hausdorff.s_to_h = f.hausdorff.h_to_s = std::numeric_limits<double>::quiet_NaN();
  } else {
    try {
      f.hausdorff = gen::hausdorff_to_target(net.form, net.z, T, *scene.target, refine, scene.hausdorff_error);
    } catch (const InvalidInput& e) {
      throw InvalidInput(scene.path + ": " + e.what());
    }
  }
  f.time_metrics_s = seconds_since(t0);
  {
    char dh[96] = "skipped";
    if (!f.hausdorff_skipped)
      std::snprintf(dh, sizeof dh, "%.3g (%lld target triangles, %.2f s)", f.hausdorff.distance / f.diagonal,
                    f.hausdorff.target_triangles, f.time_metrics_s);
    char line[200];
    std::snprintf(line, sizeof line, "Err %.3g, max angle %.3g deg, d_H %s", f.max_relative_residual, f.max_angle_deg, dh);
    ro.log(line);
  }
  f.scene = std::move(scene);
  f.time_total_s = seconds_since(t_start);
  return f;
}
}  // namespace

std::shared_ptr<gen::HeightField> fitted_surface(const FitStage& fit) {
  try {
    return gen::thrust_surface_field(fit.final_form, fit.net.form, fit.net.z);
  } catch (const InvalidInput& e) {
    throw InvalidInput(fit.scene.path + ": the fitted surface is not a height field: " + e.what());
  }
}

double form_spacing(const FitStage& fit) {
  if (fit.pf.generated) return fit.pf.generated->remesh.metrics.spacing;
  return std::sqrt(std::abs(gen::signed_area(fit.scene.domain.outer)) / std::max<Eigen::Index>(1, fit.net.form.rows()));
}

BlocksStage run_blocks(const gen::Scene& sc, const gen::HeightField& surface, const gen::TessellationOptions& options,
                       double print_scale, const sim::SimulationSpec& spec, const RunOptions& ro,
                       const gen::PrintKitOptions& print) {
  BlocksStage b;
  b.options = options;
  const auto& to = b.options;
  ro.log("tessellating S (target " +
         (to.size > 0 ? "block size " + std::to_string(to.size) + " m" : std::to_string(to.count) + " blocks") + ", thickness " +
         std::to_string(to.thickness) + " m)");
  b.shell = gen::tessellate(sc.domain, surface, sc.supports, to, sc.path + ": /blocks");
  const auto& t = b.shell;
  const auto& m = t.metrics;
  if (m.invalid_solids > 0) {
    size_t k = 0;
    while (k < t.checks.size() && t.checks[k].ok() && t.info[k].mass.volume > 0) ++k;
    k = std::min(k, t.checks.size() - 1);
    const auto& c = t.checks[k];
    const std::string why = !c.manifold ? "not manifold" : !c.closed ? "not closed" : !c.outward ? "inverted" : "self-intersecting";
    throw InvalidInput(sc.path + ": /blocks/thickness: " + std::to_string(m.invalid_solids) + " blocks are not valid solids (block " +
                       std::to_string(k) + " is " + why + ", " + std::to_string(t.info[k].polygon.size()) +
                       "-gon); lower the thickness or change the block count");
  }
  b.abutments = sim::abutments(b.shell);
  ro.log(std::to_string(m.blocks) + " blocks (" + std::to_string(m.hexagons) + " hexagons), " +
         std::to_string(m.coloring_conflicts) + " colouring conflicts, longest sliding chain " +
         std::to_string(m.max_sliding_chain) + " (quads: " + std::to_string(m.max_sliding_chain_quads) + "), " +
         std::to_string(m.time_total_s) + " s");
  b.export_options.print_scale = print_scale;
  b.export_options.density_kg_m3 = sc.material.density_kg_m3;
  b.export_options.friction = spec.friction;
  b.export_options.fixed = sim::fixed_blocks(t, spec.supported_blocks == "fixed");
  b.export_options.collision_pieces = sim::collision_pieces(t);
  for (auto& pieces : b.export_options.collision_pieces)
    for (auto& piece : pieces)  // outward faces, as the simulation orients them
      if (gen::mass_properties(piece).volume < 0)
        for (auto& face : piece.faces) std::reverse(face.begin(), face.end());
  try {
    b.print_kit = gen::plan_print_kit(t, print_scale, print);
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": /blocks/print_scale or --bed: " + e.what());
  }
  int misfits = 0;
  for (const auto& p : b.print_kit.parts) misfits += !p.fits_bed;
  ro.log("print kit: " + std::to_string(b.print_kit.plates) + " plates of " + std::to_string(int(print.bed_mm.x())) + "x" +
         std::to_string(int(print.bed_mm.y())) + " mm" +
         (misfits ? ", " + std::to_string(misfits) + " parts larger than the bed (alone on a plate, fits_bed false)" : ""));
  return b;
}

namespace {

// The bodies of a generated shell as the scene's simulation settings place them (density,
// friction, supported blocks on abutments or fixed); fixed blocks as their collision pieces
// (Bullet) or as whole solids (the static verdicts). \throws InvalidInput naming /supports.
sim::GeneratedAssembly generated_bodies(const gen::Scene& sc, const BlocksStage& b, const sim::SimulationSpec& spec,
                                        bool fixed_as_pieces) {
  sim::GeneratedAssemblyOptions go;
  go.density_kg_m3 = sc.material.density_kg_m3;
  go.friction = spec.friction;
  go.fix_supported = spec.supported_blocks == "fixed";
  go.fixed_as_pieces = fixed_as_pieces;
  try {
    sim::GeneratedAssembly g = sim::assembly_from_tessellation(b.shell, go);
    g.assembly.name = sc.name;
    return g;
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": /supports: " + e.what());
  }
}

// simulation.load_block (a block id of parts.json, the shell) as an index of the dynamic blocks;
// -1 when the scene does not set it. \throws InvalidInput for a fixed or missing block.
int dynamic_load_block(const gen::Scene& sc, const BlocksStage& b, const sim::SimulationSpec& spec,
                       const sim::GeneratedAssembly& ga) {
  if (spec.load_block < 0) return -1;
  const auto& tb = ga.tessellation_block;
  const auto it = std::find(tb.begin(), tb.end(), spec.load_block);
  if (it == tb.end())
    throw InvalidInput(sc.path + ": /simulation/load_block: block " + std::to_string(spec.load_block) +
                       (spec.load_block < int(b.shell.solids.size())
                            ? " rests on a support (fixed)"
                            : " does not exist (" + std::to_string(b.shell.solids.size()) + " blocks)"));
  return int(it - tb.begin());
}

}  // namespace

namespace {

// Progress of a Bullet point-load run, once per simulated second: the stage, the simulated time
// against the protocol's longest course (gravity ramp, formwork, settle, the load ramp to its cap,
// aftermath), the rate (simulated seconds per wall second) and the remaining wall time that
// course would take at that rate (an upper bound: a collapse ends the ramp early).
std::function<void(const char*, double, double, double)> point_load_progress(const std::string& tag, const sim::SimSettings& s) {
  const double longest = s.gravity_ramp_s + s.formwork_lower_s + s.settle_s + s.max_load_factor / s.load_rate + s.aftermath_s;
  const auto start = std::chrono::steady_clock::now();
  return [tag, longest, start](const char* stage, double t, double factor, double d) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double speed = wall > 0 ? t / wall : 0.0;
    char what[64];
    if (std::string(stage) == "point load") std::snprintf(what, sizeof what, "point load %.3g x weight", factor);
    else std::snprintf(what, sizeof what, "%s", stage);
    char line[256];
    std::snprintf(line, sizeof line, "%s: simulated %.0f of <= %.0f s, %.2g s/s, ETA <= %.0f s, max displacement %.2g L", what, t,
                  longest, speed, speed > 0 ? std::max(0.0, longest - t) / speed : 0.0, d);
    std::cerr << "[masonry " << tag << "] " << line << "\n";
  };
}

}  // namespace

GeneratedSimulation run_generated_simulation(const gen::Scene& sc, const BlocksStage& b, sim::SimulationSpec spec,
                                             const RunOptions& ro) {
  GeneratedSimulation g;
  g.assembly = generated_bodies(sc, b, spec, true);
  const int load_block = dynamic_load_block(sc, b, spec, g.assembly);
  const auto& tb = g.assembly.tessellation_block;
  const auto& ga = g.assembly;
  ro.log("Bullet: " + std::to_string(ga.assembly.blocks.size()) + " dynamic blocks, " + std::to_string(ga.abutments) +
         " abutments (" + std::to_string(ga.mitred_abutment_ends) + " ends mitred), " + std::to_string(ga.fixed_springers) + " fixed springers, " + std::to_string(ga.compound_blocks) +
         " blocks as convex compounds, preset " + spec.settings.preset + ", friction " + fmt(spec.friction));
  if (!ro.quiet) spec.settings.progress = point_load_progress(ro.tag, spec.settings);
  try {
    g.startup_push_m = sim::startup_push(ga.assembly, spec.settings, 1);
    g.startup_push_50ms_m = sim::startup_push(ga.assembly, spec.settings,
                                              std::max(1, int(std::lround(0.05 / spec.settings.world.time_step_s))));
    ro.log("clean start: largest displacement with gravity off " + fmt(g.startup_push_m * 1e3) + " mm after one step, " +
           fmt(g.startup_push_50ms_m * 1e3) + " mm after 0.05 s");
    g.load = sim::run_point_load(ga.assembly, spec.settings, load_block, &g.recording);
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": /blocks: " + e.what());
  }
  const auto& lr = g.load;
  g.load_block = tb[size_t(lr.block)];
  ro.log(std::string("after formwork removal: ") + (lr.release.stable ? "stands" : "collapses") + " (max displacement " +
         fmt(lr.release.max_displacement) + " of the span)" +
         (lr.release.stable ? ", point load on block " + std::to_string(g.load_block) + ": collapse at " +
                                  fmt(lr.collapse_load_factor) + " x weight" + (lr.collapsed ? "" : " (cap reached, no collapse)")
                            : ""));
  for (int k : tb) g.dynamic_volume_m3 += b.shell.info[size_t(k)].mass.volume;
  spec.settings.progress = nullptr;
  g.spec = std::move(spec);
  return g;
}

// Load steps of the contact verdict's point-load search in `run` / `verify` on generated shells:
// with rigid abutments and no dilation, wedging makes the small-displacement model carry loads far
// above Bullet's (notes/static-verdicts.md), and each step costs seconds on a few hundred blocks.
constexpr int kStaticLoadSteps = 12;

// ": a, b, c …" (the first `n` of `ids`), or nothing when empty.
static std::string id_list(const std::vector<std::string>& ids, size_t n) {
  std::string out;
  for (size_t k = 0; k < std::min(n, ids.size()); ++k) out += (k ? ", " : ": ") + ids[k];
  return ids.size() > n ? out + " …" : out;
}

GeneratedStatic run_generated_static(const gen::Scene& sc, const BlocksStage& b, const sim::SimulationSpec& spec,
                                     const RunOptions& ro, const verify::RbeOptions& lp, int threads) {
  threads = std::max(1, threads);
  const auto t0 = std::chrono::steady_clock::now();
  GeneratedStatic g;
  try {
    g.assembly = generated_bodies(sc, b, spec, false);
    const auto& tb = g.assembly.tessellation_block;
    int load = dynamic_load_block(sc, b, spec, g.assembly);
    if (load < 0) load = g.assembly.assembly.load_block;
    g.load_block = tb[size_t(load)];
    g.interfaces = verify::find_interfaces(g.assembly.assembly);
    std::vector<int> touching(g.assembly.assembly.blocks.size(), 0);
    for (const auto& f : g.interfaces) {
      touching[size_t(f.a)]++;
      if (f.b >= 0) touching[size_t(f.b)]++;
    }
    for (size_t i = 0; i < touching.size(); ++i)
      if (touching[i] == 0) g.isolated_blocks.push_back(tb[i]);
    if (!g.isolated_blocks.empty())
      ro.warn(sc.path, {std::to_string(g.isolated_blocks.size()) + " blocks share no planar interface with anything (first: block " +
                        std::to_string(g.isolated_blocks[0]) + "): the static verdicts see them fall"});
    for (const auto& d : verify::drop_out_blocks(g.assembly.assembly, g.interfaces))
      if (d.joints > 0) g.drop_out_blocks.push_back({tb[size_t(d.block)], std::acos(std::clamp(-d.direction.z(), -1.0, 1.0)) * 180 / M_PI});
    std::stable_sort(g.drop_out_blocks.begin(), g.drop_out_blocks.end(),
                     [](const auto& p, const auto& q) { return p.angle_deg < q.angle_deg; });
    std::vector<std::string> steepest;
    for (const auto& d : g.drop_out_blocks) steepest.push_back(std::to_string(d.block) + " (" + std::to_string(int(std::lround(d.angle_deg))) + "°)");
    ro.log("static verdicts: " + std::to_string(g.interfaces.size()) + " interfaces, " +
           std::to_string(g.assembly.assembly.blocks.size()) + " blocks, " + std::to_string(g.drop_out_blocks.size()) +
           " of them can drop out of their joints (held by friction alone; steepest first" + id_list(steepest, 6) + ")");
    const auto& a = g.assembly.assembly;
    verify::RbeOptions down = lp, up = lp;
    down.gravity_sign = 1, up.gravity_sign = -1;
    g.lp = verify::solve_rbe(a, g.interfaces, verify::LoadPattern::None, -1, down);
    down.self_weight_feasible = g.lp.feasible;
    if (g.lp.feasible) g.lp_loaded = verify::solve_rbe(a, g.interfaces, verify::LoadPattern::PointLoad, load, down);
    g.lp_reversed = verify::solve_rbe(a, g.interfaces, verify::LoadPattern::None, -1, up);
    verify::ContactOptions co;
    co.max_load_steps = kStaticLoadSteps;
    if (!ro.quiet)
      co.progress = [&ro](const char* phase, double p, const char* outcome, int newton) {
        ro.log(std::string("contact: ") + phase + " " + fmt(p) + (std::string(phase) == "gravity" ? " g " : " W ") +
               outcome + " (" + std::to_string(newton) + " Newton steps)");
      };
    {
      verify::ContactOptions cup;
      cup.gravity_sign = -1;
      auto reversed = [&] { return verify::solve_contact(a, g.interfaces, verify::LoadPattern::None, -1, cup); };
      std::future<verify::ContactResult> rev;
      if (threads > 1) rev = std::async(std::launch::async, reversed);
      g.contact = verify::solve_contact(a, g.interfaces, verify::LoadPattern::PointLoad, load, co);
      g.contact_reversed = threads > 1 ? rev.get() : reversed();
    }
    g.sanity_failed = g.contact_reversed.stands;
    // friction margin: the smallest μ at which the contact model still stands under self-weight,
    // to μ/243 in five rounds of thirds, with the blocks that move first just below it. Each
    // round tries m1 < m2 inside (lo, hi): hi becomes the lowest of them that stands. m2 matters
    // only when m1 falls, so one thread solves m1 first and m2 only then; with two, both at once.
    // Either way the same answer.
    if (g.contact.stands && a.friction > 0) {
      const auto tm = std::chrono::steady_clock::now();
      auto solve_at = [&](double mu) {
        gen::BlockAssembly low = a;
        low.friction = mu;
        return verify::solve_contact(low, g.interfaces, verify::LoadPattern::None);
      };
      auto say = [&](int round, double mu, const verify::ContactResult& c) {
        ro.log("contact: friction margin " + std::to_string(round) + "/5: μ " + fmt(mu) + (c.stands ? " stands" : " falls") + " (" +
               std::to_string(c.newton_iterations) + " Newton steps, " + fmt(c.solve_s) + " s)");
      };
      double lo = 0, hi = a.friction;
      for (int round = 1; round <= 5; ++round) {
        const double m1 = lo + (hi - lo) / 3, m2 = lo + 2 * (hi - lo) / 3;
        std::future<verify::ContactResult> at_m2;
        if (threads > 1) at_m2 = std::async(std::launch::async, solve_at, m2);
        const verify::ContactResult c1 = solve_at(m1);
        say(round, m1, c1);
        if (c1.stands) {
          hi = m1;
          if (threads > 1) at_m2.wait();  // not needed
          continue;
        }
        lo = m1;
        g.friction_margin_blocks = c1.first_moving;
        const verify::ContactResult c2 = threads > 1 ? at_m2.get() : solve_at(m2);
        say(round, m2, c2);
        if (c2.stands) {
          hi = m2;
        } else {
          lo = m2;
          g.friction_margin_blocks = c2.first_moving;
        }
      }
      g.min_friction = hi;
      g.friction_margin_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tm).count();
      ro.log("contact: stands down to friction " + fmt(hi) + " (falls at " + fmt(lo) + ")");
    }
    // assembly block ids → shell block ids
    for (auto* ids : {&g.contact.first_moving, &g.contact.collapse_blocks, &g.contact_reversed.first_moving, &g.friction_margin_blocks})
      for (int& i : *ids) i = tb[size_t(i)];
  } catch (const InvalidInput& e) {
    g.error = e.what();
  }
  g.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!g.error.empty()) {
    ro.warn(sc.path, {"static verdicts not run: " + g.error});
  } else {
    ro.log(std::string("LP: ") + (g.lp.feasible ? "equilibrium, point-load factor " + fmt(g.lp_loaded.load_factor)
                                                  : "no equilibrium (tension needed " + fmt(g.lp.tension_needed) + " W)") +
           (g.lp_reversed.feasible ? " (also with gravity reversed: locked-in forces, no certificate)" : "") +
           "; contact: " + g.contact.status +
           (g.contact.stands ? ", point-load factor " + fmt(g.contact.load_factor) : "") + " (" + fmt(g.time_s) + " s)");
    if (g.sanity_failed) ro.warn(sc.path, {"contact verdict stands with gravity reversed: its verdicts are not to be trusted"});
  }
  return g;
}

TargetRun run_target(const std::string& text, const std::string& path, const RunOptions& ro, const FitOptions& fo,
                     const gen::PrintKitOptions& print) {
  std::vector<std::string> sim_warnings;
  sim::SimulationSpec spec = sim::parse_simulation(text, path, &sim_warnings);
  ro.warn(path, sim_warnings);
  // Generated shells have hundreds of joints: their settlement under the gravity ramp is
  // reported, the verdict is on motion after it (unless the scene says otherwise).
  if (!spec.verdict_after_ramp_set) spec.settings.verdict_after_ramp = true;
  gen::Scene scene = gen::parse_scene(text, path);
  ro.warn(path, scene.warnings);
  TargetRun r{run_fit(std::move(scene), fo, ro), false, std::nullopt, std::nullopt, std::nullopt};
  if (r.fit.failed()) {
    r.stopped_after_fit = true;
    return r;
  }
  const gen::Scene& sc = r.fit.scene;
  gen::TessellationOptions to = sc.blocks;
  to.form_spacing = form_spacing(r.fit);
  r.blocks = run_blocks(sc, *fitted_surface(r.fit), to, sc.print_scale, spec, ro, print);
  const auto t0 = Clock::now();
  r.verdicts_concurrent = ro.concurrent_verdicts && std::thread::hardware_concurrency() > 1;
  if (r.verdicts_concurrent) {
    // The statics read the blocks and the spec and write only their own result; Bullet gets its
    // own copy of the spec. An exception in either thread comes out of get() here.
    std::future<GeneratedStatic> statics = std::async(std::launch::async, [&, spec] {
      // Bullet has one core; the contact solves may use the others
      return run_generated_static(sc, *r.blocks, spec, ro, {}, int(std::thread::hardware_concurrency()) - 1);
    });
    try {
      r.simulation = run_generated_simulation(sc, *r.blocks, std::move(spec), ro);
    } catch (...) {
      statics.wait();  // it reads r.blocks: let it finish before the exception unwinds r
      throw;
    }
    r.statics = statics.get();
  } else {
    r.statics = run_generated_static(sc, *r.blocks, spec, ro, {}, int(std::thread::hardware_concurrency()));
    r.simulation = run_generated_simulation(sc, *r.blocks, std::move(spec), ro);
  }
  r.verdicts_wall_s = seconds_since(t0);
  return r;
}

sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly, const RunOptions& ro) {
  const std::string text = scene_text(path, sets);
  // parsed once here so that malformed or too deep JSON is reported as such, not as "no assembly"
  if (!parse_json(text, path).contains("assembly")) throw InvalidInput(path + ": " + without_assembly);
  sim::AssemblyScene sc = sim::parse_assembly_scene(text, path);
  ro.warn(path, sc.warnings);
  return sc;
}

AssemblyRun run_assembly(const sim::AssemblyScene& sc, const RunOptions& ro) {
  ro.log(sc.kind + ": " + std::to_string(sc.assembly.blocks.size()) + " blocks, preset " + sc.settings.preset);
  AssemblyRun r;
  try {
    r.load = sim::run_point_load(sc.assembly, sc.settings, sc.load_block, &r.recording);
    r.interfaces = verify::find_interfaces(sc.assembly);
    r.unloaded = verify::solve_rbe(sc.assembly, r.interfaces, verify::LoadPattern::None);
    verify::RbeOptions lo;
    lo.self_weight_feasible = r.unloaded.feasible;
    r.loaded = verify::solve_rbe(sc.assembly, r.interfaces, verify::LoadPattern::PointLoad, r.load.block, lo);
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": " + e.what());
  }
  ro.log(std::string("Bullet: ") + (r.load.release.stable ? "stands" : "collapses") + ", collapse load factor " +
         std::to_string(r.load.collapse_load_factor) + "; LP: " + (r.unloaded.feasible ? "equilibrium" : "no equilibrium") +
         ", load factor " + std::to_string(r.loaded.load_factor));
  return r;
}

Protocol parse_protocol(const std::string& name, const std::string& where) {
  if (name == "formwork") return Protocol::Formwork;
  if (name == "point-load") return Protocol::PointLoad;
  if (name == "tilt") return Protocol::Tilt;
  throw InvalidInput(where + " " + name + ": expected formwork, point-load or tilt");
}

const char* to_string(Protocol p) {
  switch (p) {
    case Protocol::Formwork: return "formwork";
    case Protocol::PointLoad: return "point-load";
    case Protocol::Tilt: return "tilt";
  }
  return "unknown";
}

SimulateStage run_simulate(const sim::AssemblyScene& sc, Protocol protocol, int block, bool record, const RunOptions& ro) {
  if (block >= static_cast<int>(sc.assembly.blocks.size()))
    throw InvalidInput(sc.path + ": --block " + std::to_string(block) + ": out of range");
  ro.log(sc.kind + ": " + std::to_string(sc.assembly.blocks.size()) + " blocks, protocol " + to_string(protocol) + ", preset " +
         sc.settings.preset + " (dt " + fmt(sc.settings.world.time_step_s) + " s, " +
         std::to_string(sc.settings.world.solver_iterations) + " iterations)");
  SimulateStage s;
  s.protocol = protocol;
  s.block = block;
  sim::Recording* rec = record ? &s.recording : nullptr;
  const auto t0 = Clock::now();
  try {
    switch (protocol) {
      case Protocol::Formwork: s.release = sim::run_formwork_removal(sc.assembly, sc.settings, rec); break;
      case Protocol::PointLoad:
        s.load = sim::run_point_load(sc.assembly, sc.settings, block, rec);
        s.release = s.load.release;
        break;
      case Protocol::Tilt:
        s.tilt = sim::run_tilt(sc.assembly, sc.settings, rec);
        s.release = s.tilt.release;
        break;
    }
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": " + e.what());
  }
  s.wall_s = seconds_since(t0);
  // the static verdict next to the dynamic one (independent check, milliseconds)
  try {
    const auto pattern = protocol == Protocol::Formwork    ? verify::LoadPattern::None
                         : protocol == Protocol::PointLoad ? verify::LoadPattern::PointLoad
                                                           : verify::LoadPattern::Horizontal;
    s.static_interfaces = verify::find_interfaces(sc.assembly);
    s.static_result = verify::solve_rbe(sc.assembly, s.static_interfaces, pattern, block >= 0 ? block : sc.assembly.load_block);
    s.static_load = protocol == Protocol::Formwork ? "none" : protocol == Protocol::PointLoad ? "point" : "tilt";
    s.static_ok = true;
  } catch (const std::exception& e) {
    s.static_error = std::string("static verifier: ") + e.what();
  }
  ro.log(std::string(s.release.stable ? "stable" : "collapsed") + ", max displacement " + fmt(s.release.max_displacement) +
         " of the span, " + fmt(s.wall_s) + " s wall");
  return s;
}

VerifyStage run_verify(const sim::AssemblyScene& sc, verify::LoadPattern pattern, int block, const verify::RbeOptions& options) {
  VerifyStage v;
  v.pattern = pattern;
  v.block = block;
  v.options = options;
  try {
    v.interfaces = verify::find_interfaces(sc.assembly);
    v.result = verify::solve_rbe(sc.assembly, v.interfaces, pattern, block, options);
    v.contact = verify::solve_contact(sc.assembly, v.interfaces, pattern, block);
    verify::ContactOptions up;
    up.gravity_sign = -1;
    v.contact_reversed_stands = verify::solve_contact(sc.assembly, v.interfaces, verify::LoadPattern::None, -1, up).stands;
  } catch (const InvalidInput& e) {
    throw InvalidInput(sc.path + ": " + e.what());
  }
  return v;
}

}  // namespace masonry::pipeline
