#pragma once
// The bracketing "brent" method, driven through NLopt (the only translation unit using it).
// NLopt has no scalar root finder, so the root of M on a sign-change bracket [a, b] is found
// as the minimiser of M² with stopval = ε², bounded to the bracket, using NLopt's BOBYQA
// (derivative-free, bound-constrained: an independent check of Newton's analytic slopes).
// It is not Brent's algorithm itself; the method keeps the name "brent" for the CLI. NLopt's
// PRAXIS (Brent's principal-axis method) was tried first and stalled above ε in 32 of 870
// solvable queries of a sweep over the paper's tables; BOBYQA reached 1e-5 N·mm in all 870.
#include "equilibrium/root_solvers.hpp"

namespace elbow::eq {

// Requires M(a)·M(b) ≤ 0. Converged only when |M| ≤ opt.tol_Nmm was actually reached.
RootResult solve_nlopt_bracket(const ProbeFn& f, double a, double b, const RootOptions& opt);

}  // namespace elbow::eq
