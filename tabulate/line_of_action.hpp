#pragma once
// The length and lever arm of a muscle's line of action (MODEL.md §2) that may wrap around a
// cylinder fixed to the humerus, as OpenSim's wrap objects do: origin O → humerus via point H
// → shortest path around the cylinder → forearm via point F → insertion P. O, H and the
// cylinder stay with the humerus; F and P are given at θ₀ and turn with the forearm by
// R_x(θ − θ₀). Only the segment from the last humerus point A (H or O) to the first forearm
// point B (F or P) changes length, so only it meets the cylinder. Points may have different x:
// the wrapped segment is then a helix on the cylinder (the y–z path unrolled, x linear in it).
// The path bends round the side of the axis the straight segment passes on; where that segment
// runs through the cylinder's axis the side flips and the lever arm jumps (a fitted path keeps
// clear of that over its θ range).
#include "tabulate/model_config.hpp"

namespace elbow::model {

struct MusclePath {
  Vec3 origin_mm, insertion_mm;  // attachment centroids, insertion at θ₀
  LineOfAction line;             // empty: the straight line O → P
};

struct PathState {
  bool valid = true;           // false: a forearm point is inside the cylinder (no tangent exists)
  bool wrapped = false;        // the A → B segment goes round the cylinder
  double length_mm = 0.0;      // O → … → P
  double lever_arm_mm = 0.0;   // −dL/dθ, θ in radians (positive for a flexor)
  double wrap_angle_rad = 0.0; // arc on the cylinder (0 when not wrapped)
};

// The path at θ (degrees) with the forearm points given at reference_angle_deg.
PathState evaluate_path(const MusclePath& path, double reference_angle_deg, double theta_deg);

}  // namespace elbow::model
