// Live FE behind the equilibrium engine, on a coarse mesh and a small table made here by the
// tabulator: the hybrid source answers from the table inside its trust region (no FE solve),
// falls back to live FE per muscle for a foreign model hash or an unconverged node (and its
// forces are those of a direct MuscleModel solve), never passes a failed FE solve off as data,
// and the --live predictor-corrector agrees with the table's equilibrium in <= 3 live
// evaluations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>

#include "equilibrium/engine.hpp"
#include "equilibrium/lever_arms.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/predictor_corrector.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "model/live_force_source.hpp"
#include "model/muscle_model.hpp"
#include "tabulate/tabulate_run.hpp"
#include "tests/coarse_model_text.hpp"
#include "tests/scratch_dir.hpp"
#include "tests/tabulate/model_text.hpp"
#include "model/validate_model.hpp"

using namespace elbow;
using model::LiveForceSource;

namespace {

// The scenario: activations off the α nodes, θ off the θ nodes, inside the grid's interior
// cells, with F the table's equilibrium force there, so the table's root is at kTheta.
constexpr double kTheta = 66.2, kAlphaB = 0.25, kAlphaT = 0.15;

const elbow::testing::ScratchDir& scratch() {
  static const elbow::testing::ScratchDir dir("elbow_live_tests_");
  return dir;
}

// The shipped model on a coarse mesh, and its table over θ 62.5..70 (2.5° steps), α 0..0.3:
// kTheta's cell [65°, 67.5°] × [0.1, 0.2] has its whole stencil inside.
const std::string& coarse_model_path() {
  static const std::string path = [] {
    const std::string p = scratch().file("coarse.toml");
    std::ofstream(p) << elbow::testing::coarse_model_text(model::testing::default_text());
    return p;
  }();
  return path;
}

struct CoarseFixture {
  model::LoadedModel model;
  eq::ForceTable table;
};

const CoarseFixture& coarse() {
  static const CoarseFixture f = [] {
    CoarseFixture c;
    c.model = model::load_model_config(coarse_model_path());
    model::TabulateOptions o;
    o.model_path = coarse_model_path();
    o.out_path = scratch().file("coarse.h5");
    o.theta = "62.5:70:2.5";
    o.alpha = "0:0.3:0.1";
    o.threads = 2;
    o.quiet = true;
    const model::TabulateSummary s = model::run_tabulation(o);
    EXPECT_EQ(s.non_converged, 0u);
    c.table = eq::read_table(o.out_path);
    return c;
  }();
  return f;
}

std::shared_ptr<LiveForceSource> source(const eq::ForceTable& table, LiveForceSource::Mode mode) {
  return std::make_shared<LiveForceSource>(table, coarse().model, mode);
}

// A fresh model of one muscle solved straight to (θ, α): the reference for live values.
double direct_force_N(const char* muscle, double theta_deg, double alpha) {
  model::MuscleModel m(coarse().model.config, muscle);
  const model::MuscleState s = m.solve(theta_deg, alpha);
  EXPECT_TRUE(s.converged) << s.failure;
  return s.force_N;
}

// docs/model.md §1 with direct FE forces and the paper's lever arms (the coarse model's source).
double direct_moment_Nmm(double theta_deg, double alpha_b, double alpha_t, double force_N) {
  const eq::LeverArmSample l =
      eq::LeverArms::paper_polynomial(coarse().model.config.forearm_length_mm).evaluate(theta_deg);
  return direct_force_N("biceps", theta_deg, alpha_b) * l.biceps_mm +
         direct_force_N("triceps", theta_deg, alpha_t) * l.triceps_mm + force_N * l.force_mm;
}

// F by eq. 35 from the table at kTheta: the table's equilibrium of the forward query is kTheta.
double table_force_N() {
  const eq::Engine table(std::make_shared<eq::TableForceSource>(coarse().table));
  return table.state({kTheta, kAlphaB, kAlphaT}, {}).force_N;
}

eq::ForceTable with_foreign_hash() {
  eq::ForceTable t = coarse().table;
  t.model_sha256 = std::string(64, 'f');
  return t;
}

}  // namespace

