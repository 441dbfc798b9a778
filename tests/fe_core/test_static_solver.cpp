// Global solves: homogeneous closed forms, rigid-body motion, a patch test on a distorted
// mesh, Newton's quadratic convergence, and mesh convergence of a non-homogeneous problem.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fe_core/mesh.hpp"
#include "fe_core/mixed_element.hpp"
#include "fe_core/static_solver.hpp"
#include "fe_fixtures.hpp"

using namespace elbow::fe;
using namespace elbow::fe::fixtures;

namespace {

// Closed form of the uniaxial, laterally free, incompressible Cauchy stress along the fibre
// of muscle tissue stretched by L (docs/model.md §3–4): Mooney–Rivlin at L, and (1 − s) times
// Markert + α S_max f at the fibre stretch λ = λ_s L (σ = λ dΨ/dλ through the chain rule).
double uniaxial_sigma_closed_form(const MuscleParams& m, double alpha, double L) {
  const double iso = 2.0 * (L * L - 1.0 / L) * (m.c1_M_MPa + m.c2_M_MPa / L);
  const double lambda = m.fibre_slack_M * L, w = 1.0 - m.connective_share_M;
  const double pas = lambda >= 1.0 ? m.c3_M_MPa * (std::pow(lambda, m.c4_M) - 1.0) : 0.0;
  const bool asc = lambda <= m.lambda_opt;
  const double x = std::abs((lambda / m.lambda_opt - 1.0) / (asc ? m.dW_asc : m.dW_desc));
  const double act = m.S_max_MPa * std::exp(-std::pow(x, asc ? m.nu_asc : m.nu_desc));
  return iso + w * (pas + alpha * act);
}

double max_abs_J_error(const StaticSolver& solver) {
  double err = 0.0;
  const Mesh& mesh = solver.mesh();
  for (int e = 0; e < mesh.n_elements(); ++e) {
    Mat27x3 x;
    for (int a = 0; a < 27; ++a) x.row(a) = solver.node_position(mesh.elements[e][a]).transpose();
    const ElementPointValues v = element_point_values(solver.law(), mesh.tissue[e], mesh.element_coordinates(e), x);
    for (double J : v.J) err = std::max(err, std::abs(J - 1.0));
  }
  return err;
}

// Direct solves, a fresh LU each iteration: what a test of the discretisation or of the
// tangent sees is then not blurred by the default inexact Krylov steps.
NewtonOptions exact_linear_solves() {
  NewtonOptions o;
  o.reuse_factorization = false;
  return o;
}

}  // namespace

// A pure-muscle block stretched along its fibres with symmetry conditions on three faces:
// the reaction equals σ(λ)·A_current, and J = 1 at every Gauss point. With taut fibres
// (λ_s = 1) this is docs/model.md §3's law itself; with slack fibres and connective tissue, §4's.
TEST(StaticSolver, HomogeneousUniaxialStretchMatchesClosedForm) {
  const Vec3 size(5.0, 4.0, 10.0);
  MuscleParams slack = MuscleParams::biceps();
  slack.fibre_slack_M = 0.9;
  slack.connective_share_M = 0.3;
  for (const MuscleParams& params : {MuscleParams::biceps(), MuscleParams::triceps(), slack}) {
    for (double lambda : {0.85, 1.2, 1.35, 1.5}) {
      const double alpha = 0.7;
      Mesh mesh = box_mesh(size, {1, 1, 2});
      const std::vector<int> top = mesh.face_nodes(GridFace::zeta_max);
      // The check is of the discretisation, to round-off (StaticSolver.InexactKrylovSteps…).
      StaticSolver solver(mesh, roller_supports(mesh), MuscleLaw(params, 0.0), exact_linear_solves());
      const PathReport rep = solver.solve_path(roller_stretch_load(params, lambda, alpha), 0.0, 1.0);
      ASSERT_TRUE(rep.converged) << rep.failure;
      const double area_current = size[0] * size[1] / lambda;
      const double expected = uniaxial_sigma_closed_form(params, alpha, lambda) * area_current;
      const double force = solver.reaction_N(top)[2];
      EXPECT_NEAR(force / expected, 1.0, 1e-8) << "lambda " << lambda << " force " << force;
      EXPECT_LT(max_abs_J_error(solver), 1e-10);
    }
  }
}

