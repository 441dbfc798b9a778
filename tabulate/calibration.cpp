#include "tabulate/calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "equilibrium/bicubic.hpp"
#include "equilibrium/nlopt_minimizer.hpp"
#include "fe_core/errors.hpp"
#include "tabulate/muscle_model.hpp"

namespace elbow::model {
namespace {

// MODEL.md §8: the paper's mean fibre stretch at θ₀, α = 0.
double paper_mean_stretch(const std::string& muscle) { return muscle == "biceps" ? 1.146 : 1.071; }

const eq::MuscleTable& paper_muscle(const eq::ForceTable& t, const std::string& muscle) {
  return muscle == "biceps" ? t.biceps : t.triceps;
}

}  // namespace

ReferenceState paper_reference_state(const std::string& muscle) {
  return muscle == "biceps" ? ReferenceState{70.0, 0.8858} : ReferenceState{70.0, 0.29};  // MODEL.md §8
}

double calibration_objective(const Comparison& grid, const Comparison& reference, double target_stretch,
                             const CalibrationOptions& options) {
  double f = grid.rms_relative * grid.rms_relative;
  if (options.reference_weight > 0.0) {
    if (reference.points.size() != 1) throw std::logic_error("calibration_objective: reference needs one point");
    const double r = reference.points.front().relative_error();
    f += options.reference_weight * r * r;
  }
  // A NaN objective would derail BOBYQA's model.
  const double ds = std::isfinite(grid.mean_stretch_all) ? (grid.mean_stretch_all - target_stretch) / target_stretch : 1.0;
  return f + options.stretch_weight * ds * ds;
}

MuscleConfig apply_knobs(const MuscleConfig& base, const MuscleKnobs& k) {
  MuscleConfig m = base;
  m.material.lambda_pre_M = k.lambda_pre;
  for (int i = 0; i < 2; ++i) {
    m.geometry.belly_half_axes_mm[i] *= k.section_scale;
    m.geometry.tendon_half_axes_mm[i] *= k.section_scale * k.tendon_section_scale;
  }
  m.geometry.origin_tendon_fraction *= k.tendon_scale;
  m.geometry.insertion_tendon_fraction *= k.tendon_scale;
  return m;
}

double ComparisonPoint::relative_error() const {
  // A floor of 50 N keeps the nearly force-free corners (biceps at 150°, passive) from
  // dominating with huge relative errors of a few newtons.
  return converged ? (model_N - paper_N) / std::max(paper_N, 50.0) : 1.0;
}

namespace {

// RMS, maximum and failures over the points (relative errors as in ComparisonPoint).
void summarise(Comparison& c) {
  double sum2 = 0.0;
  for (const ComparisonPoint& p : c.points) {
    const double r = p.relative_error();
    sum2 += r * r;
    c.max_relative = std::max(c.max_relative, std::abs(r));
    c.n_failed += p.converged ? 0 : 1;
  }
  c.rms_relative = c.points.empty() ? 0.0 : std::sqrt(sum2 / double(c.points.size()));
}

}  // namespace

Comparison compare_with_paper(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                              const std::vector<double>& theta_deg, const std::vector<double>& alpha) {
  const auto start = std::chrono::steady_clock::now();
  const eq::MuscleTable& pm = paper_muscle(paper, muscle);
  const eq::BicubicSurface surface(paper.theta_deg, pm.alpha, pm.force_N, pm.converged);
  Comparison c;
  MuscleModel model(config, muscle);
  const MuscleState ref = model.solve(config.reference_angle_deg, 0.0);
  c.mean_stretch_all = ref.mean_fibre_stretch_all;
  c.mean_stretch_muscle = ref.mean_fibre_stretch_muscle;
  for (std::size_t i = 0; i < theta_deg.size(); ++i) {
    for (std::size_t jj = 0; jj < alpha.size(); ++jj) {
      const std::size_t j = i % 2 == 0 ? jj : alpha.size() - 1 - jj;  // snake: small steps only
      ComparisonPoint p{theta_deg[i], alpha[j], surface.evaluate(theta_deg[i], alpha[j]).value, 0.0, false};
      const MuscleState s = model.solve(p.theta_deg, p.alpha);
      p.converged = s.converged;
      p.model_N = s.force_N;
      c.points.push_back(p);
    }
  }
  summarise(c);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return c;
}

Comparison compare_table_with_paper(const eq::ForceTable& table, const std::string& muscle,
                                    const eq::ForceTable& paper, const std::vector<double>& theta_deg,
                                    const std::vector<double>& alpha) {
  const eq::MuscleTable& pm = paper_muscle(paper, muscle);
  const eq::MuscleTable& tm = paper_muscle(table, muscle);
  const eq::BicubicSurface surface(paper.theta_deg, pm.alpha, pm.force_N, pm.converged);
  auto index_of = [](const std::vector<double>& axis, double v, const char* what) {
    const auto it = std::find_if(axis.begin(), axis.end(), [&](double x) { return std::abs(x - v) <= 1e-9; });
    if (it == axis.end())
      throw InputError(std::string("--table: ") + what + " " + std::to_string(v) + " is not a node of the table");
    return Eigen::Index(it - axis.begin());
  };
  Comparison c;
  c.mean_stretch_all = c.mean_stretch_muscle = std::numeric_limits<double>::quiet_NaN();  // not in a table
  for (double t : theta_deg)
    for (double a : alpha) {
      const Eigen::Index i = index_of(table.theta_deg, t, "theta"), j = index_of(tm.alpha, a, "alpha");
      ComparisonPoint p{t, a, surface.evaluate(t, a).value, tm.force_N(i, j), tm.converged(i, j) != 0};
      c.points.push_back(p);
    }
  summarise(c);
  return c;
}

CalibrationResult calibrate_muscle(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                                   const CalibrationOptions& options) {
  const MuscleConfig& base = config.muscle(muscle);
  CalibrationResult r;
  r.start = {base.material.lambda_pre_M, 1.0, 1.0, 1.0};
  double best = std::numeric_limits<double>::infinity();
  const double target_stretch = paper_mean_stretch(muscle);
  const ReferenceState reference = paper_reference_state(muscle);
  if (!(options.reference_weight >= 0.0) || !std::isfinite(options.reference_weight))
    throw InputError("calibrate: the reference weight must be a finite number >= 0");
  const eq::Objective objective = [&](const std::vector<double>& x) {
    ModelConfig trial = config;
    const MuscleKnobs k{x[0], x[1], x[2], x[3]};
    (muscle == "biceps" ? trial.biceps : trial.triceps) = apply_knobs(base, k);
    Comparison c, ref;
    try {
      c = compare_with_paper(trial, muscle, paper, options.theta_deg, options.alpha);
      if (options.reference_weight > 0.0) ref = compare_with_paper(trial, muscle, paper, {reference.theta_deg}, {reference.alpha});
    } catch (const InputError&) {
      return 1e3;  // knobs that make an invalid geometry
    }
    const double f = calibration_objective(c, ref, target_stretch, options);
    const double ref_error = ref.points.empty() ? std::numeric_limits<double>::quiet_NaN() : ref.points[0].relative_error();
    // Progress for long runs: one line per objective evaluation on stderr.
    std::fprintf(stderr, "calibrate %s: lambda_pre %.4f section %.4f tendon %.4f tendon section %.4f -> RMS %.1f %%, "
                 "max %.1f %%, reference %+.1f %%, mean stretch %.4f, %d failed, f = %.5g (%.0f s)\n",
                 muscle.c_str(), k.lambda_pre, k.section_scale, k.tendon_scale, k.tendon_section_scale, 100 * c.rms_relative,
                 100 * c.max_relative, 100 * ref_error, c.mean_stretch_all, c.n_failed, f, c.wall_s + ref.wall_s);
    if (f < best) {
      best = f;
      r.best = k;
      r.fit = c;
      r.reference = ref;
    }
    return f;
  };
  eq::MinimizerOptions mo;
  mo.algorithm = eq::MinimizerAlgorithm::bobyqa;
  mo.max_evaluations = options.max_evaluations;
  mo.xtol_rel = 1e-3;
  mo.initial_step = {0.05, 0.15, 0.2, 0.2};
  const eq::MinimizerResult m = eq::minimize_bounded(objective, {r.start.lambda_pre, 1.0, 1.0, 1.0},
                                                     {1.0, 0.4, 0.2, 0.25}, {1.8, 3.0, 2.5, 2.0}, mo);
  r.objective = best;
  r.n_evaluations = m.n_evaluations;
  r.status = m.status;
  return r;
}

namespace {

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  std::string t = s.str();
  if (t.find_first_of(".e") == std::string::npos) t += ".0";
  return t;
}

// Replaces `key = value` inside one [section] of TOML text, keeping any trailing comment.
std::string replace_in_section(const std::string& text, const std::string& section, const std::string& key,
                               const std::string& value) {
  const std::string header = "[" + section + "]";
  const std::size_t begin = text.find(header);
  if (begin == std::string::npos) throw InputError("model file has no [" + section + "] section");
  std::size_t end = text.find("\n[", begin + header.size());
  if (end == std::string::npos) end = text.size();
  std::string body = text.substr(begin, end - begin);
  const std::regex line("(\\n" + key + "\\s*=\\s*)[^#\\n]*?(\\s*(#[^\\n]*)?)(?=\\n|$)");
  std::smatch m;
  if (!std::regex_search(body, m, line)) throw InputError("model file has no key '" + key + "' in [" + section + "]");
  // Spliced by hand: a format string "$1" + "1.2" would read as group 11.
  body = m.prefix().str() + m[1].str() + value + m[2].str() + m.suffix().str();
  return text.substr(0, begin) + body + text.substr(end);
}

}  // namespace

std::string write_knobs_into(const std::string& toml_text, const std::string& muscle, const MuscleConfig& m) {
  const auto pair = [](const std::array<double, 2>& a) {
    std::ostringstream s;
    s << '[' << format_number(a[0]) << ", " << format_number(a[1]) << ']';
    return s.str();
  };
  std::string t = replace_in_section(toml_text, muscle + ".material", "lambda_pre", format_number(m.material.lambda_pre_M));
  t = replace_in_section(t, muscle + ".geometry", "belly_half_axes_mm", pair(m.geometry.belly_half_axes_mm));
  t = replace_in_section(t, muscle + ".geometry", "tendon_half_axes_mm", pair(m.geometry.tendon_half_axes_mm));
  t = replace_in_section(t, muscle + ".geometry", "origin_tendon_fraction", format_number(m.geometry.origin_tendon_fraction));
  t = replace_in_section(t, muscle + ".geometry", "insertion_tendon_fraction",
                         format_number(m.geometry.insertion_tendon_fraction));
  return t;
}

}  // namespace elbow::model
