#pragma once
// A synthetic force table with hinge moments, for the continuum-moment tests: forces linear in
// θ and quadratic in α, lever arms linear in θ (model-geometry samples), so that F·l is a
// polynomial the C¹ bicubic reproduces exactly. hinge_moment_Nmm = k·F·l at every node:
// with k = 1 both balances are the same function of θ and α; with k ≠ 1 the continuum balance
// equals the lever-arm balance of the same table with its forces scaled by k.
#include <cmath>

#include "equilibrium/table_file.hpp"

namespace elbow::testing {

inline double synthetic_biceps_N(double theta_deg, double alpha) {
  return 40.0 + 900.0 * alpha + 150.0 * alpha * alpha + 0.4 * theta_deg + 1.5 * theta_deg * alpha;
}
inline double synthetic_triceps_N(double theta_deg, double alpha) {
  return 60.0 + 800.0 * alpha + 100.0 * alpha * alpha + 0.3 * theta_deg - 1.0 * theta_deg * alpha;
}
inline double synthetic_biceps_lever_mm(double theta_deg) { return 25.0 + 0.1 * theta_deg; }
inline double synthetic_triceps_lever_mm(double theta_deg) { return -30.0 + 0.05 * theta_deg; }

// k_b, k_t: the hinge moment's factor on F·l per muscle; force_scale_b/t scale the forces
// (and so the moments) themselves.
inline eq::ForceTable synthetic_moment_table(double k_b = 1.0, double k_t = 1.0, double force_scale_b = 1.0,
                                             double force_scale_t = 1.0) {
  eq::ForceTable t;
  t.model_sha256 = std::string(64, '5');
  t.created_utc = "2026-01-01T00:00:00Z";
  t.generator = "tests/synthetic_moment_table.hpp";
  t.model_config = "synthetic";
  for (double th = 10.0; th <= 150.0 + 1e-9; th += 2.0) t.theta_deg.push_back(th);
  const auto nt = Eigen::Index(t.theta_deg.size());
  const auto fill = [&](eq::MuscleTable& m, double (*force)(double, double), double (*lever)(double), double k,
                        double scale) {
    for (int j = 0; j <= 10; ++j) m.alpha.push_back(0.1 * j);
    const auto na = Eigen::Index(m.alpha.size());
    m.force_N.resize(nt, na);
    m.hinge_moment_Nmm.resize(nt, na);
    m.converged = eq::RowMatrixXu8::Ones(nt, na);
    for (Eigen::Index i = 0; i < nt; ++i)
      for (Eigen::Index j = 0; j < na; ++j) {
        const double th = t.theta_deg[std::size_t(i)];
        m.force_N(i, j) = scale * force(th, m.alpha[std::size_t(j)]);
        m.hinge_moment_Nmm(i, j) = k * m.force_N(i, j) * lever(th);
      }
  };
  fill(t.biceps, synthetic_biceps_N, synthetic_biceps_lever_mm, k_b, force_scale_b);
  fill(t.triceps, synthetic_triceps_N, synthetic_triceps_lever_mm, k_t, force_scale_t);
  t.lever_arms.source = "model-geometry";
  t.lever_arms.theta_deg = t.theta_deg;
  for (double th : t.theta_deg) {
    t.lever_arms.biceps_mm.push_back(synthetic_biceps_lever_mm(th));
    t.lever_arms.triceps_mm.push_back(synthetic_triceps_lever_mm(th));
  }
  return t;
}

}  // namespace elbow::testing
