#pragma once
// Runs the real `elbow` binary (ELBOW_BIN) and captures exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace elbow::cli_test {

struct CliRun {
  int code;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Arguments are passed through the shell; every test argument is a plain token.
inline CliRun run_elbow(const std::string& args) {
  static int counter = 0;
  const std::string base =
      ::testing::TempDir() + "elbow_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = std::string("'") + ELBOW_BIN + "' " + args + " >'" + base + ".out' 2>'" + base + ".err'";
  const int status = std::system(cmd.c_str());
  CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(base + ".out"), slurp(base + ".err")};
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

// A test's input file: text written to path, which is returned.
inline std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// The paper's force tables (tests/data) imported as a table at path, which is returned.
inline std::string import_paper_table(const std::string& path) {
  const CliRun r = run_elbow("import-table --csv " + std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv --out " + path);
  EXPECT_EQ(r.code, 0) << r.err;
  return path;
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

// The bad-input contract of every command: exit 2, one line on stderr, nothing on stdout.
inline void expect_bad_input(const std::string& args) {
  const CliRun r = run_elbow(args);
  EXPECT_EQ(r.code, 2) << args;
  EXPECT_EQ(count_lines(r.err), 1) << args << "\n" << r.err;
  EXPECT_EQ(r.err.rfind("elbow: error: ", 0), 0u) << args << "\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << args << "\n" << r.out;
}

}  // namespace elbow::cli_test
