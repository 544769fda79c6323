#include "generator/io/print_kit.h"

#include <minizip/zip.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
std::vector<Eigen::Vector2d> hull2(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double polygon_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += p[i].x() * p[(i + 1) % p.size()].y() - p[(i + 1) % p.size()].x() * p[i].y();
  return 0.5 * a;
}


struct Candidate {
  Eigen::Vector3d n;  // outward unit normal of the supporting plane (turned to -z on the bed)
  double contact = 0;
  double footprint = 0;  // area of the convex hull of the projection on the plane
  std::string face;
};

double projected_hull_area(const Eigen::MatrixX3d& V, const Eigen::Vector3d& n) {
  const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
  std::vector<Eigen::Vector2d> p;
  for (Eigen::Index v = 0; v < V.rows(); ++v) p.emplace_back(V.row(v).dot(u), V.row(v).dot(w));
  return std::abs(polygon_area(hull2(p)));
}

// Best supporting plane of block b (vertices in millimetres about its centroid): the largest
// contact among the planes whose contact is at least `min_fraction` of the footprint (the
// first layer grips the part), else the plane with the largest contact fraction.
Candidate best_plane(const ShellBlocks& t, int b, const Eigen::MatrixX3d& V, double tol, double min_fraction) {
  const Block& blk = t.solids[size_t(b)];
  const ShellBlockLayout* lay = size_t(b) < t.layout.size() ? &t.layout[size_t(b)] : nullptr;
  std::vector<std::string> role(blk.faces.size(), "joint");
  if (lay) {
    for (int f : lay->intrados_faces) role[size_t(f)] = "intrados";
    for (int f : lay->extrados_faces) role[size_t(f)] = "extrados";
  }
  std::vector<Eigen::Vector3d> dirs;
  for (const auto& f : blk.faces)
    if (const Eigen::Vector3d n = newell_normal(V, f); n.norm() > 0) dirs.push_back(n.normalized());
  if (lay)  // the mean intrados (outward: down the shell) and extrados planes
    for (const auto* faces : {&lay->intrados_faces, &lay->extrados_faces}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int f : *faces) n += newell_normal(V, blk.faces[size_t(f)]);
      if (n.norm() > 0) dirs.push_back(n.normalized());
    }
  Candidate best, best_fraction;
  best.contact = -1;
  best_fraction.contact = -1;
  for (const Eigen::Vector3d& n : dirs) {
    const Eigen::VectorXd h = V * n;  // height along n; the plane touches the maximum
    const double top = h.maxCoeff();
    Candidate c;
    c.n = n;
    std::map<std::string, double> by_role;
    for (size_t f = 0; f < blk.faces.size(); ++f) {
      const auto& tri = blk.faces[f];
      bool on = true;
      for (int v : tri) on = on && h[v] >= top - tol;
      if (!on) continue;
      const Eigen::Vector3d fn = newell_normal(V, tri);
      if (fn.dot(n) <= 0) continue;  // an inner face of a fold
      const double a = 0.5 * fn.dot(n);  // projected area on the bed
      c.contact += a;
      by_role[role[f]] += a;
    }
    c.footprint = projected_hull_area(V, n);
    c.face = by_role.empty() ? "joint"
                             : std::max_element(by_role.begin(), by_role.end(), [](auto& x, auto& y) { return x.second < y.second; })->first;
    const double f = c.contact / std::max(c.footprint, 1e-300);
    if (f >= min_fraction && c.contact > best.contact) best = c;
    if (best_fraction.contact < 0 || f > best_fraction.contact / std::max(best_fraction.footprint, 1e-300)) best_fraction = c;
  }
  return best.contact >= 0 ? best : best_fraction;
}

