// Thrust-network engine benchmarks: least-squares diagrams on compas_tna's grids (the peer's
// speed anchor), the vertical solve, and the best fit of a ~1,400-edge diagram toward a target
// that is not self-supporting. Counters carry the accuracy reached, so speed is read against error.
#include <benchmark/benchmark.h>

#include "generator/tna/best_fit.h"
#include "generator/tna/form_diagram.h"
#include "generator/tna/loads.h"
#include "generator/tna/metrics.h"
#include "generator/tna/reciprocal.h"
#include "generator/tna/vertical.h"
#include "generator/io/targets.h"
#include "generator/io/form_svg.h"

using namespace masonry::gen;

namespace {

struct Peer {
  FormDiagram form;
  TnaTopology topo;
};

const Peer& grid(int n) {
  static std::map<int, Peer> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    Peer p;
    p.form = read_form_diagram_json(std::string(MASONRY_TEST_DATA_DIR) + "/peer-cases/compas_tna_grid" +
                                    std::to_string(n) + ".json");
    p.topo = prepare_form_diagram(p.form, "grid");
    it = cache.emplace(n, std::move(p)).first;
  }
  return it->second;
}

void lsd(benchmark::State& st, ReciprocalOptions::Method method, int anderson) {
  const Peer& p = grid(static_cast<int>(st.range(0)));
  ReciprocalOptions o;
  o.method = method;
  o.anderson_depth = anderson;
  o.move_form = false;  // the peer's protocol: form fixed, force diagram parallelised
  o.max_iterations = 20000;
  ReciprocalResult r;
  for (auto _ : st) {
    const Eigen::MatrixX2d U0 = initial_dual(p.form, p.topo);  // rotated barycentric dual
    r = least_squares_diagrams(p.form, p.topo, U0, o);
    benchmark::DoNotOptimize(r.dual.data());
  }
  st.counters["edges"] = static_cast<double>(p.topo.edges.size());
  st.counters["iterations"] = r.iterations;
  st.counters["solves"] = r.solves;
  st.counters["max_angle_deg"] = r.max_angle_deg;
  st.counters["converged"] = r.converged;
}

void BM_LsdDirect(benchmark::State& st) { lsd(st, ReciprocalOptions::Method::Direct, 0); }
void BM_LsdPaper(benchmark::State& st) { lsd(st, ReciprocalOptions::Method::Paper, 0); }
void BM_LsdPaperAnderson(benchmark::State& st) { lsd(st, ReciprocalOptions::Method::Paper, 5); }

BENCHMARK(BM_LsdDirect)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LsdPaperAnderson)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LsdPaper)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

// Vertical equilibrium: numeric factorization + solve (symbolic analysis once), grid80 (12,960 edges).
void BM_VerticalSolve(benchmark::State& st) {
  const Peer& p = grid(static_cast<int>(st.range(0)));
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(p.topo.edges.size()));
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(p.form.vertices.rows());
  const Eigen::VectorXd load = vertex_loads(p.form, z0, LoadModel::Projected, 1.0);
  VerticalSolver solver(p.topo);
  Eigen::VectorXd z;
  for (auto _ : st) {
    solver.factorize(w);
    z = solver.solve(load, z0);
    benchmark::DoNotOptimize(z.data());
  }
  st.counters["edges"] = static_cast<double>(p.topo.edges.size());
  // vertical residual of Eq. 14 (horizontal balance is not asked of an arbitrary w)
  double worst = 0.0;
  for (int v : p.topo.unsupported) {
    double s = 0.0;
    for (int e : p.topo.vertex_edges[v]) {
      const int o = p.topo.edges[e][0] == v ? p.topo.edges[e][1] : p.topo.edges[e][0];
      s += w[e] * (z[v] - z[o]);
    }
    worst = std::max(worst, std::abs(s - load[v]) / load.maxCoeff());
  }
  st.counters["vertical_residual"] = worst;
}
BENCHMARK(BM_VerticalSolve)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);

// Best fit of a 27x27 grid (1,404 unsupported edges) toward the default scene's freeform
// target (not self-supporting: a bump and a dip), surface loads.
void BM_BestFit(benchmark::State& st) {
  Domain d;
  d.outer = {{-1.5, -1}, {1.5, -1}, {1.5, 1}, {-1.5, 1}};
  FormDiagram f = make_grid_form_diagram(d, 27, 27, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const auto H = make_expression_field(
      "0.9*(1 - (x/1.5)^2)*(1 - (y/1.0)^2) + 0.12*exp(-8*((x-0.6)^2 + y^2)) - 0.10*exp(-8*((x+0.6)^2 + y^2))");
  for (int v = 0; v < f.vertices.rows(); ++v)
    if (f.supported[v]) f.support_z[v] = H->height(f.vertices(v, 0), f.vertices(v, 1));
  const TnaTopology t = prepare_form_diagram(f, "bench");
  BestFitOptions o;
  o.max_iterations = static_cast<int>(st.range(0));
  ThrustNetwork net;
  for (auto _ : st) {
    net = fit_thrust_network(f, t, *H, o);
    benchmark::DoNotOptimize(net.z.data());
  }
  const double diag = bounding_box_diagonal(net.form, net.z);
  st.counters["edges"] = static_cast<double>(t.edges.size());
  st.counters["iterations"] = net.iterations;
  st.counters["err"] = max_relative_residual(net.form, net.z, net.w, net.loads, t);
  st.counters["max_height_error"] = (net.z - H->heights(net.form)).cwiseAbs().maxCoeff() / diag;
  st.counters["energy_ratio"] = net.final_energy / net.initial_energy;
}
BENCHMARK(BM_BestFit)->Arg(100)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
