#include "sim/protocols.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <vector>
#include "generator/core/errors.h"

namespace masonry::sim {
namespace {

using Clock = std::chrono::steady_clock;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// A convex block's face planes (unit outward normal n, offset d: inside where n·x < d) and its
// bounding box.
struct Solid {
  const gen::Block* block = nullptr;
  std::vector<std::pair<Eigen::Vector3d, double>> planes;
  Eigen::Vector3d lo, hi;
};

Solid solid(const gen::Block& b) {
  Solid s;
  s.block = &b;
  for (const auto& f : b.faces) {
    Eigen::Vector3d n = gen::newell_normal(b.vertices, f);
    n.normalize();
    s.planes.emplace_back(n, n.dot(b.vertices.row(f[0]).transpose()));
  }
  s.lo = b.vertices.colwise().minCoeff().transpose();
  s.hi = b.vertices.colwise().maxCoeff().transpose();
  return s;
}

// Support k as the model names it: a fixed springer is a model block fixed in place.
std::string support_name(const Assembly& a, size_t k) {
  const int id = a.support_id(k);
  return "support " + std::to_string(k) + (id >= 0 ? " (fixed block " + std::to_string(id) + ")" : "");
}

// Depth by which convex block `a` has a vertex inside convex block `b` (max over vertices of
// the min distance to b's face planes; <= 0 when no vertex of a is inside b).
double vertex_penetration(const gen::Block& a, const Solid& b) {
  // a's vertices pulled 5 % toward its vertex mean: neighbours that share faces, edges or caps
  // exactly stay outside, real overlaps come inside
  const Eigen::RowVector3d c = a.vertices.colwise().mean();
  double worst = -INFINITY;
  for (Eigen::Index v = 0; v < a.vertices.rows(); ++v) {
    const Eigen::Vector3d x = (c + 0.95 * (a.vertices.row(v) - c)).transpose();
    double inside = INFINITY;
    for (const auto& [n, d] : b.planes) inside = std::min(inside, d - n.dot(x));
    worst = std::max(worst, inside);
  }
  return worst;
}

// Every pair of a block and another block or support tested for a start overlap deeper than
// 1e-3 L. A vertex inside b by more than that lies in both bounding boxes, so pairs whose boxes
// are apart (sweep along x) cannot fail and are skipped: the same verdict as all n² pairs
// (which took 3 s of a 2,050-block barrel's 47 s).
void check_overlaps(const Assembly& a) {
  const double tol = 1e-3 * a.characteristic_length_m;
  std::vector<Solid> all;
  for (const auto& b : a.blocks) all.push_back(solid(b));
  for (const auto& b : a.supports) all.push_back(solid(b));
  std::vector<size_t> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return all[i].lo.x() < all[j].lo.x(); });
  const size_t nb = a.blocks.size();
  for (size_t p = 0; p < order.size(); ++p)
    for (size_t q = p + 1; q < order.size() && all[order[q]].lo.x() <= all[order[p]].hi.x() + tol; ++q) {
      // i < j: i is a block (supports come after the blocks), reported first as before
      const size_t i = std::min(order[p], order[q]), j = std::max(order[p], order[q]);
      if (i >= nb) continue;  // two supports
      if (((all[i].lo - all[j].hi).array() > tol).any() || ((all[j].lo - all[i].hi).array() > tol).any()) continue;
      const double d = std::max(vertex_penetration(*all[i].block, all[j]), vertex_penetration(*all[j].block, all[i]));
      if (d > tol) {
        // named as the model names them (block ids of parts.json and blocks.glb; a support is an
        // abutment or a fixed springer, i.e. a model block fixed in place)
        auto block = [&](size_t b) { return "block " + std::to_string(a.block_id(b)); };
        throw InvalidInput(block(i) + " overlaps " + (j < nb ? block(j) : support_name(a, j - nb)) + " by " +
                           std::to_string(d) + " m at the start");
      }
    }
}

