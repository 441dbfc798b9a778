#pragma once
// Muscle forces from live FE solves of the model where a force table cannot give them with
// trust (docs/equilibrium.md, "Live-FE fallback"), or everywhere (`--live`); an eq::ForceSource,
// so the equilibrium engine runs on it unchanged.
//
// Fallback mode: each muscle's table sample is used as it is when trusted; a muscle whose own
// sample is untrusted — an unconverged node in its stencil, a table made from another model
// (its model_sha256 is not this model's), or a query off the grid — is solved live instead.
// Live mode: every muscle sample is solved live (the table only supplies slopes and the grid).
//
// A live solve continues from that muscle's previous live state (MuscleModel continuation),
// or from the table's warm-start state (docs/tabulate.md, "Warm-start states") that lies fewer
// load steps away by at least kWarmRestartSteps; without either it starts from the stress-free
// reference (a cold solve, 3–10 s on the default mesh). A table of another model, or one
// without warm-start states (the paper's), warm-starts nothing. A table read with its states
// left in the file (eq::WarmStateRead::on_demand) has them read just before the first live
// solve, from the file if it still holds that table (eq::read_warm_states; else the solves
// start cold); a state that fails its checks is an InputError at every live solve. A query
// the table answers never reads them. Every live result is cached by its exact (θ, α): the
// engine's re-evaluations at iterates it has already seen (history rows, the reported state)
// cost no solve.
//
// Derivatives of a live value are the table surface's (with unconverged nodes filled in
// along θ): only a Jacobian approximation for Newton's steps and the reported slope; the
// values, and so |M| ≤ tol, are the live ones. A live solve that does not converge throws
// elbow::NotConverged (exit 3): it never becomes data.
//
// When a sample needs both muscles solved live, the two solves run at once on two threads
// (each muscle has its own FE model, and each model solves the same sequence as one after the
// other would, so the numbers do not change); on a one-core machine they run in turn. Either
// way both are solved before a failure of one is reported.
//
// Not thread-safe: evaluate() is const as the ForceSource interface asks, but advances the
// FE models. Use one source per thread.
#include <array>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "equilibrium/bicubic.hpp"
#include "equilibrium/force_source.hpp"
#include "equilibrium/lever_arms.hpp"
#include "model/model_config.hpp"
#include "model/muscle_model.hpp"

namespace elbow::model {

// One of a table's warm-start states of a muscle, at its node.
struct WarmStart {
  double theta_deg, alpha;
  Eigen::VectorXd U;
};

// What a restart at a warm-start state costs (a factorisation and Newton at the state), in
// load steps of the model's [solver] limits: a warm-start state is taken only where it saves more.
inline constexpr double kWarmRestartSteps = 0.5;

class LiveForceSource final : public eq::ForceSource {
 public:
  enum class Mode { fallback, live };

  LiveForceSource(const eq::ForceTable& table, const LoadedModel& model, Mode mode);
  LiveForceSource(const LiveForceSource&) = delete;
  LiveForceSource& operator=(const LiveForceSource&) = delete;

  eq::ForceSample evaluate(double theta_deg, double alpha_b, double alpha_t) const override;
  // The continuum moment: a muscle whose force or hinge moment sample is untrusted (or every
  // muscle, in live mode) takes both from one live solve (MuscleState::hinge_moment_Nmm).
  bool has_hinge_moments() const override { return table_.has_hinge_moments(); }
  eq::ForceSample evaluate_with_hinge_moments(double theta_deg, double alpha_b, double alpha_t) const override;
  const std::vector<double>& theta_nodes() const override { return table_.theta_nodes(); }
  const std::vector<double>& alpha_nodes(eq::Muscle m) const override { return table_.alpha_nodes(m); }
  std::string name() const override { return "table"; }  // what an answer without live data came from