TEST(LiveForceSource, InsideTheTrustRegionAnswersFromTheTableWithoutFe) {
  const auto& c = coarse();
  ASSERT_EQ(c.table.model_sha256, c.model.sha256);
  const eq::TableForceSource table(c.table, c.model.sha256);
  const auto hybrid = source(c.table, LiveForceSource::Mode::fallback);
  EXPECT_TRUE(hybrid->table_model_matches());
  for (const auto& [th, ab, at] : {std::tuple{kTheta, kAlphaB, kAlphaT}, std::tuple{64.0, 0.05, 0.28}}) {
    const eq::ForceSample h = hybrid->evaluate(th, ab, at), t = table.evaluate(th, ab, at);
    EXPECT_TRUE(t.trusted());
    EXPECT_EQ(h.biceps.value, t.biceps.value);
    EXPECT_EQ(h.triceps.value, t.triceps.value);
    EXPECT_EQ(h.biceps.d_dtheta_per_deg, t.biceps.d_dtheta_per_deg);
    EXPECT_EQ(h.triceps.d_dalpha, t.triceps.d_dalpha);
    EXPECT_EQ(h.levers.biceps_mm, t.levers.biceps_mm);
    EXPECT_FALSE(h.biceps_live || h.triceps_live);
    EXPECT_EQ(h.fe_solves, 0);
  }
  const eq::Engine engine(hybrid);
  const eq::Answer a = engine.forward({kAlphaB, kAlphaT, table_force_N()}, {});
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_EQ(a.source, "table");
  EXPECT_EQ(a.fe_solves, 0);
  EXPECT_NEAR(a.theta_deg, kTheta, 1e-6);
  EXPECT_EQ(hybrid->fe_solves(), 0);
}

TEST(LiveForceSource, ForeignModelHashSolvesEveryForceLiveAsADirectSolveWould) {
  const auto hybrid = source(with_foreign_hash(), LiveForceSource::Mode::fallback);
  EXPECT_FALSE(hybrid->table_model_matches());
  const eq::ForceSample s = hybrid->evaluate(kTheta, kAlphaB, kAlphaT);
  EXPECT_TRUE(s.biceps_live && s.triceps_live);
  EXPECT_EQ(s.fe_solves, 2);
  EXPECT_TRUE(s.trusted());
  const double b = direct_force_N("biceps", kTheta, kAlphaB), t = direct_force_N("triceps", kTheta, kAlphaT);
  EXPECT_NEAR(s.biceps.value, b, 1e-9 * b);
  EXPECT_NEAR(s.triceps.value, t, 1e-9 * t);
  // Slopes for Newton come from the table's surface: a Jacobian approximation.
  const eq::ForceSample tab = eq::TableForceSource(coarse().table).evaluate(kTheta, kAlphaB, kAlphaT);
  EXPECT_EQ(s.biceps.d_dtheta_per_deg, tab.biceps.d_dtheta_per_deg);
  EXPECT_EQ(s.triceps.d_dalpha, tab.triceps.d_dalpha);
  // The same state again is cached: no solve.
  EXPECT_EQ(hybrid->evaluate(kTheta, kAlphaB, kAlphaT).fe_solves, 0);
  EXPECT_EQ(hybrid->fe_solves(), 2);

  // A whole equilibrium on the foreign table: every force live, |M| <= tol with live forces.
  const double F = table_force_N();
  const eq::Engine engine(hybrid);
  const eq::Answer a = engine.forward({kAlphaB, kAlphaT, F}, {});
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_EQ(a.source, "live");
  EXPECT_TRUE(a.trusted);
  EXPECT_GE(a.fe_solves, 4);  // at least two new states (start and root), two muscles each
  EXPECT_LE(std::abs(a.moment_Nmm), 1e-5);
  EXPECT_LE(std::abs(direct_moment_Nmm(a.theta_deg, kAlphaB, kAlphaT, F)), 1e-4);
  EXPECT_NEAR(a.theta_deg, kTheta, 0.05);  // the same model: the table's root
}

