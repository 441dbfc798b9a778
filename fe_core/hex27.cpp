#include "fe_core/hex27.hpp"

namespace elbow::fe {
namespace {

// Quadratic Lagrange basis on nodes −1, 0, 1 and its derivative.
inline Eigen::Vector3d lagrange2(double t) { return {0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)}; }
inline Eigen::Vector3d lagrange2_d(double t) { return {t - 0.5, -2.0 * t, t + 0.5}; }

}  // namespace

Vec27 hex27_shape(const Eigen::Vector3d& xi) {
  const Eigen::Vector3d lx = lagrange2(xi[0]), ly = lagrange2(xi[1]), lz = lagrange2(xi[2]);
  Vec27 N;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) N[i + 3 * j + 9 * k] = lx[i] * ly[j] * lz[k];
  return N;
}

Mat27x3 hex27_shape_gradient(const Eigen::Vector3d& xi) {
  const Eigen::Vector3d lx = lagrange2(xi[0]), ly = lagrange2(xi[1]), lz = lagrange2(xi[2]);
  const Eigen::Vector3d dx = lagrange2_d(xi[0]), dy = lagrange2_d(xi[1]), dz = lagrange2_d(xi[2]);
  Mat27x3 G;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const int a = i + 3 * j + 9 * k;
        G(a, 0) = dx[i] * ly[j] * lz[k];
        G(a, 1) = lx[i] * dy[j] * lz[k];
        G(a, 2) = lx[i] * ly[j] * dz[k];
      }
  return G;
}

Vec8 hex8_shape(const Eigen::Vector3d& xi) {
  Vec8 N;
  for (int c = 0; c < 8; ++c) {
    const double sx = (c & 1) ? 1.0 : -1.0, sy = (c & 2) ? 1.0 : -1.0, sz = (c & 4) ? 1.0 : -1.0;
    N[c] = 0.125 * (1.0 + sx * xi[0]) * (1.0 + sy * xi[1]) * (1.0 + sz * xi[2]);
  }
  return N;
}

Eigen::Vector3d hex27_node_xi(int a) { return {double(a % 3) - 1.0, double((a / 3) % 3) - 1.0, double(a / 9) - 1.0}; }

const GaussRule27& gauss_rule27() {
  static const GaussRule27 rule = [] {
    GaussRule27 r;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const int g = i + 3 * j + 9 * k;
          r.xi[g] = {gauss3_points[i], gauss3_points[j], gauss3_points[k]};
          r.weight[g] = gauss3_weights[i] * gauss3_weights[j] * gauss3_weights[k];
          r.N[g] = hex27_shape(r.xi[g]);
          r.dN_dxi[g] = hex27_shape_gradient(r.xi[g]);
          r.Np[g] = hex8_shape(r.xi[g]);
        }
    return r;
  }();
  return rule;
}

}  // namespace elbow::fe
