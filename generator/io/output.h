#pragma once
// Writers for the fit outputs: OBJ of S, diagrams JSON, SVG of Γ and Γ*, atomic output folder.
#include <filesystem>
#include <string>

#include "generator/tna/best_fit.h"
#include "generator/tna/form_diagram.h"

namespace masonry::gen {

/// S as a Wavefront OBJ: vertices (x, y, z), loaded faces as polygons. Deterministic text.
std::string thrust_obj(const FormDiagram& form, const ThrustNetwork& net);
/// Γ, Γ*, w, forces and loads as JSON text (documented in README "Formats").
std::string diagrams_json(const FormDiagram& form, const TnaTopology& topo,
                          const ThrustNetwork& net);
/// Γ (plan) with edges coloured and sized by horizontal force |e*| (log scale), supports
/// squares, open edges dashed, legend.
std::string form_svg(const FormDiagram& form, const TnaTopology& topo, const ThrustNetwork& net);
/// Γ* drawn in the paper's orientation (rotated back by +90°), same colouring.
std::string force_svg(const FormDiagram& form, const TnaTopology& topo, const ThrustNetwork& net);

/// Output folder that appears complete or not at all: files are written into a hidden
/// staging folder next to `dir` and moved into `dir` by commit(); the destructor removes the
/// staging folder if commit() was not reached. \throws IoError.
class AtomicOutputDir {
 public:
  explicit AtomicOutputDir(std::filesystem::path dir);
  ~AtomicOutputDir();
  AtomicOutputDir(const AtomicOutputDir&) = delete;
  AtomicOutputDir& operator=(const AtomicOutputDir&) = delete;
  void write(const std::string& name, const std::string& content);
  void commit();

 private:
  std::filesystem::path dir_, staging_;
  bool committed_ = false;
};

}  // namespace masonry::gen
