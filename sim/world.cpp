#include "sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <vector>
#include "generator/core/errors.h"
#include "sim/sat_cache.h"

namespace masonry::sim {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Bullet's dispatcher with pairs of bodies kept apart: `skip(i, j)` (user indices) says whether a
// pair is to be left out of the narrow phase this step (World::ignore_contacts_until_moved).
class FilteredDispatcher : public btCollisionDispatcher {
 public:
  using btCollisionDispatcher::btCollisionDispatcher;
  std::function<bool(int, int)> skip;
  bool needsCollision(const btCollisionObject* a, const btCollisionObject* b) override {
    if (skip && skip(a->getUserIndex(), b->getUserIndex())) return false;
    return btCollisionDispatcher::needsCollision(a, b);
  }
};

// Bullet's sequential-impulse solver with one change when `disk` is set: a contact's two
// friction rows are solved as Bullet solves them (each clamped to ±μ λ_n, a square), and then,
// when the pair (λ1, λ2) lies outside the disk of radius μ λ_n, both are scaled back onto it
// (the difference applied as impulses along each row, through Bullet's own row solver with both
// limits at the target). So a contact carries at most μ λ_n in every direction, as Coulomb's
// cone and the static verdicts' pyramid; the square's corners carried √2 μ λ_n
// (notes/bullet-module.md, "Isotropic friction"). Everything else is Bullet's own
// solveSingleIteration (the non-interleaved order, no randomisation: the modes World uses);
// other solver modes fall back to it unchanged.
class DiskFrictionSolver : public btSequentialImpulseConstraintSolver {
 public:
  bool disk = false;

 protected:
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int numBodies, btPersistentManifold** manifoldPtr,
                                int numManifolds, btTypedConstraint** constraints, int numConstraints,
                                const btContactSolverInfo& info, btIDebugDraw* debugDrawer) override {
    const int mode = info.m_solverMode;
    if (!disk || !(mode & SOLVER_USE_2_FRICTION_DIRECTIONS) || (mode & SOLVER_INTERLEAVE_CONTACT_AND_FRICTION_CONSTRAINTS) ||
        (mode & SOLVER_RANDMIZE_ORDER))
      return btSequentialImpulseConstraintSolver::solveSingleIteration(iteration, bodies, numBodies, manifoldPtr, numManifolds,
                                                                       constraints, numConstraints, info, debugDrawer);
    btScalar residual2 = 0;
    auto row = [&](const btSolverConstraint& c, bool lower_limit_only) {
      btSolverBody& a = m_tmpSolverBodyPool[c.m_solverBodyIdA];
      btSolverBody& b = m_tmpSolverBodyPool[c.m_solverBodyIdB];
      const btScalar r = lower_limit_only ? resolveSingleConstraintRowLowerLimit(a, b, c) : resolveSingleConstraintRowGeneric(a, b, c);
      residual2 = btMax(residual2, r * r);
    };
    for (int j = 0; j < m_tmpSolverNonContactConstraintPool.size(); ++j) {
      const btSolverConstraint& c = m_tmpSolverNonContactConstraintPool[m_orderNonContactConstraintPool[j]];
      if (iteration < c.m_overrideNumSolverIterations) row(c, false);
    }
    if (iteration >= info.m_numIterations) return residual2;
    for (int j = 0; j < numConstraints; ++j)
      if (constraints[j]->isEnabled()) {
        btSolverBody& a = m_tmpSolverBodyPool[getOrInitSolverBody(constraints[j]->getRigidBodyA(), info.m_timeStep)];
        btSolverBody& b = m_tmpSolverBodyPool[getOrInitSolverBody(constraints[j]->getRigidBodyB(), info.m_timeStep)];
        constraints[j]->solveConstraintObsolete(a, b, info.m_timeStep);
      }
    for (int j = 0; j < m_tmpSolverContactConstraintPool.size(); ++j) row(m_tmpSolverContactConstraintPool[m_orderTmpConstraintPool[j]], true);
    const int nf = m_tmpSolverContactFrictionConstraintPool.size();
    for (int j = 0; j < nf; ++j) {
      btSolverConstraint& f1 = m_tmpSolverContactFrictionConstraintPool[m_orderFrictionConstraintPool[j]];
      const btScalar normal = m_tmpSolverContactConstraintPool[f1.m_frictionIndex].m_appliedImpulse;
      btSolverConstraint* f2 = nullptr;  // the contact's second row: the next one, same contact
      if (j + 1 < nf) {
        btSolverConstraint& next = m_tmpSolverContactFrictionConstraintPool[m_orderFrictionConstraintPool[j + 1]];
        if (next.m_frictionIndex == f1.m_frictionIndex) f2 = &next;
      }
      if (normal > 0) {
        const btScalar radius = f1.m_friction * normal;
        f1.m_lowerLimit = -radius, f1.m_upperLimit = radius;
        row(f1, false);
        if (f2) {
          f2->m_lowerLimit = -radius, f2->m_upperLimit = radius;
          row(*f2, false);
          const btScalar l1 = f1.m_appliedImpulse, l2 = f2->m_appliedImpulse;
          const btScalar len2 = l1 * l1 + l2 * l2;
          if (len2 > radius * radius) {
            const btScalar k = radius / btSqrt(len2);
            f1.m_lowerLimit = f1.m_upperLimit = l1 * k;
            f2->m_lowerLimit = f2->m_upperLimit = l2 * k;
            const btScalar r2 = residual2;  // the corrections are not residuals of the sweep
            row(f1, false);
            row(*f2, false);
            residual2 = r2;
          }
        }
      }
      if (f2) ++j;
    }
    for (int j = 0; j < m_tmpSolverContactRollingFrictionConstraintPool.size(); ++j) {
      btSolverConstraint& c = m_tmpSolverContactRollingFrictionConstraintPool[j];
      const btScalar normal = m_tmpSolverContactConstraintPool[c.m_frictionIndex].m_appliedImpulse;
      if (normal > 0) {
        const btScalar m = btMin(c.m_friction * normal, c.m_friction);
        c.m_lowerLimit = -m, c.m_upperLimit = m;
        row(c, false);
      }
    }
    return residual2;
  }
};

}  // namespace

