// `elbow material` end to end: the real binary, its JSON/CSV output against the library,
// and the exit code / one-line message contract for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "fe_core/material.hpp"

using namespace elbow::cli_test;

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) parts.push_back(item);
  return parts;
}

}  // namespace

TEST(MaterialCli, JsonMatchesLibrary) {
  using namespace elbow::fe;
  struct Q {
    const char* muscle;
    double gm;
    int gst;
    double alpha, L;
  };
  const Q qs[] = {{"triceps", 1.0, 0, 1.0, 1.3},  {"biceps", 1.0, 0, 1.0, 1.35}, {"biceps", 0.4, 0, 0.5, 1.1},
                  {"triceps", 0.0, 0, 0.7, 1.05}, {"biceps", 1.0, 1, 1.0, 1.2},  {"triceps", 1.0, 0, 0.0, 0.7}};
  for (const Q& q : qs) {
    std::ostringstream args;
    args.precision(17);
    args << "material --muscle " << q.muscle << " --gamma-m " << q.gm << " --gamma-st " << q.gst << " --alpha "
         << q.alpha << " --stretch " << q.L << " --json";
    const CliRun r = run_elbow(args.str());
    ASSERT_EQ(r.code, 0) << args.str() << "\n" << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const MuscleParams p = std::string(q.muscle) == "biceps" ? MuscleParams::biceps() : MuscleParams::triceps();
    TissuePoint pt;
    pt.gamma_M = q.gm;
    pt.gamma_ST = q.gst;
    const UniaxialStress u = uniaxial_fibre_stress(MuscleLaw(p, q.alpha), pt, q.L);
    EXPECT_EQ(j.at("muscle").get<std::string>(), q.muscle);
    EXPECT_EQ(j.at("stretch").get<double>(), q.L);
    EXPECT_EQ(j.at("alpha").get<double>(), q.alpha);
    EXPECT_EQ(j.at("gamma_m").get<double>(), q.gm);
    EXPECT_EQ(j.at("gamma_st").get<int>(), q.gst);
    // nlohmann writes round-trip precision, so the values agree to the last bit.
    EXPECT_DOUBLE_EQ(j.at("sigma_iso_MPa").get<double>(), u.sigma_iso_MPa) << args.str();
    EXPECT_DOUBLE_EQ(j.at("sigma_passive_MPa").get<double>(), u.sigma_passive_MPa) << args.str();
    EXPECT_DOUBLE_EQ(j.at("sigma_active_MPa").get<double>(), u.sigma_active_MPa) << args.str();
    EXPECT_DOUBLE_EQ(j.at("sigma_total_MPa").get<double>(), u.sigma_total_MPa) << args.str();
  }
}

TEST(MaterialCli, DefaultsArePassiveMuscle) {
  const CliRun r = run_elbow("material --muscle triceps --stretch 1.3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("alpha").get<double>(), 0.0);
  EXPECT_EQ(j.at("gamma_m").get<double>(), 1.0);
  EXPECT_EQ(j.at("gamma_st").get<int>(), 0);
  EXPECT_EQ(j.at("sigma_active_MPa").get<double>(), 0.0);
  EXPECT_NEAR(j.at("sigma_passive_MPa").get<double>(), 4.02e-7 * (std::pow(1.3, 38.5) - 1.0), 1e-15);
}

TEST(MaterialCli, PlainOutputIsOneLine) {
  const CliRun r = run_elbow("material --muscle biceps --alpha 1 --stretch 1.35");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("biceps"), std::string::npos);
  EXPECT_NE(r.out.find("total"), std::string::npos);
}

