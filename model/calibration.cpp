#include "model/calibration.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "equilibrium/bicubic.hpp"
#include "common/nlopt_minimizer.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"
#include "model/muscle_model.hpp"

namespace elbow::model {
namespace {

// docs/model.md §8: the paper's mean fibre stretch at θ₀, α = 0.
double paper_mean_stretch(const std::string& muscle) { return muscle_index(muscle) == 0 ? 1.146 : 1.071; }

const eq::MuscleTable& paper_muscle(const eq::ForceTable& t, const std::string& muscle) {
  return muscle_index(muscle) == 0 ? t.biceps : t.triceps;
}

}  // namespace

ReferenceState paper_reference_state(const std::string& muscle) {
  return muscle_index(muscle) == 0 ? ReferenceState{70.0, 0.8858} : ReferenceState{70.0, 0.29};  // docs/model.md §8
}

double calibration_objective(const Comparison& grid, const Comparison& reference, double target_stretch,
                             const CalibrationOptions& options) {
  const ColumnErrors e = column_errors(grid);
  double f = 0.0;
  for (double x : {e.passive, e.active})
    if (std::isfinite(x)) f += x * x;
  double columns = 0.0;
  for (double x : e.e) columns += x * x;
  if (!e.e.empty()) f += columns / double(e.e.size());
  if (options.reference_weight > 0.0) {
    if (reference.points.size() != 1) throw std::logic_error("calibration_objective: reference needs one point");
    const double r = reference.points.front().relative_error();
    f += options.reference_weight * r * r;
  }
  // A NaN objective would derail BOBYQA's model.
  const double s = grid.mean_stretch_muscle;
  const double ds = std::isfinite(s) ? (s - target_stretch) / target_stretch : 1.0;
  return f + options.stretch_weight * ds * ds;
}

MuscleKnobs knobs_of(const MuscleConfig& m) {
  return {m.geometry.stress_free_angle_deg, m.material.fibre_slack_M, m.material.connective_share_M, 1.0, 1.0, 1.0};
}

std::pair<MuscleKnobs, MuscleKnobs> knob_bounds(const std::string& muscle) {
  // θ_s within 15° of the shortest length (docs/model.md §4): full flexion for the biceps, full
  // extension for the triceps.
  const bool biceps = muscle_index(muscle) == 0;
  const double theta_lo = biceps ? kThetaMax_deg - 15.0 : kThetaMin_deg;
  const double theta_hi = biceps ? kThetaMax_deg : kThetaMin_deg + 15.0;
  return {{theta_lo, 0.8, 0.0, 0.4, 0.2, 0.25}, {theta_hi, 1.0, 0.8, 3.0, 2.5, 2.0}};
}

MuscleConfig apply_knobs(const MuscleConfig& base, const MuscleKnobs& k) {
  MuscleConfig m = base;
  m.geometry.stress_free_angle_deg = k.stress_free_angle_deg;
  m.material.fibre_slack_M = k.fibre_slack;
  m.material.connective_share_M = k.connective_share;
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

namespace {

// The comparison's points as a θ × α grid: sorted axes and the point index at each node (−1 where
// the grid has none).
struct Grid {
  std::vector<double> theta, alpha;
  std::vector<std::vector<int>> at;  // [θ][α]
};

Grid grid_of(const Comparison& c) {
  Grid g;
  for (const ComparisonPoint& p : c.points) {
    g.theta.push_back(p.theta_deg);
    g.alpha.push_back(p.alpha);
  }
  for (auto* axis : {&g.theta, &g.alpha}) {
    std::sort(axis->begin(), axis->end());
    axis->erase(std::unique(axis->begin(), axis->end()), axis->end());
  }
  g.at.assign(g.theta.size(), std::vector<int>(g.alpha.size(), -1));
  for (std::size_t k = 0; k < c.points.size(); ++k) {
    const auto i = std::lower_bound(g.theta.begin(), g.theta.end(), c.points[k].theta_deg) - g.theta.begin();
    const auto j = std::lower_bound(g.alpha.begin(), g.alpha.end(), c.points[k].alpha) - g.alpha.begin();
    g.at[std::size_t(i)][std::size_t(j)] = int(k);
  }
  return g;
}

std::ptrdiff_t index_of_value(const std::vector<double>& axis, double v) {
  const auto it = std::find(axis.begin(), axis.end(), v);
  return it == axis.end() ? -1 : it - axis.begin();
}

// RMS over θ of model − paper for one column, normalised by the column's largest paper value;
// a failed point counts as an error of that largest value (docs/model.md §8).
double column_error(const std::vector<std::pair<double, double>>& model_paper, const std::vector<bool>& ok) {
  double max_paper = 0.0;
  for (const auto& mp : model_paper) max_paper = std::max(max_paper, std::abs(mp.second));
  if (max_paper == 0.0 || model_paper.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum2 = 0.0;
  for (std::size_t k = 0; k < model_paper.size(); ++k) {
    const double d = ok[k] ? model_paper[k].first - model_paper[k].second : max_paper;
    sum2 += d * d;
  }
  return std::sqrt(sum2 / double(model_paper.size())) / max_paper;
}

}  // namespace

ColumnErrors column_errors(const Comparison& c) {
  const Grid g = grid_of(c);
  ColumnErrors e;
  e.alpha = g.alpha;
  const auto column = [&](std::size_t j, std::ptrdiff_t minus) {
    std::vector<std::pair<double, double>> mp;
    std::vector<bool> ok;
    for (std::size_t i = 0; i < g.theta.size(); ++i) {
      const int k = g.at[i][j];
      const int k0 = minus >= 0 ? g.at[i][std::size_t(minus)] : -1;
      if (k < 0 || (minus >= 0 && k0 < 0)) continue;
      const ComparisonPoint& p = c.points[std::size_t(k)];
      double model = p.model_N, paper = p.paper_N;
      bool converged = p.converged;
      if (k0 >= 0) {
        model -= c.points[std::size_t(k0)].model_N;
        paper -= c.points[std::size_t(k0)].paper_N;
        converged = converged && c.points[std::size_t(k0)].converged;
      }
      mp.emplace_back(model, paper);
      ok.push_back(converged);
    }
    return column_error(mp, ok);
  };
  double high = 0.0;
  int n_high = 0;
  for (std::size_t j = 0; j < g.alpha.size(); ++j) {
    e.e.push_back(column(j, -1));
    if (g.alpha[j] >= 0.5 && std::isfinite(e.e.back())) {
      high += e.e.back();
      ++n_high;
    }
  }
  e.mean_high = n_high > 0 ? high / n_high : std::numeric_limits<double>::quiet_NaN();
  const std::ptrdiff_t j0 = index_of_value(g.alpha, 0.0), j1 = index_of_value(g.alpha, 1.0);
  e.passive = j0 >= 0 ? e.e[std::size_t(j0)] : std::numeric_limits<double>::quiet_NaN();
  e.active = j0 >= 0 && j1 >= 0 ? column(std::size_t(j1), j0) : std::numeric_limits<double>::quiet_NaN();
  return e;
}

ShapeFeatures shape_features(const Comparison& c) {
  const Grid g = grid_of(c);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto force = [&](std::size_t i, std::size_t j) {
    const int k = g.at[i][j];
    return k >= 0 && c.points[std::size_t(k)].converged ? c.points[std::size_t(k)].model_N : nan;
  };
  ShapeFeatures f;
  for (std::size_t i = 0; i < g.theta.size(); ++i)
    for (std::size_t j = 0; j < g.alpha.size(); ++j) {
      if (i + 1 < g.theta.size() && force(i + 1, j) > force(i, j)) ++f.theta_rises;
      if (j + 1 < g.alpha.size() && force(i, j + 1) < force(i, j)) ++f.alpha_falls;
    }
  const std::ptrdiff_t j0 = index_of_value(g.alpha, 0.0), j1 = index_of_value(g.alpha, 1.0);
  const std::ptrdiff_t i10 = index_of_value(g.theta, 10.0), i90 = index_of_value(g.theta, 90.0);
  f.at_max_theta_passive_N = j0 >= 0 && !g.theta.empty() ? force(g.theta.size() - 1, std::size_t(j0)) : nan;
  f.passive_ratio = j0 >= 0 && i10 >= 0 && i90 >= 0
                        ? force(std::size_t(i90), std::size_t(j0)) / force(std::size_t(i10), std::size_t(j0))
                        : nan;
  f.peak_theta_deg = f.peak_N = nan;
  if (j1 >= 0)
    for (std::size_t i = 0; i < g.theta.size(); ++i) {
      const double v = force(i, std::size_t(j1));
      if (!std::isnan(v) && (std::isnan(f.peak_N) || v > f.peak_N)) {
        f.peak_N = v;
        f.peak_theta_deg = g.theta[i];
      }
    }
  return f;
}

Comparison compare_with_paper(const ModelConfig& config, const std::string& muscle, const eq::ForceTable& paper,
                              const std::vector<double>& theta_deg, const std::vector<double>& alpha, bool contact) {
  const auto start = std::chrono::steady_clock::now();
  const eq::MuscleTable& pm = paper_muscle(paper, muscle);
  const eq::BicubicSurface surface(paper.theta_deg, pm.alpha, pm.force_N, pm.converged);
  Comparison c;
  {
    MuscleModel at_theta0(config, muscle, contact);
    const MuscleState ref = at_theta0.solve(config.reference_angle_deg, 0.0);
    c.mean_stretch_all = ref.mean_fibre_stretch_all;
    c.mean_stretch_muscle = ref.mean_fibre_stretch_muscle;
  }
  MuscleModel model(config, muscle, contact);
  // Walked away from θ_s, the muscle is stretched step by step from its stress-free state.
  std::vector<double> order = theta_deg;
  const double theta_s = model.stress_free_angle_deg();
  std::stable_sort(order.begin(), order.end(),
                   [&](double x, double y) { return std::abs(x - theta_s) < std::abs(y - theta_s); });
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t jj = 0; jj < alpha.size(); ++jj) {
      const std::size_t j = i % 2 == 0 ? jj : alpha.size() - 1 - jj;  // snake: small steps only
      ComparisonPoint p{order[i], alpha[j], surface.evaluate(order[i], alpha[j]).value, 0.0, false};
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
  r.start = knobs_of(base);
  double best = std::numeric_limits<double>::infinity();
  const double target_stretch = paper_mean_stretch(muscle);
  const ReferenceState reference = paper_reference_state(muscle);
  if (!(options.reference_weight >= 0.0) || !std::isfinite(options.reference_weight))
    throw InputError("calibrate: the reference weight must be a finite number >= 0");
  const auto to_knobs = [](const std::vector<double>& x) { return MuscleKnobs{x[0], x[1], x[2], x[3], x[4], x[5]}; };
  const auto to_vector = [](const MuscleKnobs& k) {
    return std::vector<double>{k.stress_free_angle_deg, k.fibre_slack, k.connective_share,
                               k.section_scale, k.tendon_scale, k.tendon_section_scale};
  };
  const Objective objective = [&](const std::vector<double>& x) {
    ModelConfig trial = config;
    const MuscleKnobs k = to_knobs(x);
    (muscle_index(muscle) == 0 ? trial.biceps : trial.triceps) = apply_knobs(base, k);
    Comparison c, ref;
    try {
      c = compare_with_paper(trial, muscle, paper, options.theta_deg, options.alpha, options.contact);
      if (options.reference_weight > 0.0)
        ref = compare_with_paper(trial, muscle, paper, {reference.theta_deg}, {reference.alpha}, options.contact);
    } catch (const InputError&) {
      return 1e3;  // knobs that make an invalid geometry (e.g. a mesh inside the bone at θ_s)
    }
    const double f = calibration_objective(c, ref, target_stretch, options);
    const ColumnErrors e = column_errors(c);
    const double ref_error = ref.points.empty() ? std::numeric_limits<double>::quiet_NaN() : ref.points[0].relative_error();
    // Progress for long runs: one line per objective evaluation on stderr.
    std::fprintf(stderr, "calibrate %s: theta_s %.2f slack %.4f connective %.3f section %.4f tendon %.4f tendon section "
                 "%.4f -> passive %.3f active %.3f, reference %+.1f %%, stretch %.4f, %d failed, f = %.5g (%.0f s)\n",
                 muscle.c_str(), k.stress_free_angle_deg, k.fibre_slack, k.connective_share, k.section_scale,
                 k.tendon_scale, k.tendon_section_scale, e.passive, e.active, 100 * ref_error, c.mean_stretch_muscle,
                 c.n_failed, f, c.wall_s + ref.wall_s);
    if (f < best) {
      best = f;
      r.best = k;
      r.fit = c;
      r.reference = ref;
    }
    return f;
  };
  const auto [lo_k, hi_k] = knob_bounds(muscle);
  const std::vector<double> lo = to_vector(lo_k), hi = to_vector(hi_k);
  std::vector<double> x0 = to_vector(r.start);
  int evaluations = 0;
  std::string status;
  if (options.global_evaluations > 0) {
    MinimizerOptions go;
    go.algorithm = MinimizerAlgorithm::crs2;
    go.max_evaluations = options.global_evaluations;
    go.population = unsigned(std::max(7, options.global_evaluations / 2));
    go.seed = 20170101;
    const MinimizerResult g = minimize_bounded(objective, x0, lo, hi, go);
    evaluations += g.n_evaluations;
    status = "CRS2 " + g.status + ", ";
  }
  if (std::isfinite(best)) x0 = to_vector(r.best);  // BOBYQA from the best point seen so far
  MinimizerOptions mo;
  mo.algorithm = MinimizerAlgorithm::bobyqa;
  mo.max_evaluations = options.max_evaluations;
  mo.xtol_rel = 1e-3;
  mo.initial_step = {3.0, 0.03, 0.08, 0.15, 0.2, 0.2};
  const MinimizerResult m = minimize_bounded(objective, x0, lo, hi, mo);
  r.objective = best;
  r.n_evaluations = evaluations + m.n_evaluations;
  r.status = status + "BOBYQA " + m.status;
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
  std::string t = replace_in_section(toml_text, muscle + ".material", "fibre_slack", format_number(m.material.fibre_slack_M));
  t = replace_in_section(t, muscle + ".material", "connective_tissue_share", format_number(m.material.connective_share_M));
  t = replace_in_section(t, muscle + ".geometry", "stress_free_angle_deg",
                         format_number(m.geometry.stress_free_angle_deg));
  t = replace_in_section(t, muscle + ".geometry", "belly_half_axes_mm", pair(m.geometry.belly_half_axes_mm));
  t = replace_in_section(t, muscle + ".geometry", "tendon_half_axes_mm", pair(m.geometry.tendon_half_axes_mm));
  t = replace_in_section(t, muscle + ".geometry", "origin_tendon_fraction", format_number(m.geometry.origin_tendon_fraction));
  t = replace_in_section(t, muscle + ".geometry", "insertion_tendon_fraction",
                         format_number(m.geometry.insertion_tendon_fraction));
  return t;
}

}  // namespace elbow::model
