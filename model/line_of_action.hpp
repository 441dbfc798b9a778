#pragma once
// The length and lever arm of a muscle's line of action that may wrap around a cylinder fixed
// to the humerus, as OpenSim's wrap objects do (docs/model.md §2; docs/calibration.md, "Lever
// arms"); without a [<muscle>.line_of_action] table the path is that straight line. The path: origin O → humerus via point H
// → shortest path around the cylinder → forearm via point F → insertion P. O, H and the
// cylinder stay with the humerus; F and P are given at θ₀ and turn with the forearm by
// R_x(θ − θ₀). Only the segment from the last humerus point A (H or O) to the first forearm
// point B (F or P) changes length, so only it meets the cylinder. Points may have different x:
// the wrapped segment is then a helix on the cylinder (the y–z path unrolled, x linear in it).
// The path bends round the side of the axis the straight segment passes on; where that segment
// runs through the cylinder's axis the side flips and the lever arm jumps (a fitted path keeps
// clear of that over its θ range).
#include <optional>
#include <string>

#include "model/model_config.hpp"

namespace elbow::model {

struct MusclePath {
  Vec3 origin_mm, insertion_mm;  // attachment centroids, insertion at θ₀
  LineOfAction line;             // empty: the straight line O → P
};

struct PathState {
  // false: the wrapped segment's humerus end A or forearm end B is inside the cylinder (no
  // tangent exists), or A and B coincide (0/0 lever arm). Other path points are not looked at
  // here; check_path (called when the model file is parsed) rejects every such path over θ's range.
  bool valid = true;
  bool wrapped = false;        // the A → B segment goes round the cylinder
  double length_mm = 0.0;      // O → … → P
  double lever_arm_mm = 0.0;   // −dL/dθ, θ in radians (positive for a flexor)
  double wrap_angle_rad = 0.0; // arc on the cylinder (0 when not wrapped)
};

// The path at θ (degrees) with the forearm points given at reference_angle_deg.
PathState evaluate_path(const MusclePath& path, double reference_angle_deg, double theta_deg);

// Exact extremes over θ ∈ [lo, hi] (degrees): a forearm point keeps its distance ρ from the
// hinge axis, so its distance from a humerus-fixed axis or point is smallest at an end of the
// range or where it passes the direction of that axis (law of cosines).
// The smallest y–z distance from the line through c parallel to the hinge axis of the forearm
// point p (given at reference_angle_deg); *at_deg gets the θ where it occurs.
double min_axis_distance_mm(const Vec3& p, const Eigen::Vector2d& c, double reference_angle_deg, double lo_deg,
                            double hi_deg, double* at_deg = nullptr);

// The smallest distance between the wrap cylinder's surface and the path's forearm points (the
// forearm via point and the insertion) over θ ∈ [lo, hi]; negative inside; +∞ without a
// cylinder. *at_deg and *which ("forearm_via_mm" or "insertion") locate it.
double min_cylinder_clearance_mm(const MusclePath& path, double reference_angle_deg, double lo_deg, double hi_deg,
                                 double* at_deg = nullptr, std::string* which = nullptr);

struct PathProblem {
  std::string key;     // the [<muscle>.line_of_action] key to blame (empty: the table as a whole)
  std::string reason;  // e.g. "enters the wrap cylinder (deepest at theta = 72.80 deg, theta 10..150 deg)"
};

// Points closer than this are taken as coincident (their segment has no direction).
inline constexpr double kCoincidentMm = 1e-3;

// The first reason the path is not usable over θ ∈ [lo, hi], if any: a path point inside the
// cylinder (a humerus point at all, a forearm point at any θ of the range, exactly), or two
// consecutive path points closer than kCoincidentMm (origin–humerus via, the ends of the
// segment that changes length at any θ, forearm via–insertion).
std::optional<PathProblem> check_path(const MusclePath& path, double reference_angle_deg, double lo_deg, double hi_deg);

}  // namespace elbow::model