// The coarse table without its warm-start states: live solves start from the stress-free reference.
eq::ForceTable without_warm_states() {
  eq::ForceTable t = coarse().table;
  for (eq::MuscleTable* m : {&t.biceps, &t.triceps}) {
    m->warm_state_node.resize(0, 2);
    m->warm_state.clear();
    m->warm_state_size = 0;
  }
  return t;
}

// The state of a table's k-th warm start of a muscle.
Eigen::VectorXd warm_state(const eq::MuscleTable& m, Eigen::Index k) {
  return Eigen::Map<const Eigen::VectorXf>(m.warm_state.data() + std::size_t(k) * std::size_t(m.warm_state_size),
                                           m.warm_state_size)
      .cast<double>();
}

// The two muscles of a sample are solved at once, each by its own model: the numbers are those
// of two models solving the same sequence one after the other, to the last bit.
TEST(LiveForceSource, BothMusclesAtOnceGiveTheNumbersOfOneAfterTheOther) {
  const auto live = source(without_warm_states(), LiveForceSource::Mode::live);
  model::MuscleModel biceps(coarse().model.config, "biceps"), triceps(coarse().model.config, "triceps");
  for (const double theta : {kTheta, 64.0, 68.5}) {
    const eq::ForceSample s = live->evaluate(theta, kAlphaB, kAlphaT);
    EXPECT_EQ(s.fe_solves, 2);
    const model::MuscleState b = biceps.solve(theta, kAlphaB), t = triceps.solve(theta, kAlphaT);
    ASSERT_TRUE(b.converged && t.converged);
    EXPECT_EQ(s.biceps.value, b.force_N) << theta;
    EXPECT_EQ(s.triceps.value, t.force_N) << theta;
  }
  EXPECT_EQ(live->fe_solves(), 6);
}

// The first live solve of a muscle starts from the table's warm-start state nearest in load
// steps (here its node (70°, 0.3), nearest to θ = 69°, α = 0.27), not from the stress-free
// reference: the numbers are those of a model restarted there, the same equilibrium as a cold
// solve, in fewer Newton iterations. A table of another model warm-starts nothing.
TEST(LiveForceSource, FirstLiveSolveStartsFromTheNearestWarmState) {
  const eq::MuscleTable& b = coarse().table.biceps;
  // 62.5:70:2.5 × 0:0.3:0.1: the nodes nearest θ = 10°, …, 150° are 62.5° and 70°, those
  // nearest α = 0, 0.2, …, 1 are 0, 0.2 and 0.3.
  ASSERT_EQ(b.warm_state_node.rows(), 6);
  ASSERT_EQ(b.warm_state_node(5, 0), 3);
  ASSERT_EQ(b.warm_state_node(5, 1), 3);
  const double theta = 69.0, alpha_b = 0.27;
  const auto live = source(coarse().table, LiveForceSource::Mode::live);
  const eq::ForceSample s = live->evaluate(theta, alpha_b, kAlphaT);
  EXPECT_EQ(s.fe_solves, 2);

  model::MuscleModel warm(coarse().model.config, "biceps"), cold(coarse().model.config, "biceps");
  ASSERT_TRUE(warm.restart_at(warm_state(b, 5), 70.0, 0.3));
  const model::MuscleState w = warm.solve(theta, alpha_b), c = cold.solve(theta, alpha_b);
  ASSERT_TRUE(w.converged && c.converged);
  EXPECT_EQ(s.biceps.value, w.force_N);
  EXPECT_NEAR(w.force_N, c.force_N, 1e-9 * c.force_N);
  EXPECT_LT(w.newton_iterations, c.newton_iterations);

  const auto foreign = source(with_foreign_hash(), LiveForceSource::Mode::live);
  EXPECT_EQ(foreign->evaluate(theta, alpha_b, kAlphaT).biceps.value, c.force_N);

  // At 62.5° the state (62.5°, 0.3) is 0.37 load steps nearer than the live state at 69°:
  // less than kWarmRestartSteps, so the solve continues from 69°.
  const eq::ForceSample next = live->evaluate(62.5, alpha_b, kAlphaT);
  EXPECT_EQ(next.biceps.value, warm.solve(62.5, alpha_b).force_N);
}

