#include "verify/contact.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "generator/core/errors.h"

namespace masonry::verify {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat66 = Eigen::Matrix<double, 6, 6>;
constexpr double kGravity = 9.81;

// One contact point: a vertex of an interface polygon, with its share of the polygon's area.
struct ContactPoint {
  int a = -1, b = -1;                  // blocks (b < 0: a support, fixed)
  int iface = -1;                      // index of its interface
  Eigen::Vector3d p;                   // position [m]
  Eigen::Vector3d n, t1, t2;           // normal from b into a, tangents
  double kn = 0, kt = 0;               // [N/m]
  Mat36 Ba, Bb;                        // relative displacement δ = Ba x_a − Bb x_b
  double gap0 = 0;                     // full opening [m] (ContactOptions::joint_gap), scaled by the gap phase
};

// Displacement of point p of a block with centroid c: u + θ × (p − c), with the rotation scaled
// by L (x = (u, L θ)) so that every unknown is a length.
Mat36 point_map(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double L) {
  const Eigen::Vector3d r = (p - c) / L;
  Mat36 B;
  B.leftCols<3>().setIdentity();
  B.rightCols<3>() << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;  // −[r]×
  return B;
}

struct Model {
  int nb = 0;
  double L = 1, w_mean = 1, total = 0;
  std::vector<double> weight;
  std::vector<Eigen::Vector3d> centroid;
  std::vector<double> radius;          // centroid to the farthest contact point [m]
  std::vector<ContactPoint> pts;
  std::vector<std::pair<int, int>> pairs;  // distinct (a, b) block pairs with b >= 0, a != b
  double mu = 0.8;
};

// Vertex shares of a convex polygon's area: half of each fan triangle (about the centroid) a vertex
// belongs to.
std::vector<double> vertex_areas(const Interface& f) {
  const size_t n = f.polygon.size();
  std::vector<double> A(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    const double t = 0.5 * (f.polygon[k] - f.centroid).cross(f.polygon[(k + 1) % n] - f.centroid).norm();
    A[k] += 0.5 * t, A[(k + 1) % n] += 0.5 * t;
  }
  return A;
}

Model build_model(const gen::BlockAssembly& as, const std::vector<Interface>& ifs, const ContactOptions& o) {
  if (as.blocks.empty()) throw InvalidInput("assembly has no blocks");
  if (ifs.empty()) throw InvalidInput("no interfaces: the blocks touch nothing");
  if (as.friction < 0) throw InvalidInput("friction must be >= 0");
  if (std::none_of(ifs.begin(), ifs.end(), [](const Interface& f) { return f.b < 0; }))
    throw InvalidInput("no block touches a support: nothing can carry the weight");
  if (!(o.joint_gap >= 0) || !std::isfinite(o.joint_gap)) throw InvalidInput("contact options: joint_gap must be >= 0 and finite");
  if (!(o.compliance > 0) || !(o.shear_ratio > 0) || o.gravity_steps < 1)
    throw InvalidInput("contact options: compliance and shear_ratio must be > 0, gravity_steps >= 1");
  Model m;
  m.nb = static_cast<int>(as.blocks.size());
  m.L = as.characteristic_length_m;
  m.mu = as.friction;
  m.weight.resize(size_t(m.nb));
  m.centroid.resize(size_t(m.nb));
  m.radius.assign(size_t(m.nb), 0.0);
  for (int i = 0; i < m.nb; ++i) {
    const gen::MassProperties mp = gen::mass_properties(as.blocks[size_t(i)]);
    if (!(mp.volume > 0)) throw InvalidInput("block " + std::to_string(i) + " has zero or negative volume");
    m.weight[size_t(i)] = mp.volume * as.density_kg_m3 * kGravity;
    m.centroid[size_t(i)] = mp.centroid;
    m.total += m.weight[size_t(i)];
  }
  m.w_mean = m.total / m.nb;
  const double k_area = as.density_kg_m3 * kGravity / o.compliance;  // [Pa/m]
  std::mt19937_64 rng(o.gap_seed);
  for (size_t fi = 0; fi < ifs.size(); ++fi) {
    const Interface& f = ifs[fi];
    const std::vector<double> A = vertex_areas(f);
    // one gap per interface, uniform in [0, joint_gap): the joint stays planar, only short of contact
    const double joint_gap = o.joint_gap > 0 ? o.joint_gap * double(rng() >> 11) * 0x1.0p-53 : 0.0;
    for (size_t k = 0; k < f.polygon.size(); ++k) {
      ContactPoint c;
      c.a = f.a, c.b = f.b;
      c.iface = int(fi), c.p = f.polygon[k];
      c.n = f.normal, c.t1 = f.u, c.t2 = f.v;
      c.kn = k_area * A[k];
      c.kt = o.shear_ratio * c.kn;
      c.Ba = point_map(f.polygon[k], m.centroid[size_t(f.a)], m.L);
      c.Bb = f.b >= 0 ? point_map(f.polygon[k], m.centroid[size_t(f.b)], m.L) : Mat36::Zero();
      c.gap0 = joint_gap;
      m.radius[size_t(f.a)] = std::max(m.radius[size_t(f.a)], (f.polygon[k] - m.centroid[size_t(f.a)]).norm());
      if (f.b >= 0) m.radius[size_t(f.b)] = std::max(m.radius[size_t(f.b)], (f.polygon[k] - m.centroid[size_t(f.b)]).norm());
      if (c.kn > 0) m.pts.push_back(c);
    }
    if (f.b >= 0 && f.a != f.b) m.pairs.emplace_back(std::min(f.a, f.b), std::max(f.a, f.b));
  }
  std::sort(m.pairs.begin(), m.pairs.end());
  m.pairs.erase(std::unique(m.pairs.begin(), m.pairs.end()), m.pairs.end());
  return m;
}

// History of a load path: the slip of every contact point (tangent frame) and the converged
// displacements.
struct State {
  Eigen::VectorXd x;
  std::vector<Eigen::Vector2d> slip;
};

Eigen::Vector3d relative(const ContactPoint& c, const Eigen::VectorXd& x) {
  Eigen::Vector3d d = c.Ba * x.segment<6>(6 * c.a);
  if (c.b >= 0) d -= c.Bb * x.segment<6>(6 * c.b);
  return d;
}

// Π, its gradient and (optionally) its Hessian contributions per point in the relative-displacement
// space. `Y` are the friction bounds (INFINITY: stick).
struct Eval {
  double energy = 0;
  Eigen::VectorXd grad;
};

class Solver {
 public:
  Solver(const Model& m, const ContactOptions& o) : m_(m), o_(o) { analyse(); }

