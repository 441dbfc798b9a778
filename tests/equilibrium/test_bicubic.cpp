// Interpolant: node reproduction on the non-uniform α axis, analytic derivatives against
// finite differences, C¹ continuity across cell edges, and the trust flags.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "equilibrium/bicubic.hpp"
#include "equilibrium/lever_arms.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using testing::paper_table;

BicubicSurface paper_triceps() {
  const auto& t = paper_table();
  return BicubicSurface(t.theta_deg, t.triceps.alpha, t.triceps.force_N, t.triceps.converged);
}

TEST(Bicubic, ReproducesEveryNodeOfTheNonUniformTricepsAxis) {
  const auto& t = paper_table();
  const auto s = paper_triceps();
  ASSERT_DOUBLE_EQ(t.triceps.alpha[2], 0.198);
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i)
    for (std::size_t j = 0; j < t.triceps.alpha.size(); ++j) {
      const double v = s.evaluate(t.theta_deg[i], t.triceps.alpha[j]).value;
      ASSERT_NEAR(v, t.triceps.force_N(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), 1e-9)
          << "theta " << t.theta_deg[i] << " alpha " << t.triceps.alpha[j];
    }
}

TEST(Bicubic, AnalyticDerivativesMatchFiniteDifferences) {
  const auto s = paper_triceps();
  const double h_t = 1e-5, h_a = 1e-7;
  for (double th : {12.3, 57.47, 70.0 + 1e-3, 118.6, 149.2})
    for (double a : {0.05, 0.19, 0.2, 0.29, 0.61, 0.97}) {
      const auto p = s.evaluate(th, a);
      const double fd_t = (s.evaluate(th + h_t, a).value - s.evaluate(th - h_t, a).value) / (2 * h_t);
      const double fd_a = (s.evaluate(th, a + h_a).value - s.evaluate(th, a - h_a).value) / (2 * h_a);
      EXPECT_NEAR(p.d_dtheta_per_deg, fd_t, 1e-5 * (1 + std::abs(fd_t))) << th << " " << a;
      EXPECT_NEAR(p.d_dalpha, fd_a, 1e-4 * (1 + std::abs(fd_a))) << th << " " << a;
    }
}

TEST(Bicubic, ValueAndSlopesContinuousAcrossCellEdges) {
  const auto s = paper_triceps();
  const double e = 1e-9;
  // Across the non-uniform α edge 0.198 and a θ edge.
  const auto l = s.evaluate(63.4, 0.198 - e), r = s.evaluate(63.4, 0.198 + e);
  EXPECT_NEAR(l.value + 2 * e * l.d_dalpha, r.value, 1e-8);
  EXPECT_NEAR(l.d_dalpha, r.d_dalpha, 1e-3);
  EXPECT_NEAR(l.d_dtheta_per_deg, r.d_dtheta_per_deg, 1e-5);
  const auto a = s.evaluate(64.0 - e, 0.37), b = s.evaluate(64.0 + e, 0.37);
  EXPECT_NEAR(a.d_dtheta_per_deg, b.d_dtheta_per_deg, 1e-5);
  EXPECT_NEAR(a.d_dalpha, b.d_dalpha, 1e-4);
}

TEST(Bicubic, ExactForQuadraticsOnANonUniformGrid) {
  const std::vector<double> th = {10, 11.5, 13, 16, 17, 21};
  const std::vector<double> al = {0, 0.1, 0.198, 0.3, 0.55, 1.0};
  auto f = [](double x, double y) { return 3 + 0.5 * x - 2 * y + 0.01 * x * x + 4 * y * y - 0.3 * x * y; };
  RowMatrixXd v(6, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) v(i, j) = f(th[static_cast<std::size_t>(i)], al[static_cast<std::size_t>(j)]);
  const BicubicSurface s(th, al, v, RowMatrixXu8::Ones(6, 6));
  for (double x : {10.0, 12.2, 15.9, 20.99})
    for (double y : {0.0, 0.15, 0.25, 0.7, 1.0}) {
      const auto p = s.evaluate(x, y);
      EXPECT_NEAR(p.value, f(x, y), 1e-11);
      EXPECT_NEAR(p.d_dtheta_per_deg, 0.5 + 0.02 * x - 0.3 * y, 1e-10);
      EXPECT_NEAR(p.d_dalpha, -2 + 8 * y - 0.3 * x, 1e-10);
    }
}

