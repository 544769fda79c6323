#include "generator/blocks/course_field.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

constexpr int kMaxRing = 64;                  // grid rings searched (exclusive)
constexpr double kMinCell = 1e-12;            // [m] grid cell when the mean edge length is 0
constexpr double kMaxCellIndex = 1073741824;  // 2^30: grid coordinates stay far from int overflow

using Grid = std::map<std::pair<int, int>, std::vector<int>>;

// Nearest mesh vertex in the first square ring around p's cell that holds any vertex; -1 when
// none of the rings does.
int nearest_in_rings(const Grid& grid, const Eigen::MatrixX2d& V, const Eigen::Vector2d& p, double cell) {
  const int ci = int(std::floor(p.x() / cell)), cj = int(std::floor(p.y() / cell));
  int best = -1;
  double bd = INFINITY;
  for (int r = 1; best < 0 && r < kMaxRing; ++r)
    for (int j = cj - r; j <= cj + r; ++j)
      for (int i = ci - r; i <= ci + r; ++i) {
        auto it = grid.find({i, j});
        if (it == grid.end()) continue;
        for (int w : it->second) {
          const double dd = (V.row(w).transpose() - p).squaredNorm();
          if (dd < bd) bd = dd, best = w;
        }
      }
  return best;
}

// Nearest mesh vertex by exhaustive search (first of equals); -1 only for an empty mesh.
int nearest_of_all(const Eigen::MatrixX2d& V, const Eigen::Vector2d& p) {
  int best = -1;
  double bd = INFINITY;
  for (Eigen::Index w = 0; w < V.rows(); ++w) {
    const double dd = (V.row(w).transpose() - p).squaredNorm();
    if (best < 0 || dd < bd) bd = dd, best = int(w);
  }
  return best;
}

}  // namespace

CourseConstraints course_constraints(const DomainMesh& mesh, const std::vector<char>& mesh_supported) {
  CourseConstraints out;
  out.aligned.assign(mesh.constrained_edges.size(), 0);
  for (size_t e = 0; e < out.aligned.size(); ++e) {
    const auto [a, b] = mesh.constrained_edges[e];
    const bool boundary = mesh.constrained_edge_curve[e] < kInteriorCurveBase;
    const bool open = boundary && !(mesh_supported[size_t(a)] && mesh_supported[size_t(b)]);
    out.aligned[e] = open;
    out.any_open = out.any_open || open;
  }
  if (!out.any_open)
    for (size_t e = 0; e < out.aligned.size(); ++e) out.aligned[e] = mesh.constrained_edge_curve[e] < kInteriorCurveBase;
  return out;
}

Eigen::MatrixX2d course_directions(const DomainMesh& mesh, const Eigen::VectorXcd& F2, const Eigen::MatrixX2d& points,
                                   const std::string& where) {
  if (mesh.V.rows() == 0 || F2.size() != mesh.V.rows())
    throw InvalidInput(where + ": the course field has " + std::to_string(F2.size()) + " values for " +
                       std::to_string(mesh.V.rows()) + " domain-mesh vertices");
  if (!mesh.V.allFinite() || !points.allFinite())
    throw InvalidInput(where + ": non-finite coordinates where the course field is sampled");
  // The bucket grid needs cell coordinates well inside int; otherwise search all vertices.
  const double cell = std::max(mesh.mean_edge_length, kMinCell);
  const double extent = std::max(mesh.V.cwiseAbs().maxCoeff(), points.rows() ? points.cwiseAbs().maxCoeff() : 0.0);
  const bool use_grid = std::isfinite(cell) && extent / cell < kMaxCellIndex;
  Grid grid;
  if (use_grid)
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      grid[{int(std::floor(mesh.V(v, 0) / cell)), int(std::floor(mesh.V(v, 1) / cell))}].push_back(int(v));
  Eigen::MatrixX2d fdir(points.rows(), 2);
  for (Eigen::Index v = 0; v < points.rows(); ++v) {
    const Eigen::Vector2d p = points.row(v);
    int best = use_grid ? nearest_in_rings(grid, mesh.V, p, cell) : -1;
    // No mesh vertex within the rings (a mesh much coarser here than its mean edge length).
    if (best < 0) best = nearest_of_all(mesh.V, p);
    const double th = std::arg(F2[best]) / 2.0;
    fdir.row(v) << std::cos(th), std::sin(th);
  }
  return fdir;
}

std::vector<double> edge_scores(const Eigen::MatrixX2d& points, const std::vector<std::array<int, 2>>& edges,
                                const Eigen::MatrixX2d& fdir) {
  std::vector<double> score(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    const Eigen::Vector2d ed = (points.row(b) - points.row(a)).normalized();
    std::complex<double> fa = std::polar(1.0, 2 * std::atan2(fdir(a, 1), fdir(a, 0))),
                         fb = std::polar(1.0, 2 * std::atan2(fdir(b, 1), fdir(b, 0)));
    const double th = std::arg(fa + fb) / 2.0;
    score[e] = std::abs(ed.dot(Eigen::Vector2d(std::cos(th), std::sin(th))));
  }
  return score;
}

}  // namespace masonry::gen