struct World::Impl {
  WorldDef def;
  btDefaultCollisionConfiguration config;
  CachedSatCreateFunc cached_sat;  // outlives the dispatcher's algorithms
  FilteredDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  DiskFrictionSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  struct Body {
    std::vector<std::unique_ptr<btCollisionShape>> children;  // of a compound shape
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btDefaultMotionState> motion;
    std::unique_ptr<btRigidBody> body;
    BodyKind kind = BodyKind::Dynamic;
    btTransform initial;
    bool in_world = true;
  };
  std::vector<Body> bodies;
  std::vector<std::unique_ptr<btCollisionShape>> extra_shapes;
  std::vector<std::unique_ptr<btRigidBody>> extra_bodies;
  double time = 0.0;
  // pairs (lower user index << 32 | higher) kept apart while both bodies are within the distance
  // [m] of their initial poses
  std::unordered_map<std::uint64_t, double> kept_apart;
  static std::uint64_t pair_key(int i, int j) {
    return (std::uint64_t(std::uint32_t(std::min(i, j))) << 32) | std::uint32_t(std::max(i, j));
  }
  // how far any point of body i has moved from its initial pose: translation + rotation × radius
  double moved(int i) const {
    const Body& b = bodies[size_t(i)];
    const btTransform& t = b.body->getCenterOfMassTransform();
    btVector3 c;
    btScalar r;
    b.body->getCollisionShape()->getBoundingSphere(c, r);
    const btQuaternion dq = t.getRotation() * b.initial.getRotation().inverse();
    return (t.getOrigin() - b.initial.getOrigin()).length() + std::abs(dq.getAngleShortestPath()) * (r + c.length());
  }
  bool skip(int i, int j) {
    if (kept_apart.empty() || i < 0 || j < 0) return false;
    const auto it = kept_apart.find(pair_key(i, j));
    if (it == kept_apart.end()) return false;
    if (moved(i) <= it->second && moved(j) <= it->second) return true;
    kept_apart.erase(it);  // from now on the pair collides
    return false;
  }
  ~Impl() {
    for (auto& b : bodies)
      if (b.in_world) world.removeRigidBody(b.body.get());
    for (auto& b : extra_bodies) world.removeRigidBody(b.get());
  }
  BodyId push(Body&& b) {
    b.body->setUserIndex(static_cast<int>(bodies.size()));  // World::contacts names bodies by it
    world.addRigidBody(b.body.get());
    bodies.push_back(std::move(b));
    return BodyId{static_cast<std::uint32_t>(bodies.size() - 1)};
  }
  Body& at(BodyId id) {
    if (id.index >= bodies.size()) throw std::out_of_range("unknown body");
    return bodies[id.index];
  }
};

