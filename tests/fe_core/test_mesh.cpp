// Structured hex27 meshes: counts, faces, pressure connectivity, volumes of boxes and swept
// bodies, axial fibres, and rejection of inverted reference elements.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "fe_core/mesh.hpp"

using namespace elbow::fe;

TEST(Mesh, BoxCountsFacesAndVolume) {
  const Mesh mesh = box_mesh(Vec3(3, 4, 5), {2, 3, 4});
  EXPECT_EQ(mesh.n_nodes(), 5 * 7 * 9);
  EXPECT_EQ(mesh.n_elements(), 2 * 3 * 4);
  EXPECT_EQ(mesh.n_pressure_nodes, 3 * 4 * 5);
  EXPECT_NEAR(reference_volume(mesh), 60.0, 1e-12);
  EXPECT_EQ(mesh.face_nodes(GridFace::xi_min).size(), 7u * 9u);
  EXPECT_EQ(mesh.face_nodes(GridFace::zeta_max).size(), 5u * 7u);
  for (int n : mesh.face_nodes(GridFace::eta_max)) EXPECT_NEAR(mesh.X[n][1], 4.0, 1e-14);
  for (int n : mesh.face_nodes(GridFace::zeta_min)) EXPECT_NEAR(mesh.X[n][2], 0.0, 1e-14);
}

// Each pressure node sits on one displacement corner node, the same one from every element.
TEST(Mesh, PressureNodesAreSharedCorners) {
  const Mesh mesh = box_mesh(Vec3(1, 1, 1), {2, 2, 3});
  std::map<int, int> pressure_to_node;
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int c = 0; c < n_hex8_nodes; ++c) {
      const int q = mesh.pressure_elements[e][c], n = mesh.elements[e][corner_node(c)];
      ASSERT_GE(q, 0);
      ASSERT_LT(q, mesh.n_pressure_nodes);
      const auto [it, inserted] = pressure_to_node.emplace(q, n);
      EXPECT_EQ(it->second, n) << "pressure node " << q;
    }
  EXPECT_EQ(int(pressure_to_node.size()), mesh.n_pressure_nodes);
}

// A straight elliptic cylinder: volume → π a b L under refinement (the curved boundary is
// interpolated quadratically), fibres along the axis.
TEST(Mesh, SweptEllipticCylinderVolumeAndFibres) {
  const double a = 6.0, b = 4.0, L = 30.0, exact = M_PI * a * b * L;
  double previous_error = 1.0;
  for (int n : {2, 4}) {
    SweptBodySpec spec;
    spec.centreline = [L](double s) { return Vec3(0, 0, L * s); };
    spec.half_axes_mm = [a, b](double) { return Eigen::Vector2d(a, b); };
    spec.n_cells = {n, n, 3};
    const Mesh mesh = swept_mesh(spec);
    const double error = std::abs(reference_volume(mesh) / exact - 1.0);
    EXPECT_LT(error, 1e-2) << n;
    EXPECT_LT(error, 0.5 * previous_error) << n;
    previous_error = error;
    for (const ElementTissue& t : mesh.tissue)
      for (const Vec3& f : t.fibre) EXPECT_NEAR((f - Vec3::UnitZ()).norm(), 0.0, 1e-9);
  }
}

TEST(Mesh, InvertedReferenceElementIsRejected) {
  SweptBodySpec spec;
  spec.centreline = [](double s) { return Vec3(0, 0, 10.0 * s); };
  spec.half_axes_mm = [](double) { return Eigen::Vector2d(-3.0, 2.0); };  // mirrored section
  EXPECT_THROW(swept_mesh(spec), elbow::InputError);
  EXPECT_THROW(box_mesh(Vec3(1, 1, 0), {1, 1, 1}), elbow::InputError);  // flat box
}
