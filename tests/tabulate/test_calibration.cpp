// Calibration plumbing that needs no FE solve: the knobs map onto the configuration and
// the calibrated values are written into the model file in place, comments kept.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "model/calibration.hpp"
#include "model_text.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;

namespace {

using elbow::model::testing::default_text;

}  // namespace

TEST(Calibration, KnobsScaleSectionsAndTendonShares) {
  const ModelConfig c = load_model_config(default_model_path()).config;
  const MuscleConfig m = apply_knobs(c.biceps, MuscleKnobs{143.5, 0.91, 0.3, 1.5, 0.5, 0.6});
  EXPECT_DOUBLE_EQ(m.geometry.stress_free_angle_deg, 143.5);
  EXPECT_DOUBLE_EQ(m.material.fibre_slack_M, 0.91);
  EXPECT_DOUBLE_EQ(m.material.connective_share_M, 0.3);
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
  const MuscleConfig m = apply_knobs(before.config.triceps, MuscleKnobs{17.25, 0.8765, 0.4321, 1.25, 0.8, 0.7});
  const std::string out = write_knobs_into(text, "triceps", m);
  const LoadedModel after = parse_model_config(out, "after.toml");
  EXPECT_NEAR(after.config.triceps.material.fibre_slack_M, 0.8765, 1e-12);
  EXPECT_NEAR(after.config.triceps.material.connective_share_M, 0.4321, 1e-12);
  EXPECT_NEAR(after.config.triceps.geometry.stress_free_angle_deg, 17.25, 1e-12);
  // knobs_of reads them back (scales 1: the written file is the new base).
  const MuscleKnobs k = knobs_of(after.config.triceps);
  EXPECT_NEAR(k.fibre_slack, 0.8765, 1e-12);
  EXPECT_EQ(k.section_scale, 1.0);
  EXPECT_NEAR(after.config.triceps.geometry.belly_half_axes_mm[0], m.geometry.belly_half_axes_mm[0], 1e-4);
  EXPECT_NEAR(after.config.triceps.geometry.origin_tendon_fraction, m.geometry.origin_tendon_fraction, 1e-6);
  EXPECT_NEAR(after.config.triceps.geometry.tendon_half_axes_mm[1], m.geometry.tendon_half_axes_mm[1], 1e-4);
  // The biceps (same key names in another section) keeps its values.
  EXPECT_DOUBLE_EQ(after.config.biceps.material.fibre_slack_M, before.config.biceps.material.fibre_slack_M);
  EXPECT_EQ(after.config.biceps.geometry.belly_half_axes_mm, before.config.biceps.geometry.belly_half_axes_mm);
  EXPECT_NE(out.find("# wide insertion tendon on the olecranon"), std::string::npos);
  EXPECT_DOUBLE_EQ(after.config.biceps.geometry.stress_free_angle_deg, before.config.biceps.geometry.stress_free_angle_deg);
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

namespace {

// A 3 θ × 2 α grid with the paper at 100 / 200 / 300 N (α = 0) and 400 / 500 / 600 N (α = 1).
Comparison small_grid(double passive_offset_N, double active_offset_N, bool fail_one = false) {
  Comparison c;
  const double theta[] = {10.0, 80.0, 150.0};
  for (int i = 0; i < 3; ++i) {
    const double p0 = 100.0 * (i + 1), p1 = p0 + 300.0;
    c.points.push_back({theta[i], 0.0, p0, p0 + passive_offset_N, true});
    c.points.push_back({theta[i], 1.0, p1, p1 + passive_offset_N + active_offset_N, !(fail_one && i == 1)});
  }
  return c;
}

}  // namespace

// docs/model.md §8 by hand: e_j = RMS_θ(F − F_paper) / max_θ F_paper; active = the α = 1 column minus
// the α = 0 one, normalised by its own largest paper value (300 N here).
TEST(Calibration, ColumnMetricIsTheSpecificationsByHand) {
  const ColumnErrors e = column_errors(small_grid(30.0, -15.0));
  ASSERT_EQ(e.alpha, (std::vector<double>{0.0, 1.0}));
  EXPECT_NEAR(e.e[0], 30.0 / 300.0, 1e-15);
  EXPECT_NEAR(e.e[1], 15.0 / 600.0, 1e-15);
  EXPECT_NEAR(e.passive, 0.1, 1e-15);
  EXPECT_NEAR(e.active, 15.0 / 300.0, 1e-15);
  EXPECT_NEAR(e.mean_high, 15.0 / 600.0, 1e-15);
  // A point that did not converge costs the column's largest paper force.
  const ColumnErrors f = column_errors(small_grid(0.0, 0.0, true));
  EXPECT_NEAR(f.e[1], std::sqrt(600.0 * 600.0 / 3.0) / 600.0, 1e-12);
  EXPECT_EQ(f.e[0], 0.0);
}

TEST(Calibration, ShapeFeaturesCountWhatTheSpecificationAsks) {
  Comparison c = small_grid(0.0, 0.0);  // rises with θ at both α: 2 + 2 places, never falls with α
  ShapeFeatures f = shape_features(c);
  EXPECT_EQ(f.theta_rises, 4);
  EXPECT_EQ(f.alpha_falls, 0);
  EXPECT_DOUBLE_EQ(f.at_max_theta_passive_N, 300.0);
  EXPECT_TRUE(std::isnan(f.passive_ratio));  // no 90° node
  EXPECT_DOUBLE_EQ(f.peak_theta_deg, 150.0);
  EXPECT_DOUBLE_EQ(f.peak_N, 600.0);
  c.points[3].model_N = 50.0;  // (80°, α 1) below (80°, α 0) = 200 N
  f = shape_features(c);
  EXPECT_EQ(f.alpha_falls, 1);
}

TEST(Calibration, ObjectiveAddsColumnsReferenceAndStretch) {
  Comparison grid = small_grid(30.0, -15.0);
  grid.mean_stretch_muscle = 1.2;
  CalibrationOptions o;
  o.stretch_weight = 0.05;
  o.reference_weight = 0.5;
  const double ds = (1.2 - 1.071) / 1.071;
  const double columns = 0.1 * 0.1 + 0.05 * 0.05 + (0.1 * 0.1 + 0.025 * 0.025) / 2.0;
  // 400 N against the paper's 500 N: r = -0.2.
  EXPECT_NEAR(calibration_objective(grid, one_point(500.0, 400.0, true), 1.071, o),
              columns + 0.5 * 0.04 + 0.05 * ds * ds, 1e-15);
  // A reference state that did not converge is a 100 % miss.
  EXPECT_NEAR(calibration_objective(grid, one_point(500.0, 0.0, false), 1.071, o), columns + 0.5 + 0.05 * ds * ds,
              1e-15);
  // Weight 0: no reference point needed.
  o.reference_weight = 0.0;
  EXPECT_NEAR(calibration_objective(grid, Comparison{}, 1.071, o), columns + 0.05 * ds * ds, 1e-15);
  // A failed state at theta_0 (no stretch) never makes the objective NaN.
  grid.mean_stretch_muscle = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(calibration_objective(grid, Comparison{}, 1.071, o), columns + 0.05, 1e-15);
}

TEST(Calibration, KnobBoundsKeepThetaSNearTheShortestLength) {
  const auto [blo, bhi] = knob_bounds("biceps");
  EXPECT_EQ(blo.stress_free_angle_deg, 135.0);
  EXPECT_EQ(bhi.stress_free_angle_deg, 150.0);
  const auto [tlo, thi] = knob_bounds("triceps");
  EXPECT_EQ(tlo.stress_free_angle_deg, 10.0);
  EXPECT_EQ(thi.stress_free_angle_deg, 25.0);
  EXPECT_EQ(blo.fibre_slack, 0.8);
  EXPECT_EQ(bhi.fibre_slack, 1.0);
}

TEST(Calibration, ReferenceStatesAreThePapers) {
  EXPECT_DOUBLE_EQ(paper_reference_state("biceps").theta_deg, 70.0);
  EXPECT_DOUBLE_EQ(paper_reference_state("biceps").alpha, 0.8858);
  EXPECT_DOUBLE_EQ(paper_reference_state("triceps").alpha, 0.29);
}
