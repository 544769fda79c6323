#include "common.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "masonry/generator/errors.h"
#include "masonry/generator/metrics.h"
#include "masonry/generator/scene.h"
#include "masonry/sim/recording_io.h"

namespace masonry::cli {

std::string scene_text(const std::string& path, const std::vector<std::string>& sets) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return gen::apply_overrides(ss.str(), sets, path);
}

sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly) {
  const std::string text = scene_text(path, sets);
  if (!sim::has_assembly(text)) throw InvalidInput(path + ": " + without_assembly);
  sim::AssemblyScene sc = sim::parse_assembly_scene(text, path);
  for (const auto& w : sc.warnings) std::cerr << path << ": warning: " << w << "\n";
  return sc;
}

void write_frames(gen::AtomicOutputDir& out, const sim::Assembly& a, const sim::Recording& rec) {
  const auto frames = sim::recording_png_frames(a, rec, 6);
  for (size_t k = 0; k < frames.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%02zu.png", k);
    out.write(name, frames[k]);
  }
}

nlohmann::ordered_json generated_form_report(const gen::GeneratedForm& g) {
  const auto& m = g.remesh.metrics;
  nlohmann::ordered_json hist = nlohmann::ordered_json::object();
  for (const auto& [deg, n] : m.face_degree_histogram) hist[std::to_string(deg)] = n;
  nlohmann::ordered_json sing = nlohmann::ordered_json::array();
  for (const auto& s : g.field.singularities)
    sing.push_back({{"index", s.index_quarters / 4.0}, {"x", s.position.x()}, {"y", s.position.y()}});
  nlohmann::ordered_json creases = nlohmann::ordered_json::array();
  for (const auto& c : g.creases.creases) {
    double len = 0;
    for (size_t i = 1; i < c.points.size(); ++i) len += (c.points[i] - c.points[i - 1]).norm();
    creases.push_back({{"points", c.points.size()}, {"length", len}, {"dihedral_deg", c.dihedral_deg}});
  }
  nlohmann::ordered_json r;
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

}  // namespace masonry::cli

