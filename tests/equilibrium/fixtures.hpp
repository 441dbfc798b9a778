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

// A per-process scratch directory (parallel ctest runs do not collide), removed with
// everything in it when the test process exits, so no test leaves files behind.
class ScratchDir {
 public:
  ScratchDir()
      : path_(std::filesystem::temp_directory_path() / ("elbow_eq_tests_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;  // nothing useful to do about a failure at exit
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string scratch(const std::string& name) {
  static const ScratchDir dir;
  return (dir.path() / name).string();
}

}  // namespace elbow::eq::testing
