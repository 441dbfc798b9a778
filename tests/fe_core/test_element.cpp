// Hex27 basis and the mixed u–p element: basis identities and the consistent tangent
// checked against central differences of the element residual.
#include <random>

#include <gtest/gtest.h>

#include "fe_core/mesh.hpp"
#include "fe_core/mixed_element.hpp"

using namespace elbow::fe;

namespace {

Eigen::Vector3d random_xi(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {u(rng), u(rng), u(rng)};
}

// A distorted element: a cube with every node moved randomly.
Mat27x3 distorted_element(std::mt19937& rng, double size_mm, double jitter_mm) {
  std::uniform_real_distribution<double> u(-jitter_mm, jitter_mm);
  Mat27x3 X;
  for (int a = 0; a < n_hex27_nodes; ++a) {
    const Eigen::Vector3d xi = hex27_node_xi(a);
    X.row(a) = (0.5 * size_mm * (xi + Eigen::Vector3d::Ones()) + Eigen::Vector3d(u(rng), u(rng), u(rng))).transpose();
  }
  return X;
}

// Tissue with the same reference fibre direction at every Gauss point.
ElementTissue uniform_tissue(const Vec3& a0) {
  ElementTissue tissue;
  for (auto& a : tissue.fibre) a = a0;
  return tissue;
}

}  // namespace

TEST(Hex27Basis, PartitionOfUnityKroneckerAndGradients) {
  std::mt19937 rng(3);
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector3d xi = random_xi(rng);
    EXPECT_NEAR(hex27_shape(xi).sum(), 1.0, 1e-14);
    EXPECT_NEAR(hex8_shape(xi).sum(), 1.0, 1e-14);
    EXPECT_LT(hex27_shape_gradient(xi).colwise().sum().norm(), 1e-13);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[j] = h;
      const Vec27 fd = (hex27_shape(xi + e) - hex27_shape(xi - e)) / (2 * h);
      EXPECT_LT((fd - hex27_shape_gradient(xi).col(j)).norm(), 1e-8);
    }
    // Triquadratic fields are reproduced exactly.
    double interp = 0.0;
    const Vec27 N = hex27_shape(xi);
    for (int a = 0; a < 27; ++a) {
      const Eigen::Vector3d p = hex27_node_xi(a);
      interp += N[a] * (p[0] * p[0] * p[1] + 2 * p[2] * p[2] - p[0] * p[1] * p[2]);
    }
    EXPECT_NEAR(interp, xi[0] * xi[0] * xi[1] + 2 * xi[2] * xi[2] - xi[0] * xi[1] * xi[2], 1e-13);
  }
  for (int a = 0; a < 27; ++a) {
    const Vec27 N = hex27_shape(hex27_node_xi(a));
    for (int b = 0; b < 27; ++b) EXPECT_NEAR(N[b], a == b ? 1.0 : 0.0, 1e-15);
  }
  for (int c = 0; c < 8; ++c) EXPECT_NEAR(hex8_shape(hex27_node_xi(corner_node(c)))[c], 1.0, 1e-15);
  double w = 0.0;
  for (double wg : gauss_rule27().weight) w += wg;
  EXPECT_NEAR(w, 8.0, 1e-14);
}

namespace {

struct ElementCase {
  const char* name;
  MuscleParams params;
  double alpha, gamma_M;
  int gamma_ST;
  double lambda_pre;
};

void check_element_tangent(const ElementCase& c, unsigned seed) {
  std::mt19937 rng(seed);
  MuscleParams params = c.params;
  params.fibre_slack_M = c.lambda_pre;
  const MuscleLaw law(params, c.alpha);
  ElementTissue tissue;
  tissue.set_uniform(c.gamma_M, c.gamma_ST);
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto& a : tissue.fibre) a = Vec3(n(rng), n(rng), n(rng)).normalized();

  const Mat27x3 X = distorted_element(rng, 4.0, 0.3);
  // Current state: a finite homogeneous deformation plus a random perturbation (J ≠ 1).
  Eigen::Matrix3d F0;
  F0 << 1.25, 0.15, -0.05, 0.05, 0.9, 0.1, -0.1, 0.05, 0.95;
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  Mat27x3 x = X * F0.transpose();
  for (int a = 0; a < 27; ++a) x.row(a) += Eigen::RowVector3d(u(rng), u(rng), u(rng));
  Vec8 p;
  for (int q = 0; q < 8; ++q) p[q] = 0.05 * n(rng);

