// `--moment lever-arm|continuum` of the real `elbow` binary: bad input (an unknown mode, a
// table without hinge moments) is one line and exit 2 before any work; every answer's JSON
// names its balance; the continuum answer on a synthetic table is the lever-arm answer of the
// table whose forces are scaled as its hinge moments are; `compare --moment both` shows both
// balances and their difference, and writes the effective lever arms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "equilibrium/lever_arms.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "tests/coarse_model_text.hpp"
#include "tests/scratch_dir.hpp"
#include "tests/synthetic_moment_table.hpp"

namespace {

using elbow::cli_test::CliRun;
using elbow::cli_test::expect_bad_input;
using elbow::cli_test::run_elbow;
using nlohmann::json;

constexpr double kB = 0.8, kT = 1.1;  // hinge moment = k·F·l on the "continuum" table

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_cli_continuum_");
  return dir.file(name);
}

std::string written(const std::string& name, const elbow::eq::ForceTable& t) {
  const std::string p = scratch(name);
  elbow::eq::write_table(p, t);
  return p;
}

const std::string& continuum_table() {
  static const std::string p = written("k.h5", elbow::testing::synthetic_moment_table(kB, kT));
  return p;
}
const std::string& scaled_table() {  // forces scaled by k, hinge moments F·l
  static const std::string p = written("scaled.h5", elbow::testing::synthetic_moment_table(1.0, 1.0, kB, kT));
  return p;
}
// The paper's tables with hinge moments k·F·l(θ) at every node (k = 0.95 for the biceps, 1 for
// the triceps): every paper scenario has an equilibrium in both balances.
constexpr double kPaperB = 0.95;
const std::string& paper_with_hinge_moments() {
  static const std::string p = [] {
    elbow::eq::ForceTable t = elbow::eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv");
    const auto levers = elbow::eq::LeverArms::paper_polynomial();
    for (elbow::eq::MuscleTable* m : {&t.biceps, &t.triceps}) {
      m->hinge_moment_Nmm = m->force_N;
      for (Eigen::Index i = 0; i < m->force_N.rows(); ++i) {
        const auto l = levers.evaluate(t.theta_deg[std::size_t(i)]);
        m->hinge_moment_Nmm.row(i) *= m == &t.biceps ? kPaperB * l.biceps_mm : l.triceps_mm;
      }
    }
    return written("paper_hinge.h5", t);
  }();
  return p;
}

const std::string& paper_table() {
  static const std::string p = elbow::cli_test::import_paper_table(scratch("paper.h5"));
  return p;
}

