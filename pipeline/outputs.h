#pragma once
// The files of each stage written into an atomic output folder (all files or none).
#include <set>
#include <string>

#include "generator/io/output.h"
#include "pipeline/pipeline.h"

namespace masonry::pipeline {

/// Parses "stl,3mf,glb,obj". \throws InvalidInput for another name.
std::set<std::string> parse_formats(const std::string& list);

/// thrust.obj, form.svg, force.svg (each only when its numbers are finite: a diverged fit has
/// none); diagrams.json when `diagrams` (non-finite numbers as null).
void write_fit_outputs(gen::AtomicOutputDir& out, const FitStage& fit, bool diagrams);
/// form_diagram.json, field.svg, form.svg of `masonry form`.
void write_form_outputs(gen::AtomicOutputDir& out, const FormStage& f);
/// pattern.svg, render.png, parts.json/.csv and the chosen exports (stl/B0000.stl… in the print
/// pose, plates/plate_01.3mf + .svg map…, blocks.glb, blocks.obj).
void write_block_outputs(gen::AtomicOutputDir& out, const gen::Scene& sc, const BlocksStage& b,
                         const std::set<std::string>& formats);
/// block_forces.json: the force through each block from the fit's thrust network
/// (gen::block_thrust_forces), blocks named by their parts.json id. Format in README "Formats".
void write_block_forces(gen::AtomicOutputDir& out, const FitStage& fit, const BlocksStage& b);
/// interfaces.json: every interface of a static LP solution with its polygon (toolkit frame, Z
/// up, metres), forces (the resultant acts on block a) and state (compressed, hinge, sliding, unloaded; "no_solution" when the
/// LP found none), bodies named as in every other file of the run (BlockAssembly::block_id /
/// support_id). `load`: the load pattern solved, as the report names it. With `contact` (its
/// forces for the same interfaces), each interface also gets the contact verdict's forces under
/// self-weight ("contact": state, normal_N, shear_N, friction_use, centre_of_pressure, points
/// open / sliding), the figures to compare the LP's and Bullet's with.
void write_interfaces(gen::AtomicOutputDir& out, const gen::BlockAssembly& a, const std::vector<verify::Interface>& interfaces,
                      const verify::RbeResult& r, const std::string& load, const verify::ContactResult* contact = nullptr);
/// frame_00.png ... frame_05.png of a recording.
void write_frames(gen::AtomicOutputDir& out, const sim::Assembly& a, const sim::Recording& rec);

/// For `blocks` and `run` after a fit that gives no surface: writes the fit's files and
/// report.json ("stopped_after": "fit", "blocks": null) into `out_dir`, says why on stderr.
void write_failed_fit(const FitStage& fit, const std::string& out_dir, const std::string& command);

}  // namespace masonry::pipeline
