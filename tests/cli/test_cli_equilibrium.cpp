// The real `elbow` binary: import-table and every `solve` scenario, JSON keys, exit codes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "tests/scratch_dir.hpp"

namespace {

using nlohmann::json;

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_cli_eq_");
  return dir.file(name);
}

struct CmdResult {
  int code;
  std::string out;
  std::string err;
};

CmdResult run(const std::string& args) {
  const elbow::cli_test::CliRun r = elbow::cli_test::run_elbow(args);
  return {r.code, r.out, r.err};
}

std::string write_file(const std::string& name, const std::string& text) {
  return elbow::cli_test::write_text(scratch(name), text);
}

const std::string& table() {
  static const std::string path = elbow::cli_test::import_paper_table(scratch("paper.h5"));
  return path;
}

std::vector<json> json_lines(const std::string& out) {
  std::vector<json> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(json::parse(line));
  return v;
}

TEST(CliEquilibrium, ForwardJsonHasTheIssueKeys) {
  const CmdResult r = run("solve forward --table " + table() + " --alpha-b 0.8858 --alpha-t 0.29 --force 44 --json --history");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  for (const char* k : {"theta_deg", "alpha_b", "alpha_t", "force_N", "moment_Nmm", "iterations", "converged", "trusted",
                        "source", "biceps_force_N", "triceps_force_N", "error_estimate", "history"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_NEAR(j["theta_deg"].get<double>(), 57.469, 0.02);
  EXPECT_LE(std::abs(j["moment_Nmm"].get<double>()), 1e-5);
  EXPECT_EQ(j["source"], "table");
  EXPECT_EQ(j["method"], "newton");
  EXPECT_TRUE(j["trusted"].get<bool>());
  EXPECT_EQ(j["history"].size(), j["iterations"].get<std::size_t>());
}

TEST(CliEquilibrium, InverseStateAndInterp) {
  const CmdResult s = run("solve state --table " + table() + " --theta 70 --alpha-b 0.8858 --alpha-t 0.29 --json");
  ASSERT_EQ(s.code, 0);
  const double F = json::parse(s.out)["force_N"].get<double>();
  EXPECT_NEAR(F, 22.0, 0.05);
  char f[64];
  std::snprintf(f, sizeof f, "%.17g", F);
  const CmdResult i = run("solve inverse --muscle triceps --table " + table() + " --theta 70 --alpha-b 0.8858 --force " + f +
                    " --alpha1 0.2 --method secant --json");
  ASSERT_EQ(i.code, 0) << i.out;
  const json ji = json::parse(i.out);
  EXPECT_NEAR(ji["alpha"].get<double>(), 0.29, 1e-6);
  EXPECT_EQ(ji["muscle"], "triceps");
  const CmdResult k = run("solve forward --table " + table() + " --alpha-b 0.8858 --alpha-t 0.29 --force 44 --method interp --json");
  ASSERT_EQ(k.code, 0);
  const json jk = json::parse(k.out);
  ASSERT_EQ(jk["roots"].size(), 1u);
  EXPECT_TRUE(jk["roots"][0]["stable"].get<bool>());
}

TEST(CliEquilibrium, SeriesReproducesTable5) {
  const std::string in = write_file("t5.csv", "t,alpha_b,alpha_t,force_N\n1,0.8858,0.29,44\n2,0.32,0.29,44\n3,0.65,0.29,44\n");
  const CmdResult r = run("solve series --table " + table() + " --input " + in + " --method secant --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 3u);
  const double paper[] = {57.469, 38.273, 50.097};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(lines[static_cast<std::size_t>(k)]["theta_deg"].get<double>(), paper[k], 0.02);
  const CmdResult c = run("solve series --table " + table() + " --input " + in);
  ASSERT_EQ(c.code, 0);
  EXPECT_EQ(c.out.rfind("t,theta_deg,", 0), 0u) << c.out;
  // t is printed at full precision, not std::to_string's six decimals.
  const std::string fine = write_file("t_fine.csv", "t,alpha_b,alpha_t,force_N\n1.5e-07,0.8858,0.29,44\n");
  const CmdResult f = run("solve series --table " + table() + " --input " + fine);
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_NE(f.out.find("\n1.5e-07,57.47"), std::string::npos) << f.out;
}

TEST(CliEquilibrium, BatchOneLinePerQuery) {
  const std::string in = write_file("batch.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n0.32,0.29,44\n0.65,0.29,44\n");
  const CmdResult r = run("solve forward --table " + table() + " --batch " + in + " --json");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_lines(r.out).size(), 3u);
  const std::string inv = write_file("inv.csv", "theta_deg,alpha_b,force_N\n70,0.8858,22\n65,0.8858,22\n");
  const CmdResult ri = run("solve inverse --muscle triceps --table " + table() + " --batch " + inv + " --json");
  ASSERT_EQ(ri.code, 0);
  EXPECT_EQ(json_lines(ri.out).size(), 2u);
  // One bad row: the other rows are still answered, the exit code says bad input.
  const std::string bad = write_file("bad.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n1.5,0.29,44\n");
  const CmdResult rb = run("solve forward --table " + table() + " --batch " + bad + " --json");
  EXPECT_EQ(rb.code, 2);
  const auto lines = json_lines(rb.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0]["converged"].get<bool>());
  EXPECT_FALSE(lines[1]["converged"].get<bool>());
  EXPECT_TRUE(lines[1].contains("error"));
  EXPECT_FALSE(lines[1].contains("theta_deg"));
}

TEST(CliEquilibrium, ExitCodes) {
  const std::string base = "solve forward --table " + table() + " --alpha-t 0.29 --force 44 --alpha-b ";
  EXPECT_EQ(run(base + "0.8858").code, 0);
  EXPECT_EQ(run(base + "1.7").code, 2);                      // activation outside [0, 1]
  EXPECT_EQ(run(base + "0.8858 --method bisect").code, 2);   // unknown method
  EXPECT_EQ(run("solve forward --table " + scratch("nope.h5") + " --alpha-b 0.5 --alpha-t 0.29 --force 44").code, 2);
  EXPECT_EQ(run("solve forward --table " + table() + " --alpha-b 0.5").code, 2);  // missing inputs
  EXPECT_EQ(run("import-table --csv " + write_file("empty.csv", "") + " --out " + scratch("x.h5")).code, 2);
  // No equilibrium in [10°, 150°]: exit 3, and nothing on stdout that looks like a result.
  const CmdResult nc = run("solve forward --table " + table() + " --alpha-b 0 --alpha-t 1 --force -2000 --json");
  EXPECT_EQ(nc.code, 3);
  EXPECT_TRUE(nc.out.empty()) << nc.out;
  // A model file that is not the table's model: untrusted → exit 3, or trusted=false if allowed.
  const std::string other = write_file("other_model.txt", "not the model");
  EXPECT_EQ(run(base + "0.8858 --model " + other).code, 3);
  const CmdResult u = run(base + "0.8858 --model " + other + " --allow-untrusted --json");
  ASSERT_EQ(u.code, 0);
  EXPECT_FALSE(json::parse(u.out)["trusted"].get<bool>());
  EXPECT_EQ(run(base + "0.8858 --model " + std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv").code, 0);
}

// Exit 2, nothing on stdout, and exactly one line on stderr that mentions `what`.
void expect_bad_input(const CmdResult& r, const std::string& what) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST(CliEquilibrium, EveryBadInputClassIsOneLineAndExitTwo) {
  const std::string t = " --table " + table();
  expect_bad_input(run("solve forward" + t + " --alpha-b 0.8858 --alpha-t 0.29 --force 44 --theta0 5"),
                   "theta0 = 5 deg is outside [10, 150]");
  expect_bad_input(run("solve inverse --muscle triceps" + t + " --theta 160 --alpha-b 0.8858 --force 22"),
                   "theta = 160 deg is outside [10, 150]");
  expect_bad_input(run("solve state" + t + " --theta 70 --alpha-b 1.2 --alpha-t 0.29"), "alpha_b = 1.2 is outside [0, 1]");
  expect_bad_input(run("solve forward" + t + " --alpha-b 0.8858 --alpha-t 0.29 --force nan"), "force_N = nan");
  expect_bad_input(run("solve forward" + t + " --alpha-b nan --alpha-t 0.29 --force 44"), "alpha_b = nan");
  expect_bad_input(run("solve forward" + t + " --alpha-b 0.8858 --alpha-t 0.29 --force 44 --frobnicate"),
                   "--frobnicate");
  expect_bad_input(run("solve inverse --muscle deltoid" + t + " --theta 70 --alpha-b 0.8 --force 22"), "deltoid");
  // inverse: the solved muscle's own activation, or single-query flags with --batch.
  expect_bad_input(run("solve inverse --muscle biceps" + t + " --theta 70 --alpha-b 0.5 --alpha-t 0.29 --force 22"),
                   "--alpha-b is what --muscle biceps solves for");
  const std::string inv = write_file("inv_excl.csv", "theta_deg,alpha_b,force_N\n70,0.8858,22\n");
  expect_bad_input(run("solve inverse --muscle triceps" + t + " --batch " + inv + " --theta 70"), "excludes");
  expect_bad_input(run("solve forward --table " + scratch("nope.h5") + " --alpha-b 0.5 --alpha-t 0.29 --force 44"),
                   "no such file");
  // Foreign HDF5 files: another schema, and one without a schema attribute at all.
  elbow::eq::ForceTable foreign = elbow::eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv");
  foreign.schema = "someone-elses-table";
  elbow::eq::TableWriteOptions o;
  o.validate = false;
  const std::string other = scratch("foreign.h5");
  elbow::eq::write_table(other, foreign, o);
  expect_bad_input(run("solve state --table " + other + " --theta 70 --alpha-b 0.8 --alpha-t 0.29"),
                   "schema is \"someone-elses-table\"");
  o.omit_attributes = {"/@schema"};
  const std::string unmarked = scratch("unmarked.h5");
  elbow::eq::write_table(unmarked, foreign, o);
  expect_bad_input(run("solve state --table " + unmarked + " --theta 70 --alpha-b 0.8 --alpha-t 0.29"),
                   "missing attribute /@schema");
  const std::string text = write_file("text.h5", "not hdf5\n");
  expect_bad_input(run("solve state --table " + text + " --theta 70 --alpha-b 0.8 --alpha-t 0.29"), "not an HDF5 file");
}

TEST(CliEquilibrium, MalformedBatchRowsAreBadInput) {
  // A row with the wrong number of fields: the whole file is refused, naming file and line.
  const std::string short_row = write_file("short.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n0.5,0.29\n");
  expect_bad_input(run("solve forward --table " + table() + " --batch " + short_row), short_row + ":3: has 2 fields");
  // A missing column in the header.
  const std::string no_col = write_file("nocol.csv", "alpha_b,force_N\n0.8858,44\n");
  expect_bad_input(run("solve forward --table " + table() + " --batch " + no_col), "missing column \"alpha_t\"");
  // A non-numeric field: that row fails, the others are answered, exit 2.
  const std::string word = write_file("word.csv", "alpha_b,alpha_t,force_N\n0.8858,0.29,44\nlots,0.29,44\n");
  const CmdResult r = run("solve forward --table " + table() + " --batch " + word + " --json");
  EXPECT_EQ(r.code, 2);
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0]["converged"].get<bool>());
  EXPECT_NE(lines[1]["error"].get<std::string>().find("\"lots\" is not a number"), std::string::npos) << lines[1];
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  // The series input is refused whole on a bad row, before anything is printed.
  const std::string series = write_file("series_bad.csv", "t,alpha_b,alpha_t,force_N\n1,0.8858,0.29,44\n2,x,0.29,44\n");
  expect_bad_input(run("solve series --table " + table() + " --input " + series), "\"x\" is not a number");
}

}  // namespace
