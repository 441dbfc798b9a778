#include "apps/solve_backend.hpp"

#include "common/errors.hpp"

namespace elbow::app {

SolveBackend::SolveBackend(const ForceSetup& setup, const BackendChoice& choice) {
  if (choice.beyond_grid && !setup.model)
    throw InputError("--beyond-grid needs a model to solve live off the grid (--model FILE.toml)");
  if (choice.beyond_grid && choice.no_live_fallback)
    throw InputError("--beyond-grid needs live FE off the grid; it excludes --no-live-fallback");
  const bool live_fallback = setup.model.has_value() && !choice.no_live_fallback;
  table_only_ = !choice.live && !live_fallback;
  if (choice.live)
    solver_ = std::make_shared<const eq::PredictorCorrector>(table_engine(setup), live_engine(setup));
  else
    solver_ = live_fallback ? fallback_engine(setup) : table_engine(setup);
}

}  // namespace elbow::app
