// Calibration plumbing that needs no FE solve: the knobs map onto the configuration and
// the calibrated values are written into the model file in place, comments kept.
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "fe_core/errors.hpp"
#include "tabulate/calibration.hpp"
#include "model_text.hpp"

using namespace elbow::model;

namespace {

using elbow::model::testing::default_text;

}  // namespace

TEST(Calibration, KnobsScaleSectionsAndTendonShares) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  const MuscleConfig m = apply_knobs(c.biceps, MuscleKnobs{1.21, 1.5, 0.5, 0.6});
  EXPECT_DOUBLE_EQ(m.material.lambda_pre_M, 1.21);
  EXPECT_DOUBLE_EQ(m.geometry.belly_half_axes_mm[0], 1.5 * c.biceps.geometry.belly_half_axes_mm[0]);
  // The tendons take the section scale and their own on top of it.
  EXPECT_DOUBLE_EQ(m.geometry.tendon_half_axes_mm[1], 1.5 * 0.6 * c.biceps.geometry.tendon_half_axes_mm[1]);
  EXPECT_DOUBLE_EQ(m.geometry.belly_half_axes_mm[1], 1.5 * c.biceps.geometry.belly_half_axes_mm[1]);
  EXPECT_DOUBLE_EQ(m.geometry.origin_tendon_fraction, 0.5 * c.biceps.geometry.origin_tendon_fraction);
  EXPECT_DOUBLE_EQ(m.geometry.insertion_tendon_fraction, 0.5 * c.biceps.geometry.insertion_tendon_fraction);
  // Everything else is untouched.
  EXPECT_EQ(m.geometry.origin_mm, c.biceps.geometry.origin_mm);
  EXPECT_DOUBLE_EQ(m.material.c3_M_MPa, c.biceps.material.c3_M_MPa);
}

TEST(Calibration, WritesValuesInPlaceKeepingCommentsAndOtherMuscle) {
  const std::string text = default_text();
  const LoadedModel before = parse_model_config(text, "before.toml");
  const MuscleConfig m = apply_knobs(before.config.triceps, MuscleKnobs{1.1234, 1.25, 0.8, 0.7});
  const std::string out = write_knobs_into(text, "triceps", m);
  const LoadedModel after = parse_model_config(out, "after.toml");
  EXPECT_NEAR(after.config.triceps.material.lambda_pre_M, 1.1234, 1e-12);
  EXPECT_NEAR(after.config.triceps.geometry.belly_half_axes_mm[0], m.geometry.belly_half_axes_mm[0], 1e-4);
  EXPECT_NEAR(after.config.triceps.geometry.origin_tendon_fraction, m.geometry.origin_tendon_fraction, 1e-6);
  EXPECT_NEAR(after.config.triceps.geometry.tendon_half_axes_mm[1], m.geometry.tendon_half_axes_mm[1], 1e-4);
  // The biceps (same key names in another section) keeps its values.
  EXPECT_DOUBLE_EQ(after.config.biceps.material.lambda_pre_M, before.config.biceps.material.lambda_pre_M);
  EXPECT_EQ(after.config.biceps.geometry.belly_half_axes_mm, before.config.biceps.geometry.belly_half_axes_mm);
  EXPECT_NE(out.find("# wide insertion tendon on the olecranon"), std::string::npos);
  EXPECT_NE(after.sha256, before.sha256);
  EXPECT_THROW(write_knobs_into("[model]\nx = 1\n", "triceps", m), elbow::InputError);
}

namespace {

Comparison one_point(double paper_N, double model_N, bool converged) {
  Comparison c;
  c.points.push_back({70.0, 0.29, paper_N, model_N, converged});
  return c;
}

}  // namespace

TEST(Calibration, ObjectiveAddsTheReferenceStateAsItsOwnTerm) {
  Comparison grid;
  grid.rms_relative = 0.2;
  grid.mean_stretch_all = 1.2;
  CalibrationOptions o;
  o.stretch_weight = 0.05;
  o.reference_weight = 0.5;
  const double ds = (1.2 - 1.071) / 1.071;
  // 400 N against the paper's 500 N: r = -0.2.
  EXPECT_NEAR(calibration_objective(grid, one_point(500.0, 400.0, true), 1.071, o),
              0.04 + 0.5 * 0.04 + 0.05 * ds * ds, 1e-15);
  // A reference state that did not converge is a 100 % miss.
  EXPECT_NEAR(calibration_objective(grid, one_point(500.0, 0.0, false), 1.071, o), 0.04 + 0.5 + 0.05 * ds * ds, 1e-15);
  // Weight 0: sessions 1-8's objective, and no reference point needed.
  o.reference_weight = 0.0;
  EXPECT_NEAR(calibration_objective(grid, Comparison{}, 1.071, o), 0.04 + 0.05 * ds * ds, 1e-15);
  // A failed state at theta_0 (no stretch) never makes the objective NaN.
  grid.mean_stretch_all = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(calibration_objective(grid, Comparison{}, 1.071, o), 0.04 + 0.05, 1e-15);
}

TEST(Calibration, ReferenceStatesAreThePapers) {
  EXPECT_DOUBLE_EQ(paper_reference_state("biceps").theta_deg, 70.0);
  EXPECT_DOUBLE_EQ(paper_reference_state("biceps").alpha, 0.8858);
  EXPECT_DOUBLE_EQ(paper_reference_state("triceps").alpha, 0.29);
}
