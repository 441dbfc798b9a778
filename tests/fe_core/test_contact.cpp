// Muscle–bone contact: boundary-face extraction, the penalty face kernel against central
// differences (residual vs. the penalty energy, tangent vs. the residual, with the
// curvature term), and blocks pressed against a rigid plane and cylinder: contact force
// equal to minus the support reaction, Newton convergence, penalty consistency.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "fe_core/assembly.hpp"
#include "fe_core/bone.hpp"
#include "fe_core/contact.hpp"
#include "common/errors.hpp"
#include "fe_core/mesh.hpp"
#include "fe_core/static_solver.hpp"

using namespace elbow::fe;

namespace {

FaceCoordinates face_coordinates(const Mesh& mesh, const BoundaryFace& f) {
  FaceCoordinates X;
  for (int a = 0; a < n_face_nodes; ++a) X.row(a) = mesh.X[mesh.elements[f.element][f.local_nodes[a]]].transpose();
  return X;
}

// A curved, jittered 9-node face: nodes over [−w, w]² in x–y at height z0 + bulge.
FaceCoordinates curved_face(std::mt19937& rng, double w_mm, double z0_mm, double jitter_mm) {
  std::uniform_real_distribution<double> u(-jitter_mm, jitter_mm);
  FaceCoordinates x;
  for (int q = 0; q < 3; ++q)
    for (int p = 0; p < 3; ++p) {
      const double s = p - 1.0, t = q - 1.0;
      x.row(p + 3 * q) << w_mm * s + u(rng), w_mm * t + u(rng), z0_mm - 0.05 * (s * s + t * t) + u(rng);
    }
  return x;
}

// The bone with its Hessian dropped: what the tangent would be without the curvature term.
struct WithoutCurvature final : RigidBone {
  const RigidBone& bone;
  explicit WithoutCurvature(const RigidBone& b) : bone(b) {}
  SdfSample evaluate(const Vec3& x) const override {
    SdfSample s = bone.evaluate(x);
    s.hess.setZero();
    return s;
  }
};

struct KernelCheck {
  double residual_error, tangent_error, tangent_error_without_curvature;
  int n_active;
};

// Central differences (h = 1e-6 mm) of the energy and of the residual at a face state.
KernelCheck check_kernel(const RigidBone& bone, const ContactPenalty& eps, const FaceCoordinates& X,
                         const FaceCoordinates& x) {
  FaceVector R, Rp, Rm;
  FaceMatrix K, Kflat, dummy;
  const FaceContactResult r = contact_face(bone, eps, X, x, R, &K);
  contact_face(WithoutCurvature(bone), eps, X, x, Rp, &Kflat);
  FaceVector R_fd;
  FaceMatrix K_fd;
  const double h = 1e-6;
  for (int j = 0; j < n_face_dofs; ++j) {
    FaceCoordinates xp = x, xm = x;
    xp(j / 3, j % 3) += h;
    xm(j / 3, j % 3) -= h;
    const double Ep = contact_face(bone, eps, X, xp, Rp, &dummy).energy_Nmm;
    const double Em = contact_face(bone, eps, X, xm, Rm, &dummy).energy_Nmm;
    R_fd[j] = (Ep - Em) / (2 * h);
    K_fd.col(j) = (Rp - Rm) / (2 * h);
  }
  // The resultant: Σ_a R_a = −∫ t dA by the partition of unity.
  Vec3 sum = Vec3::Zero();
  for (int a = 0; a < n_face_nodes; ++a) sum += R.segment<3>(3 * a);
  EXPECT_LT((sum + r.force_N).norm(), 1e-12 * std::max(1.0, r.force_N.norm()));
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  return {(R - R_fd).norm() / R.norm(), (K - K_fd).norm() / K.norm(), (Kflat - K_fd).norm() / K.norm(), r.n_active};
}

// Draws faces until every Gauss point is at least 1e-3 mm from φ = 0 (so the difference
// steps never cross the Heaviside) and the face is partly in contact.
FaceCoordinates partly_penetrating_face(std::mt19937& rng, const RigidBone& bone, const Vec3& shift, const Mat3& rot,
                                        double z0_mm) {
  FaceVector R;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    FaceCoordinates x = curved_face(rng, 2.0, z0_mm, 0.3);
    for (int a = 0; a < n_face_nodes; ++a) x.row(a) = (rot * x.row(a).transpose() + shift).transpose();
    const FaceContactResult r = contact_face(bone, {1.0, 0.0}, x, x, R, nullptr);
    double closest = 1e9;
    for (const Vec3& p : r.x_mm) closest = std::min(closest, std::abs(bone.evaluate(p).phi));
    // Between 2/9 and 7/9 of the points in contact: the zone's edge crosses the face.
    if (closest > 1e-3 && 9 * r.n_active >= 2 * n_face_points && 9 * r.n_active <= 7 * n_face_points) return x;
  }
  ADD_FAILURE() << "no suitable face found";
  return FaceCoordinates::Zero();
}

}  // namespace

