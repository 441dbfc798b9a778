#pragma once
// Shared test inputs: the paper's force tables (tests/data) and scratch file paths.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "equilibrium/engine.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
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

// The one-line message read_table(path) refuses the file with ("" if it reads it).
inline std::string rejection(const std::string& path) {
  try {
    read_table(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Expects read_table(path) to fail with one line that starts with the file and names `problem`.
inline void expect_rejected(const std::string& path, const std::string& problem) {
  const std::string msg = rejection(path);
  ASSERT_FALSE(msg.empty()) << "read_table accepted " << path << " (expected: " << problem << ")";
  EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(problem), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

// A table written without the writer's own validation, to test what the reader refuses.
inline std::string write_bad(const std::string& name, const ForceTable& t, TableWriteOptions o = {}) {
  o.validate = false;
  const std::string path = scratch(name);
  write_table(path, t, o);
  return path;
}

}  // namespace elbow::eq::testing
