#pragma once
// The pipeline as a library: each stage of DESIGN.md as one call from plain data to a typed
// result. The CLI parses arguments, calls these and writes files (pipeline/outputs.h); the
// benchmarks call the same functions. Reports (report.json) are built by pipeline/report.h.
//
//   Scene ──run_form──► FormStage (Γ+, §4)
//   Scene ──run_fit───► FitStage (Γ, Γ*, S, §3/§5)   ──fitted_surface──► HeightField S
//   Scene + S ──run_blocks──► BlocksStage (ShellBlocks §6 + abutments)
//   Scene + BlocksStage ──run_generated_static──► GeneratedStatic (LP + contact verdicts)
//   Scene + BlocksStage ──run_generated_simulation──► GeneratedSimulation (Bullet)
//   AssemblyScene ──run_assembly──► AssemblyRun (Bullet + static LP)
//   AssemblyScene ──run_verify──► VerifyStage (static LP + contact verdict)
//
// Progress goes to stderr tagged "[masonry TAG]" unless quiet. Errors: InvalidInput, IoError,
// SolverError (generator/core/errors.h); numerical outcomes are data in the results.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "generator/blocks/tessellation.h"
#include "generator/io/export.h"
#include "generator/io/print_kit.h"
#include "generator/io/scene.h"
#include "generator/tna/best_fit.h"
#include "generator/tna/metrics.h"
#include "sim/assembly_scene.h"
#include "sim/generated_assembly.h"
#include "sim/protocols.h"
#include "verify/contact.h"
#include "verify/rbe.h"

