// SparseLuSolver: UMFPACK's factors with our own substitutions, against dense LU.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "fe_core/sparse_solver.hpp"

namespace elbow::fe {
namespace {

// A banded unsymmetric matrix with rows scaled over six decades, a few zero diagonal
// entries (so UMFPACK must pivot off the diagonal) and a saddle-point tail (a zero block
// on the diagonal, as the pressure rows of the mixed elements have).
SparseMatrix test_matrix(int n, int n_saddle, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  const int n_primal = n - n_saddle;
  for (int i = 0; i < n_primal; ++i) {
    const double row_scale = std::pow(10.0, 6.0 * i / n_primal - 3.0);
    for (int j = std::max(0, i - 7); j < std::min(n_primal, i + 8); ++j) {
      if (j == i && i % 11 == 3) continue;  // a structural zero on the diagonal
      const double diagonal_boost = j == i ? 8.0 : 0.0;
      t.emplace_back(i, j, row_scale * (u(rng) + diagonal_boost));
    }
  }
  for (int k = 0; k < n_saddle; ++k) {  // B and Bᵀ couplings, zero diagonal block
    const int p = n_primal + k;
    for (int c = 0; c < 4; ++c) {
      const int j = (k * 5 + c * 3) % n_primal;
      const double b = u(rng) + 2.0;
      t.emplace_back(p, j, b);
      t.emplace_back(j, p, b);
    }
  }
  SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

// Normwise backward error ‖Ax − b‖ / (‖A‖‖x‖ + ‖b‖): a backward-stable LU keeps it at a
// small multiple of the machine epsilon whatever the conditioning; a wrong solve gives O(1).
double backward_error(const SparseMatrix& A, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  const double norm_A = Eigen::MatrixXd(A).norm();
  return (A * x - b).norm() / (norm_A * x.norm() + b.norm());
}

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

TEST(SparseLuSolver, MatchesDenseLuOnAPivotingScaledSaddleMatrix) {
  const int n = 240;
  const SparseMatrix A = test_matrix(n, 30, 1);
  const Eigen::MatrixXd Ad = Eigen::MatrixXd(A);
  const Eigen::VectorXd b = random_vector(n, 2);
  const Eigen::VectorXd x_dense = Ad.partialPivLu().solve(b);

  SparseLuSolver lu;
  ASSERT_TRUE(lu.factorize(A));
  const Eigen::VectorXd x = lu.solve(b);
  // The matrix's condition number (about 1e7 from the row scaling) bounds how far the two
  // solutions can agree; the backward error is the sharper test.
  EXPECT_LT((x - x_dense).norm() / x_dense.norm(), 1e-8);
  EXPECT_LT(backward_error(A, x, b), 1e-14);
  EXPECT_EQ(lu.n_factorizations(), 1);
}

TEST(SparseLuSolver, RefactorisesNewValuesOnTheAnalysedPattern) {
  const int n = 120;
  SparseMatrix A = test_matrix(n, 12, 3);
  SparseLuSolver lu;
  lu.analyze(A);
  ASSERT_TRUE(lu.factorize(A));
  const Eigen::VectorXd b = random_vector(n, 4);
  const Eigen::VectorXd x1 = lu.solve(b);
  EXPECT_LT(backward_error(A, x1, b), 1e-14);
  // Same pattern, other values: the second solve must use the new factors.
  for (int k = 0; k < A.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(A, k); it; ++it) it.valueRef() *= 1.0 + 0.3 * std::sin(double(it.row() + 2 * it.col()));
  ASSERT_TRUE(lu.factorize(A));
  const Eigen::VectorXd x2 = lu.solve(b);
  EXPECT_LT(backward_error(A, x2, b), 1e-14);
  EXPECT_GT((x2 - x1).norm(), 1e-3 * x1.norm());
  EXPECT_EQ(lu.n_factorizations(), 2);
}

// Large enough that UMFPACK's blocks (megabytes) are kept and reused between factorisations:
// a solver factorising A, then other values, then A again, here in two threads at once,
// must give bit for bit what a fresh solver gives for A, and a backward-stable solve.
TEST(SparseLuSolver, ReusedFactorStorageChangesNoBit) {
  const int n = 30000;
  const SparseMatrix A = test_matrix(n, 3000, 7);
  SparseMatrix B = A;
  for (int k = 0; k < B.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(B, k); it; ++it) it.valueRef() *= 1.0 + 0.5 * std::cos(double(it.row() + it.col()));
  const Eigen::VectorXd b = random_vector(n, 8);
  SparseLuSolver fresh;
  ASSERT_TRUE(fresh.factorize(A));
  const Eigen::VectorXd x_fresh = fresh.solve(b);
  EXPECT_LT((A * x_fresh - b).norm() / b.norm(), 1e-8);
  const auto again = [&](Eigen::VectorXd& x) {
    SparseLuSolver lu;
    bool ok = lu.factorize(A) && lu.factorize(B) && lu.factorize(A);
    if (ok) x = lu.solve(b);
  };
  Eigen::VectorXd x1, x2;
  std::thread other([&] { again(x2); });
  again(x1);
  other.join();
  ASSERT_EQ(x1.size(), n);
  ASSERT_EQ(x2.size(), n);
  EXPECT_TRUE(x1 == x_fresh);
  EXPECT_TRUE(x2 == x_fresh);
}

TEST(SparseLuSolver, AcceptsAnUncompressedMatrix) {
  const int n = 60;
  SparseMatrix A = test_matrix(n, 6, 5);
  const Eigen::VectorXd b = random_vector(n, 6);
  SparseMatrix loose = A;
  loose.uncompress();
  ASSERT_FALSE(loose.isCompressed());
  SparseLuSolver lu;
  ASSERT_TRUE(lu.factorize(loose));
  EXPECT_LT(backward_error(A, lu.solve(b), b), 1e-14);
}

TEST(SparseLuSolver, ReportsASingularMatrixAndRefusesToSolveWithIt) {
  const int n = 50;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0);
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0);
  }
  SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  for (int k = 0; k < A.outerSize(); ++k)  // row 17 becomes zero: numerically singular
    for (SparseMatrix::InnerIterator it(A, k); it; ++it)
      if (it.row() == 17) it.valueRef() = 0.0;
  SparseLuSolver lu;
  EXPECT_FALSE(lu.factorize(A));
  EXPECT_THROW(lu.solve(Eigen::VectorXd::Ones(n)), std::runtime_error);
}

}  // namespace
}  // namespace elbow::fe