// A table read with its states left in the file (as every front end reads it) takes them at
// the first live solve: the same numbers as the table read whole. A file that holds another
// table by then gives none, and the solve goes cold.
TEST(LiveForceSource, WarmStatesLeftInTheFileAreReadAtTheFirstLiveSolve) {
  const double theta = 69.0, alpha_b = 0.27;
  const auto whole = source(coarse().table, LiveForceSource::Mode::live);
  const double warm_N = whole->evaluate(theta, alpha_b, kAlphaT).biceps.value;

  const std::string path = scratch().file("coarse_on_demand.h5");
  eq::write_table(path, coarse().table);
  const eq::ForceTable left = eq::read_table(path, eq::WarmStateRead::on_demand);
  ASSERT_EQ(left.warm_states_left_in, path);
  ASSERT_TRUE(left.biceps.warm_state.empty());
  EXPECT_EQ(source(left, LiveForceSource::Mode::live)->evaluate(theta, alpha_b, kAlphaT).biceps.value, warm_N);

  const auto replaced_later = source(left, LiveForceSource::Mode::live);
  eq::ForceTable other = coarse().table;
  other.created_utc = "2031-01-01T00:00:00Z";
  eq::write_table(path, other);
  model::MuscleModel cold(coarse().model.config, "biceps");
  const model::MuscleState c = cold.solve(theta, alpha_b);
  ASSERT_TRUE(c.converged);
  ASSERT_NE(c.force_N, warm_N);  // else the check below could not tell warm from cold
  EXPECT_EQ(replaced_later->evaluate(theta, alpha_b, kAlphaT).biceps.value, c.force_N);
  const auto removed_later = source(eq::read_table(path, eq::WarmStateRead::on_demand), LiveForceSource::Mode::live);
  std::filesystem::remove(path);
  EXPECT_EQ(removed_later->evaluate(theta, alpha_b, kAlphaT).biceps.value, c.force_N);

  // A state that fails its checks is bad input at every live solve, not a cold start.
  eq::ForceTable bad = coarse().table;
  bad.triceps.warm_state[7] = std::numeric_limits<float>::quiet_NaN();
  eq::TableWriteOptions unchecked;
  unchecked.validate = false;
  eq::write_table(path, bad, unchecked);
  const auto broken = source(eq::read_table(path, eq::WarmStateRead::on_demand), LiveForceSource::Mode::live);
  for (int k = 0; k < 2; ++k)
    EXPECT_THROW(broken->evaluate(theta, alpha_b, kAlphaT), InputError) << k;
  EXPECT_EQ(broken->fe_solves(), 0);
}

// Both muscles solved at once from states read on demand: each is the solve of its own model
// restarted at its nearest state, biceps (70°, 0.3) and triceps (70°, 0.2), to the last bit.
TEST(LiveForceSource, BothMusclesAtOnceStartFromTheStatesReadOnDemand) {
  const std::string path = scratch().file("coarse_both.h5");
  eq::write_table(path, coarse().table);
  const auto live = source(eq::read_table(path, eq::WarmStateRead::on_demand), LiveForceSource::Mode::live);
  const eq::ForceSample s = live->evaluate(69.0, 0.27, kAlphaT);
  EXPECT_EQ(s.fe_solves, 2);
  const eq::MuscleTable &b = coarse().table.biceps, &t = coarse().table.triceps;
  ASSERT_EQ(t.warm_state_node(4, 0), 3);
  ASSERT_EQ(t.warm_state_node(4, 1), 2);
  model::MuscleModel biceps(coarse().model.config, "biceps"), triceps(coarse().model.config, "triceps");
  ASSERT_TRUE(biceps.restart_at(warm_state(b, 5), 70.0, 0.3));
  ASSERT_TRUE(triceps.restart_at(warm_state(t, 4), 70.0, 0.2));
  EXPECT_EQ(s.biceps.value, biceps.solve(69.0, 0.27).force_N);
  EXPECT_EQ(s.triceps.value, triceps.solve(69.0, kAlphaT).force_N);
}