TEST(MaterialCli, CsvRangeReproducesFigureOneGrid) {
  const CliRun r = run_elbow("material --muscle triceps --alpha 1 --stretch 0.6:1.8:0.01");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> lines = split(r.out, '\n');
  ASSERT_EQ(lines.size(), 122u);  // header + 121 rows, both ends included despite 1.2/0.01 drift
  EXPECT_EQ(lines[0], "stretch,sigma_iso_MPa,sigma_passive_MPa,sigma_active_MPa,sigma_total_MPa");
  const elbow::fe::MuscleLaw law(elbow::fe::MuscleParams::triceps(), 1.0);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = split(lines[i], ',');
    ASSERT_EQ(f.size(), 5u) << lines[i];
    const double L = std::stod(f[0]);
    EXPECT_NEAR(L, 0.6 + 0.01 * static_cast<double>(i - 1), 1e-12);
    const elbow::fe::UniaxialStress u = elbow::fe::uniaxial_fibre_stress(law, elbow::fe::TissuePoint{}, L);
    const double want[4] = {u.sigma_iso_MPa, u.sigma_passive_MPa, u.sigma_active_MPa, u.sigma_total_MPa};
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(std::stod(f[k + 1]), want[k], 1e-11 * std::max(1e-3, std::abs(want[k]))) << lines[i];
    }
  }
  EXPECT_EQ(split(lines.back(), ',')[0], "1.8");
  // Peak of the active curve at λ_opt = 1.3 (row 71).
  EXPECT_NEAR(std::stod(split(lines[71], ',')[3]), 0.3, 1e-12);

  const CliRun one = run_elbow("material --muscle biceps --stretch 1:1:0.1");
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_EQ(count_lines(one.out), 2);  // header + the single point A = B
  const CliRun three = run_elbow("material --muscle biceps --stretch 1:1.25:0.1");
  ASSERT_EQ(three.code, 0) << three.err;
  EXPECT_EQ(count_lines(three.out), 4);  // 1.0, 1.1, 1.2 (1.3 > B)
}

TEST(MaterialCli, JsonRangeIsArray) {
  const CliRun r = run_elbow("material --muscle biceps --stretch 1.1:1.3:0.1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[2].at("stretch").get<double>(), 1.3);
}

TEST(MaterialCli, BadInputExitsTwoWithOneLine) {
  const char* bad[] = {
      "material --muscle deltoid --stretch 1.2",               // unknown muscle
      "material --muscle biceps --stretch nan",                 // NaN
      "material --muscle biceps --stretch NAN",                 // NaN, other spelling
      "material --muscle biceps --stretch inf",                 // not finite
      "material --muscle biceps --stretch 0",                   // L <= 0
      "material --muscle biceps --stretch -1.5",                // L <= 0
      "material --muscle biceps --stretch 1.2x",                // trailing junk
      "material --muscle biceps --stretch 1.2 --alpha 1.5",     // α > 1
      "material --muscle biceps --stretch 1.2 --alpha -0.1",    // α < 0
      "material --muscle biceps --stretch 1.2 --alpha nan",     // α NaN
      "material --muscle biceps --stretch 1.2 --gamma-m 1.01",  // γM > 1
      "material --muscle biceps --stretch 1.2 --gamma-m -0.5",  // γM < 0
      "material --muscle biceps --stretch 1.2 --gamma-m nan",   // γM NaN
      "material --muscle biceps --stretch 1.2 --gamma-st 0.5",  // γST not 0/1
      "material --muscle biceps --stretch 1.2 --gamma-st 2",    // γST not 0/1
      "material --muscle biceps --stretch 1:2",                 // malformed range
      "material --muscle biceps --stretch 1:2:0.1:4",           // malformed range
      "material --muscle biceps --stretch a:2:0.1",             // malformed range
      "material --muscle biceps --stretch 1:nan:0.1",           // NaN in range
      "material --muscle biceps --stretch 0:2:0.1",             // range starts at L <= 0
      "material --muscle biceps --stretch 1:2:0",               // STEP <= 0
      "material --muscle biceps --stretch 1:2:-0.1",            // STEP <= 0
      "material --muscle biceps --stretch 2:1:0.1",             // B < A
      "material --muscle biceps",                               // no stretch
      "material --stretch 1.2",                                 // no muscle
  };
  for (const char* args : bad) expect_bad_input(args);
}
