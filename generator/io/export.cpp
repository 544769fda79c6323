#include "generator/io/export.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "generator/core/gltf_util.h"
#include "generator/core/errors.h"
#include "generator/core/raster.h"
#include "generator/core/svg.h"

namespace masonry::gen {
namespace {

Eigen::Vector3d course_colour(int course) {
  static const double pal[8][3] = {{0.80, 0.45, 0.30}, {0.85, 0.70, 0.40}, {0.55, 0.65, 0.45}, {0.45, 0.60, 0.75},
                                   {0.70, 0.55, 0.75}, {0.85, 0.55, 0.55}, {0.60, 0.75, 0.70}, {0.75, 0.70, 0.60}};
  const auto& c = pal[course % 8];
  return {c[0], c[1], c[2]};
}

std::string hex(const Eigen::Vector3d& c) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", int(255 * c[0]), int(255 * c[1]), int(255 * c[2]));
  return b;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

namespace {

// Physics of one body in both drafts engines read: OMI_physics_body/OMI_physics_shape (convex
// shapes referencing a mesh) and KHR_physics_rigid_bodies (collider geometry = the convex hull
// of a node's mesh). `motion` on the body's node (dynamic: with its mass; static bodies have
// colliders and no KHR motion), colliders on the node itself (one convex shape) or on child
// nodes (one per convex piece, whose mesh sits on a node outside the scene: not drawn).
struct PhysicsWriter {
  tinygltf::Model& m;
  tinygltf::Value::Array omi_shapes;

