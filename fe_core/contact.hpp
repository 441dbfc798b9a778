#pragma once
// Frictionless penalty contact of a body's boundary faces with a rigid bone (docs/model.md §5,
// paper eqs 18–22). At each 5×5 Gauss point of a 9-node face, with reference area dA:
//   g = max(0, −φ(x)),  traction on the body t = ε τ(g) ∇φ(x)  (per reference area),
//   R_a = −∫ t N_a dA           (R = R_int − f_ext, the FE core's convention),
//   K_ab = ∫ ε (τ'(g) ∇φ ∇φᵀ − τ(g) H_φ) N_a N_b dA   (active set, plus the curvature of φ).
// τ(g) = g is docs/model.md §5. With an onset δ > 0 the first δ of penetration follows the cubic
// τ = g²(2δ − g)/δ² instead, which meets g with value and slope at δ: τ' no longer jumps
// from 0 to 1 where a Gauss point first touches. Newton stalls on such jumps (measured: the
// triceps chain step to 148°, docs/contact.md); beyond δ the law is exactly §5's.
// R is the exact gradient of the penalty energy ∫ ε T(g) dA (T' = τ), so K is symmetric.
// The face kernel sees face node coordinates and a bone, never global DoFs.
// 5×5 points, not the element's 3×3: g is only C⁰ where the contact zone ends inside a face,
// and 3×3 left the biceps at 10° on the default mesh 1.1 % off the limit of finer face rules
// (8×8, 10×10), 5×5 0.4 % (docs/contact.md).
#include <array>
#include <vector>

#include <Eigen/Dense>

#include "fe_core/bone.hpp"
#include "fe_core/mesh.hpp"

namespace elbow::fe {

constexpr int n_face_nodes = 9;
constexpr int n_face_points_1d = 5;
constexpr int n_face_points = n_face_points_1d * n_face_points_1d;
constexpr int n_face_dofs = 3 * n_face_nodes;
using FaceCoordinates = Eigen::Matrix<double, n_face_nodes, 3>;
using FaceVector = Eigen::Matrix<double, n_face_dofs, 1>;
using FaceMatrix = Eigen::Matrix<double, n_face_dofs, n_face_dofs>;

// A face of one hex27 element. local_face ∈ 0..5 = xi_min, xi_max, eta_min, eta_max,
// zeta_min, zeta_max (the GridFace order). local_nodes are the element-local node indices
// as a 3×3 tensor-product quad, face node p + 3q at face coordinates (s_p, t_q), ordered so
// that ∂X/∂s × ∂X/∂t points out of a positively oriented element.
struct BoundaryFace {
  int element = -1;
  int local_face = -1;
  std::array<int, n_face_nodes> local_nodes{};
};

std::array<int, n_face_nodes> hex27_face_nodes(int local_face);
// The face node p + 3q nearest to face Gauss point g (for nodal output of point values).
int nearest_face_node(int g);
BoundaryFace make_boundary_face(int element, int local_face);
// Every element face not shared with another element (matched by its face-centre node).
std::vector<BoundaryFace> boundary_faces(const Mesh& mesh);
// The element faces making up one logical face of a structured mesh (e.g. a swept
// muscle's lateral surface is xi_min, xi_max, eta_min, eta_max).
std::vector<BoundaryFace> grid_boundary_faces(const Mesh& mesh, GridFace face);
std::vector<BoundaryFace> grid_boundary_faces(const Mesh& mesh, const std::vector<GridFace>& faces);

struct FaceContactResult {
  Vec3 force_N = Vec3::Zero();     // ∫ t dA: the bone's force on the body
  double normal_integral_N = 0.0;  // ∫ |t| dA
  double energy_Nmm = 0.0;         // ∫ ε T(g) dA (½ ε g² without onset), the potential whose gradient is R
  double max_penetration_mm = 0.0;
  int n_active = 0;                // Gauss points with g > 0
  std::array<Vec3, n_face_points> x_mm;             // current Gauss point positions
  std::array<double, n_face_points> traction_MPa;   // |t| per Gauss point (index i + 5j)
};

// The penalty law: ε, and the onset δ over which τ blends in (0: τ = g throughout).
struct ContactPenalty {
  double penalty_N_per_mm3 = 0.0;  // ε: pressure (MPa) per mm of penetration
  double onset_mm = 0.0;           // δ
};

// τ(g), τ'(g) and T(g) = ∫₀^g τ of the penalty law above.
struct PenaltyResponse {
  double tau_mm, dtau, energy_mm2;
};
PenaltyResponse penalty_response(double gap_mm, double onset_mm);

// X: reference face node coordinates (rows), x: current ones. Fills R, and K when non-null.
FaceContactResult contact_face(const RigidBone& bone, const ContactPenalty& law, const FaceCoordinates& X,
                               const FaceCoordinates& x, FaceVector& R, FaceMatrix* K);

// One body's contact with one bone. The bone is not owned and must outlive every user.
struct ContactSet {
  const RigidBone* bone = nullptr;
  ContactPenalty law;
  std::vector<BoundaryFace> faces;
  // Throws elbow::InputError if the bone is missing, ε is not positive, δ is negative or
  // not finite, or a face does not belong to the mesh.
  void validate(const Mesh& mesh) const;
};

// Sums over a contact set's faces at one state.
struct ContactTotals {
  Vec3 force_N = Vec3::Zero();
  double normal_integral_N = 0.0;
  double energy_Nmm = 0.0;
  double max_penetration_mm = 0.0;
  int n_active_points = 0;
  void add(const FaceContactResult& face);
};

}  // namespace elbow::fe
