#include "fe_core/contact.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/errors.hpp"

namespace elbow::fe {

namespace {

// Per local face: the fixed reference axis and its node value (0 or 2), then the element
// axes of the face coordinates s and t, chosen so e_s × e_t is the outward normal.
struct FaceLayout {
  int fixed_axis, fixed_value, s_axis, t_axis;
};
constexpr std::array<FaceLayout, 6> face_layout{{{0, 0, 2, 1},
                                                 {0, 2, 1, 2},
                                                 {1, 0, 0, 2},
                                                 {1, 2, 2, 0},
                                                 {2, 0, 1, 0},
                                                 {2, 2, 0, 1}}};

// Element-local index of the face-centre node: unique to the face, shared only by the
// neighbour across it.
constexpr std::array<int, 6> face_centre_node{12, 14, 10, 16, 4, 22};

inline Eigen::Vector3d lagrange2(double t) { return {0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)}; }
inline Eigen::Vector3d lagrange2_d(double t) { return {t - 0.5, -2.0 * t, t + 0.5}; }

using Vec9 = Eigen::Matrix<double, n_face_nodes, 1>;

// Gauss–Legendre, 5 points on [−1, 1].
constexpr std::array<double, n_face_points_1d> gauss5_points{-0.9061798459386640, -0.5384693101056831, 0.0,
                                                             0.5384693101056831, 0.9061798459386640};
constexpr std::array<double, n_face_points_1d> gauss5_weights{0.2369268850561891, 0.4786286704993665,
                                                              0.5688888888888889, 0.4786286704993665,
                                                              0.2369268850561891};

// Quadratic 9-node face basis at the 5×5 Gauss points (index i + 5j), evaluated once.
struct FaceRule {
  std::array<Vec9, n_face_points> N, dN_ds, dN_dt;
  std::array<double, n_face_points> weight;
};

const FaceRule& face_rule() {
  static const FaceRule rule = [] {
    FaceRule r;
    for (int j = 0; j < n_face_points_1d; ++j)
      for (int i = 0; i < n_face_points_1d; ++i) {
        const int g = i + n_face_points_1d * j;
        const Eigen::Vector3d ls = lagrange2(gauss5_points[i]), lt = lagrange2(gauss5_points[j]);
        const Eigen::Vector3d ds = lagrange2_d(gauss5_points[i]), dt = lagrange2_d(gauss5_points[j]);
        for (int q = 0; q < 3; ++q)
          for (int p = 0; p < 3; ++p) {
            r.N[g][p + 3 * q] = ls[p] * lt[q];
            r.dN_ds[g][p + 3 * q] = ds[p] * lt[q];
            r.dN_dt[g][p + 3 * q] = ls[p] * dt[q];
          }
        r.weight[g] = gauss5_weights[i] * gauss5_weights[j];
      }
    return r;
  }();
  return rule;
}

}  // namespace

int nearest_face_node(int g) {
  // The nodes sit at s, t ∈ {−1, 0, 1}: round the point's coordinates.
  const int i = g % n_face_points_1d, j = g / n_face_points_1d;
  const int p = int(std::lround(gauss5_points[i])) + 1, q = int(std::lround(gauss5_points[j])) + 1;
  return p + 3 * q;
}

std::array<int, n_face_nodes> hex27_face_nodes(int local_face) {
  if (local_face < 0 || local_face > 5) throw InputError("contact: local face index must be in 0..5");
  const FaceLayout& f = face_layout[local_face];
  std::array<int, n_face_nodes> ids;
  for (int q = 0; q < 3; ++q)
    for (int p = 0; p < 3; ++p) {
      std::array<int, 3> c{};
      c[f.fixed_axis] = f.fixed_value;
      c[f.s_axis] = p;
      c[f.t_axis] = q;
      ids[p + 3 * q] = c[0] + 3 * c[1] + 9 * c[2];  // hex27 node order i + 3j + 9k
    }
  return ids;
}

BoundaryFace make_boundary_face(int element, int local_face) {
  return BoundaryFace{element, local_face, hex27_face_nodes(local_face)};
}

std::vector<BoundaryFace> boundary_faces(const Mesh& mesh) {
  std::vector<int> count(mesh.n_nodes(), 0);
  for (const auto& conn : mesh.elements)
    for (int f = 0; f < 6; ++f) ++count[conn[face_centre_node[f]]];
  std::vector<BoundaryFace> faces;
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int f = 0; f < 6; ++f)
      if (count[mesh.elements[e][face_centre_node[f]]] == 1) faces.push_back(make_boundary_face(e, f));
  return faces;
}

