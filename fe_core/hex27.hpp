#pragma once
// Triquadratic 27-node hexahedron for displacement and trilinear 8-node pressure
// (Taylor–Hood Q2/Q1, docs/model.md §5) with the 3×3×3 Gauss–Legendre rule.
//
// Local node order is tensor-product: node (i, j, k), i, j, k ∈ {0, 1, 2} at
// ξ, η, ζ ∈ {−1, 0, +1}, has index i + 3j + 9k. Pressure nodes are the corners,
// (a, b, c) ∈ {0, 1}³ with index a + 2b + 4c, sitting on displacement node (2a, 2b, 2c).
#include <array>

#include <Eigen/Dense>

namespace elbow::fe {

constexpr int n_hex27_nodes = 27;
constexpr int n_hex8_nodes = 8;
constexpr int n_gauss_points = 27;

using Vec27 = Eigen::Matrix<double, 27, 1>;
using Mat27x3 = Eigen::Matrix<double, 27, 3>;
using Vec8 = Eigen::Matrix<double, 8, 1>;

// Displacement-node index of pressure corner c.
constexpr int corner_node(int c) { return 2 * (c & 1) + 3 * 2 * ((c >> 1) & 1) + 9 * 2 * ((c >> 2) & 1); }

Vec27 hex27_shape(const Eigen::Vector3d& xi);
Mat27x3 hex27_shape_gradient(const Eigen::Vector3d& xi);  // ∂N_a/∂ξ_j
Vec8 hex8_shape(const Eigen::Vector3d& xi);
// Reference coordinate of local node a (each component in {−1, 0, 1}).
Eigen::Vector3d hex27_node_xi(int a);

// Shape data of the 3×3×3 Gauss rule, evaluated once.
struct GaussRule27 {
  std::array<Eigen::Vector3d, n_gauss_points> xi;
  std::array<double, n_gauss_points> weight;
  std::array<Vec27, n_gauss_points> N;
  std::array<Mat27x3, n_gauss_points> dN_dxi;
  std::array<Vec8, n_gauss_points> Np;
};
const GaussRule27& gauss_rule27();

// 1D three-point Gauss–Legendre abscissae and weights on [−1, 1] (of the volume rule; contact
// faces use five points per direction, fe_core/contact.cpp).
constexpr std::array<double, 3> gauss3_points{-0.7745966692414833770, 0.0, 0.7745966692414833770};
constexpr std::array<double, 3> gauss3_weights{5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

}  // namespace elbow::fe