// A scaled copy of the assembly in a world, with bookkeeping for the verdicts.
struct Scene {
  World world;
  std::vector<BodyId> blocks, formwork, supports;
  std::vector<Eigen::Vector3d> formwork_dir;
  std::vector<Eigen::Vector3d> x0;   // initial centroids (scaled)
  double L = 1.0;                    // characteristic length (scaled)
  double span = 1.0;                 // span (scaled)
  double scale = 1.0;
  double time_unit = 1.0;            // model seconds per simulated second
  double weight = 0.0;               // [N], scaled model
  double g = 9.81;
  double load_factor = 0.0;          // point load / weight applied now (recorded per frame)
  double tilt_factor = 0.0;          // tilt λ = a/g applied now
  const char* stage = "gravity ramp";  // for the progress lines
  double lowest_support = 0.0;       // lowest z of the supports (scaled): the floor of the aftermath
  double friction = 0.8;

  Scene(const Assembly& a, const SimSettings& s) : world(make_def(a, s)) {
    if (a.blocks.empty()) throw InvalidInput("assembly has no blocks");
    check_overlaps(a);
    if (a.supports.empty()) throw InvalidInput("assembly has no support: nothing can stand");
    if (a.friction < 0) throw InvalidInput("friction must be >= 0");
    scale = 1.0 / a.characteristic_length_m;
    time_unit = 1.0 / std::sqrt(scale);  // t_model = t_sim / sqrt(s)
    L = 1.0;
    span = a.span_m * scale;
    g = -s.world.gravity.z();
    friction = a.friction;
    lowest_support = INFINITY;
    // a static or kinematic body that Bullet cannot take is named as the model names it
    auto add = [&](const gen::Block& b, BodyKind kind, const std::string& what) {
      try {
        return world.add_block(scaled(b), kind, a.density_kg_m3, a.friction);
      } catch (const InvalidInput& e) {
        throw InvalidInput(what + ": " + e.what() + " (" + std::to_string(gen::mass_properties(b).volume) + " m^3)");
      }
    };
    for (size_t k = 0; k < a.supports.size(); ++k) {
      supports.push_back(add(a.supports[k], BodyKind::Static, support_name(a, k)));
      lowest_support = std::min(lowest_support, scale * a.supports[k].vertices.col(2).minCoeff());
    }
    for (size_t f = 0; f < a.formwork.size(); ++f) {
      formwork.push_back(add(a.formwork[f], BodyKind::Kinematic, "the formwork under block " + std::to_string(a.block_id(f))));
      formwork_dir.push_back(f < a.formwork_directions.size() ? a.formwork_directions[f] : Eigen::Vector3d(0, 0, -1));
    }
    for (size_t b = 0; b < a.blocks.size(); ++b) {
      const gen::MassProperties mp = gen::mass_properties(a.blocks[b]);
      if (!(mp.volume > 0))
        throw InvalidInput("block " + std::to_string(b) + " has zero or negative volume (" +
                                    std::to_string(mp.volume) + " m^3)");
      const bool has_pieces = b < a.block_pieces.size() && !a.block_pieces[b].empty();
      if (const double c = gen::concavity(a.blocks[b]); !has_pieces && !(c <= s.convex_tolerance))
        throw InvalidInput("block " + std::to_string(b) + " is not convex: concavity " + std::to_string(c) +
                                    " of its size, above simulation.convex_tolerance = " + std::to_string(s.convex_tolerance) +
                                    " and no convex pieces stand in for it");
      std::vector<gen::Block> pieces;
      if (has_pieces)
        for (const auto& piece : a.block_pieces[b]) pieces.push_back(scaled(piece));
      blocks.push_back(world.add_block(scaled(a.blocks[b]), pieces, BodyKind::Dynamic, a.density_kg_m3, a.friction));
      x0.push_back(world.state(blocks.back()).position);
      weight += world.mass(blocks.back()) * g;
    }
    if (!s.line_contacts)
      for (const auto& [i, j] : line_contact_pairs(a))
        world.ignore_contacts_until_moved(blocks[size_t(i)], blocks[size_t(j)], s.collapse_displacement * L);
  }
  static WorldDef make_def(const Assembly& a, const SimSettings& s) {
    WorldDef d = s.world;
    d.gravity = Eigen::Vector3d::Zero();  // ramped by the protocol
    // the normalised world has L = 1 m: k = k̂ ρ g L² with L = 1
    d.contact_stiffness = s.contact_stiffness * a.density_kg_m3 * -s.world.gravity.z();
    d.contact_damping_ratio = s.contact_damping_ratio;
    return d;
  }
  gen::Block scaled(gen::Block b) const {
    b.vertices *= scale;
    return b;
  }
  double max_disp() const {
    double m = 0;
    for (size_t b = 0; b < blocks.size(); ++b) m = std::max(m, (world.state(blocks[b]).position - x0[b]).norm());
    return m;
  }
  void record(Recording* rec) const {
    if (!rec) return;
    Frame f;
    f.time_s = world.time_s() * time_unit;
    for (size_t b = 0; b < blocks.size(); ++b) {
      const RigidState st = world.state(blocks[b]);
      f.position.push_back(st.position / scale);
      f.rotation.push_back(st.orientation * initial_rotation[b].conjugate());
    }
    f.load_N = load_factor * weight / (scale * scale * scale);
    rec->frames.push_back(std::move(f));
  }
  std::vector<Eigen::Quaterniond> initial_rotation;
  void start_recording(Recording* rec) {
    initial_rotation.clear();
    for (auto id : blocks) initial_rotation.push_back(world.state(id).orientation);
    if (!rec) return;
    rec->initial_centroid.clear();
    for (const auto& x : x0) rec->initial_centroid.push_back(x / scale);
    rec->weight_N = weight / (scale * scale * scale);
  }
};

