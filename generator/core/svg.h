#pragma once
// Private: small helpers shared by the SVG writers.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace masonry::gen::svg {

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
inline std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Colour of t in [0, 1]: dark blue -> cyan -> yellow -> dark red (log force scale).
inline std::string colour(double t) {
  static const double stops[5][3] = {{0.19, 0.21, 0.58}, {0.17, 0.64, 0.85}, {0.67, 0.85, 0.35},
                                     {0.99, 0.68, 0.18}, {0.65, 0.0, 0.15}};
  t = (std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.5) * 4.0;  // a NaN force: the middle colour
  const int k = std::min(3, static_cast<int>(t));
  const double f = t - k;
  char buf[16];
  int c[3];
  for (int i = 0; i < 3; ++i) c[i] = static_cast<int>(255 * ((1 - f) * stops[k][i] + f * stops[k + 1][i]));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

struct Frame {  // world -> SVG pixels (y down)
  Eigen::Vector2d lo, hi;
  double scale = 1, margin = 30, width = 800, height = 800;
  explicit Frame(const Eigen::MatrixX2d& P) {
    lo = P.colwise().minCoeff();
    hi = P.colwise().maxCoeff();
    const Eigen::Vector2d ext = (hi - lo).cwiseMax(1e-12);
    scale = 700.0 / ext.maxCoeff();
    width = ext.x() * scale + 2 * margin;
    height = ext.y() * scale + 2 * margin + 60;  // legend strip
  }
  double x(double wx) const { return margin + (wx - lo.x()) * scale; }
  double y(double wy) const { return margin + (hi.y() - wy) * scale; }
};

inline std::string svg_header(const Frame& fr, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(fr.width) << "\" height=\"" << px(fr.height)
    << "\" viewBox=\"0 0 " << px(fr.width) << " " << px(fr.height) << "\">\n"
    << "<title>" << title << "</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  return s.str();
}

}  // namespace masonry::gen::svg
