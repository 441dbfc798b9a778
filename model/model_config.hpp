#pragma once
// The upper-limb model configuration (data/upper_limb.toml): materials, stress-free postures,
// geometry of bones and muscles, tissue zones, fibre angles, mesh resolution, contact
// penalty, solver tolerances, forearm length and lever-arm source. Parsed once, validated
// completely (unknown, missing, mistyped and out-of-range keys are errors naming the key),
// and identified by the SHA-256 of its canonical form (the tables carry it).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/domain.hpp"
#include "fe_core/bone.hpp"
#include "fe_core/material.hpp"
#include "fe_core/static_solver.hpp"

namespace elbow::model {

using Vec3 = Eigen::Vector3d;

// Where the tissue zones (γ^M, γ^ST, aponeurosis, pennation side) are evaluated.
enum class TissueZones {
  element_centres,  // each element takes the zone at its centre: the zones move with the mesh (files without the key, written before the zones were evaluated per Gauss point)
  gauss_points,     // zones are fixed regions of the body's own coordinates, evaluated per Gauss point
};

struct MuscleGeometry {
  Vec3 origin_mm;            // centre of the origin area (fixed to the humerus / scapula)
  Vec3 insertion_mm;         // centre of the insertion area at θ₀ (moves with the forearm)
  Vec3 belly_control_mm;     // control point of the quadratic centreline between the two
  // θ_s: the posture in which the muscle is meshed and stress-free, near its shortest length
  // (docs/model.md §4); the mesh's insertion area is insertion_mm carried there by R_x(θ_s − θ₀).
  double stress_free_angle_deg;
  std::array<double, 2> belly_half_axes_mm;   // cross-section semi-axes in the belly (medial–lateral, depth)
  std::array<double, 2> tendon_half_axes_mm;  // semi-axes at both tendon ends
  double origin_tendon_fraction;     // share of the length that is tendon at the origin (γ^M = 0)
  double insertion_tendon_fraction;  // ... at the insertion
  double transition_fraction;        // γ^M ramps 0 → 1 over this share next to each tendon
  double head_split_fraction;        // proximal share split into two heads with fat between (0: none)
  bool aponeurosis;                  // central third of the section along the belly has γ^M = 0.99 (docs/model.md §6)
  double pennation_deg;              // fibres rotated +/− this on the medial / lateral side
  std::array<int, 3> cells;          // elements across (medial–lateral), across (depth), along
  TissueZones tissue_zones = TissueZones::element_centres;  // optional key; absent: element centres
  // Elements along the body per zone segment (zone_segments), from the origin; their sum is
  // cells[2]. Optional key; empty (absent): cells[2] uniform in the body coordinate s.
  std::vector<int> cells_along_zones;
};

// Where the tissue changes along the body, as positions s ∈ [0, 1] from origin to insertion:
// 0, the ends of the origin tendon and transition, the end of the fat between the proximal heads,
// the start of the insertion transition and tendon, 1 — sorted, without repeats. Consecutive
// positions bound the zone segments that `cells_along_zones` counts elements for.
std::vector<double> zone_segments(const MuscleGeometry& g);
// Why g.cells_along_zones does not fit g (one count ≥ 1 per zone segment, summing to cells[2]),
// or "" when it does or is empty.
std::string cells_along_zones_error(const MuscleGeometry& g);

// A cylinder fixed to the humerus with its axis parallel to the hinge axis e_x.
struct WrapCylinder {
  Eigen::Vector2d centre_mm;  // (y, z) of the axis
  double radius_mm;
};

// The muscle's line of action for lever arms (docs/model.md §2, docs/calibration.md), like an OpenSim
// path with wrap objects: origin centroid → humerus via point → around the wrap cylinder → forearm via point
// → insertion centroid; every part between the two centroids is optional. Calibrated to the
// paper's polynomials (docs/calibration.md), it does not enter the FE solves.
struct LineOfAction {
  std::optional<Vec3> humerus_via_mm;
  std::optional<WrapCylinder> wrap;
  std::optional<Vec3> forearm_via_mm;  // at θ₀, carried by the forearm
};

struct MuscleConfig {
  fe::MuscleParams material;  // Table 1, fibre slack λ_s, connective share (docs/model.md §3–4)
  MuscleGeometry geometry;
  std::optional<LineOfAction> line_of_action;  // none: straight line between the attachment centroids
};

struct ContactConfig {
  bool enabled;
  double penalty_N_per_mm3;
  double onset_mm;  // δ of the cubic onset of the penalty traction (fe_core/contact.hpp)
};

struct SolverConfig {
  fe::NewtonOptions newton;
  double max_theta_step_deg;   // continuation step limits
  double max_alpha_step;
};

enum class LeverArmSource { model_geometry, paper_polynomial };

struct ModelConfig {
  double reference_angle_deg;  // θ₀, where every scenario starts and insertion_mm is given (docs/model.md §1)
  double forearm_length_mm;    // L_F
  LeverArmSource lever_arm_source;
  fe::HumerusParams humerus;  // the rigid bone the muscles touch (docs/model.md §5–6)
  ContactConfig contact;
  SolverConfig solver;
  MuscleConfig biceps, triceps;

  const MuscleConfig& muscle(const std::string& name) const;  // "biceps" | "triceps"
};

struct LoadedModel {
  ModelConfig config;
  std::string text;       // the file as read (stored in tables as model_config)
  std::string canonical;  // fixed-order, full-precision rendering of every parsed value
  std::string sha256;     // SHA-256 of canonical
};

// Reads TOML text into a configuration, each key checked for its type and range; source names
// the file in error messages. Throws elbow::InputError. What needs more than one key (a line
// of action usable over the whole θ range) is validate_model's (model/validate_model.hpp),
// and parse_model_config there does both.
LoadedModel parse_model_text(const std::string& text, const std::string& source);
// The model file's text as it is on disk; throws InputError if it cannot be read.
std::string read_model_file(const std::string& path);
// The shipped default configuration, upper_limb.toml in the data directory
// (common/data_files.hpp); throws InputError when there is none.
std::string default_model_path();

}  // namespace elbow::model
