// `elbow solve forward|inverse --batch` output forms: JSON lines (the single query's --json
// keys and values), --csv (every number exact), the default text, --out (replaced only when
// complete), and a batch large enough to be split over threads answering in row order.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "tests/scratch_dir.hpp"

namespace {

using elbow::cli_test::CliRun;
using elbow::cli_test::run_elbow;
using elbow::cli_test::slurp;
using nlohmann::json;

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_cli_batch_");
  return dir.file(name);
}

std::string write_file(const std::string& name, const std::string& text) {
  return elbow::cli_test::write_text(scratch(name), text);
}

const std::string& table() {
  static const std::string path = elbow::cli_test::import_paper_table(scratch("paper.h5"));
  return path;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) v.push_back(line);
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  return f;
}

double exact(const std::string& text) {
  double x = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), x);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == text.data() + text.size()) << text;
  return x;
}

// Each JSON line is what the single query answers with --json, but for its wall time.
TEST(CliBatch, JsonLinesAreTheSingleQuerysJson) {
  const std::string in = write_file("q.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n0.32,0.29,44\n");
  const CliRun batch = run_elbow("solve forward --table " + table() + " --batch " + in + " --json");
  ASSERT_EQ(batch.code, 0) << batch.err;
  const auto lines = lines_of(batch.out);
  ASSERT_EQ(lines.size(), 2u);
  const char* singles[] = {"--alpha-b 0.8858 --alpha-t 0.29 --force 44", "--alpha-b 0.32 --alpha-t 0.29 --force 44"};
  for (std::size_t i = 0; i < 2; ++i) {
    const CliRun one = run_elbow("solve forward --table " + table() + " " + singles[i] + " --json");
    ASSERT_EQ(one.code, 0) << one.err;
    json a = json::parse(lines[i]), b = json::parse(one.out);
    a.erase("wall_s");
    b.erase("wall_s");
    EXPECT_EQ(a, b);
    EXPECT_EQ(a.dump(), b.dump());  // every double the same, bit for bit
    EXPECT_EQ(a["source"], "table");
  }
}

TEST(CliBatch, CsvIsExactAndAgreesWithJson) {
  const std::string in = write_file("q.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n0.65,0.29,44\n");
  const CliRun csv = run_elbow("solve forward --table " + table() + " --batch " + in + " --csv");
  const CliRun js = run_elbow("solve forward --table " + table() + " --batch " + in + " --json");
  ASSERT_EQ(csv.code, 0) << csv.err;
  const auto rows = lines_of(csv.out), objs = lines_of(js.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0],
            "theta_deg,alpha_b,alpha_t,force_N,moment_Nmm,iterations,converged,trusted,biceps_force_N,triceps_force_N,"
            "error_estimate,source,fe_solves");
  const auto header = split(rows[0]);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto f = split(rows[i]);
    ASSERT_EQ(f.size(), header.size()) << rows[i];
    const json j = json::parse(objs[i - 1]);
    for (const char* key : {"theta_deg", "alpha_b", "alpha_t", "force_N", "moment_Nmm", "biceps_force_N",
                            "triceps_force_N", "error_estimate"}) {
      const auto col = std::find(header.begin(), header.end(), key) - header.begin();
      EXPECT_EQ(std::bit_cast<std::uint64_t>(exact(f[col])), std::bit_cast<std::uint64_t>(j[key].get<double>())) << key;
    }
    EXPECT_EQ(f[5], std::to_string(j["iterations"].get<int>()));
    EXPECT_EQ(f[6], "1");
    EXPECT_EQ(f[11], "table");
    EXPECT_EQ(f[12], "0");
  }
  // --csv is a batch form: not with --json, not without --batch.
  EXPECT_EQ(run_elbow("solve forward --table " + table() + " --batch " + in + " --csv --json").code, 2);
  EXPECT_EQ(run_elbow("solve forward --table " + table() + " --alpha-b 0.5 --alpha-t 0.3 --force 9 --csv").code, 2);
}

TEST(CliBatch, DefaultTextKeepsItsNineDigits) {
  const std::string in = write_file("q.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n");
  const CliRun r = run_elbow("solve forward --table " + table() + " --batch " + in);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines_of(r.out);
  ASSERT_EQ(rows.size(), 2u);
  const auto f = split(rows[1]);
  ASSERT_EQ(f.size(), 13u);
  EXPECT_LE(f[0].size(), 11u);  // %.9g
  EXPECT_NE(f[4].find('e'), std::string::npos);  // M in %.6e
}

TEST(CliBatch, OutFileIsWrittenWholeOrNotAtAll) {
  const std::string in = write_file("q.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n1.5,0.29,44\n");
  const std::string out = scratch("answers.jsonl");
  std::ofstream(out) << "old\n";
  const CliRun r = run_elbow("solve forward --table " + table() + " --batch " + in + " --json --out " + out);
  EXPECT_EQ(r.code, 2);  // one bad row: still every line written, the exit code says so
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto lines = lines_of(slurp(out));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(json::parse(lines[0])["converged"].get<bool>());
  EXPECT_EQ(json::parse(lines[1])["row"], 2);
  // Unreadable input: the old file stays.
  std::ofstream(out) << "old\n";
  const std::string broken = write_file("broken.csv", "alpha_b,alpha_t\n0.5,0.3\n");
  EXPECT_EQ(run_elbow("solve forward --table " + table() + " --batch " + broken + " --json --out " + out).code, 2);
  EXPECT_EQ(slurp(out), "old\n");
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  // A directory is never replaced.
  EXPECT_EQ(run_elbow("solve forward --table " + table() + " --batch " + in + " --out " + scratch("")).code, 2);
}

// 40 000 rows: split over the threads, yet every line in row order and the failures counted.
TEST(CliBatch, LargeBatchAnswersInRowOrder) {
  std::string text = "alpha_b,alpha_t,force_N\n";
  const int n = 40000;
  for (int i = 0; i < n; ++i)
    text += i == 31000 ? "2,0.3,10\n" : std::to_string(0.05 + 0.9 * (i % 37) / 36.0) + "," +
                                            std::to_string(0.1 + 0.8 * (i % 11) / 10.0) + "," + std::to_string(i % 50) + "\n";
  const std::string in = write_file("large.csv", text);
  const std::string out = scratch("large.csv.out");
  const CliRun r = run_elbow("solve forward --table " + table() + " --batch " + in + " --csv --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("1 of 40000 batch queries had bad input"), std::string::npos) << r.err;
  const auto rows = lines_of(slurp(out));
  ASSERT_EQ(rows.size(), std::size_t(n) + 1);
  for (int i = 0; i < n; i += 997) {
    if (i == 31000 || rows[std::size_t(i) + 1][0] == '#') continue;  // a query without equilibrium
    const auto f = split(rows[std::size_t(i) + 1]);
    ASSERT_GE(f.size(), 4u) << rows[std::size_t(i) + 1];
    EXPECT_EQ(exact(f[3]), double(i % 50)) << i;
  }
  EXPECT_EQ(rows[31001].rfind("# row 31001: ", 0), 0u) << rows[31001];
}

}  // namespace
