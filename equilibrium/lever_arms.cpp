#include "equilibrium/lever_arms.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "equilibrium/bicubic.hpp"

namespace elbow::eq {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

double biceps_poly_mm(double t) { return -1.482e-3 * t * t + 0.1776 * t + 35.02; }  // docs/model.md §2 (paper eq. 26)
double triceps_poly_mm(double t) { return 9.399e-4 * t * t - 0.1126 * t - 22.21; }  // docs/model.md §2 (paper eq. 25)

// Cubic Hermite on one interval, value and derivative (standard Hermite basis).
void hermite(double x0, double x1, double y0, double y1, double d0, double d1, double x, double& y, double& dy) {
  const double h = x1 - x0, u = (x - x0) / h;
  const double h00 = (2 * u - 3) * u * u + 1, h01 = (3 - 2 * u) * u * u;
  const double h10 = ((u - 2) * u + 1) * u, h11 = (u - 1) * u * u;
  y = h00 * y0 + h01 * y1 + h * (h10 * d0 + h11 * d1);
  const double g00 = 6 * u * (u - 1), g10 = (3 * u - 4) * u + 1, g11 = (3 * u - 2) * u;
  dy = (g00 * (y0 - y1)) / h + g10 * d0 + g11 * d1;
}

}  // namespace

LeverArms LeverArms::paper_polynomial(double forearm_length_mm) {
  LeverArms l;
  l.polynomial_ = true;
  l.forearm_length_mm_ = forearm_length_mm;
  return l;
}

LeverArms LeverArms::from_table(const LeverArmTable& table) {
  if (table.source == "paper-polynomial") return paper_polynomial(table.forearm_length_mm);
  LeverArms l;
  l.polynomial_ = false;
  l.forearm_length_mm_ = table.forearm_length_mm;
  l.theta_deg_ = table.theta_deg;
  l.biceps_mm_ = table.biceps_mm;
  l.triceps_mm_ = table.triceps_mm;
  l.d_biceps_ = node_slopes(l.theta_deg_, l.biceps_mm_);
  l.d_triceps_ = node_slopes(l.theta_deg_, l.triceps_mm_);
  return l;
}

LeverArmTable LeverArms::sample_paper_polynomial(const std::vector<double>& theta_deg, double forearm_length_mm) {
  LeverArmTable t;
  t.theta_deg = theta_deg;
  t.forearm_length_mm = forearm_length_mm;
  t.source = "paper-polynomial";
  for (double th : theta_deg) {
    t.biceps_mm.push_back(biceps_poly_mm(th));
    t.triceps_mm.push_back(triceps_poly_mm(th));
  }
  return t;
}

LeverArmSample LeverArms::evaluate(double theta_deg) const {
  LeverArmSample s;
  const double th_rad = theta_deg * kRadPerDeg;
  s.force_mm = -forearm_length_mm_ * std::sin(th_rad);                    // docs/model.md §1: l_F = −L_F sin θ
  s.d_force_mm_per_deg = -forearm_length_mm_ * std::cos(th_rad) * kRadPerDeg;  // d/dθ of the line above
  if (polynomial_) {
    s.biceps_mm = biceps_poly_mm(theta_deg);
    s.d_biceps_mm_per_deg = -2 * 1.482e-3 * theta_deg + 0.1776;  // d/dθ of paper eq. 26
    s.triceps_mm = triceps_poly_mm(theta_deg);
    s.d_triceps_mm_per_deg = 2 * 9.399e-4 * theta_deg - 0.1126;  // d/dθ of paper eq. 25
    return s;
  }
  const double t = std::clamp(theta_deg, theta_deg_.front(), theta_deg_.back());
  const auto k = static_cast<std::size_t>(
      std::clamp<long>(std::upper_bound(theta_deg_.begin(), theta_deg_.end(), t) - theta_deg_.begin() - 1, 0,
                       static_cast<long>(theta_deg_.size()) - 2));
  hermite(theta_deg_[k], theta_deg_[k + 1], biceps_mm_[k], biceps_mm_[k + 1], d_biceps_[k], d_biceps_[k + 1], t,
          s.biceps_mm, s.d_biceps_mm_per_deg);
  hermite(theta_deg_[k], theta_deg_[k + 1], triceps_mm_[k], triceps_mm_[k + 1], d_triceps_[k], d_triceps_[k + 1], t,
          s.triceps_mm, s.d_triceps_mm_per_deg);
  return s;
}

}  // namespace elbow::eq
