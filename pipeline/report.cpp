#include "pipeline/report.h"

#include <cmath>
#include <cstdio>

namespace masonry::pipeline {
namespace {

Json nan_to_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

Json generated_form_report(const gen::GeneratedForm& g) {
  const auto& m = g.remesh.metrics;
  Json hist = Json::object();
  for (const auto& [deg, n] : m.face_degree_histogram) hist[std::to_string(deg)] = n;
  Json sing = Json::array();
  for (const auto& s : g.field.singularities)
    sing.push_back({{"index", s.index_quarters / 4.0}, {"x", s.position.x()}, {"y", s.position.y()}});
  Json creases = Json::array();
  for (const auto& c : g.creases.creases) {
    double len = 0;
    for (size_t i = 1; i < c.points.size(); ++i) len += (c.points[i] - c.points[i - 1]).norm();
    creases.push_back({{"points", c.points.size()}, {"length", len}, {"dihedral_deg", c.dihedral_deg}});
  }
  Json r;
  r["domain_mesh"] = {{"vertices", g.mesh.V.rows()},
                      {"triangles", g.mesh.F.rows()},
                      {"min_angle_deg", g.mesh.min_angle_deg},
                      {"size_bound", g.mesh.size_bound},
                      {"mean_edge_length", g.mesh.mean_edge_length},
                      {"constrained_edges", g.mesh.constrained_edges.size()}};
  r["heuristics"] = {{"hard_vertices", g.hard_vertices},
                     {"free_corners", g.constraints.free_corners},
                     {"anticlastic_vertices", g.anticlastic_vertices},
                     {"creases", creases},
                     {"crease_probe_sharp_edges", g.creases.probe_sharp_edges}};
  r["field"] = {{"singularities", g.field.singularities.size()},
                {"singularity_list", sing},
                {"index_sum", g.field.index_sum_quarters / 4.0},
                {"poincare_hopf_applicable", g.field.poincare_hopf_applicable},
                {"poincare_hopf_expected", g.field.expected_index_sum_quarters / 4.0},
                {"poincare_hopf_holds", g.field.poincare_hopf_holds},
                {"energy_complex_init", g.field.energy_total_complex},
                {"energy_miq", g.field.energy_total_miq},
                {"energy_smooth_complex_init", g.field.energy_smooth_complex},
                {"energy_smooth_miq", g.field.energy_smooth_miq}};
  r["graph"] = {{"vertices", m.vertices},
                {"faces", m.faces},
                {"edges", m.edges},
                {"quad_fraction", m.quad_fraction},
                {"face_degree_histogram", hist},
                {"irregular_vertices", m.irregular_vertices},
                {"alignment_mean_deg", m.alignment.mean_deg},
                {"alignment_p95_deg", m.alignment.p95_deg},
                {"alignment_max_deg", m.alignment.max_deg},
                {"min_corner_angle_deg", m.min_corner_angle_deg},
                {"min_edge_length_rel", m.min_edge_length_rel},
                {"crossings", m.crossings},
                {"streamlines", m.streamlines},
                {"spacing", m.spacing},
                {"attempts", m.attempts},
                {"dangling_removed", m.dangling_removed},
                {"faces_merged", m.faces_merged},
                {"t_junctions_relaxed", m.t_junctions_relaxed}};
  r["timings"] = {{"mesh_s", g.time_mesh_s},
                  {"heuristics_s", g.time_flow_s},
                  {"field_s", g.time_field_s},
                  {"remesh_s", g.time_remesh_s},
                  {"trace_s", m.time_trace_s},
                  {"arrangement_s", m.time_arrangement_s},
                  {"total_s", g.time_total_s}};
  r["warnings"] = g.warnings;
  return r;
}

Json form_report(const FormStage& f) {
  const gen::GeneratedForm& g = *f.pf.generated;
  Json r;
  r["scene"] = f.scene.name;
  r["command"] = "form";
  r["vertices"] = f.pf.form.vertices.rows();
  r["faces"] = f.pf.form.faces.size();
  r["unsupported_edges"] = f.pf.topo.edges.size();
  r["open_chains"] = f.pf.topo.chains.size();
  r["time_form_diagram_s"] = g.time_total_s;
  r["form_diagram"] = generated_form_report(g);
  r["warnings"] = f.scene.warnings;
  return r;
}

Json fit_report(const FitStage& f, const std::string& command) {
  Json r;
  r["scene"] = f.scene.name;
  r["command"] = command;
  r["status"] = gen::to_string(f.net.status);
  r["self_supporting"] = f.net.self_supporting;
  r["unsupported_edges"] = f.pf.topo.edges.size();
  r["vertices"] = f.pf.form.vertices.rows();
  r["unsupported_vertices"] = f.pf.topo.unsupported.size();
  r["faces"] = f.pf.form.faces.size();
  r["open_chains"] = f.pf.topo.chains.size();
  r["blocks"] = nullptr;
  r["max_relative_residual"] = nan_to_null(f.max_relative_residual);
  r["max_angle_deg"] = nan_to_null(f.max_angle_deg);
  r["mean_angle_deg"] = nan_to_null(f.mean_angle_deg);
  r["hausdorff"] = nan_to_null(f.hausdorff.distance / f.diagonal);
  r["hausdorff_s_to_h"] = nan_to_null(f.hausdorff.s_to_h / f.diagonal);
  r["hausdorff_h_to_s"] = nan_to_null(f.hausdorff.h_to_s / f.diagonal);
  r["hausdorff_error_bound"] = f.hausdorff.error_bound / f.diagonal;
  r["hausdorff_skipped"] = f.hausdorff_skipped;
  r["hausdorff_sampling_error"] = f.hausdorff.sampling_error / f.diagonal;
  r["hausdorff_target_triangles"] = f.hausdorff.target_triangles;
  r["hausdorff_max_refine"] = f.hausdorff.max_refine;
  r["max_height_error"] = nan_to_null(f.max_height_error);
  r["bounding_box_diagonal"] = f.diagonal;
  r["scale_r"] = f.net.scale_r;
  r["initial_scale_r"] = f.net.initial_scale_r;
  r["iterations"] = f.net.iterations;
  r["stop_rule"] = f.net.stop_rule;
  r["max_iterations"] = f.scene.fit.max_iterations;
  r["initial_energy"] = f.net.initial_energy;
  r["final_energy"] = f.net.final_energy;
  r["min_force_density"] = f.net.w.size() ? f.net.w.minCoeff() : 0.0;
  r["max_force_density"] = f.net.w.size() ? f.net.w.maxCoeff() : 0.0;
  r["load_model"] = f.scene.loads == gen::LoadModel::Surface ? "surface" : "projected";
  r["load_iterations"] = f.net.load_iterations;
  if (!f.attempts.empty()) {
    Json tries = Json::array();
    for (const auto& [alt, outcome] : f.attempts) tries.push_back({{"alternative", alt}, {"outcome", outcome}});
    r["retry"] = {{"used", f.failed() ? "none" : f.alternative}, {"attempts", tries}};
  } else if (f.failed()) {
    r["suggestion"] = "no surface with the scene's settings: `--retry` tries a grid form diagram of ~576 square cells "
                      "(--set 'form_diagram={\"grid\":{\"nx\":24,\"ny\":24}}' on a square plan), then --set fit.method=\"reciprocal\"";
  }
  r["fit_method"] = f.scene.fit.method == gen::BestFitOptions::Method::Equilibrium ? "equilibrium" : "reciprocal";
  r["load_mismatch"] = nan_to_null(f.net.load_mismatch);
  r["max_plan_move"] = nan_to_null(f.net.max_plan_move / f.diagonal);
  r["max_height_deviation"] = nan_to_null(f.net.max_height_deviation / f.diagonal);
  r["support_group_reaction"] = nan_to_null(f.net.support_group_reaction);
  r["gradient_norm"] = nan_to_null(f.net.gradient_norm);
  r["zero_force_edges"] = f.net.exact.zero_force_edges;
  r["total_load_N"] = f.net.loads.sum();
  r["reciprocal"] = {{"method", f.net.initial_reciprocal.method},
                     {"iterations", f.net.initial_reciprocal.iterations},
                     {"solves", f.net.initial_reciprocal.solves},
                     {"max_angle_deg", f.net.initial_reciprocal.max_angle_deg},
                     {"mean_angle_deg", f.net.initial_reciprocal.mean_angle_deg},
                     {"converged", f.net.initial_reciprocal.converged},
                     {"max_form_move", f.net.initial_reciprocal.max_form_move}};
  r["final_reciprocal"] = {{"method", f.net.final_reciprocal.method},
                           {"iterations", f.net.final_reciprocal.iterations},
                           {"max_angle_deg_before_projection", f.net.final_reciprocal.max_angle_deg},
                           {"projection_max_correction", f.net.exact.max_correction},
                           {"horizontal_residual", f.net.exact.horizontal_residual},
                           {"horizontal_residual_polished", f.net.exact.horizontal_residual_polished},
                           {"polish_move", f.net.exact.polish_move}};
  r["stable"] = nullptr;
  r["max_displacement"] = nullptr;
  r["collapse_load_factor"] = nullptr;
  r["time_form_diagram_s"] = f.time_form_s;
  r["time_best_fit_s"] = f.net.time_reciprocal_s + f.net.time_best_fit_s + f.net.time_finish_s;
  r["time_tessellation_s"] = nullptr;
  r["time_simulation_s"] = nullptr;
  r["timings"] = {{"reciprocal_s", f.net.time_reciprocal_s},
                  {"descent_s", f.net.time_best_fit_s},
                  {"finish_s", f.net.time_finish_s},
                  {"metrics_s", f.time_metrics_s},
                  {"total_s", f.time_total_s}};
  if (f.pf.generated) r["form_diagram"] = generated_form_report(*f.pf.generated);
  r["warnings"] = f.scene.warnings;
  if (f.pf.generated)
    for (const auto& w : f.pf.generated->warnings) r["warnings"].push_back(w);

  return r;
}

Json tessellation_report(const BlocksStage& b) {
  const auto& m = b.shell.metrics;
  Json hist = Json::object();
  for (const auto& [k, n] : m.block_degree_histogram) hist[std::to_string(k)] = n;
  return {{"blocks", m.blocks},
              {"hexagons", m.hexagons},
              {"block_degree_histogram", hist},
              {"quad_mesh_faces", m.quad_mesh_faces},
              {"quads", m.quads},
              {"removed_edges", m.removed_edges},
              {"coloring_conflicts", m.coloring_conflicts},
              {"removals_skipped", m.conflicts_kept},
              {"completion_merges", m.completion_merges},
              {"min_width_over_median", m.min_width_over_median},
              {"small_merges", m.small_merges},
              {"max_sliding_chain_blocks", m.max_sliding_chain},
              {"max_sliding_chain_quads", m.max_sliding_chain_quads},
              {"chain_breaks", m.chain_breaks},
              {"reflex_corners_moved", m.reflex_corners_moved},
              {"bent_joints_straightened", m.bent_joints_straightened},
              {"nonconvex_split", m.nonconvex_split},
              {"non_convex_blocks", m.non_convex_blocks},
              {"invalid_solids", m.invalid_solids},
              {"volume_sum_m3", m.volume_sum},
              {"shell_volume_m3", m.shell_volume},
              {"thickness_m", b.options.thickness},
              {"min_radius_of_curvature_m", m.min_radius_of_curvature},
              {"planar_joints", b.options.planar_joints},
              {"joint_twist_max", m.joint_twist_max},
              {"joint_twist_p95", m.joint_twist_p95},
              {"joint_axis_deviation_deg", m.joint_axis_deviation_deg},
              {"joint_lean_deg", m.joint_lean_deg},
              {"joint_lean_p95_deg", m.joint_lean_p95_deg},
              {"straight_corner_deg", b.options.straight_corner_deg},
              {"straight_corners", m.straight_corners},
              {"straight_folded", m.straight_folded},
              {"straight_fold_max", m.straight_fold_max},
              {"straight_shift_max_m", m.straight_shift_max},
              {"interior_blocks", m.interior_blocks},
              {"interior_hexagons", m.interior_hexagons},
              {"interior_area_max_over_median", m.interior_area_max_over_median},
              {"interior_area_min_over_median", m.interior_area_min_over_median},
              {"supports", b.abutments.size()},
              {"print_scale", b.export_options.print_scale},
              {"timings", {{"quad_mesh_s", m.time_quad_mesh_s}, {"pattern_s", m.time_pattern_s}, {"joint_axes_s", m.time_joint_axes_s}, {"solids_s", m.time_solids_s}}}};
}

Json blocks_report(Json r, const BlocksStage& b) {
  r["command"] = "blocks";
  r["blocks"] = b.shell.metrics.blocks;
  r["time_tessellation_s"] = b.shell.metrics.time_total_s;
  r["tessellation"] = tessellation_report(b);
  return r;
}

// The contact verdict of verify/contact.h as report keys (run, verify).
static Json contact_json(const verify::ContactResult& c) {
  return Json{{"status", c.status},
              {"diagnostic", c.diagnostic},
              {"stands", c.stands},
              {"gravity_reached", c.gravity_reached},
              {"max_displacement_rel", c.max_displacement_rel},
              {"first_moving_blocks", c.first_moving},
              {"load_status", c.load_status},
              {"load_factor", c.load_status == "not_run" ? Json(nullptr) : Json(c.load_factor)},
              {"collapse_blocks", c.collapse_blocks},
              {"contact_points", c.contact_points},
              {"open_contacts", c.open_contacts},
              {"sliding_contacts", c.sliding_contacts},
              {"newton_iterations", c.newton_iterations},
              {"time_s", c.solve_s}};
}

// The top-level static keys of a run or verify report on a target scene (null when the verdicts
// could not run).
void add_static_summary(Json& r, const GeneratedStatic& st) {
  const bool ran = st.error.empty();
  r["static_equilibrium"] = ran ? Json(st.lp.feasible) : Json(nullptr);
  r["static_load_factor"] = ran && st.lp.feasible ? Json(st.lp_loaded.load_factor) : Json(nullptr);
  r["static_tension_needed"] = ran ? Json(st.lp.tension_needed) : Json(nullptr);
  r["contact_stands"] = ran ? Json(st.contact.stands) : Json(nullptr);
  r["contact_load_factor"] = ran && st.contact.stands ? Json(st.contact.load_factor) : Json(nullptr);
  r["static"] = static_report(st);
}

static Json drop_out_json(const std::vector<GeneratedStatic::DropOut>& d) {
  Json a = Json::array();
  for (const auto& x : d) a.push_back({{"block", x.block}, {"angle_from_vertical_deg", x.angle_deg}});
  return a;
}

Json static_report(const GeneratedStatic& st) {
  if (!st.error.empty()) return {{"error", st.error}};
  return {{"interfaces", st.interfaces.size()},
          {"isolated_blocks", st.isolated_blocks},
          {"drop_out_blocks", drop_out_json(st.drop_out_blocks)},
          {"load_block", st.load_block},
          {"lp",
           {{"status", st.lp.status},
            {"feasible", st.lp.feasible},
            {"tension_needed", st.lp.tension_needed},
            {"load_factor", st.lp.feasible ? Json(st.lp_loaded.load_factor) : Json(nullptr)},
            {"load_status", st.lp.feasible ? Json(st.lp_loaded.status) : Json(nullptr)},
            {"reversed_gravity_feasible", st.lp_reversed.feasible},
            {"certifies", st.lp.feasible && !st.lp_reversed.feasible},
            {"variables", st.lp.variables},
            {"solver", st.lp.solver},
            {"iterations", st.lp.iterations + st.lp_loaded.iterations + st.lp_reversed.iterations},
            {"time_s", st.lp.solve_s + st.lp_loaded.solve_s + st.lp_reversed.solve_s}}},
          {"contact", contact_json(st.contact)},
          {"min_friction", st.min_friction >= 0 ? Json(st.min_friction) : Json(nullptr)},
          {"friction_margin_blocks", st.friction_margin_blocks},
          {"min_friction_time_s", st.friction_margin_s},
          {"contact_reversed_gravity", contact_json(st.contact_reversed)},
          {"sanity", st.sanity_failed ? "failed: the contact verdict stands with gravity reversed" : "ok"},
          {"time_s", st.time_s}};
}

Json run_report(const FitStage& fit, const BlocksStage& b, const GeneratedStatic& st, const GeneratedSimulation& g,
                std::optional<double> verdicts_wall_s) {
  Json r = fit_report(fit, "run");
  r["command"] = "run";
  r["blocks"] = b.shell.metrics.blocks;
  r["time_tessellation_s"] = b.shell.metrics.time_total_s;
  r["time_simulation_s"] = g.load.wall_s;
  r["stable"] = g.load.release.stable;
  r["max_displacement"] = g.load.release.max_displacement;
  r["collapse_load_factor"] = g.load.release.stable ? Json(g.load.collapse_load_factor) : Json(0.0);
  r["collapsed_under_load"] = g.load.collapsed;
  r["load_block"] = g.load_block;
  r["collapse_load_N"] = g.load.collapse_load_N;
  r["critical_tilt_factor"] = nullptr;
  add_static_summary(r, st);
  r["tessellation"] = tessellation_report(b);
  r["simulation"] = {{"preset", g.spec.settings.preset},
                     {"friction", g.spec.friction},
                     {"time_step_s", g.spec.settings.world.time_step_s},
                     {"solver_iterations", g.spec.settings.world.solver_iterations},
                     {"supported_blocks", g.spec.supported_blocks},
                     {"dynamic_blocks", g.assembly.assembly.blocks.size()},
                     {"dynamic_volume_m3", g.dynamic_volume_m3},
                     {"abutments", g.assembly.abutments},
                     {"mitred_abutment_ends", g.assembly.mitred_abutment_ends},
                     {"fixed_springers", g.assembly.fixed_springers},
                     {"max_concavity", g.assembly.max_concavity},
                     {"compound_blocks", g.assembly.compound_blocks},
                     {"collision_pieces", g.assembly.collision_pieces},
                     {"characteristic_length_m", g.assembly.assembly.characteristic_length_m},
                     {"span_m", g.assembly.assembly.span_m},
                     {"total_weight_N", g.load.release.total_weight_N},
                     {"verdict_after_ramp", g.spec.settings.verdict_after_ramp},
                     {"ramp_settlement", g.load.release.ramp_settlement},
                     {"startup_push_m", g.startup_push_m},
                     {"startup_push_50ms_m", g.startup_push_50ms_m},
                     {"release_max_rotation_deg", g.load.release.max_rotation_deg},
                     {"release_blocks_fallen", g.load.release.blocks_fallen},
                     {"release_time_to_failure_s", g.load.release.time_to_failure_s},
                     {"simulated_time_s", g.load.release.simulated_s},
                     {"release_wall_s", g.load.release.wall_s},
                     {"state_hash", std::to_string(g.load.release.state_hash)}};
  // statics and Bullet side by side: their wall time together, not the sum
  r["time_verdicts_wall_s"] = verdicts_wall_s ? Json(*verdicts_wall_s) : Json(nullptr);
  r["time_total_s"] = r.value("time_form_diagram_s", 0.0) + r.value("time_best_fit_s", 0.0) + b.shell.metrics.time_total_s +
                      (verdicts_wall_s ? *verdicts_wall_s : st.time_s + g.load.wall_s);
  r["time_static_s"] = st.time_s;
  return r;
}

Json assembly_run_report(const sim::AssemblyScene& sc, const AssemblyRun& r) {
  Json j;
  j["scene"] = sc.name;
  j["command"] = "run";
  j["assembly"] = sc.kind;
  j["blocks"] = sc.assembly.blocks.size();
  j["unsupported_edges"] = nullptr;
  j["time_form_diagram_s"] = nullptr;
  j["time_best_fit_s"] = nullptr;
  j["time_tessellation_s"] = nullptr;
  j["time_simulation_s"] = r.load.wall_s;
  j["stable"] = r.load.release.stable;
  j["max_displacement"] = r.load.release.max_displacement;
  j["collapse_load_factor"] = r.load.release.stable ? Json(r.load.collapse_load_factor) : Json(0.0);
  j["load_block"] = r.load.block;
  j["critical_tilt_factor"] = nullptr;
  j["static_equilibrium"] = r.unloaded.feasible;
  j["static_load_factor"] = r.unloaded.feasible ? Json(r.loaded.load_factor) : Json(0.0);
  j["static_hinges_at_collapse"] = r.loaded.hinges;
  j["time_verify_s"] = r.unloaded.solve_s + r.loaded.solve_s;
  j["verdicts_agree"] = r.unloaded.feasible == r.load.release.stable;
  j["simulated_time_s"] = r.load.release.simulated_s;
  j["preset"] = sc.settings.preset;
  j["warnings"] = sc.warnings;
  return j;
}

Json stability_json(const sim::StabilityReport& r) {
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.state_hash));
  return {{"stable", r.stable},
          {"max_displacement", r.max_displacement},
          {"mean_displacement", r.mean_displacement},
          {"max_rotation_deg", r.max_rotation_deg},
          {"residual_kinetic_energy_J", r.residual_kinetic_energy_J},
          {"blocks_fallen", r.blocks_fallen},
          {"time_to_failure_s", r.time_to_failure_s >= 0 ? Json(r.time_to_failure_s) : Json(nullptr)},
          {"simulated_time_s", r.simulated_s},
          {"wall_time_s", r.wall_s},
          {"simulation_scale", r.scale},
          {"state_hash", hash}};
}