// Steps for `seconds` of simulated time, calling `each` before every step; records at the
// sample rate; stops early when `stop()` returns true. Returns the simulated time used.
template <class Each, class Stop>
double run_for(Scene& sc, const SimSettings& s, double seconds, Recording* rec, Each each, Stop stop) {
  const double dt = s.world.time_step_s;
  const int steps = static_cast<int>(std::ceil(seconds / dt));
  const int every = std::max(1, static_cast<int>(std::round(1.0 / (s.sample_rate_hz * dt))));
  const int per_second = std::max(1, static_cast<int>(std::round(1.0 / dt)));
  for (int i = 0; i < steps; ++i) {
    each(i * dt);
    sc.world.step();
    if (rec && (i % every == 0)) sc.record(rec);
    if (s.observer && (i % every == 0))
      s.observer({sc.world, sc.blocks, sc.supports, sc.scale, sc.stage, sc.world.time_s() * sc.time_unit});
    if (s.progress && (i + 1) % per_second == 0) s.progress(sc.stage, sc.world.time_s(), std::max(sc.load_factor, sc.tilt_factor), sc.max_disp() / sc.L);
    if (stop()) return (i + 1) * dt;
  }
  return steps * dt;
}

// Recorded runs only, after a collapse was decided: the sequence goes on with `each` until every
// block rests or has left the scene (3 L from its start; it falls on), or aftermath_s is up, on
// a floor at the lowest support (a collapse ends on the ground). Rest: after 0.25 s, every block
// still in the scene slower than 1e-3 L per second (a creeping collapse is not rest). Nothing of
// a verdict is measured here.
template <class Each>
void aftermath(Scene& sc, const SimSettings& s, Recording* rec, Each each) {
  if (!rec || !(s.aftermath_s > 0)) return;
  rec->collapse_frame = static_cast<int>(rec->frames.size());
  sc.stage = "aftermath";
  if (std::isfinite(sc.lowest_support)) sc.world.add_ground(sc.lowest_support, sc.friction);
  const double t0 = sc.world.time_s();
  auto settled = [&] {
    const bool early = sc.world.time_s() - t0 <= 0.25;
    bool all_gone = true;
    for (size_t b = 0; b < sc.blocks.size(); ++b) {
      const RigidState st = sc.world.state(sc.blocks[b]);
      if ((st.position - sc.x0[b]).norm() > 3 * sc.L) continue;  // left the scene
      all_gone = false;
      if (early || st.linear_velocity.norm() > 1e-3 * sc.L) return false;
    }
    return all_gone || !early;
  };
  run_for(sc, s, s.aftermath_s, rec, each, settled);
  sc.record(rec);
}

