// The real `elbow` binary with live FE: the fallback on a table made from another model (the
// paper's, imported) and a coarse-mesh model, --live, `compare`, the default table, and the
// bad-input contract of the new flags. Inputs are derived from the model's own live state, so
// the tests hold for any calibration of data/upper_limb.toml.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "tests/coarse_model_text.hpp"
#include "tests/scratch_dir.hpp"

namespace {

using nlohmann::json;
using elbow::cli_test::CliRun;
using elbow::cli_test::expect_bad_input;
using elbow::cli_test::run_elbow;

std::string scratch(const std::string& name) {
  static const elbow::testing::ScratchDir dir("elbow_cli_live_");
  return dir.file(name);
}

std::string write_file(const std::string& name, const std::string& text) {
  return elbow::cli_test::write_text(scratch(name), text);
}

// The paper's tables: model_sha256 is the CSV's, so for the FE model every force is live.
const std::string& paper_table() {
  static const std::string path = elbow::cli_test::import_paper_table(scratch("paper.h5"));
  return path;
}

// The shipped model on a coarse mesh (each FE solve a fraction of a second) and without contact. These tests compare equilibria
// reached along different paths (cold at 60°, or by secant steps from elsewhere) to 1e-4°.
// With penalty contact the coarse triceps has neighbouring equilibria near 60° whose forces
// differ by about 0.2 N (5 N·mm, 0.02°) depending on the path,
// which is a property of the contact model, not of the live solve these tests are about.
const std::string& coarse_model() {
  static const std::string path = [] {
    std::string text = elbow::cli_test::slurp(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml");
    text = elbow::testing::coarse_model_text(text);
    const std::string contact_on = "[contact]\nenabled = true";
    const std::size_t at = text.find(contact_on);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) text.replace(at, contact_on.size(), "[contact]\nenabled = false");
    return write_file("coarse.toml", text);
  }();
  return path;
}

std::string on_paper() { return " --table " + paper_table() + " --model " + coarse_model(); }

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// F by eq. 35 from live FE at θ = 60°, α_B = 0.5, α_T = 0.3: the live model's equilibrium
// of the forward query with this F is at 60°.
double live_force_at_60() {
  static const double F = [] {
    const CliRun r = run_elbow("solve state --theta 60 --alpha-b 0.5 --alpha-t 0.3 --live --json" + on_paper());
    EXPECT_EQ(r.code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["source"], "live");
    EXPECT_EQ(j["fe_solves"], 2);
    return j["force_N"].get<double>();
  }();
  return F;
}

}  // namespace

TEST(CliLive, BadInputIsOneLineExitTwo) {
  const std::string forward = "solve forward --alpha-b 0.5 --alpha-t 0.3 --force 10";
  const std::string not_model = write_file("not_a_model.txt", "not a model\n");
  const std::string broken = write_file("broken.toml", "[model\nreference_angle_deg = 60\n");
  expect_bad_input("compare --bogus");
  expect_bad_input("compare --table " + scratch("nope.h5") + " --model " + coarse_model());
  expect_bad_input("compare --table " + paper_table() + " --model " + not_model);  // not a model configuration
  expect_bad_input("compare --table " + paper_table() + " --model " + broken);
  expect_bad_input("compare --json --csv" + on_paper());
  expect_bad_input("compare --tol 0" + on_paper());
  expect_bad_input("compare --method bisect" + on_paper());
  expect_bad_input(forward + " --live --table " + scratch("nope.h5") + " --model " + coarse_model());
  expect_bad_input(forward + " --live --no-live-fallback" + on_paper());
  expect_bad_input(forward + " --live --bogus" + on_paper());
  expect_bad_input(forward + " --live --table " + paper_table() + " --model " + not_model);
  expect_bad_input(forward + " --live --table " + paper_table() + " --model " + broken);
  expect_bad_input(forward + " --beyond-grid --table " + paper_table());  // no model to solve off the grid
  expect_bad_input("solve state --theta 60 --alpha-b 0.5 --alpha-t 0.3 --live --model " + scratch("nope.toml") +
                   " --table " + paper_table());
}

