#include "apps/block_problem.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::app {

BlockResult solve_block(const std::string& muscle, double stretch, double alpha, const std::array<int, 3>& cells) {
  const bool biceps = muscle_index(muscle, "--muscle") == 0;
  if (!std::isfinite(stretch) || stretch < 0.5 || stretch > 2.0) {
    std::ostringstream os;
    os.precision(17);
    os << "--stretch must be a number in [0.5, 2], got " << stretch;  // the value as given, not rounded to 6 digits
    throw InputError(os.str());
  }
  for (int c : cells)
    if (c < 1 || c > 16) throw InputError("--cells entries must be integers in [1, 16]");
  const fe::MuscleParams params = biceps ? fe::MuscleParams::biceps() : fe::MuscleParams::triceps();
  const fe::MuscleLaw target(params, alpha);  // validates alpha

  BlockResult r;
  const fe::Vec3 size(r.size_mm[0], r.size_mm[1], r.size_mm[2]);
  fe::Mesh mesh = fe::box_mesh(size, cells);  // fibres along z
  const std::vector<int> top = mesh.face_nodes(fe::GridFace::zeta_max);
  // Symmetry planes x = 0, y = 0, z = 0 leave the block laterally free (uniaxial state).
  const std::vector<fe::DirichletSet> sets{{mesh.face_nodes(fe::GridFace::xi_min), {true, false, false}},
                                           {mesh.face_nodes(fe::GridFace::eta_min), {false, true, false}},
                                           {mesh.face_nodes(fe::GridFace::zeta_min), {false, false, true}},
                                           {top, {false, false, true}}};
  const auto t0 = std::chrono::steady_clock::now();
  fe::StaticSolver solver(std::move(mesh), sets, fe::MuscleLaw(params, 0.0));
  const fe::LoadFunction load = [&](double s) {
    const double l = 1.0 + s * (stretch - 1.0);
    return fe::Load{{fe::identity_map(), fe::identity_map(), fe::identity_map(),
                     [l](const fe::Vec3& X) { return fe::Vec3(X[0], X[1], l * X[2]); }},
                    fe::MuscleLaw(params, s * alpha)};
  };
  r.report = solver.solve_path(load, 0.0, 1.0);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.force_N = solver.reaction_N(top)[2];
  const fe::TissuePoint muscle_point{1.0, 0, fe::Vec3(1, 0, 0)};
  r.closed_form_N = fe::uniaxial_fibre_stress(target, muscle_point, stretch).sigma_total_MPa * size[0] * size[1] / stretch;
  r.n_dofs = solver.dofs().n_free();
  r.n_nonzeros = solver.n_nonzeros();
  return r;
}

}  // namespace elbow::app
