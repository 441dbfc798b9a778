// Scalar root finders on closed-form moments: the paper's secant recurrence and counting
// (eqs. 29–30), clamping to the range, and that NaN probes never count as converged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "equilibrium/root_solvers.hpp"

namespace elbow::eq {
namespace {

RootOptions range(double lo, double hi) {
  RootOptions o;
  o.lo = lo;
  o.hi = hi;
  o.record_history = true;
  return o;
}

TEST(RootSolvers, SecantIsThePaperRecurrence) {
  // M = 5 − 0.3 (x − 60) − 0.02 (x − 60)²: iterate by hand with eq. 29 and the eq. 30 quotient.
  const auto m = [](double x) { return 5.0 - 0.3 * (x - 60.0) - 0.02 * (x - 60.0) * (x - 60.0); };
  const ProbeFn f = [&](double x) { return Probe{m(x), 0.0}; };
  const RootResult r = solve_secant_paper(f, 60.0, 61.0, range(10.0, 150.0));
  ASSERT_TRUE(r.converged) << r.message;
  double x_prev = 60.0, x = 61.0;
  ASSERT_GE(r.history.size(), 3u);
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    const double q = (m(x) - m(x_prev)) / (x - x_prev);
    EXPECT_DOUBLE_EQ(r.history[i].x, x) << i;  // θ⁽¹⁾ is iteration 1; θ⁽⁰⁾ is not counted
    EXPECT_DOUBLE_EQ(r.history[i].moment_Nmm, m(x)) << i;
    EXPECT_DOUBLE_EQ(r.history[i].slope, q) << i;
    x_prev = x;
    x = x - m(x) / q;
  }
  EXPECT_EQ(r.iterations, static_cast<int>(r.history.size()));
  EXPECT_LE(std::abs(r.moment_Nmm), 1e-5);
}

TEST(RootSolvers, SecantClampsToTheRangeAndNeverConvergesOutsideIt) {
  // Root at 200°, outside [10°, 150°]: the next iterate is clamped to 150° (paper §2.6.1).
  const ProbeFn f = [](double x) { return Probe{200.0 - x, -1.0}; };
  const RootResult r = solve_secant_paper(f, 60.0, 61.0, range(10.0, 150.0));
  EXPECT_FALSE(r.converged);
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_EQ(r.history[1].x, 150.0);
  EXPECT_FALSE(r.message.empty());
}

TEST(RootSolvers, NaNProbesNeverConverge) {
  const ProbeFn nan = [](double) { return Probe{std::numeric_limits<double>::quiet_NaN(), 0.0, false}; };
  const RootOptions o = range(59.0, 60.0);
  const RootResult b = solve_nlopt_bracket(nan, 59.0, 60.0, o);
  EXPECT_FALSE(b.converged);
  EXPECT_FALSE(b.trusted);
  EXPECT_FALSE(solve_newton(nan, 59.5, o).converged);
  EXPECT_FALSE(solve_secant_paper(nan, 59.0, 59.5, o).converged);
}

}  // namespace
}  // namespace elbow::eq