// A warm-start state that does not re-converge (here every biceps state scaled by 10³, which
// inverts elements) is passed over: the solve goes cold, with a cold solve's numbers.
TEST(LiveForceSource, AWarmStateThatDoesNotReconvergeFallsBackToTheColdSolve) {
  eq::ForceTable t = coarse().table;
  for (float& u : t.biceps.warm_state) u *= 1e3f;
  const auto live = source(t, LiveForceSource::Mode::live);
  const eq::ForceSample s = live->evaluate(69.0, 0.27, kAlphaT);
  model::MuscleModel cold(coarse().model.config, "biceps");
  const model::MuscleState c = cold.solve(69.0, 0.27);
  ASSERT_TRUE(c.converged);
  EXPECT_EQ(s.biceps.value, c.force_N);
  EXPECT_EQ(live->evaluate(64.0, 0.27, kAlphaT).biceps.value, cold.solve(64.0, 0.27).force_N);
}

TEST(LiveForceSource, UnconvergedNodeFallsBackForThatMuscleOnly) {
  eq::ForceTable t = coarse().table;
  // θ = 67.5 (index 2), α = 0.1 (index 1) failed, as the tabulator stores it: NaN, converged = 0.
  t.triceps.converged(2, 1) = 0;
  t.triceps.force_N(2, 1) = std::nan("");
  const auto hybrid = source(t, LiveForceSource::Mode::fallback);
  EXPECT_TRUE(hybrid->table_model_matches());
  const eq::ForceSample s = hybrid->evaluate(kTheta, kAlphaB, kAlphaT);
  EXPECT_FALSE(s.biceps_live);
  EXPECT_TRUE(s.triceps_live);
  EXPECT_EQ(s.fe_solves, 1);
  const eq::ForceSample tab = eq::TableForceSource(coarse().table).evaluate(kTheta, kAlphaB, kAlphaT);
  EXPECT_EQ(s.biceps.value, tab.biceps.value);
  const double T = direct_force_N("triceps", kTheta, kAlphaT);
  EXPECT_NEAR(s.triceps.value, T, 1e-9 * T);
  // The hole is filled for the slopes only: finite, near the intact table's.
  EXPECT_TRUE(std::isfinite(s.triceps.d_dtheta_per_deg) && std::isfinite(s.triceps.d_dalpha));
  EXPECT_NEAR(s.triceps.d_dalpha, tab.triceps.d_dalpha, 0.1 * std::abs(tab.triceps.d_dalpha));

  const eq::Engine engine(hybrid);
  const eq::Answer a = engine.forward({kAlphaB, kAlphaT, table_force_N()}, {});
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_EQ(a.source, "live");  // one muscle live, the other from the table: still "live"
  EXPECT_GT(a.fe_solves, 0);
  EXPECT_TRUE(a.trusted);
  EXPECT_LE(std::abs(a.moment_Nmm), 1e-5);
  EXPECT_NEAR(a.theta_deg, kTheta, 0.05);
}

