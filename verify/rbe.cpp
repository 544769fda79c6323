#include "verify/rbe.h"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>

#include <Eigen/Geometry>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include "generator/core/errors.h"
#include "verify/rbe_ipm.h"

namespace masonry::verify {
namespace {

struct Face {
  Eigen::Vector3d n, c;  // outward unit normal, centroid
  std::vector<Eigen::Vector3d> poly;
};

Face make_face(const std::vector<Eigen::Vector3d>& poly) {
  Face F;
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < poly.size(); ++k) n += poly[k].cross(poly[(k + 1) % poly.size()]), c += poly[k];
  if (n.norm() <= 0) throw InvalidInput("degenerate face (zero area)");
  F.n = n.normalized();
  F.c = c / static_cast<double>(poly.size());
  F.poly = poly;
  return F;
}

double off_plane(const Face& F) {
  double d = 0;
  for (const auto& p : F.poly) d = std::max(d, std::abs(F.n.dot(p - F.c)));
  return d;
}

bool convex_polygon(const Face& F) {
  const size_t n = F.poly.size();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d a = F.poly[k], b = F.poly[(k + 1) % n], c = F.poly[(k + 2) % n];
    if ((b - a).cross(c - b).dot(F.n) < -1e-12 * (b - a).norm() * (c - b).norm()) return false;
  }
  return true;
}