StabilityReport release(Scene& sc, const SimSettings& s, Recording* rec) {
  StabilityReport r;
  const auto t0 = Clock::now();
  r.blocks = static_cast<int>(sc.blocks.size());
  r.scale = sc.scale;
  r.total_weight_N = sc.weight / (sc.scale * sc.scale * sc.scale);
  sc.start_recording(rec);
  const Eigen::Vector3d g(0, 0, -sc.g);
  const double threshold = s.collapse_displacement * sc.L;
  // 1. gravity ramp on the formwork (or, quasi-static release, without it), damped
  if (s.quasi_static_release) {
    for (auto id : sc.formwork) sc.world.remove(id);
    sc.formwork.clear();
  }
  sc.world.set_damping(s.ramp_damping, s.ramp_damping);
  double t = run_for(sc, s, s.gravity_ramp_s, rec, [&](double tt) { sc.world.set_gravity(g * smoothstep(tt / s.gravity_ramp_s)); },
                     [] { return false; });
  sc.world.set_gravity(g);
  sc.world.set_damping(0.0, 0.0);
  bool failed = false;
  r.ramp_settlement = sc.max_disp() / sc.span;
  if (s.verdict_after_ramp) {
    if (sc.max_disp() > s.max_ramp_settlement * sc.L) failed = true, r.time_to_failure_s = 0.0;
    for (size_t b = 0; b < sc.blocks.size(); ++b) sc.x0[b] = sc.world.state(sc.blocks[b]).position;
  }
  // 2. strike the formwork
  double t_release = t;
  auto collapsed = [&] {
    if (!failed && sc.max_disp() > threshold) {
      failed = true;
      r.time_to_failure_s = (sc.world.time_s() - t_release) * sc.time_unit;
    }
    return sc.max_disp() > 0.5 * sc.L;  // clearly gone: stop early
  };
  if (!sc.formwork.empty()) {
    if (s.formwork_lower_s > 0) {
      sc.stage = "formwork strike";
      t += run_for(sc, s, s.formwork_lower_s, rec,
                   [&](double tt) {
                     const double d = s.formwork_strike * sc.L * smoothstep(tt / s.formwork_lower_s);
                     for (size_t f = 0; f < sc.formwork.size(); ++f) sc.world.set_kinematic_offset(sc.formwork[f], d * sc.formwork_dir[f]);
                   },
                   collapsed);
    }
    for (auto id : sc.formwork) sc.world.remove(id);
  }
  // 3. settle, to settle_s or until the displacement envelope stops growing
  const double window = s.settle_rest_window_s, dt = s.world.time_step_s;
  double in_window = 0.0, envelope = 0.0, previous = -1.0;
  auto settled = [&] {
    if (!(window > 0)) return false;
    envelope = std::max(envelope, sc.max_disp());
    if ((in_window += dt) < window - 0.5 * dt) return false;
    const bool rest = previous >= 0 && envelope <= previous + 0.02 * threshold;
    previous = envelope, envelope = 0.0, in_window = 0.0;
    return rest;
  };
  sc.stage = "settle";
  if (sc.max_disp() <= 0.5 * sc.L)
    t += run_for(sc, s, s.settle_s, rec, [](double) {}, [&] { return collapsed() || (!failed && settled()); });
  collapsed();
  // verdict
  double sum = 0;
  for (size_t b = 0; b < sc.blocks.size(); ++b) {
    const RigidState st = sc.world.state(sc.blocks[b]);
    const double d = (st.position - sc.x0[b]).norm();
    sum += d;
    r.max_displacement = std::max(r.max_displacement, d);
    if (d > sc.L) ++r.blocks_fallen;
    const double ang = 2 * std::acos(std::min(1.0, std::abs((st.orientation * sc.initial_rotation[b].conjugate()).w())));
    r.max_rotation_deg = std::max(r.max_rotation_deg, ang * 180 / M_PI);
  }
  r.stable = !failed && r.max_displacement <= threshold;
  r.mean_displacement = sum / sc.blocks.size() / sc.span;
  r.max_displacement /= sc.span;
  r.residual_kinetic_energy_J = sc.world.kinetic_energy() / std::pow(sc.scale, 4);  // m ~ s^3, v^2 ~ s
  r.simulated_s = t * sc.time_unit;
  r.state_hash = sc.world.state_hash();
  r.sat_tests = sc.world.sat_cache_stats();
  if (!r.stable) aftermath(sc, s, rec, [](double) {});
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace

SimSettings preset(const std::string& name) {
  SimSettings s;
  s.preset = name;
  if (name == "screening") {
    s.world.time_step_s = 1.0 / 480.0;
    s.world.solver_iterations = 30;
    s.gravity_ramp_s = 2.0;
    s.formwork_lower_s = 0.0;
    s.settle_s = 6.0;
  } else if (name == "reference") {
    s.world.time_step_s = 1.0 / 1000.0;
    s.world.solver_iterations = 20;
    s.gravity_ramp_s = 6.0;
    s.formwork_lower_s = 0.0;
    s.settle_s = 10.0;
  } else {
    throw InvalidInput("unknown preset '" + name + "' (screening, reference)");
  }
  return s;
}

void validate(const SimSettings& s) {
  if (!(s.world.time_step_s > 0) || s.world.time_step_s > 0.1) throw InvalidInput("time step must be in (0, 0.1] s");
  if (s.world.solver_iterations < 1) throw InvalidInput("solver iterations must be >= 1");
  if (!(s.world.margin_m >= 0)) throw InvalidInput("margin must be >= 0");
  if (!(s.gravity_ramp_s > 0)) throw InvalidInput("gravity ramp must be > 0 s");
  if (s.formwork_lower_s < 0 || s.settle_s < 0) throw InvalidInput("durations must be >= 0");
  if (!(s.collapse_displacement > 0)) throw InvalidInput("collapse displacement must be > 0");
  if (!(s.load_rate > 0) || !(s.tilt_rate > 0)) throw InvalidInput("load and tilt rates must be > 0");
  if (!(s.sample_rate_hz > 0)) throw InvalidInput("sample rate must be > 0");
}

double startup_push(const Assembly& a, const SimSettings& s, int steps) {
  validate(s);
  Scene sc(a, s);  // gravity is zero until a protocol ramps it
  if (s.quasi_static_release) {  // as release() starts: the formwork goes before the first step
    for (auto id : sc.formwork) sc.world.remove(id);
    sc.formwork.clear();
  }
  sc.world.step(std::max(1, steps));
  return sc.max_disp() / sc.scale;
}

StabilityReport run_formwork_removal(const Assembly& a, const SimSettings& s, Recording* rec) {
  validate(s);
  Scene sc(a, s);
  return release(sc, s, rec);
}

namespace {

// After a standing release: displacements re-measured from the settled state, λ ramped at
// `rate` up to `cap` with `apply(λ)` before each step, until a block moves by the collapse
// displacement. Then, recording, the aftermath with the load `hold(λ)` (called once) returns
// per step. Returns {collapsed, λ at collapse (or cap)}.
template <class Apply, class Hold>
std::pair<bool, double> ramp_until_collapse(Scene& sc, const SimSettings& s, const char* stage, double rate, double cap,
                                            Recording* rec, Apply apply, Hold hold) {
  for (size_t b = 0; b < sc.blocks.size(); ++b) sc.x0[b] = sc.world.state(sc.blocks[b]).position;
  const double threshold = s.collapse_displacement * sc.L;
  double lambda = 0.0;
  sc.stage = stage;
  run_for(sc, s, cap / rate, rec,
          [&](double tt) {
            lambda = rate * tt;
            apply(lambda);
          },
          [&] { return sc.max_disp() > threshold; });
  const bool collapsed = sc.max_disp() > threshold;
  if (collapsed && rec) aftermath(sc, s, rec, hold(lambda));
  return {collapsed, collapsed ? lambda : cap};
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

LoadReport run_point_load(const Assembly& a, const SimSettings& s, int block, Recording* rec) {
  validate(s);
  const auto t0 = Clock::now();
  Scene sc(a, s);
  LoadReport r;
  r.block = block >= 0 ? block : (a.load_block >= 0 ? a.load_block : static_cast<int>(a.blocks.size()) / 2);
  if (r.block >= static_cast<int>(a.blocks.size())) throw InvalidInput("load block out of range");
  if (rec) rec->load_block = r.block;
  r.release = release(sc, s, rec);
  if (!r.release.stable) {
    r.collapsed = true;
  } else {
    std::tie(r.collapsed, r.collapse_load_factor) =
        ramp_until_collapse(
            sc, s, "point load", s.load_rate, s.max_load_factor, rec,
            [&](double lambda) {
              sc.load_factor = lambda;
              sc.world.apply_force(sc.blocks[r.block], Eigen::Vector3d(0, 0, -lambda * sc.weight));
            },
            [&](double lambda) {
              // after the collapse the load is a dead weight on its block (a sandbag, not a force
              // that would fling a block loose at λ W / m): its mass, falling with it at most at g
              const BodyId id = sc.blocks[size_t(r.block)];
              sc.world.set_mass(id, sc.world.mass(id) + lambda * sc.weight / sc.g);
              return [](double) {};
            });
    r.collapse_load_N = r.collapse_load_factor * r.release.total_weight_N;
  }
  r.wall_s = seconds_since(t0);
  return r;
}

TiltReport run_tilt(const Assembly& a, const SimSettings& s, Recording* rec) {
  validate(s);
  const auto t0 = Clock::now();
  Scene sc(a, s);
  TiltReport r;
  r.release = release(sc, s, rec);
  if (!r.release.stable) {
    r.collapsed = true;
  } else {
    std::tie(r.collapsed, r.critical_tilt_factor) = ramp_until_collapse(
        sc, s, "tilt", s.tilt_rate, s.max_tilt, rec,
        [&](double lambda) {
          sc.tilt_factor = lambda;
          sc.world.set_gravity(Eigen::Vector3d(lambda * sc.g, 0, -sc.g));
        },
        [](double) { return [](double) {}; });  // the tilt stays as it was (gravity is a setting)
  }
  r.wall_s = seconds_since(t0);
  return r;
}

std::vector<std::pair<int, int>> line_contact_pairs(const gen::BlockAssembly& a, double tolerance) {
  const double tol = tolerance * a.characteristic_length_m;
  const size_t n = a.blocks.size();
  std::vector<Eigen::AlignedBox3d> box(n);
  for (size_t b = 0; b < n; ++b) {
    for (Eigen::Index k = 0; k < a.blocks[b].vertices.rows(); ++k) box[b].extend(a.blocks[b].vertices.row(k).transpose());
    box[b].min().array() -= tol, box[b].max().array() += tol;
  }
  std::vector<std::pair<int, int>> out;
  std::vector<Eigen::Vector3d> shared;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (!box[i].intersects(box[j])) continue;
      const Eigen::MatrixX3d &P = a.blocks[i].vertices, &Q = a.blocks[j].vertices;
      shared.clear();
      for (Eigen::Index p = 0; p < P.rows(); ++p)
        for (Eigen::Index q = 0; q < Q.rows(); ++q)
          if ((P.row(p) - Q.row(q)).norm() <= tol) {
            shared.push_back(P.row(p).transpose());
            break;
          }
      if (shared.empty()) continue;
      // a face: three shared vertices off one line
      bool face = false;
      for (size_t k = 1; k < shared.size() && !face; ++k) {
        const Eigen::Vector3d u = shared[k] - shared[0];
        if (u.norm() <= tol) continue;
        for (size_t m = k + 1; m < shared.size() && !face; ++m) face = u.cross(shared[m] - shared[0]).norm() > tol * u.norm();
      }
      if (!face) out.emplace_back(int(i), int(j));
    }
  return out;
}

}  // namespace masonry::sim
