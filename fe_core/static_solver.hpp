#pragma once
// Quasi-static solution of one hyperelastic body: Newton–Raphson with the consistent
// tangent, a backtracking line search, and load stepping with cutback (docs/model.md §5).
//
// The body is driven by a load path: for s ∈ [s_begin, s_end] a LoadFunction gives the
// prescribed positions of every Dirichlet node set and the material law (so θ and α can
// be continued together). Steps are adapted; a failed step (J ≤ 0, divergence, too many
// iterations, singular matrix) is undone and retried with half the increment.
// A state is only ever reported converged if every criterion of NewtonOptions held.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "fe_core/assembly.hpp"
#include "fe_core/contact.hpp"
#include "fe_core/material.hpp"
#include "fe_core/mesh.hpp"

namespace elbow::fe {

// Nodes whose flagged components are prescribed.
struct DirichletSet {
  std::vector<int> nodes;
  std::array<bool, 3> components{true, true, true};
};

// Prescribed current position of a node from its reference position.
using PositionMap = std::function<Vec3(const Vec3& X)>;
PositionMap identity_map();
// x = pivot + R(axis, angle) (X − pivot) + translation.
PositionMap rigid_motion(const Vec3& axis, double angle_rad, const Vec3& pivot, const Vec3& translation);

struct Load {
  std::vector<PositionMap> positions;  // one per DirichletSet
  MuscleLaw law;
};
using LoadFunction = std::function<Load(double s)>;

// Defaults: Newton is quadratic here, so tight absolute tolerances cost one iteration.
struct NewtonOptions {
  int max_iterations = 25;
  double atol_force_N = 1e-7;          // ‖R_u‖₂ on free DoFs ≤ atol + rtol · max(‖reaction‖, 1 N)
  double rtol_force = 1e-10;
  double rtol_volume = 1e-11;          // ‖R_p‖₂ ≤ rtol_volume · V_reference  (mm³)
  double tol_update_mm = 1e-6;         // ‖Δu‖_∞ of the last update (mm)
  int max_line_search = 10;            // halvings of the Newton step
  double divergence_factor = 1e6;      // residual growth that counts as divergence
  int max_cutbacks = 12;               // halvings of a load step before giving up
  double initial_step = 1.0;           // fraction of the path tried first
  double max_step = 1.0;
  bool tangent_predictor = true;       // linearised response to the boundary increment
  // Solve each Newton system by GMRES preconditioned with the last LU factors while that
  // converges in krylov_max_iterations to krylov_rel_tol; refactorise otherwise.
  bool reuse_factorization = true;
  int krylov_max_iterations = 20;  // each step (LU solve + product) costs ~0.04 of a factorisation
  // Inexact Newton (Dembo, Eisenstat & Steihaug 1982): a step whose linear residual is 1e-4 of
  // ‖R‖ leaves 1e-4 ‖R‖ + O(‖R‖²) behind, so only once ‖R‖ is already tiny does Newton turn
  // linear (rate 1e-4) instead of quadratic. Warm grid points need the same Newton iterations
  // as with 1e-10 and 22–32 % less CPU; a cold solve from the reference needs more iterations
  // (triceps 150°, α 1: 91 → 119) and still less time (CHANGELOG.md, the tabulator's history). The
  // criteria above are checked on the true residual, so the answer's accuracy does not
  // depend on this.
  double krylov_rel_tol = 1e-4;
};

struct NewtonReport {
  bool converged = false;
  int iterations = 0;
  std::vector<double> residual_history;  // ‖R_u,free‖₂ (N) at each iterate
  double residual_force_N = 0.0, residual_volume_mm3 = 0.0, last_update_mm = 0.0;
  std::string failure;                   // empty if converged
};

struct PathReport {
  bool converged = false;
  int n_steps = 0, n_cutbacks = 0, newton_iterations = 0, n_factorizations = 0;
  double s_reached = 0.0;
  NewtonReport last;
  std::string failure;
};

class StaticSolver {
 public:
  // fixed_pressure_nodes: pressure DoFs held at their current value (needed only when the
  // whole boundary is prescribed, which leaves the pressure defined up to a constant).
  StaticSolver(Mesh mesh, std::vector<DirichletSet> constraints, const MuscleLaw& law, NewtonOptions options = {},
               const std::vector<int>& fixed_pressure_nodes = {});
  // The assembler refers to this object's mesh and contact set: neither copied nor moved.
  StaticSolver(const StaticSolver&) = delete;
  StaticSolver& operator=(const StaticSolver&) = delete;

