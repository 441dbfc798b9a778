#include "fe_core/sparse_solver.hpp"

#include <dlfcn.h>
#include <umfpack.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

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

// SuiteSparse's allocations, kept for reuse by the thread that freed them. Every numeric
// factorisation allocates its workspace and factor storage afresh (tens of MB for our
// meshes), above glibc's mmap threshold: each one came as fresh pages from the kernel, and
// faulting them in took about twice as long as the factorisation's arithmetic (bench_fe
// BM_FactorizeAndSolve, docs/performance.md). A freed large block stays with its thread and
// serves the next request it can hold, so a thread's repeated factorisations reuse the same
// pages. The numbers are unchanged: only where the memory comes from differs.
class BlockCache {
 public:
  static void* allocate(std::size_t size) {
    if (size >= kLarge)
      if (void* p = cache().take(size)) return p;
    auto* block = static_cast<Header*>(std::malloc(sizeof(Header) + size));
    if (!block) return nullptr;
    block->tag = kTag;
    block->capacity = size;
    return block + 1;
  }
  static void* allocate_zeroed(std::size_t count, std::size_t size) {
    if (size != 0 && count > std::size_t(-1) / size) return nullptr;
    void* p = allocate(count * size);
    if (p) std::memset(p, 0, count * size);
    return p;
  }
  static void* reallocate(void* p, std::size_t size) {
    if (!p) return allocate(size);
    if (!ours(p)) return std::realloc(p, size);
    if (size <= header(p)->capacity) return p;  // shrinking keeps the block
    void* q = allocate(size);
    if (!q) return nullptr;  // p stays valid, as realloc leaves it
    std::memcpy(q, p, header(p)->capacity);
    release(p);
    return q;
  }
  static void release(void* p) {
    if (!p) return;
    if (!ours(p)) return std::free(p);
    if (header(p)->capacity >= kLarge && cache().keep(header(p))) return;
    std::free(header(p));
  }

 private:
  // The tag tells our blocks from ones SuiteSparse allocated before these hooks were set
  // (another library of the same process, e.g. beside the Python module), which go to the
  // C library unchanged.
  struct alignas(std::max_align_t) Header {
    std::size_t tag;
    std::size_t capacity;
  };
  static constexpr std::size_t kTag = 0x656c626f77626c6bULL;  // "elbowblk"
  static bool ours(void* p) { return header(p)->tag == kTag; }
  static constexpr std::size_t kLarge = std::size_t(1) << 20;
  static constexpr std::size_t kKept = 8;  // blocks per thread: a factorisation's large ones
  static Header* header(void* p) { return static_cast<Header*>(p) - 1; }

  struct Kept {
    std::vector<Header*> blocks;
    ~Kept() {
      for (Header* b : blocks) std::free(b);
    }
    // The smallest kept block that holds size bytes.
    void* take(std::size_t size) {
      auto best = blocks.end();
      for (auto it = blocks.begin(); it != blocks.end(); ++it)
        if ((*it)->capacity >= size && (best == blocks.end() || (*it)->capacity < (*best)->capacity)) best = it;
      if (best == blocks.end()) return nullptr;
      Header* b = *best;
      blocks.erase(best);
      return b + 1;
    }
    bool keep(Header* b) {
      if (blocks.size() >= kKept) return false;
      blocks.push_back(b);
      return true;
    }
  };
  static Kept& cache() {
    thread_local Kept kept;
    return kept;
  }
};

// Set once, before this process's first SuiteSparse call (all of them are in this file and
// follow a SparseLuSolver's construction), so every block SuiteSparse frees came from here.
void route_suitesparse_allocations() {
  static const bool done = [] {
    SuiteSparse_config.malloc_func = BlockCache::allocate;
    SuiteSparse_config.calloc_func = BlockCache::allocate_zeroed;
    SuiteSparse_config.realloc_func = BlockCache::reallocate;
    SuiteSparse_config.free_func = BlockCache::release;
    return true;
  }();
  (void)done;
}

// One triangular factor as lines (rows of L, columns of U), each line's off-diagonal
// entries cut into runs of consecutive indices. The factors of our meshes have about 60
// entries per run, so the substitutions below are dense dot products and axpys over
// contiguous memory, which the compiler vectorises; UMFPACK's own solve walks its packed
// fronts entry by entry and took about 2.5 times as long for the same factors.
struct RunFactor {
  std::vector<int> line_first_run;  // size n + 1
  std::vector<int> run_start;       // first index of the run in the other dimension
  std::vector<int> run_length;
  std::vector<int> run_offset;      // into values
  std::vector<double> values;       // the off-diagonal entries, run after run
  std::vector<double> inv_diagonal;
};

