#pragma once
// Right-preconditioned GMRES without restart (Saad, Iterative Methods for Sparse Linear
// Systems, 2nd ed., Alg. 9.5). Newton uses it with the LU factors of an earlier tangent as
// the preconditioner: when the tangent has changed little, a few Krylov steps replace a
// new factorisation, and the solve stays accurate enough to keep Newton quadratic. The
// preconditioned vectors M⁻¹v_k are kept, as flexible GMRES does (Alg. 9.6), so forming x
// costs no further preconditioner solve.
#include <functional>

#include <Eigen/Dense>

#include "fe_core/sparse_solver.hpp"

namespace elbow::fe {

struct GmresResult {
  Eigen::VectorXd x;
  int iterations = 0;
  double relative_residual = 0.0;  // ‖b − A x‖ / ‖b‖, recomputed from x
  bool converged = false;
};

using LinearOperator = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Solves A x = b from x = 0 with M⁻¹ the preconditioner; converged when the true relative
// residual is at most rel_tol within max_iterations Krylov steps. Gives up (not converged)
// as soon as the rate of the steps so far, kept up, would not get there in max_iterations.
GmresResult gmres(const SparseMatrix& A, const Eigen::VectorXd& b, const LinearOperator& apply_M_inverse,
                  double rel_tol, int max_iterations);

}  // namespace elbow::fe
