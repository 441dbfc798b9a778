#include "equilibrium/nlopt_root.hpp"

#include <nlopt.h>

#include <cmath>
#include <limits>
#include <string>

namespace elbow::eq {
namespace {

struct Context {
  const ProbeFn* f;
  const RootOptions* opt;
  RootResult* result;
  double best_abs = std::numeric_limits<double>::infinity();
};

// Objective M(x)²: its minimum on a sign-change bracket is the root, where it is 0.
double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  const Probe p = (*c.f)(x[0]);
  if (grad && n == 1) grad[0] = 2.0 * p.moment_Nmm * p.slope;
  auto& r = *c.result;
  ++r.iterations;
  if (c.opt->record_history) r.history.push_back({x[0], p.moment_Nmm, p.slope});
  if (std::abs(p.moment_Nmm) < c.best_abs) {
    c.best_abs = std::abs(p.moment_Nmm);
    r.x = x[0];
    r.moment_Nmm = p.moment_Nmm;
    r.slope = p.slope;
  }
  return p.moment_Nmm * p.moment_Nmm;
}

}  // namespace

RootResult solve_nlopt_bracket(const ProbeFn& f, double a, double b, const RootOptions& opt) {
  RootResult r;
  if (a == b) {  // the scan landed exactly on a root
    const Probe p = f(a);
    r = {a, p.moment_Nmm, p.slope, 1, std::abs(p.moment_Nmm) <= opt.tol_Nmm, {}, {}};
    if (opt.record_history) r.history.push_back({a, p.moment_Nmm, p.slope});
    return r;
  }
  Context ctx{&f, &opt, &r};
  nlopt_opt o = nlopt_create(NLOPT_LN_BOBYQA, 1);
  const double lo = std::min(a, b), hi = std::max(a, b);
  nlopt_set_lower_bounds(o, &lo);
  nlopt_set_upper_bounds(o, &hi);
  nlopt_set_min_objective(o, objective, &ctx);
  nlopt_set_stopval(o, opt.tol_Nmm * opt.tol_Nmm);  // stop as soon as |M| ≤ ε (paper eq. 34)
  nlopt_set_xtol_abs1(o, 0.0);
  nlopt_set_xtol_rel(o, 1e-15);
  nlopt_set_ftol_abs(o, 0.0);
  nlopt_set_maxeval(o, opt.max_iterations);
  const double step = 0.25 * (hi - lo);
  nlopt_set_initial_step(o, &step);
  double x = 0.5 * (lo + hi);
  double fmin = 0.0;
  const nlopt_result status = nlopt_optimize(o, &x, &fmin);
  nlopt_destroy(o);
  r.converged = std::abs(r.moment_Nmm) <= opt.tol_Nmm;
  if (!r.converged)
    r.message = "NLopt BOBYQA stopped (status " + std::to_string(static_cast<int>(status)) + ") at |M| = " +
                std::to_string(std::abs(r.moment_Nmm)) + " N·mm > tol";
  return r;
}

}  // namespace elbow::eq