// Rotation about z making the smallest-area bounding rectangle of `hull` axis-aligned, its
// longer side along x.
double best_yaw(const std::vector<Eigen::Vector2d>& hull) {
  double best_area = INFINITY, best = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() <= 0) continue;
    const double a = -std::atan2(e.y(), e.x());
    const double c = std::cos(a), s = std::sin(a);
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& p : hull) {
      const double x = c * p.x() - s * p.y(), y = s * p.x() + c * p.y();
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    const double area = (x1 - x0) * (y1 - y0);
    if (area < best_area - 1e-9) best_area = area, best = (x1 - x0) >= (y1 - y0) ? a : a + M_PI / 2;
  }
  return best;
}

Eigen::MatrixX3d print_vertices(const ShellBlocks& t, const PrintKit& kit, int b) {
  const PrintPart& p = kit.parts[size_t(b)];
  const double k = 1000.0 * kit.print_scale;
  Eigen::MatrixX3d V = t.solids[size_t(b)].vertices;
  V.rowwise() -= t.info[size_t(b)].mass.centroid.transpose();
  V = (k * V) * p.rotation.transpose();
  V.rowwise() += p.offset.transpose();
  return V;
}

// Shelf packing of the parts' rectangles (size_mm.xy() + gap) onto plates.
int pack(std::vector<PrintPart>& parts, const PrintKitOptions& o) {
  const Eigen::Vector2d room = o.bed_mm - Eigen::Vector2d::Constant(2 * o.margin_mm);
  std::vector<size_t> order(parts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return parts[a].size_mm.y() > parts[b].size_mm.y(); });
  int plate = 0;
  double x = 0, y = 0, shelf = 0;
  bool open = false;
  for (size_t i : order) {
    PrintPart& p = parts[i];
    const double w = p.size_mm.x(), d = p.size_mm.y();
    if (w > room.x() || d > room.y()) {  // alone on a plate, flagged
      p.fits_bed = false;
      p.plate = ++plate;
      p.plate_position_mm = o.bed_mm / 2;
      open = false;
      continue;
    }
    if (open && x + w > room.x()) x = 0, y += shelf + o.gap_mm, shelf = 0;
    if (!open || y + d > room.y()) ++plate, x = 0, y = 0, shelf = 0, open = true;
    p.plate = plate;
    p.plate_position_mm = Eigen::Vector2d(o.margin_mm + x + w / 2, o.margin_mm + y + d / 2);
    x += w + o.gap_mm;
    shelf = std::max(shelf, d);
  }
  return plate;
}

std::string zip_3mf(const std::string& model) {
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
  if (!zf) {
    std::remove(path);
    throw IoError("3MF: cannot open the zip writer");
  }
  auto add = [&](const char* name, const std::string& data) {
    zip_fileinfo zi;
    std::memset(&zi, 0, sizeof zi);
    zi.tmz_date.tm_year = 1980;
    zi.tmz_date.tm_mday = 1;
    if (zipOpenNewFileInZip(zf, name, &zi, nullptr, 0, nullptr, 0, nullptr, Z_DEFLATED, 6) != ZIP_OK ||
        zipWriteInFileInZip(zf, data.data(), unsigned(data.size())) != ZIP_OK || zipCloseFileInZip(zf) != ZIP_OK) {
      zipClose(zf, nullptr);
      std::remove(path);
      throw IoError(std::string("3MF: cannot write ") + name);
    }
  };
  add("[Content_Types].xml", types);
  add("_rels/.rels", rels);
  add("3D/3dmodel.model", model);
  zipClose(zf, nullptr);
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::remove(path);
  return ss.str();
}

std::string plate_name(int plate) {
  char b[32];
  std::snprintf(b, sizeof b, "plates/plate_%02d", plate);
  return b;
}

}  // namespace

Eigen::Matrix4d PrintPart::to_assembled() const {
  // p = R k (x - c) + o  <=>  x = c + R^T (p - o) / k
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = rotation.transpose() / mm_per_m;
  M.topRightCorner<3, 1>() = centroid_m - rotation.transpose() * offset / mm_per_m;
  return M;
}

