#include "apps/muscle_force.hpp"

#include "common/errors.hpp"
#include "model/model_config.hpp"
#include "model/vtu_output.hpp"
#include "model/validate_model.hpp"

namespace elbow::app {

MuscleForceResult solve_muscle_force(const MuscleForceRequest& request) {
  model::check_state_input(request.theta_deg, request.alpha);
  const model::LoadedModel loaded =
      model::load_model_config(request.model.empty() ? model::default_model_path() : request.model);
  model::MuscleModel m(loaded.config, request.muscle, request.contact);
  MuscleForceResult r{request.muscle, m.solve(request.theta_deg, request.alpha), m.solver().contact_enabled(),
                      loaded.sha256};
  if (r.state.converged && !request.vtu.empty())
    model::write_vtu(request.vtu, m.solver(), {r.state.fibre_stretch, model::nodal_contact_pressure_MPa(m.solver()), {}});
  return r;
}

void require_converged(const MuscleForceResult& r) {
  if (!r.state.converged)
    throw NotConverged(r.muscle + " at theta " + std::to_string(r.state.theta_deg) + ", alpha " +
                       std::to_string(r.state.alpha) + ": " + r.state.failure);
}

nlohmann::json muscle_force_to_json(const MuscleForceResult& r) {
  const model::MuscleState& s = r.state;
  return {{"muscle", r.muscle},
          {"theta_deg", s.theta_deg},
          {"alpha", s.alpha},
          {"force_N", s.force_N},
          {"reaction_N", {s.reaction_N[0], s.reaction_N[1], s.reaction_N[2]}},
          {"hinge_moment_Nmm", s.hinge_moment_Nmm},
          {"contact", r.contact},
          {"contact_force_N", s.contact_force_N},
          {"contact_normal_integral_N", s.contact_normal_integral_N},
          {"max_penetration_mm", s.max_penetration_mm},
          {"mean_fibre_stretch", s.mean_fibre_stretch_muscle},
          {"mean_fibre_stretch_all_points", s.mean_fibre_stretch_all},
          {"newton_iterations", s.newton_iterations},
          {"load_steps", s.load_steps},
          {"residual_N", s.residual_N},
          {"converged", s.converged},
          {"model_sha256", r.model_sha256},
          {"wall_s", s.wall_s}};
}

}  // namespace elbow::app
