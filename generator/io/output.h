#pragma once
// Writers for the fit outputs: OBJ of S, diagrams JSON, SVG of Γ and Γ*, atomic output folder.
#include <filesystem>
#include <string>
#include <vector>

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
/// staging folder next to `dir` (same parent: same file system); commit() swaps it in for
/// `dir` with one atomic exchange (renameat2 RENAME_EXCHANGE; two renames where the file
/// system has no exchange) and deletes the previous contents, so stale files of an earlier run
/// never mix with new ones and a run that fails leaves `dir` untouched. Every output folder
/// holds a marker `.masonry-output`; an existing non-empty folder without it is never replaced.
/// The destructor removes the staging folder if commit() was not reached. \throws IoError.
class AtomicOutputDir {
 public:
  /// Before any computation: refuses (InvalidInput) an `--out` that is empty, is a file, is a
  /// non-empty folder that is not a previous output (no marker), or contains one of `inputs`
  /// (the scene or the files it names would be deleted by the swap).
  static void check(const std::filesystem::path& dir, const std::vector<std::filesystem::path>& inputs);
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