// Faces of a block as planar convex polygons. Edge-adjacent faces in one plane (within
// planar_tol; e.g. the two triangles of a planar side quad of a generated block) are merged into
// one polygon when their union is convex, so that an interface is one contact polygon.
std::vector<Face> faces_of(const gen::Block& b, double planar_tol) {
  std::vector<Face> faces;
  for (const auto& f : b.faces) {
    std::vector<Eigen::Vector3d> poly;
    for (int v : f) poly.push_back(b.vertices.row(v).transpose());
    faces.push_back(make_face(poly));
    if (off_plane(faces.back()) > planar_tol)
      throw InvalidInput("a face is not planar (a vertex lies " + std::to_string(off_plane(faces.back())) + " m off its plane)");
  }
  // union-find over faces sharing an edge in one plane
  std::vector<int> parent(b.faces.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
    return i;
  };
  std::map<std::pair<int, int>, int> edge_face;
  for (size_t fi = 0; fi < b.faces.size(); ++fi) {
    const auto& f = b.faces[fi];
    for (size_t k = 0; k < f.size(); ++k) {
      const int u = f[k], v = f[(k + 1) % f.size()];
      const auto it = edge_face.find({v, u});  // the neighbour traverses it the other way
      if (it != edge_face.end()) {
        const Face &A = faces[fi], &B = faces[size_t(it->second)];
        bool same = A.n.dot(B.n) > 1 - 1e-9;
        for (const auto& p : B.poly) same = same && std::abs(A.n.dot(p - A.c)) <= planar_tol;
        if (same) parent[size_t(root(int(fi)))] = root(it->second);
      }
      edge_face[{u, v}] = static_cast<int>(fi);
    }
  }
  std::map<int, std::vector<int>> groups;
  for (size_t fi = 0; fi < b.faces.size(); ++fi) groups[root(int(fi))].push_back(int(fi));
  std::vector<Face> out;
  for (const auto& [r, members] : groups) {
    if (members.size() > 1) {
      // boundary loop: directed edges whose reverse is not in the group
      std::set<std::pair<int, int>> dir;
      for (int fi : members)
        for (size_t k = 0; k < b.faces[size_t(fi)].size(); ++k)
          dir.insert({b.faces[size_t(fi)][k], b.faces[size_t(fi)][(k + 1) % b.faces[size_t(fi)].size()]});
      std::map<int, int> next;
      bool simple = true;
      for (const auto& [u, v] : dir)
        if (!dir.count({v, u})) simple = simple && next.emplace(u, v).second;
      std::vector<Eigen::Vector3d> loop;
      if (simple && !next.empty()) {
        int v = next.begin()->first;
        for (size_t guard = 0; guard <= next.size(); ++guard) {
          loop.push_back(b.vertices.row(v).transpose());
          const auto it = next.find(v);
          if (it == next.end()) { simple = false; break; }
          v = it->second;
          if (v == next.begin()->first) break;
        }
        simple = simple && loop.size() == next.size();
      }
      if (simple && loop.size() >= 3) {
        Face merged = make_face(loop);
        if (convex_polygon(merged)) {
          out.push_back(std::move(merged));
          continue;
        }
      }
    }
    for (int fi : members) out.push_back(faces[size_t(fi)]);
  }
  for (const Face& F : out)
    if (!convex_polygon(F)) throw InvalidInput("a face is not a convex polygon");
  return out;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Sutherland-Hodgman: subject clipped by a convex counter-clockwise polygon.
std::vector<Eigen::Vector2d> clip(std::vector<Eigen::Vector2d> subject, const std::vector<Eigen::Vector2d>& clipper) {
  for (size_t e = 0; e < clipper.size() && !subject.empty(); ++e) {
    const Eigen::Vector2d a = clipper[e], b = clipper[(e + 1) % clipper.size()];
    std::vector<Eigen::Vector2d> out;
    for (size_t i = 0; i < subject.size(); ++i) {
      const Eigen::Vector2d p = subject[i], q = subject[(i + 1) % subject.size()];
      const double sp = cross2(b - a, p - a), sq = cross2(b - a, q - a);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    subject = std::move(out);
  }
  return subject;
}

double area2d(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

struct Box {
  Eigen::Vector3d lo, hi;
};
Box box_of(const gen::Block& b) { return {b.vertices.colwise().minCoeff().transpose(), b.vertices.colwise().maxCoeff().transpose()}; }
bool overlap(const Box& p, const Box& q, double tol) {
  return (p.lo.array() <= q.hi.array() + tol).all() && (q.lo.array() <= p.hi.array() + tol).all();
}

}  // namespace

std::vector<Interface> find_interfaces(const gen::BlockAssembly& as, double tol) {
  const double L = as.characteristic_length_m, dist = tol * L;
  std::vector<const gen::Block*> bodies;
  for (const auto& b : as.blocks) bodies.push_back(&b);
  for (const auto& b : as.supports) bodies.push_back(&b);
  const int nb = static_cast<int>(as.blocks.size());
  std::vector<std::vector<Face>> faces;
  std::vector<Box> boxes;
  for (size_t i = 0; i < bodies.size(); ++i) {
    try {
      faces.push_back(faces_of(*bodies[i], std::max(dist, 1e-9 * L)));
    } catch (const InvalidInput& e) {
      throw InvalidInput((i < as.blocks.size() ? "block " + std::to_string(i) : "support " + std::to_string(i - as.blocks.size())) +
                                  ": " + e.what());
    }
    boxes.push_back(box_of(*bodies[i]));
  }
  std::vector<Interface> out;
  for (int i = 0; i < nb; ++i)
    for (int j = i + 1; j < static_cast<int>(bodies.size()); ++j) {
      if (!overlap(boxes[i], boxes[j], dist)) continue;
      for (const Face& fa : faces[i])
        for (const Face& fb : faces[j]) {
          if (fa.n.dot(fb.n) > -1.0 + 1e-9) continue;           // not opposite
          if (std::abs(fa.n.dot(fb.c - fa.c)) > dist) continue;  // not coplanar
          Interface I;
          I.a = i;
          I.b = j < nb ? j : -1 - (j - nb);
          I.normal = fb.n;  // from b into a
          I.u = (std::abs(I.normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(I.normal).normalized();
          I.v = I.normal.cross(I.u);
          auto project = [&](const std::vector<Eigen::Vector3d>& poly) {
            std::vector<Eigen::Vector2d> p;
            for (const auto& x : poly) p.emplace_back((x - fa.c).dot(I.u), (x - fa.c).dot(I.v));
            if (area2d(p) < 0) std::reverse(p.begin(), p.end());
            return p;
          };
          const std::vector<Eigen::Vector2d> c = clip(project(fa.poly), project(fb.poly));
          if (c.size() < 3 || area2d(c) <= dist * dist) continue;
          I.area = area2d(c);
          for (const auto& q : c) I.polygon.push_back(fa.c + q.x() * I.u + q.y() * I.v);
          Eigen::Vector3d cen = Eigen::Vector3d::Zero();
          for (const auto& x : I.polygon) cen += x;
          I.centroid = cen / static_cast<double>(I.polygon.size());
          out.push_back(std::move(I));
        }
    }
  return out;
}

namespace {

constexpr double kGravity = 9.81;  // [m/s²]

void check_rbe_input(const gen::BlockAssembly& as, const std::vector<Interface>& ifs, const RbeOptions& o) {
  if (as.blocks.empty()) throw InvalidInput("assembly has no blocks");
  if (ifs.empty()) throw InvalidInput("no interfaces: the blocks touch nothing");
  if (as.friction < 0) throw InvalidInput("friction must be >= 0");
  if (o.pyramid_sides < 3) throw InvalidInput("pyramid needs >= 3 sides");
  if (std::none_of(ifs.begin(), ifs.end(), [](const Interface& f) { return f.b < 0; }))
    throw InvalidInput("no block touches a support: nothing can carry the weight");
}

struct BlockWeights {
  std::vector<double> weight;            // [N]
  std::vector<Eigen::Vector3d> centroid;
  double total = 0.0;                    // W [N]
};

BlockWeights block_weights(const gen::BlockAssembly& as) {
  const int nb = static_cast<int>(as.blocks.size());
  BlockWeights w;
  w.weight.resize(nb);
  w.centroid.resize(nb);
  for (int i = 0; i < nb; ++i) {
    const gen::MassProperties mp = gen::mass_properties(as.blocks[i]);
    if (!(mp.volume > 0)) throw InvalidInput("block " + std::to_string(i) + " has zero or negative volume");
    w.weight[i] = mp.volume * as.density_kg_m3 * kGravity;
    w.centroid[i] = mp.centroid;
    w.total += w.weight[i];
  }
  return w;
}

// The LP in triplet form. Columns: per interface vertex, m generators α_j >= 0 of the inscribed
// friction pyramid (force α_j (n + μ (cos φ_j u + sin φ_j v)), edges on the Coulomb cone) and a
// tension slack t >= 0 (force -t n, off unless self-weight is infeasible); then λ. Rows: 6 per
// block (forces / mean block weight, moments / (that x L)) — the generator form keeps the LP
// small (no friction rows).
struct RbeLp {
  int m = 0, per = 0;      // pyramid sides; columns per interface vertex (m generators + slack)
  std::vector<int> first;  // first column of each interface
  int lam = 0, nrow = 0, ncol = 0;
  std::vector<int> ri, ci;
  std::vector<double> val, rlo, rhi, clo, chi, obj;
  void add(int r, int c, double v) {
    if (v != 0.0) ri.push_back(r), ci.push_back(c), val.push_back(v);
  }
  int column(size_t I, size_t k) const { return first[I] + per * static_cast<int>(k); }  // vertex k's first
  int tension(size_t I, size_t k) const { return column(I, k) + m; }
};

RbeLp column_layout(const std::vector<Interface>& ifs, int pyramid_sides) {
  RbeLp lp;
  lp.m = pyramid_sides, lp.per = lp.m + 1;
  lp.first.resize(ifs.size());
  for (size_t I = 0; I < ifs.size(); ++I) lp.first[I] = lp.ncol, lp.ncol += lp.per * static_cast<int>(ifs[I].polygon.size());
  lp.lam = lp.ncol++;
  return lp;
}

// Σ F + λ P = -G = +w ẑ; Σ M = 0, per block (in force units `unit`).
void equilibrium_rows(RbeLp& lp, const BlockWeights& w, double unit, double gravity_sign) {
  for (double wi : w.weight) {
    const double rhs[6] = {0, 0, gravity_sign * wi / unit, 0, 0, 0};
    for (double v : rhs) lp.rlo.push_back(v), lp.rhi.push_back(v);
  }
  lp.nrow = 6 * static_cast<int>(w.weight.size());
}

// The m pyramid edges (on the Coulomb cone) and the tension direction of interface f.
std::vector<Eigen::Vector3d> pyramid_generators(const Interface& f, double friction, int m) {
  std::vector<Eigen::Vector3d> gen_dir(m + 1);
  for (int j = 0; j < m; ++j) {
    const double phi = 2 * M_PI * j / m;
    gen_dir[j] = f.normal + friction * (std::cos(phi) * f.u + std::sin(phi) * f.v);
  }
  gen_dir[m] = -f.normal;
  return gen_dir;
}

// Each generator's force and moment (arm / L) on block a (+) and block b (-; supports skipped).
void friction_pyramid_columns(RbeLp& lp, const std::vector<Interface>& ifs, const BlockWeights& w, double friction, double L) {
  for (size_t I = 0; I < ifs.size(); ++I) {
    const Interface& f = ifs[I];
    const std::vector<Eigen::Vector3d> gen_dir = pyramid_generators(f, friction, lp.m);
    for (size_t k = 0; k < f.polygon.size(); ++k) {
      const int c0 = lp.column(I, k);
      for (int side = 0; side < 2; ++side) {
        const int blk = side == 0 ? f.a : f.b;
        if (blk < 0) continue;  // support
        const double sgn = side == 0 ? 1.0 : -1.0;
        const Eigen::Vector3d arm = (f.polygon[k] - w.centroid[blk]) / L;
        for (int d = 0; d < lp.per; ++d) {
          const Eigen::Vector3d F = sgn * gen_dir[d];
          const Eigen::Vector3d M = arm.cross(F);
          for (int r = 0; r < 3; ++r) lp.add(6 * blk + r, c0 + d, F[r]), lp.add(6 * blk + 3 + r, c0 + d, M[r]);
        }
      }
    }
  }
}

// The load pattern P in λ's column.
void load_column(RbeLp& lp, LoadPattern pattern, int load_block, const BlockWeights& w, double unit) {
  if (pattern == LoadPattern::PointLoad) lp.add(6 * load_block + 2, lp.lam, -w.total / unit);  // downward, λ W
  if (pattern == LoadPattern::Horizontal)
    for (size_t i = 0; i < w.weight.size(); ++i) lp.add(6 * static_cast<int>(i) + 0, lp.lam, w.weight[i] / unit);
}

// Column bounds and objective: generators >= 0, no tension, 0 <= λ <= max (0 without a load); maximise λ.
void bounds_and_objective(RbeLp& lp, const std::vector<Interface>& ifs, LoadPattern pattern, double max_load_factor) {
  lp.clo.assign(lp.ncol, 0.0), lp.chi.assign(lp.ncol, COIN_DBL_MAX), lp.obj.assign(lp.ncol, 0.0);
  for (size_t I = 0; I < ifs.size(); ++I)
    for (size_t k = 0; k < ifs[I].polygon.size(); ++k) lp.chi[lp.tension(I, k)] = 0.0;  // no tension
  lp.chi[lp.lam] = pattern == LoadPattern::None ? 0.0 : max_load_factor;
  lp.obj[lp.lam] = -1.0;  // maximise λ
}

// Slack form for an assembly infeasible under self-weight: tension allowed, its sum minimised, λ = 0.
void tension_slack_objective(RbeLp& lp, const std::vector<Interface>& ifs) {
  std::fill(lp.obj.begin(), lp.obj.end(), 0.0);
  for (size_t I = 0; I < ifs.size(); ++I)
    for (size_t k = 0; k < ifs[I].polygon.size(); ++k) {
      const int c = lp.tension(I, k);
      lp.chi[c] = COIN_DBL_MAX;
      lp.obj[c] = 1.0;
    }
  lp.chi[lp.lam] = 0.0;
}

int solve_lp(const RbeLp& lp, ClpSimplex& model) {
  CoinPackedMatrix M(true, lp.ri.data(), lp.ci.data(), lp.val.data(), static_cast<CoinBigIndex>(lp.val.size()));
  M.setDimensions(lp.nrow, lp.ncol);
  model.setLogLevel(0);
  model.loadProblem(M, lp.clo.data(), lp.chi.data(), lp.obj.data(), lp.rlo.data(), lp.rhi.data());
  model.scaling(0);  // rows are already of order 1; CLP's scaling cost 1.3-1.8x here
  model.dual();  // (measured: primal, barrier, sprint, initialSolve, Dantzig pricing no faster)
  return model.status();
}

// Resultant, centre of pressure, hinge and sliding flags of interface I at the LP solution x.
InterfaceForce interface_force(const RbeLp& lp, size_t I, const Interface& f, const double* x, double unit, double friction) {
  const std::vector<Eigen::Vector3d> gen_dir = pyramid_generators(f, friction, lp.m);
  InterfaceForce F;
  double fsum = 0;
  Eigen::Vector3d cp = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < f.polygon.size(); ++k) {
    const int c0 = lp.column(I, k);
    Eigen::Vector3d fk = Eigen::Vector3d::Zero();
    for (int d = 0; d < lp.per; ++d) fk += x[c0 + d] * unit * gen_dir[d];
    F.resultant += fk;
    const double fn = fk.dot(f.normal);
    fsum += fn;
    cp += fn * f.polygon[k];
  }
  F.normal_N = fsum;
  F.centre_of_pressure = std::abs(fsum) > 0 ? Eigen::Vector3d(cp / fsum) : f.centroid;
  F.eccentricity = (F.centre_of_pressure - f.centroid).norm() / std::sqrt(f.area);
  // hinge: the centre of pressure sits on the interface boundary (the joint opens about it)
  double boundary = INFINITY;
  for (size_t k = 0; k < f.polygon.size(); ++k) {
    const Eigen::Vector3d p = f.polygon[k], q = f.polygon[(k + 1) % f.polygon.size()];
    const double t = std::clamp((F.centre_of_pressure - p).dot(q - p) / (q - p).squaredNorm(), 0.0, 1.0);
    boundary = std::min(boundary, (p + t * (q - p) - F.centre_of_pressure).norm());
  }
  F.hinge = fsum > 0 && boundary <= 1e-6 * std::sqrt(f.area);
  // sliding: the interface's resultant shear at the (inscribed) friction limit; per-vertex
  // limits are not a mechanism (a basic LP solution spreads shear arbitrarily)
  const double shear = (F.resultant - F.resultant.dot(f.normal) * f.normal).norm();
  F.sliding = fsum > 0 && shear >= friction * std::cos(M_PI / lp.m) * fsum * (1 - 1e-6);
  return F;
}

// The LP, then (self-weight infeasible) its tension-slack form: status, feasible, load factor,
// tension needed (Σ slack in force units `unit`, over the total weight W); `model` holds the
// solution used.
void solve(RbeLp& lp, const std::vector<Interface>& ifs, LoadPattern pattern, double max_load_factor, double unit,
           double W, ClpSimplex& model, RbeResult& res) {
  int status = 0;
  if (pattern != LoadPattern::None) {  // self-weight alone first: "feasible" is about λ = 0
    RbeLp self = lp;
    self.chi[self.lam] = 0.0;
    ClpSimplex check;
    if (solve_lp(self, check) == 1) status = 1;
  }
  if (status == 0) status = solve_lp(lp, model);
  if (status == 1) {  // infeasible under self-weight: minimal tension (slack form)
    res.feasible = false;
    res.status = "infeasible";
    tension_slack_objective(lp, ifs);
    ClpSimplex slack;
    const int slack_status = solve_lp(lp, slack);
    if (slack_status == 1) {  // normal pulls cannot hold it either: shear is missing (friction 0)
      res.tension_needed = std::numeric_limits<double>::infinity();
      res.note = "no equilibrium even with tension at the joints: the blocks need shear (friction too low)";
      res.forces_valid = false;
      return;
    }
    if (slack_status != 0) throw std::runtime_error("CLP: the tension-slack problem failed (status " + std::to_string(slack_status) + ")");
    res.tension_needed = slack.objectiveValue() * unit / W;
    model = slack;
  } else if (status == 0) {
    res.feasible = true;
    const double lamv = model.primalColumnSolution()[lp.lam];
    res.load_factor = pattern == LoadPattern::None ? 0.0 : lamv;
    res.status = pattern == LoadPattern::None ? "feasible"
                 : (lamv >= max_load_factor * (1 - 1e-9) ? "unbounded" : "collapse_load");
  } else {
    throw std::runtime_error("CLP returned status " + std::to_string(status));
  }
}

// The same LP in the interior-point method's structure (verify/rbe_ipm.h): one point per
// interface vertex with its m pyramid generators (and, with `tension`, the tension direction at
// cost 1: the slack form); λ an explicit column scaled to unit entries.
struct IpmProblem {
  ipm::StructuredLp lp;
  std::vector<int> layout;    // point column -> RbeLp column
  double lambda_scale = 0.0;  // λ = x[last] / lambda_scale (0: no λ column)
};

IpmProblem structured_lp(const RbeLp& L, const std::vector<Interface>& ifs, const BlockWeights& w, double friction,
                         double Lc, LoadPattern pattern, int load_block, double unit, double gravity_sign, bool tension) {
  IpmProblem P;
  ipm::StructuredLp& s = P.lp;
  const int nb = static_cast<int>(w.weight.size());
  s.rows = 6 * nb;
  s.b = Eigen::VectorXd::Zero(s.rows);
  for (int i = 0; i < nb; ++i) s.b[6 * i + 2] = gravity_sign * w.weight[size_t(i)] / unit;
  std::vector<double> cost;
  for (size_t I = 0; I < ifs.size(); ++I) {
    const Interface& f = ifs[I];
    const std::vector<Eigen::Vector3d> g = pyramid_generators(f, friction, L.m);
    for (size_t k = 0; k < f.polygon.size(); ++k) {
      ipm::StructuredLp::Point pt;
      pt.a = f.a, pt.b = f.b;
      pt.ra = (f.polygon[k] - w.centroid[size_t(f.a)]) / Lc;
      if (f.b >= 0) pt.rb = (f.polygon[k] - w.centroid[size_t(f.b)]) / Lc;
      pt.first = static_cast<int>(s.direction.size());
      pt.count = L.m + (tension ? 1 : 0);
      for (int d = 0; d < pt.count; ++d) {
        s.direction.push_back(g[size_t(d)]);
        P.layout.push_back(L.column(I, k) + d);
        cost.push_back(d == L.m ? 1.0 : 0.0);
      }
      s.points.push_back(pt);
    }
  }
  std::vector<std::pair<int, double>> load;
  if (pattern == LoadPattern::PointLoad) load.push_back({6 * load_block + 2, -w.total / unit});
  if (pattern == LoadPattern::Horizontal)
    for (int i = 0; i < nb; ++i) load.push_back({6 * i, w.weight[size_t(i)] / unit});
  if (!load.empty()) {
    double scale = 0;
    for (const auto& e : load) scale = std::max(scale, std::abs(e.second));
    for (auto& e : load) e.second /= scale;
    s.extra.push_back(load);
    cost.push_back(-1.0);  // maximise λ
    P.lambda_scale = scale;
  }
  s.c = Eigen::Map<const Eigen::VectorXd>(cost.data(), static_cast<Eigen::Index>(cost.size()));
  return P;
}

// The solution in RbeLp's column layout (for extract_forces).
std::vector<double> to_layout(const RbeLp& L, const IpmProblem& P, const Eigen::VectorXd& x, double lambda) {
  std::vector<double> X(size_t(L.ncol), 0.0);
  for (size_t j = 0; j < P.layout.size(); ++j) X[size_t(P.layout[j])] = x[static_cast<Eigen::Index>(j)];
  X[size_t(L.lam)] = lambda;
  return X;
}

// `solve` by the interior-point method: self-weight (a certificate when infeasible, then the
// slack form's minimal tension), then max λ with 0 ≤ λ ≤ max (at the cap: "unbounded", with the
// forces at λ = max, as the bounded simplex reports). False when a solve stalls (the caller runs CLP).
bool solve_ipm(const RbeLp& L, const std::vector<Interface>& ifs, const BlockWeights& w, double friction, double Lc,
               LoadPattern pattern, int load_block, double unit, const RbeOptions& o, RbeResult& res, std::vector<double>& X) {
  auto run = [&](const IpmProblem& P, const ipm::Options& io = {}) {
    ipm::Result r = ipm::solve(P.lp, io);
    res.iterations += r.iterations;
    return r;
  };
  // self-weight first (the self-dual embedding: an equilibrium, or a mechanism as certificate)
  const IpmProblem self = structured_lp(L, ifs, w, friction, Lc, LoadPattern::None, load_block, unit, o.gravity_sign, false);
  ipm::Result r;
  if (o.self_weight_feasible && pattern != LoadPattern::None)
    r.status = ipm::Status::Optimal;  // known: go straight to the load factor
  else
    r = run(self);
  if (r.status == ipm::Status::Stalled || r.status == ipm::Status::DualInfeasible) return false;
  if (r.status == ipm::Status::PrimalInfeasible) {  // infeasible under self-weight: minimal tension
    res.feasible = false;
    res.status = "infeasible";
    const IpmProblem slack = structured_lp(L, ifs, w, friction, Lc, LoadPattern::None, load_block, unit, o.gravity_sign, true);
    const ipm::Result rs = run(slack);
    if (rs.status == ipm::Status::Stalled || rs.status == ipm::Status::DualInfeasible) return false;
    if (rs.status == ipm::Status::PrimalInfeasible) {  // normal pulls cannot hold it either: shear is missing
      res.tension_needed = std::numeric_limits<double>::infinity();
      res.note = "no equilibrium even with tension at the joints: the blocks need shear (friction too low)";
      res.forces_valid = false;
      return true;
    }
    res.tension_needed = rs.objective * unit / w.total;
    X = to_layout(L, slack, rs.x, 0.0);
    return true;
  }
  res.feasible = true;
  if (pattern == LoadPattern::None) {
    res.status = "feasible";
    X = to_layout(L, self, r.x, 0.0);
    return true;
  }
  // max λ, 0 ≤ λ ≤ max: feasible (λ = 0 is) and bounded, so the primal-dual method with bounds
  IpmProblem main = structured_lp(L, ifs, w, friction, Lc, pattern, load_block, unit, o.gravity_sign, false);
  main.lp.upper = Eigen::VectorXd::Constant(main.lp.columns(), INFINITY);
  main.lp.upper[main.lp.columns() - 1] = o.max_load_factor * main.lambda_scale;
  ipm::Options fo;
  fo.known_feasible = true;
  const ipm::Result rl = run(main, fo);
  if (rl.status != ipm::Status::Optimal) return false;
  const double lam = std::min(rl.x[rl.x.size() - 1] / main.lambda_scale, o.max_load_factor);
  res.load_factor = lam;
  res.status = lam >= o.max_load_factor * (1 - 1e-7) ? "unbounded" : "collapse_load";
  if (res.status == "unbounded") res.load_factor = o.max_load_factor;
  X = to_layout(L, main, rl.x, res.load_factor);
  return true;
}

// Interface resultants at the solution x, with the hinge and sliding counts.
void extract_forces(const RbeLp& lp, const std::vector<Interface>& ifs, const double* x, double unit, double friction,
                    RbeResult& res) {
  for (size_t I = 0; I < ifs.size(); ++I) {
    res.forces.push_back(interface_force(lp, I, ifs[I], x, unit, friction));
    res.hinges += res.forces.back().hinge;
    res.sliding += res.forces.back().sliding;
  }
}

}  // namespace

RbeResult solve_rbe(const gen::BlockAssembly& as, const std::vector<Interface>& ifs, LoadPattern pattern, int load_block,
                    const RbeOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  RbeResult res;
  check_rbe_input(as, ifs, o);
  const int nb = static_cast<int>(as.blocks.size());
  const double L = as.characteristic_length_m;
  const BlockWeights w = block_weights(as);
  res.total_weight_N = w.total;
  if (pattern == LoadPattern::PointLoad) {
    if (load_block < 0) load_block = as.load_block >= 0 ? as.load_block : nb / 2;
    if (load_block >= nb) throw InvalidInput("load block out of range");
  }
  const double unit = w.total / nb;  // force unit: the mean block weight (rows of order 1)
  RbeLp lp = column_layout(ifs, o.pyramid_sides);
  equilibrium_rows(lp, w, unit, o.gravity_sign);
  friction_pyramid_columns(lp, ifs, w, as.friction, L);
  load_column(lp, pattern, load_block, w, unit);
  bounds_and_objective(lp, ifs, pattern, o.max_load_factor);
  res.variables = lp.ncol;
  res.constraints = lp.nrow;
  std::vector<double> x;
  bool done = false;
  if (o.solver == LpSolver::InteriorPoint) {
    done = solve_ipm(lp, ifs, w, as.friction, L, pattern, load_block, unit, o, res, x);
    res.solver = done ? "interior_point" : "simplex (interior point stalled)";
    if (!done) {  // start the result afresh for the simplex, keeping what describes the problem
      RbeResult fresh;
      fresh.variables = res.variables, fresh.constraints = res.constraints, fresh.total_weight_N = res.total_weight_N;
      fresh.solver = res.solver, fresh.iterations = res.iterations;
      res = fresh;
    }
  } else {
    res.solver = "simplex";
  }
  if (!done) {
    ClpSimplex model;
    solve(lp, ifs, pattern, o.max_load_factor, unit, w.total, model, res);
    if (res.forces_valid) x.assign(model.primalColumnSolution(), model.primalColumnSolution() + lp.ncol);
  }
  if (res.forces_valid)
    extract_forces(lp, ifs, x.data(), unit, as.friction, res);
  else
    res.forces.assign(ifs.size(), InterfaceForce{});  // no solution: zero forces, one per interface
  res.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace masonry::verify