Eigen::Vector2d parse_bed(const std::string& text, const std::string& what) {
  double w = 0, d = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%lf%c%lf%c", &w, &x, &d, &extra) != 3 || (x != 'x' && x != 'X') || !std::isfinite(w) ||
      !std::isfinite(d) || w <= 0 || d <= 0 || w > 1e5 || d > 1e5)
    throw InvalidInput(what + ": expected WxD in millimetres, e.g. 250x210 (each in (0, 100000]), got \"" + text + "\"");
  return {w, d};
}

PrintKit plan_print_kit(const ShellBlocks& t, double print_scale, const PrintKitOptions& o) {
  if (!(o.bed_mm.allFinite() && (o.bed_mm.array() > 2 * o.margin_mm).all()))
    throw InvalidInput("print bed " + num(o.bed_mm.x()) + "x" + num(o.bed_mm.y()) + " mm leaves no room inside its " +
                       num(o.margin_mm) + " mm margins");
  if (!(print_scale > 0) || !std::isfinite(print_scale)) throw InvalidInput("print scale must be finite and > 0");
  PrintKit kit;
  kit.options = o;
  kit.print_scale = print_scale;
  const double k = 1000.0 * print_scale;
  for (size_t b = 0; b < t.solids.size(); ++b) {
    PrintPart p;
    p.id = t.info[b].id;
    p.centroid_m = t.info[b].mass.centroid;
    p.mm_per_m = k;
    Eigen::MatrixX3d V = t.solids[b].vertices;
    V.rowwise() -= t.info[b].mass.centroid.transpose();
    V *= k;
    const Candidate c = best_plane(t, int(b), V, o.contact_tolerance_mm, o.min_contact_fraction);
    const Eigen::Matrix3d tilt = Eigen::Quaterniond::FromTwoVectors(c.n, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::MatrixX3d W = V * tilt.transpose();
    std::vector<Eigen::Vector2d> proj;
    for (Eigen::Index v = 0; v < W.rows(); ++v) proj.emplace_back(W(v, 0), W(v, 1));
    const double yaw = best_yaw(hull2(proj));
    p.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
    W = V * p.rotation.transpose();
    const Eigen::Vector3d lo = W.colwise().minCoeff(), hi = W.colwise().maxCoeff();
    p.offset = Eigen::Vector3d(-0.5 * (lo.x() + hi.x()), -0.5 * (lo.y() + hi.y()), -lo.z());
    p.size_mm = hi - lo;
    p.face = c.face;
    p.contact_mm2 = c.contact;
    proj.clear();
    for (Eigen::Index v = 0; v < W.rows(); ++v) proj.emplace_back(W(v, 0) + p.offset.x(), W(v, 1) + p.offset.y());
    p.outline_mm = hull2(proj);
    p.footprint_mm2 = polygon_area(p.outline_mm);
    kit.parts.push_back(std::move(p));
  }
  kit.plates = pack(kit.parts, o);
  return kit;
}

std::string print_stl(const ShellBlocks& t, const PrintKit& kit, int b) {
  const std::string name = block_name(kit.parts[size_t(b)].id);
  std::string s(80, '\0');
  const std::string head = "masonry " + name + " (mm, print pose)";
  std::memcpy(s.data(), head.data(), std::min<size_t>(80, head.size()));
  const Block& blk = t.solids[size_t(b)];
  const Eigen::MatrixX3d V = print_vertices(t, kit, b);
  std::uint32_t n = 0;
  for (const auto& f : blk.faces) n += std::uint32_t(f.size() - 2);
  put(s, n);
  for (const auto& f : blk.faces)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      const Eigen::Vector3d a = V.row(f[0]), c = V.row(f[i]), d = V.row(f[i + 1]);
      const Eigen::Vector3d nn = (c - a).cross(d - a).normalized();
      for (int j = 0; j < 3; ++j) put(s, float(nn[j]));
      for (const Eigen::Vector3d& p : {a, c, d})
        for (int j = 0; j < 3; ++j) put(s, float(p[j]));
      put(s, std::uint16_t(0));
    }
  return s;
}

