// Outputs never replace what is not a regular file, and clean up after killed writers.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "equilibrium/output_file.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

namespace fs = std::filesystem;
using testing::paper_table;
using testing::scratch;

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expect_refused(const std::string& path, const std::string& problem) {
  try {
    write_table(path, paper_table());
    ADD_FAILURE() << "write_table replaced " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(problem), std::string::npos) << msg;
  }
}

TEST(OutputFile, ASymlinkAtTheOutputIsRefusedAndItsTargetKept) {
  const std::string target = scratch("link_target.txt"), link = scratch("link.h5");
  std::ofstream(target) << "not ours";
  fs::remove(link);
  fs::create_symlink(target, link);
  expect_refused(link, "is a symbolic link");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(text_of(target), "not ours");
  fs::remove(link);
  fs::create_symlink(scratch("nowhere"), link);  // dangling: still not ours to replace
  expect_refused(link, "is a symbolic link");
}

TEST(OutputFile, ADirectoryFifoOrDeviceIsRefused) {
  const std::string dir = scratch("dir.h5");
  fs::create_directories(dir);
  expect_refused(dir, "is not a regular file");
  EXPECT_TRUE(fs::is_directory(dir));
  const std::string fifo = scratch("fifo.h5");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_refused(fifo, "is not a regular file");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_THROW(check_output_path("/dev/null"), InputError);
  EXPECT_THROW(check_output_path(scratch("no_such_dir/out.h5")), InputError);
  EXPECT_NO_THROW(check_output_path(scratch("fresh.h5")));
}

// A pid no process has now.
long dead_pid() {
  for (long pid = 4194303; pid > 1000; --pid)
    if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) return pid;
  return -1;
}

TEST(OutputFile, StaleTemporariesOfTheSameOutputAreRemoved) {
  const std::string out = scratch("stale.h5");
  const long dead = dead_pid();
  ASSERT_GT(dead, 0);
  const std::string stale = out + ".tmp-" + std::to_string(dead);
  const std::string live = out + ".tmp-" + std::to_string(::getppid());  // a writer still running
  const std::string other = scratch("other.h5") + ".tmp-" + std::to_string(dead);
  const std::string foreign = out + ".tmp-notapid";
  for (const auto& p : {stale, live, other, foreign}) std::ofstream(p) << "x";
  write_table(out, paper_table());
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(foreign));
  EXPECT_NO_THROW(read_table(out));
  for (const auto& p : {live, other, foreign}) fs::remove(p);  // the scratch directory is shared
}

TEST(OutputFile, CommitReplacesARegularFileAtomically) {
  const std::string out = scratch("commit.txt");
  std::ofstream(out) << "old";
  const std::string tmp = temporary_path(out);
  std::ofstream(tmp) << "new";
  commit_temporary(tmp, out);
  EXPECT_EQ(text_of(out), "new");
  EXPECT_FALSE(fs::exists(tmp));
}

}  // namespace
}  // namespace elbow::eq