  ElementVector R;
  ElementMatrix K;
  ASSERT_TRUE(mixed_element(law, tissue, X, x, p, R, &K).valid) << c.name;
  ElementMatrix K_fd;
  const double h = 1e-6;
  ElementVector Rp, Rm;
  for (int j = 0; j < n_element_dofs; ++j) {
    Mat27x3 xp = x, xm = x;
    Vec8 pp = p, pm = p;
    if (j < n_element_u_dofs) {
      xp(j / 3, j % 3) += h;
      xm(j / 3, j % 3) -= h;
    } else {
      pp[j - n_element_u_dofs] += h;
      pm[j - n_element_u_dofs] -= h;
    }
    mixed_element(law, tissue, X, xp, pp, Rp, nullptr);
    mixed_element(law, tissue, X, xm, pm, Rm, nullptr);
    K_fd.col(j) = (Rp - Rm) / (2 * h);
  }
  const double scale = K.norm();
  EXPECT_LT((K - K_fd).norm() / scale, 1e-6) << c.name;
  // Blocks separately, so a small pressure block cannot hide behind the large uu block.
  const Eigen::Matrix<double, 81, 8> Kup = K.topRightCorner<81, 8>(), Kup_fd = K_fd.topRightCorner<81, 8>();
  EXPECT_LT((Kup - Kup_fd).norm() / Kup.norm(), 1e-6) << c.name;
  const Eigen::Matrix<double, 8, 81> Kpu = K.bottomLeftCorner<8, 81>(), Kpu_fd = K_fd.bottomLeftCorner<8, 81>();
  EXPECT_LT((Kpu - Kpu_fd).norm() / Kpu.norm(), 1e-6) << c.name;
  const double Kpp_norm = K.bottomRightCorner<8, 8>().norm();
  EXPECT_LT(Kpp_norm, 1e-14 * scale) << c.name;
  // Hyperelastic mixed form: the tangent is symmetric.
  EXPECT_LT((K - K.transpose()).norm() / scale, 1e-12) << c.name;
}

}  // namespace

TEST(MixedElement, TangentMatchesFiniteDifferences) {
  MuscleParams connective = MuscleParams::biceps();
  connective.connective_share_M = 0.3;
  const ElementCase cases[] = {
      {"biceps muscle active", MuscleParams::biceps(), 1.0, 1.0, 0, 1.0},
      {"triceps transition pre-stretched", MuscleParams::triceps(), 0.6, 0.4, 0, 1.15},
      {"tendon", MuscleParams::biceps(), 0.3, 0.0, 0, 1.0},
      {"fat", MuscleParams::triceps(), 1.0, 1.0, 1, 1.1},
      {"aponeurosis", MuscleParams::triceps(), 0.8, 0.99, 0, 1.05},
      {"biceps slack with connective tissue", connective, 0.9, 1.0, 0, 0.9},
  };
  unsigned seed = 11;
  for (const auto& c : cases) check_element_tangent(c, seed++);
}

TEST(MixedElement, ResidualVanishesForUndeformedPassiveState) {
  std::mt19937 rng(5);
  const MuscleLaw law(MuscleParams::biceps(), 0.0);
  const ElementTissue tissue = uniform_tissue(Vec3(0, 0, 1));
  const Mat27x3 X = distorted_element(rng, 3.0, 0.25);
  ElementVector R;
  mixed_element(law, tissue, X, X, Vec8::Zero(), R, nullptr);
  EXPECT_LT(R.norm(), 1e-14);
}

TEST(MixedElement, InvertedElementIsReportedInvalid) {
  std::mt19937 rng(9);
  const MuscleLaw law(MuscleParams::biceps(), 0.0);
  const ElementTissue tissue = uniform_tissue(Vec3(1, 0, 0));
  const Mat27x3 X = distorted_element(rng, 3.0, 0.0);
  Mat27x3 x = X;
  x.col(0) *= -1.0;  // mirror: det F = −1
  ElementVector R;
  const ElementKinematics k = mixed_element(law, tissue, X, x, Vec8::Zero(), R, nullptr);
  EXPECT_FALSE(k.valid);
  EXPECT_LT(k.min_J, 0.0);
}
