// masonry blocks SCENE.json --out DIR: form diagram → best fit → staggered blocks (paper §6) →
// exports for 3D printing (STL per block, parts manifest, 3MF kit) and game engines (GLB), OBJ,
// the pattern in plan (SVG) and a render (PNG).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include "cli/commands.h"
#include "generator/core/input_file.h"
#include "generator/core/json_reader.h"
#include "generator/io/targets.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"

namespace masonry::cli {
namespace {

struct BlocksArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  double thickness = 0, size = 0, print_scale = 0;
  int count = 0;
  std::string formats = "stl,3mf,glb,obj";
  std::string bed = "250x210";
  std::string fit_from;
  bool quiet = false;
  bool retry = false;
};

int run_blocks(const BlocksArgs& a) {
  gen::AtomicOutputDir::check(a.out, {a.scene});
  const pipeline::RunOptions ro{a.quiet, "blocks"};
  const std::set<std::string> formats = pipeline::parse_formats(a.formats);
  gen::PrintKitOptions print;
  print.bed_mm = gen::parse_bed(a.bed, "--bed");
  const std::string text = pipeline::scene_text(a.scene, a.sets);
  std::vector<std::string> ignored;  // simulation warnings belong to `simulate` and `run`
  const sim::SimulationSpec spec = sim::parse_simulation(text, a.scene, &ignored);
  gen::Scene scene = gen::parse_scene(text, a.scene);
  ro.warn(a.scene, scene.warnings);
  // The surface S: a fresh fit, or the thrust.obj of a previous `masonry fit` / `blocks` run.
  std::optional<pipeline::FitStage> fit;
  std::shared_ptr<gen::HeightField> S;
  pipeline::Json base = pipeline::Json::object();
  double spacing = 0;
  if (a.fit_from.empty()) {
    fit.emplace(pipeline::run_fit(std::move(scene), {.retry = a.retry}, ro));
    if (fit->failed()) {
      pipeline::write_failed_fit(*fit, a.out, "blocks");
      return kExitStrict;
    }
    S = pipeline::fitted_surface(*fit);
    spacing = pipeline::form_spacing(*fit);
    base = pipeline::fit_report(*fit, "blocks");
  } else {
    const gen::LoadedMesh m = gen::load_mesh(a.fit_from + "/thrust.obj", "--fit-from " + a.fit_from);
    const std::string previous_report = a.fit_from + "/report.json";
    if (std::filesystem::is_regular_file(previous_report)) {  // optional: the figures of the fit it reuses
      const auto previous = parse_json(read_input_file(previous_report, "report", kMaxJsonFileBytes), previous_report);
      if (previous.is_object()) base = previous;
    }
    base["fit_from"] = a.fit_from;
    ro.log("reusing the fitted surface of " + a.fit_from + " (" + std::to_string(m.V.rows()) + " vertices)");
    spacing = std::sqrt(std::abs(gen::signed_area(scene.domain.outer)) / std::max<Eigen::Index>(1, m.V.rows()));
    try {
      S = gen::make_mesh_field(m.V, m.F);
    } catch (const InvalidInput& e) {
      throw InvalidInput(a.scene + ": the fitted surface is not a height field: " + e.what());
    }
  }
  const gen::Scene& sc = fit ? fit->scene : scene;
  gen::TessellationOptions to = sc.blocks;
  if (a.thickness != 0) to.thickness = a.thickness;
  if (a.count > 0) to.count = a.count, to.size = 0;
  if (a.size > 0) to.size = a.size;
  to.form_spacing = spacing;
  const pipeline::BlocksStage b =
      pipeline::run_blocks(sc, *S, to, a.print_scale > 0 ? a.print_scale : sc.print_scale, spec, ro, print);
  gen::AtomicOutputDir out(a.out);
  if (fit) pipeline::write_fit_outputs(out, *fit, false);
  pipeline::write_block_outputs(out, sc, b, formats);
  if (fit) pipeline::write_block_forces(out, *fit, b);
  out.write("report.json", pipeline::blocks_report(std::move(base), b).dump(2) + "\n");
  out.commit();
  ro.log("wrote " + a.out + "/{report.json, pattern.svg, render.png, parts.json, parts.csv" +
         (formats.count("stl") ? ", stl/" : "") + (formats.count("3mf") ? ", plates/" : "") +
         (formats.count("glb") ? ", blocks.glb" : "") + (formats.count("obj") ? ", blocks.obj" : "") +
         (fit ? ", thrust.obj, form.svg, force.svg, block_forces.json}" : "}"));
  return kExitOk;
}

}  // namespace

CLI::App* add_blocks_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BlocksArgs>();
  CLI::App* cmd = app.add_subcommand("blocks", "Form diagram, best fit and staggered blocks with exports (paper §6)");
  cmd->add_option("scene", args->scene, "Scene file (JSON)")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_flag("--retry", args->retry, "When the fit gives no surface, try a grid form diagram (~576 square cells), then fit.method=reciprocal; report which was used");
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_option("--thickness", args->thickness, "Shell thickness [m] (default blocks.thickness, else material.thickness)");
  cmd->add_option("--count", args->count, "Target number of blocks (default blocks.count = 250)")->check(CLI::Range(2, kMaxBlocks));
  cmd->add_option("--size", args->size, "Block size along the courses [m] (overrides --count)")->check(CLI::Range(1e-6, 1e6));
  cmd->add_option("--print-scale", args->print_scale, "Model length / real length for STL and 3MF (e.g. 0.1 for 1:10)")
      ->check(CLI::Range(1e-6, 1e3));
  cmd->add_option("--formats", args->formats, "Comma list of stl, 3mf, glb, obj (default all)");
  cmd->add_option("--bed", args->bed, "Printer bed WxD [mm] the print kit is packed onto (default 250x210)");
  cmd->add_option("--fit-from", args->fit_from, "Reuse the fitted surface (thrust.obj) of a previous fit/blocks output folder");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_blocks(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
