#include "fe_core/sparse_solver.hpp"

#include <mutex>
#include <stdexcept>

#include <Eigen/UmfPackSupport>

namespace elbow::fe {
namespace {

// UMFPACK's dense kernels run in the system BLAS, and Debian's OpenBLAS serial flavour is
// not safe for concurrent callers (its buffer pool has no locks): two tabulator threads
// gave results differing run to run in the last bits, and in Newton iteration counts. One
// BLAS caller at a time keeps threaded solves exact; assembly still runs in parallel.
std::mutex blas_mutex;

}  // namespace

struct SparseLuSolver::Impl {
  Eigen::UmfPackLU<SparseMatrix> lu;
  bool analyzed = false;
};

SparseLuSolver::SparseLuSolver() : impl_(std::make_unique<Impl>()) {}
SparseLuSolver::~SparseLuSolver() = default;
SparseLuSolver::SparseLuSolver(SparseLuSolver&&) noexcept = default;
SparseLuSolver& SparseLuSolver::operator=(SparseLuSolver&&) noexcept = default;

void SparseLuSolver::analyze(const SparseMatrix& A) {
  std::lock_guard lock(blas_mutex);
  impl_->lu.analyzePattern(A);
  impl_->analyzed = impl_->lu.info() == Eigen::Success;
  if (!impl_->analyzed) throw std::runtime_error("UMFPACK symbolic analysis failed");
}

bool SparseLuSolver::factorize(const SparseMatrix& A) {
  if (!impl_->analyzed) analyze(A);
  std::lock_guard lock(blas_mutex);
  impl_->lu.factorize(A);
  ++n_factorizations_;
  return impl_->lu.info() == Eigen::Success;
}

Eigen::VectorXd SparseLuSolver::solve(const Eigen::VectorXd& b) const {
  std::lock_guard lock(blas_mutex);
  Eigen::VectorXd x = impl_->lu.solve(b);
  if (impl_->lu.info() != Eigen::Success) throw std::runtime_error("UMFPACK solve failed");
  return x;
}

}  // namespace elbow::fe