// Off the grid (θ = 60° on a 62.5°..70° table) the table is untrusted, so the hybrid solves
// live there; a forward solve reaches a root off the grid only when allowed to (beyond_grid).
TEST(LiveForceSource, OffTheGridIsLiveAndBeyondGridReachesARootThere) {
  const auto hybrid = source(coarse().table, LiveForceSource::Mode::fallback);
  const eq::Engine engine(hybrid);
  const eq::Answer s = engine.state({60.0, kAlphaB, kAlphaT}, {});
  ASSERT_TRUE(s.converged);
  EXPECT_EQ(s.source, "live");
  EXPECT_EQ(s.fe_solves, 2);
  EXPECT_NEAR(s.biceps_force_N, direct_force_N("biceps", 60.0, kAlphaB), 1e-9 * s.biceps_force_N);

  eq::SolveOptions o;
  o.theta0_deg = 65.0;
  const eq::Answer inside = engine.forward({kAlphaB, kAlphaT, s.force_N}, o);
  EXPECT_FALSE(inside.converged);  // iterates clamped to the grid: pinned at 62.5°
  EXPECT_DOUBLE_EQ(inside.theta_deg, 62.5);
  o.beyond_grid = true;
  const eq::Answer beyond = engine.forward({kAlphaB, kAlphaT, s.force_N}, o);
  ASSERT_TRUE(beyond.converged) << beyond.message;
  EXPECT_NEAR(beyond.theta_deg, 60.0, 1e-6);
  EXPECT_LE(std::abs(beyond.moment_Nmm), 1e-5);
  EXPECT_TRUE(beyond.source == "live") << beyond.source;
  EXPECT_GT(beyond.fe_solves, 0);
}