  Mode mode() const { return mode_; }
  bool table_model_matches() const { return table_.model_hash_matches(); }
  const LoadedModel& model() const { return *model_; }
  // Totals over the source's life (Answer::fe_solves counts per answer); fe_wall_s sums each
  // solve's own wall time, so two solves run at once both count in full.
  int fe_solves() const { return fe_solves_; }
  double fe_wall_s() const { return fe_wall_s_; }

 private:
  struct LiveValues {
    double force_N, hinge_moment_Nmm;
  };
  // One muscle's force and hinge moment at (θ, α) from the cache or a live solve; counts the
  // solve in *solves.
  LiveValues live_values(int muscle, double theta_deg, double alpha, int* solves) const;
  // Solves both muscles where neither is cached, at once (see above), and only then reports a
  // failure: the same models end in the same states on any number of cores. Throws as live_values.
  void solve_both(double theta_deg, double alpha_b, double alpha_t, int* solves) const;
  struct Attempt;
  Attempt attempt(int muscle, double theta_deg, double alpha) const;
  // One muscle's FE solve; touches nothing but that muscle's model.
  MuscleState solve_muscle(int muscle, double theta_deg, double alpha) const;
  // Load steps from (θ_from, α_from) to (θ, α): |Δθ| and |Δα| over the [solver] step limits.
  double load_steps(double theta_from_deg, double alpha_from, double theta_deg, double alpha) const;
  // Restarts the muscle's model at the warm-start state nearest (θ, α) where that saves load
  // steps. One that does not re-converge is marked and the model goes back to its own state.
  void start_near(int muscle, double theta_deg, double alpha) const;
  // Reads the warm-start states left in the table's file before the first solve (again after a
  // throw, so that every live solve reports it).
  void take_warm_states() const;
  void count(const MuscleState& s, int* solves) const;
  // Caches a converged solve's values; throws elbow::NotConverged for one that did not converge.
  LiveValues keep(int muscle, double theta_deg, double alpha, const MuscleState& s) const;
  bool cached(int muscle, double theta_deg, double alpha) const;
  eq::SurfaceSample live_sample(int muscle, double theta_deg, double alpha, int* solves) const;
  eq::SurfaceSample live_moment_sample(int muscle, double theta_deg, double alpha, int* solves) const;
  eq::ForceSample evaluate_from(eq::ForceSample s, double theta_deg, double alpha_b, double alpha_t) const;

  eq::TableForceSource table_;                   // expects this model's hash
  std::array<eq::BicubicSurface, 2> jacobian_;   // the table with holes filled, for slopes only
  std::array<eq::BicubicSurface, 2> moment_jacobian_;  // the same for the hinge moments (empty without them)
  std::unique_ptr<const LoadedModel> model_;     // stable address: MuscleModel keeps a reference
  eq::LeverArms levers_;                         // the model's own (docs/model.md §2)
  Mode mode_;
  mutable std::array<std::unique_ptr<MuscleModel>, 2> muscles_;  // built on first use
  mutable std::array<std::map<std::pair<double, double>, LiveValues>, 2> cache_;  // (θ, α) → live values
  mutable std::array<std::vector<WarmStart>, 2> warm_;  // the table's, when it is this model's
  // eq::warm_state_request of the table while its warm-start states are still in the file;
  // the default table once they are taken.
  mutable eq::ForceTable pending_warm_;
  mutable std::array<std::vector<bool>, 2> warm_failed_;  // per state: did not re-converge, not tried again
  mutable int fe_solves_ = 0;
  mutable double fe_wall_s_ = 0.0;
};

// A copy of one muscle's force surface with every unconverged or non-finite node replaced by
// linear interpolation along θ between the nearest good nodes of its α column (the nearest
// one at the ends), then along α for columns with none, all marked converged: a surface
// whose slopes exist everywhere. Zero where the muscle has no data at all.
eq::RowMatrixXd fill_table_holes(const std::vector<double>& theta_deg, const std::vector<double>& alpha,
                                 const eq::RowMatrixXd& force_N, const eq::RowMatrixXu8& converged);

}  // namespace elbow::model
