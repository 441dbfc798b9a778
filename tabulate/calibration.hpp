#pragma once
// Calibration of the parametric geometry against the paper (issue 3, MODEL.md §4, §8).
// The paper meshed the Visible Human; our muscles are parametric, so a small set of
// knobs per muscle is fitted with NLopt (BOBYQA) to
//   1. the paper's force tables on a spread of (θ, α) grid points (primary),
//   2. the reference state of MODEL.md §8 (θ = 70°, α_B = 0.8858, α_T = 0.29) as a term
//      of its own: the equilibrium scenarios start there, and the grid has no 70° point,
//   3. the mean fibre stretch at θ₀, α = 0 (biceps 1.146, triceps 1.071; weak weight,
//      MODEL.md §4 explains why it conflicts with 1).
// The knobs: λ_pre (fibre pre-stretch), section_scale (belly and tendon cross-section),
// tendon_scale (share of the length that is tendon at either end), tendon_section_scale
// (the tendons' cross-section on top of section_scale: thinner tendons make the unit more
// compliant in series, which lowers the stretched passive force without the belly's active
// force; session 9).
#include <string>
#include <vector>

#include "equilibrium/table_file.hpp"
#include "tabulate/model_config.hpp"

namespace elbow::model {

struct MuscleKnobs {
  double lambda_pre = 1.3;
  double section_scale = 1.0;
  double tendon_scale = 1.0;
  double tendon_section_scale = 1.0;
};

// base with the knobs applied (section and tendon scales relative to base's values).
MuscleConfig apply_knobs(const MuscleConfig& base, const MuscleKnobs& knobs);

struct ComparisonPoint {
  double theta_deg, alpha;
  double paper_N, model_N;
  bool converged;
  double relative_error() const;  // (model − paper) / max(paper, 50 N); 1 if not converged
};

struct Comparison {
  std::vector<ComparisonPoint> points;
  double rms_relative = 0.0, max_relative = 0.0;
  int n_failed = 0;
  double mean_stretch_all = 0.0, mean_stretch_muscle = 0.0;  // at θ₀, α = 0
  double wall_s = 0.0;
};

// Solves the muscle at every (θ, α) of the grid (continuation in a snake order: α up at
// one θ, down at the next) and compares with the paper's table (bicubic interpolation of
// its grid, exact at its nodes).
Comparison compare_with_paper(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                              const std::vector<double>& theta_deg, const std::vector<double>& alpha);

// The same comparison for a tabulated table (e.g. `elbow tabulate`'s output) instead of new
// solves: every (θ, α) must be a node of the table (InputError otherwise); mean stretches
// are NaN (a table does not hold them).
Comparison compare_table_with_paper(const eq::ForceTable& table, const std::string& muscle,
                                    const eq::ForceTable& paper, const std::vector<double>& theta_deg,
                                    const std::vector<double>& alpha);

// MODEL.md §8: the paper's reference state of one muscle.
struct ReferenceState {
  double theta_deg, alpha;
};
ReferenceState paper_reference_state(const std::string& muscle);

struct CalibrationOptions {
  std::vector<double> theta_deg{10, 50, 90, 130, 150};
  std::vector<double> alpha{0.0, 1.0};  // B and T are close to linear in α (paper tables)
  double stretch_weight = 0.05;
  // The reference state's squared relative error weighs as much as the grid's mean square:
  // 1 makes a 5 % miss there cost what a 5 % RMS over the grid costs. 0 drops the term (and
  // its solve): the objective of sessions 1–8.
  double reference_weight = 1.0;
  int max_evaluations = 16;
};

// f = RMS(grid)² + w_ref · r_ref² + w_stretch · ((mean stretch − target) / target)², with
// r_ref the reference point's relative error (ComparisonPoint; 1 if it failed) and a failed
// reference state at θ₀ (NaN stretch) counted as a 100 % stretch miss, never as NaN.
// `reference` is ignored when options.reference_weight is 0; otherwise it holds one point.
double calibration_objective(const Comparison& grid, const Comparison& reference, double target_stretch,
                             const CalibrationOptions& options);

struct CalibrationResult {
  MuscleKnobs start, best;
  double objective = 0.0;
  int n_evaluations = 0;
  std::string status;
  Comparison fit;        // the best knobs on the calibration points
  Comparison reference;  // ... and at the reference state (empty if reference_weight is 0)
};

CalibrationResult calibrate_muscle(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                                   const CalibrationOptions& options);

// The model file's text with one muscle's calibrated values written in place (comments and
// layout kept): lambda_pre, belly/tendon half-axes and tendon fractions.
std::string write_knobs_into(const std::string& toml_text, const std::string& muscle, const MuscleConfig& calibrated);

}  // namespace elbow::model