World::World(const WorldDef& def) : impl_(std::make_unique<Impl>()) {
  if (!(def.time_step_s > 0)) throw InvalidInput("time step must be > 0");
  if (def.solver_iterations < 1) throw InvalidInput("solver iterations must be >= 1");
  if (!(def.contact_stiffness >= 0)) throw InvalidInput("contact stiffness must be >= 0");
  if (!(def.contact_damping_ratio >= 0)) throw InvalidInput("contact damping ratio must be >= 0");
  impl_->def = def;
  impl_->dispatcher.skip = [impl = impl_.get()](int i, int j) { return impl->skip(i, j); };
  auto& w = impl_->world;
  w.setGravity(bt(def.gravity));
  auto& si = w.getSolverInfo();
  si.m_numIterations = def.solver_iterations;
  si.m_splitImpulse = true;
  si.m_splitImpulsePenetrationThreshold = def.split_impulse_threshold_m;
  si.m_erp2 = def.erp2;
  si.m_warmstartingFactor = def.warmstarting;
  si.m_leastSquaresResidualThreshold = def.residual_threshold;
  si.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_SIMD;
  if (def.two_friction_directions)
    si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION;
  impl_->solver.disk = def.disk_friction;
  w.getDispatchInfo().m_enableSatConvex = true;
  if (def.sat_cache_tolerance > 0) {
    impl_->cached_sat.tolerance_m = def.sat_cache_tolerance;
    impl_->cached_sat.bound_apart = def.sat_bound_apart;
    register_cached_sat(impl_->dispatcher, impl_->cached_sat,
                        impl_->config.getCollisionAlgorithmCreateFunc(CONVEX_HULL_SHAPE_PROXYTYPE, CONVEX_HULL_SHAPE_PROXYTYPE));
  }
  w.getDispatchInfo().m_deterministicOverlappingPairs = true;
}

World::~World() = default;

BodyId World::add_block(const gen::Block& block, BodyKind kind, double density, double friction) {
  return add_block(block, {}, kind, density, friction);
}

BodyId World::add_block(const gen::Block& block, const std::vector<gen::Block>& pieces, BodyKind kind, double density,
                        double friction) {
  const gen::MassProperties mp = gen::mass_properties(block);
  if (!(mp.volume > 0)) throw InvalidInput("block has zero or negative volume");
  if (friction < 0) throw InvalidInput("friction must be >= 0");
  // principal frame: R columns are the principal axes (right-handed)
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(mp.inertia);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  auto make_hull = [&](const gen::Block& g) {
    auto hull = std::make_unique<btConvexHullShape>();
    for (Eigen::Index v = 0; v < g.vertices.rows(); ++v) {
      const Eigen::Vector3d local = R.transpose() * (g.vertices.row(v).transpose() - mp.centroid);
      hull->addPoint(bt(local), false);
    }
    hull->recalcLocalAabb();
    hull->setMargin(impl_->def.margin_m);
    hull->initializePolyhedralFeatures();
    return hull;
  };
  Impl::Body b;
  if (pieces.size() <= 1) {
    b.shape = make_hull(pieces.empty() ? block : pieces[0]);
  } else {
    auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(pieces.size()));
    btTransform id;
    id.setIdentity();
    for (const auto& piece : pieces) {
      b.children.push_back(make_hull(piece));
      compound->addChildShape(id, b.children.back().get());
    }
    compound->setMargin(impl_->def.margin_m);
    b.shape = std::move(compound);
  }
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(bt(mp.centroid));
  const Eigen::Quaterniond q(R);
  tr.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  b.kind = kind;
  b.initial = tr;
  b.motion = std::make_unique<btDefaultMotionState>(tr);
  const double mass = kind == BodyKind::Dynamic ? density * mp.volume : 0.0;
  const btVector3 inertia = kind == BodyKind::Dynamic ? bt(density * es.eigenvalues()) : btVector3(0, 0, 0);
  btRigidBody::btRigidBodyConstructionInfo info(mass, b.motion.get(), b.shape.get(), inertia);
  info.m_friction = std::sqrt(friction);  // Bullet combines friction as the product
  info.m_restitution = 0.0;
  info.m_rollingFriction = 0.0;
  info.m_spinningFriction = 0.0;
  b.body = std::make_unique<btRigidBody>(info);
  int flags = b.body->getCollisionFlags();
  if (impl_->def.friction_anchors) flags |= btCollisionObject::CF_HAS_FRICTION_ANCHOR;
  if (kind == BodyKind::Kinematic) flags |= btCollisionObject::CF_KINEMATIC_OBJECT;
  if (kind == BodyKind::Static) flags |= btCollisionObject::CF_STATIC_OBJECT;
  b.body->setCollisionFlags(flags);
  if (const double k = impl_->def.contact_stiffness; k > 0)  // sets CF_HAS_CONTACT_STIFFNESS_DAMPING
    b.body->setContactStiffnessAndDamping(k, 2.0 * impl_->def.contact_damping_ratio * std::sqrt(k * mass));
  if (kind != BodyKind::Static && !impl_->def.sleeping) b.body->setActivationState(DISABLE_DEACTIVATION);
  if (impl_->def.sleeping) b.body->setSleepingThresholds(impl_->def.sleep_linear, impl_->def.sleep_angular);
  return impl_->push(std::move(b));
}

