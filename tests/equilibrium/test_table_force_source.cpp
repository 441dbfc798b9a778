// TableForceSource locates a probe's θ once for all its surfaces: what it returns must be,
// bit for bit, what each muscle's surface gives on its own.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "equilibrium/force_source.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

void expect_same(const SurfaceSample& a, const SurfaceSample& b, double theta, double alpha) {
  EXPECT_EQ(a.value, b.value) << "theta " << theta << " alpha " << alpha;
  EXPECT_EQ(a.d_dtheta_per_deg, b.d_dtheta_per_deg) << "theta " << theta << " alpha " << alpha;
  EXPECT_EQ(a.d_dalpha, b.d_dalpha) << "theta " << theta << " alpha " << alpha;
  EXPECT_EQ(a.error_estimate, b.error_estimate) << "theta " << theta << " alpha " << alpha;
  EXPECT_EQ(a.trusted, b.trusted) << "theta " << theta << " alpha " << alpha;
}

// θ inside, on nodes, an ulp off them and outside the grid; α likewise on each axis.
std::vector<double> thetas() {
  std::vector<double> th{5.0, 10.0, 150.0, 155.0, std::nextafter(150.0, 0.0), std::nextafter(10.0, 200.0)};
  for (double t = 10.0; t <= 150.0; t += 3.37) th.push_back(t);
  for (double t = 20.0; t <= 140.0; t += 20.0) th.insert(th.end(), {t, std::nextafter(t, 0.0), std::nextafter(t, 200.0)});
  return th;
}

std::vector<double> alphas(const std::vector<double>& nodes) {
  std::vector<double> a{-0.1, 1.1, 0.0371, 0.5555, 0.9999};
  for (const double n : nodes) a.insert(a.end(), {n, std::nextafter(n, -1.0), std::nextafter(n, 2.0)});
  return a;
}

TEST(TableForceSource, SharedThetaGivesEachSurfacesOwnEvaluation) {
  const auto& t = testing::paper_table();
  const TableForceSource source(t);
  const BicubicSurface biceps(t.theta_deg, t.biceps.alpha, t.biceps.force_N, t.biceps.converged);
  const BicubicSurface triceps(t.theta_deg, t.triceps.alpha, t.triceps.force_N, t.triceps.converged);
  for (const double th : thetas())
    for (const double ab : alphas(t.biceps.alpha))
      for (const double at : alphas(t.triceps.alpha)) {
        const ForceSample s = source.evaluate(th, ab, at);
        expect_same(s.biceps, biceps.evaluate(th, ab), th, ab);
        expect_same(s.triceps, triceps.evaluate(th, at), th, at);
      }
}

TEST(TableForceSource, SharedThetaGivesEachHingeMomentSurfacesOwnEvaluation) {
  const ForceTable t = read_table(std::string(ELBOW_SOURCE_DIR) + "/data/elbow_table.h5");
  const TableForceSource source(t);
  ASSERT_TRUE(source.has_hinge_moments());
  auto moment_surface = [&](const MuscleTable& m) {
    RowMatrixXu8 ok = m.converged;
    for (Eigen::Index i = 0; i < ok.rows(); ++i)
      for (Eigen::Index j = 0; j < ok.cols(); ++j)
        if (!std::isfinite(m.hinge_moment_Nmm(i, j))) ok(i, j) = 0;
    return BicubicSurface(t.theta_deg, m.alpha, m.hinge_moment_Nmm, ok);
  };
  const BicubicSurface mb = moment_surface(t.biceps), mt = moment_surface(t.triceps);
  for (const double th : thetas())
    for (const double a : alphas(t.biceps.alpha)) {
      const ForceSample s = source.evaluate_with_hinge_moments(th, a, 1.0 - a);
      expect_same(s.biceps_moment, mb.evaluate(th, a), th, a);
      expect_same(s.triceps_moment, mt.evaluate(th, 1.0 - a), th, 1.0 - a);
    }
}

}  // namespace
}  // namespace elbow::eq