  // Follows the load path from s_begin (the current state must be the converged solution
  // at s_begin, e.g. the stress-free reference at s = 0) to s_end.
  PathReport solve_path(const LoadFunction& load, double s_begin, double s_end);
  // One Newton solve at fixed load (prescribed values already applied). On failure the
  // state is the last iterate; solve_path is what restores the last converged state.
  NewtonReport newton();

  // Applies a load: sets prescribed DoFs and the law without solving.
  void apply_load(const Load& load);

  const Mesh& mesh() const { return mesh_; }
  const MuscleLaw& law() const { return law_; }
  const Eigen::VectorXd& state() const { return U_; }  // displacements then pressures
  // Sets the state and forgets earlier LU factors (the next solve refactorises), so what
  // follows depends only on U, not on what the solver did before. With keep_factors the old
  // factors stay as GMRES preconditioner (saving a factorisation): the numbers then also
  // depend on what was solved before, so the caller must keep that history deterministic.
  void set_state(const Eigen::VectorXd& U, bool keep_factors = false);
  // Summed internal nodal forces over a node set at the current state: the reaction the
  // supports exert on the body (docs/model.md §5: muscle force = its norm over the insertion).
  Vec3 reaction_N(const std::vector<int>& nodes) const;
  Vec3 node_position(int n) const;
  // Residual at the current state (all DoFs); refreshed by every solve.
  const Eigen::VectorXd& residual() const { return R_; }
  const DofMap& dofs() const { return *dofs_; }
  int n_nonzeros() const { return assembler_->n_nonzeros(); }
  int n_krylov_solves() const { return n_krylov_solves_; }  // Newton systems solved without a new factorisation
  double reference_volume_mm3() const { return V_ref_; }
  const NewtonOptions& options() const { return options_; }
  NewtonOptions& options() { return options_; }

  // Frictionless penalty contact of the set's faces with its bone (docs/model.md §5), switched
  // on. The bone must outlive the solver. Throws elbow::InputError if the set is invalid.
  void set_contact(ContactSet contact);
  // Off: the body ignores the bone (the no-contact comparison of the paper's Fig. 10).
  void set_contact_enabled(bool enabled);
  bool contact_enabled() const { return contact_enabled_ && contact_.bone; }
  const ContactSet& contact() const { return contact_; }
  // Contact at the current state (zero when off): the bone's resultant force on the body,
  // ∫ t dA, and ∫ |t| dA.
  ContactTotals contact_totals() const;
  Vec3 contact_force_N() const { return contact_totals().force_N; }
  double contact_normal_integral_N() const { return contact_totals().normal_integral_N; }
  // Per contact face at the current state: Gauss point positions and |t| (for VTU output).
  std::vector<FaceContactResult> contact_faces() const;

 private:
  bool predictor(const Eigen::VectorXd& dU_constrained);
  bool solve_tangent(const Eigen::VectorXd& rhs, Eigen::VectorXd& dU);
  double merit(double r_u, double r_p) const;

  Mesh mesh_;
  std::vector<DirichletSet> constraints_;
  MuscleLaw law_;
  NewtonOptions options_;
  std::unique_ptr<DofMap> dofs_;
  std::unique_ptr<Assembler> assembler_;
  SparseLuSolver lu_;
  bool factor_valid_ = false;  // lu_ holds the factors of some earlier tangent
  int n_krylov_solves_ = 0;
  Eigen::VectorXd U_, R_;
  std::vector<int> free_u_, free_p_;  // global ids of free displacement / pressure DoFs
  ContactSet contact_;
  bool contact_enabled_ = false;
  double V_ref_ = 0.0, volume_to_force_ = 1.0;
};

}  // namespace elbow::fe
