#include "generator/io/export.h"

#include <minizip/zip.h>
#include <unistd.h>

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

std::string block_name(int id) {
  char b[16];
  std::snprintf(b, sizeof b, "B%04d", id);
  return b;
}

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

Eigen::Vector3d up_of(const ShellBlocks& t, int b) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int v : t.info[size_t(b)].polygon) n += t.normals.row(v).transpose();
  return n.normalized();
}

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

std::string block_stl(const Block& b, double print_scale, const std::string& name) {
  std::string s(80, '\0');
  const std::string head = "masonry " + name + " (mm)";
  std::memcpy(s.data(), head.data(), std::min<size_t>(80, head.size()));
  std::uint32_t n = 0;
  for (const auto& f : b.faces) n += std::uint32_t(f.size() - 2);
  put(s, n);
  const double k = 1000.0 * print_scale;
  for (const auto& f : b.faces)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      const Eigen::Vector3d a = b.vertices.row(f[0]), c = b.vertices.row(f[i]), d = b.vertices.row(f[i + 1]);
      const Eigen::Vector3d nn = (c - a).cross(d - a).normalized();
      for (int j = 0; j < 3; ++j) put(s, float(nn[j]));
      for (const Eigen::Vector3d& p : {a, c, d})
        for (int j = 0; j < 3; ++j) put(s, float(k * p[j]));
      put(s, std::uint16_t(0));
    }
  return s;
}

std::string parts_manifest_json(const ShellBlocks& t, const ExportOptions& o) {
  nlohmann::ordered_json j;
  j["format"] = "masonry-parts/1";
  j["units"] = {{"length", "mm"}, {"mass", "kg"}, {"print_scale", o.print_scale}};
  auto parts = nlohmann::ordered_json::array();
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    const double vol_print = inf.mass.volume * std::pow(o.print_scale, 3);
    const Eigen::Vector3d up = up_of(t, int(b));
    parts.push_back({{"id", inf.id},
                     {"name", block_name(inf.id)},
                     {"course", inf.course},
                     {"mass_kg", inf.mass.volume * o.density_kg_m3},
                     {"volume_m3", inf.mass.volume},
                     {"print_volume_mm3", vol_print * 1e9},
                     {"centroid_mm", {1000 * o.print_scale * inf.mass.centroid.x(), 1000 * o.print_scale * inf.mass.centroid.y(),
                                      1000 * o.print_scale * inf.mass.centroid.z()}},
                     {"neighbours", inf.neighbours},
                     {"supported", inf.supported},
                     {"convex", inf.convex},
                     {"suggested_orientation", {{"rule", "intrados down"}, {"up", {up.x(), up.y(), up.z()}}}},
                     {"file", block_name(inf.id) + ".stl"}});
  }
  j["parts"] = parts;
  return j.dump(1) + "\n";
}

std::string parts_manifest_csv(const ShellBlocks& t, const ExportOptions& o) {
  std::ostringstream s;
  s << "id,name,course,mass_kg,volume_m3,supported,convex,neighbours,up_x,up_y,up_z\n";
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    std::string nb;
    for (int n : inf.neighbours) {
      if (!nb.empty()) nb.push_back(' ');
      nb.append(std::to_string(n));
    }
    const Eigen::Vector3d up = up_of(t, int(b));
    s << inf.id << "," << block_name(inf.id) << "," << inf.course << "," << num(inf.mass.volume * o.density_kg_m3) << ","
      << num(inf.mass.volume) << "," << inf.supported << "," << inf.convex << "," << nb << "," << num(up.x()) << ","
      << num(up.y()) << "," << num(up.z()) << "\n";
  }
  return s.str();
}

std::string kit_3mf(const ShellBlocks& t, const ExportOptions& o) {
  const double k = 1000.0 * o.print_scale;
  std::ostringstream m;
  m << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
    << " <metadata name=\"Title\">masonry block kit</metadata>\n <metadata name=\"Application\">masonry</metadata>\n"
    << " <resources>\n";
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const Block& blk = t.solids[b];
    const Eigen::Vector3d c = t.info[b].mass.centroid;
    m << "  <object id=\"" << b + 1 << "\" type=\"model\" name=\"" << block_name(int(b)) << "\" partnumber=\"" << block_name(int(b))
      << "\">\n   <mesh>\n    <vertices>\n";
    for (Eigen::Index v = 0; v < blk.vertices.rows(); ++v)
      m << "     <vertex x=\"" << num(k * (blk.vertices(v, 0) - c.x())) << "\" y=\"" << num(k * (blk.vertices(v, 1) - c.y()))
        << "\" z=\"" << num(k * (blk.vertices(v, 2) - c.z())) << "\"/>\n";
    m << "    </vertices>\n    <triangles>\n";
    for (const auto& f : blk.faces)
      for (size_t i = 1; i + 1 < f.size(); ++i)
        m << "     <triangle v1=\"" << f[0] << "\" v2=\"" << f[i] << "\" v3=\"" << f[i + 1] << "\"/>\n";
    m << "    </triangles>\n   </mesh>\n  </object>\n";
  }
  m << " </resources>\n <build>\n";
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const Eigen::Vector3d c = k * t.info[b].mass.centroid;
    m << "  <item objectid=\"" << b + 1 << "\" partnumber=\"" << block_name(int(b)) << "\" transform=\"1 0 0 0 1 0 0 0 1 "
      << num(c.x()) << " " << num(c.y()) << " " << num(c.z()) << "\"/>\n";
  }
  m << " </build>\n</model>\n";
  const std::string types =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
      "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
      "<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>\n";
  const std::string rels =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
      "<Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
      "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></Relationships>\n";
  char path[] = "/tmp/masonry-3mf-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw IoError("3MF: cannot create a temporary file");
  close(fd);
  zipFile zf = zipOpen(path, APPEND_STATUS_CREATE);
  if (!zf) throw IoError("3MF: cannot open the zip writer");
  auto add = [&](const char* name, const std::string& data) {
    zip_fileinfo zi;
    std::memset(&zi, 0, sizeof zi);
    zi.tmz_date.tm_year = 1980;
    zi.tmz_date.tm_mday = 1;
    if (zipOpenNewFileInZip(zf, name, &zi, nullptr, 0, nullptr, 0, nullptr, Z_DEFLATED, 6) != ZIP_OK ||
        zipWriteInFileInZip(zf, data.data(), unsigned(data.size())) != ZIP_OK || zipCloseFileInZip(zf) != ZIP_OK)
      throw IoError(std::string("3MF: cannot write ") + name);
  };
  add("[Content_Types].xml", types);
  add("_rels/.rels", rels);
  add("3D/3dmodel.model", m.str());
  zipClose(zf, nullptr);
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::remove(path);
  return ss.str();
}

