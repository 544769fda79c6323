#include "sim/sat_cache.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionShapes/btConvexPolyhedron.h>
#include <BulletCollision/NarrowPhaseCollision/btPolyhedralContactClipping.h>

#include <algorithm>
#include <cmath>
#include <new>

namespace masonry::sim {
namespace {


// Records whether Bullet's SAT added a contact point itself (the edge-edge case).
struct CountingResult : btDiscreteCollisionDetectorInterface::Result {
  btManifoldResult* out;
  int added = 0;
  btVector3 normal, point_on_b;
  btScalar depth = 0;
  explicit CountingResult(btManifoldResult* o) : out(o) {}
  void setShapeIdentifiersA(int partId0, int index0) override { out->setShapeIdentifiersA(partId0, index0); }
  void setShapeIdentifiersB(int partId1, int index1) override { out->setShapeIdentifiersB(partId1, index1); }
  void addContactPoint(const btVector3& n, const btVector3& p, btScalar d) override {
    ++added;
    normal = n, point_on_b = p, depth = d;
    out->addContactPoint(n, p, d);
  }
};

// Outward normal of face f of `hull`, in the hull's frame.
btVector3 face_normal(const btConvexPolyhedron& hull, int f) {
  return btVector3(hull.m_faces[f].m_plane[0], hull.m_faces[f].m_plane[1], hull.m_faces[f].m_plane[2]);
}

// True when the projections of the two hulls on world direction `dir` are disjoint.
bool separates(const btConvexPolyhedron& a, const btConvexPolyhedron& b, const btTransform& ta, const btTransform& tb,
               const btVector3& dir) {
  btScalar min_a, max_a, min_b, max_b;
  btVector3 w0, w1;
  a.project(ta, dir, min_a, max_a, w0, w1);
  b.project(tb, dir, min_b, max_b, w0, w1);
  return max_a < min_b || max_b < min_a;
}

// A separating direction among Bullet's SAT candidates (face normals of both hulls, cross
// products of their edge directions), in A's frame; false when none separates.
bool find_separating_direction(const btConvexPolyhedron& a, const btConvexPolyhedron& b, const btTransform& ta,
                               const btTransform& tb, btVector3& local_axis) {
  const btMatrix3x3& ra = ta.getBasis();
  for (int f = 0; f < a.m_faces.size(); ++f) {
    const btVector3 n = face_normal(a, f);
    if (separates(a, b, ta, tb, ra * n)) return local_axis = n, true;
  }
  for (int f = 0; f < b.m_faces.size(); ++f) {
    const btVector3 w = tb.getBasis() * face_normal(b, f);
    if (separates(a, b, ta, tb, w)) return local_axis = ra.transpose() * w, true;
  }
  for (int i = 0; i < a.m_uniqueEdges.size(); ++i)
    for (int j = 0; j < b.m_uniqueEdges.size(); ++j) {
      btVector3 c = (ra * a.m_uniqueEdges[i]).cross(tb.getBasis() * b.m_uniqueEdges[j]);
      if (c.length2() < 1e-12) continue;
      c.normalize();
      if (separates(a, b, ta, tb, c)) return local_axis = ra.transpose() * c, true;
    }
  return false;
}

class CachedSatAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  CachedSatAlgorithm(btPersistentManifold* mf, const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* b0,
                     const btCollisionObjectWrapper* b1, CachedSatCreateFunc& params)
      : btActivatingCollisionAlgorithm(ci, b0, b1), manifold_(mf), params_(params) {}
  ~CachedSatAlgorithm() override {
    if (own_manifold_ && manifold_) m_dispatcher->releaseManifold(manifold_);
  }