  // External load: gravity fraction s (signed by options), plus λ × the pattern.
  Eigen::VectorXd load(double s, LoadPattern p, int load_block, double lambda) const {
    Eigen::VectorXd F = Eigen::VectorXd::Zero(6 * m_.nb);
    for (int i = 0; i < m_.nb; ++i) F[6 * i + 2] = -o_.gravity_sign * s * m_.weight[size_t(i)];
    if (p == LoadPattern::PointLoad) F[6 * load_block + 2] -= lambda * m_.total;
    if (p == LoadPattern::Horizontal)
      for (int i = 0; i < m_.nb; ++i) F[6 * i] += lambda * m_.weight[size_t(i)];
    return F;
  }

  double normal_force(const ContactPoint& c, const Eigen::VectorXd& x) const {
    return c.kn * std::max(-(gap_scale_ * c.gap0 + c.n.dot(relative(c, x))), 0.0);
  }

  // Energy and gradient at x (Hessian into H_ when asked).
  Eval evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& F, const std::vector<Eigen::Vector2d>& slip,
                const std::vector<double>& Y, bool hessian) {
    Eval e;
    e.grad = -F;
    e.energy = -F.dot(x);
    if (hessian) std::fill(blocks_.begin(), blocks_.end(), Mat66::Zero());
    for (size_t k = 0; k < m_.pts.size(); ++k) {
      const ContactPoint& c = m_.pts[k];
      const Eigen::Vector3d d = relative(c, x);
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
      const double gap = gap_scale_ * c.gap0 + c.n.dot(d);
      if (gap < 0) {
        e.energy += 0.5 * c.kn * gap * gap;
        g += c.kn * gap * c.n;
        K += c.kn * c.n * c.n.transpose();
      }
      const Eigen::Vector2d z(c.t1.dot(d) - slip[k].x(), c.t2.dot(d) - slip[k].y());
      const double r = z.norm();
      Eigen::Matrix<double, 3, 2> T;
      T << c.t1, c.t2;
      if (c.kt * r <= Y[k]) {  // stick
        e.energy += 0.5 * c.kt * r * r;
        g += c.kt * (T * z);
        K += c.kt * T * T.transpose();
      } else if (Y[k] > 0) {   // slip at the bound
        const Eigen::Vector2d zh = z / r;
        e.energy += Y[k] * r - Y[k] * Y[k] / (2 * c.kt);
        g += Y[k] * (T * zh);
        K += (Y[k] / r) * T * (Eigen::Matrix2d::Identity() - zh * zh.transpose()) * T.transpose();
      }
      e.grad.segment<6>(6 * c.a) += c.Ba.transpose() * g;
      if (c.b >= 0) e.grad.segment<6>(6 * c.b) -= c.Bb.transpose() * g;
      if (hessian) {
        blocks_[size_t(diag_[size_t(c.a)])] += c.Ba.transpose() * K * c.Ba;
        if (c.b >= 0) {
          blocks_[size_t(diag_[size_t(c.b)])] += c.Bb.transpose() * K * c.Bb;
          // lower triangle: row block max(a, b), column block min(a, b)
          const Mat66 off = -(c.Ba.transpose() * K * c.Bb);  // rows a, columns b
          const int slot = pair_slot(c.a, c.b);
          if (c.a > c.b) blocks_[size_t(slot)] += off;
          else blocks_[size_t(slot)] += off.transpose();
        }
      }
    }
    return e;
  }

