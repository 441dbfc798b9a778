#pragma once
// Lever arms of biceps, triceps and the external force as functions of θ (docs/model.md §1–2).
// Either the paper's polynomials (eqs. 25–26) or a C¹ cubic Hermite through sampled values
// (/lever_arms of a table with source "model-geometry"). Derivatives are per degree.
#include <string>
#include <vector>

#include "equilibrium/table_file.hpp"

namespace elbow::eq {

struct LeverArmSample {
  double biceps_mm = 0.0, d_biceps_mm_per_deg = 0.0;
  double triceps_mm = 0.0, d_triceps_mm_per_deg = 0.0;
  double force_mm = 0.0, d_force_mm_per_deg = 0.0;  // l_F = −L_F sin θ
};

class LeverArms {
 public:
  static LeverArms paper_polynomial(double forearm_length_mm = kDefaultForearmLength_mm);
  // "paper-polynomial" tables are evaluated from the polynomials, others from their samples.
  static LeverArms from_table(const LeverArmTable& table);

  LeverArmSample evaluate(double theta_deg) const;
  bool is_polynomial() const { return polynomial_; }
  double forearm_length_mm() const { return forearm_length_mm_; }

  // The polynomials sampled on a θ axis, for writing /lever_arms.
  static LeverArmTable sample_paper_polynomial(const std::vector<double>& theta_deg,
                                               double forearm_length_mm = kDefaultForearmLength_mm);

 private:
  bool polynomial_ = true;
  double forearm_length_mm_ = kDefaultForearmLength_mm;
  std::vector<double> theta_deg_, biceps_mm_, triceps_mm_, d_biceps_, d_triceps_;
};

}  // namespace elbow::eq
