#pragma once
// What an equilibrium query runs on, shared by `elbow solve`, the lookup service and the
// Python module: the table (with live-FE fallback when a model is known), or the
// predictor-corrector (the table predicts, live FE corrects; `--live`).
#include <memory>
#include <vector>

#include "apps/force_setup.hpp"
#include "equilibrium/engine.hpp"
#include "equilibrium/predictor_corrector.hpp"

namespace elbow::app {

struct BackendChoice {
  bool live = false;              // whole equilibrium on live FE, the table as predictor
  bool no_live_fallback = false;  // never solve FE: untrusted table data is an error
  bool beyond_grid = false;       // iterates may leave the table's grid (needs a model)
};

// The solver a choice asks for, behind the one interface: the table engine (with live
// fallback when the setup has a model) or the predictor-corrector (--live).
class SolveBackend {
 public:
  // Throws InputError for a choice the setup cannot serve (beyond_grid without a model, or
  // together with no_live_fallback).
  SolveBackend(const ForceSetup& setup, const BackendChoice& choice);

  const eq::EquilibriumSolver& solver() const { return *solver_; }
  eq::Answer forward(const eq::ForwardQuery& q, const eq::SolveOptions& o) const { return solver_->forward(q, o); }
  eq::Answer inverse(const eq::InverseQuery& q, const eq::SolveOptions& o) const { return solver_->inverse(q, o); }
  eq::Answer state(const eq::StateQuery& q, const eq::SolveOptions& o) const { return solver_->state(q, o); }
  std::vector<eq::Answer> series(const std::vector<eq::SeriesStep>& steps, const eq::SolveOptions& o) const {
    return solver_->series(steps, o);
  }
  // Throws InputError when o asks for what the data cannot give (the continuum moment
  // without hinge moments), before any query is solved.
  void require_supported(const eq::SolveOptions& o) const { solver_->require_moment_data(o.moment); }
  // True when every query reads the table only (no FE model behind it): then queries may run
  // on several threads at once, as the engine is const and the table is shared read-only.
  bool table_only() const { return table_only_; }

 private:
  bool table_only_ = true;
  std::shared_ptr<const eq::EquilibriumSolver> solver_;
};

}  // namespace elbow::app
