// `elbow demo`: the main job on the embedded default. For now: the uniaxial stress
// curves of the paper's Fig. 1 (triceps muscle tissue, α = 1) and one FE block solve.
#include <cstdio>

#include "apps/block_problem.hpp"
#include "apps/commands.hpp"
#include "common/errors.hpp"
#include "fe_core/material.hpp"

namespace elbow::app {

void register_demo_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("demo", "Run the main job on the embedded default model");
  cmd->callback([] {
    const fe::MuscleLaw law(fe::MuscleParams::triceps(), 1.0);
    const fe::TissuePoint muscle{1.0, 0, fe::Vec3(1, 0, 0)};
    std::printf("Uniaxial Cauchy stress along the fibre, triceps muscle tissue, alpha = 1 (paper Fig. 1), MPa\n");
    std::printf("%8s %12s %12s %12s %12s\n", "stretch", "isotropic", "passive", "active", "total");
    for (int i = 0; i <= 24; ++i) {
      const double l = 0.6 + 0.05 * i;
      const fe::UniaxialStress s = fe::uniaxial_fibre_stress(law, muscle, l);
      std::printf("%8.3f %12.5f %12.5f %12.5f %12.5f\n", l, s.sigma_iso_MPa, s.sigma_passive_MPa, s.sigma_active_MPa,
                  s.sigma_total_MPa);
    }
    std::printf("\nFE solve: biceps block stretched to 1.30 along its fibres, alpha = 1\n");
    const BlockResult r = solve_block("biceps", 1.3, 1.0, {2, 2, 4});
    if (!r.report.converged) throw NotConverged("demo block solve: " + r.report.failure);
    std::printf("  %d DoFs, %d load steps, %d Newton iterations, %.3f s\n", r.n_dofs, r.report.n_steps,
                r.report.newton_iterations, r.wall_s);
    std::printf("  reaction force %.6f N; 3D law x current area %.6f N (relative difference %.1e)\n", r.force_N,
                r.closed_form_N, r.force_N / r.closed_form_N - 1.0);
  });
}

}  // namespace elbow::app
