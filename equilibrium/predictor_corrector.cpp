#include "equilibrium/predictor_corrector.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "common/errors.hpp"

namespace elbow::eq {
namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

constexpr double kPredictorTol_Nmm = 1e-5;  // paper eq. 34: the table's answer costs microseconds

// The predictor's options: the user's method and start points, the paper's tolerance, and
// untrusted answers allowed — a table made from another model still predicts well.
SolveOptions predictor_options(const SolveOptions& o) {
  SolveOptions p = o;
  p.tol_Nmm = kPredictorTol_Nmm;
  p.allow_untrusted = true;
  p.history = false;
  p.first_slope.reset();
  return p;
}

// Runs the table's solve; a failed one (no equilibrium in the grid, a NaN hole) predicts nothing.
template <typename Solve>
Prediction predict(Solve&& solve, double (*value)(const Answer&)) {
  Prediction p;
  try {
    const Answer a = solve();
    p.converged = a.converged && std::isfinite(a.slope) && a.slope != 0.0;
    p.value = value(a);
    p.slope = a.slope;
    p.iterations = a.iterations;
    p.trusted = a.trusted;
    p.wall_s = a.wall_s;
  } catch (const NotConverged&) {
    p.converged = false;
  }
  return p;
}

// The live solve's options: the paper's secant, started at the prediction with its slope if
// there is one, else from the user's θ⁽⁰⁾, θ⁽¹⁾ (α⁽¹⁾); free of the table's grid.
SolveOptions corrector_options(const SolveOptions& o, const Prediction& p, bool inverse) {
  SolveOptions c = o;
  c.method = Method::secant;
  c.allow_untrusted = false;  // a live answer is trusted or an error
  c.beyond_grid = true;
  c.first_slope.reset();
  if (p.converged) {
    (inverse ? c.alpha1 : c.theta1_deg) = p.value;
    c.first_slope = p.slope;
  }
  return c;
}

}  // namespace

PredictorCorrector::PredictorCorrector(std::shared_ptr<const Engine> predictor, std::shared_ptr<const Engine> corrector)
    : predictor_(std::move(predictor)), corrector_(std::move(corrector)) {
  if (!predictor_ || !corrector_) throw std::invalid_argument("PredictorCorrector needs two engines");
}

Answer PredictorCorrector::forward(const ForwardQuery& q, const SolveOptions& o) const {
  const double start = now_s();
  const Prediction p = predict([&] { return predictor_->forward(q, predictor_options(o)); },
                               [](const Answer& a) { return a.theta_deg; });
  Answer a = corrector_->forward(q, corrector_options(o, p, false));
  a.prediction = p;
  a.wall_s = now_s() - start;
  return a;
}

Answer PredictorCorrector::inverse(const InverseQuery& q, const SolveOptions& o) const {
  const double start = now_s();
  const bool b = q.muscle == Muscle::biceps;
  const Prediction p = predict([&] { return predictor_->inverse(q, predictor_options(o)); },
                               b ? +[](const Answer& a) { return a.alpha_b; } : +[](const Answer& a) { return a.alpha_t; });
  Answer a = corrector_->inverse(q, corrector_options(o, p, true));
  a.prediction = p;
  a.wall_s = now_s() - start;
  return a;
}

Answer PredictorCorrector::state(const StateQuery& q, const SolveOptions& o) const {
  SolveOptions c = o;
  c.allow_untrusted = false;
  return corrector_->state(q, c);
}

std::vector<Answer> PredictorCorrector::series(const std::vector<SeriesStep>& steps, const SolveOptions& options) const {
  // A live FE solve that does not converge ends the series at that step (the paper's secant).
  return solve_series(
      steps, options, [this](const ForwardQuery& q, const SolveOptions& o) { return forward(q, o); },
      method_name(Method::secant), kSourceLive);
}

void PredictorCorrector::require_moment_data(MomentMode mode) const {
  predictor_->require_moment_data(mode);
  corrector_->require_moment_data(mode);
}

}  // namespace elbow::eq
