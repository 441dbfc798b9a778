#include "fe_core/static_solver.hpp"

#include "fe_core/gmres.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

namespace elbow::fe {

PositionMap identity_map() {
  return [](const Vec3& X) { return X; };
}

PositionMap rigid_motion(const Vec3& axis, double angle_rad, const Vec3& pivot, const Vec3& translation) {
  const Mat3 R = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  return [R, pivot, translation](const Vec3& X) { return Vec3(pivot + R * (X - pivot) + translation); };
}

StaticSolver::StaticSolver(Mesh mesh, std::vector<DirichletSet> constraints, const MuscleLaw& law,
                           NewtonOptions options, const std::vector<int>& fixed_pressure_nodes)
    : mesh_(std::move(mesh)), constraints_(std::move(constraints)), law_(law), options_(options) {
  const int n_dofs = 3 * mesh_.n_nodes() + mesh_.n_pressure_nodes;
  std::vector<bool> constrained(n_dofs, false);
  for (const DirichletSet& set : constraints_)
    for (int n : set.nodes)
      for (int d = 0; d < 3; ++d)
        if (set.components[d]) constrained[3 * n + d] = true;
  for (int q : fixed_pressure_nodes) constrained.at(3 * mesh_.n_nodes() + q) = true;
  dofs_ = std::make_unique<DofMap>(mesh_, constrained);
  assembler_ = std::make_unique<Assembler>(mesh_, *dofs_);
  U_ = Eigen::VectorXd::Zero(n_dofs);
  R_ = Eigen::VectorXd::Zero(n_dofs);
  for (int i = 0; i < n_dofs; ++i) {
    if (dofs_->free_index(i) < 0) continue;
    (i < dofs_->n_u_dofs() ? free_u_ : free_p_).push_back(i);
  }
  V_ref_ = reference_volume(mesh_);
  // Scales the volume residual (mm³) to a force (N) for the line-search merit: 1 MPa over
  // a typical element size.
  volume_to_force_ = 1.0 / std::cbrt(V_ref_ / std::max(1, mesh_.n_elements()));
}

void StaticSolver::set_state(const Eigen::VectorXd& U, bool keep_factors) {
  if (U.size() != U_.size()) throw std::invalid_argument("StaticSolver::set_state: wrong state size");
  U_ = U;
  assembler_->assemble(law_, U_, R_, false);  // reaction_N() and residual() describe the new state
  // Old LU factors belong to another history; results after set_state must not depend on it.
  if (!keep_factors) factor_valid_ = false;
}

void StaticSolver::apply_load(const Load& load) {
  if (load.positions.size() != constraints_.size())
    throw std::invalid_argument("StaticSolver: a load needs one position map per Dirichlet set");
  law_ = load.law;
  for (std::size_t i = 0; i < constraints_.size(); ++i)
    for (int n : constraints_[i].nodes) {
      const Vec3 x = load.positions[i](mesh_.X[n]);
      for (int d = 0; d < 3; ++d)
        if (constraints_[i].components[d]) U_[3 * n + d] = x[d] - mesh_.X[n][d];
    }
}

Vec3 StaticSolver::reaction_N(const std::vector<int>& nodes) const {
  Vec3 f = Vec3::Zero();
  for (int n : nodes) f += R_.segment<3>(3 * n);
  return f;
}

Vec3 StaticSolver::node_position(int n) const { return mesh_.X[n] + U_.segment<3>(3 * n); }

void StaticSolver::set_contact(ContactSet contact) {
  contact.validate(mesh_);
  contact_ = std::move(contact);
  contact_enabled_ = true;
  assembler_->set_contact(&contact_);
}

void StaticSolver::set_contact_enabled(bool enabled) {
  contact_enabled_ = enabled;
  assembler_->set_contact(contact_enabled() ? &contact_ : nullptr);
}

ContactTotals StaticSolver::contact_totals() const { return assembler_->contact_state(U_); }

std::vector<FaceContactResult> StaticSolver::contact_faces() const {
  std::vector<FaceContactResult> faces;
  assembler_->contact_state(U_, &faces);
  return faces;
}

double StaticSolver::merit(double r_u, double r_p) const {
  const double rp = volume_to_force_ * r_p;
  return r_u * r_u + rp * rp;
}

namespace {

double norm_over(const Eigen::VectorXd& v, const std::vector<int>& ids) {
  double s = 0.0;
  for (int i : ids) s += v[i] * v[i];
  return std::sqrt(s);
}

}  // namespace

NewtonReport StaticSolver::newton() {
  NewtonReport rep;
  const int n_free = dofs_->n_free();
  Eigen::VectorXd rhs(n_free), R_trial, U_trial;
  AssemblyStatus status = assembler_->assemble(law_, U_, R_, true);
  bool tangent_current = true;  // the assembler's tangent is that of U_
  double last_full_step_mm = std::numeric_limits<double>::infinity();  // ‖Δu‖_∞ of the last undamped step
  for (int it = 0;; ++it) {
    if (!status.valid) {
      std::ostringstream msg;
      msg << "non-positive J (min " << status.min_J << ") at iteration " << it;
      rep.failure = msg.str();
      return rep;
    }
    const double r_u = norm_over(R_, free_u_), r_p = norm_over(R_, free_p_);
    rep.residual_history.push_back(r_u);
    rep.residual_force_N = r_u;
    rep.residual_volume_mm3 = r_p;
    if (!std::isfinite(r_u) || !std::isfinite(r_p)) {
      rep.failure = "non-finite residual";
      return rep;
    }
    if (r_u > options_.divergence_factor * std::max(rep.residual_history.front(), 1.0)) {
      rep.failure = "diverged";
      return rep;
    }
    // The reaction scale: residual on constrained displacement DoFs.
    double reaction2 = 0.0;
    for (int i = 0; i < dofs_->n_u_dofs(); ++i)
      if (dofs_->free_index(i) < 0) reaction2 += R_[i] * R_[i];
    const double tol_force = options_.atol_force_N + options_.rtol_force * std::max(std::sqrt(reaction2), 1.0);
    const double tol_volume = options_.rtol_volume * V_ref_;
    // Residual small and the last (full) update small: converged without another factorisation.
    if (r_u <= tol_force && r_p <= tol_volume && last_full_step_mm <= options_.tol_update_mm) {
      rep.converged = true;
      rep.iterations = it;
      rep.last_update_mm = last_full_step_mm;
      return rep;
    }

    if (!tangent_current) status = assembler_->assemble(law_, U_, R_, true);
    tangent_current = true;
    rhs = dofs_->free_part(R_, -1.0);
    Eigen::VectorXd dU;
    if (!solve_tangent(rhs, dU)) {
      rep.failure = "singular tangent";
      return rep;
    }
    double du_max = 0.0;
    for (int i : free_u_) du_max = std::max(du_max, std::abs(dU[dofs_->free_index(i)]));
    rep.last_update_mm = du_max;
    // Converged: the residual is small and so is the correction it still implies.
    if (r_u <= tol_force && r_p <= tol_volume && du_max <= options_.tol_update_mm) {
      rep.converged = true;
      rep.iterations = it;
      return rep;
    }
    if (it >= options_.max_iterations) {
      rep.failure = "no convergence in " + std::to_string(it) + " iterations";
      rep.iterations = it;
      return rep;
    }
    // Backtracking line search on ‖R_u‖² + (κ R_p)²; each trial's residual is reused.
    const double m0 = merit(r_u, r_p);
    double t = 1.0;
    bool accepted = false;
    AssemblyStatus s_trial;
    for (int ls = 0; ls <= options_.max_line_search; ++ls, t *= 0.5) {
      U_trial = U_;
      dofs_->add_free(U_trial, dU, t);
      s_trial = assembler_->assemble(law_, U_trial, R_trial, false);
      if (!s_trial.valid) continue;
      const double m = merit(norm_over(R_trial, free_u_), norm_over(R_trial, free_p_));
      if (std::isfinite(m) && (m < m0 || m <= merit(tol_force, tol_volume))) {
        accepted = true;
        break;
      }
    }
    rep.iterations = it + 1;
    if (!accepted) {
      rep.failure = "line search found no decrease at iteration " + std::to_string(it);
      return rep;
    }
    last_full_step_mm = t == 1.0 ? du_max : std::numeric_limits<double>::infinity();
    // The accepted trial's residual is the new iterate's. Its tangent is assembled only when
    // the next step needs it: the last iterate of every solve passes the convergence test at
    // the top of the loop and never needed one (an assembly with tangent is 4–5 residuals).
    U_.swap(U_trial);
    R_.swap(R_trial);
    status = s_trial;
    tangent_current = false;
  }
}

bool StaticSolver::solve_tangent(const Eigen::VectorXd& rhs, Eigen::VectorXd& dU) {
  const SparseMatrix& K = assembler_->matrix();
  // A few Krylov steps preconditioned by an earlier LU of a nearby tangent are cheaper than
  // a new factorisation; the tight tolerance keeps the step as good as a direct solve.
  if (options_.reuse_factorization && factor_valid_) {
    const GmresResult g = gmres(K, rhs, [this](const Eigen::VectorXd& v) { return lu_.solve(v); },
                                options_.krylov_rel_tol, options_.krylov_max_iterations);
    if (g.converged) {
      ++n_krylov_solves_;
      dU = g.x;
      return true;
    }
  }
  factor_valid_ = lu_.factorize(K);
  if (!factor_valid_) return false;
  dU = lu_.solve(rhs);
  return true;
}

bool StaticSolver::predictor(const Eigen::VectorXd& dU_constrained) {
  Eigen::VectorXd coupling;
  const AssemblyStatus s = assembler_->assemble(law_, U_, R_, true, &dU_constrained, &coupling);
  if (!s.valid) return false;
  // K_ff ΔU_f = −(R_f + K_fc ΔU_c): Newton's first step taken at the old state.
  const Eigen::VectorXd rhs = dofs_->free_part(R_, -1.0) - coupling;
  Eigen::VectorXd dU;
  if (!solve_tangent(rhs, dU)) return false;
  for (int i = 0; i < dofs_->n_dofs(); ++i) {
    const int f = dofs_->free_index(i);
    U_[i] += f >= 0 ? dU[f] : dU_constrained[i];
  }
  return true;
}

PathReport StaticSolver::solve_path(const LoadFunction& load, double s_begin, double s_end) {
  PathReport rep;
  rep.s_reached = s_begin;
  const double range = s_end - s_begin;
  if (range == 0.0) {
    const Eigen::VectorXd U_old = U_;
    const MuscleLaw law_old = law_;
    const int factorizations_before = lu_.n_factorizations();
    apply_load(load(s_end));
    rep.last = newton();
    rep.n_factorizations = lu_.n_factorizations() - factorizations_before;
    rep.converged = rep.last.converged;
    rep.newton_iterations = rep.last.iterations;
    rep.failure = rep.last.failure;
    if (!rep.converged) {  // hand back the state we started from, never the failed iterate
      U_ = U_old;
      law_ = law_old;
      assembler_->assemble(law_, U_, R_, false);
    }
    return rep;
  }
  const int factorizations_before = lu_.n_factorizations();
  double ds = std::min(options_.initial_step, options_.max_step) * range;
  const double ds_min = range * std::ldexp(1.0, -options_.max_cutbacks);
  double s = s_begin;
  while ((s_end - s) * (range > 0 ? 1.0 : -1.0) > 1e-14 * std::abs(range)) {
    const double s_try = (std::abs(s_end - s) <= std::abs(ds)) ? s_end : s + ds;
    const Eigen::VectorXd U_old = U_;
    const MuscleLaw law_old = law_;
    apply_load(load(s_try));
    bool started = true;
    if (options_.tangent_predictor) {
      const Eigen::VectorXd dU_c = U_ - U_old;  // nonzero on constrained DoFs only
      U_ = U_old;
      started = predictor(dU_c);
      if (!started) {  // fall back to the plain boundary increment
        U_ = U_old + dU_c;
        started = true;
      }
    }
    NewtonReport nr = newton();
    rep.newton_iterations += nr.iterations;
    rep.last = nr;
    if (started && nr.converged) {
      s = s_try;
      rep.s_reached = s;
      ++rep.n_steps;
      if (nr.iterations <= 4) ds = std::copysign(std::min(std::abs(ds) * 1.5, options_.max_step * std::abs(range)), range);
      continue;
    }
    U_ = U_old;
    law_ = law_old;
    ++rep.n_cutbacks;
    ds *= 0.5;
    if (std::abs(ds) < std::abs(ds_min)) {
      rep.failure = "load step cut below the minimum at s = " + std::to_string(s) + ": " + nr.failure;
      rep.n_factorizations = lu_.n_factorizations() - factorizations_before;
      // The state is the last converged one; its residual is refreshed for reactions.
      assembler_->assemble(law_, U_, R_, false);
      return rep;
    }
  }
  rep.converged = true;
  rep.n_factorizations = lu_.n_factorizations() - factorizations_before;
  return rep;
}

}  // namespace elbow::fe
