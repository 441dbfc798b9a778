// Table reader/writer: round trip, string flavours, and every malformed-input class.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using testing::paper_table;
using testing::scratch;
using testing::expect_rejected;
using testing::rejection;
using testing::write_bad;

TEST(TableFile, RoundTripKeepsEveryField) {
  const std::string path = scratch("roundtrip.h5");
  write_table(path, paper_table());
  const ForceTable r = read_table(path);
  const ForceTable& t = paper_table();
  EXPECT_EQ(r.schema, "elbow-force-table");
  EXPECT_EQ(r.schema_version, 2);
  EXPECT_EQ(r.model_sha256, t.model_sha256);
  EXPECT_EQ(r.model_sha256.size(), 64u);
  EXPECT_EQ(r.generator, t.generator);
  EXPECT_EQ(r.model_config, t.model_config);
  ASSERT_EQ(r.theta_deg.size(), 141u);
  EXPECT_EQ(r.theta_deg, t.theta_deg);
  EXPECT_EQ(r.triceps.alpha, t.triceps.alpha);
  EXPECT_DOUBLE_EQ(r.triceps.alpha[2], 0.198);  // the paper's non-uniform triceps axis
  EXPECT_EQ(r.biceps.force_N, t.biceps.force_N);
  EXPECT_EQ(r.triceps.converged, t.triceps.converged);
  EXPECT_EQ(r.lever_arms.source, "paper-polynomial");
  EXPECT_DOUBLE_EQ(r.lever_arms.forearm_length_mm, 282.5);
  EXPECT_EQ(r.lever_arms.biceps_mm, t.lever_arms.biceps_mm);
  // B(70°, 0.8) straight from the CSV row "biceps,0.800,70,-426.648", magnitude taken.
  EXPECT_EQ(r.biceps.force_N(60, 8), 426.648);
  EXPECT_GT(r.biceps.force_N.minCoeff(), 0.0);
}

TEST(TableFile, WriterLeavesNoTemporaryAndReplacesAtomically) {
  const std::string path = scratch("atomic.h5");
  write_table(path, paper_table());
  write_table(path, paper_table());
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_NO_THROW(read_table(path));
}

