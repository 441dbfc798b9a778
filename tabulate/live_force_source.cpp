#include "tabulate/live_force_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fe_core/errors.hpp"
#include "tabulate/attachment_lever_arms.hpp"
#include "tabulate/column_solver.hpp"

namespace elbow::model {
namespace {

// Fills the entries of y where ok is false by linear interpolation in x between the nearest
// good entries (the nearest good one beyond the last). Returns false if no entry is good.
bool fill_line(const std::vector<double>& x, std::vector<double>& y, const std::vector<bool>& ok) {
  const std::size_t n = y.size();
  if (std::none_of(ok.begin(), ok.end(), [](bool b) { return b; })) return false;
  for (std::size_t k = 0; k < n; ++k) {
    if (ok[k]) continue;
    std::size_t lo = k, hi = k;
    while (lo > 0 && !ok[lo]) --lo;
    while (hi + 1 < n && !ok[hi]) ++hi;
    const bool has_lo = ok[lo], has_hi = ok[hi];
    if (has_lo && has_hi)
      y[k] = y[lo] + (y[hi] - y[lo]) * (x[k] - x[lo]) / (x[hi] - x[lo]);
    else
      y[k] = has_lo ? y[lo] : y[hi];
  }
  return true;
}

// The model's lever arms (MODEL.md §2): the paper's polynomials, or the tendon-excursion lever
// arms of its geometry sampled on the table's θ axis and every whole degree of [10°, 150°], so
// that a live query off the table's grid still has them (on the default 1° grid this is the
// tabulator's own axis, and the numbers are the table's).
eq::LeverArms model_levers(const ModelConfig& c, const std::vector<double>& table_theta_deg) {
  if (c.lever_arm_source == LeverArmSource::paper_polynomial) return eq::LeverArms::paper_polynomial(c.forearm_length_mm);
  std::vector<double> axis = table_theta_deg;
  for (int t = 10; t <= 150; ++t) axis.push_back(t);
  std::sort(axis.begin(), axis.end());
  axis.erase(std::unique(axis.begin(), axis.end()), axis.end());
  return eq::LeverArms::from_table(model_lever_arms(c, axis));
}

eq::BicubicSurface jacobian_surface(const std::vector<double>& theta_deg, const eq::MuscleTable& m) {
  const eq::RowMatrixXd filled = fill_table_holes(theta_deg, m.alpha, m.force_N, m.converged);
  return eq::BicubicSurface(theta_deg, m.alpha, filled, eq::RowMatrixXu8::Ones(filled.rows(), filled.cols()));
}

}  // namespace

eq::RowMatrixXd fill_table_holes(const std::vector<double>& theta_deg, const std::vector<double>& alpha,
                                 const eq::RowMatrixXd& force_N, const eq::RowMatrixXu8& converged) {
  const auto nt = std::size_t(force_N.rows()), na = std::size_t(force_N.cols());
  eq::RowMatrixXd out = force_N;
  std::vector<bool> column_filled(na, false);
  for (std::size_t j = 0; j < na; ++j) {
    std::vector<double> y(nt);
    std::vector<bool> ok(nt);
    for (std::size_t i = 0; i < nt; ++i) {
      y[i] = force_N(Eigen::Index(i), Eigen::Index(j));
      ok[i] = converged(Eigen::Index(i), Eigen::Index(j)) == 1 && std::isfinite(y[i]);
    }
    column_filled[j] = fill_line(theta_deg, y, ok);
    if (column_filled[j])
      for (std::size_t i = 0; i < nt; ++i) out(Eigen::Index(i), Eigen::Index(j)) = y[i];
  }
  for (std::size_t i = 0; i < nt; ++i) {
    std::vector<double> y(na);
    for (std::size_t j = 0; j < na; ++j) y[j] = out(Eigen::Index(i), Eigen::Index(j));
    if (!fill_line(alpha, y, column_filled)) y.assign(na, 0.0);  // no data for this muscle at all
    for (std::size_t j = 0; j < na; ++j) out(Eigen::Index(i), Eigen::Index(j)) = y[j];
  }
  return out;
}

LiveForceSource::LiveForceSource(const eq::ForceTable& table, const LoadedModel& model, Mode mode)
    : table_(table, model.sha256),
      jacobian_{jacobian_surface(table.theta_deg, table.biceps), jacobian_surface(table.theta_deg, table.triceps)},
      model_(std::make_unique<const LoadedModel>(model)),
      levers_(model_levers(model.config, table.theta_deg)),
      mode_(mode) {}

double LiveForceSource::live_force_N(int muscle, double theta_deg, double alpha, int* solves) const {
  auto& cache = cache_[std::size_t(muscle)];
  if (const auto hit = cache.find({theta_deg, alpha}); hit != cache.end()) return hit->second;
  const char* name = kMuscleNames[std::size_t(muscle)];
  auto& fe = muscles_[std::size_t(muscle)];
  if (!fe) fe = std::make_unique<MuscleModel>(model_->config, name);  // contact as the tabulator solves it
  const MuscleState s = fe->solve(theta_deg, alpha);
  ++fe_solves_;
  ++*solves;
  fe_wall_s_ += s.wall_s;
  if (!s.converged) {
    char where[96];
    std::snprintf(where, sizeof where, " at theta = %.6g deg, alpha = %.6g", theta_deg, alpha);
    throw NotConverged(std::string("live FE solve of the ") + name + where + " did not converge: " + s.failure);
  }
  cache.emplace(std::pair{theta_deg, alpha}, s.force_N);
  return s.force_N;
}

eq::SurfaceSample LiveForceSource::live_sample(int muscle, double theta_deg, double alpha, int* solves) const {
  const eq::SurfaceSample slopes = jacobian_[std::size_t(muscle)].evaluate(theta_deg, alpha);
  eq::SurfaceSample s;
  s.value = live_force_N(muscle, theta_deg, alpha, solves);
  s.d_dtheta_per_deg = slopes.d_dtheta_per_deg;  // Jacobian approximation only (see the header)
  s.d_dalpha = slopes.d_dalpha;
  s.error_estimate = 0.0;  // no interpolation; the FE discretisation error is not estimated
  s.trusted = true;
  return s;
}

eq::ForceSample LiveForceSource::evaluate(double theta_deg, double alpha_b, double alpha_t) const {
  eq::ForceSample s = table_.evaluate(theta_deg, alpha_b, alpha_t);
  int solves = 0;
  if (mode_ == Mode::live || !s.biceps.trusted) {
    s.biceps = live_sample(0, theta_deg, alpha_b, &solves);
    s.biceps_live = true;
  }
  if (mode_ == Mode::live || !s.triceps.trusted) {
    s.triceps = live_sample(1, theta_deg, alpha_t, &solves);
    s.triceps_live = true;
  }
  s.levers = levers_.evaluate(theta_deg);
  s.fe_solves = solves;
  return s;
}

}  // namespace elbow::model
