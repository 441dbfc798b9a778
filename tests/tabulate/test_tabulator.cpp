// The tabulator on a coarse mesh and a small grid: table entries equal individual column
// solves, 1 and 2 threads give bit-identical datasets, checkpoints survive a torn last
// record and refuse foreign jobs, --only-changed recomputes just the changed muscle.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <limits>
#include <regex>
#include <set>
#include <thread>

#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "tabulate/checkpoint.hpp"
#include "tabulate/column_solver.hpp"
#include "tabulate/model_changes.hpp"
#include "tabulate/tabulate_run.hpp"
#include "tabulate/tabulator.hpp"
#include "tests/coarse_model_text.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;
namespace fs = std::filesystem;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The shipped model on the coarse mesh of tests/coarse_model_text.hpp.
std::string coarse_model_text() { return elbow::testing::coarse_model_text(read_text(default_model_path())); }

class Tabulator : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("elbow_tab_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    model_ = (dir_ / "model.toml").string();
    std::ofstream(model_) << coarse_model_text();
  }
  void TearDown() override { fs::remove_all(dir_); }

  TabulateOptions options(const std::string& out, int threads) const {
    TabulateOptions o;
    o.model_path = model_;
    o.out_path = (dir_ / out).string();
    o.theta = "55:65:5";  // one segment per muscle, walked away from its θ_s (140° biceps, 10° triceps)
    o.alpha = "0:0.2:0.1";
    o.threads = threads;
    o.quiet = true;
    return o;
  }

  fs::path dir_;
  std::string model_;
};

template <typename M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * std::size_t(a.size())) == 0;
}

void expect_identical(const elbow::eq::MuscleTable& a, const elbow::eq::MuscleTable& b) {
  EXPECT_EQ(a.alpha, b.alpha);
  EXPECT_TRUE(same_bits(a.force_N, b.force_N));
  EXPECT_TRUE(same_bits(a.converged, b.converged));
  EXPECT_TRUE(same_bits(a.reaction_N, b.reaction_N));
  EXPECT_TRUE(same_bits(a.hinge_moment_Nmm, b.hinge_moment_Nmm));
  EXPECT_TRUE(same_bits(a.residual_norm, b.residual_norm));
  EXPECT_TRUE(same_bits(a.newton_iterations, b.newton_iterations));
  EXPECT_TRUE(same_bits(a.contact_force_N, b.contact_force_N));
  EXPECT_EQ(a.n_elements, b.n_elements);
  ASSERT_EQ(a.fibre_stretch.size(), b.fibre_stretch.size());
  EXPECT_EQ(std::memcmp(a.fibre_stretch.data(), b.fibre_stretch.data(), a.fibre_stretch.size() * sizeof(float)), 0);
  EXPECT_TRUE(same_bits(a.warm_state_node, b.warm_state_node));
  EXPECT_EQ(a.warm_state_size, b.warm_state_size);
  ASSERT_EQ(a.warm_state.size(), b.warm_state.size());
  EXPECT_EQ(std::memcmp(a.warm_state.data(), b.warm_state.data(), a.warm_state.size() * sizeof(float)), 0);
}

}  // namespace