TEST(Bicubic, ErrorEstimateVanishesAtNodesAndIsSmallOnThePaperTable) {
  const auto s = paper_triceps();
  EXPECT_NEAR(s.evaluate(70.0, 0.3).error_estimate, 0.0, 1e-9);
  const auto p = s.evaluate(57.47, 0.29);
  EXPECT_GT(p.error_estimate, 0.0);
  EXPECT_LT(p.error_estimate, 1.0);  // N, on a ~400 N force
}

TEST(Bicubic, TrustFollowsTheStencilAndTheGrid) {
  auto t = paper_table();
  t.triceps.converged(48, 3) = 0;  // θ = 58°, α = 0.3
  const BicubicSurface s(t.theta_deg, t.triceps.alpha, t.triceps.force_N, t.triceps.converged);
  EXPECT_FALSE(s.evaluate(57.47, 0.29).trusted);  // cell [57,58]x[0.198,0.3]: node in the patch
  EXPECT_FALSE(s.evaluate(59.5, 0.45).trusted);   // cell [59,60]x[0.4,0.5]: node in the slope stencil
  EXPECT_TRUE(s.evaluate(61.5, 0.29).trusted);    // cell [61,62]: stencil 60..63, clear of 58
  EXPECT_TRUE(s.evaluate(57.47, 0.75).trusted);   // α stencil 0.6..0.9, clear of 0.3
  EXPECT_FALSE(s.evaluate(9.5, 0.5).trusted);     // outside the grid
  EXPECT_FALSE(s.evaluate(80.0, 1.01).trusted);
}

TEST(LeverArms, PaperPolynomialsAtSeventyDegrees) {
  const auto l = LeverArms::paper_polynomial().evaluate(70.0);
  EXPECT_NEAR(l.triceps_mm, -25.5, 0.05);  // docs/model.md §2
  EXPECT_NEAR(l.biceps_mm, 40.2, 0.05);
  EXPECT_NEAR(-l.force_mm, 265.5, 0.05);
  const double h = 1e-5;
  const auto lp = LeverArms::paper_polynomial().evaluate(70.0 + h), lm = LeverArms::paper_polynomial().evaluate(70.0 - h);
  EXPECT_NEAR(l.d_force_mm_per_deg, (lp.force_mm - lm.force_mm) / (2 * h), 1e-6);
  EXPECT_NEAR(l.d_biceps_mm_per_deg, (lp.biceps_mm - lm.biceps_mm) / (2 * h), 1e-6);
}

TEST(LeverArms, SampledModelGeometryIsC1AndReproducesSamples) {
  auto table = LeverArms::sample_paper_polynomial(paper_table().theta_deg);
  table.source = "model-geometry";
  const auto sampled = LeverArms::from_table(table);
  const auto poly = LeverArms::paper_polynomial();
  EXPECT_FALSE(sampled.is_polynomial());
  for (double th : {10.0, 37.0, 70.0, 150.0}) EXPECT_NEAR(sampled.evaluate(th).biceps_mm, poly.evaluate(th).biceps_mm, 1e-12);
  // A quadratic is reproduced exactly by the three-point slopes.
  EXPECT_NEAR(sampled.evaluate(57.47).triceps_mm, poly.evaluate(57.47).triceps_mm, 1e-10);
  EXPECT_NEAR(sampled.evaluate(57.47).d_triceps_mm_per_deg, poly.evaluate(57.47).d_triceps_mm_per_deg, 1e-10);
}

