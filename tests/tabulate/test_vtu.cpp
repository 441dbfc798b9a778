// The VTU writer: VTK's triquadratic-hexahedron node order (corners, edges 0-1, 1-2, 3-2,
// 0-3, 4-5, 5-6, 7-6, 4-7, 0-4, 1-5, 2-6, 3-7, faces −x +x −y +y −z +z, centre) and a file
// with the right counts.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "fe_core/hex27.hpp"
#include "model/vtu_output.hpp"

using namespace elbow;

TEST(Vtu, NodeOrderIsVtkTriquadraticHexahedron) {
  // VTK's parametric coordinates of its 27 nodes in [0,1]³.
  const double vtk_pcoords[27][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1},
                                     {0, 1, 1}, {.5, 0, 0}, {1, .5, 0}, {.5, 1, 0}, {0, .5, 0}, {.5, 0, 1}, {1, .5, 1},
                                     {.5, 1, 1}, {0, .5, 1}, {0, 0, .5}, {1, 0, .5}, {1, 1, .5}, {0, 1, .5}, {0, .5, .5},
                                     {1, .5, .5}, {.5, 0, .5}, {.5, 1, .5}, {.5, .5, 0}, {.5, .5, 1}, {.5, .5, .5}};
  bool used[27] = {};
  for (int k = 0; k < 27; ++k) {
    const int a = model::vtk_to_hex27(k);
    ASSERT_GE(a, 0);
    ASSERT_LT(a, 27);
    EXPECT_FALSE(used[a]);
    used[a] = true;
    const Eigen::Vector3d xi = fe::hex27_node_xi(a);
    for (int d = 0; d < 3; ++d) EXPECT_DOUBLE_EQ(0.5 * (xi[d] + 1.0), vtk_pcoords[k][d]) << "VTK node " << k;
  }
}

TEST(Vtu, FileHasPointsCellsAndFields) {
  fe::Mesh mesh = fe::box_mesh(fe::Vec3(2, 2, 4), {1, 1, 2});
  const fe::StaticSolver solver(mesh, {{mesh.face_nodes(fe::GridFace::zeta_min)}},
                                fe::MuscleLaw(fe::MuscleParams::biceps(), 0.0));
  const auto dir = std::filesystem::temp_directory_path() / ("elbow_vtu_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "block.vtu").string();
  model::write_vtu(path, solver, {std::vector<float>(2 * 27, 1.1f), {}, {}});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("NumberOfPoints=\"" + std::to_string(mesh.n_nodes()) + "\" NumberOfCells=\"2\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"fibre_stretch_mean\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"gamma_ST\""), std::string::npos);
  const std::size_t types_at = text.find("Name=\"types\" format=\"ascii\">\n29\n29\n</DataArray>");
  EXPECT_NE(types_at, std::string::npos);  // both cells are VTK_TRIQUADRATIC_HEXAHEDRON
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
  std::filesystem::remove_all(dir);
}

TEST(Vtu, RefusesToReplaceASymlinkOrDirectory) {
  fe::Mesh mesh = fe::box_mesh(fe::Vec3(2, 2, 4), {1, 1, 2});
  const fe::StaticSolver solver(mesh, {{mesh.face_nodes(fe::GridFace::zeta_min)}},
                                fe::MuscleLaw(fe::MuscleParams::biceps(), 0.0));
  const auto dir = std::filesystem::temp_directory_path() / ("elbow_vtu_link_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "a_directory.vtu");
  const std::string target = (dir / "target.txt").string(), link = (dir / "link.vtu").string();
  std::ofstream(target) << "keep";
  std::filesystem::create_symlink(target, link);
  EXPECT_THROW(model::write_vtu(link, solver, {}), InputError);
  EXPECT_THROW(model::write_vtu((dir / "a_directory.vtu").string(), solver, {}), InputError);
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  std::ifstream in(target);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep");
  std::filesystem::remove_all(dir);
}

TEST(Vtu, UndeformedMeshCarriesGivenCellFields) {
  const fe::Mesh mesh = fe::box_mesh(fe::Vec3(2, 2, 4), {1, 1, 2});
  const auto dir = std::filesystem::temp_directory_path() / ("elbow_vtu_cells_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "cells.vtu").string();
  model::write_vtu(path, mesh, {{}, {}, {{"fibre_stretch_change_mean", {0.25, -0.5}}}});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("Name=\"fibre_stretch_change_mean\" format=\"ascii\">\n0.25\n-0.5\n</DataArray>"), std::string::npos);
  // undeformed: the displacement of every node is zero
  const std::size_t u_at = text.find("Name=\"displacement_mm\" NumberOfComponents=\"3\" format=\"ascii\">\n0 0 0\n");
  EXPECT_NE(u_at, std::string::npos);
  // a field with the wrong length is refused before anything is written
  const std::string bad = (dir / "bad.vtu").string();
  EXPECT_THROW(model::write_vtu(bad, mesh, {{}, {}, {{"short", {1.0}}}}), InputError);
  EXPECT_FALSE(std::filesystem::exists(bad));
  EXPECT_FALSE(std::filesystem::exists(bad + ".tmp"));
  std::filesystem::remove_all(dir);
}
