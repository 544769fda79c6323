#include "generator/blocks/tessellation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <chrono>
#include <cmath>

#include "generator/blocks/block_info.h"
#include "generator/blocks/course_field.h"
#include "generator/blocks/polygons.h"
#include "generator/blocks/quad_mesh.h"
#include "generator/core/errors.h"
#include "generator/core/pattern_edges.h"
#include "generator/form/cross_field.h"
#include "generator/form/form_generate.h"

namespace masonry::gen {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double kMinSizePerFormSpacing = 0.25;  // d below a quarter of the form-diagram edge: rejected
constexpr double kMaxSizePerSpan = 0.5;          // d above half the span: rejected
constexpr int kMinQuadVertices = 16;             // smallest vertex target of Q

struct BlockSize {
  double area = 0, perimeter = 0;  // of the domain
  double d = 0;                    // block edge length along the courses [m]
};

// d from `size` or `count`, checked against the form-diagram spacing and the span.
BlockSize block_size(const Domain& domain, const TessellationOptions& o, const std::string& where) {
  if (!(o.thickness > 0) || !std::isfinite(o.thickness))
    throw InvalidInput(where + "/thickness: must be positive (got " + std::to_string(o.thickness) + ")");
  BlockSize s;
  s.area = domain_area(domain), s.perimeter = domain_perimeter(domain);
  Eigen::Vector2d lo = domain.outer[0], hi = domain.outer[0];
  for (const auto& p : domain.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double span = (hi - lo).minCoeff();
  // Block = two quads of Q along the course: #B ≈ #quads / 2 ≈ A / (2 d²).
  s.d = o.size > 0 ? o.size : std::sqrt(s.area / (2.0 * std::max(1, o.count)));
  if (o.form_spacing > 0 && s.d < kMinSizePerFormSpacing * o.form_spacing)
    throw InvalidInput(where + ": block size " + std::to_string(s.d) + " m is below a quarter of the form-diagram edge length (" +
                       std::to_string(o.form_spacing) + " m); use fewer blocks or a finer form diagram");
  if (s.d > kMaxSizePerSpan * span)
    throw InvalidInput(where + ": block size " + std::to_string(s.d) + " m is above half the span (" + std::to_string(span) +
                       " m); use more blocks");
  return s;
}

// Q: the quad-dominant remesh of S at block resolution; in count mode, one correction of its
// resolution towards the requested number of blocks.
GeneratedForm quad_remesh(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
                          const TessellationOptions& o, const BlockSize& s, const std::string& where) {
  FormGenerateOptions fo;
  fo.target_vertices = std::max(kMinQuadVertices, int(std::lround(s.area / (s.d * s.d) + s.perimeter / (2 * s.d))));
  fo.domain_vertices = o.domain_vertices;
  fo.flow = o.heuristics;
  fo.remesh.tolerance = o.remesh_tolerance;
  GeneratedForm q = generate_form_diagram(domain, surface, supports, fo, where);
  if (o.size <= 0) {
    // #B ≈ #faces(Q) − #removed ≈ #faces − #quads/2 (irregular faces stay single blocks).
    int quads = 0;
    for (const auto& f : q.form.faces) quads += f.size() == 4;
    const double predicted = double(q.form.faces.size()) - o.count_merge_fraction * quads;
    if (std::abs(predicted / o.count - 1.0) > o.count_tolerance) {
      const double ratio = predicted / o.count;
      fo.target_vertices = std::max(kMinQuadVertices, int(std::lround(fo.target_vertices / ratio)));
      q = generate_form_diagram(domain, surface, supports, fo, where);
    }
  }
  return q;
}

// Q lifted onto S, short edges collapsed, vertex normals; returns S's area (Σ faces of Q).
double lift_quad_mesh(ShellBlocks& T, const GeneratedForm& q, const HeightField& surface, const TessellationOptions& o,
                      double d) {
  const Eigen::Index np = q.form.vertices.rows();
  T.points.resize(np, 3);
  for (Eigen::Index v = 0; v < np; ++v)
    T.points.row(v) << q.form.vertices(v, 0), q.form.vertices(v, 1), surface.height(q.form.vertices(v, 0), q.form.vertices(v, 1));
  T.point_supported = q.form.supported;
  T.quads = q.form.faces;
  T.metrics.short_edges_collapsed = collapse_short_edges(T.points, T.quads, T.point_supported, o.short_edge_fraction * d, surface);
  for (const auto& f : T.quads) T.metrics.quads += f.size() == 4;
  T.metrics.quad_mesh_faces = int(T.quads.size());
  VertexNormals vn = vertex_normals(T.points, T.quads);
  T.normals = std::move(vn.normals);
  return vn.area;
}

// Thickness against the radius of curvature of S (smooth parts; creases excluded).
void check_thickness(ShellBlocks& T, const std::vector<std::array<int, 2>>& edges, const TessellationOptions& o, double d,
                     const std::string& where) {
  T.metrics.min_radius_of_curvature =
      min_radius_of_curvature(T.points, T.normals, edges, o.curvature_min_edge_fraction * d, o.curvature_crease_deg);
  if (0.5 * o.thickness >= T.metrics.min_radius_of_curvature)
    throw InvalidInput(where + "/thickness: " + std::to_string(o.thickness) + " m: half of it exceeds the smallest radius of curvature of the surface (" +
                       std::to_string(T.metrics.min_radius_of_curvature) + " m); the blocks would self-intersect");
}

struct CourseField {
  Eigen::MatrixX2d dir;  // per pattern vertex, unit course direction in plan
  bool any_open = false;
};

// F: the 2-RoSy field parallel to the open edges (else to the boundary), at Q's vertices.
CourseField course_field(const GeneratedForm& q, const std::string& where) {
  const CourseConstraints cc = course_constraints(q.mesh, q.mesh_supported);
  const Eigen::VectorXcd F2 = solve_rosy_field(q.mesh, cc.aligned, 2);
  return {course_directions(q.mesh, F2, q.form.vertices, where), cc.any_open};
}

// Stagger, chain breaking and the convex split: the block polygons.
std::vector<std::vector<int>> block_pattern(ShellBlocks& T, const MeshEdges& me, const std::vector<double>& score,
                                            const Eigen::MatrixX2d& fdir, const HeightField& surface,
                                            const TessellationOptions& o) {
  const SlidingChainCriteria chains{o.chain_vertical_score, o.chain_straightness_deg};
  T.metrics.max_sliding_chain_quads = longest_sliding_chain(T.points, T.quads, me.on_open, fdir, chains);
  auto convex = [&](const std::vector<int>& loop) { return convex_in_plan(T.points, loop, o.convex_in_plan_deg); };
  StaggerResult st = stagger(T.quads, me.edges, score, convex);
  T.removed = st.removed;
  T.metrics.removed_edges = int(st.removed.size());
  T.metrics.coloring_conflicts = st.conflicts;
  T.metrics.conflicts_kept = st.kept;
  T.metrics.completion_merges = st.completed;
  // Past the paper: a straight head-joint line of two or more blocks from an open edge can still
  // slide out where Q's courses turn; it is broken by merging the two blocks on its second edge.
  std::vector<std::vector<int>> blocks = std::move(st.faces);
  T.metrics.chain_breaks = break_sliding_chains(blocks, T.points, me.on_open, fdir, chains, o.chain_merge_max_corners, convex);
  // Blocks that are not convex in plan (irregular faces of Q near its cones) self-intersect once
  // extruded along tilted normals. Where a small move of the reflex corner makes every block
  // around it convex, it moves (the cut would leave a sliver: Jerónimos' block 931, reflex by
  // 10.4°, became a hexagon and a cap 5 mm wide); the rest are split into convex pieces.
  if (o.reflex_move_fraction > 0) {
    const ReflexRelaxation rr =
        relax_reflex_corners(blocks, T.points, T.point_supported, o.convex_in_plan_deg, o.reflex_move_fraction,
                             o.reflex_keep_areas, [&](double x, double y) { return surface.height(x, y); });
    T.metrics.reflex_corners_moved = rr.moved;
    T.metrics.bent_joints_straightened = rr.removed;
    if (rr.moved > 0) T.normals = vertex_normals(T.points, T.quads).normals;
  }
  T.metrics.nonconvex_split = split_nonconvex(blocks, T.points, o.convex_in_plan_deg);
  // Past the paper: slivers and half blocks (light, few neighbours: the first to slide out at an
  // open edge) merge into a neighbour.
  if (o.small_block_fraction > 0)
    T.metrics.small_merges = merge_small_blocks(blocks, T.points, o.small_block_fraction, o.small_merge_max_fraction,
                                                o.chain_merge_max_corners, convex);
  T.metrics.max_sliding_chain = longest_sliding_chain(T.points, blocks, me.on_open, fdir, chains);
  return blocks;
}

// The joint axes of the pattern (planar side faces) or the normals, and the twist of every side
// quad over t.
// Straight corners of the blocks (joint_axes.h): interior angle in plan within `deg` of 180°,
// both edges joints between two blocks, the corner neither supported nor on the pattern's
// boundary; each vertex at most once (a vertex of two blocks only is a straight corner of both,
// with the same two joints, folding inward for one of them unless flat: both_sides).
std::vector<StraightCorner> straight_corners(const ShellBlocks& T, const std::vector<std::vector<int>>& blocks,
                                             const PatternEdges& edges, double deg) {
  const std::vector<char> boundary = edges.boundary_vertices(size_t(T.points.rows()));
  std::vector<char> taken(boundary.size(), 0);
  auto joint = [&](int i, int j) { return edges.interface(i, j); };
  std::vector<StraightCorner> out;
  if (deg <= 0) return out;
  std::vector<int> blocks_at(boundary.size(), 0);
  for (const auto& f : blocks)
    for (int v : f) blocks_at[size_t(v)]++;
  for (const auto& f : blocks) {
    const size_t k = f.size();
    for (size_t i = 0; i < k; ++i) {
      const int a = f[(i + k - 1) % k], m = f[i], b = f[(i + 1) % k];
      if (taken[size_t(m)] || boundary[size_t(m)] || T.point_supported[size_t(m)] || !joint(a, m) || !joint(m, b)) continue;
      const Eigen::Vector2d u = (T.points.row(a) - T.points.row(m)).head<2>().transpose(),
                            w = (T.points.row(b) - T.points.row(m)).head<2>().transpose();
      double interior = std::atan2(w.x() * u.y() - w.y() * u.x(), w.dot(u)) * 180 / M_PI;  // from m→b to m→a, ccw
      if (interior < 0) interior += 360;
      if (std::abs(interior - 180) > deg) continue;
      taken[size_t(m)] = 1;
      out.push_back({a, m, b, blocks_at[size_t(m)] == 2});
    }
  }
  return out;
}

void joint_axes_of(ShellBlocks& T, const std::vector<std::vector<int>>& blocks, const PatternEdges& pattern,
                   const HeightField& surface, const TessellationOptions& o) {
  const bool planar = o.planar_joints;
  const auto t0 = Clock::now();
  // The joints (interfaces and faces against an abutment, pattern_edges.h). A free face on an
  // open edge touches nothing: it need not be planar, and constraining it would tilt the axes of
  // the open edge (see joint_axes.h).
  std::vector<std::array<int, 2>> edges;
  for (const auto& [e, bs] : pattern.all())
    if (pattern.joint(e[0], e[1])) edges.push_back(e);
  if (planar) {
    const std::vector<StraightCorner> straights = straight_corners(T, blocks, pattern, o.straight_corner_deg);
    const JointAxesResult ja =
        joint_axes(T.points, T.normals, edges, straights, [&](double x, double y) { return surface.height(x, y); });
    T.axes = ja.axes;
    T.points = ja.points;
    T.metrics.straight_corners = ja.straight_corners;
    T.metrics.straight_folded = ja.folded_corners;
    T.metrics.straight_fold_max = ja.max_fold;
    T.metrics.straight_shift_max = ja.max_shift;
    T.metrics.joint_axis_deviation_deg = ja.max_deviation_deg;
    T.metrics.joint_lean_deg = ja.max_lean_deg;
    T.metrics.joint_lean_p95_deg = ja.p95_lean_deg;
  } else {
    T.axes = T.normals;
  }
  const ShellOffset shell{T.points, T.normals, T.axes, 0.5 * T.thickness};
  std::vector<double> twist;
  for (const auto& e : edges)
    twist.push_back(side_quad_twist(shell.bot(e[0]), shell.bot(e[1]), shell.top(e[1]), shell.top(e[0])) / T.thickness);
  std::sort(twist.begin(), twist.end());
  if (!twist.empty()) {
    T.metrics.joint_twist_max = twist.back();
    T.metrics.joint_twist_p95 = twist[std::min(twist.size() - 1, size_t(0.95 * double(twist.size())))];
  }
  T.metrics.time_joint_axes_s = since(t0);
}

void count_blocks(TessellationMetrics& m, const std::vector<std::vector<int>>& blocks, const PatternEdges& pattern,
                  const Eigen::MatrixX3d& points) {
  m.blocks = int(blocks.size());
  for (const auto& f : blocks) {
    m.block_degree_histogram[int(f.size())]++;
    m.hexagons += f.size() == 6;
  }
  // interior blocks (no boundary edge): hexagon share and area spread
  std::vector<double> areas;
  for (const auto& f : blocks) {
    bool interior = true;
    for (size_t k = 0; k < f.size() && interior; ++k)
      interior = pattern.interface(f[k], f[(k + 1) % f.size()]);
    if (!interior) continue;
    ++m.interior_blocks;
    m.interior_hexagons += f.size() == 6;
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), twice = Eigen::Vector3d::Zero();
    for (int v : f) c += points.row(v).transpose();
    c /= double(f.size());
    for (size_t k = 0; k < f.size(); ++k) {
      const Eigen::Vector3d a = points.row(f[k]).transpose() - c, b = points.row(f[(k + 1) % f.size()]).transpose() - c;
      twice += a.cross(b);
    }
    areas.push_back(0.5 * twice.norm());
  }
  if (!areas.empty()) {
    std::sort(areas.begin(), areas.end());
    const double median = areas[areas.size() / 2];
    m.interior_area_max_over_median = areas.back() / median;
    m.interior_area_min_over_median = areas.front() / median;
  }
  std::vector<double> widths;
  for (const auto& f : blocks) widths.push_back(plan_width(points, f));
  if (!widths.empty()) {
    std::sort(widths.begin(), widths.end());
    m.min_width_over_median = widths.front() / widths[widths.size() / 2];
  }
}

}  // namespace