TEST(Contact, BoundaryFacesOfBoxAndSweptMeshes) {
  const Mesh box = box_mesh(Vec3(4, 6, 2), {2, 3, 1});
  const std::vector<BoundaryFace> faces = boundary_faces(box);
  EXPECT_EQ(faces.size(), 2u * (2 * 3 + 3 * 1 + 2 * 1));
  // Each face lies on its box side and its (s, t) map points outwards.
  const std::array<Vec3, 6> outward{-Vec3::UnitX(), Vec3::UnitX(), -Vec3::UnitY(),
                                    Vec3::UnitY(),  -Vec3::UnitZ(), Vec3::UnitZ()};
  const std::array<double, 6> side{0, 4, 0, 6, 0, 2};
  for (const BoundaryFace& f : faces) {
    const FaceCoordinates X = face_coordinates(box, f);
    const int axis = f.local_face / 2;
    for (int a = 0; a < n_face_nodes; ++a) EXPECT_NEAR(X(a, axis), side[f.local_face], 1e-12);
    // Face nodes 0, 2, 6 are the corners (s, t) = (−1, −1), (1, −1), (−1, 1).
    const Vec3 n = (X.row(2) - X.row(0)).transpose().cross((X.row(6) - X.row(0)).transpose());
    EXPECT_GT(n.normalized().dot(outward[f.local_face]), 1.0 - 1e-12);
  }
  // The grid filter picks exactly the element faces on one logical side.
  std::set<std::pair<int, int>> all;
  for (const BoundaryFace& f : faces) all.insert({f.element, f.local_face});
  int n_grid = 0;
  for (GridFace g : {GridFace::xi_min, GridFace::xi_max, GridFace::eta_min, GridFace::eta_max, GridFace::zeta_min,
                     GridFace::zeta_max})
    for (const BoundaryFace& f : grid_boundary_faces(box, g)) {
      ++n_grid;
      EXPECT_EQ(f.local_face, int(g));
      EXPECT_TRUE(all.count({f.element, f.local_face}));
    }
  EXPECT_EQ(n_grid, int(faces.size()));

  SweptBodySpec spec;
  spec.centreline = [](double s) { return Vec3(0, 10 * std::sin(s), 100 * s); };
  spec.half_axes_mm = [](double s) { return Eigen::Vector2d(8 + 4 * s, 6); };
  spec.n_cells = {2, 3, 5};
  const Mesh swept = swept_mesh(spec);
  EXPECT_EQ(boundary_faces(swept).size(), 2u * (2 * 3 + 3 * 5 + 2 * 5));
  EXPECT_EQ(grid_boundary_faces(swept, GridFace::eta_max).size(), 2u * 5u);
  const std::vector<BoundaryFace> lateral =
      grid_boundary_faces(swept, {GridFace::xi_min, GridFace::xi_max, GridFace::eta_min, GridFace::eta_max});
  EXPECT_EQ(lateral.size(), 2u * (3 * 5 + 2 * 5));
}