  void processCollision(const btCollisionObjectWrapper* w0, const btCollisionObjectWrapper* w1, const btDispatcherInfo&,
                        btManifoldResult* out) override {
    if (!manifold_) {
      manifold_ = m_dispatcher->getNewManifold(w0->getCollisionObject(), w1->getCollisionObject());
      own_manifold_ = true;
    }
    out->setPersistentManifold(manifold_);
    const auto* shape0 = static_cast<const btPolyhedralConvexShape*>(w0->getCollisionShape());
    const auto* shape1 = static_cast<const btPolyhedralConvexShape*>(w1->getCollisionShape());
    const btConvexPolyhedron& hullA = *shape0->getConvexPolyhedron();
    const btConvexPolyhedron& hullB = *shape1->getConvexPolyhedron();
    const btTransform& trA = w0->getWorldTransform();
    const btTransform& trB = w1->getWorldTransform();
    const btTransform rel = trA.inverseTimes(trB);  // B in A's frame
    btVector3 sep;
    bool overlap = false;
    if (separated_ && shape0 == shape0_ && still_apart(hullA, hullB, trA, trB, rel)) {
      // still apart along the axis that separated them: no contact (exact, no tolerance)
      ++params_.stats.apart;
    } else if (reusable(shape0, rel)) {
      ++reuses_;
      ++params_.stats.reused;
      sep = (axis_on_b_ ? trB : trA).getBasis() * axis_local_;
      overlap = !separates(hullA, hullB, trA, trB, sep);  // as Bullet's TestSepAxis along the cached axis
      if (overlap && edge_point_) {
        const btVector3 n = trA.getBasis() * edge_normal_local_;
        const btVector3 pb = trB * edge_on_b_local_;
        out->addContactPoint(n, pb, (trA * edge_on_a_local_ - pb).dot(n));
      }
    } else {
      ++params_.stats.full;
      CountingResult counting(out);
      overlap = btPolyhedralContactClipping::findSeparatingAxis(hullA, hullB, trA, trB, sep, counting);
      // An edge-edge axis comes with one contact point of Bullet's own (the edges' closest
      // points): kept as a point of A and a point of B in their body frames, re-added on reuse
      // with its depth measured along the axis at the current pose.
      valid_ = overlap && counting.added <= 1;
      edge_point_ = counting.added == 1;
      if (edge_point_) {
        edge_on_b_local_ = trB.invXform(counting.point_on_b);
        edge_on_a_local_ = trA.invXform(counting.point_on_b + counting.normal * counting.depth);
        edge_normal_local_ = trA.getBasis().transpose() * counting.normal;
      }
      separated_ = !overlap && find_separating_direction(hullA, hullB, trA, trB, separating_local_);
      gap_ = -1;  // the next apart check projects, and anchors the bound
      if (separated_ && radius_sep_ < 0)
        for (int v = 0; v < hullB.m_vertices.size(); ++v) radius_sep_ = std::max(radius_sep_, double(hullB.m_vertices[v].length()));
      shape0_ = shape0;
      if (valid_) {
        // A face axis is a face normal of A or of B: kept in its owner's frame, so that a reuse
        // gives that face's normal at the current pose exactly. An edge-edge axis (a cross
        // product of edges of both) is kept in A's frame: off by at most the relative rotation.
        axis_on_b_ = !face_axis_of(hullA, trA, sep) && face_axis_of(hullB, trB, sep);
        axis_local_ = (axis_on_b_ ? trB : trA).getBasis().transpose() * sep;
        rel_ = rel;
        reuses_ = 0;
        radius_b_ = 0;
        for (int v = 0; v < hullB.m_vertices.size(); ++v) radius_b_ = std::max(radius_b_, double(hullB.m_vertices[v].length()));
      }
    }
    if (overlap) {
      const btScalar threshold = manifold_->getContactBreakingThreshold() + out->m_closestPointDistanceThreshold;
      const btScalar min_dist = -1e30;  // as Bullet's SAT path: every clipped point within the threshold
      verts1_.resize(0);
      btPolyhedralContactClipping::clipHullAgainstHull(sep, hullA, hullB, trA, trB, min_dist - threshold, threshold, verts1_,
                                                       verts2_, *out);
    }
    if (own_manifold_) out->refreshContactPoints();
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&, btManifoldResult*) override {
    return btScalar(1.);  // no continuous collision detection in the masonry world
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_ && own_manifold_) manifolds.push_back(manifold_);
  }

 private:
  // True when the hulls are still apart along the direction that separated them (fixed in A's
  // frame), as `separates` along it would say. The gap along it depends only on B's pose in A's
  // frame, and no point of B has moved in that frame by more than |Δt| + θ r_B since the last
  // projection (θ the relative rotation, r_B B's largest vertex distance from its origin): while
  // that bound stays below the gap measured then (less 1e-9, far above the rounding of either
  // projection), the answer is the same without projecting. Otherwise both hulls are projected
  // and the gap re-measured.
  bool still_apart(const btConvexPolyhedron& a, const btConvexPolyhedron& b, const btTransform& ta, const btTransform& tb,
                   const btTransform& rel) {
    if (gap_ > 0 && params_.bound_apart) {
      if (gap_ - (double((rel.getOrigin() - rel_gap_.getOrigin()).length()) + rotation_bound(rel, rel_gap_) * radius_sep_) > 1e-9) {
        ++params_.stats.apart_bounded;
        return true;
      }
    }
    btScalar min_a, max_a, min_b, max_b;
    btVector3 w0, w1;
    const btVector3 dir = ta.getBasis() * separating_local_;
    a.project(ta, dir, min_a, max_a, w0, w1);
    b.project(tb, dir, min_b, max_b, w0, w1);
    const bool apart = max_a < min_b || max_b < min_a;  // as separates()
    gap_ = apart ? double(std::max(min_b - max_a, min_a - max_b)) : -1.0;
    rel_gap_ = rel;
    return apart;
  }
  // The angle of the rotation from pose `from` to pose `to` (relative poses of the pair), off by
  // up to ~6e-8 rad at tiny angles. Only the reuse threshold uses it: a heuristic, where that
  // noise is harmless, and rotation_bound there would move reuse decisions and with them every
  // chaotic verdict measured so far.
  static double rotation_angle(const btTransform& to, const btTransform& from) {
    const btQuaternion dq = to.getRotation() * from.getRotation().inverse();
    return 2.0 * std::acos(std::min(1.0, std::abs(double(dq.getW()))));
  }
  // Reusable while no point of B has moved relative to A by more than tolerance_m since the
  // last full test: |Δt| + θ r_B bounds it (θ the relative rotation, r_B B's largest vertex
  // distance from its origin), so the rotation allowed is the translation's over the size.
  bool reusable(const btCollisionShape* shape0, const btTransform& rel) const {
    if (!valid_ || shape0 != shape0_ || reuses_ >= params_.refresh_steps) return false;
    return double((rel.getOrigin() - rel_.getOrigin()).length()) + rotation_angle(rel, rel_) * radius_b_ <= params_.tolerance_m;
  }
  // True when world direction `sep` is (±) the normal of one of `hull`'s faces at pose `tr`.
  static bool face_axis_of(const btConvexPolyhedron& hull, const btTransform& tr, const btVector3& sep) {
    for (int f = 0; f < hull.m_faces.size(); ++f) {
      if (std::abs(double((tr.getBasis() * face_normal(hull, f)).dot(sep))) >= 1.0 - 1e-12) return true;
    }
    return false;
  }

