#pragma once
// The stretched-block problem shared by `elbow block` and `elbow demo`.
#include <array>
#include <string>

#include "fe_core/static_solver.hpp"

namespace elbow::app {

struct BlockResult {
  double force_N = 0.0;        // reaction along the fibre on the stretched face
  double closed_form_N = 0.0;  // uniaxial 3D-law stress times the current area
  fe::PathReport report;
  int n_dofs = 0, n_nonzeros = 0;
  std::array<double, 3> size_mm{10.0, 10.0, 20.0};
  double wall_s = 0.0;
};

// Validates its input (throws elbow::InputError) and solves.
BlockResult solve_block(const std::string& muscle, double stretch, double alpha, const std::array<int, 3>& cells);

}  // namespace elbow::app
