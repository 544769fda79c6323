// masonry form SCENE.json --out DIR: the structurally-informed form diagram (paper §4) alone.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "common.h"
#include "masonry/generator/errors.h"
#include "masonry/generator/form_generate.h"
#include "masonry/generator/output.h"
#include "masonry/generator/scene.h"

namespace masonry::cli {
namespace {

using namespace masonry::gen;

struct FormArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  bool quiet = false;
};

int run_form(const FormArgs& a) {
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry form] " << s << "\n";
  };
  Scene scene = load_scene(a.scene, a.sets);
  for (const auto& w : scene.warnings) std::cerr << a.scene << ": warning: " << w << "\n";
  if (scene.form_kind != "generate")
    throw InvalidInput(a.scene + ": /form_diagram: `masonry form` needs {\"generate\": {...}} (or --set form_diagram={\"generate\":{}})");
  log("meshing the domain, field, remeshing (target " + std::to_string(scene.generate.target_vertices) + " vertices)");
  PreparedForm pf = build_form_diagram(scene);
  const GeneratedForm& g = *pf.generated;
  for (const auto& w : g.warnings) std::cerr << a.scene << ": warning: " << w << "\n";
  log("domain mesh " + std::to_string(g.mesh.V.rows()) + " vertices; " + std::to_string(g.field.singularities.size()) +
      " singularities; Γ+ " + std::to_string(pf.form.vertices.rows()) + " vertices, " +
      std::to_string(pf.form.faces.size()) + " faces, " + std::to_string(pf.topo.edges.size()) + " unsupported edges");
  nlohmann::ordered_json r;
  r["scene"] = scene.name;
  r["command"] = "form";
  r["vertices"] = pf.form.vertices.rows();
  r["faces"] = pf.form.faces.size();
  r["unsupported_edges"] = pf.topo.edges.size();
  r["open_chains"] = pf.topo.chains.size();
  r["time_form_diagram_s"] = g.time_total_s;
  r["form_diagram"] = generated_form_report(g);
  r["warnings"] = scene.warnings;
  std::vector<double> z;
  for (Eigen::Index v = 0; v < pf.form.vertices.rows(); ++v) z.push_back(scene.target->height(pf.form.vertices(v, 0), pf.form.vertices(v, 1)));
  AtomicOutputDir out(a.out);
  out.write("form_diagram.json", form_diagram_json(pf.form, z));
  out.write("field.svg", field_svg(scene.domain, g));
  out.write("form.svg", form_plan_svg(scene.domain, pf.form, g.remesh.streamlines));
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  log("wrote " + a.out + "/{form_diagram.json, field.svg, form.svg, report.json}");
  return kExitOk;
}

}  // namespace

CLI::App* add_form_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FormArgs>();
  CLI::App* cmd = app.add_subcommand("form", "Generate the structurally-informed form diagram Γ+ (paper §4)");
  cmd->add_option("scene", args->scene, "Scene file with form_diagram.generate")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_form(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
