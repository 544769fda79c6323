// masonry fit SCENE.json --out DIR: form diagram -> least-squares diagrams -> best fit.
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "common.h"
#include "masonry/generator/errors.h"
#include "masonry/generator/metrics.h"
#include "masonry/generator/output.h"
#include "masonry/generator/scene.h"

namespace masonry::cli {
namespace {

using Json = nlohmann::ordered_json;
using namespace masonry::gen;

struct FitArgs {
  std::string scene;
  std::string out;
  std::vector<std::string> sets;
  bool quiet = false;
  bool strict = false;
  int hausdorff_refine = 8;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

Json nan_to_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

FitStage fit_stage(const std::string& scene_path, const std::vector<std::string>& sets, bool quiet,
                   int hausdorff_refine, const std::string& tag) {
  struct {
    const std::string& scene;
    const std::vector<std::string>& sets;
    bool quiet;
    int hausdorff_refine;
  } a{scene_path, sets, quiet, hausdorff_refine};
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry " << tag << "] " << s << "\n";
  };
  const auto t_start = std::chrono::steady_clock::now();
  Scene scene = load_scene(a.scene, a.sets);
  for (const auto& w : scene.warnings) std::cerr << a.scene << ": warning: " << w << "\n";
  auto t0 = std::chrono::steady_clock::now();
  PreparedForm pf = build_form_diagram(scene);
  const double t_form = seconds_since(t0);
  log("form diagram: " + std::to_string(pf.form.vertices.rows()) + " vertices, " +
      std::to_string(pf.topo.edges.size()) + " unsupported edges, " + std::to_string(pf.topo.chains.size()) +
      " open chains");
  Progress progress = [&](const std::string& stage, int it, double v) {
    if (a.quiet) return;
    if (stage == "reciprocal")
      std::cerr << "[masonry " << tag << "] least-squares diagrams: " << it << " iterations, max angle " << v << " deg\n";
    else if (it % 25 == 0)
      std::cerr << "[masonry " << tag << "] best fit: iteration " << it << ", f = " << v << " m^2\n";
  };
  ThrustNetwork net = fit_thrust_network(pf.form, pf.topo, *scene.target, scene.fit, progress);
  log("status: " + net.status + " after " + std::to_string(net.iterations) + " steps (" + net.stop_rule + ")");

  // Metrics (Table 1).
  t0 = std::chrono::steady_clock::now();
  FormDiagram final_form = pf.form;
  final_form.vertices = net.form;
  const double diag = bounding_box_diagonal(net.form, net.z);
  const double err = max_relative_residual(net.form, net.z, net.w, net.loads, pf.topo);
  const Eigen::VectorXd angles = edge_angles_deg(net.form, net.dual, pf.topo);
  const Eigen::VectorXd h = scene.target->heights(net.form);
  const double height_err = (net.z - h).cwiseAbs().maxCoeff() / diag;
  const Eigen::MatrixX3i T = triangulate_faces(final_form, net.form);
  const HausdorffResult hd = hausdorff_to_target(net.form, net.z, T, *scene.target, a.hausdorff_refine);
  const double t_metrics = seconds_since(t0);
  log("Err " + std::to_string(err) + ", max angle " + std::to_string(angles.maxCoeff()) + " deg, d_H " +
      std::to_string(hd.distance / diag));

