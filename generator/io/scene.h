#pragma once
// Scene file (JSON): the user contract of DESIGN.md and scenes/README.md, parsed into a typed
// model. One reader (generator/core/json_reader.h) serves this target-scene parser and sim/'s
// assembly and `simulation` parser (sim/assembly_scene.h); every accepted key does something,
// unknown keys are warnings, every error names the file and the JSON path.
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "generator/core/domain.h"
#include "generator/core/height_field.h"
#include "generator/form/form_generate.h"
#include "generator/tna/best_fit.h"
#include "generator/tna/form_diagram.h"
#include "generator/blocks/tessellation.h"

namespace masonry::gen {

struct Material {
  double density_kg_m3 = 2000.0;
  double thickness_m = 0.05;
  double gravity_m_s2 = 9.81;   ///< also the simulation's g (sim::parse_simulation reads it)
  double rho() const { return density_kg_m3 * gravity_m_s2 * thickness_m; }  // [N/m^2]
};

/// `target`: what H(x, y) was made from.
enum class TargetKind { Function, Mesh, Heightmap };

/// `form_diagram`: {"grid": {...}} — a regular grid clipped to Ω.
struct GridSpec {
  int nx = 20, ny = 20;
  double snap_tolerance = 0.0;  ///< 0 = half a cell
};
/// `form_diagram`: {"file": PATH} — the neutral JSON of shared/peer-cases.
struct FormFileSpec {
  std::string path;             ///< resolved against the scene file's folder
};
/// `form_diagram`: {"generate": {...}} — paper §4 (FormGenerateOptions).
using FormSpec = std::variant<GridSpec, FormFileSpec, FormGenerateOptions>;

struct Scene {
  std::string name;
  std::string path;                     ///< scene file (for messages); "" when built in code
  TargetKind target_kind = TargetKind::Function;
  std::string target_source;            ///< expression or resolved file path
  std::shared_ptr<HeightField> target;
  Domain domain;
  std::vector<SupportSpec> supports;
  Material material;
  LoadModel loads = LoadModel::Surface;
  FormSpec form = GridSpec{};           ///< which form diagram Γ the fit starts from
  /// blocks.* (thickness: blocks.thickness, else material.thickness; heuristics: those of
  /// form_diagram.generate, §6 "Initial quad mesh")
  TessellationOptions blocks;
  double print_scale = 1.0;             ///< blocks.print_scale
  BestFitOptions fit;                   ///< fit.* keys (rho from material, loads)
  std::optional<int> hausdorff_refine;  ///< fit.hausdorff_refine: fixed target sampling (unset: adaptive)
  double hausdorff_error = 1e-4;        ///< fit.hausdorff_error: bound of the Hausdorff estimate / diagonal
  bool hausdorff = true;                ///< fit.hausdorff: false skips the Hausdorff distance
  std::vector<std::string> warnings;    ///< unknown keys and automatic fixes

  bool generates_form() const { return std::holds_alternative<FormGenerateOptions>(form); }
  const FormGenerateOptions* generate() const { return std::get_if<FormGenerateOptions>(&form); }
};

/// Applies `--set path=value` overrides (path with '.' separators, value parsed as JSON,
/// else taken as a string) to the scene's JSON text before it is parsed.
/// \throws InvalidInput for a malformed override.
std::string apply_overrides(const std::string& json_text, const std::vector<std::string>& sets,
                            const std::string& where);

/// Parses a scene file. Relative paths inside are resolved against the file's folder.
/// \throws IoError (unreadable file), InvalidInput ("<file>: <json path>: <problem>").
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

/// Parses scene JSON text; `path` is used for messages and relative paths.
Scene parse_scene(const std::string& json_text, const std::string& path);

/// Builds Γ for the scene (grid, file or generated), sets supports and their heights from the
/// target, validates it and returns its topology.
/// \throws InvalidInput naming the scene file.
struct PreparedForm {
  FormDiagram form;
  TnaTopology topo;
  std::shared_ptr<const GeneratedForm> generated;  ///< set for form_diagram.generate
};
PreparedForm build_form_diagram(const Scene& scene);

}  // namespace masonry::gen