TEST(Contact, FaceKernelMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  const double eps = 50.0;
  const FaceCoordinates X = curved_face(rng, 2.0, 0.0, 0.2);  // a reference face, not flat
  // A face partly inside a cylinder of radius 10 mm (curvature term active).
  const CylinderBone cylinder(Vec3(0, 0, -10), Vec3(1, 0.2, 0), 10.0);
  // A face partly below a tilted plane.
  const PlaneBone plane(Vec3(0, 0, -0.2), Vec3(0.1, -0.2, 1.0));
  // A face in the humerus' posterior shaft–trochlea fillet (normal −y), where the
  // blend's own Hessian terms are active.
  const HumerusBone humerus{HumerusParams{}};
  const Mat3 to_posterior = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();  // +z face normal → −y
  struct Case {
    const char* name;
    const RigidBone& bone;
    FaceCoordinates x;
    bool curved;
  };
  std::vector<Case> cases{
      {"cylinder", cylinder, partly_penetrating_face(rng, cylinder, Vec3::Zero(), Mat3::Identity(), -0.1), true},
      {"plane", plane, partly_penetrating_face(rng, plane, Vec3::Zero(), Mat3::Identity(), -0.2), false},
      {"humerus fillet", humerus, partly_penetrating_face(rng, humerus, Vec3(1.0, 0.0, 11.0), to_posterior, 9.45), true}};
  // δ = 0: docs/model.md §5's law; δ = 0.3 mm: most active points are inside the cubic onset.
  for (const double onset_mm : {0.0, 0.3})
  for (const Case& c : cases) {
    const KernelCheck k = check_kernel(c.bone, {eps, onset_mm}, X, c.x);
    std::printf("contact kernel %-15s onset %.1f mm, active points %d: residual rel. error %.2e, tangent %.2e "
                "(without curvature term %.2e)\n",
                c.name, onset_mm, k.n_active, k.residual_error, k.tangent_error, k.tangent_error_without_curvature);
    if (onset_mm > 0.0) {  // the check must see both branches of the onset law
      FaceVector R;
      const FaceContactResult r = contact_face(c.bone, {eps, onset_mm}, X, c.x, R, nullptr);
      int inside = 0, beyond = 0;
      for (const Vec3& p : r.x_mm) {
        const double g = -c.bone.evaluate(p).phi;
        inside += g > 0.0 && g < onset_mm;
        beyond += g >= onset_mm;
      }
      EXPECT_GT(inside, 0) << c.name;
      EXPECT_GT(beyond, 0) << c.name;
    }
    EXPECT_LT(k.residual_error, 1e-6) << c.name;
    EXPECT_LT(k.tangent_error, 1e-6) << c.name;
    if (c.curved) {
      EXPECT_GT(k.tangent_error_without_curvature, 1e-3) << c.name;
    }
  }
}

TEST(Contact, PenaltyOnsetIsSmoothAndExactPastTheOnset) {
  const double d = 0.1;
  // Past δ the law is docs/model.md §5's τ = g (energy shifted by a constant only).
  for (const double g : {0.1, 0.25, 1.0}) {
    const PenaltyResponse r = penalty_response(g, d), plain = penalty_response(g, 0.0);
    EXPECT_DOUBLE_EQ(r.tau_mm, g);
    EXPECT_DOUBLE_EQ(r.dtau, 1.0);
    EXPECT_DOUBLE_EQ(plain.tau_mm, g);
    EXPECT_NEAR(plain.energy_mm2, 0.5 * g * g, 1e-15);
  }
  // Value and slope vanish at first touch and meet g and 1 at δ (C¹ on both sides).
  EXPECT_EQ(penalty_response(0.0, d).tau_mm, 0.0);
  EXPECT_EQ(penalty_response(0.0, d).dtau, 0.0);
  const double below = d * (1 - 1e-12), above = d * (1 + 1e-12);
  EXPECT_NEAR(penalty_response(below, d).tau_mm, penalty_response(above, d).tau_mm, 1e-12);
  EXPECT_NEAR(penalty_response(below, d).dtau, penalty_response(above, d).dtau, 1e-10);
  EXPECT_NEAR(penalty_response(below, d).energy_mm2, penalty_response(above, d).energy_mm2, 1e-13);  // τ Δg = 2e-14
  // τ = dT/dg and τ' = dτ/dg by central differences inside and across the onset.
  const double h = 1e-7;
  for (const double g : {0.01, 0.05, 0.0999, 0.1, 0.1001, 0.3}) {  // 0.1 = δ: the differences straddle it
    const PenaltyResponse r = penalty_response(g, d), p = penalty_response(g + h, d), m = penalty_response(g - h, d);
    EXPECT_NEAR(r.tau_mm, (p.energy_mm2 - m.energy_mm2) / (2 * h), 1e-8) << g;
    EXPECT_NEAR(r.dtau, (p.tau_mm - m.tau_mm) / (2 * h), 1e-6) << g;
  }
  // Inside the onset the traction is below the plain law's: τ ≤ g.
  for (const double g : {0.02, 0.05, 0.08}) EXPECT_LT(penalty_response(g, d).tau_mm, g);
}

