#pragma once
// Shared test inputs: the paper's force tables (tests/data) and scratch file paths.
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "equilibrium/engine.hpp"
#include "equilibrium/paper_import.hpp"

namespace elbow::eq::testing {

inline std::string paper_csv() { return std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv"; }

inline const ForceTable& paper_table() {
  static const ForceTable t = import_paper_csv(paper_csv());
  return t;
}

inline Engine paper_engine() { return Engine(std::make_shared<TableForceSource>(paper_table())); }

// A per-process scratch directory, so parallel ctest runs do not collide.
inline std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("elbow_eq_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

}  // namespace elbow::eq::testing
