#include "model/muscle_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "common/errors.hpp"
#include "fe_core/contact.hpp"
#include "fe_core/mixed_element.hpp"

namespace elbow::model {
namespace {

constexpr double deg = M_PI / 180.0;

struct Overlap {
  double depth_mm = 0.0;  // ≥ 0
  Vec3 X_mm = Vec3::Zero();
};

// Deepest overlap of the reference mesh's contact-face nodes with the bone.
Overlap deepest_reference_overlap(const fe::Mesh& mesh, const std::vector<fe::BoundaryFace>& faces,
                                  const fe::RigidBone& bone) {
  Overlap deepest;
  for (const fe::BoundaryFace& f : faces)
    for (int local : f.local_nodes) {
      const Vec3& X = mesh.X[std::size_t(mesh.elements[std::size_t(f.element)][std::size_t(local)])];
      const double depth = -bone.evaluate(X).phi;
      if (depth > deepest.depth_mm) deepest = {depth, X};
    }
  return deepest;
}

std::string format_mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

void check_state_input(double theta_deg, double alpha) {
  if (!std::isfinite(theta_deg) || theta_deg < kThetaMin_deg || theta_deg > kThetaMax_deg)
    throw InputError("theta must be in " + theta_range_text() + " degrees, got " + std::to_string(theta_deg));
  if (!std::isfinite(alpha) || alpha < 0.0 || alpha > 1.0)
    throw InputError("alpha must be in [0, 1], got " + std::to_string(alpha));
}

MuscleModel::MuscleModel(const ModelConfig& config, const std::string& muscle, bool contact)
    : config_(config),
      name_(muscle),
      muscle_(config.muscle(muscle)),
      mesh_(build_stress_free_mesh(muscle_.geometry, config.reference_angle_deg)),
      theta_deg_(muscle_.geometry.stress_free_angle_deg) {
  std::vector<fe::DirichletSet> sets{{mesh_.origin_nodes}, {mesh_.insertion_nodes}};
  // The mesh is stress-free at θ_s, α = 0 with the slack fibres (docs/model.md §4): U = 0 is the
  // converged start, with nothing to ramp in.
  solver_ = std::make_unique<fe::StaticSolver>(mesh_.mesh, sets, fe::MuscleLaw(muscle_.material, 0.0),
                                               config.solver.newton);
  if (contact && config.contact.enabled) {
    humerus_ = std::make_unique<fe::HumerusBone>(config.humerus);
    // docs/model.md §5: only the lateral surface can touch the bone; the end faces are attached.
    const std::vector<fe::GridFace> lateral{fe::GridFace::xi_min, fe::GridFace::xi_max, fe::GridFace::eta_min,
                                            fe::GridFace::eta_max};
    std::vector<fe::BoundaryFace> faces = fe::grid_boundary_faces(mesh_.mesh, lateral);
    // A mesh that starts inside the bone gets the full penalty at the first load step: a
    // state pushed off the bone that the meshed geometry does not describe, or, deeper,
    // inverted elements. Either way the geometry is wrong (section too large, path too close
    // to the humerus), which is an input error, not a state that failed to converge. Overlap
    // within the traction's onset band carries (almost) no force and is accepted.
    const Overlap overlap = deepest_reference_overlap(mesh_.mesh, faces, *humerus_);
    if (overlap.depth_mm > config.contact.onset_mm)
      throw InputError(muscle + ": the stress-free mesh at theta_s starts " + format_mm(overlap.depth_mm) +
                       " mm inside the humerus (at z = " + format_mm(overlap.X_mm.z()) +
                       " mm); move [" + muscle + ".geometry] origin_mm / belly_control_mm away from the bone or make the section smaller");
    solver_->set_contact(
        fe::ContactSet{humerus_.get(), {config.contact.penalty_N_per_mm3, config.contact.onset_mm}, std::move(faces)});
  }
}

fe::Load MuscleModel::load_at(double theta_deg, double alpha) const {
  // docs/model.md §1/§5: insertion carried by the forearm, x = R_x(θ − θ_s) X about the hinge.
  const double turn = (theta_deg - muscle_.geometry.stress_free_angle_deg) * deg;
  return fe::Load{{fe::identity_map(), fe::rigid_motion(Vec3::UnitX(), turn, Vec3::Zero(), Vec3::Zero())},
                  fe::MuscleLaw(muscle_.material, alpha)};
}

bool MuscleModel::continue_to(double theta_deg, double alpha, MuscleState& st) {
  const double t0 = theta_deg_, a0 = alpha_;
  const double dt = theta_deg - t0, da = alpha - a0;
  if (dt == 0.0 && da == 0.0) return true;
  // Largest path share per step allowed by the configured continuation limits.
  double step = 1.0;
  if (dt != 0.0) step = std::min(step, config_.solver.max_theta_step_deg / std::abs(dt));
  if (da != 0.0) step = std::min(step, config_.solver.max_alpha_step / std::abs(da));
  fe::NewtonOptions& opt = solver_->options();
  opt.initial_step = opt.max_step = step;
  const fe::LoadFunction load = [&](double s) { return load_at(t0 + s * dt, a0 + s * da); };
  const fe::PathReport rep = solver_->solve_path(load, 0.0, 1.0);
  st.newton_iterations += rep.newton_iterations;
  st.load_steps += rep.n_steps;
  st.cutbacks += rep.n_cutbacks;
  st.residual_N = rep.last.residual_force_N;
  // Track where the solver actually is (the last converged point of the path).
  theta_deg_ = t0 + rep.s_reached * dt;
  alpha_ = a0 + rep.s_reached * da;
  if (!rep.converged) st.failure = rep.failure;
  return rep.converged;
}

MuscleState MuscleModel::solve(double theta_deg, double alpha) {
  check_state_input(theta_deg, alpha);
  const auto start = std::chrono::steady_clock::now();
  MuscleState st;
  st.theta_deg = theta_deg;
  st.alpha = alpha;
  bool ok = true;
  // After a failed restart the solver holds no equilibrium to continue from: nothing it would
  // return (not even at the restart's own θ, α) is data.
  if (!at_equilibrium_) {
    ok = false;
    st.failure = "the model's last restart did not converge; restart it at a converged state";
  }
  // From a passive state to an active one at another θ the muscle is stretched passively to θ
  // first and activated there (docs/model.md §5): a slack muscle activated while it is moved
  // costs Newton long damped runs (the cold solves measured in docs/performance.md).
  if (ok && alpha_ == 0.0 && alpha > 0.0 && theta_deg != theta_deg_) ok = continue_to(theta_deg, 0.0, st);
  if (ok) ok = continue_to(theta_deg, alpha, st);
  st.converged = ok;
  st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return measure(std::move(st));
}

bool MuscleModel::restart_at(const Eigen::VectorXd& U, double theta_deg, double alpha) {
  check_state_input(theta_deg, alpha);
  solver_->set_state(U);
  solver_->apply_load(load_at(theta_deg, alpha));
  // One assembly and factorisation at U: refreshes the residual (reactions) and the LU.
  const fe::NewtonReport rep = solver_->newton();
  theta_deg_ = theta_deg;
  alpha_ = alpha;
  at_equilibrium_ = rep.converged;
  return rep.converged;
}

void MuscleModel::continue_from(const Eigen::VectorXd& U, double theta_deg, double alpha) {
  check_state_input(theta_deg, alpha);
  // Load first, so that the residual set_state assembles is that of U under this (θ, α).
  solver_->apply_load(load_at(theta_deg, alpha));
  solver_->set_state(U, true);
  theta_deg_ = theta_deg;
  alpha_ = alpha;
  at_equilibrium_ = true;
}

MuscleState MuscleModel::measure(MuscleState st) const {
  // A failed continuation leaves the solver at another (θ, α): nothing of it is this state's data.
  if (!st.converged) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    st.force_N = st.hinge_moment_Nmm = st.contact_force_N = st.contact_normal_integral_N = nan;
    st.mean_fibre_stretch_all = st.mean_fibre_stretch_muscle = st.max_penetration_mm = nan;
    st.reaction_N = st.contact_resultant_N = Vec3::Constant(nan);
    st.fibre_stretch.assign(std::size_t(mesh_.mesh.n_elements()) * fe::n_gauss_points,
                            std::numeric_limits<float>::quiet_NaN());
    return st;
  }
  const fe::StaticSolver& s = *solver_;
  Vec3 force = Vec3::Zero();
  double moment = 0.0;
  for (int n : mesh_.insertion_nodes) {
    const Vec3 f = -s.residual().segment<3>(3 * n);  // force of the muscle on the bone
    force += f;
    moment += s.node_position(n).cross(f).dot(Vec3::UnitX());  // about the hinge axis
  }
  st.reaction_N = force;
  if (s.contact_enabled()) {
    const fe::ContactTotals c = s.contact_totals();
    st.contact_resultant_N = c.force_N;
    st.contact_force_N = c.force_N.norm();
    st.contact_normal_integral_N = c.normal_integral_N;
    st.max_penetration_mm = c.max_penetration_mm;
  }
  st.force_N = force.norm();
  st.hinge_moment_Nmm = moment;
  const fe::Mesh& mesh = mesh_.mesh;
  st.fibre_stretch.resize(std::size_t(mesh.n_elements()) * fe::n_gauss_points);
  double sum_all = 0, vol_all = 0, sum_m = 0, vol_m = 0;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    fe::Mat27x3 x;
    for (int a = 0; a < fe::n_hex27_nodes; ++a) x.row(a) = s.node_position(mesh.elements[e][a]).transpose();
    const fe::ElementPointValues v = fe::element_point_values(s.law(), mesh.tissue[e], mesh.element_coordinates(e), x);
    const fe::ElementTissue& t = mesh.tissue[e];
    for (int q = 0; q < fe::n_gauss_points; ++q) {
      const bool muscle = t.gamma_M[q] == 1.0 && t.gamma_ST[q] == 0;
      st.fibre_stretch[std::size_t(e) * fe::n_gauss_points + q] = float(v.fibre_stretch[q]);
      sum_all += v.fibre_stretch[q] * v.dV[q];
      vol_all += v.dV[q];
      if (muscle) {
        sum_m += v.fibre_stretch[q] * v.dV[q];
        vol_m += v.dV[q];
      }
    }
  }
  st.mean_fibre_stretch_all = sum_all / vol_all;
  st.mean_fibre_stretch_muscle = vol_m > 0 ? sum_m / vol_m : 0.0;
  return st;
}

}  // namespace elbow::model
