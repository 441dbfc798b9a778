#pragma once
// The force tables a lookup service serves, each opened by app::load_force_setup (so by the
// one table reader, eq::read_table, and its validation), and swapped in whole: a request takes
// a snapshot and finishes on it even while a reload replaces the set.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "apps/force_setup.hpp"
#include "apps/solve_backend.hpp"
#include "equilibrium/engine.hpp"

namespace elbow::service {

struct LoadedTable {
  std::string id;    // the file's stem, made unique ("paper", "paper-2")
  std::string path;  // as given; empty: the shipped default
  std::shared_ptr<const app::ForceSetup> setup;
  std::shared_ptr<const app::SolveBackend> table_only;  // never solves FE: the fast path
  std::shared_ptr<const eq::Engine> engine;              // the same table, for /v1/forces
};

using TableSnapshot = std::shared_ptr<const std::vector<LoadedTable>>;

// The table with this id (empty: the first), or nullptr.
const LoadedTable* find_table(const std::vector<LoadedTable>& tables, const std::string& id);

struct ReloadReport {
  std::vector<std::string> reloaded;                         // ids
  std::vector<std::pair<std::string, std::string>> refused;  // id, why (the old table keeps serving)
};

class TableSet {
 public:
  // paths empty: the shipped default table. model: as `elbow solve --model`. Throws InputError
  // for a table or model that cannot be opened.
  TableSet(std::vector<std::string> paths, std::string model);

  TableSnapshot snapshot() const { return current_.load(); }

  // Re-opens every file; each one that opens and validates replaces its table, each one that
  // does not is refused and its old table stays. One reload at a time.
  ReloadReport reload();

 private:
  LoadedTable open(const std::string& id, const std::string& path) const;

  std::vector<std::string> paths_;
  std::string model_;
  std::atomic<TableSnapshot> current_;
  std::mutex reload_mutex_;
};

}  // namespace elbow::service
