#include "common.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "masonry/generator/errors.h"
#include "masonry/generator/scene.h"
#include "masonry/sim/recording_io.h"

namespace masonry::cli {

sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = gen::apply_overrides(ss.str(), sets, path);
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
