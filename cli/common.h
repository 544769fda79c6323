#pragma once
// Helpers shared by the subcommands.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <set>

#include "masonry/generator/export.h"
#include "masonry/generator/form_generate.h"
#include "masonry/generator/tessellation.h"
#include "masonry/generator/output.h"
#include "masonry/generator/scene.h"
#include "masonry/sim/assembly_scene.h"

namespace masonry::cli {

/// The scene file's text with the `--set` overrides applied. \throws IoError, InvalidInput.
std::string scene_text(const std::string& path, const std::vector<std::string>& sets);

/// Reads an assembly scene with `--set` overrides; prints its warnings. `without_assembly`
/// completes the error for a scene that has none. \throws IoError, InvalidInput.
sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly);

/// Writes frame_00.png ... (6 frames) of a recording.
void write_frames(gen::AtomicOutputDir& out, const sim::Assembly& a, const sim::Recording& rec);

/// The fit stage of `fit`, `blocks` and `run`: scene → Γ → best fit → metrics; `report` holds
/// the report.json keys of `masonry fit`. Progress on stderr tagged "[masonry TAG]".
struct FitStage {
  gen::Scene scene;
  gen::PreparedForm pf;
  gen::ThrustNetwork net;
  gen::FormDiagram final_form;  // Γ at the fitted plan positions
  nlohmann::ordered_json report;
};
FitStage fit_stage(const std::string& scene_path, const std::vector<std::string>& sets, bool quiet, int hausdorff_refine,
                   const std::string& tag);

/// True when a fit gives no surface to build blocks on (diverged, tension required, not
/// reachable in compression, or not self-supporting).
bool fit_failed(const FitStage& fit);
/// For `blocks` and `run` after such a fit: writes the fit's files and report.json (with
/// "stopped_after": "fit") into `out`, says why on stderr, returns kExitStrict (6).
int stop_after_failed_fit(const FitStage& fit, const std::string& out, const std::string& command);

/// The blocks stage of `blocks` and `run`: S (a height field) → tessellation, checked (any
/// invalid solid → InvalidInput naming /blocks/thickness); `report` is the report.json
/// "tessellation" object.
struct BlocksStage {
  gen::TessellationOptions options;
  gen::Tessellation t;
  gen::ExportOptions export_options;
  nlohmann::ordered_json report;
};
BlocksStage blocks_stage(const gen::Scene& sc, const gen::HeightField& surface, const gen::TessellationOptions& options,
                         double print_scale, bool quiet, const std::string& tag);
/// Parses "stl,3mf,glb,obj". \throws InvalidInput for another name.
std::set<std::string> parse_formats(const std::string& list);
/// pattern.svg, render.png, parts.json/.csv and the chosen exports (stl/, kit.3mf, blocks.glb, blocks.obj).
void write_block_outputs(gen::AtomicOutputDir& out, const gen::Scene& sc, const BlocksStage& b, const std::set<std::string>& formats);
/// S of a fit: the fitted thrust network as a height field. \throws InvalidInput naming the scene.
std::shared_ptr<gen::HeightField> fitted_surface(const FitStage& fit);
/// Γ's edge spacing of a fit (lower bound of the block size).
double form_spacing(const FitStage& fit);

/// report.json block of a generated form diagram: mesh, field and graph metrics, stage times.
nlohmann::ordered_json generated_form_report(const gen::GeneratedForm& g);

}  // namespace masonry::cli
