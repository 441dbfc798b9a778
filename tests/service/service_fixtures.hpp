#pragma once
// Tables and inputs shared by the service tests, all derived from the paper's own tables
// (tests/data/paper_force_tables.csv): never the default table or model.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "service/http.hpp"
#include "tests/scratch_dir.hpp"

namespace elbow::service_test {

inline std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_service_");
  return dir.file(name);
}

inline std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = scratch(name);
  std::ofstream(path) << text;
  return path;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline eq::ForceTable paper_table_data() {
  return eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv");
}

// The paper's tables as schema v1 (what `elbow import-table` writes), at a scratch path.
inline std::string paper_table(const std::string& name = "paper.h5") {
  const std::string path = scratch(name);
  eq::write_table(path, paper_table_data());
  return path;
}

// The paper's tables with every force scaled and another model hash: a "regenerated" table
// whose answers differ and whose model_sha256 tells it apart.
inline eq::ForceTable scaled_table_data(double factor, const std::string& sha256) {
  eq::ForceTable t = paper_table_data();
  t.biceps.force_N *= factor;
  t.triceps.force_N *= factor;
  t.model_sha256 = sha256;
  return t;
}

inline nlohmann::json body_of(const service::HttpResponse& r) { return nlohmann::json::parse(r.body); }

inline std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace elbow::service_test
