#pragma once
// Sparse direct solves: UMFPACK (SuiteSparse) factorises, our own substitutions solve. The
// only translation unit that sees SuiteSparse. The symbolic analysis is done once per
// sparsity pattern and reused by every factorisation of matrices with that pattern (all
// Newton iterations, all steps). Each factorisation's L and U are copied out of UMFPACK
// once and cut into runs of consecutive indices, so that the many solves with one
// factorisation (GMRES preconditioning) are contiguous dot products and axpys.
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
  // Numeric LU of A (same pattern as analysed). Returns false if A is singular; solve()
  // then throws until a factorisation succeeds.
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