TEST(Contact, NoPenetrationGivesNothing) {
  std::mt19937 rng(2);
  const FaceCoordinates X = curved_face(rng, 2.0, 0.0, 0.2);
  const PlaneBone plane(Vec3(0, 0, -1.0), Vec3::UnitZ());
  FaceVector R;
  FaceMatrix K;
  R.setOnes();
  K.setOnes();
  const FaceContactResult r = contact_face(plane, {100.0, 0.0}, X, X, R, &K);
  EXPECT_EQ(R.norm(), 0.0);
  EXPECT_EQ(K.norm(), 0.0);
  EXPECT_EQ(r.n_active, 0);
  EXPECT_EQ(r.force_N.norm(), 0.0);
  EXPECT_EQ(r.normal_integral_N, 0.0);
}

TEST(Contact, FlatFaceOnPlaneIntegratesPressureExactly) {
  // A 3 × 2 mm face pushed 0.1 mm into a plane: force ε g A along the normal.
  const Mesh box = box_mesh(Vec3(3, 2, 1), {1, 1, 1});
  const BoundaryFace f = grid_boundary_faces(box, GridFace::zeta_min)[0];
  const FaceCoordinates X = face_coordinates(box, f);
  FaceCoordinates x = X;
  x.col(2).array() -= 0.1;
  FaceVector R;
  const FaceContactResult r = contact_face(PlaneBone(Vec3::Zero(), Vec3::UnitZ()), {20.0, 0.0}, X, x, R, nullptr);
  EXPECT_NEAR(r.force_N[2], 20.0 * 0.1 * 6.0, 1e-12);
  EXPECT_NEAR(r.normal_integral_N, 12.0, 1e-12);
  EXPECT_NEAR(r.energy_Nmm, 0.5 * 20.0 * 0.01 * 6.0, 1e-13);
  EXPECT_NEAR(r.max_penetration_mm, 0.1, 1e-14);
  for (double t : r.traction_MPa) EXPECT_NEAR(t, 2.0, 1e-12);
}

TEST(Contact, AContactZoneEndingInsideAFaceIsIntegratedByTheFiveByFiveRule) {
  // Penetration g = 0.1 (x − 1) for x > 1 on the 3 × 2 face z = 0: the zone ends inside the face,
  // where g has a kink. Exactly ε ∫ g dA = 20 · 0.1 · 2 · 2 = 8 N; Gauss–Legendre in x misses it
  // by 1.31 % with 5 points (2.58 % with the element's 3).
  const Mesh box = box_mesh(Vec3(3, 2, 1), {1, 1, 1});
  const BoundaryFace f = grid_boundary_faces(box, GridFace::zeta_min)[0];
  const FaceCoordinates X = face_coordinates(box, f);
  FaceVector R;
  const PlaneBone plane(Vec3(1, 0, 0), Vec3(-0.1, 0, std::sqrt(0.99)));
  const FaceContactResult r = contact_face(plane, {20.0, 0.0}, X, X, R, nullptr);
  EXPECT_NEAR(r.normal_integral_N / 8.0 - 1.0, 0.0131, 5e-4);
  EXPECT_NEAR(r.force_N.norm(), r.normal_integral_N, 1e-12);  // one normal: |∫t| = ∫|t|
  // Every point maps to the face node it is nearest to, each node from points of its own quarter.
  for (int g = 0; g < n_face_points; ++g) {
    const int a = nearest_face_node(g);
    const Vec3 node = X.row(a).transpose();
    for (int b = 0; b < n_face_nodes; ++b)
      EXPECT_LE((r.x_mm[g] - node).norm(), (r.x_mm[g] - X.row(b).transpose()).norm() + 1e-12);
  }
}

