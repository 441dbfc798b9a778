#pragma once
// Scalar root finders for the moment balance M(x) = 0, x being θ (deg) or one activation.
// They know nothing of muscles: the engine hands them a probe returning M and dM/dx.
// This pair is also the only code that uses NLopt.
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace elbow::eq {

inline constexpr double kNoBracket = std::numeric_limits<double>::quiet_NaN();

struct Probe {
  double moment_Nmm = 0.0;
  double slope = 0.0;    // dM/dx from the interpolant
  bool trusted = true;   // false if this evaluation used untrusted data (the solvers only pass it on)
};
using ProbeFn = std::function<Probe(double x)>;

struct RootOptions {
  double tol_Nmm = 1e-5;  // paper eq. 34: stop when |M| ≤ ε
  double lo = 0.0, hi = 1.0;  // iterates are clamped into [lo, hi]
  int max_iterations = 100;
  bool record_history = false;
};

struct RootIteration {
  double x = 0.0;
  double moment_Nmm = 0.0;
  double slope = 0.0;  // the slope the method used at this iterate (secant quotient or dM/dx)
};

struct RootResult {
  double x = 0.0;
  double moment_Nmm = 0.0;
  double slope = 0.0;  // analytic dM/dx at x
  int iterations = 0;  // iterates evaluated, the starting one counted as 1 (as in Tables 2–5)
  bool converged = false;
  bool trusted = true;  // every probe the solver evaluated was trusted, not just the one at x
  std::string message;  // why it did not converge
  std::vector<RootIteration> history;
};

// The paper's secant scheme (eqs. 29–30, 32–33): x0 is the auxiliary point (not counted),
// x1 the first iterate; iterates are clamped to [lo, hi].
RootResult solve_secant_paper(const ProbeFn& f, double x0, double x1, const RootOptions& opt);

// Secant started at a predicted root x1 with a known slope there (`--live`: the
// table's answer and its dM/dx start the live-FE solve, so no auxiliary point is spent). The
// first step is x1 − M(x1)/slope1; later steps use the quotient of the last two iterates. A
// quotient that is not finite, is zero, or has the other sign than slope1 (two nearly equal
// moments, or a kink) is replaced by the last good slope. Iterates are clamped to [lo, hi].
RootResult solve_secant_from_slope(const ProbeFn& f, double x1, double slope1, const RootOptions& opt);

// Newton with the interpolant's derivative, safeguarded: steps are clamped to [lo, hi], and
// once a sign change is known a step leaving the bracket is replaced by bisection.
// bracket_lo/hi (optional, NaN for none) give a known sign-change interval.
RootResult solve_newton(const ProbeFn& f, double x_start, const RootOptions& opt, double bracket_lo = kNoBracket,
                        double bracket_hi = kNoBracket);

struct Bracket {
  double lo = 0.0, hi = 0.0;
};
struct SignChangeScan {
  std::vector<Bracket> brackets;
  bool trusted = true;  // every scan probe was trusted: a bracket found (or missed) from untrusted data is not
};
// Every interval between consecutive scan nodes (restricted to [lo, hi], endpoints added)
// on which M changes sign; a node where M is exactly 0 yields a degenerate bracket.
SignChangeScan scan_sign_changes(const ProbeFn& f, const std::vector<double>& nodes, double lo, double hi);

// The "brent" method: Brent–Dekker on a sign-change bracket [a, b] (Brent 1973, ch. 4) —
// inverse quadratic interpolation or a secant step where it stays well inside the bracket,
// bisection otherwise, so the bracket shrinks at least geometrically and the solve always
// ends; no derivative is used (an independent check of Newton's analytic slopes). Converged
// only when |M| ≤ opt.tol_Nmm was reached; a bracket that collapses onto a jump of M (a
// sign change without a root) is reported as not converged. Requires M(a)·M(b) ≤ 0; both
// end points count as iterations.
RootResult solve_brent_dekker(const ProbeFn& f, double a, double b, const RootOptions& opt);

// The "praxis" method: the root as the minimiser of M² on the bracket [a, b], with
// stopval = ε², by NLopt's PRAXIS (Brent's principal-axis minimiser). A minimiser only knows
// M², so it can stop at a small |M| > ε (a flat valley in M²); that is reported as not
// converged. Requires M(a)·M(b) ≤ 0.
RootResult solve_praxis_bracket(const ProbeFn& f, double a, double b, const RootOptions& opt);

}  // namespace elbow::eq
