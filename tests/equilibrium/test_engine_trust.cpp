// Trust region (non-converged stencil nodes, model hash) and the interp method's report of
// every equilibrium with its stability, on a synthetic table with seven roots.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "equilibrium/engine.hpp"
#include "common/sha256.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using testing::paper_engine;
using testing::paper_table;

// Paper table with one non-converged triceps node at θ = 58°, α = 0.3: in the stencil of the
// Table 5 step-1 equilibrium (57.47°, α_T = 0.29).
ForceTable table_with_hole() {
  ForceTable t = paper_table();
  t.triceps.converged(48, 3) = 0;
  t.triceps.force_N(48, 3) = std::numeric_limits<double>::quiet_NaN();
  return t;
}

TEST(EngineTrust, UntrustedAnswerIsRefused) {
  ForceTable t = paper_table();
  t.triceps.converged(48, 3) = 0;  // the value is still there, but not certified
  const Engine e(std::make_shared<TableForceSource>(t));
  for (Method m : {Method::secant, Method::newton, Method::brent, Method::praxis, Method::interp}) {
    SolveOptions o;
    o.method = m;
    try {
      e.forward({0.8858, 0.29, 44.0}, o);
      FAIL() << "untrusted answer was returned by " << method_name(m);
    } catch (const NotConverged& ex) {
      EXPECT_NE(std::string(ex.what()).find("untrusted"), std::string::npos) << ex.what();
    }
  }
}

TEST(EngineTrust, SeriesStopsAtAnUntrustedStepAndKeepsEarlierOnes) {
  ForceTable t = paper_table();
  t.triceps.converged(48, 3) = 0;
  const Engine e(std::make_shared<TableForceSource>(t));
  const auto out = e.series({{0, 0.8858, 0.29, 22.0}, {1, 0.8858, 0.29, 44.0}, {2, 0.32, 0.29, 44.0}}, {});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].converged);
  EXPECT_TRUE(out[0].trusted);
  EXPECT_FALSE(out[1].converged);
  EXPECT_NE(out[1].message.find("untrusted"), std::string::npos) << out[1].message;
}

TEST(EngineTrust, NaNHoleNeverYieldsAnAnswer) {
  const Engine e(std::make_shared<TableForceSource>(table_with_hole()));
  bool refused = false;
  try {
    refused = !e.forward({0.8858, 0.29, 44.0}, {}).converged;
  } catch (const NotConverged&) {
    refused = true;
  }
  EXPECT_TRUE(refused);
}

TEST(EngineTrust, AllowUntrustedAnswersAndSaysSo) {
  ForceTable t = paper_table();
  t.triceps.converged(48, 3) = 0;  // value kept: the data exist but are not certified
  const Engine e(std::make_shared<TableForceSource>(t));
  SolveOptions o;
  o.allow_untrusted = true;
  const Answer a = e.forward({0.8858, 0.29, 44.0}, o);
  ASSERT_TRUE(a.converged);
  EXPECT_FALSE(a.trusted);
  EXPECT_NEAR(a.theta_deg, 57.4747, 1e-3);
  // Away from the hole the same table answers trusted.
  EXPECT_TRUE(e.forward({0.8858, 0.29, 22.0}, {}).trusted);
}

// Paper table with one non-converged (value kept) triceps node at θ = 60°, α = 0.3: in the
// stencil of the starts θ⁽⁰⁾ = 60°, θ⁽¹⁾ = 61° of the Table 4 solve, not of its answer 70°
// (cell [70°, 71°], whose patch uses θ nodes 69…72): the hole is only on the way there.
ForceTable table_with_hole_on_the_path() {
  ForceTable t = paper_table();
  t.triceps.converged(50, 3) = 0;
  return t;
}