BodyId World::add_box(const Eigen::Vector3d& h, double mass, const Eigen::Vector3d& c) {
  Impl::Body b;
  b.shape = std::make_unique<btBoxShape>(bt(h));
  btVector3 inertia(0, 0, 0);
  b.shape->calculateLocalInertia(mass, inertia);
  b.initial.setIdentity();
  b.initial.setOrigin(bt(c));
  b.motion = std::make_unique<btDefaultMotionState>(b.initial);
  btRigidBody::btRigidBodyConstructionInfo info(mass, b.motion.get(), b.shape.get(), inertia);
  info.m_friction = 0.7;
  info.m_restitution = 0.0;
  b.body = std::make_unique<btRigidBody>(info);
  b.body->setActivationState(DISABLE_DEACTIVATION);
  return impl_->push(std::move(b));
}

void World::add_ground(double height, double friction) {
  auto shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), height);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
  info.m_friction = std::sqrt(friction);  // as add_block: Bullet combines friction as the product
  auto body = std::make_unique<btRigidBody>(info);
  impl_->world.addRigidBody(body.get());
  impl_->extra_shapes.push_back(std::move(shape));
  impl_->extra_bodies.push_back(std::move(body));
}

void World::set_kinematic_offset(BodyId id, const Eigen::Vector3d& offset) {
  auto& b = impl_->at(id);
  if (b.kind != BodyKind::Kinematic) throw InvalidInput("not a kinematic body");
  btTransform t = b.initial;
  t.setOrigin(t.getOrigin() + bt(offset));
  b.motion->setWorldTransform(t);
}

void World::remove(BodyId id) {
  auto& b = impl_->at(id);
  if (!b.in_world) return;
  impl_->world.removeRigidBody(b.body.get());
  b.in_world = false;
  for (auto& o : impl_->bodies)  // bodies resting on it must notice
    if (o.in_world && o.kind == BodyKind::Dynamic) o.body->activate(true);
}

void World::ignore_contacts_until_moved(BodyId a, BodyId b, double distance_m) {
  impl_->at(a), impl_->at(b);  // both must exist
  if (a.index == b.index) throw InvalidInput("ignore_contacts_until_moved: a body and itself");
  if (!(distance_m >= 0)) throw InvalidInput("ignore_contacts_until_moved: distance must be >= 0");
  impl_->kept_apart[Impl::pair_key(int(a.index), int(b.index))] = distance_m;
}

int World::pairs_kept_apart() const { return static_cast<int>(impl_->kept_apart.size()); }

void World::set_gravity(const Eigen::Vector3d& g) {
  impl_->world.setGravity(bt(g));
  for (auto& b : impl_->bodies)
    if (b.in_world && b.kind == BodyKind::Dynamic) {
      b.body->setGravity(bt(g));
      b.body->activate(true);
    }
}

void World::set_damping(double linear, double angular) {
  for (auto& b : impl_->bodies)
    if (b.kind == BodyKind::Dynamic) b.body->setDamping(linear, angular);
}

void World::apply_force(BodyId id, const Eigen::Vector3d& f) {
  auto& b = impl_->at(id);
  b.body->activate(true);
  b.body->applyCentralForce(bt(f));
}

