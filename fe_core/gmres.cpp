#include "fe_core/gmres.hpp"

#include <cmath>
#include <vector>

namespace elbow::fe {
namespace {

// After k ≥ 4 steps that reduced the residual by `reduced`, true if continuing at their
// geometric mean rate would not reach rel_tol by step m. The caller's fallback (a new
// factorisation) is due anyway then, and the steps left would only delay it: on the triceps
// segment of docs/performance.md a fifth of GMRES's steps went into solves that failed
// after all m. GMRES usually speeds up as it goes, so the extrapolation is generous.
bool out_of_reach(double reduced, int k, double rel_tol, int m) {
  return k >= 4 && std::log(reduced) * double(m) / double(k) > std::log(rel_tol);
}

}  // namespace

GmresResult gmres(const SparseMatrix& A, const Eigen::VectorXd& b, const LinearOperator& apply_M_inverse,
                  double rel_tol, int max_iterations) {
  GmresResult r;
  const double b_norm = b.norm();
  r.x = Eigen::VectorXd::Zero(b.size());
  if (b_norm == 0.0) {
    r.converged = true;
    return r;
  }
  const int m = max_iterations;
  Eigen::MatrixXd V(b.size(), m + 1);        // Arnoldi basis
  Eigen::MatrixXd Z(b.size(), m);            // M⁻¹ v_k, kept so that x needs no extra M⁻¹
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs = Eigen::VectorXd::Zero(m), sn = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(m + 1);
  V.col(0) = b / b_norm;
  g[0] = b_norm;
  int k = 0;
  for (; k < m; ++k) {
    // Arnoldi with modified Gram–Schmidt on A M⁻¹ v_k.
    Z.col(k) = apply_M_inverse(V.col(k));
    Eigen::VectorXd w = A * Z.col(k);
    for (int i = 0; i <= k; ++i) {
      H(i, k) = V.col(i).dot(w);
      w -= H(i, k) * V.col(i);
    }
    H(k + 1, k) = w.norm();
    const bool breakdown = !(H(k + 1, k) > 0.0);  // the Krylov space is invariant: x is exact
    if (!breakdown) V.col(k + 1) = w / H(k + 1, k);
    // Apply the previous Givens rotations, then one that zeroes H(k+1, k).
    for (int i = 0; i < k; ++i) {
      const double t = cs[i] * H(i, k) + sn[i] * H(i + 1, k);
      H(i + 1, k) = -sn[i] * H(i, k) + cs[i] * H(i + 1, k);
      H(i, k) = t;
    }
    const double rho = std::hypot(H(k, k), H(k + 1, k));
    cs[k] = H(k, k) / rho;
    sn[k] = H(k + 1, k) / rho;
    H(k, k) = rho;
    H(k + 1, k) = 0.0;
    g[k + 1] = -sn[k] * g[k];
    g[k] = cs[k] * g[k];
    if (std::abs(g[k + 1]) <= rel_tol * b_norm || breakdown) {
      ++k;
      break;
    }
    if (out_of_reach(std::abs(g[k + 1]) / b_norm, k + 1, rel_tol, m)) {
      ++k;
      break;
    }
  }
  r.iterations = k;
  // x = M⁻¹ V y = Z y with H y = g (upper triangular after the rotations).
  const Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
  r.x = Z.leftCols(k) * y;
  r.relative_residual = (b - A * r.x).norm() / b_norm;
  r.converged = r.relative_residual <= rel_tol;
  return r;
}

}  // namespace elbow::fe