std::string plate_3mf(const ShellBlocks& t, const PrintKit& kit, int plate) {
  std::ostringstream m;
  m << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
    << " <metadata name=\"Title\">masonry block kit, plate " << plate << " of " << kit.plates << "</metadata>\n"
    << " <metadata name=\"Application\">masonry</metadata>\n <resources>\n";
  std::vector<int> on;
  for (size_t b = 0; b < kit.parts.size(); ++b)
    if (kit.parts[b].plate == plate) on.push_back(int(b));
  for (size_t i = 0; i < on.size(); ++i) {
    const int b = on[i];
    const std::string name = block_name(kit.parts[size_t(b)].id);
    const Eigen::MatrixX3d V = print_vertices(t, kit, b);
    m << "  <object id=\"" << i + 1 << "\" type=\"model\" name=\"" << name << "\" partnumber=\"" << name
      << "\">\n   <mesh>\n    <vertices>\n";
    for (Eigen::Index v = 0; v < V.rows(); ++v)
      m << "     <vertex x=\"" << num(V(v, 0)) << "\" y=\"" << num(V(v, 1)) << "\" z=\"" << num(V(v, 2)) << "\"/>\n";
    m << "    </vertices>\n    <triangles>\n";
    for (const auto& f : t.solids[size_t(b)].faces)
      for (size_t k = 1; k + 1 < f.size(); ++k)
        m << "     <triangle v1=\"" << f[0] << "\" v2=\"" << f[k] << "\" v3=\"" << f[k + 1] << "\"/>\n";
    m << "    </triangles>\n   </mesh>\n  </object>\n";
  }
  m << " </resources>\n <build>\n";
  for (size_t i = 0; i < on.size(); ++i) {
    const PrintPart& p = kit.parts[size_t(on[i])];
    m << "  <item objectid=\"" << i + 1 << "\" partnumber=\"" << block_name(p.id) << "\" transform=\"1 0 0 0 1 0 0 0 1 "
      << num(p.plate_position_mm.x()) << " " << num(p.plate_position_mm.y()) << " 0\"/>\n";
  }
  m << " </build>\n</model>\n";
  return zip_3mf(m.str());
}

std::string plate_svg(const PrintKit& kit, int plate) {
  const Eigen::Vector2d bed = kit.options.bed_mm;
  const double s = 800.0 / std::max(bed.x(), bed.y());  // px per mm
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(bed.x() * s + 20) << "\" height=\"" << num(bed.y() * s + 50)
    << "\" viewBox=\"0 0 " << num(bed.x() * s + 20) << " " << num(bed.y() * s + 50) << "\">\n<title>plate " << plate << "</title>\n"
    << "<rect x=\"10\" y=\"10\" width=\"" << num(bed.x() * s) << "\" height=\"" << num(bed.y() * s)
    << "\" fill=\"#f4f4f0\" stroke=\"#333\"/>\n";
  auto X = [&](double x) { return 10 + x * s; };
  auto Y = [&](double y) { return 10 + (bed.y() - y) * s; };  // bed y up, front at the bottom
  int count = 0;
  for (const auto& p : kit.parts) {
    if (p.plate != plate) continue;
    ++count;
    o << "<polygon points=\"";
    for (const auto& q : p.outline_mm) o << num(X(q.x() + p.plate_position_mm.x())) << "," << num(Y(q.y() + p.plate_position_mm.y())) << " ";
    o << "\" fill=\"" << (p.fits_bed ? "#d9b48f" : "#e57373") << "\" stroke=\"#222\" stroke-width=\"0.8\"/>\n";
    const double fs = std::clamp(0.3 * std::min(p.size_mm.x(), p.size_mm.y()) * s, 6.0, 14.0);
    o << "<text x=\"" << num(X(p.plate_position_mm.x())) << "\" y=\"" << num(Y(p.plate_position_mm.y()) + 0.35 * fs)
      << "\" font-size=\"" << num(fs) << "\" font-family=\"sans-serif\" text-anchor=\"middle\">" << p.id << "</text>\n";
  }
  o << "<text x=\"10\" y=\"" << num(bed.y() * s + 35) << "\" font-size=\"13\" font-family=\"sans-serif\">plate " << plate << " of "
    << kit.plates << ": " << count << " parts, bed " << num(bed.x()) << " x " << num(bed.y())
    << " mm (front edge at the bottom); numbers are block ids (parts.json)</text>\n</svg>\n";
  return o.str();
}