TEST(Contact, ContactSetIsValidated) {
  const Mesh box = box_mesh(Vec3(1, 1, 1), {1, 1, 1});
  const PlaneBone plane(Vec3::Zero(), Vec3::UnitZ());
  StaticSolver solver(box, {{box.face_nodes(GridFace::zeta_max)}}, MuscleLaw(MuscleParams::biceps(), 0.0));
  EXPECT_THROW(solver.set_contact({nullptr, {1.0, 0.0}, boundary_faces(box)}), elbow::InputError);
  EXPECT_THROW(solver.set_contact({&plane, {0.0, 0.0}, boundary_faces(box)}), elbow::InputError);
  EXPECT_THROW(solver.set_contact({&plane, {1.0, 0.0}, {make_boundary_face(1, 0)}}), elbow::InputError);
  BoundaryFace bad = make_boundary_face(0, 0);
  std::swap(bad.local_nodes[0], bad.local_nodes[1]);
  EXPECT_THROW(solver.set_contact({&plane, {1.0, 0.0}, {bad}}), elbow::InputError);
  EXPECT_THROW(solver.set_contact({&plane, {1.0, -0.1}, boundary_faces(box)}), elbow::InputError);
  EXPECT_FALSE(solver.contact_enabled());
  solver.set_contact({&plane, {1.0, 0.0}, boundary_faces(box)});
  EXPECT_TRUE(solver.contact_enabled());
}

