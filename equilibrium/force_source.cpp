#include "equilibrium/force_source.hpp"

#include <cmath>

#include "common/errors.hpp"

namespace elbow::eq {
namespace {

// A muscle's hinge-moment surface: its nodes are trusted where the force's are and the
// stored moment is finite (a node without a moment is a hole, as a NaN force is).
BicubicSurface hinge_moment_surface(const std::vector<double>& theta_deg, const MuscleTable& m) {
  RowMatrixXu8 ok = m.converged;
  for (Eigen::Index i = 0; i < ok.rows(); ++i)
    for (Eigen::Index j = 0; j < ok.cols(); ++j)
      if (!std::isfinite(m.hinge_moment_Nmm(i, j))) ok(i, j) = 0;
  return BicubicSurface(theta_deg, m.alpha, m.hinge_moment_Nmm, ok);
}

bool has_moments(const MuscleTable& m) {
  return m.hinge_moment_Nmm.rows() == m.force_N.rows() && m.hinge_moment_Nmm.cols() == m.force_N.cols() &&
         m.hinge_moment_Nmm.size() > 0;
}

}  // namespace

ForceSample ForceSource::evaluate_with_hinge_moments(double, double, double) const {
  throw InputError("force source \"" + name() + "\" has no hinge moments (hinge_moment_Nmm) for the continuum moment");
}

TableForceSource::TableForceSource(const ForceTable& table, std::optional<std::string> expected_model_sha256)
    : biceps_(table.theta_deg, table.biceps.alpha, table.biceps.force_N, table.biceps.converged),
      triceps_(table.theta_deg, table.triceps.alpha, table.triceps.force_N, table.triceps.converged),
      levers_(LeverArms::from_table(table.lever_arms)),
      model_sha256_(table.model_sha256),
      hash_ok_(!expected_model_sha256 || *expected_model_sha256 == table.model_sha256) {
  if (has_moments(table.biceps) && has_moments(table.triceps))
    moments_ = std::array{hinge_moment_surface(table.theta_deg, table.biceps),
                          hinge_moment_surface(table.theta_deg, table.triceps)};
}

TableForceSource TableForceSource::from_file(const std::string& path, std::optional<std::string> expected_model_sha256) {
  return TableForceSource(read_table(path), std::move(expected_model_sha256));
}

// Every surface here is built on table.theta_deg: a probe's θ is located once for all of them.
// The members are initialised by the calls themselves, not assigned from copies: a solve
// evaluates the source at every probe.
ForceSample TableForceSource::evaluate(double theta_deg, double alpha_b, double alpha_t) const {
  return forces_at(biceps_.locate_theta(theta_deg), theta_deg, alpha_b, alpha_t);
}

ForceSample TableForceSource::forces_at(const AxisPoint& theta, double theta_deg, double alpha_b,
                                        double alpha_t) const {
  ForceSample s{.biceps = biceps_.evaluate(theta, alpha_b),
                .triceps = triceps_.evaluate(theta, alpha_t),
                .levers = levers_.evaluate(theta_deg)};
  if (!hash_ok_) s.biceps.trusted = s.triceps.trusted = false;
  return s;
}

ForceSample TableForceSource::evaluate_with_hinge_moments(double theta_deg, double alpha_b, double alpha_t) const {
  if (!moments_) return ForceSource::evaluate_with_hinge_moments(theta_deg, alpha_b, alpha_t);
  const AxisPoint theta = biceps_.locate_theta(theta_deg);
  ForceSample s = forces_at(theta, theta_deg, alpha_b, alpha_t);
  s.biceps_moment = (*moments_)[0].evaluate(theta, alpha_b);
  s.triceps_moment = (*moments_)[1].evaluate(theta, alpha_t);
  if (!hash_ok_) s.biceps_moment.trusted = s.triceps_moment.trusted = false;
  s.has_hinge_moments = true;
  return s;
}

}  // namespace elbow::eq