std::string print_manifest_json(const ShellBlocks& t, const PrintKit& kit, const ExportOptions& o) {
  nlohmann::ordered_json j;
  j["format"] = "masonry-parts/2";
  j["units"] = {{"length", "mm (print), m (assembled)"}, {"mass", "kg"}, {"print_scale", kit.print_scale}};
  j["bed_mm"] = {kit.options.bed_mm.x(), kit.options.bed_mm.y()};
  j["plates"] = kit.plates;
  auto parts = nlohmann::ordered_json::array();
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    const PrintPart& p = kit.parts[b];
    const Eigen::Matrix4d M = p.to_assembled();
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
    parts.push_back({{"id", inf.id},
                     {"name", block_name(inf.id)},
                     {"course", inf.course},
                     {"mass_kg", inf.mass.volume * o.density_kg_m3},
                     {"volume_m3", inf.mass.volume},
                     {"print_volume_mm3", inf.mass.volume * std::pow(1000.0 * kit.print_scale, 3)},
                     {"centroid_m", {inf.mass.centroid.x(), inf.mass.centroid.y(), inf.mass.centroid.z()}},
                     {"neighbours", inf.neighbours},
                     {"supported", inf.supported},
                     {"convex", inf.convex},
                     {"file", "stl/" + block_name(inf.id) + ".stl"},
                     {"plate", p.plate},
                     {"plate_file", plate_name(p.plate) + ".3mf"},
                     {"fits_bed", p.fits_bed},
                     {"print",
                      {{"size_mm", {p.size_mm.x(), p.size_mm.y(), p.size_mm.z()}},
                       {"on_bed", p.face},
                       {"contact_mm2", p.contact_mm2},
                       {"footprint_mm2", p.footprint_mm2},
                       {"plate_position_mm", {p.plate_position_mm.x(), p.plate_position_mm.y()}}}},
                     {"to_assembled", rows}});
  }
  j["parts"] = parts;
  return j.dump(1) + "\n";
}

std::string print_manifest_csv(const ShellBlocks& t, const PrintKit& kit, const ExportOptions& o) {
  std::ostringstream s;
  s << "id,name,course,mass_kg,volume_m3,supported,convex,neighbours,file,plate,fits_bed,size_x_mm,size_y_mm,size_z_mm,on_bed,"
       "contact_mm2,footprint_mm2,plate_x_mm,plate_y_mm\n";
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    const PrintPart& p = kit.parts[b];
    std::string nb;
    for (int n : inf.neighbours) {
      if (!nb.empty()) nb.push_back(' ');
      nb.append(std::to_string(n));
    }
    s << inf.id << "," << block_name(inf.id) << "," << inf.course << "," << num(inf.mass.volume * o.density_kg_m3) << ","
      << num(inf.mass.volume) << "," << inf.supported << "," << inf.convex << "," << nb << ",stl/" << block_name(inf.id) << ".stl,"
      << p.plate << "," << p.fits_bed << "," << num(p.size_mm.x()) << "," << num(p.size_mm.y()) << "," << num(p.size_mm.z()) << ","
      << p.face << "," << num(p.contact_mm2) << "," << num(p.footprint_mm2) << "," << num(p.plate_position_mm.x()) << ","
      << num(p.plate_position_mm.y()) << "\n";
  }
  return s.str();
}

}  // namespace masonry::gen
