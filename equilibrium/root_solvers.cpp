#include "equilibrium/root_solvers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/nlopt_minimizer.hpp"

namespace elbow::eq {
namespace {

void record(RootResult& r, const RootOptions& opt, double x, double m, double slope) {
  if (opt.record_history) r.history.push_back({x, m, slope});
}

// Evaluates f and folds the probe's trust into r: an answer is only as trusted as every
// evaluation that led to it, not just the last one.
Probe probe(const ProbeFn& f, double x, RootResult& r) {
  const Probe p = f(x);
  r.trusted = r.trusted && p.trusted;
  return p;
}

// Takes iterate i at x into r (history row with the slope the method used, last x, M,
// dM/dx, count); true when it meets the stopping rule |M| <= tol (paper eq. 34).
bool accept_iterate(RootResult& r, const RootOptions& opt, int i, double x, const Probe& p, double slope_used) {
  record(r, opt, x, p.moment_Nmm, slope_used);
  r.x = x;
  r.moment_Nmm = p.moment_Nmm;
  r.slope = p.slope;
  r.iterations = i;
  r.converged = std::abs(p.moment_Nmm) <= opt.tol_Nmm;
  return r.converged;
}

}  // namespace

RootResult solve_secant_paper(const ProbeFn& f, double x0, double x1, const RootOptions& opt) {
  RootResult r;
  double x_prev = std::clamp(x0, opt.lo, opt.hi);
  double m_prev = probe(f, x_prev, r).moment_Nmm;
  double x = std::clamp(x1, opt.lo, opt.hi);
  for (int i = 1; i <= opt.max_iterations; ++i) {
    const Probe p = probe(f, x, r);
    const double quotient = (p.moment_Nmm - m_prev) / (x - x_prev);  // paper eq. 30 / eq. 33
    if (accept_iterate(r, opt, i, x, p, quotient)) return r;
    if (!std::isfinite(quotient) || quotient == 0.0) {
      r.message = "secant quotient is zero or undefined at x = " + std::to_string(x);
      return r;
    }
    const double x_next = std::clamp(x - p.moment_Nmm / quotient, opt.lo, opt.hi);  // paper eq. 29 / eq. 32, clamped
    x_prev = x;
    m_prev = p.moment_Nmm;
    x = x_next;
  }
  r.message = "secant did not reach |M| <= tol in " + std::to_string(opt.max_iterations) + " iterations";
  return r;
}

RootResult solve_secant_from_slope(const ProbeFn& f, double x1, double slope1, const RootOptions& opt) {
  RootResult r;
  double x = std::clamp(x1, opt.lo, opt.hi), slope = slope1;
  double x_prev = kNoBracket, m_prev = kNoBracket;
  for (int i = 1; i <= opt.max_iterations; ++i) {
    const Probe p = probe(f, x, r);
    if (i > 1) {
      const double quotient = (p.moment_Nmm - m_prev) / (x - x_prev);  // paper eq. 30 / eq. 33
      if (std::isfinite(quotient) && quotient != 0.0 && (quotient > 0.0) == (slope1 > 0.0)) slope = quotient;
    }
    if (accept_iterate(r, opt, i, x, p, slope)) return r;
    if (!std::isfinite(p.moment_Nmm)) {
      r.message = "M is not finite at x = " + std::to_string(x);
      return r;
    }
    const double x_next = std::clamp(x - p.moment_Nmm / slope, opt.lo, opt.hi);  // paper eq. 29 / eq. 32, clamped
    if (x_next == x) {
      r.message = "secant step pinned at x = " + std::to_string(x) + " (no root in range?)";
      return r;
    }
    x_prev = x;
    m_prev = p.moment_Nmm;
    x = x_next;
  }
  r.message = "secant did not reach |M| <= tol in " + std::to_string(opt.max_iterations) + " iterations";
  return r;
}

RootResult solve_newton(const ProbeFn& f, double x_start, const RootOptions& opt, double bracket_lo,
                        double bracket_hi) {
  RootResult r;
  // Last points seen with M < 0 and M > 0: together they bracket a root.
  double x_neg = kNoBracket, x_pos = kNoBracket;
  if (!std::isnan(bracket_lo) && !std::isnan(bracket_hi)) {
    const double m_lo = probe(f, bracket_lo, r).moment_Nmm;
    (m_lo < 0 ? x_neg : x_pos) = bracket_lo;
    (m_lo < 0 ? x_pos : x_neg) = bracket_hi;
  }
  double x = std::clamp(x_start, opt.lo, opt.hi);
  for (int i = 1; i <= opt.max_iterations; ++i) {
    const Probe p = probe(f, x, r);
    if (accept_iterate(r, opt, i, x, p, p.slope)) return r;
    (p.moment_Nmm < 0 ? x_neg : x_pos) = x;
    const bool bracketed = !std::isnan(x_neg) && !std::isnan(x_pos);
    double x_next = x - p.moment_Nmm / p.slope;  // Newton step, paper eq. 29 with the analytic derivative
    if (bracketed) {
      const double a = std::min(x_neg, x_pos), b = std::max(x_neg, x_pos);
      if (!std::isfinite(x_next) || x_next <= a || x_next >= b) x_next = 0.5 * (a + b);  // bisection safeguard
      if (b - a <= 1e-15 * std::max(1.0, std::abs(b))) {
        r.message = "bracket collapsed without reaching |M| <= tol (discontinuous M?)";
        return r;
      }
    } else {
      if (!std::isfinite(x_next)) {
        r.message = "zero derivative at x = " + std::to_string(x) + " with no sign change seen";
        return r;
      }
      x_next = std::clamp(x_next, opt.lo, opt.hi);
      if (x_next == x) {
        r.message = "Newton step pinned at the bound x = " + std::to_string(x) + " (no root in range?)";
        return r;
      }
    }
    x = x_next;
  }
  r.message = "Newton did not reach |M| <= tol in " + std::to_string(opt.max_iterations) + " iterations";
  return r;
}

SignChangeScan scan_sign_changes(const ProbeFn& f, const std::vector<double>& nodes, double lo, double hi) {
  std::vector<double> xs{lo};
  for (double n : nodes)
    if (n > lo && n < hi) xs.push_back(n);
  xs.push_back(hi);
  SignChangeScan out;
  auto moment_at = [&](double x) {
    const Probe p = f(x);
    out.trusted = out.trusted && p.trusted;
    return p.moment_Nmm;
  };
  double m_prev = moment_at(xs[0]);
  if (m_prev == 0.0) out.brackets.push_back({xs[0], xs[0]});
  for (std::size_t k = 1; k < xs.size(); ++k) {
    const double m = moment_at(xs[k]);
    if (m == 0.0)
      out.brackets.push_back({xs[k], xs[k]});
    else if (m_prev != 0.0 && (m < 0) != (m_prev < 0))
      out.brackets.push_back({xs[k - 1], xs[k]});
    m_prev = m;
  }
  return out;
}

namespace {

// The scan landed exactly on a root: one evaluation there is the answer.
RootResult degenerate_bracket(const ProbeFn& f, double x, const RootOptions& opt) {
  RootResult r;
  const Probe p = probe(f, x, r);
  accept_iterate(r, opt, 1, x, p, p.slope);
  return r;
}

}  // namespace

RootResult solve_brent_dekker(const ProbeFn& f, double a, double b, const RootOptions& opt) {
  if (a == b) return degenerate_bracket(f, a, opt);
  RootResult r;
  int n = 0;
  // The iterate taken is always b, the best point so far; c is the other end of the bracket.
  const auto evaluate = [&](double x) {
    const Probe p = probe(f, x, r);
    accept_iterate(r, opt, ++n, x, p, p.slope);
    return p.moment_Nmm;
  };
  double Ma = evaluate(a);
  if (r.converged) return r;
  double Mb = evaluate(b);
  if (r.converged) return r;
  if (!std::isfinite(Ma) || !std::isfinite(Mb) || std::signbit(Ma) == std::signbit(Mb)) {
    r.message = "brent needs M of opposite signs at the bracket's ends";
    return r;
  }
  double c = a, Mc = Ma, step = b - a, older_step = step;
  // x below this resolution is rounding: the bracket cannot shrink further.
  const double x_resolution = 1e-13 * (std::abs(a) + std::abs(b)) + 1e-300;
  while (n < opt.max_iterations) {
    if (std::signbit(Mb) == std::signbit(Mc)) {  // keep [b, c] a sign change
      c = a;
      Mc = Ma;
      step = older_step = b - a;
    }
    if (std::abs(Mc) < std::abs(Mb)) {  // b the better end
      a = b;
      b = c;
      c = a;
      Ma = Mb;
      Mb = Mc;
      Mc = Ma;
    }
    const double half = 0.5 * (c - b);
    if (std::abs(half) <= x_resolution) {
      r.x = b;
      r.moment_Nmm = Mb;
      r.message = "M changes sign across " + std::to_string(b) + " without a root (|M| = " +
                  std::to_string(std::abs(Mb)) + " N·mm > tol): a jump, not an equilibrium";
      return r;
    }
    double next = half;  // bisection unless interpolation is safe
    if (std::abs(older_step) >= x_resolution && std::abs(Ma) > std::abs(Mb)) {
      const double s = Mb / Ma;
      double p, q;
      if (a == c) {  // two points: secant
        p = 2.0 * half * s;
        q = 1.0 - s;
      } else {  // three points: inverse quadratic interpolation
        const double qa = Ma / Mc, rb = Mb / Mc;
        p = s * (2.0 * half * qa * (qa - rb) - (b - a) * (rb - 1.0));
        q = (qa - 1.0) * (rb - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      // Accept the interpolated step only well inside the bracket and shorter than half the
      // step before last (Dekker's safeguard, which bounds the number of slow steps).
      if (2.0 * p < std::min(3.0 * half * q - std::abs(x_resolution * q), std::abs(older_step * q))) {
        older_step = step;
        next = p / q;
      } else {
        older_step = step = half;
      }
    } else {
      older_step = step = half;
    }
    step = next;
    a = b;
    Ma = Mb;
    b += std::abs(step) > x_resolution ? step : std::copysign(x_resolution, half);
    Mb = evaluate(b);
    if (r.converged) return r;
    if (!std::isfinite(Mb)) {
      r.message = "M is not finite at x = " + std::to_string(b);
      return r;
    }
  }
  r.message = "brent did not reach |M| <= tol in " + std::to_string(opt.max_iterations) + " evaluations";
  return r;
}

RootResult solve_praxis_bracket(const ProbeFn& f, double a, double b, const RootOptions& opt) {
  if (a == b) return degenerate_bracket(f, a, opt);
  RootResult r;
  // Until an evaluation gives a finite M there is no best point: all-NaN probes (a NaN hole)
  // must not leave the zero-initialised M looking like |M| <= tol.
  r.x = 0.5 * (a + b);
  r.moment_Nmm = std::numeric_limits<double>::quiet_NaN();
  double best_abs = std::numeric_limits<double>::infinity();
  // Objective M(x)²: its minimum on a sign-change bracket is the root, where it is 0.
  const Objective m_squared = [&](const std::vector<double>& x) {
    const Probe p = probe(f, x[0], r);
    ++r.iterations;
    record(r, opt, x[0], p.moment_Nmm, p.slope);
    if (std::abs(p.moment_Nmm) < best_abs) {
      best_abs = std::abs(p.moment_Nmm);
      r.x = x[0];
      r.moment_Nmm = p.moment_Nmm;
      r.slope = p.slope;
    }
    return p.moment_Nmm * p.moment_Nmm;
  };
  const double lo = std::min(a, b), hi = std::max(a, b);
  MinimizerOptions mo;
  mo.algorithm = MinimizerAlgorithm::praxis;
  // PRAXIS keeps to a box by an infinite objective outside it, which spoils its parabolic line
  // searches when the root is near an edge of a one-cell bracket: its box is the whole range,
  // it starts inside the bracket with steps of a quarter of it.
  mo.stopval = opt.tol_Nmm * opt.tol_Nmm;  // stop as soon as |M| ≤ ε (paper eq. 34)
  mo.xtol_rel = 1e-15;
  mo.max_evaluations = opt.max_iterations;
  mo.initial_step = {0.25 * (hi - lo)};
  const MinimizerResult m = minimize_bounded(m_squared, {0.5 * (lo + hi)}, {opt.lo}, {opt.hi}, mo);
  r.converged = std::abs(r.moment_Nmm) <= opt.tol_Nmm;
  if (!r.converged)
    r.message = "NLopt PRAXIS stopped (" + m.status + ") at |M| = " + std::to_string(std::abs(r.moment_Nmm)) +
                " N·mm > tol";
  return r;
}

}  // namespace elbow::eq
