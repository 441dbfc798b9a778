#pragma once
// Tissue description of one element: what the mesh stores and the element kernel reads.
// Every field is per Gauss point, so that tissue zones can follow the body's own coordinates
// rather than the mesh (a uniform refinement then leaves the tissue where it was).
#include <array>

#include <Eigen/Dense>

#include "fe_core/hex27.hpp"

namespace elbow::fe {

using Vec3 = Eigen::Vector3d;

struct ElementTissue {
  ElementTissue() { set_uniform(1.0, 0); }
  // The same γ^M, γ^ST at every Gauss point of the element.
  void set_uniform(double gamma_M_all, int gamma_ST_all) {
    gamma_M.fill(gamma_M_all);
    gamma_ST.fill(gamma_ST_all);
  }

  std::array<double, n_gauss_points> gamma_M;  // docs/model.md §3: 1 muscle, 0 tendon, between: transition zone
  std::array<int, n_gauss_points> gamma_ST;    // 1 = fat / other isotropic soft tissue
  std::array<Vec3, n_gauss_points> fibre;      // unit reference fibre direction per Gauss point
};

}  // namespace elbow::fe
