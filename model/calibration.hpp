#pragma once
// Calibration of the parametric muscles against the paper (docs/model.md §4, §8). The paper meshed
// the Visible Human; our muscles are parametric, so a small set of knobs per muscle is fitted
// with NLopt (a global CRS2 stage over the whole box, then BOBYQA from its best point) to
//   1. the paper's force tables by docs/model.md §8's column metric: e_j = RMS_θ(F − F_paper) /
//      max_θ F_paper for every α column, the passive column (α = 0) and the active one
//      (F(1) − F(0)), on a spread of θ (primary);
//   2. the reference state of docs/model.md §8 (θ = 70°, α_B = 0.8858, α_T = 0.29) as a term of its
//      own: the equilibrium scenarios start there, and the calibration θ need not include it;
//   3. the mean fibre stretch over muscle tissue at θ₀ = 60°, α = 0 (biceps 1.146, triceps 1.071).
// The knobs (docs/calibration.md): the stress-free posture θ_s, the fibre slack λ_s, the
// connective-tissue share of the belly, section_scale (belly and tendon cross-section),
// tendon_scale (share of the length that is tendon at either end, which sets the fibre length)
// and tendon_section_scale (the tendons' cross-section on top of section_scale).
#include <string>
#include <utility>
#include <vector>

#include "equilibrium/table_file.hpp"
#include "model/model_config.hpp"

namespace elbow::model {

struct MuscleKnobs {
  double stress_free_angle_deg = 150.0;  // θ_s
  double fibre_slack = 1.0;              // λ_s
  double connective_share = 0.0;
  double section_scale = 1.0;
  double tendon_scale = 1.0;
  double tendon_section_scale = 1.0;
};
// The knobs of a muscle's configuration as it is (scales 1).
MuscleKnobs knobs_of(const MuscleConfig& m);
// Their bounds (docs/calibration.md): θ_s within 15° of the muscle's shortest length (biceps
// 150°, triceps 10°) and inside the range, λ_s in [0.8, 1], the share in [0, 0.8], the scales as
// in the fit's box.
std::pair<MuscleKnobs, MuscleKnobs> knob_bounds(const std::string& muscle);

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

// docs/model.md §8's column metric over the points of a comparison (a θ × α grid): e_j per α column,
// the passive (α = 0) and active (α = 1 minus α = 0) figures, and the mean of e_j over α ≥ 0.5.
// A point that did not converge counts as an error of the column's maximum paper force. The
// passive and active figures are NaN when the grid has no α = 0 or α = 1 column.
struct ColumnErrors {
  std::vector<double> alpha, e;
  double passive = 0.0, active = 0.0, mean_high = 0.0;
};
ColumnErrors column_errors(const Comparison& c);

// The shape features of docs/model.md §8 on a comparison's model forces (a θ × α grid).
struct ShapeFeatures {
  int theta_rises = 0;         // places where F rises with θ (biceps: should fall everywhere)
  int alpha_falls = 0;         // places where F falls with rising α (should never)
  double at_max_theta_passive_N = 0.0;  // F(θ_max, 0): biceps below 10 N at 150°
  double passive_ratio = 0.0;  // F(90°, 0) / F(10°, 0), biceps ≈ 0.26 (NaN without those nodes)
  double peak_theta_deg = 0.0, peak_N = 0.0;  // of the α = 1 column (triceps: 105–125°, 1.0–1.2 kN)
};
ShapeFeatures shape_features(const Comparison& c);

// Solves the muscle at every (θ, α) of the grid (continuation from the stress-free state in a
// snake order: θ walked away from θ_s, α up at one θ, down at the next) and compares with the
// paper's table (bicubic interpolation of its grid, exact at its nodes). The mean stretches are
// those at θ₀, α = 0, solved by a model of its own.
Comparison compare_with_paper(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                              const std::vector<double>& theta_deg, const std::vector<double>& alpha,
                              bool contact = true);

// The same comparison for a tabulated table (e.g. `elbow tabulate`'s output) instead of new
// solves: every (θ, α) must be a node of the table (InputError otherwise); mean stretches
// are NaN (a table does not hold them).
Comparison compare_table_with_paper(const eq::ForceTable& table, const std::string& muscle,
                                    const eq::ForceTable& paper, const std::vector<double>& theta_deg,
                                    const std::vector<double>& alpha);

// docs/model.md §8: the paper's reference state of one muscle.
struct ReferenceState {
  double theta_deg, alpha;
};
ReferenceState paper_reference_state(const std::string& muscle);

struct CalibrationOptions {
  std::vector<double> theta_deg{10, 50, 90, 120, 150};
  std::vector<double> alpha{0.0, 1.0};  // B and T are close to linear in α (paper tables)
  double stretch_weight = 1.0;
  // The reference state's squared relative error weighs as much as the grid's mean square:
  // 1 makes a 5 % miss there cost what a 5 % RMS over the grid costs. 0 drops the term (and
  // its solve).
  double reference_weight = 1.0;
  int global_evaluations = 12;  // CRS2 stage over the box; 0: BOBYQA from the start only
  int max_evaluations = 16;     // BOBYQA stage
  bool contact = true;          // solve with muscle–humerus contact (the table's setting)
};

// f = e_passive² + e_active² + mean_j e_j² (docs/model.md §8 columns, ColumnErrors) + w_ref · r_ref²
// + w_stretch · ((mean muscle-tissue stretch at θ₀ − target) / target)², with r_ref the reference
// point's relative error (ComparisonPoint; 1 if it failed) and a failed state at θ₀ (NaN
// stretch) counted as a 100 % stretch miss, never as NaN.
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
// layout kept): θ_s, λ_s, the connective share, belly/tendon half-axes and tendon fractions.
std::string write_knobs_into(const std::string& toml_text, const std::string& muscle, const MuscleConfig& calibrated);

}  // namespace elbow::model