  // Newton on Π for fixed bounds Y from x; returns false on runaway (a mechanism) or no convergence.
  enum class Outcome { Converged, Runaway, NotConverged };
  // At most `steps` Newton steps; Converged when the gradient is below factor × tolerance.
  Outcome minimise(Eigen::VectorXd& x, const Eigen::VectorXd& F, const std::vector<Eigen::Vector2d>& slip,
                   const std::vector<double>& Y, int steps, double factor = 1.0) {
    for (int it = 0; it < steps; ++it) {
      Eval e = evaluate(x, F, slip, Y, true);
      if (small(e.grad, factor)) return Outcome::Converged;
      ++newton_iterations;
      const Eigen::VectorXd dx = solve(-e.grad);
      const double slope = e.grad.dot(dx);
      if (!(slope < 0)) {
        if (small(e.grad, 1e3 * factor)) return Outcome::Converged;
        failure = "Newton: no descent direction at gradient " + num(gradient_units(e.grad) * o_.tolerance) + " W/block";
        return Outcome::NotConverged;
      }
      // Line search on the convex, piecewise-quadratic Π: the directional derivative φ'(α) =
      // ∇Π(x + α dx)·dx increases with α; find where it changes sign (the step is grown while Π
      // still descends, until a mechanism runs away), then regula falsi (Illinois) to |φ'| ≤
      // 0.1 |φ'(0)|. Where Π is linear along dx (slipping contacts) no Newton step length is right.
      auto dphi = [&](double a) { return evaluate(x + a * dx, F, slip, Y, false).grad.dot(dx); };
      const double runaway = runaway_displacement();
      double a_lo = 0, d_lo = slope, a_hi = 1.0, d_hi = dphi(1.0);
      while (d_hi < 0 && max_displacement(x + a_hi * dx) <= runaway) a_lo = a_hi, d_lo = d_hi, a_hi *= 4, d_hi = dphi(a_hi);
      double alpha = a_hi;
      if (d_hi > 0) {
        int side = 0;
        for (int ls = 0; ls < 30; ++ls) {
          alpha = a_lo - d_lo * (a_hi - a_lo) / (d_hi - d_lo);
          const double d = dphi(alpha);
          if (std::abs(d) <= 0.1 * std::abs(slope)) break;
          if (d < 0) {
            a_lo = alpha, d_lo = d;
            if (side == -1) d_hi *= 0.5;
            side = -1;
          } else {
            a_hi = alpha, d_hi = d;
            if (side == 1) d_lo *= 0.5;
            side = 1;
          }
        }
      }
      const Eigen::VectorXd xn = x + alpha * dx;
      x = xn;
      if (max_displacement(x) > runaway_displacement()) return Outcome::Runaway;
    }
    const double g = gradient_units(evaluate(x, F, slip, Y, false).grad);
    if (g <= factor) return Outcome::Converged;
    failure = "Newton: gradient " + num(g * o_.tolerance) + " W/block after " + std::to_string(steps) + " steps (wanted " +
              num(factor * o_.tolerance) + ")";
    return Outcome::NotConverged;
  }