// Lines given in compressed form (p, index, x) as UMFPACK returns them: each line sorted by
// index (umfpack_get_numeric.h), holding its diagonal entry at most once. A missing or zero
// diagonal is singular; an unsorted line breaks UMFPACK's contract and is a logic error.
bool cut_into_runs(int n, const std::vector<int>& p, const std::vector<int>& index, const std::vector<double>& x,
                   RunFactor& f) {
  for (auto* v : {&f.line_first_run, &f.run_start, &f.run_length, &f.run_offset}) v->clear();
  f.values.clear();
  f.line_first_run.reserve(std::size_t(n) + 1);
  f.inv_diagonal.assign(std::size_t(n), 0.0);
  f.values.reserve(x.size());
  for (int i = 0; i < n; ++i) {
    f.line_first_run.push_back(int(f.run_start.size()));
    const auto begin = std::size_t(p[std::size_t(i)]), end = std::size_t(p[std::size_t(i) + 1]);
    if (!std::is_sorted(index.begin() + long(begin), index.begin() + long(end)))
      throw std::logic_error("sparse LU: UMFPACK returned an unsorted factor line");
    double diagonal = 0.0;
    int previous = -2;
    for (std::size_t k = begin; k < end; ++k) {
      const int j = index[k];
      if (j == i) {
        diagonal = x[k];
        continue;
      }
      if (j != previous + 1) {
        f.run_start.push_back(j);
        f.run_length.push_back(0);
        f.run_offset.push_back(int(f.values.size()));
      }
      ++f.run_length.back();
      f.values.push_back(x[k]);
      previous = j;
    }
    if (diagonal == 0.0) return false;
    f.inv_diagonal[std::size_t(i)] = 1.0 / diagonal;
  }
  f.line_first_run.push_back(int(f.run_start.size()));
  return true;
}

// UMFPACK reads the compressed arrays directly.
const SparseMatrix& compressed_form(const SparseMatrix& A, SparseMatrix& copy) {
  if (A.isCompressed()) return A;
  copy = A;
  copy.makeCompressed();
  return copy;
}

}  // namespace

struct SparseLuSolver::Impl {
  std::array<double, UMFPACK_CONTROL> control{};
  void* symbolic = nullptr;
  int n = 0;
  bool valid = false;  // the factors below belong to the last successful factorisation
  // P R A Q = L U (UMFPACK's convention): row scaling, permutations and the two factors.
  std::vector<double> row_scale;  // multiplies row i of A
  std::vector<int> P, Q;
  RunFactor L;  // by rows
  RunFactor U;  // by columns

  // UMFPACK's factors as it returns them; kept, like the run factors, so that their pages
  // are reused by the next factorisation (see BlockCache).
  std::vector<int> Lp, Lj, Up, Ui;
  std::vector<double> Lx, Ux, Rs;

  Impl() {
    route_suitesparse_allocations();
    umfpack_di_defaults(control.data());
  }
  ~Impl() { release_symbolic(); }
  void release_symbolic() {
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
    symbolic = nullptr;
  }
};

SparseLuSolver::SparseLuSolver() : impl_(std::make_unique<Impl>()) { pin_blas_to_one_thread(); }
SparseLuSolver::~SparseLuSolver() = default;
SparseLuSolver::SparseLuSolver(SparseLuSolver&&) noexcept = default;
SparseLuSolver& SparseLuSolver::operator=(SparseLuSolver&&) noexcept = default;

void SparseLuSolver::analyze(const SparseMatrix& A) {
  if (A.rows() != A.cols()) throw std::invalid_argument("sparse LU of a non-square matrix");
  SparseMatrix copy;
  const SparseMatrix& M = compressed_form(A, copy);
  impl_->release_symbolic();
  impl_->valid = false;
  impl_->n = int(M.rows());
  // The values let UMFPACK choose its strategy (symmetric or not) from the matrix itself.
  const int status = umfpack_di_symbolic(impl_->n, impl_->n, M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(),
                                         &impl_->symbolic, impl_->control.data(), nullptr);
  if (status != UMFPACK_OK) {
    impl_->release_symbolic();
    throw std::runtime_error("UMFPACK symbolic analysis failed (status " + std::to_string(status) + ")");
  }
}

