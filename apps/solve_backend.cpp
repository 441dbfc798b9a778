#include "apps/solve_backend.hpp"

#include "common/errors.hpp"

namespace elbow::app {

SolveBackend::SolveBackend(const ForceSetup& setup, const BackendChoice& choice) {
  if (choice.beyond_grid && !setup.model)
    throw InputError("--beyond-grid needs a model to solve live off the grid (--model FILE.toml)");
  if (choice.beyond_grid && choice.no_live_fallback)
    throw InputError("--beyond-grid needs live FE off the grid; it excludes --no-live-fallback");
  if (choice.live)
    live_ = std::make_shared<const eq::PredictorCorrector>(table_engine(setup), live_engine(setup));
  else if ((live_fallback_ = setup.model.has_value() && !choice.no_live_fallback))
    engine_ = fallback_engine(setup);
  else
    engine_ = table_engine(setup);
}

eq::Answer SolveBackend::forward(const eq::ForwardQuery& q, const eq::SolveOptions& o) const {
  return live_ ? live_->forward(q, o) : engine_->forward(q, o);
}
eq::Answer SolveBackend::inverse(const eq::InverseQuery& q, const eq::SolveOptions& o) const {
  return live_ ? live_->inverse(q, o) : engine_->inverse(q, o);
}
eq::Answer SolveBackend::state(const eq::StateQuery& q, const eq::SolveOptions& o) const {
  return live_ ? live_->state(q, o) : engine_->state(q, o);
}
std::vector<eq::Answer> SolveBackend::series(const std::vector<eq::SeriesStep>& steps,
                                             const eq::SolveOptions& o) const {
  return live_ ? live_->series(steps, o) : engine_->series(steps, o);
}

void SolveBackend::require_supported(const eq::SolveOptions& o) const {
  (live_ ? live_->predictor() : *engine_).require_moment_data(o.moment);
  if (live_) live_->corrector().require_moment_data(o.moment);
}

}  // namespace elbow::app
