// Pictures of the form-diagram generator: the cross field on the domain mesh and Γ+ in plan.
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "generator/io/form_svg.h"
#include "generator/core/svg.h"

namespace masonry::gen {
namespace {
using namespace svg;

Eigen::MatrixX2d domain_points(const Domain& d) {
  std::vector<Eigen::Vector2d> p(d.outer.begin(), d.outer.end());
  Eigen::MatrixX2d P(Eigen::Index(p.size()), 2);
  for (size_t i = 0; i < p.size(); ++i) P.row(Eigen::Index(i)) = p[i];
  return P;
}

void polygon(std::ostringstream& s, const Frame& fr, const Polygon2& poly, const std::string& style) {
  s << "<polygon points=\"";
  for (const auto& p : poly) s << px(fr.x(p.x())) << "," << px(fr.y(p.y())) << " ";
  s << "\" " << style << "/>\n";
}

void polyline(std::ostringstream& s, const Frame& fr, const Polyline2& l, const std::string& style) {
  s << "<polyline points=\"";
  for (const auto& p : l) s << px(fr.x(p.x())) << "," << px(fr.y(p.y())) << " ";
  s << "\" fill=\"none\" " << style << "/>\n";
}

}  // namespace

std::string field_svg(const Domain& domain, const GeneratedForm& g) {
  const Frame fr(domain_points(domain));
  std::ostringstream s;
  s << svg_header(fr, "cross field");
  polygon(s, fr, domain.outer, "fill=\"#f4f4f4\" stroke=\"black\" stroke-width=\"1.5\"");
  for (const auto& h : domain.holes) polygon(s, fr, h, "fill=\"white\" stroke=\"black\" stroke-width=\"1.5\"");
  const DomainMesh& m = g.mesh;
  // Shaded constrained regions: soft (anticlastic) faces in green, hard faces in orange.
  for (Eigen::Index t = 0; t < m.F.rows(); ++t) {
    int hard = 0;
    double soft = 0;
    for (int k = 0; k < 3; ++k) hard += g.constraints.hard[size_t(m.F(t, k))], soft += g.constraints.soft_weight[m.F(t, k)];
    if (!hard && soft <= 0) continue;
    s << "<polygon points=\"";
    for (int k = 0; k < 3; ++k) s << px(fr.x(m.V(m.F(t, k), 0))) << "," << px(fr.y(m.V(m.F(t, k), 1))) << " ";
    s << "\" fill=\"" << (hard >= 2 ? "#f6c48f" : "#bfe3b4") << "\" stroke=\"none\"/>\n";
  }
  // Crosses on a regular grid of sample triangles.
  const double ext = (fr.hi - fr.lo).maxCoeff();
  const double cell = ext / 40.0;
  std::map<std::pair<int, int>, int> pick;
  for (Eigen::Index t = 0; t < m.F.rows(); ++t) {
    const Eigen::Vector2d c = (m.V.row(m.F(t, 0)) + m.V.row(m.F(t, 1)) + m.V.row(m.F(t, 2))).transpose() / 3.0;
    pick.try_emplace({int(std::floor((c.x() - fr.lo.x()) / cell)), int(std::floor((c.y() - fr.lo.y()) / cell))}, int(t));
  }
  s << "<g stroke=\"#1f4e9a\" stroke-width=\"1\">\n";
  for (const auto& [key, t] : pick) {
    const Eigen::Vector2d c = (m.V.row(m.F(t, 0)) + m.V.row(m.F(t, 1)) + m.V.row(m.F(t, 2))).transpose() / 3.0;
    const double a = g.field.face_angle[t];
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d d(std::cos(a + k * M_PI / 2), std::sin(a + k * M_PI / 2));
      const Eigen::Vector2d p = c - 0.35 * cell * d, q = c + 0.35 * cell * d;
      s << "<line x1=\"" << px(fr.x(p.x())) << "\" y1=\"" << px(fr.y(p.y())) << "\" x2=\"" << px(fr.x(q.x()))
        << "\" y2=\"" << px(fr.y(q.y())) << "\"/>\n";
    }
  }
  s << "</g>\n";
  for (const auto& c : g.creases.creases) polyline(s, fr, c.points, "stroke=\"#c0392b\" stroke-width=\"2.5\"");
  for (const auto& sg : g.field.singularities) {
    s << "<circle cx=\"" << px(fr.x(sg.position.x())) << "\" cy=\"" << px(fr.y(sg.position.y())) << "\" r=\"6\" fill=\""
      << (sg.index_quarters > 0 ? "#d62728" : "#2ca02c") << "\" stroke=\"black\"/>\n"
      << "<text x=\"" << px(fr.x(sg.position.x()) + 8) << "\" y=\"" << px(fr.y(sg.position.y()) - 6)
      << "\" font-size=\"11\" font-family=\"sans-serif\">" << (sg.index_quarters > 0 ? "+" : "") << sg.index_quarters
      << "/4</text>\n";
  }
  const double y0 = fr.height - 45;
  s << "<text x=\"" << px(fr.margin) << "\" y=\"" << px(y0) << "\" font-size=\"12\" font-family=\"sans-serif\">"
    << "cross field: " << g.field.singularities.size() << " singularities (red +1/4, green -1/4); orange: hard "
    << "constraints, green: soft (anticlastic), red lines: creases</text>\n";
  s << "</svg>\n";
  return s.str();
}

