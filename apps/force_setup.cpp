#include "apps/force_setup.hpp"

#include <filesystem>

#include "common/data_files.hpp"
#include "equilibrium/force_source.hpp"
#include "common/sha256.hpp"
#include "common/errors.hpp"
#include "model/live_force_source.hpp"
#include "model/validate_model.hpp"

namespace elbow::app {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

ForceSetup load_force_setup(const ForceSetupRequest& request) {
  ForceSetup setup;
  setup.default_table = request.table.empty();
  setup.table_path = setup.default_table ? shipped_file(kDefaultTableFile) : request.table;
  if (setup.default_table && !std::filesystem::exists(setup.table_path))
    throw InputError("no --table given and the default table " + setup.table_path +
                     " is missing; write it with `elbow tabulate --out FILE` (scripts/make_default_table.sh in the "
                     "source tree), or give --table FILE");
  setup.table = eq::read_table(setup.table_path, request.warm_states);

  const bool use_default_model = request.model.empty() && (setup.default_table || request.require_model);
  setup.model_path = use_default_model ? model::default_model_path() : request.model;
  if (setup.model_path.empty()) return setup;

  const std::string raw_sha256 = sha256_file_hex(setup.model_path);  // InputError if unreadable
  try {
    setup.model = model::load_model_config(setup.model_path);
  } catch (const InputError&) {
    // Not a model configuration: a file a table was imported from (the paper's CSV) checks by
    // its bytes; but a .toml is meant as a model and its error is the user's to see.
    if (ends_with(setup.model_path, ".toml") || use_default_model) throw;
  }
  if (setup.model && raw_sha256 != setup.table.model_sha256)
    setup.expected_sha256 = setup.model->sha256;  // the tabulator stores the canonical hash
  else
    setup.expected_sha256 = raw_sha256;
  if (request.require_model && !setup.model)
    throw InputError(setup.model_path + " is not a model configuration; live FE needs one (--model FILE.toml)");
  return setup;
}

std::shared_ptr<const eq::Engine> table_engine(const ForceSetup& setup) {
  return std::make_shared<const eq::Engine>(std::make_shared<eq::TableForceSource>(setup.table, setup.expected_sha256));
}

std::shared_ptr<const eq::Engine> fallback_engine(const ForceSetup& setup) {
  return std::make_shared<const eq::Engine>(
      std::make_shared<model::LiveForceSource>(setup.table, *setup.model, model::LiveForceSource::Mode::fallback));
}

std::shared_ptr<const eq::Engine> live_engine(const ForceSetup& setup) {
  return std::make_shared<const eq::Engine>(
      std::make_shared<model::LiveForceSource>(setup.table, *setup.model, model::LiveForceSource::Mode::live));
}

}  // namespace elbow::app
