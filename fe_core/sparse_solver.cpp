#include "fe_core/sparse_solver.hpp"

#include <dlfcn.h>

#include <stdexcept>

#include <Eigen/UmfPackSupport>

namespace elbow::fe {
namespace {

// UMFPACK's dense kernels run in the system BLAS. Debian's serial OpenBLAS is not safe for
// concurrent callers (threaded tabulation gave run-to-run differences), so scripts/setup.sh
// installs the pthread flavour, which is; pinning it to one thread per caller keeps results
// independent of the thread count and avoids oversubscribing cores that already run one
// solve each. With another BLAS the symbol is absent and nothing is done.
void pin_blas_to_one_thread() {
  static const bool done = [] {
    using SetThreads = void (*)(int);
    if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
    return true;
  }();
  (void)done;
}

}  // namespace

struct SparseLuSolver::Impl {
  Eigen::UmfPackLU<SparseMatrix> lu;
  bool analyzed = false;
};

SparseLuSolver::SparseLuSolver() : impl_(std::make_unique<Impl>()) {
  pin_blas_to_one_thread();
  // No iterative refinement inside UMFPACK: each refinement step is a residual with A plus
  // another pair of triangular solves (two thirds of a solve's time, measured), and every
  // caller already corrects the answer itself (Newton, or GMRES around this solve).
  impl_->lu.umfpackControl()(UMFPACK_IRSTEP) = 0;
}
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