  // One load step from `from` to load F: a fixed point on the friction bounds. The first pass
  // solves the stick problem (no slip); each next pass takes Y = boost × μ f_n from the previous
  // one (relaxed when the bounds oscillate; boost = friction_continuation halved per pass down
  // to 1) and minimises Π again, warm-started, inexactly (to a tenth of the gradient the new
  // bounds leave). Converged when a tight pass leaves bounds that
  // change by less than friction_tolerance of the largest. On success `to` holds the converged
  // state with updated slips.
  Outcome step(const State& from, const Eigen::VectorXd& F, State& to, Eigen::VectorXd& last_x) {
    Eigen::VectorXd x = from.x;
    std::vector<double> Y(m_.pts.size(), INFINITY), B = Y;  // bounds used; bounds before the boost
    double omega = 1.0, prev_change = INFINITY, last_change = INFINITY;
    double boost = std::max(1.0, o_.friction_continuation);
    int rising = 0;
    for (int pass = 0; pass < o_.max_fixed_point; ++pass) {
      const double factor = pass == 0 ? 1.0 : std::clamp(0.1 * gradient_units(evaluate(x, F, from.slip, Y, false).grad), 1.0, 1e6);
      const Outcome out = minimise(x, F, from.slip, Y, o_.max_newton, factor);
      last_x = x;
      if (out != Outcome::Converged) return out;
      // the Coulomb bounds of x, and how far the current ones are from them
      std::vector<double> target;
      double change = 0, scale = 0;
      auto consistent_bounds = [&] {
        target = coulomb_bounds(x);
        change = scale = 0;
        for (size_t k = 0; k < m_.pts.size(); ++k) {
          change = std::max(change, std::isinf(Y[k]) ? INFINITY : std::abs(target[k] - Y[k]));
          scale = std::max(scale, target[k]);
        }
        return boost <= 1.0 && change <= o_.friction_tolerance * std::max(scale, 1e-300);
      };
      bool consistent = consistent_bounds();
      if (consistent && factor > 1.0) {  // consistent after an inexact pass: settle x at these bounds
        const Outcome tight = minimise(x, F, from.slip, Y, o_.max_newton, 1.0);
        last_x = x;
        if (tight != Outcome::Converged) return tight;
        consistent = consistent_bounds();
      }
      if (consistent) {
        to.x = x;
        to.slip = from.slip;
        for (size_t k = 0; k < m_.pts.size(); ++k) to.slip[k] = updated_slip(m_.pts[k], x, from.slip[k], Y[k]);
        return Outcome::Converged;
      }
      for (size_t k = 0; k < m_.pts.size(); ++k) B[k] = std::isinf(B[k]) ? target[k] : (1 - omega) * B[k] + omega * target[k];
      if (pass > 0) boost = std::max(1.0, 0.5 * boost);
      for (size_t k = 0; k < m_.pts.size(); ++k) Y[k] = boost * B[k];
      rising = change > 0.95 * prev_change ? rising + 1 : 0;
      if (rising >= 3) omega = std::max(0.1, 0.5 * omega), rising = 0;  // oscillating: relax
      prev_change = change;
      last_change = change / std::max(scale, 1e-300);
    }
    failure = "friction bounds still change by " + num(last_change) + " of the largest after " +
              std::to_string(o_.max_fixed_point) + " passes";
    return Outcome::NotConverged;
  }

  // Displacement past which a step counts as running away: collapse_displacement elastic
  // scales, or with joint gaps (settlements proportional to the gap, not to the compliance) the
  // end of small-displacement kinematics, gap_settlement_limit × L.
  double runaway_displacement() const {
    const double elastic = o_.collapse_displacement * o_.compliance * m_.L;
    return o_.joint_gap > 0 && gap_scale_ > 0 ? std::max(elastic, o_.gap_settlement_limit * m_.L) : elastic;
  }

  // Largest displacement of a point of block i's contacts: translation + rotation × radius.
  double block_motion(const Eigen::VectorXd& x, int i) const {
    return x.segment<3>(6 * i).norm() + x.segment<3>(6 * i + 3).norm() / m_.L * m_.radius[size_t(i)];
  }

  double max_displacement(const Eigen::VectorXd& x) const {
    double d = 0;
    for (int i = 0; i < m_.nb; ++i) d = std::max(d, block_motion(x, i));
    return d;
  }