std::string blocks_glb(const ShellBlocks& t, const std::vector<Block>& supports, const ExportOptions& o) {
  using namespace gltf;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "masonry";
  m.buffers.resize(1);
  tinygltf::Scene scene;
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
    tinygltf::Node n;
    n.name = block_name(int(b));
    n.mesh = add_block_mesh(m, t.solids[b], inf.mass.centroid, course_mat[inf.course % 8]);
    n.translation = {inf.mass.centroid.x(), inf.mass.centroid.y(), inf.mass.centroid.z()};
    tinygltf::Value::Object ex;
    ex["id"] = tinygltf::Value(inf.id);
    ex["course"] = tinygltf::Value(inf.course);
    ex["mass_kg"] = tinygltf::Value(inf.mass.volume * o.density_kg_m3);
    ex["volume_m3"] = tinygltf::Value(inf.mass.volume);
    ex["friction"] = tinygltf::Value(o.friction);
    ex["supported"] = tinygltf::Value(inf.supported);
    ex["convex"] = tinygltf::Value(inf.convex);
    tinygltf::Value::Array nb;
    for (int x : inf.neighbours) nb.push_back(tinygltf::Value(x));
    ex["neighbours"] = tinygltf::Value(nb);
    ex["collision"] = tinygltf::Value(std::string("convex hull of the render mesh"));
    n.extras = tinygltf::Value(ex);
    if (o.omi_physics) {
      tinygltf::Value::Object body, motion, shape_ref, collider;
      motion["type"] = tinygltf::Value(std::string("dynamic"));
      motion["mass"] = tinygltf::Value(inf.mass.volume * o.density_kg_m3);
      body["motion"] = tinygltf::Value(motion);
      collider["shape"] = tinygltf::Value(int(b));
      body["collider"] = tinygltf::Value(collider);
      n.extensions["OMI_physics_body"] = tinygltf::Value(body);
    }
    scene.nodes.push_back(int(m.nodes.size()));
    m.nodes.push_back(n);
  }
  for (size_t s = 0; s < supports.size(); ++s) {
    tinygltf::Node n;
    n.name = "support_" + std::to_string(s);
    const Eigen::Vector3d c = supports[s].vertices.colwise().mean();
    n.mesh = add_block_mesh(m, supports[s], c, support_mat);
    n.translation = {c.x(), c.y(), c.z()};
    tinygltf::Value::Object ex;
    ex["static"] = tinygltf::Value(true);
    n.extras = tinygltf::Value(ex);
    if (o.omi_physics) {
      tinygltf::Value::Object body, motion;
      motion["type"] = tinygltf::Value(std::string("static"));
      body["motion"] = tinygltf::Value(motion);
      n.extensions["OMI_physics_body"] = tinygltf::Value(body);
    }
    scene.nodes.push_back(int(m.nodes.size()));
    m.nodes.push_back(n);
  }
  if (o.omi_physics) {
    tinygltf::Value::Array shapes;
    for (size_t b = 0; b < t.solids.size(); ++b) {
      tinygltf::Value::Object sh, conv;
      sh["type"] = tinygltf::Value(std::string("convex"));
      conv["mesh"] = tinygltf::Value(m.nodes[b].mesh);
      sh["convex"] = tinygltf::Value(conv);
      shapes.push_back(tinygltf::Value(sh));
    }
    tinygltf::Value::Object ext;
    ext["shapes"] = tinygltf::Value(shapes);
    m.extensions["OMI_physics_shape"] = tinygltf::Value(ext);
    m.extensionsUsed = {"OMI_physics_body", "OMI_physics_shape"};
  }
  return gltf::write_glb(m, scene);
}

std::string blocks_obj(const ShellBlocks& t, const std::vector<Block>& supports) {
  std::ostringstream s;
  s << "# masonry blocks: " << t.solids.size() << " blocks, " << supports.size() << " supports\n";
  int base = 1;
  auto emit = [&](const Block& b, const std::string& name) {
    s << "o " << name << "\n";
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v)
      s << "v " << num(b.vertices(v, 0)) << " " << num(b.vertices(v, 1)) << " " << num(b.vertices(v, 2)) << "\n";
    for (const auto& f : b.faces) {
      s << "f";
      for (int v : f) s << " " << base + v;
      s << "\n";
    }
    base += int(b.vertices.rows());
  };
  for (size_t b = 0; b < t.solids.size(); ++b) emit(t.solids[b], block_name(int(b)));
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
