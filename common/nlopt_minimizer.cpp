#include "common/nlopt_minimizer.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>

#include <nlopt.h>

namespace elbow {
namespace {

struct Context {
  const Objective* f = nullptr;
  int n_evaluations = 0;
  std::exception_ptr error;
};

double trampoline(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  (void)grad;  // derivative-free algorithms only
  ++ctx->n_evaluations;
  try {
    return (*ctx->f)(std::vector<double>(x, x + n));
  } catch (...) {
    ctx->error = std::current_exception();
    throw std::runtime_error("objective failed");  // NLopt turns this into a forced stop
  }
}

nlopt_algorithm to_nlopt(MinimizerAlgorithm a) {
  switch (a) {
    case MinimizerAlgorithm::bobyqa: return NLOPT_LN_BOBYQA;
    case MinimizerAlgorithm::nelder_mead: return NLOPT_LN_NELDERMEAD;
    case MinimizerAlgorithm::sbplx: return NLOPT_LN_SBPLX;
    case MinimizerAlgorithm::crs2: return NLOPT_GN_CRS2_LM;
    case MinimizerAlgorithm::praxis: return NLOPT_LN_PRAXIS;
  }
  return NLOPT_LN_BOBYQA;
}

}  // namespace

MinimizerResult minimize_bounded(const Objective& f, std::vector<double> x0, const std::vector<double>& lo,
                                 const std::vector<double>& hi, const MinimizerOptions& options) {
  const unsigned n = unsigned(x0.size());
  if (lo.size() != n || hi.size() != n) throw std::invalid_argument("minimize_bounded: bounds do not match x0");
  for (unsigned i = 0; i < n; ++i) x0[i] = std::clamp(x0[i], lo[i], hi[i]);
  nlopt_opt o = nlopt_create(to_nlopt(options.algorithm), n);
  Context ctx;
  ctx.f = &f;
  nlopt_set_lower_bounds(o, lo.data());
  nlopt_set_upper_bounds(o, hi.data());
  nlopt_set_min_objective(o, trampoline, &ctx);
  nlopt_set_stopval(o, options.stopval);
  nlopt_set_xtol_rel(o, options.xtol_rel);
  nlopt_set_xtol_abs1(o, options.xtol_abs);
  nlopt_set_ftol_rel(o, options.ftol_rel);
  nlopt_set_ftol_abs(o, options.ftol_abs);
  nlopt_set_maxeval(o, options.max_evaluations);
  if (options.initial_step.size() == n) nlopt_set_initial_step(o, options.initial_step.data());
  if (options.algorithm == MinimizerAlgorithm::crs2) {
    nlopt_srand(options.seed);
    if (options.population > 0) nlopt_set_population(o, options.population);
  }
  MinimizerResult r;
  r.x = x0;
  const nlopt_result status = nlopt_optimize(o, r.x.data(), &r.f);
  nlopt_destroy(o);
  if (ctx.error) std::rethrow_exception(ctx.error);
  r.n_evaluations = ctx.n_evaluations;
  r.success = status > 0;
  r.status = nlopt_result_to_string(status);
  return r;
}

}  // namespace elbow
