#pragma once
// The bracketing "brent" method, driven through NLopt (the only translation unit using it).
// NLopt minimises, so the root of M on a sign-change bracket [a, b] is found as the minimiser
// of M² with stopval = ε², using NLopt's PRAXIS (Brent's principal-axis method, which in one
// dimension is Brent's parabolic/golden-section line search), bounded to the bracket.
#include "equilibrium/root_solvers.hpp"

namespace elbow::eq {

// Requires M(a)·M(b) ≤ 0. Converged only when |M| ≤ opt.tol_Nmm was actually reached.
RootResult solve_nlopt_bracket(const ProbeFn& f, double a, double b, const RootOptions& opt);

}  // namespace elbow::eq
