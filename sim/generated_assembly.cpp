#include "sim/generated_assembly.h"

#include "sim/shell_physics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "generator/core/errors.h"
#include "generator/core/pattern_edges.h"

namespace masonry::sim {

std::vector<bool> fixed_blocks(const gen::ShellBlocks& t, bool fix_supported) {
  // faces against an abutment (generator/core/pattern_edges.h)
  const gen::PatternEdges pattern = gen::pattern_edges(t);
  std::vector<bool> fixed(t.info.size(), false);
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& inf = t.info[b];
    bool abutted = false;
    for (size_t k = 0; k < inf.polygon.size(); ++k) {
      const int u = inf.polygon[k], v = inf.polygon[(k + 1) % inf.polygon.size()];
      abutted = abutted || pattern.role(u, v) == gen::EdgeRole::Abutment;
    }
    fixed[b] = inf.supported && (fix_supported || !abutted);
  }
  return fixed;
}

GeneratedAssembly assembly_from_tessellation(const gen::ShellBlocks& t, const GeneratedAssemblyOptions& o) {
  GeneratedAssembly g;
  Assembly& a = g.assembly;
  a.density_kg_m3 = o.density_kg_m3;
  a.friction = o.friction;
  if (!o.fix_supported) {
    a.supports = abutments(t, {}, &g.mitred_abutment_ends);
    g.abutments = static_cast<int>(a.supports.size());
    a.support_ids.assign(a.supports.size(), -1);
  }
  const double depth = o.formwork_depth > 0 ? o.formwork_depth : t.thickness;
  const auto pieces = collision_pieces(t);
  const std::vector<bool> fixed = fixed_blocks(t, o.fix_supported);
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& inf = t.info[b];
    if (fixed[b]) {
      // a fixed block collides like a dynamic one: as its convex pieces when it has them
      if (o.fixed_as_pieces && b < pieces.size() && !pieces[b].empty()) {
        for (gen::Block piece : pieces[b]) {
          if (gen::mass_properties(piece).volume < 0)
            for (auto& face : piece.faces) std::reverse(face.begin(), face.end());
          a.supports.push_back(std::move(piece));
          a.support_ids.push_back(inf.id);
        }
      } else {
        a.supports.push_back(t.solids[b]);
        a.support_ids.push_back(inf.id);
      }
      ++g.fixed_springers;
      continue;
    }
    a.blocks.push_back(t.solids[b]);
    a.block_pieces.push_back(b < pieces.size() ? pieces[b] : std::vector<gen::Block>{});
    g.compound_blocks += a.block_pieces.back().size() > 1;
    g.collision_pieces += std::max<int>(1, static_cast<int>(a.block_pieces.back().size()));
    g.tessellation_block.push_back(static_cast<int>(b));
    a.block_ids.push_back(inf.id);
    a.formwork.push_back(formwork_slab(t, static_cast<int>(b), depth));
    a.formwork_directions.emplace_back(0.0, 0.0, -1.0);
    g.max_concavity = std::max(g.max_concavity, inf.concavity);
  }
  if (a.supports.empty()) throw InvalidInput("no block is supported: nothing can stand");
  if (a.blocks.empty()) throw InvalidInput("every block rests on a support: nothing to simulate");
  const Eigen::Vector2d lo = t.points.leftCols<2>().colwise().minCoeff(), hi = t.points.leftCols<2>().colwise().maxCoeff();
  a.span_m = (hi - lo).maxCoeff();
  a.characteristic_length_m = 0.5 * a.span_m;
  double best = -1;
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    const Eigen::Vector2d c = t.info[size_t(g.tessellation_block[b])].mass.centroid.head<2>();
    double dmin = INFINITY;
    for (Eigen::Index p = 0; p < t.points.rows(); ++p)
      if (t.point_supported[size_t(p)]) dmin = std::min(dmin, (t.points.row(p).head<2>().transpose() - c).norm());
    if (dmin > best) best = dmin, a.load_block = static_cast<int>(b);
  }
  return g;
}

}  // namespace masonry::sim
