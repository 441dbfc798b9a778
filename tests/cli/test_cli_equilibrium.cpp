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

namespace {

using nlohmann::json;

struct CmdResult {
  int code;
  std::string out;
};

CmdResult run(const std::string& args) {
  const elbow::cli_test::CliRun r = elbow::cli_test::run_elbow(args);
  return {r.code, r.out};
}

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("elbow_cli_eq_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = scratch(name);
  std::ofstream(path) << text;
  return path;
}

const std::string& table() {
  static const std::string path = [] {
    const std::string p = scratch("paper.h5");
    const CmdResult r = run("import-table --csv " + std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv --out " + p);
    EXPECT_EQ(r.code, 0) << r.out;
    return p;
  }();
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

}  // namespace
