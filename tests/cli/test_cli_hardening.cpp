// The real `elbow` binary against hostile input: empty and out-of-range values, files that
// are not what they claim, outputs that are not ours. Every refusal is exit 2 with one line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "tests/coarse_model_text.hpp"
#include "tests/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using elbow::cli_test::expect_bad_input;
using elbow::cli_test::run_elbow;
using elbow::cli_test::slurp;

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_cli_hard_");
  return dir.file(name);
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = scratch(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string paper_csv() { return std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv"; }

const std::string& table() {
  static const std::string path = [] {
    const std::string p = scratch("paper.h5");
    const auto r = run_elbow("import-table --csv " + paper_csv() + " --out " + p);
    EXPECT_EQ(r.code, 0) << r.err;
    return p;
  }();
  return path;
}

std::string forward(const std::string& extra) {
  return "solve forward --table " + table() + " --alpha-b 0.5 --alpha-t 0 --force 10 --no-live-fallback " + extra;
}

TEST(CliHardening, EmptyValuesAreRefused) {
  expect_bad_input("solve forward --table " + table() + " --alpha-b '' --alpha-t 0 --force 10");
  expect_bad_input("solve forward --table " + table() + " --alpha-b 0.5 --alpha-t '' --force 10");
  expect_bad_input("solve forward --table " + table() + " --alpha-b 0.5 --alpha-t 0 --force ''");
  expect_bad_input("solve forward --table '' --alpha-b 0.5 --alpha-t 0 --force 10");
  expect_bad_input(forward("--theta0 ''"));
  expect_bad_input(forward("--tol ''"));
  expect_bad_input("tabulate --out " + scratch("empty.h5") + " --theta ''");
  const auto r = run_elbow(forward("--alpha-b ''"));
  EXPECT_NE(r.err.find("empty value"), std::string::npos) << r.err;
}

TEST(CliHardening, FlagsTakeNoValue) {
  expect_bad_input(forward("--json=2"));
  EXPECT_EQ(run_elbow(forward("--json")).code, 0);
}

TEST(CliHardening, ToleranceOutsideItsRangeIsRefused) {
  for (const char* tol : {"1e308", "1001", "0", "-1", "inf", "nan"}) expect_bad_input(forward(std::string("--tol ") + tol));
  EXPECT_EQ(run_elbow(forward("--tol 1e-3")).code, 0);
}

TEST(CliHardening, ThreadCountsBelowOneAreRefused) {
  expect_bad_input("tabulate --out " + scratch("t.h5") + " --threads -1");
  expect_bad_input("tabulate --out " + scratch("t.h5") + " --threads 0");
}

TEST(CliHardening, GridsOverTheCapAreRefusedBeforeAnySolve) {
  const auto r = run_elbow("tabulate --quiet --out " + scratch("grid.h5") + " --theta 10:150:0.01 --alpha 0:1:0.5");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("more than the cap of 2001"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(scratch("grid.h5.ckpt")));
}

TEST(CliHardening, ModelFilesMustBeSmallRegularFiles) {
  const std::string dir = scratch("model_dir");
  fs::create_directories(dir);
  expect_bad_input(forward("--model " + dir));
  expect_bad_input("tabulate --quiet --out " + scratch("m.h5") + " --model " + dir);
  expect_bad_input("tabulate --quiet --out " + scratch("m.h5") + " --model /dev/zero");
  const std::string big = write_file("big.toml", std::string(std::size_t(1) << 20, '#') + "\n");
  const auto r = run_elbow("tabulate --quiet --out " + scratch("m.h5") + " --model " + big);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("larger than 1 MB"), std::string::npos) << r.err;
}

TEST(CliHardening, MeshesOverTheElementCapAreRefused) {
  const std::string text = slurp(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml");
  const std::string fine = elbow::testing::with_cells(text, "15, 15, 64", "2, 2, 2, 54, 2, 2");
  const std::string model = write_file("fine.toml", fine);
  const auto r = run_elbow("tabulate --quiet --out " + scratch("fine.h5") + " --model " + model);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("more than 2048 elements per muscle"), std::string::npos) << r.err;
}

TEST(CliHardening, MaterialOutsideItsStretchDomainIsRefused) {
  expect_bad_input("material --muscle biceps --stretch 1e8");
  expect_bad_input("material --muscle biceps --stretch 0.6:1e8:1e7");
}

TEST(CliHardening, BatchCsvColumns) {
  const std::string dup = write_file("dup.csv", "alpha_b,alpha_t,force_N,alpha_b\n0.5,0,10,0.9\n");
  const auto r = run_elbow("solve forward --table " + table() + " --no-live-fallback --batch " + dup);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("\"alpha_b\" appears twice"), std::string::npos) << r.err;
  const std::string bom = write_file("bom.csv", "\xEF\xBB\xBF" "alpha_b,alpha_t,force_N\n0.5,0,10\n");
  const auto b = run_elbow("solve forward --table " + table() + " --no-live-fallback --batch " + bom);
  EXPECT_EQ(b.code, 0) << b.err;
}