  btPersistentManifold* manifold_ = nullptr;
  bool own_manifold_ = false;
  CachedSatCreateFunc& params_;
  bool valid_ = false;
  bool edge_point_ = false;           // the last full test added an edge-edge contact point
  btVector3 edge_on_a_local_, edge_on_b_local_, edge_normal_local_;
  bool separated_ = false;            // the last full test found the hulls apart ...
  btVector3 separating_local_{0, 0, 1};  // ... along this direction (A's frame)
  double gap_ = -1;                   // the gap along it at the last projection (-1: none) ...
  btTransform rel_gap_;               // ... with B at this pose in A's frame
  double radius_sep_ = -1;            // B's largest vertex distance from its origin
  const btCollisionShape* shape0_ = nullptr;
  btVector3 axis_local_{0, 0, 1};     // in A's frame, or in B's when axis_on_b_
  bool axis_on_b_ = false;
  double radius_b_ = 0;
  btTransform rel_;
  int reuses_ = 0;
  btVertexArray verts1_, verts2_;
};

bool polyhedral(const btCollisionObjectWrapper* w) {
  const btCollisionShape* s = w->getCollisionShape();
  return s->isPolyhedral() && static_cast<const btPolyhedralConvexShape*>(s)->getConvexPolyhedron() != nullptr;
}

}  // namespace

btCollisionAlgorithm* CachedSatCreateFunc::CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                                    const btCollisionObjectWrapper* body0,
                                                                    const btCollisionObjectWrapper* body1) {
  if (!polyhedral(body0) || !polyhedral(body1)) return fallback->CreateCollisionAlgorithm(ci, body0, body1);
  // Not from the dispatcher's pool: its slots are sized for Bullet's own algorithms (a larger
  // object overruns the next slot). freeCollisionAlgorithm hands non-pool pointers to btAlignedFree.
  (void)ci.m_dispatcher1;
  void* mem = btAlignedAlloc(sizeof(CachedSatAlgorithm), 16);
  return new (mem) CachedSatAlgorithm(ci.m_manifold, ci, body0, body1, *this);
}

double rotation_bound(const btTransform& to, const btTransform& from) {
  // D = R_to R_fromᵀ: sin θ is the length of its skew part, cos θ = (tr D − 1)/2.
  const btMatrix3x3& a = to.getBasis();
  const btMatrix3x3& b = from.getBasis();
  double d[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d[i][j] = double(a[i].dot(b[j]));
  const double sx = 0.5 * (d[2][1] - d[1][2]), sy = 0.5 * (d[0][2] - d[2][0]), sz = 0.5 * (d[1][0] - d[0][1]);
  const double c = 0.5 * (d[0][0] + d[1][1] + d[2][2] - 1.0);
  return std::atan2(std::sqrt(sx * sx + sy * sy + sz * sz), c) * (1.0 + 1e-12) + 1e-15;
}

void register_cached_sat(btCollisionDispatcher& dispatcher, CachedSatCreateFunc& create, btCollisionAlgorithmCreateFunc* fallback) {
  create.fallback = fallback;
  dispatcher.registerCollisionCreateFunc(CONVEX_HULL_SHAPE_PROXYTYPE, CONVEX_HULL_SHAPE_PROXYTYPE, &create);
}

}  // namespace masonry::sim