// The assembled system with contact against central differences of the assembled
// residual: the free–free tangent (the faces' entries scattered into their elements'
// slots) and the predictor's coupling K_fc dU_c, on a block whose clamped bottom nodes
// belong to faces pressed into a cylinder.
TEST(Contact, AssembledTangentAndCouplingMatchFiniteDifferences) {
  const Mesh mesh = box_mesh(Vec3(4, 4, 8), {1, 1, 2});
  std::vector<bool> constrained(3 * mesh.n_nodes() + mesh.n_pressure_nodes, false);
  for (int n : mesh.face_nodes(GridFace::zeta_min))
    for (int d = 0; d < 3; ++d) constrained[3 * n + d] = true;
  const DofMap dofs(mesh, constrained);
  Assembler assembler(mesh, dofs);
  const int nnz_without = assembler.n_nonzeros();
  // Axis along y at x = 4 + 10 − 0.4, z = 2: the x_max side, clamped edge included, is
  // pushed up to 0.4 mm into it.
  const CylinderBone cylinder(Vec3(13.6, 0, 2), Vec3::UnitY(), 10.0);
  const ContactSet contact{&cylinder, {30.0, 0.0}, boundary_faces(mesh)};
  assembler.set_contact(&contact);
  EXPECT_EQ(assembler.n_nonzeros(), nnz_without);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::VectorXd U(dofs.n_dofs());
  for (int i = 0; i < dofs.n_dofs(); ++i) U[i] = i < dofs.n_u_dofs() ? u(rng) : 0.2 * u(rng);
  Eigen::VectorXd dU_c = Eigen::VectorXd::Zero(dofs.n_dofs());
  for (int i = 0; i < dofs.n_u_dofs(); ++i)
    if (dofs.free_index(i) < 0) dU_c[i] = u(rng);
  const MuscleLaw law(MuscleParams::biceps(), 0.3);
  Eigen::VectorXd R, coupling;
  const AssemblyStatus status = assembler.assemble(law, U, R, true, &dU_c, &coupling);
  ASSERT_TRUE(status.valid);
  ASSERT_GT(status.contact.n_active_points, 4);
  const Eigen::MatrixXd K = Eigen::MatrixXd(assembler.matrix());
  // Free rows of the residual, and its central difference along a global direction.
  const auto free_rows = [&](const Eigen::VectorXd& r) {
    Eigen::VectorXd f(dofs.n_free());
    for (int i = 0; i < dofs.n_dofs(); ++i)
      if (dofs.free_index(i) >= 0) f[dofs.free_index(i)] = r[i];
    return f;
  };
  const double h = 1e-6;
  const auto derivative = [&](const Eigen::VectorXd& dir) {
    Eigen::VectorXd Rp, Rm;
    assembler.assemble(law, U + h * dir, Rp, false);
    assembler.assemble(law, U - h * dir, Rm, false);
    return Eigen::VectorXd(free_rows((Rp - Rm) / (2 * h)));
  };
  Eigen::MatrixXd K_fd(dofs.n_free(), dofs.n_free());
  for (int i = 0; i < dofs.n_dofs(); ++i) {
    const int f = dofs.free_index(i);
    if (f < 0) continue;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(dofs.n_dofs());
    e[i] = 1.0;
    K_fd.col(f) = derivative(e);
  }
  const double k_err = (K - K_fd).norm() / K.norm();
  const double c_err = (coupling - derivative(dU_c)).norm() / coupling.norm();
  // Without contact the same state gives a different tangent: the faces really entered.
  assembler.set_contact(nullptr);
  Eigen::VectorXd coupling_without;
  assembler.assemble(law, U, R, true, &dU_c, &coupling_without);
  const double k_contact_share = (K - Eigen::MatrixXd(assembler.matrix())).norm() / K.norm();
  const double c_contact_share = (coupling - coupling_without).norm() / coupling.norm();
  std::printf("assembled tangent with contact (%d active points): rel. error %.2e, coupling %.2e; contact share of "
              "the tangent %.2e, of the coupling %.2e\n",
              status.contact.n_active_points, k_err, c_err, k_contact_share, c_contact_share);
  EXPECT_LT(k_err, 1e-6);
  EXPECT_LT(c_err, 1e-6);
  EXPECT_GT(k_contact_share, 1e-2);
  EXPECT_GT(c_contact_share, 1e-2);
}

