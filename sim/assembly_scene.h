#pragma once
// Scene files with an `assembly` key (instead of `target`): the validation assemblies that
// sim/ builds itself, plus the `simulation` settings. Documented in scenes/README.md.
#include <string>
#include <vector>

#include "sim/protocols.h"

namespace masonry::sim {

struct AssemblyScene {
  std::string name;
  std::string path;         // scene file (for messages)
  std::string kind;         // arch | barrel | incline | stack
  Assembly assembly;
  SimSettings settings;
  std::string protocol = "formwork";  // default protocol of `masonry simulate`
  int load_block = -1;
  std::vector<std::string> warnings;
};

/// The `simulation` key of any scene (assembly or target): preset, settings, friction,
/// protocol, load block. Unknown keys go to `warnings`.
struct SimulationSpec {
  SimSettings settings;
  double friction = gen::kDefaultFriction;  // Coulomb μ between any two bodies
  std::string protocol = "formwork";
  int load_block = -1;                // -1: the assembly's own choice
  bool verdict_after_ramp_set = false; // the scene chose simulation.verdict_after_ramp
  std::string supported_blocks = "abutments";  // generated blocks on supports: fixed | abutments
};
/// \throws masonry::InvalidInput naming `path` and the JSON path.
SimulationSpec parse_simulation(const std::string& json_text, const std::string& path,
                                std::vector<std::string>* warnings = nullptr);

/// True when the scene JSON text has an `assembly` key.
bool has_assembly(const std::string& json_text);

/// Parses the scene (after --set overrides). \throws masonry::InvalidInput naming `path` and
/// the JSON path ("scene.json: /assembly/arch/thickness: must be > 0").
AssemblyScene parse_assembly_scene(const std::string& json_text, const std::string& path);

}  // namespace masonry::sim