ShellBlocks tessellate(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
                        const TessellationOptions& o, const std::string& where) {
  const auto t0 = Clock::now();
  ShellBlocks T;
  T.thickness = o.thickness;
  const BlockSize size = block_size(domain, o, where);
  // --- Q: quad-dominant remesh at block resolution, lifted onto S -------------------------
  const auto tq = Clock::now();
  const GeneratedForm q = quad_remesh(domain, surface, supports, o, size, where);
  T.metrics.time_quad_mesh_s = since(tq);
  const auto tp = Clock::now();
  const double surface_area = lift_quad_mesh(T, q, surface, o, size.d);
  const MeshEdges me = mesh_edges(T.quads, T.point_supported, int(T.points.rows()));
  check_thickness(T, me.edges, o, size.d, where);
  // --- F and the edge scores s(e) (on Q's plan positions) ----------------------------------
  const CourseField F = course_field(q, where);
  const std::vector<double> score = edge_scores(q.form.vertices, me.edges, F.dir);
  // --- the staggered pattern and its blocks -------------------------------------------------
  const std::vector<std::vector<int>> blocks = block_pattern(T, me, score, F.dir, surface, o);
  const PatternEdges pattern(blocks, T.point_supported);
  count_blocks(T.metrics, blocks, pattern, T.points);
  joint_axes_of(T, blocks, pattern, surface, o);
  T.info = block_info(T.points, T.normals, T.axes, T.point_supported, blocks, me.on_open, F.any_open, o.thickness);
  T.open_edge_points = open_edge_points(T.point_supported, blocks, me.on_open);
  T.metrics.time_pattern_s = since(tp);
  // --- solids -----------------------------------------------------------------------------
  const auto ts = Clock::now();
  build_solids(T, surface, o.thickness, size.d, o.convex_tolerance);
  T.metrics.shell_volume = surface_area * o.thickness;
  T.metrics.time_solids_s = since(ts);
  T.metrics.time_total_s = since(t0);
  return T;
}

}  // namespace masonry::gen