void World::set_mass(BodyId id, double mass_kg) {
  auto& b = impl_->at(id);
  const double inv = b.body->getInvMass();
  if (b.kind != BodyKind::Dynamic || !(inv > 0) || !(mass_kg > 0)) throw InvalidInput("set_mass: not a dynamic body or mass <= 0");
  const double k = mass_kg * inv;
  const btVector3 inv_i = b.body->getInvInertiaDiagLocal();
  const btVector3 inertia(inv_i.x() > 0 ? k / inv_i.x() : 0, inv_i.y() > 0 ? k / inv_i.y() : 0, inv_i.z() > 0 ? k / inv_i.z() : 0);
  b.body->setMassProps(mass_kg, inertia);
  b.body->updateInertiaTensor();
  b.body->activate(true);
}

void World::step(int steps) {
  const double dt = impl_->def.time_step_s;
  for (int i = 0; i < steps; ++i) {
    impl_->world.stepSimulation(dt, 0, dt);
    impl_->time += dt;
  }
}

RigidState World::state(BodyId id) const {
  const auto& b = impl_->at(id);
  const btTransform& t = b.body->getCenterOfMassTransform();
  RigidState s;
  s.position = eig(t.getOrigin());
  const btQuaternion q = t.getRotation();
  s.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  s.linear_velocity = eig(b.body->getLinearVelocity());
  s.angular_velocity = eig(b.body->getAngularVelocity());
  return s;
}

double World::mass(BodyId id) const {
  const double inv = impl_->at(id).body->getInvMass();
  return inv > 0 ? 1.0 / inv : 0.0;
}

World::SatCacheStats World::sat_cache_stats() const {
  const auto& st = impl_->cached_sat.stats;
  return {st.full, st.reused, st.apart, st.apart_bounded};
}

double World::kinetic_energy() const {
  double e = 0.0;
  for (const auto& b : impl_->bodies) {
    if (!b.in_world || b.kind != BodyKind::Dynamic) continue;
    const double m = 1.0 / b.body->getInvMass();
    const btVector3 w = b.body->getAngularVelocity();
    const btVector3 Iw = b.body->getInvInertiaTensorWorld().inverse() * w;
    e += 0.5 * m * b.body->getLinearVelocity().length2() + 0.5 * w.dot(Iw);
  }
  return e;
}

double World::time_s() const { return impl_->time; }
int World::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }

std::vector<World::Contact> World::contacts() const {
  std::vector<Contact> out;
  const btCollisionDispatcher& d = impl_->dispatcher;
  const double dt = impl_->def.time_step_s;
  auto id = [](const btCollisionObject* o) {
    BodyId b;
    if (o->getUserIndex() >= 0) b.index = static_cast<std::uint32_t>(o->getUserIndex());
    return b;
  };
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(m);
    for (int k = 0; k < pm->getNumContacts(); ++k) {
      const btManifoldPoint& cp = pm->getContactPoint(k);
      Contact c;
      c.a = id(pm->getBody0());
      c.b = id(pm->getBody1());
      c.point_on_b = eig(cp.getPositionWorldOnB());
      c.normal_on_b = eig(cp.m_normalWorldOnB);
      c.distance_m = cp.getDistance();
      c.normal_N = cp.getAppliedImpulse() / dt;
      c.friction_N = (eig(cp.m_lateralFrictionDir1) * cp.m_appliedImpulseLateral1 +
                      eig(cp.m_lateralFrictionDir2) * cp.m_appliedImpulseLateral2) / dt;
      c.friction_coefficient = cp.m_combinedFriction;
      out.push_back(c);
    }
  }
  return out;
}

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the raw doubles
  for (const auto& b : impl_->bodies) {
    if (b.kind != BodyKind::Dynamic) continue;
    const btTransform& t = b.body->getCenterOfMassTransform();
    const btScalar vals[7] = {t.getOrigin().x(),   t.getOrigin().y(),   t.getOrigin().z(), t.getRotation().x(),
                              t.getRotation().y(), t.getRotation().z(), t.getRotation().w()};
    const auto* bytes = reinterpret_cast<const unsigned char*>(vals);
    for (size_t i = 0; i < sizeof vals; ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  }
  return h;
}

bool bullet_uses_double_precision() { return sizeof(btScalar) == 8; }

}  // namespace masonry::sim
