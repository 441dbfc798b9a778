#pragma once
// A whole equilibrium on live FE — the paper's method, every secant step a full FE solve
// (docs/model.md §7) — with the table as predictor (`--live`). The predictor engine (a
// table) solves the query first; its answer θ* (or α*) is the live secant's first iterate and
// its dM/dx there the first step's slope (solve_secant_from_slope), so a live equilibrium
// needs 2–3 live evaluations where the paper's secant from θ⁽⁰⁾ = 60° needed 4–7. Without a
// usable prediction (the table's solve fails) the live solve is the paper's secant from
// θ⁽⁰⁾, θ⁽¹⁾ (α⁽⁰⁾, α⁽¹⁾). Neither engine knows about FE: the corrector's source does.
#include <memory>
#include <vector>

#include "equilibrium/engine.hpp"

namespace elbow::eq {

// Default |M| tolerance of a live equilibrium, N·mm. FE forces repeat to ~1e-8 N whatever
// path the continuation took (docs/equilibrium.md), i.e. M to ~1e-6 N·mm, so 1e-3 N·mm is far
// above the solver noise yet equals |Δθ| ≈ 3e-6°, |Δα| ≈ 1e-7: much finer than any difference
// between table and live. The paper's 1e-5 (eq. 34) is reachable too, at about one more solve.
inline constexpr double kLiveTol_Nmm = 1e-3;

class PredictorCorrector final : public EquilibriumSolver {
 public:
  // predictor: a table engine (an untrusted answer still predicts); corrector: an engine whose
  // source evaluates live.
  PredictorCorrector(std::shared_ptr<const Engine> predictor, std::shared_ptr<const Engine> corrector);

  // options are the user's: the predictor runs options.method from options' start points at
  // the paper's tolerance (free on a table); the live secant stops at options.tol_Nmm and may
  // leave the table's grid (to [10°, 150°] or [0, 1]). Answer::iterations counts the live
  // evaluations, Answer::prediction holds the table's answer, Answer::wall_s both stages.
  Answer forward(const ForwardQuery& q, const SolveOptions& options) const override;
  Answer inverse(const InverseQuery& q, const SolveOptions& options) const override;
  Answer state(const StateQuery& q, const SolveOptions& options) const override;  // one live evaluation (eq. 35)
  // Each step is predicted and started from the previous step's live equilibrium (as
  // Engine::series); stops at the first failed step, returned with converged = false.
  std::vector<Answer> series(const std::vector<SeriesStep>& steps, const SolveOptions& options) const override;
  // Both stages need the data: the predictor solves the same balance as the corrector.
  void require_moment_data(MomentMode mode) const override;

  const Engine& predictor() const { return *predictor_; }
  const Engine& corrector() const { return *corrector_; }

 private:
  std::shared_ptr<const Engine> predictor_, corrector_;
};

}  // namespace elbow::eq
