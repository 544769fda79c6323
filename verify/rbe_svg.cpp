#include "verify/rbe_svg.h"

#include <cstdio>
#include <cmath>
#include <sstream>

namespace masonry::verify {

std::string rbe_svg(const gen::BlockAssembly& a, const std::vector<Interface>& ifs, const RbeResult& r,
                    const std::string& title) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& b : a.blocks)
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const Eigen::Vector2d p(b.vertices(v, 0), b.vertices(v, 2));
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
  const Eigen::Vector2d ext = (hi - lo).cwiseMax(1e-9);
  lo -= 0.08 * ext, hi += 0.08 * ext;
  const double scale = 720.0 / std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double W = (hi.x() - lo.x()) * scale, H = (hi.y() - lo.y()) * scale + 60;
  auto X = [&](double x) { return (x - lo.x()) * scale; };
  auto Y = [&](double z) { return (hi.y() - z) * scale; };
  auto f = [](double v) {
    char b[24];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f(W) << "\" height=\"" << f(H)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (const auto& b : a.blocks)
    for (const auto& face : b.faces) {
      s << "<polygon points=\"";
      for (int v : face) s << f(X(b.vertices(v, 0))) << "," << f(Y(b.vertices(v, 2))) << " ";
      s << "\" fill=\"#e8dcc6\" fill-opacity=\"0.25\" stroke=\"#8a7a60\" stroke-width=\"0.4\"/>\n";
    }
  for (size_t i = 0; i < ifs.size() && i < r.forces.size(); ++i) {
    const auto& F = r.forces[i];
    const char* col = F.hinge ? "#d62728" : (F.sliding ? "#ff7f0e" : "#999999");
    Eigen::Vector2d p0(1e300, 0), p1(-1e300, 0);  // extent of the interface in the elevation
    for (const auto& x : ifs[i].polygon) {
      const Eigen::Vector2d q(x.x(), x.z());
      if (q.x() + 1e-3 * q.y() < p0.x() + 1e-3 * p0.y()) p0 = q;
      if (q.x() + 1e-3 * q.y() > p1.x() + 1e-3 * p1.y()) p1 = q;
    }
    s << "<line x1=\"" << f(X(p0.x())) << "\" y1=\"" << f(Y(p0.y())) << "\" x2=\"" << f(X(p1.x())) << "\" y2=\""
      << f(Y(p1.y())) << "\" stroke=\"" << col << "\" stroke-width=\"" << (F.hinge || F.sliding ? 3 : 1.5) << "\"/>\n";
    if (F.normal_N > 0)
      s << "<circle cx=\"" << f(X(F.centre_of_pressure.x())) << "\" cy=\"" << f(Y(F.centre_of_pressure.z()))
        << "\" r=\"2.5\" fill=\"#1f4e9a\"/>\n";
  }
  s << "<text x=\"10\" y=\"" << f(H - 38) << "\">" << title << ": " << r.status;
  if (r.status == "collapse_load" || r.status == "unbounded") s << ", λ = " << r.load_factor;
  if (!r.feasible && std::isfinite(r.tension_needed)) s << ", tension needed " << r.tension_needed << " of the weight";
  if (!r.note.empty()) s << ", " << r.note;
  s << "</text>\n<text x=\"10\" y=\"" << f(H - 20)
    << "\">red: hinge (centre of pressure on the edge), orange: sliding, dots: centres of pressure</text>\n</svg>\n";
  return s.str();
}

}  // namespace masonry::verify