  int shape(int mesh) {
    tinygltf::Value::Object sh, conv;
    sh["type"] = tinygltf::Value(std::string("convex"));
    conv["mesh"] = tinygltf::Value(mesh);
    sh["convex"] = tinygltf::Value(conv);
    omi_shapes.push_back(tinygltf::Value(sh));
    return static_cast<int>(omi_shapes.size() - 1);
  }
  void collider(tinygltf::Node& n, int mesh, int mesh_node) {
    tinygltf::Value::Object omi = n.extensions.count("OMI_physics_body") ? n.extensions["OMI_physics_body"].Get<tinygltf::Value::Object>()
                                                                          : tinygltf::Value::Object{};
    tinygltf::Value::Object oc;
    oc["shape"] = tinygltf::Value(shape(mesh));
    omi["collider"] = tinygltf::Value(oc);
    n.extensions["OMI_physics_body"] = tinygltf::Value(omi);
    tinygltf::Value::Object khr = n.extensions.count("KHR_physics_rigid_bodies")
                                      ? n.extensions["KHR_physics_rigid_bodies"].Get<tinygltf::Value::Object>()
                                      : tinygltf::Value::Object{};
    tinygltf::Value::Object geom, kc;
    geom["node"] = tinygltf::Value(mesh_node);
    geom["convexHull"] = tinygltf::Value(true);
    kc["geometry"] = tinygltf::Value(geom);
    kc["physicsMaterial"] = tinygltf::Value(0);
    khr["collider"] = tinygltf::Value(kc);
    n.extensions["KHR_physics_rigid_bodies"] = tinygltf::Value(khr);
  }
  void motion(tinygltf::Node& n, bool dynamic, double mass) {
    tinygltf::Value::Object omi, om;
    om["type"] = tinygltf::Value(std::string(dynamic ? "dynamic" : "static"));
    if (dynamic) om["mass"] = tinygltf::Value(mass);
    omi["motion"] = tinygltf::Value(om);
    n.extensions["OMI_physics_body"] = tinygltf::Value(omi);
    if (!dynamic) return;
    tinygltf::Value::Object khr, km;
    km["mass"] = tinygltf::Value(mass);
    khr["motion"] = tinygltf::Value(km);
    n.extensions["KHR_physics_rigid_bodies"] = tinygltf::Value(khr);
  }
  void finish(double friction, double restitution) {
    tinygltf::Value::Object omi;
    omi["shapes"] = tinygltf::Value(omi_shapes);
    m.extensions["OMI_physics_shape"] = tinygltf::Value(omi);
    tinygltf::Value::Object mat, khr;
    mat["staticFriction"] = tinygltf::Value(friction);
    mat["dynamicFriction"] = tinygltf::Value(friction);
    mat["restitution"] = tinygltf::Value(restitution);
    mat["frictionCombine"] = tinygltf::Value(std::string("minimum"));
    mat["restitutionCombine"] = tinygltf::Value(std::string("minimum"));
    khr["physicsMaterials"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(mat)});
    m.extensions["KHR_physics_rigid_bodies"] = tinygltf::Value(khr);
    m.extensionsUsed = {"OMI_physics_body", "OMI_physics_shape", "KHR_physics_rigid_bodies"};
  }
};

}  // namespace

std::string blocks_glb(const ShellBlocks& t, const std::vector<Block>& supports, const ExportOptions& o) {
  using namespace gltf;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "masonry";
  m.asset.extras = tinygltf::Value(tinygltf::Value::Object{
      {"frame", tinygltf::Value(std::string("glTF +Y up, metres: a toolkit point (x, y, z), Z up, is written as (x, z, -y)"))}});
  m.buffers.resize(1);
  tinygltf::Scene scene;
  PhysicsWriter phys{m, {}};
  std::map<int, int> course_mat;
  const int support_mat = add_material(m, "support", 0.35, 0.35, 0.38);
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& inf = t.info[b];
    if (!course_mat.count(inf.course % 8)) {
      const Eigen::Vector3d c = course_colour(inf.course);
      course_mat[inf.course % 8] = add_material(m, "course_" + std::to_string(inf.course % 8), c[0], c[1], c[2]);
    }
  }
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& inf = t.info[b];
    const bool fixed = b < o.fixed.size() && o.fixed[b];
    const std::vector<Block>* pieces = b < o.collision_pieces.size() && !o.collision_pieces[b].empty() ? &o.collision_pieces[b] : nullptr;
    tinygltf::Node n;
    n.name = block_name(inf.id);
    n.mesh = add_block_mesh(m, t.solids[b], inf.mass.centroid, course_mat[inf.course % 8]);
    n.translation = translation(inf.mass.centroid);
    tinygltf::Value::Object ex;
    ex["id"] = tinygltf::Value(inf.id);
    ex["course"] = tinygltf::Value(inf.course);
    ex["mass_kg"] = tinygltf::Value(inf.mass.volume * o.density_kg_m3);
    ex["volume_m3"] = tinygltf::Value(inf.mass.volume);
    ex["friction"] = tinygltf::Value(o.friction);
    ex["restitution"] = tinygltf::Value(o.restitution);
    ex["supported"] = tinygltf::Value(inf.supported);
    ex["fixed"] = tinygltf::Value(fixed);
    ex["convex"] = tinygltf::Value(inf.convex);
    tinygltf::Value::Array nb;
    for (int x : inf.neighbours) nb.push_back(tinygltf::Value(x));
    ex["neighbours"] = tinygltf::Value(nb);
    ex["collision"] = tinygltf::Value(pieces ? std::to_string(pieces->size()) + " convex pieces (child nodes), as simulated"
                                             : std::string("convex hull of the render mesh"));
    n.extras = tinygltf::Value(ex);
    if (o.omi_physics) {
      phys.motion(n, !fixed, inf.mass.volume * o.density_kg_m3);
      if (!pieces) phys.collider(n, n.mesh, int(m.nodes.size()));
    }
    const int node = int(m.nodes.size());
    scene.nodes.push_back(node);
    m.nodes.push_back(n);
    if (o.omi_physics && pieces)
      for (size_t k = 0; k < pieces->size(); ++k) {
        tinygltf::Node c, geometry;
        c.name = block_name(inf.id) + "_piece_" + std::to_string(k);
        geometry.name = c.name + "_geometry";  // outside the scene: referenced by the collider only
        geometry.mesh = add_block_mesh(m, (*pieces)[k], inf.mass.centroid, -1);
        phys.collider(c, geometry.mesh, int(m.nodes.size()) + 1);
        m.nodes[size_t(node)].children.push_back(int(m.nodes.size()));
        m.nodes.push_back(c);
        m.nodes.push_back(geometry);
      }
  }
  for (size_t s = 0; s < supports.size(); ++s) {
    tinygltf::Node n;
    n.name = "support_" + std::to_string(s);
    const Eigen::Vector3d c = supports[s].vertices.colwise().mean();
    n.mesh = add_block_mesh(m, supports[s], c, support_mat);
    n.translation = translation(c);
    tinygltf::Value::Object ex;
    ex["static"] = tinygltf::Value(true);
    n.extras = tinygltf::Value(ex);
    if (o.omi_physics) {
      phys.motion(n, false, 0.0);
      phys.collider(n, n.mesh, int(m.nodes.size()));
    }
    scene.nodes.push_back(int(m.nodes.size()));
    m.nodes.push_back(n);
  }
  if (o.omi_physics) phys.finish(o.friction, o.restitution);
  return gltf::write_glb(m, scene);
}

std::string blocks_obj(const ShellBlocks& t, const std::vector<Block>& supports) {
  std::ostringstream s;
  s << "# masonry blocks: " << t.solids.size() << " blocks, " << supports.size() << " supports; metres, +Y up\n";
  int base = 1;
  auto emit = [&](const Block& b, const std::string& name) {
    s << "o " << name << "\n";
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const Eigen::Vector3d p = gltf::to_gltf(b.vertices.row(v).transpose());  // +Y up, as OBJ tools read it
      s << "v " << num(p.x()) << " " << num(p.y()) << " " << num(p.z()) << "\n";
    }
    for (const auto& f : b.faces) {
      s << "f";
      for (int v : f) s << " " << base + v;
      s << "\n";
    }
    base += int(b.vertices.rows());
  };
  for (size_t b = 0; b < t.solids.size(); ++b) emit(t.solids[b], block_name(t.info[b].id));
  for (size_t b = 0; b < supports.size(); ++b) emit(supports[b], "support_" + std::to_string(b));
  return s.str();
}

