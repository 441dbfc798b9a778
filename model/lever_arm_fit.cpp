#include "model/lever_arm_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "equilibrium/lever_arms.hpp"
#include "common/nlopt_minimizer.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"
#include "model/attachment_lever_arms.hpp"

namespace elbow::model {
namespace {

// Radical inverse of i in base b: the i-th Halton coordinate in [0, 1).
double halton(int i, int base) {
  double f = 1.0, r = 0.0;
  for (int k = i; k > 0; k /= base) {
    f /= base;
    r += f * (k % base);
  }
  return r;
}

// Parameter vector ↔ line of action. x = (c_y, c_z, r[, H_y, H_z, F_along, F_across, F_x]).
struct Parametrisation {
  bool via_points;
  double reference_angle_deg;

  LineOfAction line(const std::vector<double>& x) const {
    LineOfAction l;
    l.wrap = WrapCylinder{{x[0], x[1]}, x[2]};
    if (via_points) {
      l.humerus_via_mm = Vec3(0.0, x[3], x[4]);
      const double t = reference_angle_deg * M_PI / 180.0;
      // The forearm at θ points along (sin θ, −cos θ) in (y, z); anterior of it is (cos θ, sin θ).
      l.forearm_via_mm = Vec3(x[7], x[5] * std::sin(t) + x[6] * std::cos(t), -x[5] * std::cos(t) + x[6] * std::sin(t));
    }
    return l;
  }
};

}  // namespace

double paper_lever_arm_mm(const std::string& muscle, double theta_deg) {
  const eq::LeverArmSample s = eq::LeverArms::paper_polynomial().evaluate(theta_deg);
  return muscle_index(muscle) == 0 ? s.biceps_mm : s.triceps_mm;
}

LeverArmFitBounds bounds_for(const std::string& muscle) {
  LeverArmFitBounds b;
  if (muscle_index(muscle) == 0) {
    b.humerus_y_lo = 10.0;  // outside the humeral shaft (radius 9.5 mm)
    b.forearm_across_lo = 0.0;
  } else {
    b.humerus_y_hi = -10.0;
    b.forearm_across_hi = 0.0;
  }
  return b;
}

double max_lever_arm_error_mm(const MusclePath& path, const std::string& muscle, double reference_angle_deg,
                              const std::vector<double>& theta_deg) {
  double worst = 0.0;
  for (double th : theta_deg) {
    const PathState s = evaluate_path(path, reference_angle_deg, th);
    if (!s.valid) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, std::abs(s.lever_arm_mm - paper_lever_arm_mm(muscle, th)));
  }
  return worst;
}

