#include "masonry/sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <cstring>
#include <stdexcept>
#include <vector>

namespace masonry::sim {

struct World::Impl {
  WorldDef def;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // dynamic bodies, in BodyId order
  std::vector<std::unique_ptr<btRigidBody>> statics;
  double time = 0.0;
  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
    for (auto& b : statics) world.removeRigidBody(b.get());
  }
};

World::World(const WorldDef& def) : impl_(std::make_unique<Impl>()) {
  if (!(def.time_step_s > 0)) throw std::invalid_argument("time step must be > 0");
  impl_->def = def;
  impl_->world.setGravity(btVector3(def.gravity.x(), def.gravity.y(), def.gravity.z()));
  impl_->world.getSolverInfo().m_numIterations = def.solver_iterations;
}

World::~World() = default;

BodyId World::add_box(const Eigen::Vector3d& h, double mass, const Eigen::Vector3d& c) {
  auto shape = std::make_unique<btBoxShape>(btVector3(h.x(), h.y(), h.z()));
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(mass, inertia);
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(btVector3(c.x(), c.y(), c.z()));
  auto ms = std::make_unique<btDefaultMotionState>(tr);
  btRigidBody::btRigidBodyConstructionInfo info(mass, ms.get(), shape.get(), inertia);
  info.m_friction = impl_->def.friction;
  info.m_restitution = 0.0;
  auto body = std::make_unique<btRigidBody>(info);
  body->setActivationState(DISABLE_DEACTIVATION);
  impl_->world.addRigidBody(body.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->motion.push_back(std::move(ms));
  impl_->bodies.push_back(std::move(body));
  return BodyId{static_cast<std::uint32_t>(impl_->bodies.size() - 1)};
}

void World::add_ground(double height) {
  auto shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), height);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
  info.m_friction = impl_->def.friction;
  auto body = std::make_unique<btRigidBody>(info);
  impl_->world.addRigidBody(body.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->statics.push_back(std::move(body));
}

void World::step(int steps) {
  for (int i = 0; i < steps; ++i) {
    impl_->world.stepSimulation(impl_->def.time_step_s, 0, impl_->def.time_step_s);
    impl_->time += impl_->def.time_step_s;
  }
}

RigidState World::state(BodyId id) const {
  if (id.index >= impl_->bodies.size()) throw std::out_of_range("unknown body");
  const btRigidBody& b = *impl_->bodies[id.index];
  const btTransform& t = b.getCenterOfMassTransform();
  RigidState s;
  s.position = {t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z()};
  const btQuaternion q = t.getRotation();
  s.orientation = {q.x(), q.y(), q.z(), q.w()};
  const btVector3 v = b.getLinearVelocity();
  s.linear_velocity = {v.x(), v.y(), v.z()};
  return s;
}

double World::time_s() const { return impl_->time; }

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the raw doubles
  for (const auto& b : impl_->bodies) {
    const btTransform& t = b->getCenterOfMassTransform();
    btScalar vals[7] = {t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z(), t.getRotation().x(),
                        t.getRotation().y(), t.getRotation().z(), t.getRotation().w()};
    const auto* bytes = reinterpret_cast<const unsigned char*>(vals);
    for (size_t i = 0; i < sizeof vals; ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  }
  return h;
}

bool bullet_uses_double_precision() { return sizeof(btScalar) == 8; }

}  // namespace masonry::sim
