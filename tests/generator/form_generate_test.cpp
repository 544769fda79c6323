// Structurally-informed form diagrams (paper §4): domain mesh, heuristics, cross field,
// field-aligned remeshing. Oracles: Poincaré–Hopf, analytic singularity counts, analytic
// curvature directions and crease positions, planarity of the output graph.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "masonry/generator/errors.h"
#include "masonry/generator/form_generate.h"

using namespace masonry::gen;

namespace {

Domain square(double s = 1.0) { return {{{-s, -s}, {s, -s}, {s, s}, {-s, s}}, {}}; }
Domain disk(int n = 128, double r = 1.0) {
  Domain d;
  for (int i = 0; i < n; ++i) d.outer.emplace_back(r * std::cos(2 * M_PI * i / n), r * std::sin(2 * M_PI * i / n));
  return d;
}
Domain triangle() {
  Domain d;
  for (int i = 0; i < 3; ++i) d.outer.emplace_back(std::cos(M_PI / 2 + 2 * M_PI * i / 3), std::sin(M_PI / 2 + 2 * M_PI * i / 3));
  return d;
}
Domain lshape() { return {{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {}}; }
Domain square_with_hole() {
  Domain d = square(1.0);
  Polygon2 h;
  for (int i = 0; i < 48; ++i) h.emplace_back(0.35 * std::cos(2 * M_PI * i / 48), 0.35 * std::sin(2 * M_PI * i / 48));
  d.holes.push_back(h);
  return d;
}

std::vector<SupportSpec> all_boundary() { return {SupportSpec{SupportSpec::Kind::BoundaryAll, {}}}; }

struct Flat : HeightField {
  double height(double, double) const override { return 0.0; }
};

FormGenerateOptions no_heuristics() {
  FormGenerateOptions o;
  o.flow.creases = o.flow.anticlastic = false;
  return o;
}

void expect_valid(GeneratedForm& g, const std::string& what) {
  FormDiagram f = g.form;
  EXPECT_NO_THROW(prepare_form_diagram(f, what)) << what;
  EXPECT_EQ(g.remesh.metrics.crossings, 0) << what;
  EXPECT_NEAR(double(g.form.vertices.rows()), 500.0, 25.0) << what;
  EXPECT_TRUE(g.field.poincare_hopf_applicable) << what;
  EXPECT_TRUE(g.field.poincare_hopf_holds) << what << ": index sum " << g.field.index_sum_quarters << " expected "
                                           << g.field.expected_index_sum_quarters;
  const auto& m = g.remesh.metrics;
  std::printf("%-18s mesh %5d V  field %2zu cones (sum %+d/4)  E_c %.3g -> E_miq %.3g | Γ+ %d V %d F %.1f%% quads, "
              "irregular %d, align mean %.2f p95 %.2f max %.2f deg, min angle %.1f, attempts %d, %.3f s (mesh %.3f field %.3f remesh %.3f)\n",
              what.c_str(), int(g.mesh.V.rows()), g.field.singularities.size(), g.field.index_sum_quarters,
              g.field.energy_total_complex, g.field.energy_total_miq, m.vertices, m.faces, 100 * m.quad_fraction,
              m.irregular_vertices, m.alignment.mean_deg, m.alignment.p95_deg, m.alignment.max_deg, m.min_corner_angle_deg,
              m.attempts, g.time_total_s, g.time_mesh_s, g.time_field_s, g.time_remesh_s);
}

int cones(const CrossField& f, int q) {
  int n = 0;
  for (const auto& s : f.singularities) n += s.index_quarters == q;
  return n;
}

}  // namespace

TEST(FormGenerate, DiskHasFourPlusQuarterCones) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(disk(), flat, all_boundary(), no_heuristics(), "disk");
  EXPECT_EQ(g.field.singularities.size(), 4u);
  EXPECT_EQ(cones(g.field, 1), 4);
  expect_valid(g, "disk");
}

TEST(FormGenerate, EquilateralTriangleHasOneCone) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(triangle(), flat, all_boundary(), no_heuristics(), "triangle");
  EXPECT_EQ(g.field.singularities.size(), 1u);
  EXPECT_EQ(cones(g.field, 1), 1);
  expect_valid(g, "triangle");
}

TEST(FormGenerate, SquareHasNoConesAndIsAGrid) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(square(), flat, all_boundary(), no_heuristics(), "square");
  EXPECT_EQ(g.field.singularities.size(), 0u);
  expect_valid(g, "square");
  EXPECT_GT(g.remesh.metrics.quad_fraction, 0.95);
  EXPECT_LT(g.remesh.metrics.alignment.max_deg, 1.0);
}

TEST(FormGenerate, LShapeAndHoleSatisfyPoincareHopf) {
  Flat flat;
  GeneratedForm l = generate_form_diagram(lshape(), flat, all_boundary(), no_heuristics(), "L-shape");
  expect_valid(l, "L-shape");
  GeneratedForm h = generate_form_diagram(square_with_hole(), flat, all_boundary(), no_heuristics(), "square+hole");
  expect_valid(h, "square+hole");
}
