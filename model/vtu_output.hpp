#pragma once
// ParaView output of a solved muscle state: the deformed hex27 mesh as VTK triquadratic
// hexahedra (ASCII .vtu) with displacement and contact pressure at the nodes and γ^M,
// γ^ST, fibre direction and fibre stretch (mean, min, max over the 27 Gauss points) per cell.
#include <string>
#include <vector>

#include "fe_core/static_solver.hpp"

namespace elbow::model {

struct VtuCellScalar {
  std::string name;
  std::vector<double> values;  // one per element
};

struct VtuFields {
  std::vector<float> fibre_stretch;     // [n_elements × 27], as in MuscleState
  std::vector<double> contact_pressure_MPa;  // per node (empty: not written)
  std::vector<VtuCellScalar> cell_scalars;   // further cell fields, written as given
};

// Contact pressure per node for display: the largest |t| of the 5×5 face Gauss points that
// lie nearest to each node of every contact face (fe::nearest_face_node), and the largest
// where faces meet; zero off the contact surface or with contact off.
std::vector<double> nodal_contact_pressure_MPa(const fe::StaticSolver& solver);

// Writes atomically (temp file + rename). Throws elbow::InputError if the path is unwritable.
void write_vtu(const std::string& path, const fe::StaticSolver& solver, const VtuFields& fields);
// The same file for the undeformed mesh (displacement zero), e.g. for fields read from a table,
// which stores no displacements.
void write_vtu(const std::string& path, const fe::Mesh& mesh, const VtuFields& fields);

// Position in our tensor-product hex27 order of VTK's node k (VTK_TRIQUADRATIC_HEXAHEDRON).
int vtk_to_hex27(int k);

}  // namespace elbow::model
