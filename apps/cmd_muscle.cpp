// `elbow muscle-force` (one state of the upper-limb FE model, apps/muscle_force.hpp) and
// `elbow lever-arms`.
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "common/data_files.hpp"
#include "apps/muscle_force.hpp"
#include "common/errors.hpp"
#include "equilibrium/lever_arms.hpp"
#include "model/attachment_lever_arms.hpp"
#include "model/model_config.hpp"
#include "model/validate_model.hpp"

namespace elbow::app {
namespace {

struct MuscleForceOptions {
  std::string muscle, model, vtu;
  double theta_deg = 0.0, alpha = 0.0;
  bool json = false, no_contact = false;
};

}  // namespace

void register_muscle_commands(CLI::App& app) {
  auto opt = std::make_shared<MuscleForceOptions>();
  opt->model = shipped_file_or_empty(kDefaultModelFile);  // empty: resolved (or refused) when run
  CLI::App* cmd = app.add_subcommand("muscle-force", "Solve one muscle of the FE model at an elbow angle and activation");
  cmd->add_option("--muscle", opt->muscle, "biceps or triceps")->required();
  cmd->add_option("--theta", opt->theta_deg, "elbow angle (deg), 10..150")->required();
  cmd->add_option("--alpha", opt->alpha, "activation, 0..1")->required();
  cmd->add_option("--model", opt->model, "model configuration (TOML)")->capture_default_str();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->add_flag("--no-contact", opt->no_contact, "switch muscle-bone contact off (paper Fig. 10 comparison)");
  cmd->add_option("--vtu", opt->vtu, "write the deformed mesh with tissue and fibre fields (ParaView .vtu)");
  cmd->callback([opt] {
    const MuscleForceResult r =
        solve_muscle_force({opt->muscle, opt->theta_deg, opt->alpha, !opt->no_contact, opt->model, opt->vtu});
    require_converged(r);
    const model::MuscleState& s = r.state;
    if (opt->json) {
      std::printf("%s\n", muscle_force_to_json(r).dump(2).c_str());
    } else {
      std::printf("%s at theta = %.3f deg, alpha = %.4f: force %.3f N, hinge moment %.1f N*mm, contact force %.3f N%s\n",
                  opt->muscle.c_str(), s.theta_deg, s.alpha, s.force_N, s.hinge_moment_Nmm, s.contact_force_N,
                  r.contact ? "" : " (contact off)");
      std::printf("  mean fibre stretch %.4f (muscle tissue), %.4f (all points); %d load steps, %d Newton iterations, %.2f s\n",
                  s.mean_fibre_stretch_muscle, s.mean_fibre_stretch_all, s.load_steps, s.newton_iterations, s.wall_s);
    }
  });

  auto la = std::make_shared<MuscleForceOptions>();
  la->model = shipped_file_or_empty(kDefaultModelFile);
  CLI::App* lev = app.add_subcommand("lever-arms", "Lever arms of the model's lines of action (tendon excursion) beside the paper's polynomials");
  lev->add_option("--model", la->model, "model configuration (TOML)")->capture_default_str();
  lev->add_flag("--json", la->json, "print JSON");
  lev->callback([la] {
    const model::LoadedModel loaded = model::load_model_config(la->model.empty() ? model::default_model_path() : la->model);
    std::vector<double> theta;
    for (int t = 10; t <= 150; t += 5) theta.push_back(t);
    const eq::LeverArmTable mine = model::model_lever_arms(loaded.config, theta);
    const eq::LeverArmTable paper = eq::LeverArms::sample_paper_polynomial(theta, loaded.config.forearm_length_mm);
    double worst_b = 0, worst_t = 0;
    nlohmann::json rows = nlohmann::json::array();
    if (!la->json) std::printf("%9s %12s %12s %12s %12s\n", "theta_deg", "biceps_mm", "paper_B_mm", "triceps_mm", "paper_T_mm");
    for (std::size_t i = 0; i < theta.size(); ++i) {
      worst_b = std::max(worst_b, std::abs(mine.biceps_mm[i] - paper.biceps_mm[i]));
      worst_t = std::max(worst_t, std::abs(mine.triceps_mm[i] - paper.triceps_mm[i]));
      if (la->json)
        rows.push_back({{"theta_deg", theta[i]}, {"biceps_mm", mine.biceps_mm[i]}, {"paper_biceps_mm", paper.biceps_mm[i]},
                        {"triceps_mm", mine.triceps_mm[i]}, {"paper_triceps_mm", paper.triceps_mm[i]}});
      else
        std::printf("%9.1f %12.3f %12.3f %12.3f %12.3f\n", theta[i], mine.biceps_mm[i], paper.biceps_mm[i],
                    mine.triceps_mm[i], paper.triceps_mm[i]);
    }
    if (la->json)
      std::printf("%s\n", nlohmann::json{{"rows", rows}, {"max_abs_difference_biceps_mm", worst_b},
                                          {"max_abs_difference_triceps_mm", worst_t}}.dump(2).c_str());
    else
      std::printf("largest difference to the paper: biceps %.2f mm, triceps %.2f mm\n", worst_b, worst_t);
  });
}

}  // namespace elbow::app
