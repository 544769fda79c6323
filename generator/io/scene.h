#pragma once
// Scene file (JSON): the user contract of DESIGN.md, parsed into plain data.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "generator/tna/best_fit.h"
#include "generator/core/domain.h"
#include "generator/tna/form_diagram.h"
#include "generator/form/form_generate.h"
#include "generator/core/height_field.h"
#include "generator/blocks/tessellation.h"

namespace masonry::gen {

struct Material {
  double density_kg_m3 = 2000.0;
  double thickness_m = 0.05;
  double gravity_m_s2 = 9.81;
  double rho() const { return density_kg_m3 * gravity_m_s2 * thickness_m; }  // [N/m^2]
};

struct GridSpec {
  int nx = 20, ny = 20;
  double snap_tolerance = 0.0;  // 0 = half a cell
};

struct Scene {
  std::string name;
  std::string path;                     // scene file (for messages); "" when built in code
  std::string target_kind;              // "function" | "mesh" | "heightmap"
  std::string target_source;            // expression or resolved file path
  std::shared_ptr<HeightField> target;
  Domain domain;
  std::vector<SupportSpec> supports;
  Material material;
  LoadModel loads = LoadModel::Surface;
  std::string form_kind;                // "grid" | "file" | "generate"
  GridSpec grid;
  FormGenerateOptions generate;         // form_diagram.generate.*
  TessellationOptions blocks;           // blocks.* (thickness defaults to material.thickness)
  bool blocks_thickness_set = false;
  double print_scale = 1.0;             // blocks.print_scale
  std::string form_file;                // resolved path
  BestFitOptions fit;                   // fit.* keys (rho filled from material)
  std::vector<std::string> warnings;    // unknown keys and automatic fixes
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

/// Builds Γ for the scene (grid or file), sets supports and their heights from the target,
/// validates it and returns its topology.
/// \throws InvalidInput naming the scene file.
struct PreparedForm {
  FormDiagram form;
  TnaTopology topo;
  std::shared_ptr<const GeneratedForm> generated;  // set for form_diagram.generate
};
PreparedForm build_form_diagram(const Scene& scene);

}  // namespace masonry::gen
