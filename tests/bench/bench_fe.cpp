// FE core benchmarks on a 3×3×16-element hex27 swept muscle-like body (spindle-shaped,
// 120 mm long): assembly, one factorisation + solve, and a full Newton solve to 30 %
// fibre stretch at α = 1. Counters report DoFs, non-zeros and Newton iterations.
#include <cmath>

#include <benchmark/benchmark.h>

#include "fe_core/assembly.hpp"
#include "fe_core/bone.hpp"
#include "fe_core/contact.hpp"
#include "fe_core/sparse_solver.hpp"
#include "fe_core/static_solver.hpp"

using namespace elbow::fe;

namespace {

Mesh muscle_body() {
  SweptBodySpec spec;
  spec.centreline = [](double s) { return Vec3(0.0, 4.0 * std::sin(M_PI * s), 120.0 * s); };
  spec.half_axes_mm = [](double s) {
    const double bulge = std::sin(M_PI * s);
    return Eigen::Vector2d(4.0 + 14.0 * bulge, 3.0 + 10.0 * bulge);
  };
  spec.n_cells = {3, 3, 16};
  Mesh mesh = swept_mesh(spec);
  // Tendon at both ends, a transition zone, muscle belly (docs/model.md §6).
  for (int e3 = 0; e3 < 16; ++e3) {
    const double g = e3 < 2 || e3 > 13 ? 0.0 : (e3 < 4 || e3 > 11 ? 0.5 : 1.0);
    for (int e2 = 0; e2 < 3; ++e2)
      for (int e1 = 0; e1 < 3; ++e1) mesh.tissue[mesh.element(e1, e2, e3)].set_uniform(g, 0);
  }
  return mesh;
}

struct Body {
  Mesh mesh = muscle_body();
  std::vector<DirichletSet> sets{{mesh.face_nodes(GridFace::zeta_min)}, {mesh.face_nodes(GridFace::zeta_max)}};
};

LoadFunction stretch_load(double stretch, double alpha) {
  return [=](double s) {
    return Load{{identity_map(), rigid_motion(Vec3(1, 0, 0), 0.0, Vec3::Zero(), Vec3(0, 0, s * (stretch - 1.0) * 120.0))},
                MuscleLaw(MuscleParams::biceps(), s * alpha)};
  };
}

// The body at 5 % stretch, α = 1, with its own assembler: the state the kernels are timed at.
struct StretchedBody {
  Body b;
  StaticSolver solver{b.mesh, b.sets, MuscleLaw(MuscleParams::biceps(), 1.0)};
  Assembler assembler{solver.mesh(), solver.dofs()};
  Eigen::VectorXd R;
  StretchedBody() { solver.apply_load(stretch_load(1.05, 1.0)(1.0)); }
  void assemble(bool want_K) { assembler.assemble(solver.law(), solver.state(), R, want_K); }
};

void BM_Assembly(benchmark::State& state) {
  StretchedBody body;
  for (auto _ : state) {
    body.assemble(true);
    benchmark::DoNotOptimize(body.R.data());
  }
  state.counters["dofs"] = body.solver.dofs().n_free();
  state.counters["nonzeros"] = body.assembler.n_nonzeros();
  state.counters["elements"] = body.solver.mesh().n_elements();
}
BENCHMARK(BM_Assembly)->Unit(benchmark::kMillisecond);

// Residual only: what each line-search trial costs.
void BM_ResidualAssembly(benchmark::State& state) {
  StretchedBody body;
  for (auto _ : state) {
    body.assemble(false);
    benchmark::DoNotOptimize(body.R.data());
  }
}
BENCHMARK(BM_ResidualAssembly)->Unit(benchmark::kMillisecond);

// The same assembly plus the 192 lateral faces against a plane that cuts into the belly.
void BM_AssemblyWithContact(benchmark::State& state) {
  StretchedBody body;
  const StaticSolver& solver = body.solver;
  Assembler& assembler = body.assembler;
  const PlaneBone plane(Vec3(0, 8, 0), Vec3(0, -1, 0));
  ContactSet contact{&plane, {10.0, 0.0}, {}};
  for (GridFace g : {GridFace::xi_min, GridFace::xi_max, GridFace::eta_min, GridFace::eta_max})
    for (const BoundaryFace& f : grid_boundary_faces(solver.mesh(), g)) contact.faces.push_back(f);
  assembler.set_contact(&contact);
  Eigen::VectorXd R;
  AssemblyStatus status;
  for (auto _ : state) {
    status = assembler.assemble(solver.law(), solver.state(), R, true);
    benchmark::DoNotOptimize(R.data());
  }
  state.counters["faces"] = double(contact.faces.size());
  state.counters["active_points"] = status.contact.n_active_points;
}
BENCHMARK(BM_AssemblyWithContact)->Unit(benchmark::kMillisecond);

// One 9-node face, all points penetrating the humerus' posterior fillet, with tangent.
void BM_ContactFaceHumerus(benchmark::State& state) {
  const HumerusBone humerus{HumerusParams{}};
  FaceCoordinates X;
  for (int q = 0; q < 3; ++q)
    for (int p = 0; p < 3; ++p) X.row(p + 3 * q) << 2.0 * (p - 1), -9.3, 11.0 + 2.0 * (q - 1);
  FaceVector R;
  FaceMatrix K;
  for (auto _ : state) {
    const FaceContactResult r = contact_face(humerus, {10.0, 0.0}, X, X, R, &K);
    benchmark::DoNotOptimize(K.data());
    benchmark::DoNotOptimize(r.n_active);
  }
}
BENCHMARK(BM_ContactFaceHumerus)->Unit(benchmark::kMicrosecond);

void BM_FactorizeAndSolve(benchmark::State& state) {
  StretchedBody body;
  body.assemble(true);
  SparseLuSolver lu;
  lu.analyze(body.assembler.matrix());
  const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(body.solver.dofs().n_free());
  for (auto _ : state) {
    lu.factorize(body.assembler.matrix());
    Eigen::VectorXd x = lu.solve(rhs);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["dofs"] = body.solver.dofs().n_free();
}
BENCHMARK(BM_FactorizeAndSolve)->Unit(benchmark::kMillisecond);

// Forward/back substitution alone with an existing factorisation (the cost of reusing it).
void BM_SolveWithFactorization(benchmark::State& state) {
  StretchedBody body;
  const StaticSolver& solver = body.solver;
  Assembler& assembler = body.assembler;
  Eigen::VectorXd R;
  assembler.assemble(solver.law(), solver.state(), R, true);
  SparseLuSolver lu;
  lu.factorize(assembler.matrix());
  const Eigen::VectorXd rhs = Eigen::VectorXd::Ones(solver.dofs().n_free());
  for (auto _ : state) {
    Eigen::VectorXd x = lu.solve(rhs);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_SolveWithFactorization)->Unit(benchmark::kMillisecond);

// Cold solve from the stress-free reference to 30 % stretch at α = 1 (adaptive steps).
void BM_NewtonTo30PercentStretch(benchmark::State& state) {
  Body b;
  PathReport rep;
  for (auto _ : state) {
    StaticSolver solver(b.mesh, b.sets, MuscleLaw(MuscleParams::biceps(), 0.0));
    rep = solver.solve_path(stretch_load(1.3, 1.0), 0.0, 1.0);
    if (!rep.converged) state.SkipWithError(rep.failure.c_str());
  }
  state.counters["load_steps"] = rep.n_steps;
  state.counters["newton_iterations"] = rep.newton_iterations;
  state.counters["factorizations"] = rep.n_factorizations;
  state.counters["cutbacks"] = rep.n_cutbacks;
}
BENCHMARK(BM_NewtonTo30PercentStretch)->Unit(benchmark::kMillisecond)->Iterations(2);

// Warm start: from the converged state at 29 % to 30 % stretch (one small continuation step).
void BM_WarmStep(benchmark::State& state) {
  Body b;
  StaticSolver solver(b.mesh, b.sets, MuscleLaw(MuscleParams::biceps(), 0.0));
  const auto near = [](double s) { return stretch_load(1.29 + 0.01 * s, 1.0)(1.0); };
  if (!solver.solve_path(stretch_load(1.29, 1.0), 0.0, 1.0).converged) state.SkipWithError("setup failed");
  const Eigen::VectorXd U0 = solver.state();
  PathReport rep;
  for (auto _ : state) {
    solver.set_state(U0);
    solver.apply_load(near(0.0));
    rep = solver.solve_path(near, 0.0, 1.0);
    if (!rep.converged) state.SkipWithError(rep.failure.c_str());
  }
  state.counters["newton_iterations"] = rep.newton_iterations;
  state.counters["factorizations"] = rep.n_factorizations;
}
BENCHMARK(BM_WarmStep)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
