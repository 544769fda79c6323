#include "generator/io/scene.h"


#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "generator/core/errors.h"
#include "generator/core/input_file.h"
#include "generator/core/json_reader.h"
#include "generator/core/raster.h"
#include "generator/tna/metrics.h"
#include "generator/io/targets.h"

namespace masonry::gen {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

// Allowed keys per object path ("" = top level). Keys of later stages are accepted as-is.
const JsonReader::Schema& schema() {
  static const JsonReader::Schema s = {
      {"", {"name", "description", "target", "domain", "supports", "material", "loads", "form_diagram", "fit",
            "blocks", "simulation", "assembly"}},
      {"/target", {"function", "mesh", "heightmap", "size", "height"}},
      {"/domain", {"outer", "holes"}},
      {"/material", {"density", "thickness", "gravity"}},
      {"/form_diagram", {"grid", "file", "generate"}},
      {"/form_diagram/grid", {"nx", "ny", "snap_tolerance"}},
      {"/form_diagram/generate",
       {"vertices", "tolerance", "domain_vertices", "heuristics", "crease_angle_deg", "alpha", "omega",
        "anticlastic_threshold", "mbo_iterations", "miq_refine"}},
      {"/form_diagram/generate/heuristics", {"open_edges", "creases", "anticlastic"}},
      {"/blocks", {"count", "size", "thickness", "print_scale", "domain_vertices", "planar_joints", "straight_corner_deg", "reflex_move", "reflex_keep_areas"}},
      {"/fit",
       {"max_angle_deg", "beta", "reciprocal_method", "reciprocal_max_iterations", "anderson_depth", "max_iterations",
        "relative_tolerance", "patience", "move_form", "min_force_density_rel", "hausdorff_refine", "hausdorff", "hausdorff_error", "descent",
        "lbfgs_memory", "rms_height_tolerance", "method", "plan_weight", "reach_tolerance", "max_load_passes", "cg_iterations", "stall_tolerance", "max_force_density_bound"}},
  };
  return s;
}

using Reader = JsonReader;

// Documented input limits (scenes/README.md "Limits").
constexpr double kMinLength = 1e-6, kMaxLength = 1e6;  ///< [m] sizes and heights of targets
constexpr double kMaxSelfWeight = 1e12;                     ///< [N/m²] density × g × thickness

/// A form-diagram file must have vertices and faces whose indices exist, before anything indexes them.
void check_form_file(const FormDiagram& f, const std::string& where) {
  if (f.vertices.rows() < 3 || f.faces.empty()) throw InvalidInput(where + ": no vertices or no faces");
  if (f.vertices.rows() > kMaxFormVertices)
    throw InvalidInput(where + ": " + std::to_string(f.vertices.rows()) + " vertices (at most " + std::to_string(kMaxFormVertices) + ")");
  if (!f.vertices.allFinite()) throw InvalidInput(where + ": non-finite vertex coordinates");
  for (size_t i = 0; i < f.faces.size(); ++i) {
    if (f.faces[i].size() < 3) throw InvalidInput(where + ": face " + std::to_string(i) + " has fewer than 3 vertices");
    for (int v : f.faces[i])
      if (v < 0 || v >= f.vertices.rows())
        throw InvalidInput(where + ": face " + std::to_string(i) + " refers to vertex " + std::to_string(v) + " (the file has " +
                           std::to_string(f.vertices.rows()) + ")");
  }
}

std::string resolve(const std::string& scene_path, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute() || scene_path.empty()) return rel;
  return (fs::path(scene_path).parent_path() / p).lexically_normal().string();
}

}  // namespace


