#include "pipeline/outputs.h"

#include <cstdio>
#include <iostream>
#include <sstream>

#include "generator/core/errors.h"
#include "generator/io/export.h"
#include "generator/io/form_svg.h"
#include "pipeline/report.h"
#include "sim/recording_io.h"

namespace masonry::pipeline {

std::set<std::string> parse_formats(const std::string& list) {
  std::set<std::string> formats;
  std::stringstream ss(list);
  for (std::string f; std::getline(ss, f, ',');) {
    if (f != "stl" && f != "3mf" && f != "glb" && f != "obj")
      throw InvalidInput("--formats: unknown format \"" + f + "\" (stl, 3mf, glb, obj)");
    formats.insert(f);
  }
  return formats;
}

void write_fit_outputs(gen::AtomicOutputDir& out, const FitStage& fit, bool diagrams) {
  // a network that left the finite numbers (a diverged fit) has no geometry to write: its report says so
  const bool finite = fit.net.form.allFinite() && fit.net.z.allFinite() && fit.net.dual.allFinite() && fit.net.w.allFinite();
  if (fit.net.z.allFinite() && fit.net.form.allFinite()) out.write("thrust.obj", gen::thrust_obj(fit.final_form, fit.net));
  if (diagrams) out.write("diagrams.json", gen::diagrams_json(fit.final_form, fit.pf.topo, fit.net));
  if (!finite) return;
  out.write("form.svg", gen::form_svg(fit.final_form, fit.pf.topo, fit.net));
  out.write("force.svg", gen::force_svg(fit.final_form, fit.pf.topo, fit.net));
}

void write_form_outputs(gen::AtomicOutputDir& out, const FormStage& f) {
  const gen::GeneratedForm& g = *f.pf.generated;
  out.write("form_diagram.json", gen::form_diagram_json(f.pf.form, f.heights));
  out.write("field.svg", gen::field_svg(f.scene.domain, g));
  out.write("form.svg", gen::form_plan_svg(f.scene.domain, f.pf.form, g.remesh.streamlines));
}

void write_block_outputs(gen::AtomicOutputDir& out, const gen::Scene& sc, const BlocksStage& b,
                         const std::set<std::string>& formats) {
  const auto& t = b.shell;
  const auto& eo = b.export_options;
  out.write("pattern.svg", gen::blocks_plan_svg(sc.domain, t));
  out.write("render.png", gen::blocks_render_png(t, b.abutments));
  const gen::PrintKit& kit = b.print_kit;
  out.write("parts.json", gen::print_manifest_json(t, kit, eo));
  out.write("parts.csv", gen::print_manifest_csv(t, kit, eo));
  if (formats.count("stl"))
    for (size_t k = 0; k < t.solids.size(); ++k)
      out.write("stl/" + gen::block_name(t.info[k].id) + ".stl", gen::print_stl(t, kit, int(k)));
  if (formats.count("3mf"))
    for (int p = 1; p <= kit.plates; ++p) {
      char name[32];
      std::snprintf(name, sizeof name, "plates/plate_%02d", p);
      out.write(std::string(name) + ".3mf", gen::plate_3mf(t, kit, p));
      out.write(std::string(name) + ".svg", gen::plate_svg(kit, p));
    }
  if (formats.count("glb")) out.write("blocks.glb", gen::blocks_glb(t, b.abutments, eo));
  if (formats.count("obj")) out.write("blocks.obj", gen::blocks_obj(t, b.abutments));
}

void write_frames(gen::AtomicOutputDir& out, const sim::Assembly& a, const sim::Recording& rec) {
  const auto frames = sim::recording_png_frames(a, rec, 6);
  for (size_t k = 0; k < frames.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%02zu.png", k);
    out.write(name, frames[k]);
  }
}

void write_failed_fit(const FitStage& fit, const std::string& out_dir, const std::string& command) {
  Json r = fit_report(fit, command);
  r["blocks"] = nullptr;
  r["stopped_after"] = "fit";
  gen::AtomicOutputDir out(out_dir);
  write_fit_outputs(out, fit, false);
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  std::cerr << "[masonry " << command << "] stopped after the fit: status " << gen::to_string(fit.net.status)
            << (fit.net.self_supporting ? "" : ", not self-supporting") << " (figures in " << out_dir
            << "/report.json); no blocks\n";
}

}  // namespace masonry::pipeline