bool SparseLuSolver::factorize(const SparseMatrix& A) {
  if (!impl_->symbolic) analyze(A);
  if (A.rows() != impl_->n || A.cols() != impl_->n) throw std::invalid_argument("sparse LU: matrix size changed");
  SparseMatrix copy;
  const SparseMatrix& M = compressed_form(A, copy);
  Impl& d = *impl_;
  d.valid = false;
  ++n_factorizations_;
  void* numeric = nullptr;
  const int status = umfpack_di_numeric(M.outerIndexPtr(), M.innerIndexPtr(), M.valuePtr(), d.symbolic, &numeric,
                                        d.control.data(), nullptr);
  if (status != UMFPACK_OK) {  // singular (a warning in UMFPACK's terms) or out of memory
    if (numeric) umfpack_di_free_numeric(&numeric);
    return false;
  }
  // Take the factors out once; every later solve reads only these copies.
  int lnz = 0, unz = 0, n_row = 0, n_col = 0, nz_udiag = 0;
  umfpack_di_get_lunz(&lnz, &unz, &n_row, &n_col, &nz_udiag, numeric);
  const std::size_t n = std::size_t(d.n);
  const auto n_L = static_cast<std::size_t>(lnz), n_U = static_cast<std::size_t>(unz);
  std::vector<int>&Lp = d.Lp, &Lj = d.Lj, &Up = d.Up, &Ui = d.Ui;
  std::vector<double>&Lx = d.Lx, &Ux = d.Ux, &Rs = d.Rs;
  Lp.resize(n + 1);
  Lj.resize(n_L);
  Up.resize(n + 1);
  Ui.resize(n_U);
  Lx.resize(n_L);
  Ux.resize(n_U);
  Rs.resize(n);
  d.P.assign(n, 0);
  d.Q.assign(n, 0);
  int do_recip = 0;
  const int got = umfpack_di_get_numeric(Lp.data(), Lj.data(), Lx.data(), Up.data(), Ui.data(), Ux.data(), d.P.data(),
                                         d.Q.data(), nullptr, &do_recip, Rs.data(), numeric);
  umfpack_di_free_numeric(&numeric);
  if (got != UMFPACK_OK) throw std::runtime_error("UMFPACK could not return its factors (status " + std::to_string(got) + ")");
  d.row_scale.resize(n);
  for (std::size_t i = 0; i < n; ++i) d.row_scale[i] = do_recip ? Rs[i] : 1.0 / Rs[i];
  if (!cut_into_runs(d.n, Lp, Lj, Lx, d.L) || !cut_into_runs(d.n, Up, Ui, Ux, d.U)) return false;
  d.valid = true;
  return true;
}

Eigen::VectorXd SparseLuSolver::solve(const Eigen::VectorXd& b) const {
  const Impl& d = *impl_;
  if (!d.valid) throw std::runtime_error("sparse LU solve without a valid factorisation");
  if (b.size() != d.n) throw std::invalid_argument("sparse LU solve: right-hand side has the wrong size");
  const int n = d.n;
  // A x = b  ⇔  L U (Qᵀx) = P R b   (UMFPACK User Guide, umfpack_get_numeric).
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) y[k] = d.row_scale[std::size_t(d.P[std::size_t(k)])] * b[d.P[std::size_t(k)]];
  const RunFactor& L = d.L;
  for (int i = 0; i < n; ++i) {  // forward, row by row: dot products over earlier entries
    double s = y[i];
    for (int r = L.line_first_run[std::size_t(i)]; r < L.line_first_run[std::size_t(i) + 1]; ++r) {
      const double* v = L.values.data() + L.run_offset[std::size_t(r)];
      const double* yr = y.data() + L.run_start[std::size_t(r)];
      const int m = L.run_length[std::size_t(r)];
      double t = 0.0;
#pragma omp simd reduction(+ : t)
      for (int k = 0; k < m; ++k) t += v[k] * yr[k];
      s -= t;
    }
    y[i] = s * L.inv_diagonal[std::size_t(i)];
  }
  const RunFactor& U = d.U;
  for (int j = n - 1; j >= 0; --j) {  // backward, column by column: axpys into earlier entries
    const double xj = y[j] * U.inv_diagonal[std::size_t(j)];
    y[j] = xj;
    for (int r = U.line_first_run[std::size_t(j)]; r < U.line_first_run[std::size_t(j) + 1]; ++r) {
      const double* v = U.values.data() + U.run_offset[std::size_t(r)];
      double* yr = y.data() + U.run_start[std::size_t(r)];
      const int m = U.run_length[std::size_t(r)];
#pragma omp simd
      for (int k = 0; k < m; ++k) yr[k] -= xj * v[k];
    }
  }
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) x[d.Q[std::size_t(k)]] = y[k];
  return x;
}

}  // namespace elbow::fe