namespace {

// A 10 × 10 × 5 mm passive block whose top face is clamped and pushed down by depth_mm
// onto a rigid bone under its bottom face (frictionless contact there, all else free).
struct PressResult {
  PathReport report;
  Vec3 contact_force_N, top_reaction_N;
  double normal_integral_N, max_penetration_mm, free_residual_N;
  int n_active;
};

PressResult press_block(const RigidBone& bone, double eps, double depth_mm, bool contact_on = true) {
  const Mesh mesh = box_mesh(Vec3(10, 10, 5), {2, 2, 1});
  const std::vector<int> top = mesh.face_nodes(GridFace::zeta_max);
  const MuscleLaw law(MuscleParams::biceps(), 0.0);
  NewtonOptions options;
  options.atol_force_N = 1e-11;
  StaticSolver solver(mesh, {{top}}, law, options);
  solver.set_contact({&bone, {eps, 0.0}, grid_boundary_faces(mesh, GridFace::zeta_min)});
  solver.set_contact_enabled(contact_on);
  const LoadFunction load = [&](double s) {
    return Load{{[s, depth_mm](const Vec3& X) { return Vec3(X - s * depth_mm * Vec3::UnitZ()); }}, law};
  };
  PressResult r;
  r.report = solver.solve_path(load, 0.0, 1.0);
  const ContactTotals c = solver.contact_totals();
  r.contact_force_N = solver.contact_force_N();
  r.normal_integral_N = solver.contact_normal_integral_N();
  r.max_penetration_mm = c.max_penetration_mm;
  r.n_active = c.n_active_points;
  r.top_reaction_N = solver.reaction_N(top);
  double res2 = 0.0;
  for (int i = 0; i < solver.dofs().n_u_dofs(); ++i)
    if (solver.dofs().free_index(i) >= 0) res2 += solver.residual()[i] * solver.residual()[i];
  r.free_residual_N = std::sqrt(res2);
  EXPECT_EQ(int(solver.contact_faces().size()), contact_on ? 4 : 0);
  return r;
}

void expect_balanced(const PressResult& r, const char* what) {
  ASSERT_TRUE(r.report.converged) << what << ": " << r.report.failure;
  const double rel = (r.contact_force_N + r.top_reaction_N).norm() / r.contact_force_N.norm();
  std::printf("%s: contact force (%.3e, %.3e, %.6f) N, |t| integral %.6f N, top reaction z %.6f N, balance rel. "
              "%.1e, max penetration %.3e mm, %d active points; %d steps, %d Newton iterations, %d cutbacks\n",
              what, r.contact_force_N[0], r.contact_force_N[1], r.contact_force_N[2], r.normal_integral_N,
              r.top_reaction_N[2], rel, r.max_penetration_mm, r.n_active, r.report.n_steps,
              r.report.newton_iterations, r.report.n_cutbacks);
  EXPECT_LT(rel, 1e-8) << what;
  EXPECT_GT(r.contact_force_N[2], 0.1) << what;  // the bone pushes the block up
  EXPECT_GE(r.normal_integral_N, r.contact_force_N.norm() * (1 - 1e-12)) << what;
  EXPECT_LE(r.report.newton_iterations, 8 * r.report.n_steps) << what;
  EXPECT_LE(r.report.n_cutbacks, 2) << what;
}

}  // namespace

TEST(Contact, BlockPressedOnPlaneBalancesAndPenaltyConverges) {
  const PlaneBone plane(Vec3::Zero(), Vec3::UnitZ());
  std::vector<PressResult> runs;
  for (double eps : {1.0, 10.0, 100.0}) {
    runs.push_back(press_block(plane, eps, 0.5));
    const std::string what = "block on plane, eps " + std::to_string(int(eps)) + " N/mm^3";
    expect_balanced(runs.back(), what.c_str());
    // Frictionless and symmetric: no tangential force.
    EXPECT_LT(std::hypot(runs.back().contact_force_N[0], runs.back().contact_force_N[1]),
              1e-9 * runs.back().contact_force_N[2]);
  }
  // Penalty consistency: the penetration falls like 1/ε, the force converges.
  const double ratio_1 = runs[0].max_penetration_mm / runs[1].max_penetration_mm;
  const double ratio_2 = runs[1].max_penetration_mm / runs[2].max_penetration_mm;
  const double df_1 = std::abs(runs[0].contact_force_N[2] - runs[1].contact_force_N[2]);
  const double df_2 = std::abs(runs[1].contact_force_N[2] - runs[2].contact_force_N[2]);
  std::printf("penetration ratios per 10x penalty: %.3f, %.3f; force changes %.3e, %.3e N\n", ratio_1, ratio_2, df_1,
              df_2);
  EXPECT_NEAR(ratio_1, 10.0, 1.5);
  EXPECT_NEAR(ratio_2, 10.0, 0.5);
  EXPECT_LT(df_2, 0.2 * df_1);
}

TEST(Contact, BlockPressedOnCylinderBalances) {
  const CylinderBone cylinder(Vec3(5, 5, -10), Vec3::UnitX(), 10.0);
  const PressResult r = press_block(cylinder, 20.0, 0.5);
  expect_balanced(r, "block on cylinder, eps 20 N/mm^3");
  // Symmetric about y = 5 and frictionless along the axis.
  EXPECT_LT(std::abs(r.contact_force_N[0]), 1e-8 * r.contact_force_N[2]);
  EXPECT_LT(std::abs(r.contact_force_N[1]), 1e-6 * r.contact_force_N[2]);
  // Only the strip over the cylinder's crest is in contact.
  EXPECT_GT(r.n_active, 0);
  EXPECT_LT(r.n_active, 4 * n_face_points);  // of the 2 x 2 bottom faces
}

