#pragma once
// The fibre-stretch fields of a force table (`elbow tabulate --fields`) as a ParaView time
// series: one VTU file per θ node of one activation column, collected by a .pvd file whose
// timestep is θ in degrees. The table stores no displacements, so every file shows the
// undeformed (stress-free) mesh with that state's fields as cell data (docs/exports.md).
#include <optional>
#include <string>
#include <vector>

#include "equilibrium/force_source.hpp"
#include "equilibrium/table_file.hpp"
#include "fe_core/mesh.hpp"

namespace elbow::app {

struct FieldSelection {
  eq::Muscle muscle = eq::Muscle::biceps;
  double alpha = 0.0;                 // must be one of the muscle's α nodes
  std::optional<double> theta_deg;    // one θ node only; all of them when empty
};

struct FieldExportReport {
  std::vector<std::string> vtu_files;       // written, in θ order
  std::vector<double> skipped_theta_deg;    // not converged (with or without contact): no file
};

// Throws InputError unless the table holds fibre_stretch for the muscle.
void require_fields(const eq::ForceTable& table, eq::Muscle muscle);

// Index of value in axis (within 1e-6), or InputError naming what and the nodes.
std::size_t grid_index(const std::vector<double>& axis, double value, const std::string& what);

// Writes "<stem>_<k>.vtu" for every converged θ node of the selection beside pvd_path, then
// pvd_path itself (atomically, last). Throws InputError if the table lacks fibre_stretch for the
// muscle or the mesh does not have the table's element count; NotConverged if no node is left.
FieldExportReport export_fields(const eq::ForceTable& table, const fe::Mesh& mesh, const FieldSelection& selection,
                                const std::string& pvd_path);

}  // namespace elbow::app
