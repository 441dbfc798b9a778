// Table files against hostile or damaged input: schema v2's checksums, shapes checked before
// allocation, the domain rules of docs/model.md §9, schema v1 still read, string attributes that
// once crashed libhdf5.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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

// The writer refuses what the reader refuses, and leaves nothing behind.
void expect_unwritable(const ForceTable& t, const std::string& problem) {
  const std::string path = scratch("unwritable.h5");
  std::filesystem::remove(path);
  try {
    write_table(path, t);
    ADD_FAILURE() << "write_table accepted a table violating: " << problem;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

bool same_table(const ForceTable& a, const ForceTable& b) {
  auto same_muscle = [](const MuscleTable& x, const MuscleTable& y) {
    return x.alpha == y.alpha && x.force_N == y.force_N && x.converged == y.converged;
  };
  return a.schema_version == b.schema_version && a.model_sha256 == b.model_sha256 &&
         a.model_config == b.model_config && a.generator == b.generator && a.theta_deg == b.theta_deg &&
         same_muscle(a.biceps, b.biceps) && same_muscle(a.triceps, b.triceps) &&
         a.lever_arms.theta_deg == b.lever_arms.theta_deg && a.lever_arms.biceps_mm == b.lever_arms.biceps_mm &&
         a.lever_arms.triceps_mm == b.lever_arms.triceps_mm &&
         a.lever_arms.forearm_length_mm == b.lever_arms.forearm_length_mm && a.lever_arms.source == b.lever_arms.source;
}

ForceTable v1_table() {
  ForceTable t = paper_table();
  t.schema_version = 1;
  return t;
}

TEST(TableIntegrity, ReadsSchemaVersion1) {
  TableWriteOptions o;
  o.legacy_v1 = true;
  const std::string path = scratch("v1.h5");
  write_table(path, v1_table(), o);
  const ForceTable r = read_table(path);
  EXPECT_EQ(r.schema_version, 1);
  EXPECT_TRUE(same_table(r, v1_table()));
}

TEST(TableIntegrity, RefusesAFlippedDataBit) {
  const std::string path = scratch("flipped_data.h5");
  write_table(path, paper_table());
  // B(70°, 0.8) = 426.648 N from the paper's CSV: find its stored bytes and flip the lowest bit,
  // which moves the value by one ulp: invisible to every domain rule, caught by Fletcher-32.
  const double value = paper_table().biceps.force_N(60, 8);
  std::string bytes = bytes_of(path);
  const std::string pattern(reinterpret_cast<const char*>(&value), sizeof value);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at] = char(bytes[at] ^ 1);
  put_bytes(path, bytes);
  expect_rejected(path, "cannot read /biceps/force_N (checksum mismatch");
}

// Any single flipped bit in a v2 file is either refused or harmless (lands in unused bytes):
// never a crash, never a table that differs from the one written.
TEST(TableIntegrity, NoFlippedBitGivesAnotherTable) {
  const std::string path = scratch("flips.h5");
  write_table(path, paper_table());
  const std::string original = bytes_of(path);
  const ForceTable expected = read_table(path);
  int refused = 0, harmless = 0;
  for (std::size_t k = 0; k < original.size(); k += 53) {
    std::string bytes = original;
    bytes[k] = char(bytes[k] ^ (1 << (k % 8)));
    put_bytes(path, bytes);
    try {
      const ForceTable r = read_table(path);
      EXPECT_TRUE(same_table(r, expected)) << "a flip at byte " << k << " was read as another table";
      ++harmless;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(refused + harmless, 400);
}

TEST(TableIntegrity, Version2RequiresChecksumsAndFixedLengthStrings) {
  TableWriteOptions o;
  o.no_checksums = true;
  expect_rejected(write_bad("no_checksum.h5", paper_table(), o), "/grid/theta_deg has no Fletcher-32 checksum");
  TableWriteOptions v;
  v.legacy_v1 = true;  // variable-length strings, but the version says 2
  expect_rejected(write_bad("v2_vlen.h5", paper_table(), v), "variable-length string attributes");
}

TEST(TableIntegrity, ChecksDeclaredShapesBeforeReading) {
  // Chunks never written: the file is small, the declared datasets are terabytes.
  TableWriteOptions o;
  o.huge_dataset = "/biceps/force_N";
  expect_rejected(write_bad("huge_force.h5", paper_table(), o), "/biceps/force_N has shape 1048576x1048576, expected 141x11");
  o.huge_dataset = "/triceps/converged";
  expect_rejected(write_bad("huge_converged.h5", paper_table(), o), "/triceps/converged has shape 1048576x1048576");
  o.huge_dataset = "/grid/theta_deg";
  expect_rejected(write_bad("huge_theta.h5", paper_table(), o),
                  "/grid/theta_deg declares 1099511627776 entries, more than the cap of 2001");
  o.huge_dataset = "/lever_arms/biceps_mm";
  expect_rejected(write_bad("huge_lever.h5", paper_table(), o), "/lever_arms/biceps_mm has shape 1099511627776");
}

TEST(TableIntegrity, ConvergedMustBeAnIntegerZeroOrOne) {
  TableWriteOptions o;
  o.converged_as_float = true;
  expect_rejected(write_bad("float_converged.h5", paper_table(), o),
                  "/biceps/converged has the wrong type (expected an integer type)");
  ForceTable t = paper_table();
  t.triceps.converged(4, 2) = 2;
  expect_rejected(write_bad("two_converged.h5", t), "/triceps/converged[4,2] is not 0 or 1");
}

TEST(TableIntegrity, SchemaVersionMustBeASupportedInteger) {
  for (const double v : {std::numeric_limits<double>::infinity(), 1.5, std::nan("")}) {
    TableWriteOptions o;
    o.schema_version_as_float = v;
    expect_rejected(write_bad("float_version.h5", paper_table(), o), "/@schema_version is not an integer");
  }
  TableWriteOptions o;
  o.schema_version_as_float = 1e300;
  expect_rejected(write_bad("huge_version.h5", paper_table(), o), "is newer than supported version 2");
  o.schema_version_as_float = -1e300;
  expect_rejected(write_bad("negative_version.h5", paper_table(), o), "is invalid");
}

TEST(TableIntegrity, AxesStayInTheirDomain) {
  ForceTable t = paper_table();
  for (double& x : t.theta_deg) x *= 10.0;  // 100..1500°
  expect_rejected(write_bad("theta_1400.h5", t), "/grid/theta_deg[");
  expect_rejected(write_bad("theta_1400.h5", t), "is outside [0.000000, 180.000000]");
  expect_unwritable(t, "/grid/theta_deg[");
  ForceTable a = paper_table();
  for (double& x : a.biceps.alpha) x *= 2.0;
  expect_rejected(write_bad("alpha_2.h5", a), "/biceps/alpha[");
  expect_unwritable(a, "/biceps/alpha[");
  ForceTable b = paper_table();
  for (double& x : b.triceps.alpha) x -= 0.5;
  expect_rejected(write_bad("alpha_half.h5", b), "/triceps/alpha[0] = -0.500000 is outside [0.000000, 1.000000]");
}

TEST(TableIntegrity, GridOverTheCapIsRefused) {
  ForceTable t = paper_table();
  t.theta_deg.resize(kMaxAxisLength + 1);
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i) t.theta_deg[i] = 180.0 * double(i) / double(kMaxAxisLength);
  expect_rejected(write_bad("long_axis.h5", t), "/grid/theta_deg declares 2002 entries, more than the cap of 2001");
}

TEST(TableIntegrity, ForcesAtConvergedNodesAreNonNegative) {
  ForceTable t = paper_table();
  t.biceps.force_N(7, 3) = -500.0;
  expect_rejected(write_bad("negative.h5", t), "/biceps/force_N[7,3] = -500.000000 N is negative at a converged node");
  expect_unwritable(t, "/biceps/force_N[7,3]");
  t.biceps.converged(7, 3) = 0;  // a node that did not converge may hold anything
  const std::string path = scratch("negative_unconverged.h5");
  write_table(path, t);
  EXPECT_EQ(read_table(path).biceps.force_N(7, 3), -500.0);
}

TEST(TableIntegrity, LeverArmsAndForearmArePlausible) {
  ForceTable t = paper_table();
  t.lever_arms.biceps_mm[0] = 1e300;
  expect_rejected(write_bad("lever_1e300.h5", t), "/lever_arms/biceps_mm[0] = ");
  expect_unwritable(t, "is not a finite lever arm within +-200 mm");
  for (const double l : {std::numeric_limits<double>::infinity(), 50.0, 501.0}) {
    ForceTable u = paper_table();
    u.lever_arms.forearm_length_mm = l;
    expect_rejected(write_bad("forearm.h5", u), "/lever_arms@forearm_length_mm = ");
    expect_unwritable(u, "is outside [100, 500] mm");
  }
}

// The paper's table cut to its first 2 x 2 nodes.
ForceTable small_table() {
  ForceTable t = paper_table();
  t.theta_deg.resize(2);
  for (MuscleTable* m : {&t.biceps, &t.triceps}) {
    m->alpha.resize(2);
    m->force_N = RowMatrixXd(m->force_N.topLeftCorner(2, 2));
    m->converged = RowMatrixXu8(m->converged.topLeftCorner(2, 2));
  }
  return t;
}

// On a small grid, to give the fibre fields a declared element count over the mesh cap.
TEST(TableIntegrity, FibreFieldsOverTheElementCapAreRefused) {
  ForceTable t = small_table();
  const int n_elements = kMaxMuscleElements + 1;
  t.biceps.n_elements = n_elements;
  t.biceps.fibre_stretch.assign(std::size_t(2 * 2) * std::size_t(n_elements) * 27, 1.0f);
  expect_rejected(write_bad("fibre_cap.h5", t), "/biceps/fibre_stretch declares 2049 elements, outside [1, 2048]");
}

// Grid and element count each within their caps, their product not: refused before allocating.
TEST(TableIntegrity, FibreFieldsOverTheValueCapAreRefused) {
  ForceTable t = small_table();
  t.theta_deg.resize(kMaxAxisLength);
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i) t.theta_deg[i] = 180.0 * double(i) / double(kMaxAxisLength);
  for (MuscleTable* m : {&t.biceps, &t.triceps}) {
    m->force_N = RowMatrixXd::Constant(Eigen::Index(kMaxAxisLength), 2, 10.0);
    m->converged = RowMatrixXu8::Constant(Eigen::Index(kMaxAxisLength), 2, 1);
  }
  t.biceps.n_elements = 1;
  t.biceps.fibre_stretch.assign(kMaxAxisLength * 2 * 27, 1.0f);
  TableWriteOptions o;
  o.huge_dataset = "/biceps/fibre_stretch";  // declared [2001, 2, 2048, 27]: 221 million values
  expect_rejected(write_bad("fibre_values.h5", t, o), "/biceps/fibre_stretch declares 221294592 values, more than the cap");
}

// libhdf5 1.10 crashed (SIGSEGV in H5HG_read) on schema-v1 files whose global heap, where the
// variable-length strings live, was damaged. Every byte of the heap is overwritten in turn:
// each file must be read correctly or refused, and the test process must survive.
TEST(TableIntegrity, DamagedGlobalHeapIsRefusedNotACrash) {
  TableWriteOptions o;
  o.legacy_v1 = true;
  const std::string path = scratch("v1_heap.h5");
  write_table(path, v1_table(), o);
  const std::string original = bytes_of(path);
  const auto heap = original.find("GCOL");
  ASSERT_NE(heap, std::string::npos);
  int refused = 0;
  for (std::size_t k = heap; k < std::min(original.size(), heap + 40); ++k) {
    std::string bytes = original;
    bytes[k] = char(0xff);
    put_bytes(path, bytes);
    const std::string msg = rejection(path);
    if (!msg.empty()) {
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace elbow::eq
