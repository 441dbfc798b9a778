// `elbow muscle-force`: one state (muscle, θ, α) of the upper-limb FE model.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "fe_core/errors.hpp"
#include "tabulate/model_config.hpp"
#include "tabulate/muscle_model.hpp"

namespace elbow::app {
namespace {

struct MuscleForceOptions {
  std::string muscle, model;
  double theta_deg = 0.0, alpha = 0.0;
  bool json = false;
};

}  // namespace

void register_muscle_commands(CLI::App& app) {
  auto opt = std::make_shared<MuscleForceOptions>();
  opt->model = model::default_model_path();
  CLI::App* cmd = app.add_subcommand("muscle-force", "Solve one muscle of the FE model at an elbow angle and activation");
  cmd->add_option("--muscle", opt->muscle, "biceps or triceps")->required();
  cmd->add_option("--theta", opt->theta_deg, "elbow angle (deg), 10..150")->required();
  cmd->add_option("--alpha", opt->alpha, "activation, 0..1")->required();
  cmd->add_option("--model", opt->model, "model configuration (TOML)")->capture_default_str();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    model::check_state_input(opt->theta_deg, opt->alpha);
    const model::LoadedModel loaded = model::load_model_config(opt->model);
    model::MuscleModel m(loaded.config, opt->muscle);
    const model::MuscleState s = m.solve(opt->theta_deg, opt->alpha);
    if (!s.converged)
      throw NotConverged(opt->muscle + " at theta " + std::to_string(opt->theta_deg) + ", alpha " +
                         std::to_string(opt->alpha) + ": " + s.failure);
    if (opt->json) {
      nlohmann::json j{{"muscle", opt->muscle},
                       {"theta_deg", s.theta_deg},
                       {"alpha", s.alpha},
                       {"force_N", s.force_N},
                       {"reaction_N", {s.reaction_N[0], s.reaction_N[1], s.reaction_N[2]}},
                       {"hinge_moment_Nmm", s.hinge_moment_Nmm},
                       {"mean_fibre_stretch", s.mean_fibre_stretch_muscle},
                       {"mean_fibre_stretch_all_points", s.mean_fibre_stretch_all},
                       {"newton_iterations", s.newton_iterations},
                       {"load_steps", s.load_steps},
                       {"residual_N", s.residual_N},
                       {"converged", s.converged},
                       {"model_sha256", loaded.sha256},
                       {"wall_s", s.wall_s}};
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%s at theta = %.3f deg, alpha = %.4f: force %.3f N, hinge moment %.1f N*mm\n", opt->muscle.c_str(),
                  s.theta_deg, s.alpha, s.force_N, s.hinge_moment_Nmm);
      std::printf("  mean fibre stretch %.4f (muscle tissue), %.4f (all points); %d load steps, %d Newton iterations, %.2f s\n",
                  s.mean_fibre_stretch_muscle, s.mean_fibre_stretch_all, s.load_steps, s.newton_iterations, s.wall_s);
    }
  });
}

}  // namespace elbow::app
