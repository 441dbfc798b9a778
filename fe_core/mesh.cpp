#include "fe_core/mesh.hpp"

#include <cmath>
#include <string>

#include "common/errors.hpp"

namespace elbow::fe {

std::vector<int> Mesh::face_nodes(GridFace face) const {
  const int m1 = 2 * n_cells[0], m2 = 2 * n_cells[1], m3 = 2 * n_cells[2];
  std::vector<int> ids;
  for (int K = 0; K <= m3; ++K)
    for (int J = 0; J <= m2; ++J)
      for (int I = 0; I <= m1; ++I) {
        const bool on = (face == GridFace::xi_min && I == 0) || (face == GridFace::xi_max && I == m1) ||
                        (face == GridFace::eta_min && J == 0) || (face == GridFace::eta_max && J == m2) ||
                        (face == GridFace::zeta_min && K == 0) || (face == GridFace::zeta_max && K == m3);
        if (on) ids.push_back(node(I, J, K));
      }
  return ids;
}

Mat27x3 Mesh::element_coordinates(int e) const {
  Mat27x3 Xe;
  for (int a = 0; a < n_hex27_nodes; ++a) Xe.row(a) = X[elements[e][a]].transpose();
  return Xe;
}

Mesh structured_mesh(const std::array<int, 3>& n_cells, const std::function<Vec3(const Vec3& r)>& position) {
  for (int d = 0; d < 3; ++d)
    if (n_cells[d] < 1) throw InputError("mesh: every direction needs at least one element");
  Mesh mesh;
  mesh.n_cells = n_cells;
  const int m1 = 2 * n_cells[0], m2 = 2 * n_cells[1], m3 = 2 * n_cells[2];
  mesh.X.resize(std::size_t(m1 + 1) * (m2 + 1) * (m3 + 1));
  for (int K = 0; K <= m3; ++K)
    for (int J = 0; J <= m2; ++J)
      for (int I = 0; I <= m1; ++I)
        mesh.X[mesh.node(I, J, K)] = position(Vec3(double(I) / m1, double(J) / m2, double(K) / m3));

  const int p1 = n_cells[0] + 1, p2 = n_cells[1] + 1;
  mesh.n_pressure_nodes = p1 * p2 * (n_cells[2] + 1);
  for (int e3 = 0; e3 < n_cells[2]; ++e3)
    for (int e2 = 0; e2 < n_cells[1]; ++e2)
      for (int e1 = 0; e1 < n_cells[0]; ++e1) {
        std::array<int, n_hex27_nodes> conn;
        for (int a = 0; a < n_hex27_nodes; ++a)
          conn[a] = mesh.node(2 * e1 + a % 3, 2 * e2 + (a / 3) % 3, 2 * e3 + a / 9);
        std::array<int, n_hex8_nodes> pconn;
        for (int c = 0; c < n_hex8_nodes; ++c)
          pconn[c] = (e1 + (c & 1)) + p1 * ((e2 + ((c >> 1) & 1)) + p2 * (e3 + ((c >> 2) & 1)));
        mesh.elements.push_back(conn);
        mesh.pressure_elements.push_back(pconn);
      }
  // An inverted or degenerate reference element would make dV ≤ 0 in every kernel: reject it here.
  const GaussRule27& rule = gauss_rule27();
  for (int e = 0; e < mesh.n_elements(); ++e) {
    const Mat27x3 Xe = mesh.element_coordinates(e);
    for (int g = 0; g < n_gauss_points; ++g)
      if (!((Xe.transpose() * rule.dN_dxi[g]).determinant() > 0.0))
        throw InputError("mesh: element " + std::to_string(e) + " is inverted or degenerate in the reference configuration");
  }
  mesh.tissue.assign(mesh.elements.size(), ElementTissue{});
  assign_axial_fibres(mesh);
  return mesh;
}

Mesh box_mesh(const Vec3& size_mm, const std::array<int, 3>& n_cells) {
  return structured_mesh(n_cells, [&](const Vec3& r) { return Vec3(r.cwiseProduct(size_mm)); });
}

Mesh swept_mesh(const SweptBodySpec& spec) {
  const auto frame_point = [&](const Vec3& r) {
    const double s = r[2];
    const double h = 1e-6;
    const Vec3 c = spec.centreline(s);
    // Tangent by central difference of the centreline (one-sided at the ends).
    const double s0 = std::max(0.0, s - h), s1 = std::min(1.0, s + h);
    Vec3 t = (spec.centreline(s1) - spec.centreline(s0)).normalized();
    Vec3 n1 = spec.reference_normal - spec.reference_normal.dot(t) * t;
    if (n1.norm() < 1e-9) throw InputError("swept mesh: reference normal is parallel to the centreline");
    n1.normalize();
    const Vec3 n2 = t.cross(n1);
    // Square [-1,1]² → disc by the elliptical-grid map (smooth, keeps mid-nodes interior).
    const double u = 2.0 * r[0] - 1.0, v = 2.0 * r[1] - 1.0;
    const double x = u * std::sqrt(1.0 - 0.5 * v * v), y = v * std::sqrt(1.0 - 0.5 * u * u);
    const Eigen::Vector2d ab = spec.half_axes_mm(s);
    return Vec3(c + ab[0] * x * n1 + ab[1] * y * n2);
  };
  return structured_mesh(spec.n_cells, frame_point);
}

void assign_axial_fibres(Mesh& mesh) {
  const GaussRule27& rule = gauss_rule27();
  for (int e = 0; e < mesh.n_elements(); ++e) {
    const Mat27x3 Xe = mesh.element_coordinates(e);
    for (int g = 0; g < n_gauss_points; ++g) {
      const Eigen::Matrix3d J0 = Xe.transpose() * rule.dN_dxi[g];  // ∂X/∂ξ
      mesh.tissue[e].fibre[g] = J0.col(2).normalized();
    }
  }
}

double reference_volume(const Mesh& mesh) {
  const GaussRule27& rule = gauss_rule27();
  double V = 0.0;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    const Mat27x3 Xe = mesh.element_coordinates(e);
    for (int g = 0; g < n_gauss_points; ++g) V += (Xe.transpose() * rule.dN_dxi[g]).determinant() * rule.weight[g];
  }
  return V;
}

}  // namespace elbow::fe