const std::string& coarse_model() {
  static const std::string p = [] {
    const std::string out = scratch("coarse.toml");
    std::ofstream(out) << elbow::testing::coarse_model_text(
        elbow::cli_test::slurp(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml"));
    return out;
  }();
  return p;
}

json solve_json(const std::string& args) {
  const CliRun r = run_elbow(args + " --json");
  EXPECT_EQ(r.code, 0) << args << "\n" << r.err;
  return r.code == 0 ? json::parse(r.out) : json::object();
}

}  // namespace

TEST(CliContinuum, BadInputIsOneLineExitTwo) {
  const std::string q = " --alpha-b 0.8858 --alpha-t 0.29 --force 44";
  expect_bad_input("solve forward --table " + paper_table() + " --moment continuum" + q);  // no hinge moments
  expect_bad_input("solve forward --table " + continuum_table() + " --moment lever_arm" + q);
  expect_bad_input("solve state --table " + paper_table() + " --moment continuum --theta 70 --alpha-b 0.8 --alpha-t 0.3");
  expect_bad_input("solve inverse --table " + paper_table() +
                   " --moment continuum --muscle triceps --theta 70 --alpha-b 0.8 --force 22");
  const std::string batch = scratch("batch.csv");
  std::ofstream(batch) << "alpha_b,alpha_t,force_N\n0.8858,0.29,44\n0.32,0.29,44\n";
  expect_bad_input("solve forward --table " + paper_table() + " --moment continuum --batch " + batch);
  const std::string series = scratch("series.csv");
  std::ofstream(series) << "t,alpha_b,alpha_t,force_N\n1,0.8858,0.29,44\n";
  expect_bad_input("solve series --table " + paper_table() + " --moment continuum --input " + series);
  // compare refuses before any FE solve.
  expect_bad_input("compare --moment sideways --table " + continuum_table() + " --model " + coarse_model());
  expect_bad_input("compare --moment continuum --table " + paper_table() + " --model " + coarse_model());
  expect_bad_input("compare --moment both --table " + paper_table() + " --model " + coarse_model());
  expect_bad_input("compare --effective-lever-arms " + scratch("e.csv") + " --table " + paper_table() + " --model " +
                   coarse_model());
  EXPECT_FALSE(std::filesystem::exists(scratch("e.csv")));
}

TEST(CliContinuum, EveryAnswerNamesItsBalanceAndContinuumUsesTheHingeMoments) {
  const std::string q = " --alpha-b 0.5 --alpha-t 0.5 --force 25";
  const json lever = solve_json("solve forward --table " + continuum_table() + q);
  const json cont = solve_json("solve forward --table " + continuum_table() + " --moment continuum" + q);
  const json scaled = solve_json("solve forward --table " + scaled_table() + " --moment lever-arm" + q);
  EXPECT_EQ(lever["moment"], "lever-arm");
  EXPECT_EQ(cont["moment"], "continuum");
  EXPECT_NEAR(cont["theta_deg"].get<double>(), scaled["theta_deg"].get<double>(), 1e-9);
  EXPECT_GT(std::abs(cont["theta_deg"].get<double>() - lever["theta_deg"].get<double>()), 0.5);
  const double Bl = cont["biceps_force_N"].get<double>() * cont["lever_arms_mm"]["biceps"].get<double>();
  EXPECT_NEAR(cont["muscle_moments_Nmm"]["biceps"].get<double>(), kB * Bl, 1e-9 * std::abs(Bl));
  const std::string st = " --theta 70 --alpha-b 0.8858 --alpha-t 0.29";
  EXPECT_NEAR(solve_json("solve state --table " + continuum_table() + " --moment continuum" + st)["force_N"].get<double>(),
              solve_json("solve state --table " + scaled_table() + st)["force_N"].get<double>(), 1e-9);
  const CliRun text = run_elbow("solve forward --table " + continuum_table() + " --moment continuum" + q);
  EXPECT_NE(text.out.find(", moment continuum"), std::string::npos) << text.out;
}

TEST(CliContinuum, CompareBothShowsEachBalanceTheirDifferenceAndTheEffectiveLeverArms) {
  const std::string levers = scratch("effective.csv");
  const std::string on = " --table " + paper_with_hinge_moments() + " --model " + coarse_model();
  const CliRun r = run_elbow("compare --moment both --json --effective-lever-arms " + levers + on);
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["moment"], "both");
  const auto& a = j["lever-arm"]["rows"];
  const auto& c = j["continuum"]["rows"];
  ASSERT_EQ(a.size(), 7u);
  ASSERT_EQ(c.size(), 7u);
  ASSERT_EQ(j["continuum_minus_lever_arm"].size(), 7u);
  EXPECT_NEAR(a[4]["table"]["value"].get<double>(), 57.4747, 1e-3);  // the paper's tables, lever-arm
  double largest = 0.0;
  for (std::size_t k = 0; k < 7; ++k) {
    ASSERT_TRUE(a[k]["table"]["converged"].get<bool>() && c[k]["table"]["converged"].get<bool>()) << k;
    const double d = c[k]["table"]["value"].get<double>() - a[k]["table"]["value"].get<double>();
    EXPECT_NEAR(j["continuum_minus_lever_arm"][k]["table"].get<double>(), d, 1e-12) << k;
    if (a[k]["quantity"] == "theta_deg" && std::abs(d) > std::abs(largest)) largest = d;
  }
  // A weaker flexing (biceps) moment balances at a more extended elbow: each Table 5 angle is
  // smaller in the continuum balance.
  for (std::size_t k = 4; k < 7; ++k)
    EXPECT_LT(c[k]["table"]["value"].get<double>(), a[k]["table"]["value"].get<double>() - 0.5) << k;
  EXPECT_DOUBLE_EQ(j["largest_angle_difference_deg"]["table"]["value"].get<double>(), largest);
  // The continuum side's Table 5 step 1 is what `solve forward --moment continuum` gives.
  const json t5 = solve_json("solve forward --moment continuum --method secant --theta0 60 --table " +
                             paper_with_hinge_moments() + " --alpha-b 0.8858 --alpha-t 0.29 --force 44");
  EXPECT_NEAR(c[4]["table"]["value"].get<double>(), t5["theta_deg"].get<double>(), 1e-9);

  std::ifstream in(levers);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header, "muscle,alpha,theta_deg,converged,force_N,hinge_moment_Nmm,effective_lever_mm,tendon_excursion_lever_mm");
  int rows = 0;
  const auto levers_at = elbow::eq::LeverArms::paper_polynomial();
  while (std::getline(in, row)) {
    ++rows;
    const bool biceps = row.rfind("biceps,", 0) == 0;
    const std::size_t c1 = row.find(','), c2 = row.find(',', c1 + 1), c3 = row.find(',', c2 + 1);
    const double theta = std::stod(row.substr(c2 + 1, c3 - c2 - 1));
    const auto last = row.rfind(','), before = row.rfind(',', last - 1);
    const auto l = levers_at.evaluate(theta);
    const double lever = biceps ? l.biceps_mm : l.triceps_mm;
    EXPECT_NEAR(std::stod(row.substr(last + 1)), lever, 1e-6) << row;
    EXPECT_NEAR(std::stod(row.substr(before + 1, last - before - 1)), (biceps ? kPaperB : 1.0) * lever, 1e-6) << row;
  }
  EXPECT_GT(rows, 100);

  const CliRun csv = run_elbow("compare --moment both --csv" + on);
  EXPECT_EQ(csv.out.rfind("scenario,quantity,paper_value,lever_arm_table,continuum_table,table_difference,", 0), 0u)
      << csv.out;
  EXPECT_EQ(elbow::cli_test::count_lines(csv.out), 8);
  const CliRun text = run_elbow("compare --moment both" + on);
  for (const char* s : {"lever-arm", "continuum - lever-arm", "largest angle difference (table)", "Table 5 t=3"})
    EXPECT_NE(text.out.find(s), std::string::npos) << s << "\n" << text.out;
}
