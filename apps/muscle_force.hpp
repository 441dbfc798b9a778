#pragma once
// One state (muscle, θ, α) of the upper-limb FE model: what `elbow muscle-force` and the Python
// module's elbow.muscle_force() solve and report (docs/upper_limb.md).
#include <string>

#include <nlohmann/json.hpp>

#include "model/muscle_model.hpp"

namespace elbow::app {

struct MuscleForceRequest {
  std::string muscle;  // "biceps" or "triceps"
  double theta_deg = 0.0, alpha = 0.0;
  bool contact = true;  // false: the paper's Fig. 10 comparison without the humerus
  std::string model;    // model configuration (TOML); empty: the shipped default
  std::string vtu;      // deformed mesh with tissue and fibre fields (ParaView .vtu); empty: none
};

struct MuscleForceResult {
  std::string muscle;
  model::MuscleState state;  // fibre_stretch: [n_elements × 27]
  bool contact = true;       // whether contact was on (the model may disable it)
  std::string model_sha256;
};

// Throws InputError for a bad state, muscle or model. A failed FE solve comes back with
// state.converged = false (and writes no VTU): require_converged() makes it the error.
MuscleForceResult solve_muscle_force(const MuscleForceRequest& request);
// Throws NotConverged naming the state and why its solve failed.
void require_converged(const MuscleForceResult& result);

// The keys of `elbow muscle-force --json` (the fibre stretch field is not among them).
nlohmann::json muscle_force_to_json(const MuscleForceResult& result);

}  // namespace elbow::app
