#pragma once
// Private to sim/ (Bullet types): a hull-hull contact algorithm that runs Bullet's own
// separating-axis test (btPolyhedralContactClipping::findSeparatingAxis) only when the pair's
// relative pose has moved since the last full test, and otherwise reuses that test's axis.
//
// Why: in a standing vault the blocks move by micrometres, yet Bullet repeats the full SAT
// (every face normal and every edge-pair direction of both hulls, O(E1 E2 V)) for every touching
// pair at every step: 54 % of `masonry run`'s Bullet time on the Teaser (perf, notes/bullet-module.md).
// The contact manifold itself is still rebuilt every step by Bullet's face clipping
// (clipHullAgainstHull) along the axis, so contact points and depths follow the bodies exactly;
// only the choice of the reference axis is remembered. An axis from an edge-edge pair (a contact
// point Bullet adds inside the SAT) is never reused: those pairs run the full test every step.
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>

class btCollisionDispatcher;
class btTransform;

namespace masonry::sim {

/// Registers the cached algorithm for CONVEX_HULL × CONVEX_HULL pairs (also the children of
/// compound shapes) on `dispatcher`. A pair re-runs the full SAT once a point of B may have
/// moved relative to A by more than `tolerance_m` since the last full test (relative
/// translation + relative rotation × B's radius), or after `refresh_steps` reuses. A reused face
/// axis is that face's normal at the current pose (kept in the frame of the hull it belongs
/// to); an edge-edge axis is kept in A's frame. The create function must outlive the
/// dispatcher's algorithms.
struct CachedSatCreateFunc : btCollisionAlgorithmCreateFunc {
  double tolerance_m = 1e-4;
  int refresh_steps = 64;
  btCollisionAlgorithmCreateFunc* fallback = nullptr;  ///< for shapes without polyhedral features
  /// A separated pair is found still apart by a motion bound while B has moved relative to A by
  /// less than the gap along their separating axis (no projection; the same answer as
  /// projecting, so the same simulation bit for bit). false: both hulls are projected every step.
  bool bound_apart = true;
  /// Per hull pair and step: full SAT runs, reuses of an overlapping pair's axis, pairs found
  /// still apart along their last separating axis (of which `apart_bounded` by the motion bound).
  struct Stats {
    long long full = 0, reused = 0, apart = 0, apart_bounded = 0;
  } stats;
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;
};

/// An upper bound of the angle [rad] of the rotation from pose `from` to pose `to`, tight to
/// ~1e-12 relative: atan2 of the skew part and the trace of R_to R_fromᵀ, well conditioned at
/// the micro-radians of a standing vault (acos of a quaternion's w loses half the digits there,
/// ~6e-8 rad) and without building a quaternion. The apart bound's rotation term.
double rotation_bound(const btTransform& to, const btTransform& from);

void register_cached_sat(btCollisionDispatcher& dispatcher, CachedSatCreateFunc& create, btCollisionAlgorithmCreateFunc* fallback);

}  // namespace masonry::sim
