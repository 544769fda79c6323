// masonry blocks SCENE.json --out DIR: form diagram → best fit → staggered blocks (paper §6) →
// exports for 3D printing (STL per block, parts manifest, 3MF kit) and game engines (GLB), OBJ,
// the pattern in plan (SVG) and a render (PNG).
#include <chrono>
#include <fstream>
#include <optional>
#include <iostream>
#include <set>
#include <sstream>

#include "commands.h"
#include "common.h"
#include "masonry/generator/errors.h"
#include "masonry/generator/export.h"
#include "masonry/generator/metrics.h"
#include "masonry/generator/output.h"

namespace masonry::cli {
namespace {

using namespace masonry::gen;

struct BlocksArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  double thickness = 0, size = 0, print_scale = 0;
  int count = 0;
  std::string formats = "stl,3mf,glb,obj";
  std::string fit_from;
  bool quiet = false;
};

int run_blocks(const BlocksArgs& a) {
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry blocks] " << s << "\n";
  };
  std::set<std::string> formats;
  {
    std::stringstream ss(a.formats);
    for (std::string f; std::getline(ss, f, ',');) {
      if (f != "stl" && f != "3mf" && f != "glb" && f != "obj")
        throw InvalidInput("--formats: unknown format \"" + f + "\" (stl, 3mf, glb, obj)");
      formats.insert(f);
    }
  }
  // The surface S: a fresh fit, or the thrust.obj of a previous `masonry fit` / `blocks` run.
  std::optional<FitStage> fit;
  Scene reused;
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i T;
  nlohmann::ordered_json previous_report;
  if (a.fit_from.empty()) {
    fit.emplace(fit_stage(a.scene, a.sets, a.quiet, 8, "blocks"));
  } else {
    reused = load_scene(a.scene, a.sets);
    const LoadedMesh m = load_mesh(a.fit_from + "/thrust.obj", "--fit-from " + a.fit_from);
    V = m.V;
    T = m.F;
    std::ifstream in(a.fit_from + "/report.json");
    if (in) previous_report = nlohmann::ordered_json::parse(in, nullptr, false);
    log("reusing the fitted surface of " + a.fit_from + " (" + std::to_string(V.rows()) + " vertices)");
  }
  const Scene& sc = fit ? fit->scene : reused;
  TessellationOptions to = sc.blocks;
  if (a.thickness != 0) to.thickness = a.thickness;
  if (a.count > 0) to.count = a.count, to.size = 0;
  if (a.size > 0) to.size = a.size;
  const double print_scale = a.print_scale > 0 ? a.print_scale : sc.print_scale;
  to.form_spacing = fit && fit->pf.generated ? fit->pf.generated->remesh.metrics.spacing
                                             : std::sqrt(std::abs(signed_area(sc.domain.outer)) / std::max<Eigen::Index>(1, fit ? fit->net.form.rows() : V.rows()));
  std::shared_ptr<HeightField> S;
  try {
    S = fit ? thrust_surface_field(fit->final_form, fit->net.form, fit->net.z) : make_mesh_field(V, T);
  } catch (const InvalidInput& e) {
    throw InvalidInput(a.scene + ": the fitted surface is not a height field: " + e.what());
  }
  log("tessellating S (target " + (to.size > 0 ? "block size " + std::to_string(to.size) + " m" : std::to_string(to.count) + " blocks") +
      ", thickness " + std::to_string(to.thickness) + " m)");
  const Tessellation t = tessellate(sc.domain, *S, sc.supports, to, a.scene + ": /blocks");
  const auto& m = t.metrics;
  if (m.invalid_solids > 0) {
    size_t b = 0;
    while (b < t.checks.size() && t.checks[b].ok() && t.info[b].mass.volume > 0) ++b;
    const auto& c = t.checks[std::min(b, t.checks.size() - 1)];
    const std::string why = !c.manifold ? "not manifold" : !c.closed ? "not closed" : !c.outward ? "inverted" : "self-intersecting";
    throw InvalidInput(a.scene + ": /blocks/thickness: " + std::to_string(m.invalid_solids) + " blocks are not valid solids (block " +
                       std::to_string(b) + " is " + why + ", " + std::to_string(t.info[b].polygon.size()) +
                       "-gon); lower the thickness or change the block count");
  }
  log(std::to_string(m.blocks) + " blocks (" + std::to_string(m.hexagons) + " hexagons), " + std::to_string(m.coloring_conflicts) +
      " colouring conflicts, longest sliding chain " + std::to_string(m.max_sliding_chain) + " (quads: " +
      std::to_string(m.max_sliding_chain_quads) + "), " + std::to_string(m.time_total_s) + " s");
  ExportOptions eo;
  eo.print_scale = print_scale;
  eo.density_kg_m3 = sc.material.density_kg_m3;
  nlohmann::ordered_json r = fit ? fit->report : (previous_report.is_object() ? previous_report : nlohmann::ordered_json::object());
  if (!fit) r["fit_from"] = a.fit_from;
  r["command"] = "blocks";
  r["blocks"] = m.blocks;
  r["time_tessellation_s"] = m.time_total_s;
  nlohmann::ordered_json hist = nlohmann::ordered_json::object();
  for (const auto& [k, n] : m.block_degree_histogram) hist[std::to_string(k)] = n;
  r["tessellation"] = {{"blocks", m.blocks},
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
  AtomicOutputDir out(a.out);
  if (fit) {
    out.write("thrust.obj", thrust_obj(fit->final_form, fit->net));
    out.write("form.svg", form_svg(fit->final_form, fit->pf.topo, fit->net));
    out.write("force.svg", force_svg(fit->final_form, fit->pf.topo, fit->net));
  }
  out.write("pattern.svg", blocks_plan_svg(sc.domain, t));
  out.write("render.png", blocks_render_png(t));
  out.write("parts.json", parts_manifest_json(t, eo));
  out.write("parts.csv", parts_manifest_csv(t, eo));
  if (formats.count("stl"))
    for (size_t b = 0; b < t.solids.size(); ++b) {
      char name[32];
      std::snprintf(name, sizeof name, "stl/B%04d.stl", int(b));
      out.write(name, block_stl(t.solids[b], print_scale, name + 4));
    }
  if (formats.count("3mf")) out.write("kit.3mf", kit_3mf(t, eo));
  if (formats.count("glb")) out.write("blocks.glb", blocks_glb(t, eo));
  if (formats.count("obj")) out.write("blocks.obj", blocks_obj(t));
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  log("wrote " + a.out + "/{report.json, pattern.svg, render.png, parts.json, parts.csv" +
      (formats.count("stl") ? ", stl/" : "") + (formats.count("3mf") ? ", kit.3mf" : "") + (formats.count("glb") ? ", blocks.glb" : "") +
      (formats.count("obj") ? ", blocks.obj" : "") + (fit ? ", thrust.obj, form.svg, force.svg}" : "}"));
  return kExitOk;
}

}  // namespace

CLI::App* add_blocks_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BlocksArgs>();
  CLI::App* cmd = app.add_subcommand("blocks", "Form diagram, best fit and staggered blocks with exports (paper §6)");
  cmd->add_option("scene", args->scene, "Scene file (JSON)")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_option("--thickness", args->thickness, "Shell thickness [m] (default blocks.thickness, else material.thickness)");
  cmd->add_option("--count", args->count, "Target number of blocks (default blocks.count = 250)");
  cmd->add_option("--size", args->size, "Block size along the courses [m] (overrides --count)");
  cmd->add_option("--print-scale", args->print_scale, "Model length / real length for STL and 3MF (e.g. 0.1 for 1:10)");
  cmd->add_option("--formats", args->formats, "Comma list of stl, 3mf, glb, obj (default all)");
  cmd->add_option("--fit-from", args->fit_from, "Reuse the fitted surface (thrust.obj) of a previous fit/blocks output folder");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_blocks(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