TEST(CliLive, DefaultTableIsUsedWithoutTableOrNamedWhenMissing) {
  const std::string state = "solve state --theta 70 --alpha-b 0.8858 --alpha-t 0.29 --no-live-fallback --json";
  const std::string path = std::string(ELBOW_SOURCE_DIR) + "/data/elbow_table.h5";
  if (std::filesystem::exists(path)) {
    // Shipped: it is read, with the default model as the expected model.
    const CliRun r = run_elbow(state);
    EXPECT_TRUE(r.code == 0 || r.code == 3) << r.err;
    if (r.code == 0) {
      EXPECT_EQ(json::parse(r.out)["source"], "table");
    }
  } else {
    expect_bad_input(state);
    const CliRun r = run_elbow(state);
    EXPECT_NE(r.err.find("no --table given and the default table data/elbow_table.h5 is missing; run"),
              std::string::npos)
        << r.err;
    expect_bad_input("compare");
  }
}

TEST(CliLive, ForeignTableFallsBackToLiveFeAndLiveAgrees) {
  const double F = live_force_at_60();
  const std::string q = "solve forward --alpha-b 0.5 --alpha-t 0.3 --force " + num(F) + on_paper();
  // Fallback (on by default with a model): every force live, Newton with the table's slopes.
  const CliRun fb = run_elbow(q + " --theta0 65 --json");
  ASSERT_EQ(fb.code, 0) << fb.err;
  const json jf = json::parse(fb.out);
  EXPECT_EQ(jf["source"], "live");
  EXPECT_TRUE(jf["trusted"].get<bool>());
  EXPECT_GE(jf["fe_solves"].get<int>(), 4);
  EXPECT_LE(std::abs(jf["moment_Nmm"].get<double>()), 1e-5);
  EXPECT_NEAR(jf["theta_deg"].get<double>(), 60.0, 1e-4);
  EXPECT_FALSE(jf.contains("prediction"));
  // Without the fallback the foreign table is untrusted: exit 3, one line, no result.
  const CliRun no = run_elbow(q + " --theta0 65 --no-live-fallback");
  EXPECT_EQ(no.code, 3);
  EXPECT_TRUE(no.out.empty()) << no.out;
  EXPECT_EQ(elbow::cli_test::count_lines(no.err), 1) << no.err;
  // --live: predicted by the (foreign) table, corrected on live FE to the same root.
  const CliRun lv = run_elbow(q + " --live --json --history");
  ASSERT_EQ(lv.code, 0) << lv.err;
  const json jl = json::parse(lv.out);
  EXPECT_EQ(jl["source"], "live");
  EXPECT_EQ(jl["method"], "secant");
  EXPECT_NEAR(jl["theta_deg"].get<double>(), 60.0, 1e-4);
  EXPECT_LE(std::abs(jl["moment_Nmm"].get<double>()), 1e-3);
  ASSERT_TRUE(jl.contains("prediction"));
  EXPECT_TRUE(jl["prediction"]["converged"].get<bool>());
  EXPECT_FALSE(jl["prediction"]["trusted"].get<bool>());  // another model's table
  EXPECT_EQ(jl["history"].size(), jl["iterations"].get<std::size_t>());
  EXPECT_LE(jl["fe_solves"].get<int>(), 2 * jl["iterations"].get<int>());
  EXPECT_GT(jl["wall_s"].get<double>(), 0.0);
  // Text output names the source and the FE solves.
  const CliRun tx = run_elbow(q + " --live");
  ASSERT_EQ(tx.code, 0) << tx.err;
  EXPECT_NE(tx.out.find("source live, "), std::string::npos) << tx.out;
  EXPECT_NE(tx.out.find(" FE solves"), std::string::npos) << tx.out;
  EXPECT_NE(tx.out.find("predicted by the table"), std::string::npos) << tx.out;
}

TEST(CliLive, LiveSeriesAndInverseStartFromTheTable) {
  const double F = live_force_at_60();
  const std::string in = write_file("steps.csv", "t,alpha_b,alpha_t,force_N\n1,0.5,0.3," + num(F) + "\n2,0.55,0.3," +
                                                     num(F) + "\n");
  const CliRun s = run_elbow("solve series --input " + in + " --live --json" + on_paper());
  ASSERT_EQ(s.code, 0) << s.err;
  std::istringstream lines(s.out);
  std::vector<json> rows;
  for (std::string l; std::getline(lines, l);) rows.push_back(json::parse(l));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_NEAR(rows[0]["theta_deg"].get<double>(), 60.0, 1e-4);
  EXPECT_GT(rows[1]["theta_deg"].get<double>(), 60.0);  // more biceps, more flexion
  for (const auto& r : rows) {
    EXPECT_EQ(r["source"], "live");
    EXPECT_LE(std::abs(r["moment_Nmm"].get<double>()), 1e-3);
  }
  // Inverse: α_T back from θ = 60°; only the triceps changes, the biceps is solved once.
  const CliRun i = run_elbow("solve inverse --muscle triceps --theta 60 --alpha-b 0.5 --force " + num(F) +
                             " --live --json" + on_paper());
  ASSERT_EQ(i.code, 0) << i.err;
  const json ji = json::parse(i.out);
  EXPECT_NEAR(ji["alpha"].get<double>(), 0.3, 1e-5);
  // The biceps once, the triceps once per secant iterate, and once more for the secant's second
  // start (eq. 33) when the table's prediction did not converge (with this model's F the paper's
  // table has no α_T for the query).
  ASSERT_TRUE(ji.contains("prediction"));
  const int extra_start = ji["prediction"]["converged"].get<bool>() ? 0 : 1;
  EXPECT_LE(ji["fe_solves"].get<int>(), ji["iterations"].get<int>() + 1 + extra_start);
}