  std::vector<double> coulomb_bounds(const Eigen::VectorXd& x) const {
    std::vector<double> y(m_.pts.size());
    for (size_t k = 0; k < m_.pts.size(); ++k) y[k] = m_.mu * normal_force(m_.pts[k], x);
    return y;
  }

  // Blocks by decreasing motion. A motion that is not finite (a step that blew up) counts as the
  // largest: the sort needs a strict weak order, which NaN breaks (it crashed std::stable_sort).
  std::vector<int> most_moving(const Eigen::VectorXd& x, size_t count) const {
    if (x.size() < 6 * m_.nb) return {};
    std::vector<double> key(size_t(m_.nb));
    for (int i = 0; i < m_.nb; ++i) {
      const double d = block_motion(x, i);
      key[size_t(i)] = std::isfinite(d) ? d : INFINITY;
    }
    std::vector<int> id(size_t(m_.nb));
    std::iota(id.begin(), id.end(), 0);
    std::stable_sort(id.begin(), id.end(), [&](int p, int q) { return key[size_t(p)] > key[size_t(q)]; });
    id.resize(std::min(count, id.size()));
    return id;
  }

  // The contact forces of state s summed per interface (forces on block a). At a converged state
  // the slips are updated, so k_t |z| <= μ f_n up to the fixed point's tolerance; the clamp makes
  // the friction force Coulomb's exactly.
  std::vector<ContactInterfaceForce> interface_forces(const State& s, const std::vector<Interface>& ifs) const {
    std::vector<ContactInterfaceForce> out(ifs.size());
    std::vector<double> normal_sum(ifs.size(), 0.0);                                      // Σ f_n
    std::vector<Eigen::Vector3d> pressure_moment(ifs.size(), Eigen::Vector3d::Zero());  // Σ f_n p
    std::vector<int> loaded(ifs.size(), 0);
    for (size_t k = 0; k < m_.pts.size(); ++k) {
      const ContactPoint& c = m_.pts[k];
      ContactInterfaceForce& F = out[size_t(c.iface)];
      ++F.points;
      const Eigen::Vector3d d = relative(c, s.x);
      const double fn = c.kn * std::max(-(gap_scale_ * c.gap0 + c.n.dot(d)), 0.0);
      if (fn <= 0) {
        ++F.open_points;
        continue;
      }
      ++loaded[size_t(c.iface)];
      const Eigen::Vector2d z(c.t1.dot(d) - s.slip[k].x(), c.t2.dot(d) - s.slip[k].y());
      const double r = z.norm(), ft = std::min(c.kt * r, m_.mu * fn);
      F.sliding_points += c.kt * r >= m_.mu * fn * (1 - 1e-6);
      Eigen::Vector3d f = fn * c.n;
      if (r > 0) f -= ft * (z.x() * c.t1 + z.y() * c.t2) / r;
      F.resultant += f;
      normal_sum[size_t(c.iface)] += fn;
      pressure_moment[size_t(c.iface)] += fn * c.p;
    }
    for (size_t i = 0; i < ifs.size(); ++i) {
      ContactInterfaceForce& F = out[i];
      const Interface& I = ifs[i];
      F.normal_N = F.resultant.dot(I.normal);
      F.shear_N = (F.resultant - F.normal_N * I.normal).norm();
      F.centre_of_pressure = normal_sum[i] > 0 ? Eigen::Vector3d(pressure_moment[i] / normal_sum[i]) : I.centroid;
      F.eccentricity = I.area > 0 ? (F.centre_of_pressure - I.centroid).norm() / std::sqrt(I.area) : 0.0;
      F.hinge = loaded[i] > 0 && F.open_points > 0;
      F.sliding = loaded[i] > 0 && F.sliding_points == loaded[i];
    }
    return out;
  }

  // Fraction of the joint gaps open now (the gap phase ramps it from 0 to 1).
  void set_gap_scale(double s) { gap_scale_ = s; }

  int newton_iterations = 0, factorizations = 0;
  std::string failure;  // why the last step did not converge

