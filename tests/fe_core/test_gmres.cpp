// GMRES with a preconditioner: converges to the tolerance when it can, and gives up early,
// unconverged, when the rate it shows cannot get there in the steps allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fe_core/gmres.hpp"

namespace elbow::fe {
namespace {

SparseMatrix diagonal(const std::vector<double>& d) {
  SparseMatrix A(int(d.size()), int(d.size()));
  for (int i = 0; i < int(d.size()); ++i) A.insert(i, i) = d[std::size_t(i)];
  A.makeCompressed();
  return A;
}

Eigen::VectorXd identity(const Eigen::VectorXd& v) { return v; }

// Eigenvalues spread evenly over [1, 2]: GMRES's residual falls by about 17 per step
// (Saad, Iterative Methods for Sparse Linear Systems, 2nd ed., §6.11.4), so 1e-10 takes
// about 9 steps of the 20 allowed.
TEST(Gmres, ReachesTheToleranceWhenTheRateAllowsIt) {
  std::vector<double> d(200);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = 1.0 + double(i) / double(d.size() - 1);
  const SparseMatrix A = diagonal(d);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(200);
  const GmresResult r = gmres(A, b, identity, 1e-10, 20);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.relative_residual, 1e-10);
  EXPECT_LT(r.iterations, 20);
  EXPECT_LT((A * r.x - b).norm(), 1e-10 * b.norm());
}

// Eigenvalues over six decades: the residual falls slowly and evenly, and the first steps'
// rate cannot reach 1e-10 in 20 steps, so GMRES stops well before the 20th.
TEST(Gmres, GivesUpEarlyWhenTheToleranceIsOutOfReach) {
  std::vector<double> d(400);
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::pow(10.0, 6.0 * double(i) / double(d.size() - 1));
  const SparseMatrix A = diagonal(d);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(400);
  const GmresResult r = gmres(A, b, identity, 1e-10, 20);
  EXPECT_FALSE(r.converged);
  EXPECT_GE(r.iterations, 4);
  EXPECT_LT(r.iterations, 10);
  EXPECT_GT(r.relative_residual, 1e-10);
}

// An exact preconditioner: one step.
TEST(Gmres, AnExactPreconditionerConvergesInOneStep) {
  const SparseMatrix A = diagonal({2.0, 3.0, 5.0, 7.0});
  const Eigen::VectorXd d = Eigen::Vector4d(2.0, 3.0, 5.0, 7.0);
  const GmresResult r = gmres(A, Eigen::Vector4d(1.0, 2.0, 3.0, 4.0),
                              [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(v.cwiseQuotient(d)); }, 1e-12, 20);
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
}

}  // namespace
}  // namespace elbow::fe
