#pragma once
// Lever arms of the model's own geometry by tendon excursion (An et al. 1984, MODEL.md §2):
// L(θ) = |P(θ) − O| between the centroids of the origin area O and of the insertion area
// P(θ) = R_x(θ − θ₀) P₀, and l = −dL/dθ (θ in radians), positive for a flexor.
#include <vector>

#include "equilibrium/table_file.hpp"
#include "tabulate/model_config.hpp"

namespace elbow::model {

struct AttachmentPoints {
  Vec3 origin_mm, insertion_mm;  // area centroids, insertion at θ₀
};

// Centroids of the origin and insertion node sets of a muscle's mesh.
AttachmentPoints attachment_points(const MuscleGeometry& geometry);

// −dL/dθ in mm at θ (degrees) for insertion points carried by the forearm.
double tendon_excursion_lever_arm_mm(const AttachmentPoints& a, double reference_angle_deg, double theta_deg);

// Both muscles' lever arms on a θ axis, ready for a table's /lever_arms (source "model-geometry").
eq::LeverArmTable model_lever_arms(const ModelConfig& config, const std::vector<double>& theta_deg);

}  // namespace elbow::model
