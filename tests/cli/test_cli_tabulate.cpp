// `elbow tabulate` end to end on a coarse mesh: SIGKILL mid-run then --resume gives the
// uninterrupted table bit for bit; 2 MPI ranks give the threaded table bit for bit; a
// leftover checkpoint is refused with exit 2 and one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "equilibrium/table_file.hpp"
#include "tabulate/checkpoint.hpp"
#include "tabulate/tabulator.hpp"
#include "tests/coarse_model_text.hpp"
#include "model/validate_model.hpp"

namespace fs = std::filesystem;

namespace {

constexpr const char* kTheta = "60:75:5";
constexpr const char* kAlpha = "0:0.2:0.1";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int code;
  std::string err;
};

CliRun run_shell(const std::string& cmd, const fs::path& dir) {
  const std::string err = (dir / "stderr.txt").string();
  const int status = std::system((cmd + " >/dev/null 2>'" + err + "'").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(err)};
}

template <typename M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * std::size_t(a.size())) == 0;
}

void expect_identical_tables(const std::string& a_path, const std::string& b_path) {
  const auto a = elbow::eq::read_table(a_path), b = elbow::eq::read_table(b_path);
  EXPECT_EQ(a.theta_deg, b.theta_deg);
  EXPECT_EQ(a.model_sha256, b.model_sha256);
  for (auto [x, y] : {std::pair{&a.biceps, &b.biceps}, std::pair{&a.triceps, &b.triceps}}) {
    EXPECT_TRUE(same_bits(x->force_N, y->force_N));
    EXPECT_TRUE(same_bits(x->converged, y->converged));
    EXPECT_TRUE(same_bits(x->reaction_N, y->reaction_N));
    EXPECT_TRUE(same_bits(x->hinge_moment_Nmm, y->hinge_moment_Nmm));
    EXPECT_TRUE(same_bits(x->residual_norm, y->residual_norm));
    EXPECT_TRUE(same_bits(x->newton_iterations, y->newton_iterations));
    EXPECT_TRUE(same_bits(x->contact_force_N, y->contact_force_N));
  }
  EXPECT_EQ(a.lever_arms.biceps_mm, b.lever_arms.biceps_mm);
}

// One coarse model and one uninterrupted 2-thread table, shared by the tests of this file.
class TabulateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("elbow_tab_cli_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    model_ = new std::string((*dir_ / "coarse.toml").string());
    const std::string text = slurp(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml");
    std::ofstream(*model_) << elbow::testing::coarse_model_text(text);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete model_;
    delete reference_;
    reference_ = nullptr;
  }

  // The uninterrupted 2-thread table, made on first use (each test runs in its own process).
  static const std::string& reference() {
    if (!reference_) {
      reference_ = new std::string((*dir_ / "reference.h5").string());
      const CliRun r = run_shell(command(*reference_) + " --threads 2", *dir_);
      EXPECT_EQ(r.code, 0) << r.err;
    }
    return *reference_;
  }

  static std::string command(const std::string& out) {
    return std::string("'") + ELBOW_BIN + "' tabulate --model '" + *model_ + "' --out '" + out + "' --theta " + kTheta +
           " --alpha " + kAlpha;
  }

  static fs::path* dir_;
  static std::string* model_;
  static std::string* reference_;
};

fs::path* TabulateCli::dir_ = nullptr;
std::string* TabulateCli::model_ = nullptr;
std::string* TabulateCli::reference_ = nullptr;

}  // namespace

TEST_F(TabulateCli, SigkillThenResumeEqualsUninterruptedRun) {
  const std::string out = (*dir_ / "killed.h5").string();
  const std::string ckpt = out + ".ckpt";
  elbow::model::TabulationJob job;
  job.model = elbow::model::load_model_config(*model_);
  job.theta_deg = elbow::model::parse_axis(kTheta, "theta");
  job.alpha = elbow::model::parse_axis(kAlpha, "alpha");

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(ELBOW_BIN, ELBOW_BIN, "tabulate", "--model", model_->c_str(), "--out", out.c_str(), "--theta", kTheta,
            "--alpha", kAlpha, "--threads", "1", "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Kill as soon as at least one column is on disk.
  std::size_t columns_on_disk = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(ckpt)) {
      try {
        columns_on_disk = elbow::model::read_checkpoint(ckpt, job.checkpoint_header()).records.size();
      } catch (const std::exception&) {
        columns_on_disk = 0;  // header not written yet
      }
    }
    if (columns_on_disk >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  ASSERT_GE(columns_on_disk, 1u);
  EXPECT_FALSE(fs::exists(out)) << "a killed run must not leave a table";

  // Without --resume the leftover checkpoint is refused: exit 2, one line.
  const CliRun refused = run_shell(command(out), *dir_);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--resume"), std::string::npos) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;

  const CliRun resumed = run_shell(command(out) + " --resume --threads 2", *dir_);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(resumed.err, m, std::regex(R"(\((\d+) from the checkpoint\))"))) << resumed.err;
  EXPECT_GE(std::stoul(m[1]), 3u * columns_on_disk);
  EXPECT_FALSE(fs::exists(ckpt));
  expect_identical_tables(out, reference());
}

TEST_F(TabulateCli, ForeignCheckpointIsRefusedOnResume) {
  const std::string out = (*dir_ / "foreign.h5").string();
  { elbow::model::CheckpointWriter::create(out + ".ckpt", "elbow tabulate checkpoint 1\nmodel_sha256 = 00\n"); }
  const CliRun r = run_shell(command(out) + " --resume", *dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("another tabulation"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TabulateCli, TwoMpiRanksEqualTheThreadedRun) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string out = (*dir_ / "mpi.h5").string();
  const CliRun r = run_shell("mpirun --oversubscribe -np 2 " + command(out) + " --threads 1", *dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("2 ranks"), std::string::npos) << r.err;
  expect_identical_tables(out, reference());
  EXPECT_FALSE(fs::exists(out + ".ckpt"));
}
