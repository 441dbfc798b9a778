// Calibration plumbing that needs no FE solve: the knobs map onto the configuration and
// the calibrated values are written into the model file in place, comments kept.
#include <fstream>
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
  const MuscleConfig m = apply_knobs(c.biceps, MuscleKnobs{1.21, 1.5, 0.5});
  EXPECT_DOUBLE_EQ(m.material.lambda_pre_M, 1.21);
  EXPECT_DOUBLE_EQ(m.geometry.belly_half_axes_mm[0], 1.5 * c.biceps.geometry.belly_half_axes_mm[0]);
  EXPECT_DOUBLE_EQ(m.geometry.tendon_half_axes_mm[1], 1.5 * c.biceps.geometry.tendon_half_axes_mm[1]);
  EXPECT_DOUBLE_EQ(m.geometry.origin_tendon_fraction, 0.5 * c.biceps.geometry.origin_tendon_fraction);
  EXPECT_DOUBLE_EQ(m.geometry.insertion_tendon_fraction, 0.5 * c.biceps.geometry.insertion_tendon_fraction);
  // Everything else is untouched.
  EXPECT_EQ(m.geometry.origin_mm, c.biceps.geometry.origin_mm);
  EXPECT_DOUBLE_EQ(m.material.c3_M_MPa, c.biceps.material.c3_M_MPa);
}

TEST(Calibration, WritesValuesInPlaceKeepingCommentsAndOtherMuscle) {
  const std::string text = default_text();
  const LoadedModel before = parse_model_config(text, "before.toml");
  const MuscleConfig m = apply_knobs(before.config.triceps, MuscleKnobs{1.1234, 1.25, 0.8});
  const std::string out = write_knobs_into(text, "triceps", m);
  const LoadedModel after = parse_model_config(out, "after.toml");
  EXPECT_NEAR(after.config.triceps.material.lambda_pre_M, 1.1234, 1e-12);
  EXPECT_NEAR(after.config.triceps.geometry.belly_half_axes_mm[0], m.geometry.belly_half_axes_mm[0], 1e-4);
  EXPECT_NEAR(after.config.triceps.geometry.origin_tendon_fraction, m.geometry.origin_tendon_fraction, 1e-6);
  // The biceps (same key names in another section) keeps its values.
  EXPECT_DOUBLE_EQ(after.config.biceps.material.lambda_pre_M, before.config.biceps.material.lambda_pre_M);
  EXPECT_EQ(after.config.biceps.geometry.belly_half_axes_mm, before.config.biceps.geometry.belly_half_axes_mm);
  EXPECT_NE(out.find("# wide insertion tendon on the olecranon"), std::string::npos);
  EXPECT_NE(after.sha256, before.sha256);
  EXPECT_THROW(write_knobs_into("[model]\nx = 1\n", "triceps", m), elbow::InputError);
}