TEST(TableFile, WriterRefusesAnInvalidTable) {
  ForceTable t = paper_table();
  t.biceps.force_N(3, 3) = std::numeric_limits<double>::quiet_NaN();
  const std::string path = scratch("never_written.h5");
  std::filesystem::remove(path);
  EXPECT_THROW(write_table(path, t), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(TableFile, AcceptsFixedLengthAsciiStrings) {
  TableWriteOptions o;
  o.fixed_length_ascii = true;
  const std::string path = scratch("fixed_strings.h5");
  write_table(path, paper_table(), o);
  const ForceTable r = read_table(path);
  EXPECT_EQ(r.schema, "elbow-force-table");
  EXPECT_EQ(r.lever_arms.source, "paper-polynomial");
  EXPECT_EQ(r.model_sha256, paper_table().model_sha256);
}

TEST(TableFile, WritesFixedLengthUtf8Strings) {
  TableWriteOptions o;
  ForceTable t = paper_table();
  t.model_config = "θ₀ = 60°";  // non-ASCII bytes survive
  const std::string path = scratch("fixed_utf8.h5");
  write_table(path, t, o);
  const ForceTable r = read_table(path);
  EXPECT_EQ(r.schema, "elbow-force-table");
  EXPECT_EQ(r.model_config, "θ₀ = 60°");
  EXPECT_EQ(r.lever_arms.source, "paper-polynomial");
}

TEST(TableFile, RejectsEachMissingAttribute) {
  for (const std::string attr : {"/@model_sha256", "/@created_utc", "/@generator", "/@model_config",
                                 "/@schema_version", "/lever_arms@forearm_length_mm", "/lever_arms@source"}) {
    TableWriteOptions o;
    o.omit_attributes = {attr};
    expect_rejected(write_bad("missing_attr.h5", paper_table(), o), "missing attribute " + attr);
  }
}

TEST(TableFile, RejectsArrayAttributes) {
  // Reading a 2-element attribute into one value would overrun the buffer; it must be refused.
  TableWriteOptions o;
  o.array_attributes = true;
  expect_rejected(write_bad("array_attrs_fixed.h5", paper_table(), o), "attribute /@schema must hold a single value");
  o.legacy_v1 = true;
  ForceTable v1 = paper_table();
  v1.schema_version = 1;
  expect_rejected(write_bad("array_attrs.h5", v1, o), "attribute /@schema must hold a single value");
}

TEST(TableFile, RejectsAFileWithoutSchemaAsNotATable) {
  // A foreign HDF5 file, or one whose writer stopped before its last step (the schema attribute).
  TableWriteOptions o;
  o.omit_attributes = {"/@schema"};
  expect_rejected(write_bad("no_schema.h5", paper_table(), o), "missing attribute /@schema: not an elbow force table");
}

TEST(TableFile, RejectsATruncatedFile) {
  const std::string path = scratch("truncated.h5");
  write_table(path, paper_table());
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  try {
    read_table(path);
    FAIL() << "read_table accepted a truncated file";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(TableFile, RejectsWrongSchema) {
  ForceTable t = paper_table();
  t.schema = "something-else";
  expect_rejected(write_bad("wrong_schema.h5", t), "schema is \"something-else\"");
}

TEST(TableFile, RejectsNewerVersion) {
  ForceTable t = paper_table();
  t.schema_version = 3;
  expect_rejected(write_bad("newer.h5", t), "schema_version 3 is newer");
}

TEST(TableFile, RejectsEachMissingDataset) {
  for (const std::string ds : {"/grid/theta_deg", "/biceps/alpha", "/biceps/force_N", "/triceps/converged",
                               "/lever_arms/theta_deg", "/lever_arms/triceps_mm"}) {
    TableWriteOptions o;
    o.omit_datasets = {ds};
    expect_rejected(write_bad("missing.h5", paper_table(), o), "missing dataset " + ds);
  }
}

TEST(TableFile, RejectsNonIncreasingAxes) {
  ForceTable t = paper_table();
  std::swap(t.theta_deg[5], t.theta_deg[6]);
  expect_rejected(write_bad("theta_order.h5", t), "/grid/theta_deg is not strictly increasing at index 6");
  ForceTable u = paper_table();
  u.triceps.alpha[3] = u.triceps.alpha[2];
  expect_rejected(write_bad("alpha_order.h5", u), "/triceps/alpha is not strictly increasing at index 3");
}

TEST(TableFile, RejectsShapeMismatch) {
  ForceTable t = paper_table();
  t.biceps.force_N.conservativeResize(t.biceps.force_N.rows(), t.biceps.force_N.cols() - 1);
  expect_rejected(write_bad("shape.h5", t), "/biceps/force_N has shape 141x10, expected 141x11");
  ForceTable u = paper_table();
  u.triceps.converged.conservativeResize(140, u.triceps.converged.cols());
  expect_rejected(write_bad("shape2.h5", u), "/triceps/converged has shape 140x11");
}

TEST(TableFile, RejectsModelGeometryLeverArmsThatDoNotCoverTheGrid) {
  ForceTable t = paper_table();
  t.lever_arms.source = "model-geometry";
  for (auto* v : {&t.lever_arms.theta_deg, &t.lever_arms.biceps_mm, &t.lever_arms.triceps_mm}) v->resize(100);  // 10..109°
  expect_rejected(write_bad("short_levers.h5", t), "/lever_arms/theta_deg does not cover /grid/theta_deg");
  // The same truncation is harmless for the polynomial preset, which is evaluated, not sampled.
  t.lever_arms.source = "paper-polynomial";
  const std::string path = scratch("short_poly_levers.h5");
  write_table(path, t);
  EXPECT_EQ(read_table(path).lever_arms.theta_deg.size(), 100u);
}

TEST(TableFile, RejectsNaNForce) {
  ForceTable t = paper_table();
  t.triceps.force_N(10, 4) = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(write_bad("nan.h5", t), "/triceps/force_N[10,4] is NaN");
}

TEST(TableFile, NaNAllowedWhereNotConverged) {
  ForceTable t = paper_table();
  t.triceps.force_N(10, 4) = std::numeric_limits<double>::quiet_NaN();
  t.triceps.converged(10, 4) = 0;
  const std::string path = scratch("nan_unconverged.h5");
  write_table(path, t);
  EXPECT_EQ(read_table(path).triceps.converged(10, 4), 0);
}

// Two warm-start states of the triceps at nodes (θ index 2, α index 1) and (5, 0), three values each.
ForceTable with_warm_states() {
  ForceTable t = paper_table();
  t.triceps.warm_state_node = (RowMatrixXi32(2, 2) << 2, 1, 5, 0).finished();
  t.triceps.warm_state_size = 3;
  t.triceps.warm_state = {0.5f, -1.25f, 2.0f, 3.5f, 4.0f, -0.125f};
  return t;
}

TEST(TableFile, WarmStatesRoundTripInEitherVersion) {
  for (const bool v1 : {false, true}) {
    const std::string path = scratch(v1 ? "warm_v1.h5" : "warm.h5");
    TableWriteOptions o;
    o.legacy_v1 = v1;
    ForceTable t = with_warm_states();
    if (v1) t.schema_version = 1;
    write_table(path, t, o);
    const ForceTable r = read_table(path);
    EXPECT_EQ(r.schema_version, v1 ? 1 : 2);
    EXPECT_EQ(r.triceps.warm_state_node, with_warm_states().triceps.warm_state_node);
    EXPECT_EQ(r.triceps.warm_state_size, 3);
    EXPECT_EQ(r.triceps.warm_state, with_warm_states().triceps.warm_state);
    EXPECT_EQ(r.biceps.warm_state_node.size(), 0);
    EXPECT_TRUE(r.biceps.warm_state.empty());
  }
}

// On demand, read_table leaves the states in the file and read_warm_states takes the same ones
// later, but only while the file still holds that table; write_table refuses such a table.
TEST(TableFile, WarmStatesReadOnDemandAreTheSameAndOnlyFromTheSameTable) {
  const std::string path = scratch("warm_on_demand.h5");
  write_table(path, with_warm_states());
  const ForceTable whole = read_table(path);
  EXPECT_TRUE(whole.warm_states_left_in.empty());
  ForceTable t = read_table(path, WarmStateRead::on_demand);
  EXPECT_EQ(t.warm_states_left_in, path);
  EXPECT_EQ(t.triceps.warm_state_node.size(), 0);
  EXPECT_TRUE(t.triceps.warm_state.empty());
  EXPECT_EQ(t.triceps.force_N, whole.triceps.force_N);
  EXPECT_THROW(write_table(scratch("warm_lost.h5"), t), std::logic_error);
  ForceTable request = warm_state_request(t);  // no data, enough to read the states into
  EXPECT_EQ(request.triceps.force_N.size(), 0);
  ASSERT_TRUE(read_warm_states(path, request));
  EXPECT_EQ(request.triceps.warm_state, whole.triceps.warm_state);
  const ForceTable before = t;
  ASSERT_TRUE(read_warm_states(path, t));
  EXPECT_TRUE(t.warm_states_left_in.empty());
  ASSERT_EQ(t.triceps.warm_state_node.rows(), whole.triceps.warm_state_node.rows());
  EXPECT_EQ(t.triceps.warm_state_node, whole.triceps.warm_state_node);
  EXPECT_EQ(t.triceps.warm_state_size, whole.triceps.warm_state_size);
  EXPECT_EQ(t.triceps.warm_state, whole.triceps.warm_state);
  EXPECT_EQ(t.biceps.warm_state_node.size(), 0);
  // The path renamed over by a table made at another time, by another model's, by a table on
  // another grid, by a file that is no table, or removed: no states, the table unchanged.
  ForceTable later = with_warm_states(), other_model = with_warm_states(), other_grid = with_warm_states();
  later.created_utc = "2031-01-01T00:00:00Z";
  other_model.model_sha256 = std::string(64, 'e');
  other_grid.triceps.alpha.back() = 0.95;
  const std::vector<std::pair<const char*, const ForceTable*>> replacements{
      {"later", &later}, {"other model", &other_model}, {"other grid", &other_grid}, {"no table", nullptr},
      {"removed", nullptr}};
  for (const auto& [what, table] : replacements) {
    if (table) {
      write_table(path, *table);
    } else {
      std::filesystem::remove(path);
      if (std::string(what) == "no table") std::ofstream(path) << "not a table\n";
    }
    ForceTable left = before;
    EXPECT_FALSE(read_warm_states(path, left)) << what;
    EXPECT_EQ(left.warm_states_left_in, path) << what;
    EXPECT_TRUE(left.triceps.warm_state.empty()) << what;
  }
  // A table without states leaves nothing in its file.
  const std::string plain = scratch("no_warm.h5");
  write_table(plain, paper_table());
  EXPECT_TRUE(read_table(plain, WarmStateRead::on_demand).warm_states_left_in.empty());
}

// A state that is malformed is refused when it is read, as read_table refuses it.
TEST(TableFile, WarmStatesReadOnDemandAreChecked) {
  ForceTable bad = with_warm_states();
  bad.triceps.warm_state[4] = std::numeric_limits<float>::infinity();
  const std::string path = write_bad("warm_on_demand_inf.h5", bad);
  ForceTable t = read_table(path, WarmStateRead::on_demand);
  try {
    read_warm_states(path, t);
    ADD_FAILURE() << "read_warm_states accepted a state that is not finite";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": /triceps/warm_state[1] is not finite");
  }
  EXPECT_EQ(t.warm_states_left_in, path);  // unchanged, so a later read fails the same way
  EXPECT_TRUE(t.triceps.warm_state.empty());
  EXPECT_EQ(t.triceps.warm_state_node.size(), 0);
}

// A file that declares more states than the grid has nodes is refused before anything is allocated.
TEST(TableFile, RejectsMoreWarmStatesThanNodes) {
  TableWriteOptions o;
  o.huge_dataset = "/triceps/warm_state";  // declared 2^20 x 2^20, never written
  expect_rejected(write_bad("warm_huge.h5", with_warm_states(), o),
                  "/triceps/warm_state declares 1048576 states, more than the grid's 1551 nodes");
}

TEST(TableFile, RejectsWarmStatesOffTheGridUnconvergedOrNotFinite) {
  ForceTable t = with_warm_states();
  t.triceps.warm_state_node(1, 0) = 141;
  expect_rejected(write_bad("warm_off_grid.h5", t), "/triceps/warm_state_node[1] is not a node of the grid");
  t = with_warm_states();
  t.triceps.warm_state_node(1, 0) = 2;
  expect_rejected(write_bad("warm_order.h5", t), "/triceps/warm_state_node[1] does not follow the node before it");
  t = with_warm_states();
  t.triceps.converged(5, 0) = 0;
  t.triceps.force_N(5, 0) = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(write_bad("warm_unconverged.h5", t), "/triceps/warm_state_node[1] is a node that did not converge");
  t = with_warm_states();
  t.triceps.warm_state[4] = std::numeric_limits<float>::infinity();
  expect_rejected(write_bad("warm_inf.h5", t), "/triceps/warm_state[1] is not finite");
  TableWriteOptions without_nodes, without_states;
  without_nodes.omit_datasets = {"/triceps/warm_state_node"};
  expect_rejected(write_bad("warm_alone.h5", with_warm_states(), without_nodes),
                  "missing dataset /triceps/warm_state_node");
  without_states.omit_datasets = {"/triceps/warm_state"};
  expect_rejected(write_bad("warm_nodes_alone.h5", with_warm_states(), without_states),
                  "missing dataset /triceps/warm_state");
  t = with_warm_states();
  t.triceps.warm_state_node = (RowMatrixXi32(3, 2) << 2, 1, 5, 0, 6, 0).finished();  // three nodes, two states
  expect_rejected(write_bad("warm_rows.h5", t), "/triceps/warm_state_node has shape 3x2, expected 2x2");
}

TEST(TableFile, RejectsMissingFileAndNonHdf5) {
  expect_rejected(scratch("does_not_exist.h5"), "no such file");
  const std::string path = scratch("not_hdf5.h5");
  std::ofstream(path) << "muscle,alpha\n";
  expect_rejected(path, "not an HDF5 file");
}

}  // namespace
}  // namespace elbow::eq
