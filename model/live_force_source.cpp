#include "model/live_force_source.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <future>
#include <optional>
#include <system_error>
#include <thread>
#include <tuple>

#include "common/errors.hpp"
#include "model/attachment_lever_arms.hpp"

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

// The model's lever arms (docs/model.md §2): the paper's polynomials, or the tendon-excursion lever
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

// The hinge moments' Jacobian surface, or an empty one for a table without them.
eq::BicubicSurface moment_jacobian_surface(const std::vector<double>& theta_deg, const eq::MuscleTable& m) {
  if (m.hinge_moment_Nmm.size() == 0) return {};
  const eq::RowMatrixXd filled = fill_table_holes(theta_deg, m.alpha, m.hinge_moment_Nmm, m.converged);
  return eq::BicubicSurface(theta_deg, m.alpha, filled, eq::RowMatrixXu8::Ones(filled.rows(), filled.cols()));
}

// A table's warm-start states of one muscle.
std::vector<WarmStart> warm_starts(const std::vector<double>& theta_deg, const eq::MuscleTable& m) {
  std::vector<WarmStart> out;
  const auto size = std::size_t(std::max(m.warm_state_size, 0));
  if (m.warm_state.size() != std::size_t(m.warm_state_node.rows()) * size)
    throw InputError("the table's warm-start states do not match their nodes");
  for (Eigen::Index k = 0; k < m.warm_state_node.rows(); ++k) {
    const auto i = std::size_t(m.warm_state_node(k, 0)), j = std::size_t(m.warm_state_node(k, 1));
    const float* u = m.warm_state.data() + std::size_t(k) * size;
    const Eigen::Map<const Eigen::VectorXf> U(u, Eigen::Index(size));
    out.push_back({theta_deg.at(i), m.alpha.at(j), U.cast<double>()});
  }
  return out;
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
      moment_jacobian_{moment_jacobian_surface(table.theta_deg, table.biceps),
                       moment_jacobian_surface(table.theta_deg, table.triceps)},
      model_(std::make_unique<const LoadedModel>(model)),
      levers_(model_levers(model.config, table.theta_deg)),
      mode_(mode) {
  // States are usable only by the model that made them.
  if (!table_.model_hash_matches()) return;
  if (table.warm_states_left_in.empty()) {
    warm_ = {warm_starts(table.theta_deg, table.biceps), warm_starts(table.theta_deg, table.triceps)};
    return;
  }
  pending_warm_ = eq::warm_state_request(table);
}

void LiveForceSource::take_warm_states() const {
  if (pending_warm_.warm_states_left_in.empty()) return;
  // Into a copy: a state that fails its checks throws here at every live solve, not once.
  eq::ForceTable t = pending_warm_;
  // A path that no longer holds the table (removed or replaced since) gives no states: its
  // solves start cold.
  if (eq::read_warm_states(t.warm_states_left_in, t)) {
    std::array<std::vector<WarmStart>, 2> w{warm_starts(t.theta_deg, t.biceps), warm_starts(t.theta_deg, t.triceps)};
    warm_ = std::move(w);
  }
  pending_warm_ = {};
}

LiveForceSource::LiveValues LiveForceSource::live_values(int muscle, double theta_deg, double alpha,
                                                          int* solves) const {
  const auto& cache = cache_[std::size_t(muscle)];
  if (const auto hit = cache.find({theta_deg, alpha}); hit != cache.end()) return hit->second;
  take_warm_states();
  const MuscleState s = solve_muscle(muscle, theta_deg, alpha);
  count(s, solves);
  return keep(muscle, theta_deg, alpha, s);
}

bool LiveForceSource::cached(int muscle, double theta_deg, double alpha) const {
  return cache_[std::size_t(muscle)].count({theta_deg, alpha}) > 0;
}

double LiveForceSource::load_steps(double theta_from_deg, double alpha_from, double theta_deg, double alpha) const {
  const SolverConfig& s = model_->config.solver;
  return std::abs(theta_deg - theta_from_deg) / s.max_theta_step_deg + std::abs(alpha - alpha_from) / s.max_alpha_step;
}

void LiveForceSource::start_near(int muscle, double theta_deg, double alpha) const {
  auto& fe = muscles_[std::size_t(muscle)];
  const std::vector<WarmStart>& warm = warm_[std::size_t(muscle)];
  std::vector<bool>& failed = warm_failed_[std::size_t(muscle)];
  failed.resize(warm.size(), false);
  std::size_t best = warm.size();
  double best_steps = load_steps(fe->theta_deg(), fe->alpha(), theta_deg, alpha) - kWarmRestartSteps;
  for (std::size_t k = 0; k < warm.size(); ++k)
    if (const double n = load_steps(warm[k].theta_deg, warm[k].alpha, theta_deg, alpha); !failed[k] && n < best_steps) {
      best = k;
      best_steps = n;
    }
  if (best == warm.size()) return;
  const WarmStart& w = warm[best];
  const std::string& name = kMuscleNames[std::size_t(muscle)];
  if (w.U.size() != fe->solver().state().size())
    throw InputError("the table's warm-start states of the " + name + " have " + std::to_string(w.U.size()) +
                     " values, the model has " + std::to_string(fe->solver().state().size()) + " unknowns");
  // The model's own state, to go back to if the warm-start state does not re-converge.
  const Eigen::VectorXd U = fe->solver().state();
  const double theta_was = fe->theta_deg(), alpha_was = fe->alpha();
  if (fe->restart_at(w.U, w.theta_deg, w.alpha)) return;
  failed[best] = true;  // never tried again
  // At the stress-free posture a fresh model is that state exactly; elsewhere the last live
  // equilibrium is restored (it converged there, so it does again, else start afresh).
  const bool at_reference = theta_was == fe->stress_free_angle_deg() && alpha_was == 0.0;
  if (at_reference || !fe->restart_at(U, theta_was, alpha_was))
    fe = std::make_unique<MuscleModel>(model_->config, name);
}

MuscleState LiveForceSource::solve_muscle(int muscle, double theta_deg, double alpha) const {
  auto& fe = muscles_[std::size_t(muscle)];
  // contact as the tabulator solves it
  if (!fe) fe = std::make_unique<MuscleModel>(model_->config, kMuscleNames[std::size_t(muscle)]);
  const auto start = std::chrono::steady_clock::now();
  start_near(muscle, theta_deg, alpha);
  MuscleState s = fe->solve(theta_deg, alpha);
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();  // with the restart
  return s;
}

void LiveForceSource::count(const MuscleState& s, int* solves) const {
  ++fe_solves_;
  ++*solves;
  fe_wall_s_ += s.wall_s;
}

LiveForceSource::LiveValues LiveForceSource::keep(int muscle, double theta_deg, double alpha,
                                                   const MuscleState& s) const {
  if (!s.converged) {
    char where[96];
    std::snprintf(where, sizeof where, " at theta = %.6g deg, alpha = %.6g", theta_deg, alpha);
    throw NotConverged(std::string("live FE solve of the ") + kMuscleNames[std::size_t(muscle)] + where +
                       " did not converge: " + s.failure);
  }
  const LiveValues v{s.force_N, s.hinge_moment_Nmm};
  cache_[std::size_t(muscle)].emplace(std::pair{theta_deg, alpha}, v);
  return v;
}

// One muscle's solve, or what it threw.
struct LiveForceSource::Attempt {
  std::optional<MuscleState> state;
  std::exception_ptr error;
};

LiveForceSource::Attempt LiveForceSource::attempt(int muscle, double theta_deg, double alpha) const {
  try {
    return {solve_muscle(muscle, theta_deg, alpha), nullptr};
  } catch (...) {
    return {std::nullopt, std::current_exception()};
  }
}

void LiveForceSource::solve_both(double theta_deg, double alpha_b, double alpha_t, int* solves) const {
  if (cached(0, theta_deg, alpha_b) || cached(1, theta_deg, alpha_t)) return;  // live_values solves the other
  take_warm_states();  // here, not on the two threads below
  std::future<Attempt> triceps;  // its destructor waits, whatever happens below
  if (std::thread::hardware_concurrency() >= 2) {
    try {
      triceps = std::async(std::launch::async, [&] { return attempt(1, theta_deg, alpha_t); });
    } catch (const std::system_error&) {
      // no thread to be had: the triceps is solved after the biceps
    }
  }
  const Attempt b = attempt(0, theta_deg, alpha_b);
  const Attempt t = triceps.valid() ? triceps.get() : attempt(1, theta_deg, alpha_t);
  // Both models have moved, in turn or at once alike: every solve is counted and every
  // converged one cached before a failure is reported, the biceps' first.
  const std::array sides{std::tuple{0, alpha_b, &b}, std::tuple{1, alpha_t, &t}};
  for (const auto& [muscle, alpha, a] : sides)
    if (a->state) {
      count(*a->state, solves);
      if (a->state->converged) keep(muscle, theta_deg, alpha, *a->state);
    }
  for (const auto& [muscle, alpha, a] : sides) {
    if (a->error) std::rethrow_exception(a->error);
    if (!a->state->converged) keep(muscle, theta_deg, alpha, *a->state);  // throws NotConverged
  }
}

eq::SurfaceSample LiveForceSource::live_sample(int muscle, double theta_deg, double alpha, int* solves) const {
  const eq::SurfaceSample slopes = jacobian_[std::size_t(muscle)].evaluate(theta_deg, alpha);
  eq::SurfaceSample s;
  s.value = live_values(muscle, theta_deg, alpha, solves).force_N;
  s.d_dtheta_per_deg = slopes.d_dtheta_per_deg;  // Jacobian approximation only (see the header)
  s.d_dalpha = slopes.d_dalpha;
  s.error_estimate = 0.0;  // no interpolation; the FE discretisation error is not estimated
  s.trusted = true;
  return s;
}

eq::SurfaceSample LiveForceSource::live_moment_sample(int muscle, double theta_deg, double alpha, int* solves) const {
  const eq::SurfaceSample slopes = moment_jacobian_[std::size_t(muscle)].evaluate(theta_deg, alpha);
  eq::SurfaceSample s;
  s.value = live_values(muscle, theta_deg, alpha, solves).hinge_moment_Nmm;
  s.d_dtheta_per_deg = slopes.d_dtheta_per_deg;  // Jacobian approximation only, as for the forces
  s.d_dalpha = slopes.d_dalpha;
  s.error_estimate = 0.0;
  s.trusted = true;
  return s;
}

// Replaces each muscle of the table's sample s that live mode or its trust asks for by live
// values; with hinge moments, force and moment of a muscle come from the same solve.
eq::ForceSample LiveForceSource::evaluate_from(eq::ForceSample s, double theta_deg, double alpha_b,
                                               double alpha_t) const {
  int solves = 0;
  const bool moments = s.has_hinge_moments;
  const bool b_ok = s.biceps.trusted && (!moments || s.biceps_moment.trusted);
  const bool t_ok = s.triceps.trusted && (!moments || s.triceps_moment.trusted);
  if (mode_ == Mode::live || (!b_ok && !t_ok)) solve_both(theta_deg, alpha_b, alpha_t, &solves);
  if (mode_ == Mode::live || !b_ok) {
    s.biceps = live_sample(0, theta_deg, alpha_b, &solves);
    if (moments) s.biceps_moment = live_moment_sample(0, theta_deg, alpha_b, &solves);
    s.biceps_live = true;
  }
  if (mode_ == Mode::live || !t_ok) {
    s.triceps = live_sample(1, theta_deg, alpha_t, &solves);
    if (moments) s.triceps_moment = live_moment_sample(1, theta_deg, alpha_t, &solves);
    s.triceps_live = true;
  }
  s.levers = levers_.evaluate(theta_deg);
  s.fe_solves = solves;
  return s;
}

eq::ForceSample LiveForceSource::evaluate(double theta_deg, double alpha_b, double alpha_t) const {
  return evaluate_from(table_.evaluate(theta_deg, alpha_b, alpha_t), theta_deg, alpha_b, alpha_t);
}

eq::ForceSample LiveForceSource::evaluate_with_hinge_moments(double theta_deg, double alpha_b, double alpha_t) const {
  return evaluate_from(table_.evaluate_with_hinge_moments(theta_deg, alpha_b, alpha_t), theta_deg, alpha_b, alpha_t);
}

}  // namespace elbow::model
