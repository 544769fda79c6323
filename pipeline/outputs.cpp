#include "pipeline/outputs.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "generator/blocks/block_forces.h"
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

void write_block_forces(gen::AtomicOutputDir& out, const FitStage& fit, const BlocksStage& b) {
  const auto forces = gen::block_thrust_forces(b.shell, fit.pf.topo, fit.net);
  Json blocks = Json::array();
  double lo = INFINITY, hi = 0.0;
  for (size_t k = 0; k < forces.size(); ++k) {
    const auto& f = forces[k];
    blocks.push_back({{"id", b.shell.info[k].id}, {"mean_N", f.mean_N}, {"max_N", f.max_N}, {"edges", f.edges},
                      {"nearest_edge", f.nearest >= 0 ? Json(f.nearest) : Json(nullptr)}});
    lo = std::min(lo, f.mean_N), hi = std::max(hi, f.mean_N);
  }
  Json j = {{"format", "masonry-block-forces/1"},
            {"source", "thrust network of the best fit (diagrams.json): mean and largest axial force |w_e| |e| of the edges "
                       "whose midpoint lies in the block's plan polygon; nearest_edge: none does, the edge nearest its centroid"},
            {"unit", "N"},
            {"range_mean_N", forces.empty() ? Json(nullptr) : Json({lo, hi})},
            {"blocks", blocks}};
  out.write("block_forces.json", j.dump(1) + "\n");
}

namespace {

// An interface's state as interfaces.json names it (the same rule for the LP's forces and the
// contact verdict's), counted into `counts`.
const char* interface_state(bool hinge, bool sliding, double normal_N, double tiny, int (&counts)[4]) {
  const int s = hinge ? 1 : sliding ? 2 : normal_N <= tiny ? 3 : 0;
  ++counts[s];
  return std::array<const char*, 4>{"compressed", "hinge", "sliding", "unloaded"}[size_t(s)];
}

Json state_counts(const int (&c)[4]) {
  return {{"compressed", c[0]}, {"hinge", c[1]}, {"sliding", c[2]}, {"unloaded", c[3]}};
}

}  // namespace

void write_interfaces(gen::AtomicOutputDir& out, const gen::BlockAssembly& a, const std::vector<verify::Interface>& interfaces,
                      const verify::RbeResult& r, const std::string& load, const verify::ContactResult* contact) {
  const bool valid = r.forces_valid && r.forces.size() == interfaces.size();
  const bool with_contact = contact && contact->forces.size() == interfaces.size();
  int contact_counts[4] = {0, 0, 0, 0};
  const double tiny = 1e-9 * std::max(r.total_weight_N, 1e-30);
  Json list = Json::array();
  int counts[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < interfaces.size(); ++i) {
    const auto& I = interfaces[i];
    Json poly = Json::array();
    for (const auto& p : I.polygon) poly.push_back({p.x(), p.y(), p.z()});
    Json e = {{"a", a.block_id(size_t(I.a))},
              {"b", I.b >= 0 ? Json(a.block_id(size_t(I.b))) : Json(nullptr)},
              {"support", I.b < 0 ? Json(a.support_id(size_t(-1 - I.b))) : Json(nullptr)},
              {"area_m2", I.area},
              {"normal", {I.normal.x(), I.normal.y(), I.normal.z()}},
              {"polygon", poly}};
    if (valid) {
      const auto& F = r.forces[i];
      const double shear = (F.resultant - F.resultant.dot(I.normal) * I.normal).norm();
      e["state"] = interface_state(F.hinge, F.sliding, F.normal_N, tiny, counts);
      e["normal_N"] = F.normal_N;
      e["shear_N"] = shear;
      e["resultant_N"] = {F.resultant.x(), F.resultant.y(), F.resultant.z()};
      e["friction_use"] = F.normal_N > tiny && a.friction > 0 ? Json(shear / (a.friction * F.normal_N)) : Json(nullptr);
      e["mean_stress_Pa"] = I.area > 0 ? Json(F.normal_N / I.area) : Json(nullptr);
      e["eccentricity"] = F.eccentricity;
      e["centre_of_pressure"] = {F.centre_of_pressure.x(), F.centre_of_pressure.y(), F.centre_of_pressure.z()};
    } else {
      e["state"] = "no_solution";
    }
    if (with_contact) {
      const auto& C = contact->forces[i];
      e["contact"] = {{"state", interface_state(C.hinge, C.sliding, C.normal_N, tiny, contact_counts)},
                      {"normal_N", C.normal_N},
                      {"shear_N", C.shear_N},
                      {"resultant_N", {C.resultant.x(), C.resultant.y(), C.resultant.z()}},
                      {"friction_use", C.normal_N > tiny && a.friction > 0 ? Json(C.shear_N / (a.friction * C.normal_N)) : Json(nullptr)},
                      {"eccentricity", C.eccentricity},
                      {"centre_of_pressure", {C.centre_of_pressure.x(), C.centre_of_pressure.y(), C.centre_of_pressure.z()}},
                      {"points", C.points},
                      {"open_points", C.open_points},
                      {"sliding_points", C.sliding_points}};
    }
    list.push_back(e);
  }
  Json j = {{"format", "masonry-interfaces/1"},
            {"frame", "toolkit: x, y plan, z up, metres (glTF files of the run: (x, z, -y))"},
            {"load", load},
            {"status", r.status},
            {"feasible", r.feasible},
            {"forces_valid", valid},
            {"solver", r.solver},
            {"friction", a.friction},
            {"total_weight_N", r.total_weight_N},
            {"load_factor", load == "none" ? Json(nullptr) : Json(r.load_factor)},
            {"counts", state_counts(counts)}};
  if (with_contact) {
    j["contact"] = {{"source", "the contact verdict's last converged state under self-weight (verify/contact.h): forces on block a; "
                               "hinge: loaded with some points open, sliding: every loaded point slips"},
                    {"status", contact->status},
                    {"gravity_reached", contact->gravity_reached},
                    {"counts", state_counts(contact_counts)}};
  }
  j["interfaces"] = list;
  out.write("interfaces.json", j.dump(1) + "\n");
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