// The paper's CSV with every angle scaled: a table over 0–1400° must never be written.
TEST(CliHardening, ImportRefusesATableOutsideTheDomain) {
  std::istringstream in(slurp(paper_csv()));
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    std::stringstream fields(line);
    std::string muscle, alpha, theta, force;
    if (line.empty() || line[0] == '#' || line.rfind("muscle", 0) == 0) {
      out << line << "\n";
      continue;
    }
    std::getline(fields, muscle, ',');
    std::getline(fields, alpha, ',');
    std::getline(fields, theta, ',');
    std::getline(fields, force, ',');
    out << muscle << "," << alpha << "," << std::stod(theta) * 10.0 << "," << force << "\n";
  }
  const std::string csv = write_file("scaled.csv", out.str());
  const std::string h5 = scratch("scaled.h5");
  expect_bad_input("import-table --csv " + csv + " --out " + h5);
  EXPECT_FALSE(fs::exists(h5));
}

TEST(CliHardening, OutputsThatAreNotOursAreNeverReplaced) {
  const std::string target = write_file("precious.txt", "keep me");
  const std::string link = scratch("link.h5");
  fs::create_symlink(target, link);
  expect_bad_input("import-table --csv " + paper_csv() + " --out " + link);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(target), "keep me");
  const std::string dir = scratch("out_dir.h5");
  fs::create_directories(dir);
  expect_bad_input("import-table --csv " + paper_csv() + " --out " + dir);
  expect_bad_input("tabulate --quiet --out " + dir);
  EXPECT_TRUE(fs::is_directory(dir));
}

TEST(CliHardening, ACheckpointPathThatIsADirectoryIsRefused) {
  const std::string out = scratch("ckdir.h5");
  fs::create_directories(out + ".ckpt");
  const auto r = run_elbow("tabulate --quiet --out " + out + " --theta 60,70 --alpha 0,1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(out + ".ckpt: exists and is not a regular file"), std::string::npos) << r.err;
}

TEST(CliHardening, ATableWithAFlippedDataBitIsRefused) {
  const std::string path = scratch("flipped.h5");
  fs::copy_file(table(), path, fs::copy_options::overwrite_existing);
  std::string bytes = slurp(path);
  // 426.648 N, the paper's B(70°, 0.8), as stored: one bit of it flipped.
  const double value = 426.648;
  const auto at = bytes.find(std::string(reinterpret_cast<const char*>(&value), sizeof value));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 3] = char(bytes[at + 3] ^ 0x04);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const auto r = run_elbow("solve forward --table " + path + " --alpha-b 0.5 --alpha-t 0 --force 10 --no-live-fallback");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("checksum mismatch"), std::string::npos) << r.err;
}

}  // namespace