// The cell a binary search gives: the reference the locator must agree with everywhere.
int searched_cell(const std::vector<double>& nodes, double x) {
  const auto i = std::upper_bound(nodes.begin(), nodes.end(), x) - nodes.begin() - 1;
  return static_cast<int>(std::clamp<long>(i, 0, static_cast<long>(nodes.size()) - 2));
}

// Uniform axes as tables write them (decimal text, i·h, a + (b − a)·i/n) and the paper's
// non-uniform triceps axis; probes at every node, an ulp either side, midpoints and beyond.
std::vector<std::vector<double>> test_axes() {
  std::vector<std::vector<double>> axes(5);
  axes[0] = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  for (int i = 0; i <= 10; ++i) axes[1].push_back(i * 0.1);
  for (int i = 0; i <= 36; ++i) axes[2].push_back(-3.0 + 10.0 * i / 36.0);
  for (int i = 0; i <= 140; ++i) axes[3].push_back(10.0 + i);
  axes[4] = paper_table().triceps.alpha;
  return axes;
}

std::vector<double> probes_of(const std::vector<double>& nodes) {
  std::vector<double> xs{nodes.front() - 1.0, nodes.back() + 1.0};
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    xs.push_back(nodes[k]);
    xs.push_back(std::nextafter(nodes[k], -HUGE_VAL));
    xs.push_back(std::nextafter(nodes[k], HUGE_VAL));
    if (k + 1 < nodes.size()) xs.push_back(0.5 * (nodes[k] + nodes[k + 1]));
  }
  return xs;
}

TEST(AxisLocator, CellIsTheBinarySearchsAtNodesTheirNeighboursAndBeyond) {
  for (const auto& nodes : test_axes()) {
    const AxisLocator axis(nodes);
    for (const double x : probes_of(nodes))
      ASSERT_EQ(axis.cell(x), searched_cell(nodes, x)) << "x = " << x << " on [" << nodes.front() << ", " << nodes.back()
                                                       << "] with " << nodes.size() << " nodes";
    EXPECT_EQ(axis.cell(nodes.back()), static_cast<int>(nodes.size()) - 2);  // the last node closes the last cell
  }
}

// Far outside any int's range and NaN: an end cell, never an undefined conversion.
TEST(AxisLocator, HugeAndNanCoordinatesGiveAnEndCell) {
  for (const auto& nodes : test_axes()) {
    const AxisLocator axis(nodes);
    const int last = static_cast<int>(nodes.size()) - 2;
    EXPECT_EQ(axis.cell(1e300), last);
    EXPECT_EQ(axis.cell(-1e300), 0);
    EXPECT_EQ(axis.cell(HUGE_VAL), last);
    EXPECT_EQ(axis.cell(-HUGE_VAL), 0);
    const int at_nan = axis.cell(std::numeric_limits<double>::quiet_NaN());
    EXPECT_TRUE(at_nan == 0 || at_nan == last) << at_nan;
  }
}

TEST(AxisLocator, LocateClampsAndGivesTheOffsetInTheCell) {
  for (const auto& nodes : test_axes()) {
    const AxisLocator axis(nodes);
    for (const double x : probes_of(nodes)) {
      const AxisPoint p = axis.locate(x);
      const double xc = std::clamp(x, nodes.front(), nodes.back());
      const auto c = static_cast<std::size_t>(searched_cell(nodes, xc));
      EXPECT_EQ(p.inside, x >= nodes.front() && x <= nodes.back());
      EXPECT_EQ(p.x, xc);
      ASSERT_EQ(p.cell, static_cast<int>(c));
      EXPECT_EQ(p.width, nodes[c + 1] - nodes[c]);
      EXPECT_EQ(p.offset, (xc - nodes[c]) / (nodes[c + 1] - nodes[c]));
    }
  }
}

}  // namespace
}  // namespace elbow::eq
