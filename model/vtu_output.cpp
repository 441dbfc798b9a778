#include "model/vtu_output.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "equilibrium/output_file.hpp"
#include "fe_core/contact.hpp"
#include "common/errors.hpp"

namespace elbow::model {
namespace {

// VTK's hex27 order as (i, j, k) ∈ {0, 1, 2}³ grid positions: corners, the 12 edge
// midpoints, the 6 face centres (−x, +x, −y, +y, −z, +z) and the centre (VTK file formats, cell type 29).
constexpr int vtk_ijk[27][3] = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {2, 2, 2},
                                {0, 2, 2}, {1, 0, 0}, {2, 1, 0}, {1, 2, 0}, {0, 1, 0}, {1, 0, 2}, {2, 1, 2},
                                {1, 2, 2}, {0, 1, 2}, {0, 0, 1}, {2, 0, 1}, {2, 2, 1}, {0, 2, 1}, {0, 1, 1},
                                {2, 1, 1}, {1, 0, 1}, {1, 2, 1}, {1, 1, 0}, {1, 1, 2}, {1, 1, 1}};

}  // namespace

std::vector<double> nodal_contact_pressure_MPa(const fe::StaticSolver& solver) {
  const fe::Mesh& mesh = solver.mesh();
  std::vector<double> p(mesh.n_nodes(), 0.0);
  if (!solver.contact_enabled()) return p;
  const std::vector<fe::FaceContactResult> results = solver.contact_faces();
  const std::vector<fe::BoundaryFace>& faces = solver.contact().faces;
  for (std::size_t i = 0; i < faces.size() && i < results.size(); ++i)
    for (int q = 0; q < fe::n_face_points; ++q) {
      const int node = mesh.elements[faces[i].element][faces[i].local_nodes[fe::nearest_face_node(q)]];
      p[node] = std::max(p[node], results[i].traction_MPa[q]);
    }
  return p;
}

int vtk_to_hex27(int k) { return vtk_ijk[k][0] + 3 * vtk_ijk[k][1] + 9 * vtk_ijk[k][2]; }

namespace {

template <typename Position>
void write_vtu_file(const std::string& path, const fe::Mesh& mesh, Position node_position, const VtuFields& fields) {
  const int n_nodes = mesh.n_nodes(), n_el = mesh.n_elements();
  for (const VtuCellScalar& c : fields.cell_scalars)
    if (c.values.size() != std::size_t(n_el))
      throw InputError(path + ": cell field " + c.name + " has " + std::to_string(c.values.size()) + " values for " +
                       std::to_string(n_el) + " cells");
  eq::check_output_path(path);  // never replace a symlink, device or directory
  const std::string tmp = eq::temporary_path(path);
  std::ofstream out(tmp);
  if (!out) throw InputError(path + ": cannot write VTU file");
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << n_nodes << "\" NumberOfCells=\"" << n_el << "\">\n";
  out << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int n = 0; n < n_nodes; ++n) {
    const fe::Vec3 x = node_position(n);
    out << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
  }
  out << "</DataArray></Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int e = 0; e < n_el; ++e) {
    for (int k = 0; k < 27; ++k) out << mesh.elements[e][vtk_to_hex27(k)] << (k == 26 ? '\n' : ' ');
  }
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (int e = 0; e < n_el; ++e) out << 27 * (e + 1) << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int e = 0; e < n_el; ++e) out << "29\n";
  out << "</DataArray>\n</Cells>\n<PointData Vectors=\"displacement_mm\">\n"
      << "<DataArray type=\"Float64\" Name=\"displacement_mm\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int n = 0; n < n_nodes; ++n) {
    const fe::Vec3 u = node_position(n) - mesh.X[n];
    out << u[0] << ' ' << u[1] << ' ' << u[2] << '\n';
  }
  out << "</DataArray>\n";
  if (!fields.contact_pressure_MPa.empty()) {
    out << "<DataArray type=\"Float64\" Name=\"contact_pressure_MPa\" format=\"ascii\">\n";
    for (double p : fields.contact_pressure_MPa) out << p << '\n';
    out << "</DataArray>\n";
  }
  out << "</PointData>\n<CellData Scalars=\"fibre_stretch_mean\">\n";
  const auto cell_scalar = [&](const char* name, auto value) {
    out << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (int e = 0; e < n_el; ++e) out << value(e) << '\n';
    out << "</DataArray>\n";
  };
  // Tissue is per Gauss point; a cell shows its centre point's (as for the fibre direction below).
  cell_scalar("gamma_M", [&](int e) { return mesh.tissue[e].gamma_M[13]; });
  cell_scalar("gamma_ST", [&](int e) { return double(mesh.tissue[e].gamma_ST[13]); });
  if (fields.fibre_stretch.size() == std::size_t(n_el) * 27) {
    const auto stat = [&](int e, int which) {
      double lo = 1e300, hi = -1e300, sum = 0;
      for (int q = 0; q < 27; ++q) {
        const double v = fields.fibre_stretch[std::size_t(e) * 27 + q];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        sum += v;
      }
      return which == 0 ? sum / 27 : (which == 1 ? lo : hi);
    };
    cell_scalar("fibre_stretch_mean", [&](int e) { return stat(e, 0); });
    cell_scalar("fibre_stretch_min", [&](int e) { return stat(e, 1); });
    cell_scalar("fibre_stretch_max", [&](int e) { return stat(e, 2); });
  }
  for (const VtuCellScalar& c : fields.cell_scalars) cell_scalar(c.name.c_str(), [&](int e) { return c.values[e]; });
  out << "<DataArray type=\"Float64\" Name=\"fibre_direction\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int e = 0; e < n_el; ++e) {
    const fe::Vec3 a = mesh.tissue[e].fibre[13];  // the element's centre Gauss point
    out << a[0] << ' ' << a[1] << ' ' << a[2] << '\n';
  }
  out << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  out.close();
  if (!out) throw InputError(path + ": writing the VTU file failed");
  eq::commit_temporary(tmp, path);
}

}  // namespace

void write_vtu(const std::string& path, const fe::StaticSolver& solver, const VtuFields& fields) {
  write_vtu_file(path, solver.mesh(), [&](int n) { return solver.node_position(n); }, fields);
}

void write_vtu(const std::string& path, const fe::Mesh& mesh, const VtuFields& fields) {
  write_vtu_file(path, mesh, [&](int n) { return mesh.X[n]; }, fields);
}

}  // namespace elbow::model