namespace {

void set_path(Json& root, const std::string& dotted, const Json& value, const std::string& where) {
  Json* cur = &root;
  std::stringstream ss(dotted);
  std::string part;
  std::vector<std::string> parts;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (parts.empty()) throw InvalidInput(where + ": --set needs path=value");
  if (dotted.back() == '.') throw InvalidInput(where + ": --set " + dotted + ": empty path element");  // getline drops it
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& k = parts[i];
    if (k.empty()) throw InvalidInput(where + ": --set " + dotted + ": empty path element");
    const bool last = i + 1 == parts.size();
    if (cur->is_array()) {
      size_t idx = 0;
      try {
        idx = std::stoul(k);
      } catch (...) {
        throw InvalidInput(where + ": --set " + dotted + ": '" + k + "' is not an array index");
      }
      if (idx >= cur->size()) throw InvalidInput(where + ": --set " + dotted + ": index " + k + " out of range");
      cur = &(*cur)[idx];
    } else {
      if (!cur->is_object()) *cur = Json::object();
      cur = &(*cur)[k];
    }
    if (last) *cur = value;
  }
}

}  // namespace

std::string apply_overrides(const std::string& text, const std::vector<std::string>& sets, const std::string& where) {
  if (sets.empty()) return text;
  Json root = parse_json(text, where);
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw InvalidInput("--set '" + s + "': expected path=value");
    const std::string key = s.substr(0, eq), raw = s.substr(eq + 1);
    Json value;
    try {
      value = parse_json(raw, "--set " + key);
    } catch (const InvalidInput& e) {
      const std::string why = e.what();
      // a number beyond the double range or too deep a value is an error, anything else that
      // is not JSON a bare string (bare strings need no quotes)
      if (why.find("out_of_range") != std::string::npos || why.find("nested deeper") != std::string::npos) throw;
      value = raw;
    }
    set_path(root, key, value, where);
  }
  return dump_json(root, "--set");
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_scene(apply_overrides(read_input_file(path, "scene file", kMaxJsonFileBytes), overrides, path), path);
}