 private:
  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }
  // Largest gradient entry in units of tolerance × mean block weight.
  double gradient_units(const Eigen::VectorXd& g) const {
    return (g.size() ? g.cwiseAbs().maxCoeff() : 0.0) / (o_.tolerance * m_.w_mean);
  }
  bool small(const Eigen::VectorXd& g, double factor = 1.0) const { return gradient_units(g) <= factor; }

  Eigen::Vector2d updated_slip(const ContactPoint& c, const Eigen::VectorXd& x, const Eigen::Vector2d& s, double Y) const {
    const Eigen::Vector3d d = relative(c, x);
    const Eigen::Vector2d z(c.t1.dot(d) - s.x(), c.t2.dot(d) - s.y());
    const double r = z.norm();
    if (c.kt * r <= Y || r <= 0) return s;
    return s + (r - Y / c.kt) * (z / r);
  }

  int pair_slot(int a, int b) const {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    const auto it = std::lower_bound(m_.pairs.begin(), m_.pairs.end(), key);
    return pair_first_ + static_cast<int>(it - m_.pairs.begin());
  }

  // Sparsity: a 6×6 block per block (diagonal) and per touching pair (lower triangle).
  void analyse() {
    diag_.resize(size_t(m_.nb));
    std::iota(diag_.begin(), diag_.end(), 0);
    pair_first_ = m_.nb;
    blocks_.assign(size_t(m_.nb) + m_.pairs.size(), Mat66::Zero());
    H_.resize(6 * m_.nb, 6 * m_.nb);
    std::vector<Eigen::Triplet<double>> t;
    auto put = [&](int r, int c, bool diag) {
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          if (!diag || j <= i) t.emplace_back(6 * r + i, 6 * c + j, 1.0);
    };
    for (int i = 0; i < m_.nb; ++i) put(i, i, true);
    for (const auto& [a, b] : m_.pairs) put(b, a, false);  // row max, column min
    H_.setFromTriplets(t.begin(), t.end());
    H_.makeCompressed();
    llt_.analyzePattern(H_);
  }

  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) {
    // fill H_'s values from the blocks (lower triangle), with a relative regularisation that
    // bounds steps along mechanisms (they run away) without moving any equilibrium
    double dmax = 0;
    for (int i = 0; i < m_.nb; ++i) dmax = std::max(dmax, blocks_[size_t(i)].diagonal().maxCoeff());
    const double reg = 1e-12 * std::max(dmax, 1e-300);
    for (int col = 0; col < H_.outerSize(); ++col)
      for (SpMat::InnerIterator it(H_, col); it; ++it) {
        const int r = static_cast<int>(it.row()), c = static_cast<int>(it.col());
        const int br = r / 6, bc = c / 6;
        const int slot = br == bc ? diag_[size_t(br)] : pair_slot(br, bc);
        const Mat66& B = blocks_[size_t(slot)];  // rows of the larger block id
        it.valueRef() = B(r % 6, c % 6) + (r == c ? reg : 0.0);
      }
    llt_.factorize(H_);
    ++factorizations;
    if (llt_.info() != Eigen::Success) throw SolverError("contact verdict: CHOLMOD factorisation failed");
    return llt_.solve(rhs);
  }

  const Model& m_;
  const ContactOptions& o_;
  double gap_scale_ = 0.0;
  std::vector<int> diag_;
  int pair_first_ = 0;
  std::vector<Mat66> blocks_;
  SpMat H_;
  Eigen::CholmodSimplicialLLT<SpMat, Eigen::Lower> llt_;
};

// Path following: the load parameter p grows from `st` towards p_max in increments that double
// after a converged step and halve after a failed one (a large increment can fail where small
// ones pass: the friction fixed point's early passes slip more than the converged state), until
// the increment falls below `min_step(p)`. The failure that ends it is the one nearest the last
// converged state.
struct PathEnd {
  double reached = 0.0;
  Solver::Outcome failed = Solver::Outcome::Converged;  // Converged: p_max was reached
  Eigen::VectorXd motion;                               // of the failing step from the last state
  std::string failure;
  bool budget = false;                                  // stopped by the step budget
};
template <class Load, class MinStep>
PathEnd follow(Solver& S, State& st, double p_max, double dp, const Load& load, const MinStep& min_step,
               const ContactOptions& o, const char* phase, int max_steps) {
  PathEnd end;
  double p = 0;
  State trial;
  Eigen::VectorXd last;
  for (int steps = 0; p < p_max; ++steps) {
    if (steps >= max_steps) {
      end.failed = Solver::Outcome::NotConverged, end.failure = "step budget", end.budget = true;
      break;
    }
    const double q = std::min(p + dp, p_max);
    const auto out = S.step(st, load(q), trial, last);
    if (o.progress)
      o.progress(phase, q, out == Solver::Outcome::Converged ? "holds" : out == Solver::Outcome::Runaway ? "runs away" : "not converged",
                 S.newton_iterations);
    if (out == Solver::Outcome::Converged) {
      p = q, st = std::move(trial), dp *= 2;
      continue;
    }
    end.failed = out, end.motion = last - st.x, end.failure = S.failure;
    dp = 0.5 * (q - p);
    if (dp < min_step(p)) break;
  }
  end.reached = p;
  if (p >= p_max) end.failed = Solver::Outcome::Converged, end.budget = false;
  return end;
}

}  // namespace

