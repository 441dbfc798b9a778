#pragma once
// Parametric muscle meshes (docs/model.md §6): a hex27 body swept along a quadratic centreline
// from the origin area to the insertion area at θ₀, with tendon → transition → muscle
// zones (γ^M), fat between proximal heads (γ^ST = 1), an optional aponeurosis row
// (γ^M = 0.99) and fibres along the axis, rotated ± the pennation angle either side of it.
// The zones are sampled per element or per Gauss point (MuscleGeometry::tissue_zones).
#include <vector>

#include "fe_core/mesh.hpp"
#include "model/model_config.hpp"

namespace elbow::model {

struct MuscleMesh {
  fe::Mesh mesh;
  std::vector<int> origin_nodes;     // fixed (ζ_min face)
  std::vector<int> insertion_nodes;  // moved with the forearm (ζ_max face)
};

// Centreline point at s ∈ [0, 1] (quadratic Bézier through the belly control point).
Vec3 muscle_centreline(const MuscleGeometry& g, double s);
// Position s along the body of the swept mesh's logical coordinate u ∈ [0, 1]: u itself, or with
// MuscleGeometry::cells_along_zones piecewise linear, so that the zone boundaries are element faces.
double body_position_at(const MuscleGeometry& g, double u);
// γ^M along the muscle at s: 0 in the tendons, a smooth ramp through the transitions, 1 in the belly.
double muscle_fraction_at(const MuscleGeometry& g, double s);

MuscleMesh build_muscle_mesh(const MuscleGeometry& g);
// The mesh a muscle model solves on: swept with its insertion area at the stress-free posture
// θ_s, i.e. insertion_mm (given at θ₀) carried by R_x(θ_s − θ₀) (docs/model.md §1, §4).
MuscleMesh build_stress_free_mesh(const MuscleGeometry& g, double reference_angle_deg);

}  // namespace elbow::model
