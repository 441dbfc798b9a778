#pragma once
// How `elbow solve` and `elbow compare` find their force table and FE model, and which force
// sources they build from them (docs/equilibrium.md, "Live FE"):
// - the table is --table FILE, or the shipped default data/elbow_table.h5 (ELBOW_DEFAULT_TABLE);
// - the model is --model FILE, or the shipped default model when the default table is used or
//   a live FE model is required (--live, compare); otherwise there is none;
// - a model FILE that parses as a model configuration is a live FE model, checked against the
//   table by its canonical hash; any other file (the paper's CSV) only by its bytes' hash.
//   A FILE named *.toml that does not parse is bad input.
#include <memory>
#include <optional>
#include <string>

#include "equilibrium/engine.hpp"
#include "equilibrium/table_file.hpp"
#include "model/model_config.hpp"

namespace elbow::app {

struct ForceSetupRequest {
  std::string table;          // empty: the shipped default
  std::string model;          // empty: see above
  bool require_model = false; // --live, compare: a live model must exist (default model if none given)
  // One-shot commands (`elbow solve`, `elbow compare`) leave the warm-start states in the file
  // until a live solve needs them; long-lived users (the service, the Python module) read them
  // with the table, so that a reload validates everything and no worker thread reads HDF5.
  eq::WarmStateRead warm_states = eq::WarmStateRead::with_table;
};

struct ForceSetup {
  std::string table_path;
  bool default_table = false;
  eq::ForceTable table;
  std::optional<model::LoadedModel> model;    // the live FE model, if any
  std::string model_path;                     // the file the model or hash came from (empty: none)
  std::optional<std::string> expected_sha256; // what the table's model_sha256 must be
  bool hash_matches() const { return !expected_sha256 || *expected_sha256 == table.model_sha256; }
};

// Throws InputError: a missing default table (one line saying how to make it), an unreadable
// or foreign table, an unreadable model, a *.toml that does not parse, or require_model with a
// --model that is not a model configuration.
ForceSetup load_force_setup(const ForceSetupRequest& request);

// The table alone (expected hash checked: a mismatch makes every query untrusted).
std::shared_ptr<const eq::Engine> table_engine(const ForceSetup& setup);
// The table with live-FE fallback for untrusted samples (needs setup.model).
std::shared_ptr<const eq::Engine> fallback_engine(const ForceSetup& setup);
// Every evaluation live (needs setup.model): the corrector of --live and compare.
std::shared_ptr<const eq::Engine> live_engine(const ForceSetup& setup);

}  // namespace elbow::app
