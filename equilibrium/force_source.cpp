#include "equilibrium/force_source.hpp"

namespace elbow::eq {

TableForceSource::TableForceSource(const ForceTable& table, std::optional<std::string> expected_model_sha256)
    : biceps_(table.theta_deg, table.biceps.alpha, table.biceps.force_N, table.biceps.converged),
      triceps_(table.theta_deg, table.triceps.alpha, table.triceps.force_N, table.triceps.converged),
      levers_(LeverArms::from_table(table.lever_arms)),
      model_sha256_(table.model_sha256),
      hash_ok_(!expected_model_sha256 || *expected_model_sha256 == table.model_sha256) {}

TableForceSource TableForceSource::from_file(const std::string& path, std::optional<std::string> expected_model_sha256) {
  return TableForceSource(read_table(path), std::move(expected_model_sha256));
}

ForceSample TableForceSource::evaluate(double theta_deg, double alpha_b, double alpha_t) const {
  ForceSample s{biceps_.evaluate(theta_deg, alpha_b), triceps_.evaluate(theta_deg, alpha_t), levers_.evaluate(theta_deg)};
  if (!hash_ok_) s.biceps.trusted = s.triceps.trusted = false;
  return s;
}

}  // namespace elbow::eq