  Json r;
  r["scene"] = scene.name;
  r["command"] = "fit";
  r["status"] = net.status;
  r["self_supporting"] = net.self_supporting;
  r["unsupported_edges"] = pf.topo.edges.size();
  r["vertices"] = pf.form.vertices.rows();
  r["unsupported_vertices"] = pf.topo.unsupported.size();
  r["faces"] = pf.form.faces.size();
  r["open_chains"] = pf.topo.chains.size();
  r["blocks"] = nullptr;
  r["max_relative_residual"] = nan_to_null(err);
  r["max_angle_deg"] = nan_to_null(angles.maxCoeff());
  r["mean_angle_deg"] = nan_to_null(angles.mean());
  r["hausdorff"] = nan_to_null(hd.distance / diag);
  r["hausdorff_s_to_h"] = nan_to_null(hd.s_to_h / diag);
  r["hausdorff_h_to_s"] = nan_to_null(hd.h_to_s / diag);
  r["hausdorff_error_bound"] = hd.error_bound / diag;
  r["max_height_error"] = nan_to_null(height_err);
  r["bounding_box_diagonal"] = diag;
  r["scale_r"] = net.scale_r;
  r["initial_scale_r"] = net.initial_scale_r;
  r["iterations"] = net.iterations;
  r["stop_rule"] = net.stop_rule;
  r["max_iterations"] = scene.fit.max_iterations;
  r["initial_energy"] = net.initial_energy;
  r["final_energy"] = net.final_energy;
  r["min_force_density"] = net.w.size() ? net.w.minCoeff() : 0.0;
  r["max_force_density"] = net.w.size() ? net.w.maxCoeff() : 0.0;
  r["load_model"] = scene.loads == LoadModel::Surface ? "surface" : "projected";
  r["load_iterations"] = net.load_iterations;
  r["total_load_N"] = net.loads.sum();
  r["reciprocal"] = {{"method", net.initial_reciprocal.method},
                     {"iterations", net.initial_reciprocal.iterations},
                     {"solves", net.initial_reciprocal.solves},
                     {"max_angle_deg", net.initial_reciprocal.max_angle_deg},
                     {"mean_angle_deg", net.initial_reciprocal.mean_angle_deg},
                     {"converged", net.initial_reciprocal.converged},
                     {"max_form_move", net.initial_reciprocal.max_form_move}};
  r["final_reciprocal"] = {{"method", net.final_reciprocal.method},
                           {"iterations", net.final_reciprocal.iterations},
                           {"max_angle_deg_before_projection", net.final_reciprocal.max_angle_deg},
                           {"projection_max_correction", net.exact.max_correction},
                           {"horizontal_residual", net.exact.horizontal_residual},
                           {"horizontal_residual_polished", net.exact.horizontal_residual_polished},
                           {"polish_move", net.exact.polish_move}};
  r["stable"] = nullptr;
  r["max_displacement"] = nullptr;
  r["collapse_load_factor"] = nullptr;
  r["time_form_diagram_s"] = t_form;
  r["time_best_fit_s"] = net.time_reciprocal_s + net.time_best_fit_s + net.time_finish_s;
  r["time_tessellation_s"] = nullptr;
  r["time_simulation_s"] = nullptr;
  r["timings"] = {{"reciprocal_s", net.time_reciprocal_s},
                  {"descent_s", net.time_best_fit_s},
                  {"finish_s", net.time_finish_s},
                  {"metrics_s", t_metrics},
                  {"total_s", seconds_since(t_start)}};
  if (pf.generated) r["form_diagram"] = generated_form_report(*pf.generated);
  r["warnings"] = scene.warnings;
  if (pf.generated)
    for (const auto& w : pf.generated->warnings) r["warnings"].push_back(w);

  return FitStage{std::move(scene), std::move(pf), std::move(net), std::move(final_form), std::move(r)};
}

namespace {

int run_fit(const FitArgs& a) {
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry fit] " << s << "\n";
  };
  FitStage fs = fit_stage(a.scene, a.sets, a.quiet, a.hausdorff_refine, "fit");
  const auto& net = fs.net;
  const auto& pf = fs.pf;
  const auto& final_form = fs.final_form;
  const auto& r = fs.report;
  AtomicOutputDir out(a.out);
  out.write("thrust.obj", thrust_obj(final_form, net));
  out.write("diagrams.json", diagrams_json(final_form, pf.topo, net));
  out.write("form.svg", form_svg(final_form, pf.topo, net));
  out.write("force.svg", force_svg(final_form, pf.topo, net));
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  log("wrote " + a.out + "/{report.json, thrust.obj, diagrams.json, form.svg, force.svg}");
  if (a.strict && (net.status != "converged" || !net.self_supporting)) return kExitStrict;
  return kExitOk;
}

}  // namespace

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InvalidInput& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const IoError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitIo;
  } catch (const SolverError& e) {
    std::cerr << "error: solver: " << e.what() << "\n";
    return kExitSolver;
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return kExitInternal;
  }
}

CLI::App* add_fit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit a self-supporting thrust network to the scene's target (paper §3-5)");
  cmd->add_option("scene", args->scene, "Scene file (JSON, see scenes/README.md)")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key: --set fit.max_angle_deg=0.001 (repeatable)");
  cmd->add_option("--hausdorff-refine", args->hausdorff_refine, "Target sampling: subdivisions per triangle")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->add_flag("--strict", args->strict, "Exit 6 unless the result is converged and self-supporting");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_fit(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
