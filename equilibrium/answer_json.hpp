#pragma once
// One equilibrium answer as JSON: the keys and meanings of `elbow solve ... --json`, which the
// lookup service and the Python module answer with too (docs/equilibrium.md).
#include <nlohmann/json.hpp>

#include "equilibrium/engine.hpp"

namespace elbow::eq {

// The key of the solved quantity (and of the history's x column): θ, the inverse's α, or F.
const char* solved_key(const Answer& a);
double solved_value(const Answer& a);
nlohmann::json answer_to_json(const Answer& a);

}  // namespace elbow::eq
