#pragma once
// Shared test inputs: the paper's force tables (tests/data) and scratch file paths.
#include <memory>
#include <string>

#include "equilibrium/engine.hpp"
#include "equilibrium/paper_import.hpp"
#include "tests/scratch_dir.hpp"

namespace elbow::eq::testing {

inline std::string paper_csv() { return std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv"; }

inline const ForceTable& paper_table() {
  static const ForceTable t = import_paper_csv(paper_csv());
  return t;
}

inline Engine paper_engine() { return Engine(std::make_shared<TableForceSource>(paper_table())); }

// Scratch file paths in a directory removed when the test process exits.
inline std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_eq_tests_");
  return dir.file(name);
}

}  // namespace elbow::eq::testing
