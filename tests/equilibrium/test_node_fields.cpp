// The per-node field declaration (equilibrium/node_fields.hpp) drives the table file: every
// declared field is written, read back with its values, and nothing else is in the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "equilibrium/node_fields.hpp"
#include "equilibrium/table_file.hpp"
#include "fixtures.hpp"
#include "tests/distinct_values.hpp"

namespace elbow::eq {
namespace {

using testing::paper_table;
using testing::rejection;
using testing::scratch;
using testing::write_bad;
using elbow::testing::distinct;

constexpr int kElements = 2;

// Every declared per-node field and fibre field filled with distinct values.
MuscleTable filled(const MuscleTable& base, std::size_t n_theta) {
  MuscleTable m;
  m.alpha = base.alpha;
  const auto nt = Eigen::Index(n_theta), na = Eigen::Index(m.alpha.size());
  int index = 0;
  for_each_node_field([&](const auto& f) {
    using Scalar = typename std::decay_t<decltype(f)>::Table::Scalar;
    if (f.width == 1) (m.*f.table).resize(nt, na);
    else (m.*f.table).resize(nt * na, f.width);
    for (std::size_t n = 0; n < std::size_t(nt * na); ++n)
      for (std::size_t k = 0; k < std::size_t(f.width); ++k) table_entry(f, m, n, k) = distinct<Scalar>(index, n, k);
    ++index;
  });
  m.n_elements = kElements;
  float next = 0.5f;
  for (const FibreField& f : kFibreFields) {
    (m.*f.table).resize(std::size_t(nt * na) * kElements * 27);
    for (float& v : m.*f.table) v = (next += 1.0f);
  }
  return m;
}

ForceTable filled_table() {
  ForceTable t = paper_table();
  t.biceps = filled(t.biceps, t.theta_deg.size());
  t.triceps = filled(t.triceps, t.theta_deg.size());
  return t;
}

template <typename Matrix>
bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), std::size_t(a.size()) * sizeof(typename Matrix::Scalar)) == 0;
}

void expect_same_fields(const MuscleTable& got, const MuscleTable& want) {
  for_each_node_field([&](const auto& f) {
    EXPECT_GT((want.*f.table).size(), 0) << f.name;
    EXPECT_TRUE(same_bits(got.*f.table, want.*f.table)) << f.name;
  });
  EXPECT_EQ(got.n_elements, want.n_elements);
  for (const FibreField& f : kFibreFields) EXPECT_EQ(got.*f.table, want.*f.table) << f.name;
}

// The datasets a file with every field must hold: the grid, the lever arms, and per muscle its
// alpha axis, each declared node field and each fibre field.
std::vector<std::string> declared_datasets() {
  std::set<std::string> paths = {"/grid/theta_deg", "/lever_arms/theta_deg", "/lever_arms/biceps_mm",
                                 "/lever_arms/triceps_mm"};
  for (const char* muscle : {"biceps", "triceps"}) {
    const std::string g = std::string("/") + muscle + "/";
    paths.insert(g + "alpha");
    for_each_node_field([&](const auto& f) { paths.insert(g + f.name); });
    for (const FibreField& f : kFibreFields) paths.insert(g + f.name);
  }
  return {paths.begin(), paths.end()};
}

TEST(NodeFields, EveryDeclaredFieldRoundTripsThroughTheTableFile) {
  const ForceTable t = filled_table();
  for (bool legacy : {false, true}) {
    const std::string path = scratch(legacy ? "node_fields_v1.h5" : "node_fields.h5");
    TableWriteOptions o;
    o.legacy_v1 = legacy;
    ForceTable written = t;
    if (legacy) written.schema_version = 1;
    write_table(path, written, o);
    const ForceTable r = read_table(path);
    EXPECT_EQ(r.schema_version, legacy ? 1 : 2);
    expect_same_fields(r.biceps, t.biceps);
    expect_same_fields(r.triceps, t.triceps);
    EXPECT_EQ(table_datasets(path), declared_datasets());
  }
}

TEST(NodeFields, OptionalFieldsLeftEmptyAreNotWrittenAndReadBackEmpty) {
  int checked = 0;
  for_each_node_field([&](const auto& f) {
    if (f.presence != Presence::optional) return;
    ForceTable t = filled_table();
    (t.triceps.*f.table).resize(0, 0);
    // A force and its solve's flags come together, so the no-contact pair is dropped together.
    if (f.solve == Solve::no_contact) {
      t.triceps.force_no_contact_N.resize(0, 0);
      t.triceps.converged_no_contact.resize(0, 0);
    }
    const std::string path = scratch(std::string("without_") + f.name + ".h5");
    write_table(path, t);
    const ForceTable r = read_table(path);
    EXPECT_EQ((r.triceps.*f.table).size(), 0) << f.name;
    EXPECT_GT((r.biceps.*f.table).size(), 0) << f.name;
    const auto listed = table_datasets(path);
    EXPECT_EQ(std::count(listed.begin(), listed.end(), std::string("/triceps/") + f.name), 0) << f.name;
    ++checked;
  });
  EXPECT_GE(checked, 8);
}

TEST(NodeFields, EachRequiredFieldIsRequiredByTheReader) {
  int checked = 0;
  for_each_node_field([&](const auto& f) {
    if (f.presence != Presence::required) return;
    TableWriteOptions o;
    o.omit_datasets = {std::string("/biceps/") + f.name};
    const std::string path = write_bad(std::string("lacking_") + f.name + ".h5", paper_table(), o);
    EXPECT_NE(rejection(path).find(std::string("missing dataset /biceps/") + f.name), std::string::npos) << f.name;
    ++checked;
  });
  EXPECT_EQ(checked, 2);
}

}  // namespace
}  // namespace elbow::eq