TEST_F(Tabulator, TableMatchesIndividualSolvesAndThreadCountDoesNotChangeABit) {
  TabulateOptions one = options("one.h5", 1);
  one.fields = true;
  const TabulateSummary s1 = run_tabulation(one);
  EXPECT_EQ(s1.points, 2u * 3u * 3u);
  EXPECT_EQ(s1.non_converged, 0u);
  EXPECT_FALSE(fs::exists(checkpoint_path(one.out_path)));
  TabulateOptions two = options("two.h5", 2);
  two.fields = true;
  run_tabulation(two);

  const auto t1 = elbow::eq::read_table(one.out_path), t2 = elbow::eq::read_table(two.out_path);
  expect_identical(t1.biceps, t2.biceps);
  expect_identical(t1.triceps, t2.triceps);
  const LoadedModel model = load_model_config(model_);
  EXPECT_EQ(t1.model_sha256, model.sha256);
  EXPECT_EQ(t1.model_config, model.text);
  EXPECT_EQ(t1.lever_arms.source, "paper-polynomial");
  EXPECT_EQ(t1.biceps.n_elements, 3 * 2 * 8);  // tests/coarse_model_text.hpp

  // Each node equals an ordinary continuation θ_s, α = 0 → (θ, α₀) → (θ, α₁) → … (another path
  // than the tabulator's chain at α = 0.2 descending): the same equilibrium to solver precision.
  const std::vector<double> theta{55, 60, 65}, alpha{0, 0.1, 0.2};
  for (int m = 0; m < 2; ++m) {
    const auto& table = m == 0 ? t1.biceps : t1.triceps;
    for (std::size_t i = 0; i < theta.size(); ++i) {
      MuscleModel live(model.config, elbow::kMuscleNames[std::size_t(m)]);
      for (std::size_t j = 0; j < alpha.size(); ++j) {
        const MuscleState s = live.solve(theta[i], alpha[j]);
        ASSERT_TRUE(s.converged);
        EXPECT_EQ(table.converged(Eigen::Index(i), Eigen::Index(j)), 1);
        EXPECT_NEAR(table.force_N(Eigen::Index(i), Eigen::Index(j)), s.force_N, 1e-6 * s.force_N + 1e-9);
        EXPECT_NEAR(table.hinge_moment_Nmm(Eigen::Index(i), Eigen::Index(j)), s.hinge_moment_Nmm,
                    1e-6 * std::abs(s.hinge_moment_Nmm) + 1e-6);
        EXPECT_NEAR(table.reaction_N(Eigen::Index(i * 3 + j), 2), s.reaction_N[2], 1e-6 * s.force_N + 1e-9);
        EXPECT_NEAR(table.fibre_stretch[(i * 3 + j) * s.fibre_stretch.size() + 7], s.fibre_stretch[7], 1e-5);
      }
    }
  }

  // Warm-start states at the nodes nearest θ = 10°, 20°, … 150° (here every θ node) and α = 0,
  // 0.2, … 1 (here 0 and 0.2), each the contact solve's state there: a model restarted at it
  // re-converges on the table's force.
  const elbow::eq::RowMatrixXi32 nodes =
      (elbow::eq::RowMatrixXi32(6, 2) << 0, 0, 0, 2, 1, 0, 1, 2, 2, 0, 2, 2).finished();
  for (int m = 0; m < 2; ++m) {
    const auto& table = m == 0 ? t1.biceps : t1.triceps;
    ASSERT_TRUE(same_bits(table.warm_state_node, nodes)) << table.warm_state_node;
    MuscleModel restarted(model.config, elbow::kMuscleNames[std::size_t(m)]);
    ASSERT_EQ(std::size_t(table.warm_state_size), std::size_t(restarted.solver().state().size()));
    for (Eigen::Index k = 0; k < nodes.rows(); ++k) {
      const Eigen::Index i = nodes(k, 0), j = nodes(k, 1);
      const Eigen::VectorXd U = Eigen::Map<const Eigen::VectorXf>(
          table.warm_state.data() + std::size_t(k) * std::size_t(table.warm_state_size), table.warm_state_size)
                                    .cast<double>();
      ASSERT_TRUE(restarted.restart_at(U, theta[std::size_t(i)], alpha[std::size_t(j)]));
      const MuscleState s = restarted.solve(theta[std::size_t(i)], alpha[std::size_t(j)]);
      ASSERT_TRUE(s.converged);
      EXPECT_NEAR(s.force_N, table.force_N(i, j), 1e-7 * s.force_N + 1e-9) << m << " " << i << " " << j;
    }
  }
}

TEST_F(Tabulator, NoContactCompanionSolvesMatchDirectSolvesWithoutContact) {
  // The triceps wraps the humerus in flexion: at 150° contact changes its force.
  TabulateOptions o = options("nc.h5", 2);
  o.muscles = {"triceps"};
  o.theta = "140,150";
  o.alpha = "0,0.5";
  o.no_contact_fields = true;
  const TabulateSummary s = run_tabulation(o);
  EXPECT_EQ(s.non_converged, 0u);
  EXPECT_EQ(s.non_converged_no_contact, 0u);
  const auto t = elbow::eq::read_table(o.out_path);
  ASSERT_EQ(t.triceps.force_no_contact_N.rows(), 2);
  ASSERT_EQ(t.triceps.converged_no_contact.cols(), 2);
  EXPECT_TRUE(t.triceps.fibre_stretch.empty());  // --fields was not given
  ASSERT_EQ(t.triceps.fibre_stretch_no_contact.size(), std::size_t(2 * 2 * t.triceps.n_elements * 27));

  const LoadedModel model = load_model_config(model_);
  MuscleModel free(model.config, "triceps", false), touching(model.config, "triceps", true);
  const MuscleState a = free.solve(150.0, 0.5), b = touching.solve(150.0, 0.5);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_GT(b.contact_force_N, 1.0);
  EXPECT_EQ(t.triceps.converged_no_contact(1, 1), 1);
  EXPECT_NEAR(t.triceps.force_no_contact_N(1, 1), a.force_N, 1e-6 * a.force_N);
  EXPECT_NEAR(t.triceps.force_N(1, 1), b.force_N, 1e-6 * b.force_N);
  EXPECT_GT(std::abs(a.force_N - b.force_N), 1e-3 * b.force_N);  // the two solves really differ
  const std::size_t n = a.fibre_stretch.size();
  EXPECT_NEAR(t.triceps.fibre_stretch_no_contact[3 * n + 11], a.fibre_stretch[11], 1e-5);

  // A table without the companion solves cannot stand in for one with them.
  TabulateOptions plain = options("plain.h5", 2);
  plain.muscles = {"triceps"};
  plain.theta = o.theta;
  plain.alpha = o.alpha;
  run_tabulation(plain);
  TabulateOptions again = o;
  again.out_path = (dir_ / "again.h5").string();
  again.only_changed = true;
  again.from_path = plain.out_path;
  EXPECT_EQ(run_tabulation(again).columns_solved, 2u);
}

