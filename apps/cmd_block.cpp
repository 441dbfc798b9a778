// `elbow block`: one muscle block stretched along its fibres, solved by the full FE core
// (hex27/Q1 mixed elements, Newton, UMFPACK) and compared with the uniaxial 3D law.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/block_problem.hpp"
#include "common/errors.hpp"

namespace elbow::app {
namespace {

struct BlockOptions {
  std::string muscle = "biceps";
  double stretch = 1.3, alpha = 1.0;
  std::vector<int> cells{2, 2, 4};
  bool json = false;
};

}  // namespace

void register_block_command(CLI::App& app) {
  auto opt = std::make_shared<BlockOptions>();
  CLI::App* cmd = app.add_subcommand("block", "Solve a muscle block stretched along its fibres (FE) and compare with the 3D law");
  cmd->add_option("--muscle", opt->muscle, "biceps or triceps")->capture_default_str();
  cmd->add_option("--stretch", opt->stretch, "fibre stretch imposed on the block")->capture_default_str();
  cmd->add_option("--alpha", opt->alpha, "activation in [0, 1]")->capture_default_str();
  cmd->add_option("--cells", opt->cells, "elements along x,y,z (fibres along z)")->delimiter(',')->expected(3);
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    const BlockResult r = solve_block(opt->muscle, opt->stretch, opt->alpha, {opt->cells[0], opt->cells[1], opt->cells[2]});
    if (!r.report.converged) throw NotConverged("block solve at stretch " + std::to_string(opt->stretch) + ": " + r.report.failure);
    const double rel = r.force_N / r.closed_form_N - 1.0;
    if (opt->json) {
      nlohmann::json j{{"muscle", opt->muscle},         {"stretch", opt->stretch},
                       {"alpha", opt->alpha},           {"force_N", r.force_N},
                       {"closed_form_N", r.closed_form_N}, {"relative_error", rel},
                       {"n_dofs", r.n_dofs},            {"n_nonzeros", r.n_nonzeros},
                       {"load_steps", r.report.n_steps}, {"newton_iterations", r.report.newton_iterations},
                       {"converged", true},             {"wall_s", r.wall_s}};
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("%s block %.0fx%.0fx%.0f mm, %d DoFs: stretch %.4f, alpha %.3f\n", opt->muscle.c_str(), r.size_mm[0],
                  r.size_mm[1], r.size_mm[2], r.n_dofs, opt->stretch, opt->alpha);
      std::printf("  FE reaction force   %12.6f N\n  3D law x area       %12.6f N   (relative difference %.2e)\n",
                  r.force_N, r.closed_form_N, rel);
      std::printf("  %d load steps, %d Newton iterations, %.3f s\n", r.report.n_steps, r.report.newton_iterations,
                  r.wall_s);
    }
  });
}

}  // namespace elbow::app
