// `elbow muscle-force`, `elbow lever-arms` and `elbow calibrate` on the real binary: bad input
// exits 2 with one line before any FE work; lever-arms reports the paper's polynomials.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using elbow::cli_test::expect_bad_input;
using elbow::cli_test::run_elbow;

TEST(MuscleCli, BadInputExitsTwoWithOneLine) {
  expect_bad_input("muscle-force --muscle biceps --theta 5 --alpha 0.5");
  expect_bad_input("muscle-force --muscle biceps --theta 70 --alpha 1.5");
  expect_bad_input("muscle-force --muscle biceps --theta nan --alpha 0.5");
  expect_bad_input("muscle-force --muscle deltoid --theta 70 --alpha 0.5");
  expect_bad_input("muscle-force --muscle biceps --theta 70 --alpha 0.5 --model /nonexistent.toml");
  expect_bad_input("muscle-force --muscle biceps --theta 70 --alpha 0.5 --bogus");
  expect_bad_input("muscle-force --muscle biceps --theta 70");
  expect_bad_input("lever-arms --model /nonexistent.toml");
  expect_bad_input("calibrate --check --muscles deltoid");
  expect_bad_input("calibrate --check --theta 5:20:5");
  expect_bad_input("calibrate --max-evaluations 0");
  expect_bad_input("calibrate --reference-weight -1");
  expect_bad_input("calibrate --reference-weight nan");
  expect_bad_input("calibrate --check --reference-weight 0.5");
}

TEST(MuscleCli, LeverArmsListThePaperPolynomialsBesideTheModel) {
  const auto r = run_elbow("lever-arms --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 29u);  // 10..150 by 5
  const auto& at70 = j["rows"][12];
  EXPECT_DOUBLE_EQ(at70["theta_deg"].get<double>(), 70.0);
  // docs/model.md §2 at 70°: l_B = 40.2, l_T = −25.5 mm (polynomials, eqs. 25–26).
  EXPECT_NEAR(at70["paper_biceps_mm"].get<double>(), 40.19, 0.01);
  EXPECT_NEAR(at70["paper_triceps_mm"].get<double>(), -25.49, 0.01);
  // The model's own lever arms: a flexor and an extensor at 70°.
  EXPECT_GT(at70["biceps_mm"].get<double>(), 0.0);
  EXPECT_LT(at70["triceps_mm"].get<double>(), 0.0);
}
