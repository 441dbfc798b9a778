#pragma once
// A solved time series as OpenSim storage files (docs/exports.md): the motion (time and the
// elbow angle under arm26's coordinate name r_elbow_flex) as .sto and/or .mot, and the
// activations, muscle forces and external force as a second .sto under arm26's muscle names
// (biceps → BIClong, triceps → TRIlong).
#include <string>
#include <vector>

#include "equilibrium/engine.hpp"

namespace elbow::app {

struct SeriesExportPaths {
  std::string sto, mot, sto_forces;  // empty: not written
  bool any() const { return !sto.empty() || !mot.empty() || !sto_forces.empty(); }
};

// Throws elbow::InputError, before anything is solved, if an output's directory does not exist
// or, with any output asked, the steps' t (OpenSim's time) does not increase strictly.
void check_series_exports(const SeriesExportPaths& paths, const std::vector<eq::SeriesStep>& steps);

// Writes the requested files from the converged answers of those steps.
void write_series_exports(const SeriesExportPaths& paths, const std::vector<eq::Answer>& answers);

}  // namespace elbow::app