namespace {

// Each section of the scene file, in the order they depend on each other.

/// /target → sc.target; returns the domain a mesh or heightmap implies (empty for a function).
Domain read_target(const Json& j, const Reader& r, Scene& sc) {
  Domain implied;
  if (!j.contains("target")) r.fail("/target", "missing (function, mesh or heightmap)");
  const Json& t = j["target"];
  if (!t.is_object()) r.fail("/target", "expected an object");
  const int kinds = t.contains("function") + t.contains("mesh") + t.contains("heightmap");
  if (kinds != 1) r.fail("/target", "give exactly one of function, mesh, heightmap");
  if (t.contains("function")) {
    sc.target_kind = TargetKind::Function;
    sc.target_source = r.string(t["function"], "/target/function");
    try {
      sc.target = make_expression_field(sc.target_source);
    } catch (const InvalidInput& e) {
      r.fail("/target/function", e.what());
    }
  } else if (t.contains("mesh")) {
    sc.target_kind = TargetKind::Mesh;
    sc.target_source = resolve(sc.path, r.string(t["mesh"], "/target/mesh"));
    const LoadedMesh m = load_mesh(sc.target_source, r.file() + ": /target/mesh");
    try {
      sc.target = make_mesh_field(m.V, m.F);
      implied = mesh_xy_domain(m.V, m.F);
    } catch (const InvalidInput& e) {
      r.fail("/target/mesh", sc.target_source + ": " + e.what());
    }
  } else {
    sc.target_kind = TargetKind::Heightmap;
    sc.target_source = resolve(sc.path, r.string(t["heightmap"], "/target/heightmap"));
    if (!t.contains("size")) r.fail("/target/size", "missing [size_x, size_y]");
    const Eigen::Vector2d size = r.point(t["size"], "/target/size");
    for (int k = 0; k < 2; ++k)
      if (!(size[k] >= kMinLength && size[k] <= kMaxLength))
        r.fail("/target/size/" + std::to_string(k), "must be in [" + std::to_string(kMinLength) + ", " + std::to_string(kMaxLength) + "] m");
    const double h = t.contains("height") ? r.number(t["height"], "/target/height") : 1.0;
    if (!(std::abs(h) <= kMaxLength)) r.fail("/target/height", "must be within ±" + std::to_string(kMaxLength) + " m");
    const std::string bytes = read_input_file(sc.target_source, "image", kMaxBinaryFileBytes, r.file() + ": /target/heightmap");
    raster::GreyImage img;
    try {
      img = raster::decode_grey_image(bytes, kMaxHeightmapPixels);
    } catch (const InvalidInput& e) {
      r.fail("/target/heightmap", "image '" + sc.target_source + "' " + e.what());
    }
    try {
      sc.target = make_image_field(std::move(img.pixels), img.width, img.height, size.x(), size.y(), h);
    } catch (const InvalidInput& e) {
      r.fail("/target", e.what());
    }
    implied.outer = {{0, 0}, {size.x(), 0}, {size.x(), size.y()}, {0, size.y()}};
  }
  return implied;
}

/// /domain, else the one the target implies (a function target needs one unless Γ is a file).
void read_domain(const Json& j, const Reader& r, const Domain& implied, Scene& sc) {
  if (j.contains("domain")) {
    const Json& d = j["domain"];
    if (!d.is_object()) r.fail("/domain", "expected an object with outer (and holes)");
    if (!d.contains("outer")) r.fail("/domain/outer", "missing");
    sc.domain.outer = r.points(d["outer"], "/domain/outer");
    if (d.contains("holes")) {
      if (!d["holes"].is_array()) r.fail("/domain/holes", "expected a list of polygons");
      for (size_t h = 0; h < d["holes"].size(); ++h)
        sc.domain.holes.push_back(r.points(d["holes"][h], "/domain/holes/" + std::to_string(h)));
    }
  } else if (sc.target_kind == TargetKind::Function) {
    const bool from_file = j.contains("form_diagram") && j["form_diagram"].is_object() && j["form_diagram"].contains("file");
    if (!from_file) r.fail("/domain", "required for a function target");
  } else {
    sc.domain = implied;
  }
  if (!sc.domain.outer.empty())
    validate_and_normalise(sc.domain, r.file() + (j.contains("domain") ? ": /domain" : ": /target (the domain it implies)"));
}

SupportSpec read_support(const Json& e, const std::string& w, const Reader& r, const Domain& domain) {
  if (!e.is_object() || e.size() != 1) r.fail(w, "expected one of {boundary}, {polyline}, {point}");
  SupportSpec spec;
  if (e.contains("boundary")) {
    const std::string b = r.string(e["boundary"], w + "/boundary");
    if (b == "outer") spec.kind = SupportSpec::Kind::BoundaryOuter;
    else if (b == "all") spec.kind = SupportSpec::Kind::BoundaryAll;
    else r.fail(w + "/boundary", "expected \"outer\" or \"all\"");
  } else if (e.contains("polyline")) {
    spec.kind = SupportSpec::Kind::Polyline;
    spec.points = r.points(e["polyline"], w + "/polyline");
    if (spec.points.size() < 2) r.fail(w + "/polyline", "needs at least 2 points");
    double len = 0;
    for (size_t k = 0; k + 1 < spec.points.size(); ++k) len += (spec.points[k + 1] - spec.points[k]).norm();
    if (!(len > 0)) r.fail(w + "/polyline", "has zero length");
  } else if (e.contains("point")) {
    spec.kind = SupportSpec::Kind::Point;
    spec.points = {r.point(e["point"], w + "/point")};
  } else {
    r.fail(w, "expected one of boundary, polyline, point");
  }
  if (!domain.outer.empty()) {
    const Eigen::Vector2d lo = domain.outer[0];
    double diag = 0;
    for (const auto& p : domain.outer) diag = std::max(diag, (p - lo).norm());
    for (const auto& p : spec.points)
      if (!contains(domain, p, 1e-9 * diag))
        r.fail(w, "point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ") is outside the domain");
  }
  return spec;
}

/// /supports (default: the outer boundary).
void read_supports(const Json& j, const Reader& r, Scene& sc) {
  if (j.contains("supports")) {
    const Json& s = j["supports"];
    if (!s.is_array()) r.fail("/supports", "expected a list");
    if (s.empty()) r.fail("/supports", "no supports: an unsupported structure cannot stand");
    for (size_t i = 0; i < s.size(); ++i) sc.supports.push_back(read_support(s[i], "/supports/" + std::to_string(i), r, sc.domain));
  }
  if (sc.supports.empty()) sc.supports.push_back({SupportSpec::Kind::BoundaryOuter, {}});
}

/// /material and /loads.
void read_material(const Json& j, const Reader& r, Scene& sc) {
  if (j.contains("material")) {
    const Json& m = j["material"];
    if (!m.is_object()) r.fail("/material", "expected an object");
    if (m.contains("density")) sc.material.density_kg_m3 = r.positive(m["density"], "/material/density");
    if (m.contains("thickness")) sc.material.thickness_m = r.positive(m["thickness"], "/material/thickness");
    if (m.contains("gravity")) sc.material.gravity_m_s2 = r.positive(m["gravity"], "/material/gravity");
  }
  if (j.contains("loads")) {
    const std::string l = r.string(j["loads"], "/loads");
    if (l == "surface") sc.loads = LoadModel::Surface;
    else if (l == "projected") sc.loads = LoadModel::Projected;
    else r.fail("/loads", "expected \"surface\" or \"projected\"");
  }
}

FormGenerateOptions read_generate(const Json& g, const Reader& r) {
  const std::string w = "/form_diagram/generate";
  if (!g.is_object()) r.fail(w, "expected an object");
  FormGenerateOptions go;
  if (g.contains("vertices")) go.target_vertices = r.integer(g["vertices"], w + "/vertices", 16, kMaxFormVertices);
  if (g.contains("tolerance")) go.remesh.tolerance = r.positive(g["tolerance"], w + "/tolerance");
  if (g.contains("domain_vertices")) go.domain_vertices = r.integer(g["domain_vertices"], w + "/domain_vertices", 100, kMaxDomainVertices);
  if (g.contains("heuristics")) {
    const Json& h = g["heuristics"];
    if (!h.is_object()) r.fail(w + "/heuristics", "expected an object");
    go.flow.open_edges = r.boolean(h, "open_edges", w + "/heuristics", go.flow.open_edges);
    go.flow.creases = r.boolean(h, "creases", w + "/heuristics", go.flow.creases);
    go.flow.anticlastic = r.boolean(h, "anticlastic", w + "/heuristics", go.flow.anticlastic);
  }
  if (g.contains("crease_angle_deg")) {
    go.flow.crease_angle_deg = r.positive(g["crease_angle_deg"], w + "/crease_angle_deg");
    if (go.flow.crease_angle_deg >= 90) r.fail(w + "/crease_angle_deg", "must be below 90");
  }
  if (g.contains("alpha")) {
    go.flow.alpha = r.number(g["alpha"], w + "/alpha");
    if (go.flow.alpha < 0 || go.flow.alpha >= 1) r.fail(w + "/alpha", "must be in [0, 1)");
  }
  if (g.contains("omega")) go.flow.omega = r.positive(g["omega"], w + "/omega");
  if (g.contains("anticlastic_threshold"))
    go.flow.anticlastic_threshold = r.positive(g["anticlastic_threshold"], w + "/anticlastic_threshold");
  go.field.mbo_iterations = r.integer(g, "mbo_iterations", w, go.field.mbo_iterations, 0, 10000);
  go.field.miq_refine = r.boolean(g, "miq_refine", w, go.field.miq_refine);
  return go;
}

/// /form_diagram: grid (default), file or generate.
void read_form_diagram(const Json& j, const Reader& r, Scene& sc) {
  if (j.contains("form_diagram")) {
    const Json& f = j["form_diagram"];
    if (!f.is_object() || f.size() != 1) r.fail("/form_diagram", "expected one of {grid}, {file}, {generate}");
    if (f.contains("grid")) {
      const Json& g = f["grid"];
      if (!g.is_object()) r.fail("/form_diagram/grid", "expected an object");
      GridSpec grid;
      grid.nx = r.integer(g, "nx", "/form_diagram/grid", grid.nx, 1, 2000);
      grid.ny = r.integer(g, "ny", "/form_diagram/grid", grid.ny, 1, 2000);
      if (static_cast<long long>(grid.nx + 1) * (grid.ny + 1) > kMaxFormVertices)
        r.fail("/form_diagram/grid", "(nx + 1)(ny + 1) = " + std::to_string(static_cast<long long>(grid.nx + 1) * (grid.ny + 1)) +
                                         " vertices (at most " + std::to_string(kMaxFormVertices) + ")");
      if (g.contains("snap_tolerance")) grid.snap_tolerance = r.positive(g["snap_tolerance"], "/form_diagram/grid/snap_tolerance");
      sc.form = grid;
    } else if (f.contains("file")) {
      sc.form = FormFileSpec{resolve(sc.path, r.string(f["file"], "/form_diagram/file"))};
    } else if (f.contains("generate")) {
      sc.form = read_generate(f["generate"], r);
    } else {
      r.fail("/form_diagram", "expected one of grid, file, generate");
    }
  }
  if (!std::holds_alternative<FormFileSpec>(sc.form) && sc.domain.outer.empty())
    r.fail("/domain", std::string("a ") + (sc.generates_form() ? "generate" : "grid") + " form diagram needs a domain");
}

/// /blocks (§6). A blocks.thickness other than material.thickness is reported: the fit's
/// self-weight uses material.thickness (a uniform self-weight scales the forces, not the shape).
void read_blocks(const Json& j, const Reader& r, Scene& sc) {
  auto& bo = sc.blocks;
  bool thickness_set = false;
  if (j.contains("blocks")) {
    const Json& b = j["blocks"];
    if (!b.is_object()) r.fail("/blocks", "expected an object");
    bo.count = r.integer(b, "count", "/blocks", bo.count, 2, kMaxBlocks);
    if (b.contains("size")) bo.size = r.positive(b["size"], "/blocks/size");
    if (b.contains("thickness")) bo.thickness = r.positive(b["thickness"], "/blocks/thickness"), thickness_set = true;
    if (b.contains("print_scale")) sc.print_scale = r.positive(b["print_scale"], "/blocks/print_scale");
    bo.domain_vertices = r.integer(b, "domain_vertices", "/blocks", bo.domain_vertices, 100, kMaxDomainVertices);
    bo.planar_joints = r.boolean(b, "planar_joints", "/blocks", bo.planar_joints);
    bo.straight_corner_deg = r.num(b, "straight_corner_deg", "/blocks", bo.straight_corner_deg, 0.0, 45.0);
    bo.reflex_move_fraction = r.num(b, "reflex_move", "/blocks", bo.reflex_move_fraction, 0.0, 0.5);
    bo.reflex_keep_areas = r.boolean(b, "reflex_keep_areas", "/blocks", bo.reflex_keep_areas);
  }
  if (!thickness_set) bo.thickness = sc.material.thickness_m;
  else if (bo.thickness != sc.material.thickness_m)
    sc.warnings.push_back("/blocks/thickness: " + std::to_string(bo.thickness) + " m differs from /material/thickness " +
                          std::to_string(sc.material.thickness_m) +
                          " m; the fit's self-weight (forces, not the shape) uses /material/thickness");
  if (const auto* g = sc.generate()) bo.heuristics = g->flow;
}

/// /fit (rho and loads from the material).
void read_fit(const Json& j, const Reader& r, Scene& sc) {
  auto& fo = sc.fit;
  fo.loads = sc.loads;
  fo.rho_N_per_m2 = sc.material.rho();
  if (!(fo.rho_N_per_m2 <= kMaxSelfWeight))
    r.fail("/material", "density × gravity × thickness = " + std::to_string(fo.rho_N_per_m2) + " N/m² (at most " +
                            std::to_string(kMaxSelfWeight) + ")");
  if (!j.contains("fit")) return;
  const Json& f = j["fit"];
  const std::string P = "/fit";
  if (!f.is_object()) r.fail(P, "expected an object");
  if (f.contains("max_angle_deg")) fo.reciprocal.max_angle_deg = r.positive(f["max_angle_deg"], "/fit/max_angle_deg");
  if (f.contains("beta")) {
    fo.reciprocal.beta = r.number(f["beta"], "/fit/beta");
    if (fo.reciprocal.beta < 0 || fo.reciprocal.beta > 1) r.fail("/fit/beta", "must be in [0, 1]");
  }
  if (f.contains("reciprocal_method")) {
    const std::string m = r.string(f["reciprocal_method"], "/fit/reciprocal_method");
    if (m == "direct") fo.reciprocal.method = ReciprocalOptions::Method::Direct;
    else if (m == "paper") fo.reciprocal.method = ReciprocalOptions::Method::Paper;
    else r.fail("/fit/reciprocal_method", "expected \"direct\" or \"paper\"");
  }
  fo.reciprocal.max_iterations = r.integer(f, "reciprocal_max_iterations", P, fo.reciprocal.max_iterations, 1, 10000000);
  fo.reciprocal.anderson_depth = r.integer(f, "anderson_depth", P, fo.reciprocal.anderson_depth, 0, 50);
  fo.max_iterations = r.integer(f, "max_iterations", P, fo.max_iterations, 0, 10000000);
  if (f.contains("relative_tolerance")) fo.relative_tolerance = r.positive(f["relative_tolerance"], "/fit/relative_tolerance");
  if (f.contains("rms_height_tolerance"))
    fo.rms_height_tolerance_rel = r.positive(f["rms_height_tolerance"], "/fit/rms_height_tolerance");
  fo.patience = r.integer(f, "patience", P, fo.patience, 1, 1000000);
  fo.move_form = r.boolean(f, "move_form", P, fo.move_form);
  if (f.contains("descent")) {
    const std::string m = r.string(f["descent"], "/fit/descent");
    if (m == "lbfgs") fo.descent = BestFitOptions::Descent::Lbfgs;
    else if (m == "gradient") fo.descent = BestFitOptions::Descent::Gradient;
    else r.fail("/fit/descent", "expected \"lbfgs\" or \"gradient\"");
  }
  fo.lbfgs_memory = r.integer(f, "lbfgs_memory", P, fo.lbfgs_memory, 1, 100);
  if (f.contains("method")) {
    const std::string m = r.string(f["method"], "/fit/method");
    if (m == "equilibrium") fo.method = BestFitOptions::Method::Equilibrium;
    else if (m == "reciprocal") fo.method = BestFitOptions::Method::Reciprocal;
    else r.fail("/fit/method", "expected \"equilibrium\" or \"reciprocal\"");
  }
  if (f.contains("plan_weight")) fo.plan_weight = r.positive(f["plan_weight"], "/fit/plan_weight");
  if (f.contains("reach_tolerance")) fo.reach_tolerance_rel = r.positive(f["reach_tolerance"], "/fit/reach_tolerance");
  fo.max_load_passes = r.integer(f, "max_load_passes", P, fo.max_load_passes, 1, 1000);
  fo.cg_iterations = r.integer(f, "cg_iterations", P, fo.cg_iterations, 1, 100000);
  if (f.contains("max_force_density_bound"))
    fo.max_force_density_bound = r.positive(f["max_force_density_bound"], "/fit/max_force_density_bound");
  if (f.contains("stall_tolerance")) fo.stall_tolerance = r.positive(f["stall_tolerance"], "/fit/stall_tolerance");
  if (f.contains("min_force_density_rel")) {
    fo.min_force_density_rel = r.positive(f["min_force_density_rel"], "/fit/min_force_density_rel");
    if (fo.min_force_density_rel >= 1)  // w >= rel × mean(w) leaves only equal w at 1 and nothing above
      r.fail("/fit/min_force_density_rel", "must be below 1 (every force density w >= this × the mean w)");
  }
  if (f.contains("hausdorff_refine"))
    sc.hausdorff_refine = r.integer(f["hausdorff_refine"], "/fit/hausdorff_refine", 1, kMaxHausdorffRefine);
  sc.hausdorff = r.boolean(f, "hausdorff", P, sc.hausdorff);
  sc.hausdorff_error = r.num(f, "hausdorff_error", P, sc.hausdorff_error, 1e-8, 0.1);
}

// A planar target (any tilt) cannot be a vault under vertical loads (plane_deviation): refused
// when its heights on a 33 x 33 grid over the form diagram's bounding box (a few vertices of a
// curved surface can be coplanar: a paraboloid's four corners) deviate from their least-squares
// plane by at most 1e-9 of the plan's diagonal (the fit diverged or ended not_reachable).
void check_not_planar(const HeightField& target, const Eigen::MatrixX2d& xy, const std::string& path) {
  if (xy.rows() < 3) return;
  const Eigen::RowVector2d lo = xy.colwise().minCoeff(), hi = xy.colwise().maxCoeff();
  constexpr int n = 33;
  Eigen::MatrixX3d P(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = lo.x() + (hi.x() - lo.x()) * i / (n - 1), y = lo.y() + (hi.y() - lo.y()) * j / (n - 1);
      P.row(i * n + j) << x, y, target.height(x, y);
    }
  const double dev = plane_deviation(P);
  const double diag = (hi - lo).norm();
  if (dev <= 1e-9 * diag)
    throw InvalidInput(path + ": /target: the surface is planar (its heights deviate from a plane by " + std::to_string(dev) +
                       " m over a " + std::to_string(diag) + " m plan): a masonry vault under vertical loads needs curvature");
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& path) {
  Scene sc;
  sc.path = path;
  const Reader r(path, &sc.warnings);
  const Json j = r.parse_object(text);
  r.known(j, "", schema());
  sc.name = j.contains("name") ? r.string(j["name"], "/name") : fs::path(path).stem().string();
  const Domain implied = read_target(j, r, sc);
  read_domain(j, r, implied, sc);
  read_supports(j, r, sc);
  read_material(j, r, sc);
  read_form_diagram(j, r, sc);
  read_blocks(j, r, sc);
  read_fit(j, r, sc);
  return sc;
}

PreparedForm build_form_diagram(const Scene& sc) {
  PreparedForm out;
  const std::string where = (sc.path.empty() ? std::string("<scene>") : sc.path) + ": /form_diagram";
  if (const auto* file = std::get_if<FormFileSpec>(&sc.form)) {
    out.form = read_form_diagram_json(file->path);
    check_form_file(out.form, sc.path + ": /form_diagram/file: " + file->path);
    bool any = false;
    for (char s : out.form.supported) any = any || s;
    // explicit scene supports are added to the file's own
    const double diag = (out.form.vertices.colwise().maxCoeff() - out.form.vertices.colwise().minCoeff()).norm();
    if (!any) apply_supports(out.form, sc.supports, 1e-6 * diag);
  } else if (const auto* gen = sc.generate()) {
    if (!sc.target) throw InvalidInput(where + "/generate: needs a target surface");
    auto g = std::make_shared<GeneratedForm>(generate_form_diagram(sc.domain, *sc.target, sc.supports, *gen, where + "/generate"));
    out.form = g->form;
    out.generated = g;
  } else {
    try {
      const auto& grid = std::get<GridSpec>(sc.form);
      out.form = make_grid_form_diagram(sc.domain, grid.nx, grid.ny, sc.supports, grid.snap_tolerance);
    } catch (const InvalidInput& e) {
      throw InvalidInput(sc.path + ": " + e.what());
    }
  }
  if (sc.target) {
    for (Eigen::Index v = 0; v < out.form.vertices.rows(); ++v) {
      const double h = sc.target->height(out.form.vertices(v, 0), out.form.vertices(v, 1));
      if (!(std::abs(h) <= kMaxLength))
        throw InvalidInput(sc.path + ": /target: height " + std::to_string(h) + " at (" + std::to_string(out.form.vertices(v, 0)) +
                           ", " + std::to_string(out.form.vertices(v, 1)) + ") is not finite or beyond ±" +
                           std::to_string(kMaxLength) + " m");
      if (out.form.supported[v]) out.form.support_z[v] = h;
    }
  }
  out.topo = prepare_form_diagram(out.form, where);
  if (out.topo.unsupported.empty() || out.topo.edges.empty())
    throw InvalidInput(where + ": every vertex of the form diagram is supported (" + std::to_string(out.form.vertices.rows()) +
                       " vertices): nothing to fit; use a finer form diagram or fewer supports");
  if (sc.target) check_not_planar(*sc.target, out.form.vertices, sc.path);
  return out;
}

}  // namespace masonry::gen
