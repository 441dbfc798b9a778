#pragma once
// Structured hex27 meshes (boxes and bodies swept along a centreline) with per-element
// tissue fractions and per-Gauss-point fibre directions.
//
// The logical grid has (2 n_1 + 1) × (2 n_2 + 1) × (2 n_3 + 1) displacement nodes and
// (n_1 + 1) × (n_2 + 1) × (n_3 + 1) pressure nodes; the third logical direction is the
// long axis of a swept body (origin at ζ_min, insertion at ζ_max).
#include <array>
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "fe_core/hex27.hpp"
#include "fe_core/tissue.hpp"

namespace elbow::fe {

enum class GridFace { xi_min, xi_max, eta_min, eta_max, zeta_min, zeta_max };

struct Mesh {
  std::vector<Vec3> X;                                // reference node positions (mm)
  std::vector<std::array<int, n_hex27_nodes>> elements;
  std::vector<std::array<int, n_hex8_nodes>> pressure_elements;  // pressure node ids per element
  int n_pressure_nodes = 0;
  std::vector<ElementTissue> tissue;                  // one per element
  std::array<int, 3> n_cells{0, 0, 0};                // structured element counts (n_1, n_2, n_3)

  int n_nodes() const { return int(X.size()); }
  int n_elements() const { return int(elements.size()); }
  // Displacement-node id of logical grid node (I, J, K).
  int node(int I, int J, int K) const { return I + (2 * n_cells[0] + 1) * (J + (2 * n_cells[1] + 1) * K); }
  // Element id of structured cell (e1, e2, e3).
  int element(int e1, int e2, int e3) const { return e1 + n_cells[0] * (e2 + n_cells[1] * e3); }
  std::vector<int> face_nodes(GridFace face) const;
  // Reference positions of one element's nodes as rows.
  Mat27x3 element_coordinates(int e) const;
};

// Builds the connectivity of an n_1 × n_2 × n_3 structured grid and places the nodes with
// position(r) where r ∈ [0,1]³ are the node's logical coordinates. Tissue is pure muscle
// with fibres along the third logical direction.
Mesh structured_mesh(const std::array<int, 3>& n_cells, const std::function<Vec3(const Vec3& r)>& position);

// Axis-aligned box [0, L_x] × [0, L_y] × [0, L_z] (mm).
Mesh box_mesh(const Vec3& size_mm, const std::array<int, 3>& n_cells);

// A body swept along a centreline c(s), s ∈ [0,1], with an elliptic cross-section of
// semi-axes (a(s), b(s)); the first semi-axis points along reference_normal projected
// normal to the centreline tangent.
struct SweptBodySpec {
  std::function<Vec3(double s)> centreline;
  std::function<Eigen::Vector2d(double s)> half_axes_mm;
  Vec3 reference_normal{1.0, 0.0, 0.0};
  std::array<int, 3> n_cells{3, 3, 16};  // cross-section 1, cross-section 2, along the body
};
Mesh swept_mesh(const SweptBodySpec& spec);

// Sets every Gauss point's fibre to the normalised reference tangent of the third
// logical direction (∂X/∂ζ): fibres run along a swept body's axis.
void assign_axial_fibres(Mesh& mesh);

// Reference volume (mm³) by the Gauss rule.
double reference_volume(const Mesh& mesh);

}  // namespace elbow::fe