ContactResult solve_contact(const gen::BlockAssembly& as, const std::vector<Interface>& ifs, LoadPattern pattern,
                            int load_block, const ContactOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Model m = build_model(as, ifs, o);
  if (pattern == LoadPattern::PointLoad) {
    if (load_block < 0) load_block = as.load_block >= 0 ? as.load_block : m.nb / 2;
    if (load_block >= m.nb) throw InvalidInput("load block out of range");
  }
  Solver S(m, o);
  ContactResult res;
  res.contact_points = static_cast<int>(m.pts.size());
  State st{Eigen::VectorXd::Zero(6 * m.nb), std::vector<Eigen::Vector2d>(m.pts.size(), Eigen::Vector2d::Zero())};
  // gravity: steps of 1/gravity_steps, refined down to 1/32 of that before a failure counts
  const double dg = 1.0 / o.gravity_steps;
  const PathEnd g = follow(S, st, 1.0, dg, [&](double s) { return S.load(s, LoadPattern::None, -1, 0.0); },
                           [&](double) { return dg / 32; }, o, "gravity", 1 << 20);
  res.gravity_reached = g.reached;
  PathEnd end = g;
  if (g.failed == Solver::Outcome::Converged && o.joint_gap > 0) {
    // imperfect fit: the joints of the standing structure open to their gaps in steps
    const PathEnd gp = follow(S, st, 1.0, 1.0 / 8, [&](double s) { S.set_gap_scale(s); return S.load(1.0, LoadPattern::None, -1, 0.0); },
                              [&](double) { return 1.0 / 256; }, o, "gaps", 1 << 20);
    res.gap_reached = gp.reached;
    S.set_gap_scale(gp.reached);
    end = gp;
  }
  res.status = end.failed == Solver::Outcome::Converged ? "stands" : end.failed == Solver::Outcome::Runaway ? "collapses" : "not_converged";
  if (end.failed == Solver::Outcome::NotConverged) res.diagnostic = end.failure;
  res.stands = res.status == "stands";
  res.first_moving = S.most_moving(res.stands ? st.x : end.motion, 8);
  res.max_displacement_m = S.max_displacement(st.x);
  res.max_displacement_rel = res.max_displacement_m / m.L;
  {
    // the census of the last converged state comes from its per-interface forces
    std::vector<ContactInterfaceForce> forces = S.interface_forces(st, ifs);
    for (const auto& F : forces) res.open_contacts += F.open_points, res.sliding_contacts += F.sliding_points;
    if (end.failed == Solver::Outcome::Converged || g.reached > 0) res.forces = std::move(forces);
  }
  res.load_status = "not_run";
  if (res.stands && pattern != LoadPattern::None) {
    // λ from 1/64 W (or 1/64 of each weight), to a relative precision of 2^-bisections
    const double rel = std::ldexp(1.0, -o.bisections);
    const PathEnd l = follow(S, st, o.max_load_factor, 1.0 / 64, [&](double lam) { return S.load(1.0, pattern, load_block, lam); },
                             [&](double p) { return rel * std::max(p, 1.0 / 64); }, o, "load", o.max_load_steps);
    res.load_factor = l.reached;
    if (l.failed == Solver::Outcome::Converged) {
      res.load_status = "unbounded";
    } else {
      // the failure nearest the last equilibrium ran away (a mechanism) or did not converge
      // (then λ is a lower bound)
      res.load_status = l.budget ? "step_budget" : l.failed == Solver::Outcome::Runaway ? "collapse_load" : "not_converged";
      if (l.failed == Solver::Outcome::NotConverged)
        res.diagnostic = "load factor " + std::to_string(l.reached) + " held, then: " + l.failure;
      res.collapse_blocks = S.most_moving(l.motion, 8);
    }
  }
  res.newton_iterations = S.newton_iterations;
  res.factorizations = S.factorizations;
  res.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace masonry::verify
