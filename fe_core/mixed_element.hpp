#pragma once
// Residual and consistent tangent of the incompressible mixed u–p hex27/hex8 element
// (docs/model.md §5). Total Lagrangian: Π = ∫ Ψ(C) dV − ∫ p (J − 1) dV, so
//   R_u = ∫ Bᵀ S dV with S = S_material − p J C⁻¹,   R_p = −∫ N_p (J − 1) dV.
// The element sees coordinates and a material law only, never global DoFs.
//
// Local DoF order: displacement of node a, component d at 3a + d (0..80); pressure of
// corner c at 81 + c.
#include <array>

#include <Eigen/Dense>

#include "fe_core/hex27.hpp"
#include "fe_core/material.hpp"
#include "fe_core/tissue.hpp"

namespace elbow::fe {

constexpr int n_element_u_dofs = 3 * n_hex27_nodes;
constexpr int n_element_dofs = n_element_u_dofs + n_hex8_nodes;
using ElementVector = Eigen::Matrix<double, n_element_dofs, 1>;
using ElementMatrix = Eigen::Matrix<double, n_element_dofs, n_element_dofs>;

struct ElementKinematics {
  bool valid = true;   // false if J ≤ 0 at some Gauss point (the state is unusable)
  double min_J = 0.0;  // smallest det F over the Gauss points
};

// X: reference node coordinates (rows), x: current coordinates, p: corner pressures (MPa).
// Fills R, and K when non-null. Returns the kinematic validity of the state.
ElementKinematics mixed_element(const MuscleLaw& law, const ElementTissue& tissue, const Mat27x3& X,
                                const Mat27x3& x, const Vec8& p, ElementVector& R, ElementMatrix* K);

// Per-Gauss-point outputs of a state: fibre stretch λ = λ_pre sqrt(I₄) and J.
struct ElementPointValues {
  std::array<double, n_gauss_points> fibre_stretch;
  std::array<double, n_gauss_points> J;
  std::array<double, n_gauss_points> dV;  // reference volume weight of each point
};
ElementPointValues element_point_values(const MuscleLaw& law, const ElementTissue& tissue, const Mat27x3& X,
                                        const Mat27x3& x);

// Gauss point g of an element as the material sees it.
inline TissuePoint tissue_point(const ElementTissue& tissue, int g) {
  return TissuePoint{tissue.gamma_M[g], tissue.gamma_ST[g], tissue.fibre[g]};
}

}  // namespace elbow::fe