LeverArmFitResult fit_line_of_action(const ModelConfig& config, const std::string& muscle,
                                     const LeverArmFitOptions& options) {
  std::vector<double> theta = options.theta_deg;
  if (theta.empty())
    for (int t = 10; t <= 150; ++t) theta.push_back(t);
  if (options.starts < 1 || options.max_evaluations < 1) throw InputError("lever-arm fit: starts and evaluations must be >= 1");
  MusclePath path = muscle_path(config.muscle(muscle));
  const double theta0 = config.reference_angle_deg;
  LeverArmFitResult r;
  {
    MusclePath straight = path;
    straight.line = LineOfAction{};
    r.straight_max_error_mm = max_lever_arm_error_mm(straight, muscle, theta0, theta);
  }
  const Parametrisation param{!options.cylinder_only, theta0};
  const LeverArmFitBounds b = options.bounds.value_or(bounds_for(muscle));
  std::vector<double> lo{b.centre_lo, b.centre_lo, b.radius_lo}, hi{b.centre_hi, b.centre_hi, b.radius_hi};
  if (param.via_points) {
    lo.insert(lo.end(), {b.humerus_y_lo, b.humerus_z_lo, b.forearm_along_lo, b.forearm_across_lo, -b.forearm_x});
    hi.insert(hi.end(), {b.humerus_y_hi, b.humerus_z_hi, b.forearm_along_hi, b.forearm_across_hi, b.forearm_x});
  }
  const std::size_t n = lo.size();
  // The clearance is a constraint, held by an exact penalty: below the target each mm of missing
  // clearance costs far more than any mm of lever-arm error could gain, so the optimum keeps it.
  // The target is 2 µm above the limit so the 0.1 µm rounding of the written values keeps it too.
  const double clearance_target = options.min_clearance_mm + 2e-3;
  const Objective objective = [&](const std::vector<double>& x) {
    MusclePath trial = path;
    trial.line = param.line(x);
    if (check_path(trial, theta0, kThetaMin_deg, kThetaMax_deg)) return kUnusablePathPenalty;
    const double e = max_lever_arm_error_mm(trial, muscle, theta0, theta);
    if (!std::isfinite(e)) return kUnusablePathPenalty;
    const double clearance = min_cylinder_clearance_mm(trial, theta0, kThetaMin_deg, kThetaMax_deg);
    return e + 100.0 * std::max(0.0, clearance_target - clearance);
  };
  MinimizerOptions mo;
  mo.algorithm = MinimizerAlgorithm::sbplx;  // the max-norm has kinks; Sbplx copes, BOBYQA's models do not
  mo.max_evaluations = options.max_evaluations;
  mo.xtol_rel = 1e-7;
  mo.stopval = 0.0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
  static const int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19};
  for (int s = 0; s < options.starts; ++s) {
    std::vector<double> x0(n);
    for (std::size_t k = 0; k < n; ++k) x0[k] = lo[k] + (hi[k] - lo[k]) * halton(s + 1, kPrimes[k]);
    mo.initial_step.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) mo.initial_step[k] = 0.1 * (hi[k] - lo[k]);
    MinimizerResult m = minimize_bounded(objective, x0, lo, hi, mo);
    r.n_evaluations += m.n_evaluations;
    // A restart from the end point with small steps gets Sbplx out of the kinks it stalled on.
    for (int k = 0; k < 2; ++k) {
      mo.initial_step.assign(n, 0.0);
      for (std::size_t j = 0; j < n; ++j) mo.initial_step[j] = 0.01 * (hi[j] - lo[j]);
      const MinimizerResult again = minimize_bounded(objective, m.x, lo, hi, mo);
      r.n_evaluations += again.n_evaluations;
      if (again.f < m.f) m = again;
    }
    if (m.f < best) {
      best = m.f;
      best_x = m.x;
      r.best_start = s;
      r.status = m.status;
    }
  }
  // Polish the best end point: Nelder–Mead moves along the kinks of the max-norm differently
  // from Sbplx's subspaces, then Sbplx again with small steps, until neither gains 1 µm.
  for (int round = 0; round < 20; ++round) {
    const double before = best;
    for (const MinimizerAlgorithm a : {MinimizerAlgorithm::nelder_mead, MinimizerAlgorithm::sbplx}) {
      mo.algorithm = a;
      mo.initial_step.assign(n, 0.0);
      for (std::size_t j = 0; j < n; ++j) mo.initial_step[j] = 0.02 * (hi[j] - lo[j]);
      const MinimizerResult m = minimize_bounded(objective, best_x, lo, hi, mo);
      r.n_evaluations += m.n_evaluations;
      if (m.f < best) {
        best = m.f;
        best_x = m.x;
        r.status = m.status;
      }
    }
    if (before - best < 1e-3) break;
  }
  r.line = param.line(best_x);
  path.line = r.line;
  r.max_error_mm = max_lever_arm_error_mm(path, muscle, theta0, theta);
  r.min_clearance_mm = min_cylinder_clearance_mm(path, theta0, kThetaMin_deg, kThetaMax_deg, &r.clearance_theta_deg,
                                                 &r.clearance_point);
  r.feasible = !check_path(path, theta0, kThetaMin_deg, kThetaMax_deg) && std::isfinite(r.max_error_mm) &&
               r.max_error_mm < kUnusablePathPenalty && r.min_clearance_mm >= options.min_clearance_mm;
  return r;
}

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);  // 0.1 µm: far below the fit's 2 mm tolerance
  return buf;
}

// Appended piece by piece: `"[" + std::string&&` trips GCC 12's false -Wrestrict (PR 105329).
std::string point(const Vec3& p) {
  std::string s = "[";
  s += number(p.x());
  s += ", ";
  s += number(p.y());
  s += ", ";
  s += number(p.z());
  s += "]";
  return s;
}

}  // namespace

std::string write_line_of_action_into(const std::string& toml_text, const std::string& muscle, const LineOfAction& line) {
  std::ostringstream s;
  s << "[" << muscle << ".line_of_action]       # lever-arm path, fitted by `elbow calibrate --lever-arms` (docs/calibration.md)\n";
  if (line.humerus_via_mm) s << "humerus_via_mm = " << point(*line.humerus_via_mm) << "\n";
  if (line.wrap) {
    s << "wrap_centre_mm = [" << number(line.wrap->centre_mm.x()) << ", " << number(line.wrap->centre_mm.y()) << "]\n";
    s << "wrap_radius_mm = " << number(line.wrap->radius_mm) << "\n";
  }
  if (line.forearm_via_mm) s << "forearm_via_mm = " << point(*line.forearm_via_mm) << "   # at theta_0\n";
  const std::string section = s.str();
  // The end of a section: the next table header, or the end of the text.
  const auto section_end = [&](std::size_t begin) {
    const std::size_t e = toml_text.find("\n[", begin + 1);
    return e == std::string::npos ? toml_text.size() : e + 1;
  };
  const std::string header = "[" + muscle + ".line_of_action]";
  std::size_t at = toml_text.find(header);
  std::size_t end;
  if (at != std::string::npos) {
    end = section_end(at);
  } else {
    at = toml_text.find("[" + muscle + ".geometry]");
    if (at == std::string::npos) throw InputError("model file has no [" + muscle + ".geometry] section");
    at = end = section_end(at);
  }
  // One blank line before and after the section, whatever spacing was there.
  std::string before = toml_text.substr(0, at);
  while (!before.empty() && before.back() == '\n') before.pop_back();
  const std::string after = toml_text.substr(end);
  return before + "\n\n" + section + (after.empty() ? "" : "\n") + after;
}

std::string remove_line_of_action(const std::string& toml_text, const std::string& muscle) {
  const std::size_t at = toml_text.find("[" + muscle + ".line_of_action]");
  if (at == std::string::npos) return toml_text;
  const std::size_t e = toml_text.find("\n[", at);
  return toml_text.substr(0, at) + (e == std::string::npos ? "" : toml_text.substr(e + 1));
}

}  // namespace elbow::model