namespace masonry::cli {

std::set<std::string> parse_formats(const std::string& list) {
  std::set<std::string> formats;
  std::stringstream ss(list);
  for (std::string f; std::getline(ss, f, ',');) {
    if (f != "stl" && f != "3mf" && f != "glb" && f != "obj")
      throw InvalidInput("--formats: unknown format \"" + f + "\" (stl, 3mf, glb, obj)");
    formats.insert(f);
  }
  return formats;
}

bool fit_failed(const FitStage& fit) {
  const std::string& st = fit.net.status;
  return st == "diverged" || st == "tension_required" || st == "not_reachable_in_compression" || !fit.net.self_supporting;
}

int stop_after_failed_fit(const FitStage& fit, const std::string& out_dir, const std::string& command) {
  nlohmann::ordered_json r = fit.report;
  r["command"] = command;
  r["blocks"] = nullptr;
  r["stopped_after"] = "fit";
  gen::AtomicOutputDir out(out_dir);
  if (fit.net.z.allFinite()) out.write("thrust.obj", gen::thrust_obj(fit.final_form, fit.net));
  out.write("form.svg", gen::form_svg(fit.final_form, fit.pf.topo, fit.net));
  out.write("force.svg", gen::force_svg(fit.final_form, fit.pf.topo, fit.net));
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  std::cerr << "[masonry " << command << "] stopped after the fit: status " << fit.net.status
            << (fit.net.self_supporting ? "" : ", not self-supporting") << " (figures in " << out_dir << "/report.json); no blocks\n";
  return kExitStrict;
}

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

BlocksStage blocks_stage(const gen::Scene& sc, const gen::HeightField& surface, const gen::TessellationOptions& options,
                         double print_scale, bool quiet, const std::string& tag) {
  auto log = [&](const std::string& s) {
    if (!quiet) std::cerr << "[masonry " << tag << "] " << s << "\n";
  };
  BlocksStage b;
  b.options = options;
  const auto& to = b.options;
  log("tessellating S (target " + (to.size > 0 ? "block size " + std::to_string(to.size) + " m" : std::to_string(to.count) + " blocks") +
      ", thickness " + std::to_string(to.thickness) + " m)");
  b.t = gen::tessellate(sc.domain, surface, sc.supports, to, sc.path + ": /blocks");
  const auto& t = b.t;
  const auto& m = t.metrics;
  if (m.invalid_solids > 0) {
    size_t k = 0;
    while (k < t.checks.size() && t.checks[k].ok() && t.info[k].mass.volume > 0) ++k;
    const auto& c = t.checks[std::min(k, t.checks.size() - 1)];
    const std::string why = !c.manifold ? "not manifold" : !c.closed ? "not closed" : !c.outward ? "inverted" : "self-intersecting";
    throw InvalidInput(sc.path + ": /blocks/thickness: " + std::to_string(m.invalid_solids) + " blocks are not valid solids (block " +
                       std::to_string(k) + " is " + why + ", " + std::to_string(t.info[k].polygon.size()) +
                       "-gon); lower the thickness or change the block count");
  }
  log(std::to_string(m.blocks) + " blocks (" + std::to_string(m.hexagons) + " hexagons), " + std::to_string(m.coloring_conflicts) +
      " colouring conflicts, longest sliding chain " + std::to_string(m.max_sliding_chain) + " (quads: " +
      std::to_string(m.max_sliding_chain_quads) + "), " + std::to_string(m.time_total_s) + " s");
  b.export_options.print_scale = print_scale;
  b.export_options.density_kg_m3 = sc.material.density_kg_m3;
  nlohmann::ordered_json hist = nlohmann::ordered_json::object();
  for (const auto& [k, n] : m.block_degree_histogram) hist[std::to_string(k)] = n;
  b.report = {{"blocks", m.blocks},
              {"hexagons", m.hexagons},
              {"block_degree_histogram", hist},
              {"quad_mesh_faces", m.quad_mesh_faces},
              {"quads", m.quads},
              {"removed_edges", m.removed_edges},
              {"coloring_conflicts", m.coloring_conflicts},
              {"removals_skipped", m.conflicts_kept},
              {"max_sliding_chain_blocks", m.max_sliding_chain},
              {"max_sliding_chain_quads", m.max_sliding_chain_quads},
              {"chain_breaks", m.chain_breaks},
              {"nonconvex_split", m.nonconvex_split},
              {"non_convex_blocks", m.non_convex_blocks},
              {"invalid_solids", m.invalid_solids},
              {"volume_sum_m3", m.volume_sum},
              {"shell_volume_m3", m.shell_volume},
              {"thickness_m", to.thickness},
              {"min_radius_of_curvature_m", m.min_radius_of_curvature},
              {"supports", t.supports.size()},
              {"print_scale", print_scale},
              {"timings", {{"quad_mesh_s", m.time_quad_mesh_s}, {"pattern_s", m.time_pattern_s}, {"solids_s", m.time_solids_s}}}};
  return b;
}

void write_block_outputs(gen::AtomicOutputDir& out, const gen::Scene& sc, const BlocksStage& b, const std::set<std::string>& formats) {
  const auto& t = b.t;
  const auto& eo = b.export_options;
  out.write("pattern.svg", gen::blocks_plan_svg(sc.domain, t));
  out.write("render.png", gen::blocks_render_png(t));
  out.write("parts.json", gen::parts_manifest_json(t, eo));
  out.write("parts.csv", gen::parts_manifest_csv(t, eo));
  if (formats.count("stl"))
    for (size_t k = 0; k < t.solids.size(); ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "stl/B%04d.stl", int(k));
      out.write(name, gen::block_stl(t.solids[k], eo.print_scale, name + 4));
    }
  if (formats.count("3mf")) out.write("kit.3mf", gen::kit_3mf(t, eo));
  if (formats.count("glb")) out.write("blocks.glb", gen::blocks_glb(t, eo));
  if (formats.count("obj")) out.write("blocks.obj", gen::blocks_obj(t));
}

}  // namespace masonry::cli
