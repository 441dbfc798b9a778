#pragma once
// Lever arms of the model's own geometry by tendon excursion (An et al. 1984, docs/model.md §2):
// L(θ) = |P(θ) − O| between the centroids of the origin area O and of the insertion area
// P(θ) = R_x(θ − θ₀) P₀, and l = −dL/dθ (θ in radians), positive for a flexor. A muscle with a
// [<muscle>.line_of_action] replaces the straight line by its wrapping path between the same
// centroids (model/line_of_action.hpp; docs/model.md §2, docs/calibration.md "Lever arms").
#include <string>
#include <vector>

#include "equilibrium/table_file.hpp"
#include "model/line_of_action.hpp"
#include "model/model_config.hpp"

namespace elbow::model {

struct AttachmentPoints {
  Vec3 origin_mm, insertion_mm;  // area centroids, insertion at θ₀
};

// Centroids of the origin and insertion node sets of a muscle's mesh.
AttachmentPoints attachment_points(const MuscleGeometry& geometry);

// −dL/dθ in mm at θ (degrees) of the straight line, for insertion points carried by the forearm.
// Not used by the product (model_lever_arms goes through evaluate_path, which covers the
// straight line too): kept as docs/model.md §2's formula written out on its own, an independent
// oracle for the tests of the path code.
double tendon_excursion_lever_arm_mm(const AttachmentPoints& a, double reference_angle_deg, double theta_deg);

// The muscle's path: its mesh's attachment centroids and its line of action (if any).
MusclePath muscle_path(const MuscleConfig& muscle);

// −dL/dθ in mm of the path at θ (degrees); InputError (naming the muscle) if a forearm point
// enters the wrap cylinder.
double path_lever_arm_mm(const MusclePath& path, const std::string& muscle, double reference_angle_deg,
                         double theta_deg);

// Both muscles' lever arms on a θ axis, ready for a table's /lever_arms (source "model-geometry").
eq::LeverArmTable model_lever_arms(const ModelConfig& config, const std::vector<double>& theta_deg);

}  // namespace elbow::model