// Where the contact solution touches no bone, the companion without contact is that same
// state: its force and fibre stretch equal the contact ones bit for bit (a walk of its own ends
// within the solver's tolerance of it, or on a neighbouring equilibrium). Where contact is
// active the companion walks on by itself, and 1 and 2 threads still give the same bits.
TEST_F(Tabulator, CompanionTakesTheContactSolutionWhereItTouchesNoBone) {
  TabulateOptions o = options("companion.h5", 2);
  o.muscles = {"biceps"};
  o.theta = "60,70,130,140";
  o.alpha = "0,0.5,1";
  o.fields = true;
  o.no_contact_fields = true;
  const TabulateSummary s = run_tabulation(o);
  EXPECT_EQ(s.non_converged, 0u);
  EXPECT_EQ(s.non_converged_no_contact, 0u);
  const auto t = elbow::eq::read_table(o.out_path);
  const elbow::eq::MuscleTable& m = t.biceps;
  const std::size_t per_node = std::size_t(m.n_elements) * 27;
  int free_nodes = 0, touching = 0;
  for (Eigen::Index i = 0; i < m.force_N.rows(); ++i)
    for (Eigen::Index j = 0; j < m.force_N.cols(); ++j) {
      ASSERT_EQ(m.converged(i, j), 1);
      ASSERT_EQ(m.converged_no_contact(i, j), 1);
      if (m.contact_normal_integral_N(i, j) != 0.0) {
        ++touching;
        continue;
      }
      ++free_nodes;
      EXPECT_EQ(m.force_no_contact_N(i, j), m.force_N(i, j)) << t.theta_deg[std::size_t(i)] << " " << m.alpha[std::size_t(j)];
      const std::size_t at = std::size_t(i * m.force_N.cols() + j) * per_node;
      EXPECT_EQ(std::memcmp(&m.fibre_stretch[at], &m.fibre_stretch_no_contact[at], per_node * sizeof(float)), 0);
    }
  EXPECT_GT(free_nodes, 0);
  EXPECT_GT(touching, 0);  // the companion's own walk is exercised too

  TabulateOptions one = o;
  one.out_path = (dir_ / "companion_1.h5").string();
  one.threads = 1;
  run_tabulation(one);
  const auto u = elbow::eq::read_table(one.out_path);
  EXPECT_TRUE(same_bits(u.biceps.force_no_contact_N, m.force_no_contact_N));
  EXPECT_TRUE(same_bits(u.biceps.converged_no_contact, m.converged_no_contact));
  EXPECT_EQ(u.biceps.fibre_stretch_no_contact, m.fibre_stretch_no_contact);
}

