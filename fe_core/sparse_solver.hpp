#pragma once
// Sparse direct solves with UMFPACK (SuiteSparse). The only translation unit that sees
// SuiteSparse. The symbolic analysis is done once per sparsity pattern and reused by
// every factorisation of matrices with that pattern (all Newton iterations, all steps).
#include <memory>

#include <Eigen/Sparse>

namespace elbow::fe {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

class SparseLuSolver {
 public:
  SparseLuSolver();
  ~SparseLuSolver();
  SparseLuSolver(SparseLuSolver&&) noexcept;
  SparseLuSolver& operator=(SparseLuSolver&&) noexcept;

  // Symbolic analysis of A's pattern; call again only if the pattern changes.
  void analyze(const SparseMatrix& A);
  // Numeric LU of A (same pattern as analysed). Returns false if A is singular.
  bool factorize(const SparseMatrix& A);
  // x = A⁻¹ b with the last factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  int n_factorizations() const { return n_factorizations_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_factorizations_ = 0;
};

}  // namespace elbow::fe
