#include "service/table_set.hpp"

#include <algorithm>
#include <filesystem>

#include "common/errors.hpp"

namespace elbow::service {
namespace {

std::vector<std::string> unique_ids(const std::vector<std::string>& paths) {
  std::vector<std::string> ids;
  for (const std::string& p : paths) {
    const std::string stem = p.empty() ? "default" : std::filesystem::path(p).stem().string();
    std::string id = stem;
    for (int n = 2; std::find(ids.begin(), ids.end(), id) != ids.end(); ++n) id = stem + "-" + std::to_string(n);
    ids.push_back(id);
  }
  return ids;
}

}  // namespace

const LoadedTable* find_table(const std::vector<LoadedTable>& tables, const std::string& id) {
  if (id.empty()) return tables.empty() ? nullptr : &tables.front();
  for (const LoadedTable& t : tables)
    if (t.id == id) return &t;
  return nullptr;
}

TableSet::TableSet(std::vector<std::string> paths, std::string model) : paths_(std::move(paths)), model_(std::move(model)) {
  if (paths_.empty()) paths_.emplace_back();
  const std::vector<std::string> ids = unique_ids(paths_);
  auto tables = std::make_shared<std::vector<LoadedTable>>();
  for (std::size_t i = 0; i < paths_.size(); ++i) tables->push_back(open(ids[i], paths_[i]));
  current_.store(std::move(tables));
}

LoadedTable TableSet::open(const std::string& id, const std::string& path) const {
  LoadedTable t;
  t.id = id;
  t.path = path;
  auto setup = std::make_shared<app::ForceSetup>(app::load_force_setup({path, model_, false}));
  t.setup = setup;
  t.table_only = std::make_shared<const app::SolveBackend>(*setup, app::BackendChoice{false, true, false});
  t.engine = app::table_engine(*setup);
  return t;
}

ReloadReport TableSet::reload() {
  const std::lock_guard<std::mutex> lock(reload_mutex_);
  const TableSnapshot old = current_.load();
  auto next = std::make_shared<std::vector<LoadedTable>>(*old);
  ReloadReport report;
  for (LoadedTable& t : *next) {
    try {
      t = open(t.id, t.path);
      report.reloaded.push_back(t.id);
    } catch (const InputError& e) {
      report.refused.emplace_back(t.id, e.what());
    }
  }
  current_.store(std::move(next));
  return report;
}

}  // namespace elbow::service