std::string blocks_plan_svg(const Domain& domain, const ShellBlocks& t) {
  using namespace svg;
  Eigen::MatrixX2d P(Eigen::Index(domain.outer.size()), 2);
  for (size_t i = 0; i < domain.outer.size(); ++i) P.row(Eigen::Index(i)) = domain.outer[i];
  const Frame fr(P);
  std::ostringstream s;
  s << svg_header(fr, "block pattern");
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    s << "<polygon points=\"";
    for (int v : inf.polygon) s << px(fr.x(t.points(v, 0))) << "," << px(fr.y(t.points(v, 1))) << " ";
    s << "\" fill=\"" << hex(course_colour(inf.course)) << "\" stroke=\"#222\" stroke-width=\"0.8\"/>\n";
  }
  const double fs = std::clamp(0.25 * std::sqrt(fr.scale * fr.scale * 1.0 / std::max<size_t>(1, t.info.size())) * 1.0, 5.0, 11.0);
  for (size_t b = 0; b < t.info.size(); ++b) {
    const Eigen::Vector3d c = t.info[b].mass.centroid;
    s << "<text x=\"" << px(fr.x(c.x())) << "\" y=\"" << px(fr.y(c.y()) + 0.35 * fs) << "\" font-size=\"" << px(fs)
      << "\" font-family=\"sans-serif\" text-anchor=\"middle\">" << b << "</text>\n";
  }
  for (const auto& e : t.open_edge_points)
    s << "<line x1=\"" << px(fr.x(t.points(e[0], 0))) << "\" y1=\"" << px(fr.y(t.points(e[0], 1))) << "\" x2=\""
      << px(fr.x(t.points(e[1], 0))) << "\" y2=\"" << px(fr.y(t.points(e[1], 1))) << "\" stroke=\"#d35400\" stroke-width=\"3\"/>\n";
  for (Eigen::Index v = 0; v < t.points.rows(); ++v)
    if (t.point_supported[size_t(v)])
      s << "<rect x=\"" << px(fr.x(t.points(v, 0)) - 2.5) << "\" y=\"" << px(fr.y(t.points(v, 1)) - 2.5)
        << "\" width=\"5\" height=\"5\" fill=\"#333\"/>\n";
  s << "<text x=\"" << px(fr.margin) << "\" y=\"" << px(fr.height - 45) << "\" font-size=\"12\" font-family=\"sans-serif\">"
    << t.info.size() << " blocks (" << t.metrics.hexagons << " hexagons), colour = course; open edges orange, supports squares"
    << "</text>\n</svg>\n";
  return s.str();
}

std::string blocks_render_png(const ShellBlocks& t, const std::vector<Block>& supports, int W, int H) {
  // View: azimuth -35°, elevation 35°, orthographic; Lambert shading, course colours.
  const double az = -35.0 * M_PI / 180.0, el = 35.0 * M_PI / 180.0;
  const Eigen::Vector3d fwd(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), -std::sin(el));
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized(), up = right.cross(fwd);
  const Eigen::Vector3d light = (-fwd + 0.6 * up + 0.3 * right).normalized();
  std::vector<const Block*> all;
  std::vector<Eigen::Vector3d> colour;
  for (size_t b = 0; b < t.solids.size(); ++b) {  // course colour, each block slightly varied
    const double jitter = 0.82 + 0.18 * double((b * 2654435761u) % 1000) / 999.0;
    all.push_back(&t.solids[b]), colour.push_back(jitter * course_colour(t.info[b].course));
  }
  for (const auto& s : supports) all.push_back(&s), colour.push_back({0.4, 0.4, 0.42});
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Block* b : all)
    for (Eigen::Index v = 0; v < b->vertices.rows(); ++v) {
      const Eigen::Vector3d p = b->vertices.row(v);
      xmin = std::min(xmin, p.dot(right)), xmax = std::max(xmax, p.dot(right));
      ymin = std::min(ymin, p.dot(up)), ymax = std::max(ymax, p.dot(up));
    }
  const double sc = 0.9 * std::min(W / std::max(xmax - xmin, 1e-12), H / std::max(ymax - ymin, 1e-12));
  const double ox = 0.5 * (W - sc * (xmax - xmin)), oy = 0.5 * (H - sc * (ymax - ymin));
  raster::Image img(W, H, 245);
  for (size_t bi = 0; bi < all.size(); ++bi) {
    const Block& b = *all[bi];
    for (const auto& f : b.faces)
      for (size_t k = 1; k + 1 < f.size(); ++k) {
        const Eigen::Vector3d p[3] = {b.vertices.row(f[0]), b.vertices.row(f[k]), b.vertices.row(f[k + 1])};
        const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
        if (n.dot(fwd) >= 0) continue;  // back face
        const double shade = 0.35 + 0.65 * std::max(0.0, n.dot(light));
        Eigen::Vector3d s[3];
        for (int i = 0; i < 3; ++i)
          s[i] = {ox + sc * (p[i].dot(right) - xmin), H - (oy + sc * (p[i].dot(up) - ymin)), p[i].dot(fwd)};
        raster::fill_triangle(img, s[0], s[1], s[2], shade * colour[bi]);
      }
  }
  return raster::encode_png(img);
}

}  // namespace masonry::gen