TEST(CliLive, CompareShowsPaperTableAndLiveSideBySide) {
  const CliRun r = run_elbow("compare --json" + on_paper());
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.err;
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["model_hash_matches"].get<bool>());
  EXPECT_NEAR(j["reference_force_N"].get<double>(), 22.0219, 1e-3);  // F̄ of the paper's tables
  const auto& rows = j["rows"];
  ASSERT_EQ(rows.size(), 7u);
  const char* names[] = {"reference state", "Table 2", "Table 3", "Table 4", "Table 5 t=1", "Table 5 t=2", "Table 5 t=3"};
  // Table column: the paper's tables reproduce their own scenarios (docs/equilibrium.md).
  const double table_values[] = {22.0219, 0.29, 0.8858, 70.0, 57.4747, 38.2734, 50.0993};
  const double paper_values[] = {22.0, 0.29, 0.8858, 70.0, 57.469, 38.273, 50.097};
  bool all = true;
  for (std::size_t k = 0; k < 7; ++k) {
    const auto& row = rows[k];
    EXPECT_EQ(row["scenario"], names[k]);
    EXPECT_DOUBLE_EQ(row["paper"]["value"].get<double>(), paper_values[k]) << names[k];
    ASSERT_TRUE(row["table"]["converged"].get<bool>()) << names[k];
    EXPECT_NEAR(row["table"]["value"].get<double>(), table_values[k], 2e-4) << names[k];
    EXPECT_FALSE(row["table"]["trusted"].get<bool>());
    EXPECT_EQ(row["table"]["fe_solves"], 0);
    const auto& live = row["live"];
    if (live["converged"].get<bool>()) {
      EXPECT_EQ(live["source"], "live") << names[k];
      EXPECT_LE(std::abs(live["moment_Nmm"].get<double>()), 1e-3) << names[k];
      EXPECT_NEAR(row["live_minus_table"].get<double>(),
                  live["value"].get<double>() - row["table"]["value"].get<double>(), 1e-12);
    } else {
      EXPECT_FALSE(live["error"].get<std::string>().empty());
      all = false;
    }
  }
  EXPECT_EQ(r.code, all ? 0 : 3);
  // The live reference state is a live `solve state` of the same model.
  ASSERT_TRUE(rows[0]["live"]["converged"].get<bool>());
  const CliRun s = run_elbow("solve state --theta 70 --alpha-b 0.8858 --alpha-t 0.29 --live --json" + on_paper());
  ASSERT_EQ(s.code, 0);
  EXPECT_NEAR(rows[0]["live"]["value"].get<double>(), json::parse(s.out)["force_N"].get<double>(), 1e-9);
  EXPECT_EQ(rows[0]["live"]["fe_solves"], 2);
}

TEST(CliLive, CompareTextAndCsv) {
  const CliRun t = run_elbow("compare" + on_paper());
  ASSERT_TRUE(t.code == 0 || t.code == 3) << t.err;
  for (const char* s : {"scenario", "paper", "live FE", "Table 2", "Table 5 t=3", "57.4690", "FE solves"})
    EXPECT_NE(t.out.find(s), std::string::npos) << s << "\n" << t.out;
  const CliRun c = run_elbow("compare --csv" + on_paper());
  ASSERT_EQ(c.code, t.code);
  EXPECT_EQ(c.out.rfind("scenario,quantity,paper_value,paper_iterations,table_value,", 0), 0u) << c.out;
  EXPECT_EQ(elbow::cli_test::count_lines(c.out), 8);
  EXPECT_NE(c.out.find("\nTable 4,theta_deg,70,4,"), std::string::npos) << c.out;
}