TEST(EngineTrust, AnUntrustedEvaluationOnTheWayMakesTheAnswerUntrusted) {
  const Engine e(std::make_shared<TableForceSource>(table_with_hole_on_the_path()));
  const double F = paper_engine().state({70.0, 0.8858, 0.29}, {}).force_N;
  // The answer itself sits on trusted data: judged at the final point alone it would pass.
  EXPECT_TRUE(e.source().evaluate(70.0, 0.8858, 0.29).trusted());
  EXPECT_FALSE(e.source().evaluate(60.0, 0.8858, 0.29).trusted());
  for (Method m : {Method::secant, Method::newton, Method::brent, Method::praxis, Method::interp}) {
    SolveOptions o;
    o.method = m;
    o.theta0_deg = 60.0;  // secant: θ⁽⁰⁾ = 60°, θ⁽¹⁾ = 61° (paper); newton starts at 60°
    o.theta1_deg = 61.0;
    EXPECT_THROW(e.forward({0.8858, 0.29, F}, o), NotConverged) << method_name(m);
    o.allow_untrusted = true;
    const Answer a = e.forward({0.8858, 0.29, F}, o);
    ASSERT_TRUE(a.converged) << method_name(m) << ": " << a.message;
    EXPECT_NEAR(a.theta_deg, 70.0, 1e-4) << method_name(m);
    EXPECT_FALSE(a.trusted) << method_name(m);
  }
  // A Newton path that stays clear of the hole is trusted.
  SolveOptions o;
  o.theta0_deg = 68.0;
  const Answer a = e.forward({0.8858, 0.29, F}, o);
  EXPECT_TRUE(a.trusted);
  EXPECT_NEAR(a.theta_deg, 70.0, 1e-4);
}

TEST(EngineTrust, InverseAuxiliaryPointCountsForTrust) {
  // Hole at the triceps node θ = 70°, α = 0.5: only the secant's α⁽⁰⁾ = |0.51 − 0.01| and the
  // first iterate α⁽¹⁾ = 0.51 touch it; the answer α_T = 0.29 has a stencil 0.198…0.4.
  ForceTable t = paper_table();
  t.triceps.converged(60, 5) = 0;
  const Engine e(std::make_shared<TableForceSource>(t));
  const double F = paper_engine().state({70.0, 0.8858, 0.29}, {}).force_N;
  EXPECT_TRUE(e.source().evaluate(70.0, 0.8858, 0.29).trusted());
  SolveOptions o;
  o.method = Method::secant;
  o.alpha1 = 0.51;
  EXPECT_THROW(e.inverse({Muscle::triceps, 70.0, 0.8858, F}, o), NotConverged);
  o.allow_untrusted = true;
  const Answer a = e.inverse({Muscle::triceps, 70.0, 0.8858, F}, o);
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_NEAR(a.alpha_t, 0.29, 1e-6);
  EXPECT_FALSE(a.trusted);
}

TEST(EngineTrust, NaNHoleIsNeverAnAnswerEvenWhenUntrustedIsAllowed) {
  const Engine e(std::make_shared<TableForceSource>(table_with_hole()));
  for (Method m : {Method::secant, Method::newton, Method::brent, Method::praxis, Method::interp}) {
    SolveOptions o;
    o.method = m;
    o.allow_untrusted = true;
    const Answer a = e.forward({0.8858, 0.29, 44.0}, o);
    // Whatever a method reports, NaN data never becomes a converged equilibrium.
    if (a.converged) {
      EXPECT_TRUE(std::isfinite(a.theta_deg)) << method_name(m);
      EXPECT_LE(std::abs(a.moment_Nmm), 1e-5) << method_name(m);
      EXPECT_FALSE(a.trusted) << method_name(m);
    } else {
      EXPECT_FALSE(a.message.empty()) << method_name(m);
    }
  }
  SolveOptions o;
  o.allow_untrusted = true;
  const Answer s = e.state({57.5, 0.8858, 0.29}, o);
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.message.empty());
}

TEST(EngineTrust, ModelHashMismatchMakesEveryAnswerUntrusted) {
  const std::string right = sha256_file_hex(testing::paper_csv());
  EXPECT_EQ(right, paper_table().model_sha256);
  const Engine ok(std::make_shared<TableForceSource>(paper_table(), right));
  EXPECT_TRUE(ok.state({70.0, 0.8858, 0.29}, {}).trusted);
  const Engine bad(std::make_shared<TableForceSource>(paper_table(), sha256_hex("another model")));
  EXPECT_THROW(bad.state({70.0, 0.8858, 0.29}, {}), NotConverged);
}

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // FIPS 180-2 two-block message.
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// B chosen so that M(θ) = F L_F sin θ · 0.2 sin(π θ / 20°) with T = 0: roots at 20°, 40°, …, 140°.
ForceTable seven_root_table(double force_N) {
  ForceTable t = paper_table();
  const auto levers = LeverArms::paper_polynomial();
  for (Eigen::Index i = 0; i < t.biceps.force_N.rows(); ++i) {
    const double th = t.theta_deg[static_cast<std::size_t>(i)];
    const auto l = levers.evaluate(th);
    const double g = 0.2 * std::sin(std::numbers::pi * th / 20.0);
    for (Eigen::Index j = 0; j < t.biceps.force_N.cols(); ++j) t.biceps.force_N(i, j) = -force_N * l.force_mm * (1 + g) / l.biceps_mm;
  }
  t.triceps.force_N.setZero();
  return t;
}

