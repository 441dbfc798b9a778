// The continuum moment balance M = M_B + M_T + F·l_F (docs/equilibrium.md, "Continuum
// moment"): the switch's names, its identity with the lever-arm balance where the hinge moments
// are F·l exactly, the interpolated hinge moment at the nodes and its derivatives, trust, the
// refusal of a table without hinge moments, and — on the shipped default table — the forward
// angle against an independent root of M(θ) built from the stored hinge moments.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>

#include <unistd.h>

#include "equilibrium/effective_lever_arms.hpp"
#include "equilibrium/engine.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"
#include "tests/synthetic_moment_table.hpp"

namespace elbow::eq {
namespace {

using elbow::testing::synthetic_moment_table;

Engine engine_on(const ForceTable& t) { return Engine(std::make_shared<TableForceSource>(t)); }

SolveOptions with(MomentMode mode, Method method = Method::newton) {
  SolveOptions o;
  o.moment = mode;
  o.method = method;
  return o;
}

TEST(MomentMode, NamesRoundTripAndAnythingElseIsBadInput) {
  EXPECT_EQ(parse_moment_mode("lever-arm"), MomentMode::lever_arm);
  EXPECT_EQ(parse_moment_mode("continuum"), MomentMode::continuum);
  for (MomentMode m : {MomentMode::lever_arm, MomentMode::continuum}) EXPECT_EQ(parse_moment_mode(moment_mode_name(m)), m);
  for (const char* bad : {"lever_arm", "Continuum", "both", ""}) {
    try {
      parse_moment_mode(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("\"") + bad + "\""), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(SolveOptions{}.moment, MomentMode::lever_arm);  // the paper's balance by default
}

// Hinge moments that are F·l exactly: both balances are the same M(θ, α_B, α_T, F).
TEST(ContinuumMoment, EqualsTheLeverArmBalanceWhereHingeMomentsAreForceTimesLever) {
  const Engine e = engine_on(synthetic_moment_table());
  const double F = e.state({60.0, 0.5, 0.3}, {}).force_N;
  const double Fc = e.state({60.0, 0.5, 0.3}, with(MomentMode::continuum)).force_N;
  EXPECT_NEAR(Fc, F, 1e-12 * std::abs(F));
  for (Method m : {Method::newton, Method::secant, Method::interp}) {
    for (const ForwardQuery q : {ForwardQuery{0.5, 0.3, F}, ForwardQuery{0.5, 0.5, 25.0}, ForwardQuery{0.3, 0.7, 0.0}}) {
      const Answer a = e.forward(q, with(MomentMode::lever_arm, m));
      const Answer c = e.forward(q, with(MomentMode::continuum, m));
      ASSERT_TRUE(a.converged && c.converged) << method_name(m) << " " << a.message << " " << c.message;
      EXPECT_NEAR(c.theta_deg, a.theta_deg, 1e-9) << method_name(m);
      EXPECT_EQ(a.moment, MomentMode::lever_arm);
      EXPECT_EQ(c.moment, MomentMode::continuum);
      EXPECT_TRUE(c.trusted);
      EXPECT_NEAR(c.biceps_moment_Nmm, a.biceps_moment_Nmm, 1e-9 * std::abs(a.biceps_moment_Nmm));
      EXPECT_NEAR(c.slope, a.slope, 1e-9 * std::abs(a.slope));
    }
  }
  const InverseQuery iq{Muscle::triceps, 60.0, 0.5, F};
  EXPECT_NEAR(e.inverse(iq, with(MomentMode::continuum)).alpha_t, e.inverse(iq, {}).alpha_t, 1e-11);
  const std::vector<SeriesStep> steps{{1, 0.5, 0.5, 25.0}, {2, 0.6, 0.5, 45.0}, {3, 0.4, 0.5, 15.0}};
  const auto sa = e.series(steps, with(MomentMode::lever_arm, Method::secant));
  const auto sc = e.series(steps, with(MomentMode::continuum, Method::secant));
  ASSERT_EQ(sa.size(), 3u);
  ASSERT_EQ(sc.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(sc[k].theta_deg, sa[k].theta_deg, 1e-9) << k;
}

// Hinge moments k·F·l with k ≠ 1: the continuum balance is the lever-arm balance of the
// forces scaled by k (an independent table), and differs from the unscaled one.
TEST(ContinuumMoment, DiffersFromTheLeverArmBalanceAsTheHingeMomentsDo) {
  constexpr double kB = 0.8, kT = 1.1;
  const Engine e = engine_on(synthetic_moment_table(kB, kT));
  const Engine scaled = engine_on(synthetic_moment_table(1.0, 1.0, kB, kT));
  for (const ForwardQuery q : {ForwardQuery{0.5, 0.5, 25.0}, ForwardQuery{0.5, 0.5, 40.0}}) {
    const Answer c = e.forward(q, with(MomentMode::continuum));
    const Answer s = scaled.forward(q, {});
    const Answer a = e.forward(q, {});
    ASSERT_TRUE(c.converged && s.converged && a.converged);
    EXPECT_NEAR(c.theta_deg, s.theta_deg, 1e-9);
    EXPECT_GT(std::abs(c.theta_deg - a.theta_deg), 0.5);  // a real difference, not the same balance
    EXPECT_NEAR(c.biceps_moment_Nmm, kB * c.biceps_force_N * c.biceps_lever_mm, 1e-9 * std::abs(c.biceps_moment_Nmm));
    EXPECT_NEAR(c.triceps_moment_Nmm, kT * c.triceps_force_N * c.triceps_lever_mm,
                1e-9 * std::abs(c.triceps_moment_Nmm));
  }
  // "Force from state": F = −(M_B + M_T)/l_F.
  const Answer st = e.state({70.0, 0.8858, 0.29}, with(MomentMode::continuum));
  const double lF = -kDefaultForearmLength_mm * std::sin(70.0 * std::numbers::pi / 180.0);
  EXPECT_NEAR(st.force_N, -(st.biceps_moment_Nmm + st.triceps_moment_Nmm) / lF, 1e-12 * std::abs(st.force_N));
  EXPECT_NEAR(st.force_N, scaled.state({70.0, 0.8858, 0.29}, {}).force_N, 1e-12 * std::abs(st.force_N));
}

// Hinge moments of no particular form: the surface reproduces the stored values at the nodes,
// with zero error estimate there, and its derivatives are those of the C¹ interpolant.
ForceTable rough_moment_table() {
  ForceTable t = synthetic_moment_table();
  for (MuscleTable* m : {&t.biceps, &t.triceps})
    for (Eigen::Index i = 0; i < m->hinge_moment_Nmm.rows(); ++i)
      for (Eigen::Index j = 0; j < m->hinge_moment_Nmm.cols(); ++j)
        m->hinge_moment_Nmm(i, j) = (m == &t.biceps ? 1.0 : -1.0) *
                                    (2e4 * std::sin(0.03 * t.theta_deg[std::size_t(i)]) * (1.0 + m->alpha[std::size_t(j)]) +
                                     300.0 * double((7 * i + 3 * j) % 5));
  return t;
}

TEST(ContinuumMoment, InterpolatedHingeMomentIsTheStoredOneAtEveryNode) {
  const ForceTable t = rough_moment_table();
  const TableForceSource src(t);
  ASSERT_TRUE(src.has_hinge_moments());
  const Engine e(std::make_shared<TableForceSource>(t));
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i)
    for (std::size_t j = 0; j < t.biceps.alpha.size(); ++j) {
      const double th = t.theta_deg[i], a = t.biceps.alpha[j];
      const ForceSample s = src.evaluate_with_hinge_moments(th, a, a);
      const double mb = t.biceps.hinge_moment_Nmm(Eigen::Index(i), Eigen::Index(j));
      const double mt = t.triceps.hinge_moment_Nmm(Eigen::Index(i), Eigen::Index(j));
      ASSERT_TRUE(s.has_hinge_moments && s.trusted());
      EXPECT_NEAR(s.biceps_moment.value, mb, 1e-12 * std::abs(mb) + 1e-9) << th << " " << a;
      EXPECT_NEAR(s.triceps_moment.value, mt, 1e-12 * std::abs(mt) + 1e-9) << th << " " << a;
      EXPECT_NEAR(s.biceps_moment.error_estimate, 0.0, 1e-9 * std::abs(mb) + 1e-9);
      const double lF = -kDefaultForearmLength_mm * std::sin(th * std::numbers::pi / 180.0);
      const auto m = e.moment(th, a, a, 30.0, MomentMode::continuum);
      EXPECT_NEAR(m.moment_Nmm, mb + mt + 30.0 * lF, 1e-9 * (std::abs(mb) + std::abs(mt)) + 1e-9);
    }
  // Derivatives off the nodes against central differences of the same surface.
  const double th = 57.3, ab = 0.41, at = 0.27, F = 44.0, h = 1e-5;
  const auto M = [&](double x, double b, double c) { return e.moment(x, b, c, F, MomentMode::continuum).moment_Nmm; };
  const auto m = e.moment(th, ab, at, F, MomentMode::continuum);
  EXPECT_NEAR(m.dM_dtheta_per_deg, (M(th + h, ab, at) - M(th - h, ab, at)) / (2 * h), 1e-5 * std::abs(m.dM_dtheta_per_deg));
  EXPECT_NEAR(m.dM_dalpha_b, (M(th, ab + h, at) - M(th, ab - h, at)) / (2 * h), 1e-5 * std::abs(m.dM_dalpha_b));
  EXPECT_NEAR(m.dM_dalpha_t, (M(th, ab, at + h) - M(th, ab, at - h)) / (2 * h), 1e-5 * std::abs(m.dM_dalpha_t));
  EXPECT_GT(m.error_estimate_Nmm, 0.0);  // between nodes the rough data are not bicubic
  EXPECT_DOUBLE_EQ(m.error_estimate_Nmm, std::abs(m.forces.biceps_moment.error_estimate) +
                                             std::abs(m.forces.triceps_moment.error_estimate));
}

TEST(ContinuumMoment, AMissingHingeMomentIsAHoleOfTheContinuumBalanceOnly) {
  ForceTable t = synthetic_moment_table();
  // θ = 58° (index 24), α_T = 0.3 (index 3): in the stencil of a root near 57–59°.
  t.triceps.hinge_moment_Nmm(24, 3) = std::numeric_limits<double>::quiet_NaN();
  const Engine e = engine_on(t);
  const double F = e.state({57.5, 0.5, 0.3}, {}).force_N;
  const Answer a = e.forward({0.5, 0.3, F}, {});
  EXPECT_TRUE(a.converged && a.trusted);
  // The continuum balance has a hole there: never an answer, even when untrusted ones are allowed.
  for (const bool allow : {false, true}) {
    SolveOptions o = with(MomentMode::continuum);
    o.allow_untrusted = allow;
    bool refused = false;
    try {
      refused = !e.forward({0.5, 0.3, F}, o).converged;
    } catch (const NotConverged&) {
      refused = true;
    }
    EXPECT_TRUE(refused) << allow;
  }
  const Answer st = e.state({57.5, 0.5, 0.3}, with(MomentMode::continuum));  // F from a NaN moment: no answer
  EXPECT_FALSE(st.converged);
  EXPECT_NE(st.message.find("hinge-moment"), std::string::npos) << st.message;
  const ForceSample s = TableForceSource(t).evaluate_with_hinge_moments(57.5, 0.5, 0.3);
  EXPECT_TRUE(s.triceps.trusted);
  EXPECT_FALSE(s.triceps_moment.trusted);
  EXPECT_FALSE(s.trusted());
  // A non-converged node is untrusted in both balances.
  ForceTable u = synthetic_moment_table();
  u.triceps.converged(24, 3) = 0;
  EXPECT_FALSE(TableForceSource(u).evaluate_with_hinge_moments(57.5, 0.5, 0.3).trusted());
}

TEST(ContinuumMoment, ATableWithoutHingeMomentsRefusesItAsBadInput) {
  const Engine e = testing::paper_engine();
  EXPECT_FALSE(e.source().has_hinge_moments());
  const SolveOptions c = with(MomentMode::continuum);
  EXPECT_THROW(e.forward({0.8858, 0.29, 44.0}, c), InputError);
  EXPECT_THROW(e.inverse({Muscle::triceps, 70.0, 0.8858, 22.0}, c), InputError);
  EXPECT_THROW(e.state({70.0, 0.8858, 0.29}, c), InputError);
  EXPECT_THROW(e.series({{1, 0.8858, 0.29, 44.0}}, c), InputError);
  EXPECT_THROW(e.moment(70.0, 0.8858, 0.29, 22.0, MomentMode::continuum), InputError);
  EXPECT_THROW(effective_lever_arms(testing::paper_table()), InputError);
  try {
    e.require_moment_data(MomentMode::continuum);
    FAIL();
  } catch (const InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("hinge_moment_Nmm"), std::string::npos) << ex.what();
  }
  EXPECT_TRUE(e.forward({0.8858, 0.29, 44.0}, {}).converged);  // the lever-arm balance is unaffected
}

TEST(EffectiveLeverArms, AreHingeMomentOverForceBesideTheTendonExcursionLeverArm) {
  constexpr double kB = 0.8, kT = 1.1;
  const ForceTable t = synthetic_moment_table(kB, kT);
  const auto rows = effective_lever_arms(t);
  ASSERT_EQ(rows.size(), t.theta_deg.size() * (t.biceps.alpha.size() + t.triceps.alpha.size()));
  EXPECT_EQ(rows.front().muscle, Muscle::biceps);
  EXPECT_EQ(rows.back().muscle, Muscle::triceps);
  for (const auto& r : rows) {
    const bool b = r.muscle == Muscle::biceps;
    const double l = b ? elbow::testing::synthetic_biceps_lever_mm(r.theta_deg) : elbow::testing::synthetic_triceps_lever_mm(r.theta_deg);
    EXPECT_NEAR(r.tendon_excursion_lever_mm, l, 1e-12 * std::abs(l));
    EXPECT_NEAR(r.effective_lever_mm, (b ? kB : kT) * l, 1e-12 * std::abs(l));
  }
  const std::string path = testing::scratch("effective.csv");
  write_effective_lever_arms_csv(path, rows);
  std::ifstream in(path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "muscle,alpha,theta_deg,converged,force_N,hinge_moment_Nmm,effective_lever_mm,tendon_excursion_lever_mm");
  EXPECT_EQ(first.rfind("biceps,0,10,1,", 0), 0u) << first;
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
}

}  // namespace
}  // namespace elbow::eq
