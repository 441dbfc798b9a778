#pragma once
// One muscle of the upper-limb model driven by the elbow angle θ and activation α
// (docs/model.md §5): origin area fixed, insertion area moved rigidly by R_x(θ − θ_s) about the
// hinge axis from the muscle's stress-free posture θ_s (docs/model.md §4). A state is reached by
// continuation from the current one (initially the stress-free mesh itself at θ_s, α = 0),
// warm-starting each step.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "fe_core/bone.hpp"
#include "fe_core/static_solver.hpp"
#include "model/model_config.hpp"
#include "model/muscle_mesh.hpp"

namespace elbow::model {

struct MuscleState {
  double theta_deg = 0.0, alpha = 0.0;
  bool converged = false;
  std::string failure;
  Vec3 reaction_N = Vec3::Zero();  // force the muscle exerts on the forearm (−Σ insertion reactions)
  double force_N = 0.0;            // its norm: the paper's muscle force
  double hinge_moment_Nmm = 0.0;   // moment of that force system about +e_x (positive = flexion)
  // docs/model.md §5 contact outputs (zero when contact is off).
  double contact_force_N = 0.0;            // norm of the resultant contact force
  double contact_normal_integral_N = 0.0;  // ∫ |t| over the muscle surface
  Vec3 contact_resultant_N = Vec3::Zero();  // the humerus' force on the muscle
  double max_penetration_mm = 0.0;
  double mean_fibre_stretch_all = 0.0;     // volume-weighted over every Gauss point
  double mean_fibre_stretch_muscle = 0.0;  // over muscle tissue only (γ^M = 1, γ^ST = 0)
  std::vector<float> fibre_stretch;        // [n_elements × 27]
  int newton_iterations = 0, load_steps = 0, cutbacks = 0;
  double residual_N = 0.0;
  double wall_s = 0.0;
};

class MuscleModel {
 public:
  // contact: muscle–humerus contact on the muscle's lateral surface, if the configuration
  // enables it (false gives the comparison of the paper's Fig. 10).
  MuscleModel(const ModelConfig& config, const std::string& muscle, bool contact = true);

  // Continues from the current state to (θ, α), in θ first where it starts passive (α = 0) and
  // ends active elsewhere; on failure the model stays at the last converged state and the
  // returned state says converged = false.
  MuscleState solve(double theta_deg, double alpha);

  // Puts the model at a converged state U at (θ, α), e.g. the stress-free state at θ_s, α = 0
  // or a state solved by another model of the same muscle, and re-solves there, so
  // that every restart leaves the solver in the same state (including its factorisation)
  // whatever it solved before: the tabulator's columns then do not depend on which thread or
  // rank ran them. Returns false if U is not converged there; solve() then reports every
  // state as not converged until a restart succeeds.
  bool restart_at(const Eigen::VectorXd& U, double theta_deg, double alpha);
  // Puts the model at U, converged at (θ, α) by this model, without
  // re-solving and keeping the solver's LU factors as preconditioner: a factorisation cheaper
  // than restart_at, but what follows then also depends on what this model solved before
  // (the caller keeps that order fixed).
  void continue_from(const Eigen::VectorXd& U, double theta_deg, double alpha);
  // θ_s of this muscle: where its mesh is stress-free and every walk starts (docs/model.md §4).
  double stress_free_angle_deg() const { return muscle_.geometry.stress_free_angle_deg; }

  const ModelConfig& config() const { return config_; }

  const fe::StaticSolver& solver() const { return *solver_; }
  const MuscleMesh& mesh() const { return mesh_; }
  double theta_deg() const { return theta_deg_; }
  double alpha() const { return alpha_; }

 private:
  fe::Load load_at(double theta_deg, double alpha) const;
  bool continue_to(double theta_deg, double alpha, MuscleState& st);
  MuscleState measure(MuscleState st) const;

  const ModelConfig& config_;
  std::string name_;
  const MuscleConfig& muscle_;
  MuscleMesh mesh_;
  std::unique_ptr<fe::HumerusBone> humerus_;  // outlives solver_, which points at it
  std::unique_ptr<fe::StaticSolver> solver_;
  double theta_deg_, alpha_ = 0.0;
  bool at_equilibrium_ = true;  // false after a failed restart_at: solve() then refuses
};

// Validates θ ∈ [10°, 150°] and α ∈ [0, 1] (finite); throws elbow::InputError.
void check_state_input(double theta_deg, double alpha);

}  // namespace elbow::model
