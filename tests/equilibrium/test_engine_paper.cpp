// Every scenario on the paper's own force tables (docs/model.md §8): reference state, Tables 2–5,
// |M| ≤ ε for every converged answer, and agreement between the four methods.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "equilibrium/engine.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using testing::paper_engine;

constexpr double kTol = 1e-5;  // N·mm, paper eq. 34
const Method kEveryMethod[] = {Method::secant, Method::newton, Method::brent, Method::praxis, Method::interp};

SolveOptions opts(Method m) {
  SolveOptions o;
  o.method = m;
  o.tol_Nmm = kTol;
  return o;
}

void expect_equilibrium(const Answer& a) {
  ASSERT_TRUE(a.converged) << a.method << ": " << a.message;
  EXPECT_TRUE(a.trusted);
  EXPECT_LE(std::abs(a.moment_Nmm), kTol) << a.method;
  EXPECT_EQ(a.source, "table");
}

// F̄ of the reference state (paper eq. 35), as the paper's perturbation tests use it.
double reference_force_N(const Engine& e) { return e.state({70.0, 0.8858, 0.29}, {}).force_N; }

TEST(EnginePaper, ReferenceState) {
  const Engine e = paper_engine();
  const Answer a = e.state({70.0, 0.8858, 0.29}, {});
  EXPECT_NEAR(a.force_N, 22.0, 0.05);        // paper: F̄ = 22.0 N
  EXPECT_NEAR(a.biceps_force_N, 451.8, 0.2);  // docs/model.md §8: 451.8 N by interpolation
  EXPECT_NEAR(a.triceps_force_N, 483.1, 0.2); // docs/model.md §8: 483.1 N by interpolation
  EXPECT_NEAR(a.triceps_lever_mm, -25.5, 0.05);
  EXPECT_NEAR(a.biceps_lever_mm, 40.2, 0.05);
  EXPECT_NEAR(a.force_lever_mm, -265.5, 0.05);
  EXPECT_LE(std::abs(a.moment_Nmm), 1e-9);
  EXPECT_TRUE(a.trusted);
  EXPECT_GT(a.error_estimate, 0.0);
}

TEST(EnginePaper, Table4ForwardBackToSeventyDegrees) {
  const Engine e = paper_engine();
  const double F = reference_force_N(e);
  for (Method m : kEveryMethod) {
    SolveOptions o = opts(m);
    o.theta0_deg = m == Method::secant ? 60.0 : 61.0;  // secant: θ⁽⁰⁾ = 60°, θ⁽¹⁾ = 61° (paper)
    o.theta1_deg = 61.0;
    o.history = true;
    const Answer a = e.forward({0.8858, 0.29, F}, o);
    expect_equilibrium(a);
    EXPECT_NEAR(a.theta_deg, 70.0, 1e-4) << method_name(m);
    EXPECT_LT(a.slope, 0.0);  // stable: dM/dθ < 0 in docs/model.md §1's sign
  }
  SolveOptions s = opts(Method::secant);
  s.history = true;
  const Answer a = e.forward({0.8858, 0.29, F}, s);
  ASSERT_GE(a.history.size(), 2u);
  // Row 1 of Table 4: θ = 61°, T = 420.5 N, B = 495.3 N, M = 3.784e3 (paper prints −3.784e3).
  EXPECT_NEAR(a.history[0].x, 61.0, 1e-12);
  EXPECT_NEAR(a.history[0].triceps_force_N, 420.5, 0.2);
  EXPECT_NEAR(a.history[0].biceps_force_N, 495.3, 0.2);
  EXPECT_NEAR(a.history[0].moment_Nmm, 3.784e3, 10.0);
  EXPECT_NEAR(a.history[1].x, 70.122, 0.02);
  EXPECT_LE(a.iterations, 4);  // the paper needed 4
  // With F = 22 N exactly (rounded F̄), the equilibrium moves by ~0.014°.
  EXPECT_NEAR(e.forward({0.8858, 0.29, 22.0}, opts(Method::newton)).theta_deg, 70.0, 0.02);
}

TEST(EnginePaper, Table2InverseTricepsBackToPoint29) {
  const Engine e = paper_engine();
  const double F = reference_force_N(e);
  for (Method m : kEveryMethod) {
    SolveOptions o = opts(m);
    o.alpha1 = 0.20;
    const Answer a = e.inverse({Muscle::triceps, 70.0, 0.8858, F}, o);
    expect_equilibrium(a);
    EXPECT_NEAR(a.alpha_t, 0.290, 1e-6) << method_name(m);
    EXPECT_DOUBLE_EQ(a.alpha_b, 0.8858);
  }
  SolveOptions s = opts(Method::secant);
  s.alpha1 = 0.20;
  s.history = true;
  const Answer a = e.inverse({Muscle::triceps, 70.0, 0.8858, F}, s);
  EXPECT_NEAR(a.history[0].triceps_force_N, 429.3, 0.3);  // Table 2 row 1
  EXPECT_LE(a.iterations, 7);                              // the paper needed 7
  EXPECT_NEAR(e.inverse({Muscle::triceps, 70.0, 0.8858, 22.0}, s).alpha_t, 0.290, 1e-3);
}

