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
  for (const RootResult& b : {solve_brent_dekker(nan, 59.0, 60.0, o), solve_praxis_bracket(nan, 59.0, 60.0, o)}) {
    EXPECT_FALSE(b.converged);
    EXPECT_FALSE(b.trusted);
    EXPECT_FALSE(b.message.empty());
  }
  EXPECT_FALSE(solve_newton(nan, 59.5, o).converged);
  EXPECT_FALSE(solve_secant_paper(nan, 59.0, 59.5, o).converged);
}

// Brent–Dekker against closed forms: a cubic with one root in the bracket, solved to |M| ≤ ε
// in far fewer evaluations than bisection's ~log2(width/resolution); a straight line in one
// step after its ends (the secant step is exact); the end point that is a root.
TEST(RootSolvers, BrentDekkerFindsTheRootOfClosedForms) {
  const double root = std::cbrt(2.0) + 60.0;  // (x − 60)³ − 2 = 0
  const ProbeFn cubic = [](double x) { return Probe{1e3 * (std::pow(x - 60.0, 3) - 2.0), 0.0}; };
  RootOptions o = range(10.0, 150.0);
  o.tol_Nmm = 1e-9;
  const RootResult r = solve_brent_dekker(cubic, 10.0, 150.0, o);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, root, 1e-9);
  EXPECT_LE(std::abs(r.moment_Nmm), o.tol_Nmm);
  EXPECT_LT(r.iterations, 30);  // bisection needs ~50 halvings of 140° for this |M|
  EXPECT_EQ(r.history.size(), std::size_t(r.iterations));

  const ProbeFn line = [](double x) { return Probe{3.0 * (x - 42.0), 3.0}; };
  const RootResult l = solve_brent_dekker(line, 10.0, 150.0, range(10.0, 150.0));
  ASSERT_TRUE(l.converged);
  EXPECT_NEAR(l.x, 42.0, 1e-9);
  EXPECT_EQ(l.iterations, 3);

  const RootResult end = solve_brent_dekker(line, 42.0, 150.0, range(10.0, 150.0));
  EXPECT_TRUE(end.converged);
  EXPECT_EQ(end.x, 42.0);
  EXPECT_EQ(end.iterations, 1);
}

// A jump of M across zero (a kink of the table's trust, a step in a force) is a sign change
// without a root: the bracket collapses onto it and the answer says so, never converged.
TEST(RootSolvers, BrentDekkerReportsAJumpAsNoRoot) {
  const ProbeFn step = [](double x) { return Probe{x < 70.0 ? -5.0 : 5.0, 0.0}; };
  const RootResult r = solve_brent_dekker(step, 10.0, 150.0, range(10.0, 150.0));
  EXPECT_FALSE(r.converged);
  EXPECT_NEAR(r.x, 70.0, 1e-9);
  EXPECT_NE(r.message.find("jump"), std::string::npos) << r.message;
  // And the same-sign bracket it must not be given is refused without a search.
  const ProbeFn positive = [](double x) { return Probe{x, 1.0}; };
  const RootResult same = solve_brent_dekker(positive, 10.0, 150.0, range(10.0, 150.0));
  EXPECT_FALSE(same.converged);
  EXPECT_EQ(same.iterations, 2);
}

// PRAXIS minimises M² on the bracket: on a smooth root it reaches |M| ≤ ε.
TEST(RootSolvers, PraxisFindsASmoothRoot) {
  const ProbeFn f = [](double x) { return Probe{20.0 * (x - 73.25), 20.0}; };
  const RootResult r = solve_praxis_bracket(f, 60.0, 90.0, range(10.0, 150.0));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, 73.25, 1e-6);
}

}  // namespace
}  // namespace elbow::eq