Json simulate_report(const sim::AssemblyScene& sc, const SimulateStage& s) {
  Json r;
  r["scene"] = sc.name;
  r["command"] = "simulate";
  r["assembly"] = sc.kind;
  r["protocol"] = to_string(s.protocol);
  r["preset"] = sc.settings.preset;
  r["blocks"] = sc.assembly.blocks.size();
  r["stable"] = s.release.stable;
  r["max_displacement"] = s.release.max_displacement;
  switch (s.protocol) {
    case Protocol::Formwork:
      r["collapse_load_factor"] = nullptr;
      r["critical_tilt_factor"] = nullptr;
      break;
    case Protocol::PointLoad:
      r["load_block"] = s.load.block;
      r["collapse_load_factor"] = s.load.collapse_load_factor;
      r["collapse_load_N"] = s.load.collapse_load_N;
      r["collapsed_under_load"] = s.load.collapsed;
      r["critical_tilt_factor"] = nullptr;
      break;
    case Protocol::Tilt:
      r["collapse_load_factor"] = nullptr;
      r["critical_tilt_factor"] = s.tilt.critical_tilt_factor;
      r["collapsed_under_tilt"] = s.tilt.collapsed;
      break;
  }
  r["release"] = stability_json(s.release);
  r["total_weight_N"] = s.release.total_weight_N;
  r["time_simulation_s"] = s.wall_s;
  std::vector<std::string> warnings = sc.warnings;
  if (s.static_ok) {
    r["static_equilibrium"] = s.static_result.feasible;
    r["static_load_factor"] = s.protocol == Protocol::Formwork ? Json(nullptr) : Json(s.static_result.load_factor);
    r["static_status"] = s.static_result.status;
    r["time_verify_s"] = s.static_result.solve_s;
  } else {
    r["static_equilibrium"] = nullptr;
    r["static_load_factor"] = nullptr;
    warnings.push_back(s.static_error);
  }
  r["settings"] = {{"time_step_s", sc.settings.world.time_step_s},
                   {"solver_iterations", sc.settings.world.solver_iterations},
                   {"friction", sc.assembly.friction},
                   {"margin_m", sc.settings.world.margin_m},
                   {"friction_anchors", sc.settings.world.friction_anchors},
                   {"sleeping", sc.settings.world.sleeping},
                   {"gravity_ramp_s", sc.settings.gravity_ramp_s},
                   {"settle_s", sc.settings.settle_s},
                   {"collapse_displacement", sc.settings.collapse_displacement}};
  r["warnings"] = warnings;
  return r;
}

