#include "fe_core/mixed_element.hpp"

#include <algorithm>
#include <limits>

namespace elbow::fe {
namespace {

using Mat6x81 = Eigen::Matrix<double, 6, n_element_u_dofs>;
// B of every Gauss point stacked (row block 6g..6g+5), so that K_uu is one product.
using StackedB = Eigen::Matrix<double, 6 * n_gauss_points, n_element_u_dofs>;

// δE_v = B δu with δE = sym(Fᵀ ∇₀δu) and engineering shears (Bonet & Wood, ch. 7).
inline void strain_displacement(const Mat3& F, const Mat27x3& G, Mat6x81& B) {
  for (int a = 0; a < n_hex27_nodes; ++a) {
    const Eigen::RowVector3d g = G.row(a);
    for (int k = 0; k < 3; ++k) {
      const int col = 3 * a + k;
      B(0, col) = F(k, 0) * g[0];
      B(1, col) = F(k, 1) * g[1];
      B(2, col) = F(k, 2) * g[2];
      B(3, col) = F(k, 0) * g[1] + F(k, 1) * g[0];
      B(4, col) = F(k, 1) * g[2] + F(k, 2) * g[1];
      B(5, col) = F(k, 0) * g[2] + F(k, 2) * g[0];
    }
  }
}

// Tangent of the pressure term S_p = −p J C⁻¹ in Voigt form:
// ∂S_p/∂E = −p J (C⁻¹ ⊗ C⁻¹ − 2 𝕀_{C⁻¹}), 𝕀_ijkl = ½(C⁻¹_ik C⁻¹_jl + C⁻¹_il C⁻¹_jk) (Holzapfel eq. 6.166).
inline Mat6 pressure_tangent(const Mat3& Ci, double pJ) {
  Mat6 D;
  for (int I = 0; I < 6; ++I)
    for (int K = 0; K < 6; ++K) {
      const int i = voigt_i[I], j = voigt_j[I], k = voigt_i[K], l = voigt_j[K];
      D(I, K) = -pJ * (Ci(i, j) * Ci(k, l) - (Ci(i, k) * Ci(j, l) + Ci(i, l) * Ci(j, k)));
    }
  return D;
}

}  // namespace

ElementKinematics mixed_element(const MuscleLaw& law, const ElementTissue& tissue, const Mat27x3& X,
                                const Mat27x3& x, const Vec8& p, ElementVector& R, ElementMatrix* K) {
  const GaussRule27& rule = gauss_rule27();
  ElementKinematics kin;
  kin.min_J = std::numeric_limits<double>::infinity();
  R.setZero();
  if (K) K->setZero();
  Mat6x81 B;
  // Σ_g B_gᵀ (dV D_g B_g) as one 81×162×81 product instead of 27 products with an inner
  // dimension of 6: the same sum, but one pass over K_uu instead of 27 (measured in bench_fe).
  StackedB Bs, DBs;
  if (K) {
    Bs.setZero();
    DBs.setZero();
  }
  for (int g = 0; g < n_gauss_points; ++g) {
    const Mat3 J0 = X.transpose() * rule.dN_dxi[g];  // ∂X/∂ξ
    const double dV = J0.determinant() * rule.weight[g];
    const Mat27x3 G = rule.dN_dxi[g] * J0.inverse();  // ∂N/∂X
    const Mat3 F = x.transpose() * G;                 // docs/model.md §3: F = ∂x/∂X
    const double J = F.determinant();
    kin.min_J = std::min(kin.min_J, J);
    if (!(J > 0.0)) {
      kin.valid = false;
      continue;
    }
    const Mat3 C = F.transpose() * F;
    const Mat3 Ci = C.inverse();
    const double p_g = rule.Np[g].dot(p);
    // The element needs no energy, and the tangent only when K is wanted.
    const MaterialResponse m = law.evaluate(tissue_point(tissue, g), C, {false, K != nullptr});
    const Mat3 S = m.S - p_g * J * Ci;  // S_total = S_material − p J C⁻¹ (paper eq. 3)

    strain_displacement(F, G, B);
    const Vec6 Sv = to_voigt(S);
    const Vec6 Civ = to_voigt(Ci);
    R.head<n_element_u_dofs>().noalias() += (B.transpose() * Sv) * dV;
    const Eigen::Matrix<double, n_element_u_dofs, 1> BtCi = B.transpose() * Civ;
    R.tail<n_hex8_nodes>() -= (J - 1.0) * dV * rule.Np[g];  // −∫ δp (J − 1) dV

    if (!K) continue;
    const Mat6 D = m.D + pressure_tangent(Ci, p_g * J);
    Bs.middleRows<6>(6 * g) = B;
    DBs.middleRows<6>(6 * g).noalias() = (dV * D) * B;
    // Geometric stiffness: (∇₀N_a · S ∇₀N_b) δ_ik.
    const Mat27x3 GS = dV * (G * S);
    for (int b = 0; b < n_hex27_nodes; ++b)
      for (int a = 0; a <= b; ++a) {
        const double kg = GS.row(a).dot(G.row(b));
        for (int k = 0; k < 3; ++k) (*K)(3 * a + k, 3 * b + k) += kg;
      }
    // ∂R_u/∂p = −∫ J Bᵀ C⁻¹ N_p dV, and R_p's linearisation is its transpose (δJ = J C⁻¹ : δE).
    const Eigen::Matrix<double, n_element_u_dofs, n_hex8_nodes> Kup = (-J * dV) * BtCi * rule.Np[g].transpose();
    K->topRightCorner<n_element_u_dofs, n_hex8_nodes>() += Kup;
    K->bottomLeftCorner<n_hex8_nodes, n_element_u_dofs>() += Kup.transpose();
  }
  if (!K) return kin;
  // K_uu is symmetric (hyperelastic): accumulate its upper triangle only, mirrored below.
  K->topLeftCorner<n_element_u_dofs, n_element_u_dofs>().triangularView<Eigen::Upper>() += Bs.transpose() * DBs;
  for (int j = 0; j < n_element_u_dofs; ++j)
    for (int i = j + 1; i < n_element_u_dofs; ++i) (*K)(i, j) = (*K)(j, i);
  return kin;
}

ElementPointValues element_point_values(const MuscleLaw& law, const ElementTissue& tissue, const Mat27x3& X,
                                        const Mat27x3& x) {
  const GaussRule27& rule = gauss_rule27();
  ElementPointValues out;
  for (int g = 0; g < n_gauss_points; ++g) {
    const Mat3 J0 = X.transpose() * rule.dN_dxi[g];
    const Mat3 F = x.transpose() * (rule.dN_dxi[g] * J0.inverse());
    out.J[g] = F.determinant();
    out.dV[g] = J0.determinant() * rule.weight[g];
    out.fibre_stretch[g] = law.fibre_stretch(tissue_point(tissue, g), F.transpose() * F);
  }
  return out;
}

}  // namespace elbow::fe