TEST(LiveForceSource, FillTableHolesInterpolatesAlongThetaThenAlpha) {
  const std::vector<double> theta{10, 20, 40}, alpha{0, 0.5, 1};
  eq::RowMatrixXd f(3, 3);
  f << 1, 10, 100,  //
      2, 20, 200,   //
      4, 40, 400;
  eq::RowMatrixXu8 ok = eq::RowMatrixXu8::Ones(3, 3);
  ok(1, 0) = 0;                     // interior hole: linear in θ between 1 and 4 → 2
  ok(2, 1) = 0;                     // end hole: the nearest good node → 20
  ok(0, 2) = ok(1, 2) = ok(2, 2) = 0;  // a whole α column: along α from the filled columns
  f(1, 0) = std::nan("");
  const eq::RowMatrixXd g = model::fill_table_holes(theta, alpha, f, ok);
  EXPECT_DOUBLE_EQ(g(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(g(2, 1), 20.0);
  EXPECT_DOUBLE_EQ(g(0, 2), 10.0);  // α = 1 beyond the last good column (α = 0.5): its value
  EXPECT_DOUBLE_EQ(g(2, 2), 20.0);
  EXPECT_DOUBLE_EQ(g(0, 0), 1.0);   // good nodes untouched
  const eq::RowMatrixXd none = model::fill_table_holes(theta, alpha, f, eq::RowMatrixXu8::Zero(3, 3));
  EXPECT_EQ(none.cwiseAbs().maxCoeff(), 0.0);
}

TEST(LiveForceSource, FailedLiveSolveIsAnErrorNeverData) {
  model::LoadedModel m = model::load_model_config(coarse_model_path());
  m.config.solver.newton.max_iterations = 1;  // the pre-stretch ramp cannot converge in one step
  m.config.solver.newton.max_cutbacks = 0;
  // The paper's table: another model's hash, so every force is live.
  const eq::ForceTable paper = eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv");
  LiveForceSource live(paper, m, LiveForceSource::Mode::fallback);
  EXPECT_THROW(live.evaluate(kTheta, kAlphaB, kAlphaT), NotConverged);
  // Both muscles were solved before the failure was reported, on any number of cores.
  EXPECT_EQ(live.fe_solves(), 2);
  const eq::Engine engine(std::shared_ptr<const eq::ForceSource>(&live, [](const eq::ForceSource*) {}));
  EXPECT_THROW(engine.state({kTheta, kAlphaB, kAlphaT}, {}), NotConverged);
}

// `--live`: the table's answer predicts, live FE corrects. On the table's own model
// the live root is within 0.05° of the table's (2.5° × 0.1 grid) after at most 3 live
// evaluations, and |M| <= 1e-3 N·mm holds for direct FE solves at the answer.
TEST(LiveEquilibrium, AgreesWithTheTableInAtMostThreeLiveEvaluations) {
  const auto& c = coarse();
  const auto table = std::make_shared<const eq::Engine>(std::make_shared<eq::TableForceSource>(c.table, c.model.sha256));
  const auto live_source = source(c.table, LiveForceSource::Mode::live);
  const eq::PredictorCorrector pc(table, std::make_shared<const eq::Engine>(live_source));
  eq::SolveOptions o;
  o.tol_Nmm = eq::kLiveTol_Nmm;
  const double F = table_force_N();

  const eq::Answer t = table->forward({kAlphaB, kAlphaT, F}, {});
  const eq::Answer a = pc.forward({kAlphaB, kAlphaT, F}, o);
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_EQ(a.source, "live");
  ASSERT_TRUE(a.prediction && a.prediction->converged);
  EXPECT_DOUBLE_EQ(a.prediction->value, t.theta_deg);
  EXPECT_NEAR(a.theta_deg, t.theta_deg, 0.05);
  EXPECT_NE(a.theta_deg, t.theta_deg);  // a real correction, not the table's number passed through
  EXPECT_LE(a.iterations, 3);
  EXPECT_LE(a.fe_solves, 2 * a.iterations);
  EXPECT_LE(std::abs(a.moment_Nmm), 1e-3);
  EXPECT_LE(std::abs(direct_moment_Nmm(a.theta_deg, kAlphaB, kAlphaT, F)), 1e-3 + 1e-5);
  std::printf("[ live     ] forward: table %.6f deg, live %.6f deg (diff %.2e), %d live evaluations, %d FE solves, "
              "|M| %.1e N*mm, %.2f s\n",
              t.theta_deg, a.theta_deg, a.theta_deg - t.theta_deg, a.iterations, a.fe_solves, std::abs(a.moment_Nmm),
              a.wall_s);

  // Inverse: the triceps activation at kTheta; only the triceps state changes between
  // evaluations, so the biceps is solved once (or is cached from the forward solve).
  const eq::InverseQuery iq{eq::Muscle::triceps, kTheta, kAlphaB, F};
  const eq::Answer ti = table->inverse(iq, {});
  const eq::Answer ai = pc.inverse(iq, o);
  ASSERT_TRUE(ai.converged) << ai.message;
  EXPECT_NEAR(ai.alpha_t, ti.alpha_t, 0.01);
  EXPECT_LE(ai.iterations, 3);
  EXPECT_LE(ai.fe_solves, ai.iterations + 1);
  EXPECT_LE(std::abs(ai.moment_Nmm), 1e-3);
  std::printf("[ live     ] inverse: table alpha_t %.6f, live %.6f (diff %.2e), %d live evaluations, %d FE solves\n",
              ti.alpha_t, ai.alpha_t, ai.alpha_t - ti.alpha_t, ai.iterations, ai.fe_solves);

  // State (eq. 35): one live evaluation, both muscles as a direct solve gives them.
  const eq::Answer as = pc.state({kTheta, kAlphaB, kAlphaT}, o);
  EXPECT_EQ(as.source, "live");
  const double b = direct_force_N("biceps", kTheta, kAlphaB);
  EXPECT_NEAR(as.biceps_force_N, b, 1e-9 * b);
  EXPECT_NEAR(as.force_N, F, 0.05 * std::abs(F) + 0.1);
}

// The continuum moment live: a live FE solve's hinge moment at a table node is the table's
// (another continuation path, the same equilibrium), and a continuum equilibrium on live FE
// agrees with the table's continuum equilibrium.
TEST(LiveForceSource, LiveHingeMomentAtANodeIsTheTables) {
  const auto& c = coarse();
  ASSERT_EQ(c.table.biceps.hinge_moment_Nmm.size(), c.table.biceps.force_N.size());
  const auto live = source(c.table, LiveForceSource::Mode::live);
  ASSERT_TRUE(live->has_hinge_moments());
  // θ = 65° (index 1); α_B = 0.1 (index 1), α_T = 0.2 (index 2).
  const eq::ForceSample s = live->evaluate_with_hinge_moments(65.0, 0.1, 0.2);
  ASSERT_TRUE(s.has_hinge_moments && s.biceps_live && s.triceps_live);
  EXPECT_EQ(s.fe_solves, 2);  // force and hinge moment of a muscle come from one solve
  const double mb = c.table.biceps.hinge_moment_Nmm(1, 1), mt = c.table.triceps.hinge_moment_Nmm(1, 2);
  EXPECT_GT(mb, 0.0);
  EXPECT_LT(mt, 0.0);
  EXPECT_NEAR(s.biceps_moment.value, mb, 1e-6 * std::abs(mb) + 1e-3);
  EXPECT_NEAR(s.triceps_moment.value, mt, 1e-6 * std::abs(mt) + 1e-3);
  EXPECT_NEAR(s.biceps.value, c.table.biceps.force_N(1, 1), 1e-6 * c.table.biceps.force_N(1, 1));
  // The table's own interpolated moment at that node is the stored value.
  const eq::ForceSample tab = eq::TableForceSource(c.table).evaluate_with_hinge_moments(65.0, 0.1, 0.2);
  EXPECT_NEAR(tab.biceps_moment.value, mb, 1e-12 * std::abs(mb));
}

TEST(LiveEquilibrium, ContinuumBalanceOnLiveFeAgreesWithTheTables) {
  const auto& c = coarse();
  const auto table = std::make_shared<const eq::Engine>(std::make_shared<eq::TableForceSource>(c.table, c.model.sha256));
  const eq::PredictorCorrector pc(table, std::make_shared<const eq::Engine>(source(c.table, LiveForceSource::Mode::live)));
  eq::SolveOptions o;
  o.moment = eq::MomentMode::continuum;
  const double F = table->state({kTheta, kAlphaB, kAlphaT}, o).force_N;  // the table's continuum root is kTheta
  const eq::Answer t = table->forward({kAlphaB, kAlphaT, F}, o);
  ASSERT_TRUE(t.converged) << t.message;
  EXPECT_NEAR(t.theta_deg, kTheta, 1e-6);
  o.tol_Nmm = eq::kLiveTol_Nmm;
  const eq::Answer a = pc.forward({kAlphaB, kAlphaT, F}, o);
  ASSERT_TRUE(a.converged) << a.message;
  EXPECT_EQ(a.moment, eq::MomentMode::continuum);
  EXPECT_EQ(a.source, "live");
  EXPECT_NEAR(a.theta_deg, t.theta_deg, 0.05);
  EXPECT_LE(std::abs(a.moment_Nmm), 1e-3);
  // Direct FE solves at the answer: their hinge moments balance F·l_F.
  model::MuscleModel b(c.model.config, "biceps"), tr(c.model.config, "triceps");
  const model::MuscleState sb = b.solve(a.theta_deg, kAlphaB), st = tr.solve(a.theta_deg, kAlphaT);
  ASSERT_TRUE(sb.converged && st.converged);
  const double lF = -c.model.config.forearm_length_mm * std::sin(a.theta_deg * std::numbers::pi / 180.0);  // docs/model.md §1
  EXPECT_LE(std::abs(sb.hinge_moment_Nmm + st.hinge_moment_Nmm + F * lF),
            1e-3 + 1e-6 * (std::abs(sb.hinge_moment_Nmm) + std::abs(st.hinge_moment_Nmm)));
  std::printf("[ live     ] continuum forward: table %.6f deg, live %.6f deg (diff %.2e), %d live evaluations\n",
              t.theta_deg, a.theta_deg, a.theta_deg - t.theta_deg, a.iterations);
}