TEST(Contact, SwitchedOffTheBlockPassesThroughTheBone) {
  const PlaneBone plane(Vec3::Zero(), Vec3::UnitZ());
  const PressResult r = press_block(plane, 10.0, 0.5, false);
  ASSERT_TRUE(r.report.converged) << r.report.failure;
  EXPECT_EQ(r.contact_force_N.norm(), 0.0);
  EXPECT_EQ(r.normal_integral_N, 0.0);
  EXPECT_LT(r.top_reaction_N.norm(), 1e-9);  // a rigid translation
}

// A tendon-like strip behind the distal humerus (10 × 4 mm, 60 mm long) with its proximal
// end fixed and its distal end swung about the hinge axis like the olecranon in flexion:
// it wraps the trochlea. Checks the humerus SDF inside a real solve: convergence through
// the changing active set and global balance of contact force and both support reactions.
TEST(Contact, StripWrapsTheHumerusTrochlea) {
  SweptBodySpec spec;
  spec.centreline = [](double s) { return Vec3(0, -14.5, 60.0 * (1.0 - s)); };  // proximal → distal
  spec.half_axes_mm = [](double) { return Eigen::Vector2d(5.0, 2.0); };
  spec.reference_normal = Vec3::UnitX();
  spec.n_cells = {2, 1, 8};
  const Mesh mesh = swept_mesh(spec);
  const std::vector<int> origin = mesh.face_nodes(GridFace::zeta_min), insertion = mesh.face_nodes(GridFace::zeta_max);
  const HumerusBone humerus{HumerusParams{}};
  const MuscleLaw law(MuscleParams::triceps(), 0.0);
  NewtonOptions options;
  options.atol_force_N = 1e-10;
  options.max_step = 0.25;
  StaticSolver solver(mesh, {{origin}, {insertion}}, law, options);
  solver.set_contact(
      {&humerus, {10.0, 0.0},
       grid_boundary_faces(solver.mesh(), {GridFace::xi_min, GridFace::xi_max, GridFace::eta_min, GridFace::eta_max})});
  ASSERT_LT(solver.contact_totals().n_active_points, 1);  // clear of the bone at the reference
  const double swing = 60.0 * M_PI / 180.0;
  const LoadFunction load = [&](double s) {
    return Load{{identity_map(), rigid_motion(Vec3::UnitX(), s * swing, Vec3::Zero(), Vec3::Zero())}, law};
  };
  const PathReport rep = solver.solve_path(load, 0.0, 1.0);
  ASSERT_TRUE(rep.converged) << rep.failure;
  const ContactTotals c = solver.contact_totals();
  std::printf("last step residuals: %s\n", ::testing::PrintToString(rep.last.residual_history).c_str());
  const Vec3 reactions = solver.reaction_N(origin) + solver.reaction_N(insertion);
  const double rel = (c.force_N + reactions).norm() / c.force_N.norm();
  std::printf("strip over the trochlea: contact force (%.3e, %.4f, %.4f) N, |t| integral %.4f N, origin reaction "
              "%.4f N, insertion reaction %.4f N, balance rel. %.1e, max penetration %.2e mm, %d active points; %d "
              "steps, %d Newton iterations, %d cutbacks\n",
              c.force_N[0], c.force_N[1], c.force_N[2], c.normal_integral_N, solver.reaction_N(origin).norm(),
              solver.reaction_N(insertion).norm(), rel, c.max_penetration_mm, c.n_active_points, rep.n_steps,
              rep.newton_iterations, rep.n_cutbacks);
  EXPECT_LT(rel, 1e-8);
  // The bone pushes the wrapped strip away from the hinge axis: posteriorly and down.
  EXPECT_LT(c.force_N[1], 0.0);
  EXPECT_LT(c.force_N[2], 0.0);
  EXPECT_GT(c.n_active_points, 0);
  EXPECT_LT(c.max_penetration_mm, 0.05);
  EXPECT_LE(rep.newton_iterations, 10 * rep.n_steps);
}
