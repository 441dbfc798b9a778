#include "model/validate_model.hpp"

#include "common/domain.hpp"
#include "common/errors.hpp"
#include "model/attachment_lever_arms.hpp"
#include "model/line_of_action.hpp"

namespace elbow::model {
namespace {

void validate_line_of_action(const MuscleConfig& m, const std::string& name, double reference_angle_deg,
                             const std::string& source) {
  if (!m.line_of_action) return;  // without one the lever arm is the straight centroid line
  const auto bad = check_path(muscle_path(m), reference_angle_deg, kThetaMin_deg, kThetaMax_deg);
  if (!bad) return;
  const std::string table = source + ": [" + name + ".line_of_action] ";
  if (bad->key.empty()) throw InputError(table + bad->reason);
  throw InputError(table + "key '" + bad->key + "': " + bad->reason);
}

}  // namespace

void validate_model(const ModelConfig& config, const std::string& source) {
  validate_line_of_action(config.biceps, "biceps", config.reference_angle_deg, source);
  validate_line_of_action(config.triceps, "triceps", config.reference_angle_deg, source);
}

LoadedModel parse_model_config(const std::string& text, const std::string& source) {
  LoadedModel m = parse_model_text(text, source);
  validate_model(m.config, source);
  return m;
}

LoadedModel load_model_config(const std::string& path) { return parse_model_config(read_model_file(path), path); }

}  // namespace elbow::model
