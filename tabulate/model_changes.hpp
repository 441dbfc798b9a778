#pragma once
// Which parts of the model changed between the configuration stored in an old table and a
// new one (`elbow tabulate --only-changed --from OLD.h5`). Compared on the canonical
// renderings, so comments, key order and number spelling do not count as changes.
#include <array>
#include <string>

#include "model/model_config.hpp"

namespace elbow::model {

struct ModelChanges {
  // A section every muscle depends on ([solver], [contact], [humerus], θ₀) changed: all
  // forces must be recomputed. forearm_length_mm and lever_arm_source only change lever arms.
  bool shared = false;
  std::string shared_sections;      // e.g. "solver, contact", for the message
  std::array<bool, 2> muscle{};     // per kMuscleNames: [<muscle>.material] or [<muscle>.geometry] changed
                                    // ([<muscle>.line_of_action] only changes lever arms: not counted)
};

ModelChanges compare_models(const LoadedModel& old_model, const LoadedModel& new_model);

}  // namespace elbow::model