// A resumed segment wants exactly its unemitted suffix and walks through the rest by chain
// steps only. With companions that take contact-free contact states on the way (chain nodes
// included), its columns are still those of the uninterrupted walk, bit for bit.
TEST_F(Tabulator, ResumedSegmentWithCompanionsGivesTheSameBits) {
  const LoadedModel model = load_model_config(model_);
  const Eigen::VectorXd reference = solve_reference_state(model.config, "biceps");
  const Eigen::VectorXd free_reference = solve_reference_state(model.config, "biceps", false);
  const std::vector<double> theta_axis{62.0, 64.0, 66.0, 68.0}, alpha{0.0, 0.1, 0.5, 1.0};
  const std::vector<int> indices{3, 2, 1, 0};  // away from the biceps' θ_s = 140°
  const auto run = [&](const std::vector<bool>& wanted) {
    ColumnSolver solver(model.config, 0, reference, &free_reference);
    ColumnOutputs o;
    o.no_contact = true;
    std::vector<ColumnResult> out;
    solver.solve_segment(indices, theta_axis, wanted, alpha, o, [&](ColumnResult c) { out.push_back(std::move(c)); });
    return out;
  };
  const std::vector<ColumnResult> whole = run({true, true, true, true});
  const std::vector<ColumnResult> resumed = run({false, false, true, true});
  ASSERT_EQ(whole.size(), 4u);
  ASSERT_EQ(resumed.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(encode_column(resumed[k]), encode_column(whole[k + 2])) << k;
  // The companion took the contact-free states of every column but the first, whose chain
  // step with contact fails on this coarse mesh: the contact walk reaches that column only by
  // its retries, after the companion has solved it on its own.
  EXPECT_EQ(whole[0].theta_index, 3);
  int taken = 0;
  for (std::size_t k = 1; k < whole.size(); ++k) {
    const ColumnResult& c = whole[k];
    for (std::size_t j = 0; j < c.points.size(); ++j) {
      const PointResult& p = c.points[j];
      ASSERT_EQ(p.converged_no_contact, 1);
      if (p.contact_normal_integral_N != 0.0) continue;
      EXPECT_EQ(p.force_no_contact_N, p.force_N) << "theta index " << c.theta_index << ", alpha index " << j
                                                 << ", Newton iterations " << p.newton_iterations;
      ++taken;
    }
  }
  EXPECT_GT(taken, 4);  // more than one column's worth: chain nodes and descents alike
}

TEST_F(Tabulator, TornCheckpointRecordIsDroppedAndForeignCheckpointRefused) {
  const std::string header = "elbow tabulate checkpoint 3\nmodel_sha256 = abc\n";
  const std::string path = (dir_ / "t.ckpt").string();
  {
    CheckpointWriter w = CheckpointWriter::create(path, header);
    w.append("first");
    w.append("second");
  }
  const auto intact = read_checkpoint(path, header);
  ASSERT_EQ(intact.records.size(), 2u);
  EXPECT_FALSE(intact.dropped_torn_frame);
  {  // a third frame cut in the middle, as by SIGKILL during write()
    std::ofstream out(path, std::ios::binary | std::ios::app);
    const std::string frame = checkpoint_frame("third record");
    out << frame.substr(0, frame.size() - 4);
  }
  const auto torn = read_checkpoint(path, header);
  ASSERT_EQ(torn.records.size(), 2u);
  EXPECT_EQ(torn.records[1], "second");
  EXPECT_TRUE(torn.dropped_torn_frame);
  EXPECT_EQ(torn.valid_bytes, intact.valid_bytes);
  {  // resuming cuts the torn end off before appending
    CheckpointWriter w = CheckpointWriter::resume(path, torn.valid_bytes);
    w.append("third");
  }
  const auto resumed = read_checkpoint(path, header);
  ASSERT_EQ(resumed.records.size(), 3u);
  EXPECT_EQ(resumed.records[2], "third");
  {  // a flipped payload byte fails its checksum
    std::string bytes = read_text(path);
    bytes[bytes.size() - 1] ^= 1;
    std::ofstream(path, std::ios::binary) << bytes;
  }
  EXPECT_EQ(read_checkpoint(path, header).records.size(), 2u);

  EXPECT_THROW(read_checkpoint(path, "elbow tabulate checkpoint 3\nmodel_sha256 = def\n"), elbow::InputError);
  try {
    read_checkpoint(path, "elbow tabulate checkpoint 3\nmodel_sha256 = def\n");
  } catch (const elbow::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model_sha256"), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::binary) << "not a checkpoint at all";
  EXPECT_THROW(read_checkpoint(path, header), elbow::InputError);
}

TEST_F(Tabulator, RunRefusesStaleOrForeignCheckpointAndResumesAMatchingOne) {
  const TabulateOptions o = options("r.h5", 1);
  const TabulateSummary full = run_tabulation(o);
  const auto reference = elbow::eq::read_table(o.out_path);

  // A checkpoint of another grid is refused with --resume, and any checkpoint without it.
  TabulateOptions other = o;
  other.alpha = "0:0.2:0.05";
  const TabulationJob job_other = [&] {
    TabulationJob j;
    j.model = load_model_config(model_);
    j.theta_deg = parse_axis(other.theta, "t");
    j.alpha = parse_axis(other.alpha, "a");
    return j;
  }();
  { CheckpointWriter::create(checkpoint_path(o.out_path), job_other.checkpoint_header()); }
  TabulateOptions resume = o;
  resume.resume = true;
  EXPECT_THROW(run_tabulation(resume), elbow::InputError);
  EXPECT_THROW(run_tabulation(o), elbow::InputError);

  // A matching checkpoint with two finished columns (and a torn third): only the rest is solved.
  TabulationJob job = job_other;
  job.alpha = parse_axis(o.alpha, "a");
  const std::vector<Segment> segments = job_segments(job);
  {  // the first two columns of the first segment, as a run killed after them left them
    const Segment& first = segments.at(0);
    ASSERT_GE(first.theta_indices.size(), 2u);
    std::filesystem::remove(checkpoint_path(o.out_path));  // create() never replaces a checkpoint
    CheckpointWriter w = CheckpointWriter::create(checkpoint_path(o.out_path), job.checkpoint_header());
    ColumnSolver solver(job.model.config, first.muscle,
                        solve_reference_state(job.model.config, elbow::kMuscleNames[std::size_t(first.muscle)]));
    // A segment emits its columns in walk order once it is solved: the first two reached the
    // checkpoint before the kill.
    const std::vector<bool> wanted(first.theta_indices.size(), true);
    int emitted = 0;
    solver.solve_segment(first.theta_indices, job.theta_deg, wanted, job.alpha, job.outputs(), [&](ColumnResult c) {
      if (emitted++ < 2) w.append(encode_column(c));
    });
  }
  std::ofstream(checkpoint_path(o.out_path), std::ios::binary | std::ios::app) << "\x05\x00\x00";
  const TabulateSummary s = run_tabulation(resume);
  EXPECT_EQ(s.columns_restored, 2u);
  EXPECT_EQ(s.columns_solved, full.columns_solved - 2);
  const auto t = elbow::eq::read_table(o.out_path);
  expect_identical(t.biceps, reference.biceps);
  expect_identical(t.triceps, reference.triceps);
  EXPECT_FALSE(fs::exists(checkpoint_path(o.out_path)));
}

TEST_F(Tabulator, OnlyChangedRecomputesJustTheChangedMuscle) {
  const TabulateOptions o = options("old.h5", 2);
  run_tabulation(o);
  const auto old_table = elbow::eq::read_table(o.out_path);

  // Stiffer triceps tendon; a comment and the lever-arm source do not count as changes.
  std::string text = read_text(model_);
  const auto tri = text.find("[triceps.material]");
  text.replace(text.find("c1_T_MPa = 2.31", tri), 15, "c1_T_MPa = 2.50");
  text = std::regex_replace(text, std::regex("lever_arm_source = \"paper-polynomial\""),
                            "lever_arm_source = \"model-geometry\"");
  text += "# a comment\n";
  const std::string new_model = (dir_ / "new.toml").string();
  std::ofstream(new_model) << text;
  const ModelChanges ch = compare_models(load_model_config(model_), load_model_config(new_model));
  EXPECT_FALSE(ch.shared);
  EXPECT_FALSE(ch.muscle[0]);
  EXPECT_TRUE(ch.muscle[1]);

  TabulateOptions n = options("new.h5", 2);
  n.model_path = new_model;
  n.only_changed = true;
  n.from_path = o.out_path;
  const TabulateSummary s = run_tabulation(n);
  EXPECT_EQ(s.columns_solved, 3u);  // triceps only
  ASSERT_EQ(s.copied_muscles, std::vector<std::string>{"biceps"});
  const auto t = elbow::eq::read_table(n.out_path);
  expect_identical(t.biceps, old_table.biceps);
  EXPECT_FALSE(same_bits(t.triceps.force_N, old_table.triceps.force_N));
  EXPECT_EQ(t.lever_arms.source, "model-geometry");
  EXPECT_EQ(t.model_sha256, load_model_config(new_model).sha256);

  // An old table without the warm-start states a full run stores cannot stand in.
  elbow::eq::ForceTable stateless = old_table;
  stateless.biceps.warm_state_node.resize(0, 2);
  stateless.biceps.warm_state.clear();
  stateless.biceps.warm_state_size = 0;
  const std::string stateless_path = (dir_ / "stateless.h5").string();
  elbow::eq::write_table(stateless_path, stateless);
  TabulateOptions from_stateless = n;
  from_stateless.out_path = (dir_ / "from_stateless.h5").string();
  from_stateless.from_path = stateless_path;
  const TabulateSummary r = run_tabulation(from_stateless);
  EXPECT_EQ(r.columns_solved, 6u);
  EXPECT_TRUE(r.copied_muscles.empty());
  const auto u = elbow::eq::read_table(from_stateless.out_path);
  ASSERT_EQ(u.biceps.warm_state_node.rows(), old_table.biceps.warm_state_node.rows());
  EXPECT_EQ(u.biceps.warm_state_node, old_table.biceps.warm_state_node);
  // Where the old table has no state because those nodes did not converge, a full run would
  // store none either: the muscle is copied.
  elbow::eq::ForceTable unconverged = stateless;
  for (Eigen::Index k = 0; k < old_table.biceps.warm_state_node.rows(); ++k) {
    const Eigen::Index i = old_table.biceps.warm_state_node(k, 0), j = old_table.biceps.warm_state_node(k, 1);
    unconverged.biceps.converged(i, j) = 0;
    unconverged.biceps.force_N(i, j) = std::numeric_limits<double>::quiet_NaN();
  }
  elbow::eq::write_table(stateless_path, unconverged);
  from_stateless.out_path = (dir_ / "from_unconverged.h5").string();
  EXPECT_EQ(run_tabulation(from_stateless).copied_muscles, std::vector<std::string>{"biceps"});

  // A solver change makes every muscle stale.
  std::string solver_changed = read_text(model_);
  solver_changed.replace(solver_changed.find("max_alpha_step = 0.5"), 20, "max_alpha_step = 0.4");
  std::ofstream(new_model) << solver_changed;
  EXPECT_TRUE(compare_models(load_model_config(model_), load_model_config(new_model)).shared);
  n.out_path = (dir_ / "all.h5").string();
  EXPECT_EQ(run_tabulation(n).columns_solved, 6u);
}

TEST(TabulatorAxis, ParsesRangesAndLists) {
  EXPECT_EQ(parse_axis("0:1:0.1", "a").at(3), 0.3);
  EXPECT_EQ(parse_axis("0:1:0.1", "a").size(), 11u);
  EXPECT_EQ(parse_axis("10:150:1", "t").size(), 141u);
  EXPECT_EQ(parse_axis("0,0.25,1", "a"), (std::vector<double>{0, 0.25, 1}));
  EXPECT_THROW(parse_axis("0:1", "a"), elbow::InputError);
  EXPECT_THROW(parse_axis("1,0", "a"), elbow::InputError);
  EXPECT_THROW(parse_axis("5", "a"), elbow::InputError);
  EXPECT_THROW(parse_axis("0:x:1", "a"), elbow::InputError);
}

TEST(TabulatorAxis, RefusesAxesOverTheCap) {
  const std::size_t cap = elbow::eq::kMaxAxisLength;
  EXPECT_EQ(parse_axis("0:" + std::to_string(cap - 1) + ":1", "t").size(), cap);
  EXPECT_THROW(parse_axis("0:" + std::to_string(cap) + ":1", "t"), elbow::InputError);
  EXPECT_THROW(parse_axis("0:1e6:1e-6", "t"), elbow::InputError);  // 10^12 values, refused before any is made
  std::string list = "0";
  for (std::size_t i = 1; i <= cap; ++i) list += "," + std::to_string(i);  // cap + 1 values
  try {
    parse_axis(list, "--alpha");
    ADD_FAILURE() << "a list over the cap was accepted";
  } catch (const elbow::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the cap of 2001"), std::string::npos) << e.what();
  }
}

TEST_F(Tabulator, PointThatFailsAfterCutbacksIsStoredAsNotConverged) {
  const LoadedModel model = load_model_config(model_);
  const Eigen::VectorXd reference = solve_reference_state(model.config, "biceps");
  // From θ₀ = 60° to 150° in one step with 2 Newton iterations and no cutback: cannot converge.
  ModelConfig harsh = model.config;
  harsh.solver.max_theta_step_deg = 140.0;
  harsh.solver.newton.max_iterations = 2;
  harsh.solver.newton.max_cutbacks = 0;
  ColumnSolver solver(harsh, 0, reference);
  const ColumnResult c = solver.solve(0, 150.0, {0.0, 0.1}, true);
  ASSERT_EQ(c.points.size(), 2u);
  for (const PointResult& p : c.points) {
    EXPECT_EQ(p.converged, 0);
    EXPECT_TRUE(std::isnan(p.force_N));
    EXPECT_TRUE(std::isnan(p.reaction_N[1]));
    EXPECT_TRUE(std::isnan(p.fibre_stretch.at(0)));
  }
  // The record survives the checkpoint encoding, and a table with it is valid and flags it.
  const ColumnResult back = decode_column(encode_column(c));
  EXPECT_EQ(encode_column(back), encode_column(c));
  EXPECT_THROW(decode_column(encode_column(c).substr(1)), elbow::InputError);

  TabulationJob job;
  job.model = model;
  job.theta_deg = {150.0, 151.0};  // only the table layout matters here
  job.alpha = {0.0, 0.1};
  job.compute = {true, false};
  job.fields = true;
  ColumnMap columns;
  columns[ColumnId{0, 0}] = c;
  ColumnResult c1 = c;
  c1.theta_index = 1;
  columns[ColumnId{0, 1}] = c1;
  const std::string out = (dir_ / "failed.h5").string();
  elbow::eq::write_table(out, assemble_table(job, columns, {nullptr, nullptr}));
  const auto t = elbow::eq::read_table(out);
  EXPECT_EQ(t.biceps.converged(0, 1), 0);
  EXPECT_TRUE(std::isnan(t.biceps.force_N(0, 1)));
  EXPECT_EQ(t.triceps.converged.sum(), 0);  // not computed
}

// The lowest rows (α ≤ kSweepAlphaMax) are walked back in θ from the segment's outermost
// column: on a model where every node converges they must give the same equilibria as the α
// descent of a lone column. A lowest-row node whose step from outward fails descends from the
// node above; a node of another row whose descent fails is retried from the next node outward
// (θ + 1 step, same α); a failure in the outermost column is retried from one extra chain step
// beyond the segment, or at the end of the grid ascends from the converged node below it, or
// else stays not converged; and a segment resumed after its first column repeats the run
// exactly.
// The model's own solve, except that the named approaches to the named nodes (θ index, α
// index) fail without solving, as a fold would.
class FoldingNodeSolver final : public NodeSolver {
 public:
  FoldingNodeSolver(std::set<std::pair<int, std::size_t>> nodes, std::set<Approach> approaches)
      : nodes_(std::move(nodes)), approaches_(std::move(approaches)) {}
  MuscleState solve(MuscleModel& model, Approach approach, int theta_index, std::size_t alpha_index,
                    double theta_deg, double alpha) const override {
    if (approaches_.count(approach) > 0 && nodes_.count({theta_index, alpha_index}) > 0) return not_reached(model);
    return NodeSolver::solve(model, approach, theta_index, alpha_index, theta_deg, alpha);
  }

 private:
  std::set<std::pair<int, std::size_t>> nodes_;
  std::set<Approach> approaches_;
};

TEST_F(Tabulator, LowRowsAreWalkedBackAndFailedNodesRetriedAndResumeTheSame) {
  const LoadedModel model = load_model_config(model_);
  const Eigen::VectorXd reference = solve_reference_state(model.config, "triceps");
  const std::vector<double> theta_axis{60.0, 62.0, 64.0, 66.0, 68.0}, alpha{0.0, 0.1, 0.2, 0.4};
  const std::vector<int> indices{0, 1, 2, 3};
  // cold_too, ascent_too: the named nodes' ascents from below and last-resort cold solves fail
  // as well.
  const auto run = [&](const std::set<std::pair<int, std::size_t>>& failing, const std::vector<bool>& wanted,
                       int outer_index = -1, bool cold_too = true, bool ascent_too = true) {
    std::set<Approach> failing_approaches{Approach::descent, Approach::step_in_theta};
    if (cold_too) failing_approaches.insert(Approach::cold);
    if (ascent_too) failing_approaches.insert(Approach::ascent);
    ColumnSolver solver(model.config, 1, reference, nullptr,
                        std::make_shared<FoldingNodeSolver>(failing, failing_approaches));
    std::vector<ColumnResult> out;
    ColumnOutputs o;
    o.fields = true;
    solver.solve_segment(indices, theta_axis, wanted, alpha, o, [&](ColumnResult c) { out.push_back(std::move(c)); },
                         outer_index);
    return out;
  };
  const auto same_state = [&](const PointResult& p, const PointResult& q, const char* what, std::size_t k,
                              std::size_t j) {
    ASSERT_EQ(p.converged, 1) << what << ": theta index " << k << ", alpha index " << j;
    EXPECT_NEAR(p.force_N, q.force_N, 1e-6 * q.force_N) << what << ": theta index " << k << ", alpha index " << j;
    EXPECT_NEAR(p.fibre_stretch.at(5), q.fibre_stretch.at(5), 1e-6) << what;
  };
  const std::vector<bool> all(4, true);
  const std::vector<ColumnResult> plain = run({}, all);
  ASSERT_EQ(plain.size(), 4u);
  // Against lone columns, each descended from its chain state down to α = 0.
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(plain[k].theta_index, int(k));  // every column once, in order
    ColumnSolver lone(model.config, 1, reference);
    const ColumnResult c = lone.solve(int(k), theta_axis[k], alpha, true);
    for (std::size_t j = 0; j < alpha.size(); ++j) same_state(plain[k].points[j], c.points[j], "walked back", k, j);
  }

  // (1, 2) ← (2, 2) ← (3, 2): a run of failed descents, retried from its outer end; (2, 0) and
  // (1, 1): failed steps from outward, descended from the node above instead.
  const std::set<std::pair<int, std::size_t>> inner{{1, 2}, {2, 2}, {2, 0}, {1, 1}};
  const std::vector<ColumnResult> retried = run(inner, all);
  ASSERT_EQ(retried.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(retried[k].theta_index, int(k));
    for (std::size_t j = 0; j < alpha.size(); ++j) same_state(retried[k].points[j], plain[k].points[j], "retried", k, j);
  }
  // The column without a forced failure is solved bit for bit as before, and so are the
  // descended rows of column 0 (its lowest rows start from column 1's, which changed path).
  EXPECT_EQ(encode_column(retried[3]), encode_column(plain[3]));
  for (std::size_t j : {2, 3}) EXPECT_EQ(retried[0].points[j].force_N, plain[0].points[j].force_N);
  EXPECT_GT(retried[1].points[2].newton_iterations, 0);

  // At the end of the grid the outermost column has nothing outward to start from; with a
  // node beyond the segment, one more chain step gives it one (never emitted itself).
  const std::set<std::pair<int, std::size_t>> outermost{{3, 0}, {3, 1}, {3, 2}};
  const std::vector<ColumnResult> beyond = run(outermost, all, 4);
  ASSERT_EQ(beyond.size(), 4u);
  for (const auto& [k, j] : outermost) same_state(beyond[3].points[j], plain[3].points[j], "beyond", 3, j);
  const std::vector<ColumnResult> outer = run(outermost, all);
  ASSERT_EQ(outer.size(), 4u);
  for (const auto& [k, j] : outermost) {
    EXPECT_EQ(outer[3].points[j].converged, 0);
    EXPECT_TRUE(std::isnan(outer[3].points[j].force_N));
    EXPECT_TRUE(std::isnan(outer[3].points[j].fibre_stretch.at(0)));
  }
  // With nothing outward, column 2's lowest rows descend from its α = 0.2 node.
  for (std::size_t j = 0; j < alpha.size(); ++j) same_state(outer[2].points[j], plain[2].points[j], "no outer", 2, j);
  // The last resort: the same nodes solved cold from the reference state reach the walk's
  // equilibria, and the columns nobody failed are bit for bit those of the plain run.
  const std::vector<ColumnResult> cold = run(outermost, all, -1, false);
  ASSERT_EQ(cold.size(), 4u);
  for (const auto& [k, j] : outermost) same_state(cold[3].points[j], plain[3].points[j], "cold", 3, j);
  EXPECT_EQ(encode_column(cold[0]), encode_column(outer[0]));
  // Before that, the ascent: at the end of the grid (3, 2) descends from (3, 3) and is made to
  // fail; (3, 1) and (3, 0) still descend from (3, 3), and (3, 2) is reached from (3, 1).
  const std::vector<ColumnResult> ascended = run({{3, 2}}, all, -1, true, false);
  ASSERT_EQ(ascended.size(), 4u);
  for (std::size_t j = 0; j < alpha.size(); ++j) same_state(ascended[3].points[j], plain[3].points[j], "ascent", 3, j);
  EXPECT_GT(ascended[3].points[2].newton_iterations, 0);

  // A failed node that nothing reaches leaves the row below to descend from the nearest
  // converged node above it: (2, 2) fails with (3, 2), and (2, 1), whose step from (3, 1) is
  // made to fail, descends from the chain node (2, 3).
  const std::vector<ColumnResult> gap = run({{3, 2}, {2, 2}, {2, 1}}, all);
  ASSERT_EQ(gap.size(), 4u);
  EXPECT_EQ(gap[2].points[2].converged, 0);
  for (std::size_t j : {0, 1}) same_state(gap[2].points[j], plain[2].points[j], "below a gap", 2, j);

  // A run killed after column 0 was checkpointed resumes with the rest of the segment wanted
  // and emits the same bytes.
  const std::vector<ColumnResult> resumed = run(inner, {false, true, true, true});
  ASSERT_EQ(resumed.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(encode_column(resumed[k]), encode_column(retried[k + 1]));
}

// The dealing MPI ranks use (ColumnPool::Dealing::granted): workers solve exactly the
// segments granted, in the order granted, and each column comes out bit-identical to the
// same column solved by a pool that takes every segment in plan order.
TEST_F(Tabulator, GrantedPoolSolvesOnlyTheGrantedSegmentsWithTheSameBits) {
  TabulationJob job;
  job.model = load_model_config(model_);
  job.theta_deg = parse_axis("135:145:5", "theta");
  job.alpha = parse_axis("0:0.2:0.1", "alpha");
  const std::vector<SegmentWork> plan = plan_segments(job, job_columns(job));
  ASSERT_EQ(plan.size(), 3u);  // biceps: θ ≥ θ_s = 140° and below it; triceps: all above its θ_s

  const auto drain = [](ColumnPool& pool, std::map<ColumnId, std::string>& out) {
    for (int guard = 0; guard < 100000 && !pool.all_collected(); ++guard)
      for (const ColumnResult& c : pool.collect(std::chrono::milliseconds(50)))
        out[ColumnId{c.muscle, c.theta_index}] = encode_column(c);
  };
  std::map<ColumnId, std::string> every;
  {
    ColumnPool pool(job, plan, 1);
    drain(pool, every);
  }
  ASSERT_EQ(every.size(), 2u * 3u);

  std::map<ColumnId, std::string> granted;
  const std::vector<std::size_t> order{2, 0};  // segment 1 is never granted
  {
    ColumnPool pool(job, plan, 2, ColumnPool::Dealing::granted);
    for (int guard = 0; guard < 2000 && !pool.wants_work(); ++guard) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(pool.wants_work()) << "no idle worker waits for work";
    for (std::size_t index : order) pool.grant(index);  // more than the idle workers: queued
    EXPECT_FALSE(pool.all_collected());  // grants not ended
    pool.end_grants();
    EXPECT_FALSE(pool.wants_work());
    drain(pool, granted);
    EXPECT_TRUE(pool.all_collected());
  }
  std::set<ColumnId> expected;
  for (std::size_t index : order)
    for (std::size_t k = 0; k < plan[index].segment.theta_indices.size(); ++k)
      expected.insert(ColumnId{plan[index].segment.muscle, plan[index].segment.theta_indices[k]});
  ASSERT_EQ(granted.size(), expected.size());
  for (const auto& [id, bytes] : granted) {
    EXPECT_TRUE(expected.count(id)) << "muscle " << id.muscle << " theta index " << id.theta_index << " was not granted";
    EXPECT_EQ(bytes, every.at(id)) << "muscle " << id.muscle << " theta index " << id.theta_index;
  }
}
