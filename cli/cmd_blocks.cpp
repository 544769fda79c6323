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
  const std::set<std::string> formats = parse_formats(a.formats);
  // The surface S: a fresh fit, or the thrust.obj of a previous `masonry fit` / `blocks` run.
  std::optional<FitStage> fit;
  Scene reused;
  std::shared_ptr<HeightField> S;
  nlohmann::ordered_json previous_report;
  double spacing = 0;
  if (a.fit_from.empty()) {
    fit.emplace(fit_stage(a.scene, a.sets, a.quiet, 8, "blocks"));
    if (fit_failed(*fit)) return stop_after_failed_fit(*fit, a.out, "blocks");
    S = fitted_surface(*fit);
    spacing = form_spacing(*fit);
  } else {
    reused = load_scene(a.scene, a.sets);
    const LoadedMesh m = load_mesh(a.fit_from + "/thrust.obj", "--fit-from " + a.fit_from);
    std::ifstream in(a.fit_from + "/report.json");
    if (in) previous_report = nlohmann::ordered_json::parse(in, nullptr, false);
    log("reusing the fitted surface of " + a.fit_from + " (" + std::to_string(m.V.rows()) + " vertices)");
    spacing = std::sqrt(std::abs(signed_area(reused.domain.outer)) / std::max<Eigen::Index>(1, m.V.rows()));
    try {
      S = make_mesh_field(m.V, m.F);
    } catch (const InvalidInput& e) {
      throw InvalidInput(a.scene + ": the fitted surface is not a height field: " + e.what());
    }
  }
  const Scene& sc = fit ? fit->scene : reused;
  TessellationOptions to = sc.blocks;
  if (a.thickness != 0) to.thickness = a.thickness;
  if (a.count > 0) to.count = a.count, to.size = 0;
  if (a.size > 0) to.size = a.size;
  to.form_spacing = spacing;
  const BlocksStage b = blocks_stage(sc, *S, to, a.print_scale > 0 ? a.print_scale : sc.print_scale, a.quiet, "blocks");
  nlohmann::ordered_json r = fit ? fit->report : (previous_report.is_object() ? previous_report : nlohmann::ordered_json::object());
  if (!fit) r["fit_from"] = a.fit_from;
  r["command"] = "blocks";
  r["blocks"] = b.t.metrics.blocks;
  r["time_tessellation_s"] = b.t.metrics.time_total_s;
  r["tessellation"] = b.report;
  AtomicOutputDir out(a.out);
  if (fit) {
    out.write("thrust.obj", thrust_obj(fit->final_form, fit->net));
    out.write("form.svg", form_svg(fit->final_form, fit->pf.topo, fit->net));
    out.write("force.svg", force_svg(fit->final_form, fit->pf.topo, fit->net));
  }
  write_block_outputs(out, sc, b, formats);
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