// A rigid rotation and translation of the whole boundary: interior nodes follow it
// exactly and every reaction vanishes (passive, no pre-stretch: the rest state is stress-free).
TEST(StaticSolver, RigidBodyMotionGivesZeroStress) {
  Mesh mesh = box_mesh(Vec3(6, 6, 6), {2, 2, 2});
  const std::vector<int> boundary = boundary_nodes(mesh);
  const MuscleLaw law(MuscleParams::triceps(), 0.0);
  StaticSolver solver(mesh, {{boundary}}, law, {}, {0});
  const Vec3 axis(1, 2, 3), pivot(1, -2, 0.5), shift(3, -1, 2);
  const double angle = 70.0 * M_PI / 180.0;
  const LoadFunction load = [&](double s) { return Load{{rigid_motion(axis, s * angle, pivot, s * shift)}, law}; };
  const PathReport rep = solver.solve_path(load, 0.0, 1.0);
  ASSERT_TRUE(rep.converged) << rep.failure;
  const PositionMap rigid = rigid_motion(axis, angle, pivot, shift);
  double err = 0.0;
  for (int n = 0; n < solver.mesh().n_nodes(); ++n) err = std::max(err, (solver.node_position(n) - rigid(mesh.X[n])).norm());
  EXPECT_LT(err, 1e-9);
  EXPECT_LT(solver.reaction_N(boundary).norm(), 1e-9);
  EXPECT_LT(solver.residual().head(3 * mesh.n_nodes()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(solver.state().tail(mesh.n_pressure_nodes).cwiseAbs().maxCoeff(), 1e-9);
}

// Patch test: a homogeneous deformation prescribed on the boundary of a mesh whose interior
// nodes are randomly displaced is reproduced exactly inside, with a uniform pressure.
TEST(StaticSolver, PatchTestOnDistortedMesh) {
  Mesh mesh = box_mesh(Vec3(6, 6, 6), {3, 3, 3});
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-0.25, 0.25);  // element size 2 mm, nodes 1 mm apart
  const std::vector<int> boundary = boundary_nodes(mesh);
  for (int n = 0; n < mesh.n_nodes(); ++n)
    if (!std::binary_search(boundary.begin(), boundary.end(), n)) mesh.X[n] += Vec3(u(rng), u(rng), u(rng));
  set_uniform_fibres(mesh, Vec3(1, 1, 2));
  MuscleParams params = MuscleParams::biceps();
  params.fibre_slack_M = 1.05;
  const MuscleLaw law(params, 0.6);
  Mat3 F0;
  F0 << 1.2, 0.1, 0.0, 0.0, 1.0, 0.15, 0.05, 0.0, 1.0;
  F0 /= std::cbrt(F0.determinant());  // isochoric
  const double p0 = 0.02;
  Eigen::VectorXd U0 = Eigen::VectorXd::Zero(3 * mesh.n_nodes() + mesh.n_pressure_nodes);
  U0[3 * mesh.n_nodes()] = p0;  // the held pressure node
  StaticSolver solver(mesh, {{boundary}}, law, {}, {0});
  solver.set_state(U0);
  const LoadFunction load = [&](double s) {
    const Mat3 Fs = Mat3::Identity() + s * (F0 - Mat3::Identity());
    return Load{{[Fs](const Vec3& X) { return Vec3(Fs * X); }}, law};
  };
  // Start from a state with the pressure held at p0 in equilibrium: it is not stress-free,
  // so the path is solved from s = 0 first.
  ASSERT_TRUE(solver.solve_path(load, 0.0, 0.0).converged);
  const PathReport rep = solver.solve_path(load, 0.0, 1.0);
  ASSERT_TRUE(rep.converged) << rep.failure;
  double err = 0.0;
  for (int n = 0; n < mesh.n_nodes(); ++n) err = std::max(err, (solver.node_position(n) - F0 * mesh.X[n]).norm());
  EXPECT_LT(err, 1e-9);
  const Eigen::VectorXd p = solver.state().tail(mesh.n_pressure_nodes);
  EXPECT_LT((p.array() - p0).abs().maxCoeff(), 1e-9);
  EXPECT_LT(max_abs_J_error(solver), 1e-10);
}

namespace {

// A block on frictionless supports (rollers on x = 0, y = 0, z = 0 and on the top face,
// which is pulled up by 25 %), fibres inclined by 30° in the x–z plane, activation ramped
// with the load. The inclined fibres want to shear the block, the rollers forbid it: a
// non-homogeneous finite-strain state without the corner singularities of clamped faces.
struct ShearResult {
  Vec3 top_reaction_N;
  Vec3 corner_position_mm;  // the free corner (x = L_x, y = L_y, z = L_z)
  PathReport report;
};

ShearResult solve_sheared_block(int refinement, const NewtonOptions& options = {}) {
  Mesh mesh = box_mesh(Vec3(10, 10, 20), {refinement, refinement, 2 * refinement});
  set_uniform_fibres(mesh, Vec3(std::sin(M_PI / 6), 0, std::cos(M_PI / 6)));
  const std::vector<int> top = mesh.face_nodes(GridFace::zeta_max);
  const int corner = mesh.node(2 * refinement, 2 * refinement, 4 * refinement);
  const MuscleParams params = MuscleParams::biceps();
  StaticSolver solver(mesh, roller_supports(mesh), MuscleLaw(params, 0.0), options);
  ShearResult r;
  r.report = solver.solve_path(roller_stretch_load(params, 1.25, 0.5), 0.0, 1.0);
  r.top_reaction_N = solver.reaction_N(top);
  r.corner_position_mm = solver.node_position(corner);
  return r;
}

}  // namespace

// The consistent tangent, seen through Newton's order of convergence (with exact linear
// solves; the default inexact Krylov steps turn the last step linear, see the next test).
TEST(StaticSolver, NewtonConvergesQuadratically) {
  const ShearResult r = solve_sheared_block(2, exact_linear_solves());
  ASSERT_TRUE(r.report.converged) << r.report.failure;
  const std::vector<double>& h = r.report.last.residual_history;
  // Observed order q_k = log(r_{k+1}/r_k) / log(r_k/r_{k−1}) in the terminal phase (r_k below
  // 1 % of the first residual, r_{k+1} above round-off): every such pair must be quadratic,
  // and there must be at least two, so one lucky drop cannot pass for quadratic convergence.
  int n_pairs = 0;
  for (std::size_t k = 1; k + 1 < h.size(); ++k) {
    if (h[k] >= 1e-2 * h[0] || h[k + 1] < 1e-12 * h[0]) continue;
    const double order = std::log(h[k + 1] / h[k]) / std::log(h[k] / h[k - 1]);
    EXPECT_GT(order, 1.8) << "k = " << k << ", residuals: " << ::testing::PrintToString(h);
    ++n_pairs;
  }
  EXPECT_GE(n_pairs, 2) << "residuals: " << ::testing::PrintToString(h);
  // And the final residual is far below the first.
  EXPECT_LT(h.back(), 1e-9 * h.front());
}

// The default Newton stops GMRES (around old LU factors) at 1e-4 of the residual: it must
// reach the same state as exact linear solves, within the residual tolerance, in at most
// one Newton iteration more per load step, and with fewer factorisations.
TEST(StaticSolver, InexactKrylovStepsCostNoAccuracy) {
  const ShearResult exact = solve_sheared_block(2, exact_linear_solves());
  const ShearResult inexact = solve_sheared_block(2);
  ASSERT_TRUE(exact.report.converged && inexact.report.converged);
  EXPECT_EQ(NewtonOptions{}.krylov_rel_tol, 1e-4);
  EXPECT_EQ(inexact.report.n_steps, exact.report.n_steps);
  EXPECT_LE(inexact.report.newton_iterations, exact.report.newton_iterations + inexact.report.n_steps);
  EXPECT_LT(inexact.report.n_factorizations, exact.report.n_factorizations);  // GMRES did replace some
  EXPECT_LT((inexact.top_reaction_N - exact.top_reaction_N).norm(), 1e-6);  // N; the residual tolerance is 1e-7 N + …
  EXPECT_LT((inexact.corner_position_mm - exact.corner_position_mm).norm(), 1e-6);  // mm, tol_update_mm
}

TEST(StaticSolver, NonHomogeneousShearConvergesUnderMeshRefinement) {
  const ShearResult r1 = solve_sheared_block(1), r2 = solve_sheared_block(2), r3 = solve_sheared_block(3),
                    r4 = solve_sheared_block(4);
  ASSERT_TRUE(r1.report.converged && r2.report.converged && r3.report.converged && r4.report.converged);
  // The free corner's position: successive differences must shrink (Q2 is higher order).
  const double c12 = (r1.corner_position_mm - r2.corner_position_mm).norm();
  const double c24 = (r2.corner_position_mm - r4.corner_position_mm).norm();
  // The pulling force along z on the top face (x/y of its edge nodes are roller reactions).
  const double f1 = r1.top_reaction_N[2], f2 = r2.top_reaction_N[2], f4 = r4.top_reaction_N[2];
  std::printf("inclined-fibre block: top force %.6f / %.6f / %.6f N; free corner (%.5f, %.5f) -> (%.5f, %.5f) -> "
              "(%.5f, %.5f) mm; corner differences %.3e, %.3e\n",
              f1, f2, f4, r1.corner_position_mm[0], r1.corner_position_mm[1], r2.corner_position_mm[0],
              r2.corner_position_mm[1], r4.corner_position_mm[0], r4.corner_position_mm[1], c12, c24);
  EXPECT_LT(c24, 0.5 * c12);
  EXPECT_LT(std::abs(f2 - f4) / f4, 1e-2);
  // The force is an integral quantity, converging where the corner (an edge singularity of
  // the roller/free-face junction) need not be monotone: from h = 1/2 on, the successive
  // differences shrink and the error against the finest mesh drops (f1 → f2 is pre-asymptotic).
  const double f3 = r3.top_reaction_N[2];
  std::printf("inclined-fibre block: top force on 3 elements across %.6f N\n", f3);
  EXPECT_LT(std::abs(f4 - f3), 0.6 * std::abs(f3 - f2));
  EXPECT_LT(std::abs(f3 - f4), 0.5 * std::abs(f2 - f4));
  // The state is genuinely non-homogeneous: the corner moved inwards by more than the
  // differences between meshes, and unequally in x and y (the fibres lean along x).
  const Vec3 corner_ref(10, 10, 20);
  const Vec3 shift = r4.corner_position_mm - corner_ref;
  EXPECT_GT(std::abs(shift[0] - shift[1]), 20 * c24);
  EXPECT_GT(f4, 1.0);
}

// A path that cannot converge (no Newton iterations allowed) is reported as failed and
// leaves the last converged state, with its residual, in the solver: for a load path and
// for a single solve at fixed load.
TEST(StaticSolver, FailedPathKeepsLastConvergedState) {
  Mesh mesh = box_mesh(Vec3(5, 4, 10), {1, 1, 2});
  const std::vector<int> top = mesh.face_nodes(GridFace::zeta_max);
  const MuscleParams params = MuscleParams::biceps();
  StaticSolver solver(mesh, roller_supports(mesh), MuscleLaw(params, 0.0));
  const LoadFunction load = roller_stretch_load(params, 1.6, 1.0);  // s = 1/3: stretch 1.2
  ASSERT_TRUE(solver.solve_path(load, 0.0, 1.0 / 3.0).converged);
  const Eigen::VectorXd U_converged = solver.state();
  const Vec3 reaction_converged = solver.reaction_N(top);
  const double alpha_converged = solver.law().alpha();
  ASSERT_GT(reaction_converged[2], 1.0);

  solver.options().max_iterations = 0;
  solver.options().max_cutbacks = 2;
  const PathReport path = solver.solve_path(load, 1.0 / 3.0, 1.0);
  EXPECT_FALSE(path.converged);
  EXPECT_FALSE(path.last.converged);
  EXPECT_FALSE(path.failure.empty());
  EXPECT_EQ(path.n_steps, 0);
  EXPECT_EQ(path.n_cutbacks, 3);
  EXPECT_EQ(path.s_reached, 1.0 / 3.0);
  EXPECT_EQ((solver.state() - U_converged).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(solver.law().alpha(), alpha_converged);
  EXPECT_NEAR((solver.reaction_N(top) - reaction_converged).norm(), 0.0, 1e-12 * reaction_converged.norm());

  const PathReport fixed = solver.solve_path(load, 1.0, 1.0);
  EXPECT_FALSE(fixed.converged);
  EXPECT_FALSE(fixed.last.converged);
  EXPECT_EQ((solver.state() - U_converged).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(solver.law().alpha(), alpha_converged);
  EXPECT_NEAR((solver.reaction_N(top) - reaction_converged).norm(), 0.0, 1e-12 * reaction_converged.norm());
}

// A state handed to another solver (a warm start) brings its reactions with it.
TEST(StaticSolver, SetStateRefreshesReactions) {
  Mesh mesh = box_mesh(Vec3(5, 4, 10), {1, 1, 2});
  const std::vector<int> top = mesh.face_nodes(GridFace::zeta_max);
  const MuscleParams params = MuscleParams::biceps();
  StaticSolver solved(mesh, roller_supports(mesh), MuscleLaw(params, 0.0));
  ASSERT_TRUE(solved.solve_path(roller_stretch_load(params, 1.3, 1.0), 0.0, 1.0).converged);
  StaticSolver fresh(mesh, roller_supports(mesh), solved.law());
  fresh.set_state(solved.state());
  const Vec3 expected = solved.reaction_N(top);
  ASSERT_GT(expected[2], 1.0);
  EXPECT_LT((fresh.reaction_N(top) - expected).norm(), 1e-12 * expected.norm());
}

// The tangent predictor is Newton's first step with the boundary increment (K_fc ΔU_c) and
// the load's change of the law included: the first residual of a step of size ds is O(ds²)
// with it and O(ds) without it.
TEST(StaticSolver, TangentPredictorIsSecondOrderInTheStep) {
  Mesh mesh = box_mesh(Vec3(10, 10, 20), {1, 1, 2});
  set_uniform_fibres(mesh, Vec3(std::sin(M_PI / 6), 0, std::cos(M_PI / 6)));  // non-homogeneous
  const MuscleParams params = MuscleParams::biceps();
  const LoadFunction load = roller_stretch_load(params, 1.25, 0.5);
  StaticSolver solver(mesh, roller_supports(mesh), MuscleLaw(params, 0.0));
  ASSERT_TRUE(solver.solve_path(load, 0.0, 0.5).converged);
  const Eigen::VectorXd U_half = solver.state();
  const auto first_residual = [&](double ds, bool predictor) {
    solver.options().tangent_predictor = predictor;
    solver.set_state(U_half);
    const PathReport rep = solver.solve_path(load, 0.5, 0.5 + ds);
    EXPECT_TRUE(rep.converged) << rep.failure;
    EXPECT_EQ(rep.n_steps, 1);
    return rep.last.residual_history.front();
  };
  const double with_2 = first_residual(0.02, true), with_1 = first_residual(0.01, true);
  const double plain_2 = first_residual(0.02, false), plain_1 = first_residual(0.01, false);
  const double order_with = std::log2(with_2 / with_1), order_plain = std::log2(plain_2 / plain_1);
  EXPECT_GT(order_with, 1.8) << with_2 << " " << with_1;
  EXPECT_LT(order_plain, 1.2) << plain_2 << " " << plain_1;
  EXPECT_LT(with_1, 0.05 * plain_1);
}
