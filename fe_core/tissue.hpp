#pragma once
// Tissue description of one element: what the mesh stores and the element kernel reads.
#include <array>

#include <Eigen/Dense>

#include "fe_core/hex27.hpp"

namespace elbow::fe {

using Vec3 = Eigen::Vector3d;

struct ElementTissue {
  double gamma_M = 1.0;  // MODEL.md §3: 1 muscle, 0 tendon, between: transition zone
  int gamma_ST = 0;      // 1 = fat / other isotropic soft tissue
  std::array<Vec3, n_gauss_points> fibre;  // unit reference fibre direction per Gauss point
};

}  // namespace elbow::fe
