// The continuum balance on the shipped default table (whatever data/elbow_table.h5 is in the
// tree): each paper scenario's forward angle agrees with an independent root of
// M(θ) = M_B(θ, α_B) + M_T(θ, α_T) + F·l_F(θ) built here from the stored hinge moments by
// another C¹ interpolation (Catmull–Rom in α, then in θ) and bisection, within 0.02°.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <limits>
#include <optional>
#include <vector>

#include "equilibrium/engine.hpp"
#include "equilibrium/table_file.hpp"

namespace elbow::eq {
namespace {

const std::string kTable = std::string(ELBOW_SOURCE_DIR) + "/data/elbow_table.h5";

// C¹ Catmull–Rom (finite-difference tangents, one-sided at the ends) through (x, y) at q.
double catmull_rom(const std::vector<double>& x, const std::vector<double>& y, double q) {
  const std::size_t n = x.size();
  std::size_t k = 0;
  while (k + 2 < n && q > x[k + 1]) ++k;
  const auto tangent = [&](std::size_t i) {
    if (i == 0) return (y[1] - y[0]) / (x[1] - x[0]);
    if (i == n - 1) return (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
    return (y[i + 1] - y[i - 1]) / (x[i + 1] - x[i - 1]);
  };
  const double h = x[k + 1] - x[k], t = (q - x[k]) / h;
  const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t, h01 = -2 * t * t * t + 3 * t * t,
               h11 = t * t * t - t * t;
  return h00 * y[k] + h10 * h * tangent(k) + h01 * y[k + 1] + h11 * h * tangent(k + 1);
}

// One muscle's stored hinge moment at (θ, α): along α at every θ node, then along θ.
double hinge_moment_Nmm(const ForceTable& t, const MuscleTable& m, double theta_deg, double alpha) {
  std::vector<double> column(t.theta_deg.size());
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i) {
    std::vector<double> row(m.alpha.size());
    for (std::size_t j = 0; j < m.alpha.size(); ++j) row[j] = m.hinge_moment_Nmm(Eigen::Index(i), Eigen::Index(j));
    column[i] = catmull_rom(m.alpha, row, alpha);
  }
  return catmull_rom(t.theta_deg, column, theta_deg);
}

double lever_F_mm(const ForceTable& t, double theta_deg) {
  return -t.lever_arms.forearm_length_mm * std::sin(theta_deg * std::numbers::pi / 180.0);  // docs/model.md §1
}

double continuum_M(const ForceTable& t, double theta_deg, double ab, double at, double F) {
  return hinge_moment_Nmm(t, t.biceps, theta_deg, ab) + hinge_moment_Nmm(t, t.triceps, theta_deg, at) +
         F * lever_F_mm(t, theta_deg);
}

// Every sign change of M between θ nodes, bisected to 1e-10°.
std::vector<double> independent_roots(const ForceTable& t, double ab, double at, double F) {
  std::vector<double> roots;
  const auto M = [&](double th) { return continuum_M(t, th, ab, at, F); };
  for (std::size_t i = 0; i + 1 < t.theta_deg.size(); ++i) {
    double lo = t.theta_deg[i], hi = t.theta_deg[i + 1], mlo = M(lo);
    if (mlo == 0.0) roots.push_back(lo);
    if ((mlo < 0.0) == (M(hi) < 0.0)) continue;
    while (hi - lo > 1e-10) {
      const double mid = 0.5 * (lo + hi), mm = M(mid);
      ((mm < 0.0) == (mlo < 0.0) ? lo : hi) = mid;
      if ((mm < 0.0) == (mlo < 0.0)) mlo = mm;
    }
    roots.push_back(0.5 * (lo + hi));
  }
  return roots;
}

double nearest(const std::vector<double>& roots, double x) {
  double best = std::numeric_limits<double>::infinity();
  for (double r : roots)
    if (std::abs(r - x) < std::abs(best - x)) best = r;
  return best;
}

TEST(ContinuumDefaultTable, ForwardAnglesAgreeWithAnIndependentRootOfTheStoredHingeMoments) {
  ASSERT_TRUE(std::filesystem::exists(kTable)) << kTable;
  const ForceTable t = read_table(kTable);
  ASSERT_EQ(t.biceps.hinge_moment_Nmm.size(), t.biceps.force_N.size());
  const Engine e(std::make_shared<TableForceSource>(t));
  SolveOptions o;
  o.moment = MomentMode::continuum;
  // The reference state's continuum force, independently: F = −(M_B + M_T)/l_F (eq. 35's form).
  const double F_ref = -(hinge_moment_Nmm(t, t.biceps, 70.0, 0.8858) + hinge_moment_Nmm(t, t.triceps, 70.0, 0.29)) /
                       lever_F_mm(t, 70.0);
  const Answer st = e.state({70.0, 0.8858, 0.29}, o);
  EXPECT_NEAR(st.force_N, F_ref, 0.01 * std::abs(F_ref) + 0.05);
  // Table 4 (the reference state's own F: 70° by construction of the continuum balance) and
  // Table 5 (data/table5_series.csv: α_T = 0.29, F = 44 N).
  struct Case {
    double ab, at, F;
  };
  for (const Case c : {Case{0.8858, 0.29, st.force_N}, Case{0.8858, 0.29, 44.0}, Case{0.32, 0.29, 44.0},
                       Case{0.65, 0.29, 44.0}}) {
    const Answer a = e.forward({c.ab, c.at, c.F}, o);
    ASSERT_TRUE(a.converged) << a.message;
    const std::vector<double> roots = independent_roots(t, c.ab, c.at, c.F);
    ASSERT_FALSE(roots.empty()) << c.ab;
    EXPECT_NEAR(a.theta_deg, nearest(roots, a.theta_deg), 0.02) << "alpha_b " << c.ab << ", F " << c.F;
    std::printf("[ default  ] continuum alpha_b %.4f F %.4f N: engine %.6f deg, independent %.6f deg (%.1e, %zu roots)\n",
                c.ab, c.F, a.theta_deg, nearest(roots, a.theta_deg), a.theta_deg - nearest(roots, a.theta_deg),
                roots.size());
  }
}

}  // namespace
}  // namespace elbow::eq