std::string form_plan_svg(const Domain& domain, const FormDiagram& form, const std::vector<Polyline2>& streamlines) {
  const Frame fr(domain_points(domain));
  std::ostringstream s;
  s << svg_header(fr, "form diagram");
  polygon(s, fr, domain.outer, "fill=\"#fafafa\" stroke=\"#888\" stroke-width=\"1\"");
  for (const auto& h : domain.holes) polygon(s, fr, h, "fill=\"white\" stroke=\"#888\" stroke-width=\"1\"");
  for (const auto& l : streamlines) polyline(s, fr, l, "stroke=\"#cfd8e8\" stroke-width=\"0.7\"");
  std::map<std::pair<int, int>, int> count;
  for (size_t f = 0; f < form.faces.size(); ++f) {
    const auto& face = form.faces[f];
    if (face.size() != 4) {
      Polygon2 poly;
      for (int v : face) poly.push_back(form.vertices.row(v).transpose());
      polygon(s, fr, poly, face.size() < 4 ? "fill=\"#fde0c5\" stroke=\"none\"" : "fill=\"#d9ecf7\" stroke=\"none\"");
    }
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      count[{std::min(a, b), std::max(a, b)}]++;
    }
  }
  for (const auto& [e, c] : count) {
    const bool sup = form.supported[size_t(e.first)] && form.supported[size_t(e.second)];
    s << "<line x1=\"" << px(fr.x(form.vertices(e.first, 0))) << "\" y1=\"" << px(fr.y(form.vertices(e.first, 1)))
      << "\" x2=\"" << px(fr.x(form.vertices(e.second, 0))) << "\" y2=\"" << px(fr.y(form.vertices(e.second, 1)))
      << "\" stroke=\"" << (sup ? "#999" : (c == 1 ? "#d35400" : "#1a1a1a")) << "\" stroke-width=\"" << (c == 1 ? 2 : 1)
      << "\"" << (sup ? " stroke-dasharray=\"3,2\"" : "") << "/>\n";
  }
  for (Eigen::Index v = 0; v < form.vertices.rows(); ++v)
    if (form.supported[size_t(v)])
      s << "<rect x=\"" << px(fr.x(form.vertices(v, 0)) - 2.5) << "\" y=\"" << px(fr.y(form.vertices(v, 1)) - 2.5)
        << "\" width=\"5\" height=\"5\" fill=\"#555\"/>\n";
  int quads = 0;
  for (const auto& f : form.faces) quads += f.size() == 4;
  s << "<text x=\"" << px(fr.margin) << "\" y=\"" << px(fr.height - 45) << "\" font-size=\"12\" font-family=\"sans-serif\">"
    << form.vertices.rows() << " vertices, " << form.faces.size() << " faces (" << quads
    << " quads; non-quads shaded); supported edges dashed, open edges orange</text>\n";
  s << "</svg>\n";
  return s.str();
}

std::string form_diagram_json(const FormDiagram& form, const std::vector<double>& heights) {
  nlohmann::ordered_json j;
  auto verts = nlohmann::ordered_json::array();
  for (Eigen::Index v = 0; v < form.vertices.rows(); ++v) {
    auto row = nlohmann::ordered_json::array({form.vertices(v, 0), form.vertices(v, 1)});
    if (!heights.empty()) row.push_back(heights[size_t(v)]);
    verts.push_back(row);
  }
  j["vertices"] = verts;
  j["faces"] = form.faces;
  std::vector<int> sup, unl;
  for (size_t v = 0; v < form.supported.size(); ++v)
    if (form.supported[v]) sup.push_back(int(v));
  for (size_t f = 0; f < form.face_loaded.size(); ++f)
    if (!form.face_loaded[f]) unl.push_back(int(f));
  j["supports"] = sup;
  j["unloaded_faces"] = unl;
  return j.dump(1) + "\n";
}

}  // namespace masonry::gen