TEST(EngineInterp, ReportsEveryEquilibriumWithItsStability) {
  const double F = 30.0;
  const Engine e(std::make_shared<TableForceSource>(seven_root_table(F)));
  SolveOptions o;
  o.method = Method::interp;
  o.theta0_deg = 61.0;
  const Answer a = e.forward({0.5, 0.0, F}, o);
  ASSERT_TRUE(a.converged) << a.message;
  ASSERT_EQ(a.roots.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) {
    const auto& r = a.roots[k];
    EXPECT_NEAR(r.x, 20.0 * static_cast<double>(k + 1), 0.01);
    EXPECT_LE(std::abs(r.moment_Nmm), 1e-5);
    EXPECT_TRUE(r.trusted);
    // Stable where M falls through zero: sin(πθ/20°) falls at 20°, 60°, 100°, 140°.
    EXPECT_EQ(r.stable, k % 2 == 0) << r.x;
  }
  EXPECT_NEAR(a.theta_deg, 60.0, 0.01);  // the reported answer is the root nearest θ⁽⁰⁾
  // Newton from 61° lands on the same root; brent picks the bracket nearest θ⁽⁰⁾.
  o.method = Method::newton;
  EXPECT_NEAR(e.forward({0.5, 0.0, F}, o).theta_deg, 60.0, 0.01);
  o.method = Method::brent;
  EXPECT_NEAR(e.forward({0.5, 0.0, F}, o).theta_deg, 60.0, 0.01);
}

TEST(EngineInterp, EachRootCarriesItsOwnTrustAndTheScanTaintsTheAnswer) {
  const double F = 30.0;
  ForceTable t = seven_root_table(F);
  t.biceps.converged(90, 5) = 0;  // θ = 100°, α_B = 0.5: in the stencil of the root at 100° only
  const Engine e(std::make_shared<TableForceSource>(t));
  SolveOptions o;
  o.method = Method::interp;
  o.theta0_deg = 61.0;
  // The primary root (60°) is on trusted data, but the scan that found it was not.
  EXPECT_THROW(e.forward({0.5, 0.0, F}, o), NotConverged);
  o.allow_untrusted = true;
  const Answer a = e.forward({0.5, 0.0, F}, o);
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_FALSE(a.trusted);
  EXPECT_NEAR(a.theta_deg, 60.0, 0.01);
  ASSERT_EQ(a.roots.size(), 7u);
  for (std::size_t k = 0; k < 7; ++k) EXPECT_EQ(a.roots[k].trusted, k != 4) << a.roots[k].x;
}

TEST(EngineInterp, ABracketWithoutARootMeansNoCompleteAnswer) {
  // A NaN hole at the root θ = 80° (B at α_B = 0.5): cells [78°, 82°] are NaN, the scan sees a
  // spurious sign change on [77°, 78°], and that bracket has no root. Reporting the other six
  // as "all equilibria" would be false, so the interp answer is not converged.
  const double F = 30.0;
  ForceTable t = seven_root_table(F);
  t.biceps.converged(70, 5) = 0;
  t.biceps.force_N(70, 5) = std::numeric_limits<double>::quiet_NaN();
  const Engine e(std::make_shared<TableForceSource>(t));
  SolveOptions o;
  o.method = Method::interp;
  o.theta0_deg = 61.0;
  o.allow_untrusted = true;
  const Answer a = e.forward({0.5, 0.0, F}, o);
  EXPECT_FALSE(a.converged);
  EXPECT_NE(a.message.find("the sign change on [77, 78]"), std::string::npos) << a.message;
  EXPECT_NE(a.message.find("list of equilibria would be incomplete"), std::string::npos) << a.message;
}

}  // namespace
}  // namespace elbow::eq