std::vector<BoundaryFace> grid_boundary_faces(const Mesh& mesh, GridFace face) {
  const int f = int(face);
  const int axis = face_layout[f].fixed_axis;
  const int cell = face_layout[f].fixed_value == 0 ? 0 : mesh.n_cells[axis] - 1;
  std::vector<BoundaryFace> faces;
  for (int e3 = 0; e3 < mesh.n_cells[2]; ++e3)
    for (int e2 = 0; e2 < mesh.n_cells[1]; ++e2)
      for (int e1 = 0; e1 < mesh.n_cells[0]; ++e1) {
        const std::array<int, 3> c{e1, e2, e3};
        if (c[axis] == cell) faces.push_back(make_boundary_face(mesh.element(e1, e2, e3), f));
      }
  return faces;
}

std::vector<BoundaryFace> grid_boundary_faces(const Mesh& mesh, const std::vector<GridFace>& faces) {
  std::vector<BoundaryFace> all;
  for (GridFace g : faces)
    for (const BoundaryFace& f : grid_boundary_faces(mesh, g)) all.push_back(f);
  return all;
}

PenaltyResponse penalty_response(double g, double d) {
  if (g >= d) return {g, 1.0, 0.5 * g * g - d * d / 12.0};  // docs/model.md §5 (T shifted to stay continuous at δ)
  // Cubic onset: τ(0) = τ'(0) = 0, τ(δ) = δ, τ'(δ) = 1 (contact.hpp).
  const double d2 = d * d;
  return {g * g * (2.0 * d - g) / d2, g * (4.0 * d - 3.0 * g) / d2, g * g * g * (8.0 * d - 3.0 * g) / (12.0 * d2)};
}

FaceContactResult contact_face(const RigidBone& bone, const ContactPenalty& law, const FaceCoordinates& X,
                               const FaceCoordinates& x, FaceVector& R, FaceMatrix* K) {
  const FaceRule& rule = face_rule();
  R.setZero();
  if (K) K->setZero();
  FaceContactResult out;
  const double eps = law.penalty_N_per_mm3;
  for (int g = 0; g < n_face_points; ++g) {
    const Vec3 xg = x.transpose() * rule.N[g];
    out.x_mm[g] = xg;
    out.traction_MPa[g] = 0.0;
    const SdfSample s = bone.evaluate(xg);
    const double gap = -s.phi;  // docs/model.md §5: penetration g = max(0, −φ)
    if (!(gap > 0.0)) continue;
    const Vec3 Xs = X.transpose() * rule.dN_ds[g], Xt = X.transpose() * rule.dN_dt[g];
    const double dA = Xs.cross(Xt).norm() * rule.weight[g];  // reference area element
    const PenaltyResponse tau = penalty_response(gap, law.onset_mm);
    const Vec3 t = eps * tau.tau_mm * s.grad;                 // paper eq. 19: t = ε g ∇φ (τ = g past the onset)
    ++out.n_active;
    out.max_penetration_mm = std::max(out.max_penetration_mm, gap);
    out.traction_MPa[g] = t.norm();
    out.force_N += t * dA;
    out.normal_integral_N += t.norm() * dA;
    out.energy_Nmm += eps * tau.energy_mm2 * dA;  // penalty potential ε T(g), ½ ε g² past the onset
    for (int a = 0; a < n_face_nodes; ++a) R.segment<3>(3 * a) -= rule.N[g][a] * dA * t;  // paper eq. 20
    if (!K) continue;
    // paper eq. 22: d(τ ∇φ)/dx = −τ' ∇φ∇φᵀ + τ H_φ, the Heaviside of g gives the active set.
    const Mat3 D = eps * dA * (tau.dtau * s.grad * s.grad.transpose() - tau.tau_mm * s.hess);
    for (int b = 0; b < n_face_nodes; ++b)
      for (int a = 0; a < n_face_nodes; ++a) K->block<3, 3>(3 * a, 3 * b) += (rule.N[g][a] * rule.N[g][b]) * D;
  }
  return out;
}

void ContactSet::validate(const Mesh& mesh) const {
  if (!bone) throw InputError("contact: the contact set has no bone");
  if (!(law.penalty_N_per_mm3 > 0.0) || !std::isfinite(law.penalty_N_per_mm3))
    throw InputError("contact: penalty_N_per_mm3 must be positive");
  if (!(law.onset_mm >= 0.0) || !std::isfinite(law.onset_mm)) throw InputError("contact: onset_mm must be >= 0");
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const BoundaryFace& f = faces[i];
    if (f.element < 0 || f.element >= mesh.n_elements() || f.local_face < 0 || f.local_face > 5 ||
        f.local_nodes != hex27_face_nodes(f.local_face))
      throw InputError("contact: face " + std::to_string(i) + " is not a face of the mesh");
  }
}

void ContactTotals::add(const FaceContactResult& face) {
  force_N += face.force_N;
  normal_integral_N += face.normal_integral_N;
  energy_Nmm += face.energy_Nmm;
  max_penetration_mm = std::max(max_penetration_mm, face.max_penetration_mm);
  n_active_points += face.n_active;
}

}  // namespace elbow::fe