TEST(EnginePaper, Table3InverseBicepsBackToPoint8858) {
  const Engine e = paper_engine();
  const double F = reference_force_N(e);
  for (Method m : kEveryMethod) {
    SolveOptions o = opts(m);
    o.alpha1 = 0.56;
    const Answer a = e.inverse({Muscle::biceps, 70.0, 0.29, F}, o);
    expect_equilibrium(a);
    EXPECT_NEAR(a.alpha_b, 0.8858, 1e-6) << method_name(m);
  }
  SolveOptions s = opts(Method::secant);
  s.alpha1 = 0.56;
  s.history = true;
  const Answer a = e.inverse({Muscle::biceps, 70.0, 0.29, F}, s);
  EXPECT_NEAR(a.history[0].biceps_force_N, 351.7, 0.3);  // Table 3 row 1
  EXPECT_LE(a.iterations, 6);                             // the paper needed 6
  EXPECT_NEAR(e.inverse({Muscle::biceps, 70.0, 0.29, 22.0}, s).alpha_b, 0.885, 1e-3);
}

TEST(EnginePaper, Table5SeriesAngles) {
  const Engine e = paper_engine();
  const std::vector<SeriesStep> steps = {{1, 0.8858, 0.29, 44}, {2, 0.32, 0.29, 44}, {3, 0.65, 0.29, 44}};
  const double paper[] = {57.469, 38.273, 50.097};
  for (Method m : kEveryMethod) {
    const auto answers = e.series(steps, opts(m));
    ASSERT_EQ(answers.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      expect_equilibrium(answers[static_cast<std::size_t>(k)]);
      EXPECT_NEAR(answers[static_cast<std::size_t>(k)].theta_deg, paper[k], 0.02) << method_name(m) << " step " << k;
      EXPECT_DOUBLE_EQ(*answers[static_cast<std::size_t>(k)].t, k + 1.0);
    }
  }
  // Table 5 step 1, row 1: θ = 61°, T = 420.55 N, B = 495.29 N.
  SolveOptions s = opts(Method::secant);
  s.history = true;
  const auto a = e.series(steps, s);
  EXPECT_NEAR(a[0].history[0].triceps_force_N, 420.5493, 0.2);
  EXPECT_NEAR(a[0].history[0].biceps_force_N, 495.2903, 0.2);
  EXPECT_NEAR(a[1].history[0].x, a[0].theta_deg, 1e-12);  // warm start at the previous equilibrium
}

TEST(EnginePaper, NewtonNeedsAtMostFourIterationsOnEveryPaperScenario) {
  const Engine e = paper_engine();
  const double F = reference_force_N(e);
  SolveOptions o = opts(Method::newton);
  o.theta0_deg = 61.0;
  EXPECT_LE(e.forward({0.8858, 0.29, F}, o).iterations, 4);
  o.alpha1 = 0.20;
  EXPECT_LE(e.inverse({Muscle::triceps, 70.0, 0.8858, F}, o).iterations, 4);
  o.alpha1 = 0.56;
  EXPECT_LE(e.inverse({Muscle::biceps, 70.0, 0.29, F}, o).iterations, 4);
  for (const auto& a : e.series({{1, 0.8858, 0.29, 44}, {2, 0.32, 0.29, 44}, {3, 0.65, 0.29, 44}}, opts(Method::newton)))
    EXPECT_LE(a.iterations, 4);
}

