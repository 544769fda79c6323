#pragma once
// report.json of every command (DESIGN.md "report.json — the machine contract"): one function
// per stage result. Keys and their order are the contract; non-finite numbers become null.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "pipeline/pipeline.h"

namespace masonry::pipeline {

using Json = nlohmann::ordered_json;

/// Mesh, field and graph metrics of a generated form diagram, stage times, warnings.
Json generated_form_report(const gen::GeneratedForm& g);
/// `masonry form`.
Json form_report(const FormStage& f);
/// `masonry fit` (and the base of `blocks` and `run` on target scenes): the Table 1 keys.
Json fit_report(const FitStage& f, const std::string& command = "fit");
/// The "tessellation" object of `blocks` and `run`.
Json tessellation_report(const BlocksStage& b);
/// `masonry blocks`: `base` (a fit's report, or a previous run's) with the block keys.
Json blocks_report(Json base, const BlocksStage& b);
/// `masonry run` on a target scene. `verdicts_wall_s`: the wall time of the static verdicts and
/// Bullet together when they ran side by side (TargetRun): time_total_s counts it instead of the sum.
Json run_report(const FitStage& fit, const BlocksStage& b, const GeneratedStatic& st, const GeneratedSimulation& g,
                std::optional<double> verdicts_wall_s = std::nullopt);
/// The "static" object of a run report: LP and contact verdicts with their sanity check.
Json static_report(const GeneratedStatic& st);
/// static_equilibrium, static_load_factor, static_tension_needed, contact_stands,
/// contact_load_factor and the "static" object, into a run or verify report.
void add_static_summary(Json& r, const GeneratedStatic& st);
/// `masonry run` on an assembly scene.
Json assembly_run_report(const sim::AssemblyScene& sc, const AssemblyRun& r);
/// A release (formwork removal) of the Bullet protocols.
Json stability_json(const sim::StabilityReport& r);
/// `masonry simulate`.
Json simulate_report(const sim::AssemblyScene& sc, const SimulateStage& s);
/// `masonry verify`; `load` is the --load argument as given.
Json verify_report(const sim::AssemblyScene& sc, const VerifyStage& v, const std::string& load);

}  // namespace masonry::pipeline
