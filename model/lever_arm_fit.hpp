#pragma once
// Calibration of a muscle's line of action (model/line_of_action.hpp) to the paper's lever-arm
// polynomials (docs/model.md §2, eqs. 25–26): NLopt (Sbplx, several deterministic starts) minimises
// the largest |l_model − l_paper| over θ = 10…150° in anatomically bounded boxes, with every
// forearm point of the path kept min_clearance_mm off the wrap cylinder over 10…150° (an exact
// penalty in the objective; docs/calibration.md, "Lever arms"). The path's ends stay the mesh's attachment centroids; the
// wrap cylinder and, unless cylinder_only, both via points are fitted.
#include <optional>
#include <string>
#include <vector>

#include "model/line_of_action.hpp"
#include "model/model_config.hpp"

namespace elbow::model {

// Anatomical bounds of the fit (mm, frame of docs/model.md §1; forearm points at θ₀ in the forearm's
// own frame: "along" from the hinge axis down the forearm, "across" anterior of its axis). Via
// points stay on the muscle's own side of the bones: anterior for the biceps, posterior for the
// triceps (bounds_for).
struct LeverArmFitBounds {
  double radius_lo = 5.0, radius_hi = 40.0;          // wrap radius: trochlea to the elbow's soft-tissue bulk
  double centre_lo = -30.0, centre_hi = 30.0;        // wrap axis (y and z) within 30 mm of the hinge axis
  double humerus_y_lo = -50.0, humerus_y_hi = 50.0;  // humerus via: within 50 mm of the shaft ...
  double humerus_z_lo = 10.0, humerus_z_hi = 290.0;  // ... between the elbow and the shoulder
  double forearm_along_lo = 0.0, forearm_along_hi = 80.0;      // forearm via: proximal third of the forearm ...
  double forearm_across_lo = -40.0, forearm_across_hi = 40.0;  // ... within 40 mm of its axis ...
  double forearm_x = 25.0;  // ... and of the humerus's mid-plane (|x|): the path then winds helically
};

// The bounds above restricted to the muscle's side: biceps anterior (humerus via y ≥ 10 mm, clear of
// the shaft; forearm via across ≥ 0), triceps posterior (the mirror image).
LeverArmFitBounds bounds_for(const std::string& muscle);

struct LeverArmFitOptions {
  std::vector<double> theta_deg;  // empty: 10…150 every 1°
  bool cylinder_only = false;     // fit only the cylinder (via points removed)
  int starts = 1024;              // deterministic (Halton) starting points in the box (128 leave the triceps at 2.5 mm)
  int max_evaluations = 3000;     // NLopt evaluations per run (three runs per start, then the polish)
  double min_clearance_mm = 0.5;  // forearm via point and insertion vs the cylinder, θ = 10…150°
  std::optional<LeverArmFitBounds> bounds;  // none: bounds_for(muscle)
};

struct LeverArmFitResult {
  LineOfAction line;
  double max_error_mm = 0.0;    // max |l − l_paper| at the best point (+∞: the path is not usable)
  double min_clearance_mm = 0.0;      // of the forearm points from the cylinder over 10…150°
  double clearance_theta_deg = 0.0;   // where it is smallest ...
  std::string clearance_point;        // ... and for which point ("forearm_via_mm" or "insertion")
  bool feasible = false;        // usable path (check_path), max error finite and below the penalty, clearance kept
  double straight_max_error_mm = 0.0;  // the straight centroid line, for comparison
  int n_evaluations = 0;
  int best_start = -1;
  std::string status;           // NLopt's status of the best start
};

// The objective of a path that is not usable (a point in the cylinder, coincident points): far
// worse than any real path's error.
inline constexpr double kUnusablePathPenalty = 1e3;

// The paper's lever arm of "biceps" or "triceps" at θ (degrees), mm.
double paper_lever_arm_mm(const std::string& muscle, double theta_deg);

// max over theta_deg of |l_path − l_paper|; +∞ if the path is invalid at any θ.
double max_lever_arm_error_mm(const MusclePath& path, const std::string& muscle, double reference_angle_deg,
                              const std::vector<double>& theta_deg);

LeverArmFitResult fit_line_of_action(const ModelConfig& config, const std::string& muscle,
                                     const LeverArmFitOptions& options);

// The model file's text with [<muscle>.line_of_action] replaced by (or, if absent, inserted
// after [<muscle>.geometry] as) a freshly written section holding line.
std::string write_line_of_action_into(const std::string& toml_text, const std::string& muscle, const LineOfAction& line);

// The model file's text without its [<muscle>.line_of_action] section (if any): the fit reads the
// model this way, so a path that the model checks reject can still be refitted.
std::string remove_line_of_action(const std::string& toml_text, const std::string& muscle);

}  // namespace elbow::model