// Every root finder that is guaranteed to end at |M| ≤ ε agrees with Newton over a sweep of
// activations and loads. PRAXIS minimises M² and may stop short of ε (docs/equilibrium.md,
// "Methods"): where it converges it is the same root, and where it does not, the answer says
// so and still lies next to the root.
TEST(EnginePaper, MethodsAgreeAcrossTheActivationRange) {
  const Engine e = paper_engine();
  int praxis_short = 0, n = 0;
  for (double ab : {0.0, 0.3, 0.7, 1.0})
    for (double at : {0.0, 0.29, 1.0})
      for (double F : {-30.0, 0.0, 44.0}) {
        const Answer ref = e.forward({ab, at, F}, opts(Method::newton));
        expect_equilibrium(ref);
        ++n;
        for (Method m : kEveryMethod) {
          const Answer a = e.forward({ab, at, F}, opts(m));
          if (m == Method::praxis && !a.converged) {
            ++praxis_short;
            EXPECT_GT(std::abs(a.moment_Nmm), kTol);
            EXPECT_NEAR(a.theta_deg, ref.theta_deg, 1e-3) << ab << " " << at << " " << F;
            continue;
          }
          expect_equilibrium(a);
          EXPECT_NEAR(a.theta_deg, ref.theta_deg, 1e-4) << method_name(m) << " " << ab << " " << at << " " << F;
        }
        // The force that holds this equilibrium is the F we started from (eq. 35 closes the loop).
        EXPECT_NEAR(e.state({ref.theta_deg, ab, at}, {}).force_N, F, 1e-6);
      }
  EXPECT_LE(praxis_short, n / 4) << "PRAXIS stopped short of the tolerance in " << praxis_short << " of " << n;
}

TEST(EnginePaper, MomentDerivativesMatchFiniteDifferences) {
  const Engine e = paper_engine();
  const auto m = e.moment(57.3, 0.41, 0.27, 44.0);
  const double h = 1e-6;
  EXPECT_NEAR(m.dM_dtheta_per_deg,
              (e.moment(57.3 + h, 0.41, 0.27, 44).moment_Nmm - e.moment(57.3 - h, 0.41, 0.27, 44).moment_Nmm) / (2 * h),
              1e-3);
  EXPECT_NEAR(m.dM_dalpha_b,
              (e.moment(57.3, 0.41 + h, 0.27, 44).moment_Nmm - e.moment(57.3, 0.41 - h, 0.27, 44).moment_Nmm) / (2 * h),
              1e-1);
  EXPECT_NEAR(m.dM_dalpha_t,
              (e.moment(57.3, 0.41, 0.27 + h, 44).moment_Nmm - e.moment(57.3, 0.41, 0.27 - h, 44).moment_Nmm) / (2 * h),
              1e-1);
}

TEST(EnginePaper, RejectsBadInput) {
  const Engine e = paper_engine();
  EXPECT_THROW(e.forward({1.2, 0.29, 22}, {}), InputError);
  EXPECT_THROW(e.forward({0.5, std::numeric_limits<double>::quiet_NaN(), 22}, {}), InputError);
  SolveOptions o;
  o.theta0_deg = 5.0;
  EXPECT_THROW(e.forward({0.5, 0.29, 22}, o), InputError);
  EXPECT_THROW(e.inverse({Muscle::biceps, 160.0, 0.29, 22}, {}), InputError);
  EXPECT_THROW(e.state({70.0, -0.1, 0.29}, {}), InputError);
  SolveOptions t;
  t.tol_Nmm = 0.0;
  EXPECT_THROW(e.forward({0.5, 0.29, 22}, t), InputError);
  EXPECT_THROW(parse_method("bisect"), InputError);
}

TEST(EnginePaper, SecantStartsThatCoincideAreBadInput) {
  const Engine e = paper_engine();
  SolveOptions o = opts(Method::secant);
  o.alpha1 = 0.005;  // α⁽⁰⁾ = |0.005 − 0.01| = α⁽¹⁾: eq. 33's quotient is 0/0
  EXPECT_THROW(e.inverse({Muscle::triceps, 70.0, 0.8858, 22.0}, o), InputError);
  o.alpha1 = 0.2;
  EXPECT_NO_THROW(e.inverse({Muscle::triceps, 70.0, 0.8858, 22.0}, o));
  SolveOptions f = opts(Method::secant);
  f.theta0_deg = 61.0;
  f.theta1_deg = 61.0;
  EXPECT_THROW(e.forward({0.8858, 0.29, 22.0}, f), InputError);
}

TEST(EnginePaper, SeriesRejectsABadStepBeforeSolvingAndNamesIt) {
  const Engine e = paper_engine();
  try {
    e.series({{1, 0.8858, 0.29, 44}, {2, 0.32, 0.29, 44}, {3, 1.65, 0.29, 44}}, {});
    FAIL() << "a step with alpha_b = 1.65 was accepted";
  } catch (const InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("series step t = 3: alpha_b = 1.65 is outside [0, 1]"), std::string::npos)
        << ex.what();
  }
}

TEST(EnginePaper, NoEquilibriumInRangeIsNotConverged) {
  const Engine e = paper_engine();
  // A huge flexing force pins every method at the bound: never reported as a result.
  for (Method m : kEveryMethod) {
    const Answer a = e.forward({0.0, 1.0, -2000.0}, opts(m));
    EXPECT_FALSE(a.converged) << method_name(m);
    EXPECT_FALSE(a.message.empty());
  }
}

}  // namespace
}  // namespace elbow::eq
