#pragma once
// Bound-constrained derivative-free minimisation through NLopt: the one translation unit
// that sees NLopt. Used by the equilibrium engine's bracketing solve and by the model
// calibration.
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace elbow {

// crs2: NLopt's controlled random search with local mutation, a global stage over the whole
// box (the calibration's, before BOBYQA: local fits alone ended in local minima). praxis:
// Brent's principal-axis method (NLopt keeps it inside the box by returning +inf outside).
enum class MinimizerAlgorithm { bobyqa, nelder_mead, sbplx, crs2, praxis };

struct MinimizerOptions {
  MinimizerAlgorithm algorithm = MinimizerAlgorithm::bobyqa;
  double stopval = -std::numeric_limits<double>::infinity();  // stop once f ≤ stopval
  double xtol_rel = 1e-8, xtol_abs = 0.0, ftol_rel = 0.0, ftol_abs = 0.0;
  int max_evaluations = 1000;
  std::vector<double> initial_step;  // empty: NLopt's default
  unsigned population = 0;           // crs2's population; 0: NLopt's default, 10 (n + 1)
  unsigned seed = 0;                 // crs2's random seed (fixed, so that a fit is repeatable)
};

struct MinimizerResult {
  std::vector<double> x;
  double f = std::numeric_limits<double>::quiet_NaN();
  int n_evaluations = 0;
  bool success = false;  // NLopt reported a positive status (a stopping criterion met)
  std::string status;    // NLopt's status, e.g. "XTOL_REACHED", "MAXEVAL_REACHED"
};

using Objective = std::function<double(const std::vector<double>& x)>;

// Minimises f over lo ≤ x ≤ hi from x0 (clamped into the box). Exceptions thrown by f
// stop the run and propagate.
MinimizerResult minimize_bounded(const Objective& f, std::vector<double> x0, const std::vector<double>& lo,
                                 const std::vector<double>& hi, const MinimizerOptions& options);

}  // namespace elbow