Json verify_report(const sim::AssemblyScene& sc, const VerifyStage& v, const std::string& load) {
  Json j;
  j["scene"] = sc.name;
  j["command"] = "verify";
  j["assembly"] = sc.kind;
  j["blocks"] = sc.assembly.blocks.size();
  j["interfaces"] = v.interfaces.size();
  j["load"] = load;
  j["status"] = v.result.status;
  j["static_equilibrium"] = v.result.feasible;
  j["static_load_factor"] = v.pattern == verify::LoadPattern::None ? Json(nullptr) : Json(v.result.load_factor);
  j["tension_needed"] = std::isfinite(v.result.tension_needed) ? Json(v.result.tension_needed) : Json(nullptr);
  if (!v.result.note.empty()) j["note"] = v.result.note;
  j["hinges"] = v.result.hinges;
  j["sliding"] = v.result.sliding;
  j["friction"] = sc.assembly.friction;
  j["pyramid_sides"] = v.options.pyramid_sides;
  j["variables"] = v.result.variables;
  j["constraints"] = v.result.constraints;
  j["lp_solver"] = v.result.solver;
  j["lp_iterations"] = v.result.iterations;
  j["total_weight_N"] = v.result.total_weight_N;
  j["time_verify_s"] = v.result.solve_s;
  j["contact"] = contact_json(v.contact);
  j["contact_stands"] = v.contact.stands;
  j["contact_load_factor"] = v.contact.load_status == "not_run" ? Json(nullptr) : Json(v.contact.load_factor);
  j["sanity"] = v.contact_reversed_stands ? "failed: the contact verdict stands with gravity reversed" : "ok";
  Json per = Json::array();
  for (size_t i = 0; i < v.interfaces.size(); ++i) {
    const auto& F = v.result.forces[i];
    per.push_back({{"a", v.interfaces[i].a},
                   {"b", v.interfaces[i].b},
                   {"area", v.interfaces[i].area},
                   {"normal_N", F.normal_N},
                   {"resultant_N", {F.resultant.x(), F.resultant.y(), F.resultant.z()}},
                   {"centre_of_pressure", {F.centre_of_pressure.x(), F.centre_of_pressure.y(), F.centre_of_pressure.z()}},
                   {"eccentricity", F.eccentricity},
                   {"hinge", F.hinge},
                   {"sliding", F.sliding}});
  }
  j["interface_forces"] = v.result.forces_valid ? per : Json(nullptr);
  return j;
}

}  // namespace masonry::pipeline
