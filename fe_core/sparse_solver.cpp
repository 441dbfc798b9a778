#include "fe_core/sparse_solver.hpp"

#include <stdexcept>

#include <Eigen/UmfPackSupport>

namespace elbow::fe {

struct SparseLuSolver::Impl {
  Eigen::UmfPackLU<SparseMatrix> lu;
  bool analyzed = false;
};

SparseLuSolver::SparseLuSolver() : impl_(std::make_unique<Impl>()) {}
SparseLuSolver::~SparseLuSolver() = default;
SparseLuSolver::SparseLuSolver(SparseLuSolver&&) noexcept = default;
SparseLuSolver& SparseLuSolver::operator=(SparseLuSolver&&) noexcept = default;

void SparseLuSolver::analyze(const SparseMatrix& A) {
  impl_->lu.analyzePattern(A);
  impl_->analyzed = impl_->lu.info() == Eigen::Success;
  if (!impl_->analyzed) throw std::runtime_error("UMFPACK symbolic analysis failed");
}

bool SparseLuSolver::factorize(const SparseMatrix& A) {
  if (!impl_->analyzed) analyze(A);
  impl_->lu.factorize(A);
  ++n_factorizations_;
  return impl_->lu.info() == Eigen::Success;
}

Eigen::VectorXd SparseLuSolver::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x = impl_->lu.solve(b);
  if (impl_->lu.info() != Eigen::Success) throw std::runtime_error("UMFPACK solve failed");
  return x;
}

}  // namespace elbow::fe
