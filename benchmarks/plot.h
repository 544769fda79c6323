#pragma once
// Log-log plots of the benchmarks (time against size, one polyline per series, the fitted
// exponent of each in its legend), as SVG text.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace masonry::bench {

using Points = std::vector<std::pair<double, double>>;
using Series = std::vector<std::pair<std::string, Points>>;

// least-squares slope of log t against log n
inline double exponent(const std::vector<std::pair<double, double>>& pts) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [n, t] : pts) {
    const double x = std::log(n), y = std::log(t);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double k = static_cast<double>(pts.size());
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

inline std::string loglog_svg(const Series& series, const std::string& x_label, const std::string& y_unit) {
  const double W = 640, H = 420, L = 70, R = 20, T = 20, B = 50;
  double x0 = 1e300, x1 = 0, y0 = 1e300, y1 = 0;
  for (const auto& [name, pts] : series)
    for (const auto& [n, t] : pts) x0 = std::min(x0, n), x1 = std::max(x1, n), y0 = std::min(y0, t), y1 = std::max(y1, t);
  const double lx0 = std::floor(std::log10(x0)), lx1 = std::ceil(std::log10(x1));
  const double ly0 = std::floor(std::log10(y0)), ly1 = std::ceil(std::log10(y1));
  auto X = [&](double n) { return L + (std::log10(n) - lx0) / (lx1 - lx0) * (W - L - R); };
  auto Y = [&](double t) { return H - B - (std::log10(t) - ly0) / (ly1 - ly0) * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (double e = lx0; e <= lx1; ++e)
    s << "<line x1=\"" << X(std::pow(10, e)) << "\" y1=\"" << T << "\" x2=\"" << X(std::pow(10, e)) << "\" y2=\"" << H - B
      << "\" stroke=\"#ddd\"/><text x=\"" << X(std::pow(10, e)) - 8 << "\" y=\"" << H - B + 16 << "\">1e" << e << "</text>\n";
  for (double e = ly0; e <= ly1; ++e)
    s << "<line x1=\"" << L << "\" y1=\"" << Y(std::pow(10, e)) << "\" x2=\"" << W - R << "\" y2=\"" << Y(std::pow(10, e))
      << "\" stroke=\"#ddd\"/><text x=\"" << L - 40 << "\" y=\"" << Y(std::pow(10, e)) + 4 << "\">1e" << e << " " << y_unit << "</text>\n";
  s << "<text x=\"" << (W - L) / 2 << "\" y=\"" << H - 12 << "\">" << x_label << "</text>\n";
  const char* colours[] = {"#06c", "#c33", "#393", "#e80"};
  int k = 0;
  for (const auto& [name, pts] : series) {
    const char* c = colours[k % 4];
    s << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
    for (const auto& [n, t] : pts) s << X(n) << "," << Y(t) << " ";
    s << "\"/>\n";
    for (const auto& [n, t] : pts) s << "<circle cx=\"" << X(n) << "\" cy=\"" << Y(t) << "\" r=\"3\" fill=\"" << c << "\"/>\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s (t ~ n^%.2f)", name.c_str(), pts.size() > 1 ? exponent(pts) : 0.0);
    s << "<text x=\"" << L + 10 << "\" y=\"" << T + 14 + 14 * k << "\" fill=\"" << c << "\">" << buf << "</text>\n";
    ++k;
  }
  s << "</svg>\n";
  return s.str();
}


}  // namespace masonry::bench