namespace masonry::pipeline {

/// How a stage talks to the user.
struct RunOptions {
  bool quiet = false;         ///< no progress lines on stderr
  std::string tag = "run";    ///< "[masonry TAG] ..." prefix of the progress lines
  /// `run_target`: the static verdicts and Bullet side by side on two threads (they share
  /// nothing but the blocks, read only; each result is the same as one after the other), when
  /// the machine has more than one hardware thread. false: one after the other.
  bool concurrent_verdicts = true;
  /// One line on stderr; safe to call from several threads (lines never interleave).
  void log(const std::string& line) const;
  /// Prints `path: warning: w` for each warning (always, even when quiet).
  void warn(const std::string& path, const std::vector<std::string>& warnings) const;
};

/// The scene file's text with the `--set` overrides applied. \throws IoError, InvalidInput.
std::string scene_text(const std::string& path, const std::vector<std::string>& sets);

// --- §4: form diagram alone ------------------------------------------------------------------

struct FormStage {
  gen::Scene scene;
  gen::PreparedForm pf;          ///< pf.generated is set
  std::vector<double> heights;   ///< H at Γ+'s vertices (for form_diagram.json)
};
/// \throws InvalidInput when the scene's form diagram is not `generate`.
FormStage run_form(gen::Scene scene, const RunOptions& ro);

// --- §3, §5: best fit ------------------------------------------------------------------------

struct FitStage {
  gen::Scene scene;
  gen::PreparedForm pf;
  gen::ThrustNetwork net;
  gen::FormDiagram final_form;   ///< Γ at the fitted plan positions
  // Table 1 metrics of the result (relative to the bounding-box diagonal where noted)
  double diagonal = 0.0;             ///< of S's bounding box [m]
  double max_relative_residual = 0.0;///< Err
  double max_angle_deg = 0.0, mean_angle_deg = 0.0;
  double max_height_error = 0.0;     ///< over the diagonal
  gen::HausdorffResult hausdorff;    ///< absolute [m]; NaN distances when skipped
  bool hausdorff_skipped = false;    ///< fit.hausdorff = false or --no-hausdorff
  double time_form_s = 0.0, time_metrics_s = 0.0, time_total_s = 0.0;
  /// With FitOptions::retry: the alternative that gave this result ("scene" = the scene's own
  /// settings) and every attempt in order with its outcome (status or error message).
  std::string alternative = "scene";
  std::vector<std::pair<std::string, std::string>> attempts;
  /// True when the fit gives no surface to build blocks on (diverged, tension required, not
  /// reachable in compression, or not self-supporting).
  bool failed() const;
};
struct FitOptions {
  /// > 0: fixed Hausdorff target sampling (subdivisions per triangle), overriding the scene's
  /// fit.hausdorff_refine (CLI --hausdorff-refine); 0: the scene's, else adaptive from
  /// fit.hausdorff_error (gen::hausdorff_to_target).
  int hausdorff_refine = 0;
  bool skip_hausdorff = false;   ///< CLI --no-hausdorff (as fit.hausdorff = false)
  /// CLI --retry: when the scene's own settings give no surface (a failed status, or a form
  /// diagram that cannot be built), try the documented alternatives in order — a grid form
  /// diagram of ~576 square cells over the domain ("grid"), then the paper's fit method (fit.method = reciprocal) on the
  /// scene's form diagram — and keep the first that gives a surface (else the scene's result).
  bool retry = false;
};
/// Scene → Γ (grid, file or generated) → least-squares diagrams → best fit → Table 1 metrics.
FitStage run_fit(gen::Scene scene, const FitOptions& fo, const RunOptions& ro);

/// S of a fit: the fitted thrust network as a height field. \throws InvalidInput naming the scene.
std::shared_ptr<gen::HeightField> fitted_surface(const FitStage& fit);
/// Γ's edge spacing of a fit (lower bound of the block size).
double form_spacing(const FitStage& fit);

// --- §6: blocks -----------------------------------------------------------------------------

struct BlocksStage {
  gen::TessellationOptions options;
  gen::ShellBlocks shell;
  std::vector<gen::Block> abutments;   ///< sim::abutments(shell): static bodies behind supported faces
  /// print scale, density, friction of the simulation, and the physics blocks.glb carries: the
  /// collision pieces and fixed blocks as the scene's simulation makes them (sim/)
  gen::ExportOptions export_options;
  gen::PrintKit print_kit;             ///< parts laid on the bed and packed onto plates
};
/// S → staggered blocks; any invalid solid → InvalidInput naming /blocks/thickness. `spec` is
/// the scene's simulation (friction, supported blocks fixed or on abutments: the exports'
/// physics); `print` the printer bed.
BlocksStage run_blocks(const gen::Scene& sc, const gen::HeightField& surface, const gen::TessellationOptions& options,
                       double print_scale, const sim::SimulationSpec& spec, const RunOptions& ro,
                       const gen::PrintKitOptions& print = {});

// --- Bullet on generated blocks ---------------------------------------------------------------

struct GeneratedSimulation {
  sim::SimulationSpec spec;
  sim::GeneratedAssembly assembly;
  sim::LoadReport load;
  sim::Recording recording;
  int load_block = -1;                 ///< block id of the shell (parts.json) under the point load
  double dynamic_volume_m3 = 0.0;
  /// Clean start: largest block displacement with gravity off after one step and after 0.05 s [m].
  double startup_push_m = 0.0, startup_push_50ms_m = 0.0;
};
/// Blocks on their abutments (or fixed), gravity ramp, settle, point load to collapse, recorded.
GeneratedSimulation run_generated_simulation(const gen::Scene& sc, const BlocksStage& b, sim::SimulationSpec spec,
                                             const RunOptions& ro);

// --- static verdicts on generated blocks --------------------------------------------------------

struct GeneratedStatic {
  sim::GeneratedAssembly assembly;       ///< the same bodies as the simulation's (abutments, fixed springers)
  std::vector<verify::Interface> interfaces;
  std::vector<int> isolated_blocks;      ///< shell block ids without any interface (a geometry defect)
  /// Shell block ids that can translate out of their joints downward, held by friction alone
  /// (verify/kinematics.h: the ones Bullet's load path may leave unclamped while the contact
  /// verdict's elastic joints keep them wedged).
  struct DropOut {
    int block = -1;                      ///< shell block id
    double angle_deg = 0.0;              ///< its steepest drop direction from straight down
  };
  std::vector<DropOut> drop_out_blocks;  ///< steepest first
  int load_block = -1;                   ///< shell block id (parts.json) under the point load: the simulation's
  verify::RbeResult lp, lp_loaded;       ///< rigid-block LP: self-weight; point load on load_block
  verify::RbeResult lp_reversed;         ///< the LP with gravity reversed (feasible: locked-in forces, no certificate)
  verify::ContactResult contact;         ///< quasi-static contact verdict with the point load grown to a mechanism
  verify::ContactResult contact_reversed;///< gravity reversed: must not stand (sanity)
  /// Smallest friction coefficient at which the contact model still stands under self-weight
  /// (to μ/243: five rounds of thirds; -1: not measured, the model does not stand at μ), and the
  /// shell blocks that move first just below it.
  double min_friction = -1.0;
  std::vector<int> friction_margin_blocks;
  double friction_margin_s = 0.0;        ///< wall time of that search (5 rounds of one or two gravity ramps of the contact model)
  /// Empty, or why the verdicts could not run (e.g. non-planar joints with planar_joints off).
  std::string error;
  /// The contact model stood with gravity reversed: its verdicts are not to be trusted.
  bool sanity_failed = false;
  double time_s = 0.0;
};
/// The rigid-block LP and the contact verdict on the blocks of a tessellation, on the bodies the
/// simulation uses (spec: friction, supported blocks, load block). Never throws for geometry the
/// verdicts cannot use: the reason goes to `error`.
/// `lp`: the LP's options (solver, pyramid) for all three solves (gravity_sign is set per solve).
/// `threads` (>= 1): how many contact solves may run at once. The verdict and its reversed-gravity
/// check run side by side, and each round of the friction-margin search solves its two μ
/// together. The results do not depend on it: the same solves either way (`run` passes 1 when
/// the statics share the machine with Bullet).
GeneratedStatic run_generated_static(const gen::Scene& sc, const BlocksStage& b, const sim::SimulationSpec& spec,
                                     const RunOptions& ro, const verify::RbeOptions& lp = {}, int threads = 1);

// --- the whole job on a target scene (`masonry run`) --------------------------------------------

struct TargetRun {
  FitStage fit;
  bool stopped_after_fit = false;            ///< the fit gave no surface: no blocks, no simulation
  std::optional<BlocksStage> blocks;
  std::optional<GeneratedStatic> statics;    ///< LP and contact verdicts (beside Bullet, or before it)
  std::optional<GeneratedSimulation> simulation;
  bool verdicts_concurrent = false;          ///< statics and Bullet ran side by side
  double verdicts_wall_s = 0.0;              ///< wall time of statics + Bullet together
};
/// Scene text (overrides applied) → simulation settings (checked first: a bad key fails before
/// minutes of work) → fit → blocks → static verdicts (LP, contact) and Bullet, side by side
/// (RunOptions::concurrent_verdicts). Generated shells' verdict is on motion after the
/// gravity ramp unless the scene sets simulation.verdict_after_ramp.
TargetRun run_target(const std::string& scene_text, const std::string& path, const RunOptions& ro,
                     const FitOptions& fo = {}, const gen::PrintKitOptions& print = {});

// --- validation assemblies ---------------------------------------------------------------------

/// Reads an assembly scene (with overrides) and prints its warnings. `without_assembly`
/// completes the error for a scene that has none. \throws IoError, InvalidInput.
sim::AssemblyScene load_assembly_scene(const std::string& path, const std::vector<std::string>& sets,
                                       const std::string& without_assembly, const RunOptions& ro);

struct AssemblyRun {
  sim::LoadReport load;
  sim::Recording recording;
  std::vector<verify::Interface> interfaces;
  verify::RbeResult unloaded, loaded;  ///< LP without load and for the point load on load.block
};
/// Release, recorded point-load collapse, static verdicts.
AssemblyRun run_assembly(const sim::AssemblyScene& sc, const RunOptions& ro);

/// `masonry simulate`: one protocol on an assembly scene, with the static verdict beside it.
enum class Protocol { Formwork, PointLoad, Tilt };
/// "formwork" | "point-load" | "tilt". \throws InvalidInput naming `where` for another name.
Protocol parse_protocol(const std::string& name, const std::string& where);
const char* to_string(Protocol p);
struct SimulateStage {
  Protocol protocol = Protocol::Formwork;
  int block = -1;                       ///< point-load block (-1: the assembly's)
  sim::StabilityReport release;         ///< the formwork removal (every protocol starts with it)
  sim::LoadReport load;                 ///< Protocol::PointLoad
  sim::TiltReport tilt;                 ///< Protocol::Tilt
  sim::Recording recording;             ///< filled when asked for
  double wall_s = 0.0;
  bool static_ok = false;               ///< the static LP ran
  verify::RbeResult static_result;      ///< self-weight (formwork), at the largest point load or tilt factor
  std::vector<verify::Interface> static_interfaces;
  std::string static_load;              ///< "none" | "point" | "tilt": the LP's load pattern
  std::string static_error;             ///< why it did not (then a warning of the report)
};
SimulateStage run_simulate(const sim::AssemblyScene& sc, Protocol protocol, int block, bool record, const RunOptions& ro);

struct VerifyStage {
  verify::LoadPattern pattern = verify::LoadPattern::None;
  int block = -1;
  verify::RbeOptions options;
  std::vector<verify::Interface> interfaces;
  verify::RbeResult result;
  verify::ContactResult contact;        ///< the quasi-static contact verdict, same load pattern
  bool contact_reversed_stands = false; ///< sanity: the contact model must not stand with gravity reversed
};
/// The static rigid-block LP and the contact verdict on an assembly scene.
VerifyStage run_verify(const sim::AssemblyScene& sc, verify::LoadPattern pattern, int block,
                       const verify::RbeOptions& options);

}  // namespace masonry::pipeline
