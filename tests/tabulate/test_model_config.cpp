// The model configuration: the shipped file loads, every error class names its key, and
// the SHA-256 identifies the parsed values (not the file's formatting).
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "common/errors.hpp"
#include "model/model_config.hpp"
#include "model_text.hpp"
#include "model/validate_model.hpp"

using namespace elbow::model;

namespace {

using elbow::model::testing::default_text;

// The error message for the default text with one substitution applied.
std::string error_for(const std::string& pattern, const std::string& replacement) {
  const std::string text = std::regex_replace(default_text(), std::regex(pattern), replacement,
                                              std::regex_constants::format_first_only);
  EXPECT_NE(text, default_text()) << "pattern did not match: " << pattern;
  return elbow::model::testing::parse_error(text);
}

}  // namespace

TEST(ModelConfig, DefaultFileLoadsWithTableOneMaterials) {
  const LoadedModel m = load_model_config(default_model_path());
  EXPECT_DOUBLE_EQ(m.config.reference_angle_deg, 60.0);
  EXPECT_DOUBLE_EQ(m.config.forearm_length_mm, 282.5);
  EXPECT_DOUBLE_EQ(m.config.biceps.material.c4_M, 42.6);
  EXPECT_DOUBLE_EQ(m.config.triceps.material.c3_M_MPa, 4.02e-7);
  EXPECT_DOUBLE_EQ(m.config.triceps.material.lambda_opt, 1.30);
  EXPECT_TRUE(m.config.triceps.geometry.aponeurosis);
  EXPECT_DOUBLE_EQ(m.config.triceps.geometry.pennation_deg, 0.0);  // docs/calibration.md: why not 15
  EXPECT_EQ(m.sha256.size(), 64u);
}

TEST(ModelConfig, HashIgnoresFormattingButNotValues) {
  const LoadedModel a = parse_model_config(default_text(), "a.toml");
  // Comments, blank lines and number spelling do not change the model.
  std::string reformatted = std::regex_replace(default_text(), std::regex("#[^\n]*"), "");
  reformatted = std::regex_replace(reformatted, std::regex("forearm_length_mm = 282.5"), "forearm_length_mm = 2.825e2");
  EXPECT_EQ(parse_model_config(reformatted, "b.toml").sha256, a.sha256);
  const std::string changed = std::regex_replace(default_text(), std::regex("fibre_slack = [0-9.]+"), "fibre_slack = 0.9321",
                                                 std::regex_constants::format_first_only);
  ASSERT_NE(changed, default_text());
  EXPECT_NE(parse_model_config(changed, "c.toml").sha256, a.sha256);
}

TEST(ModelConfig, EveryErrorClassNamesTheKey) {
  EXPECT_NE(error_for("\\[contact\\]\n", "[contact]\nbogus_key = 1\n").find("unknown key 'bogus_key'"), std::string::npos);
  EXPECT_NE(error_for("forearm_length_mm = 282.5[^\n]*\n", "").find("key 'forearm_length_mm': missing"), std::string::npos);
  EXPECT_NE(error_for("enabled = true", "enabled = 3").find("key 'enabled': expected true or false"), std::string::npos);
  EXPECT_NE(error_for("c4_M = 42.6", "c4_M = -1.0").find("[biceps.material] key 'c4_M'"), std::string::npos);
  EXPECT_NE(error_for("cells = \\[3, 3, 16\\]", "cells = [0, 3, 16]").find("key 'cells'"), std::string::npos);
  EXPECT_NE(error_for("lever_arm_source = \"paper-polynomial\"", "lever_arm_source = \"guess\"").find("must be one of"),
            std::string::npos);
  EXPECT_NE(error_for("\\[solver\\]", "[solvers]").find("unknown table [solvers]"), std::string::npos);
  EXPECT_NE(error_for("reference_angle_deg = 60.0", "reference_angle_deg = nan").find("reference_angle_deg"),
            std::string::npos);
  EXPECT_NE(error_for("shaft_radius_mm = 9.5", "shaft_radius_mm = \"thick\"").find("expected a number"), std::string::npos);
  EXPECT_NE(error_for("\\[model\\]", "[model").find("test.toml:"), std::string::npos);  // TOML syntax error
  EXPECT_THROW(load_model_config("/nonexistent/upper_limb.toml"), elbow::InputError);
}

// docs/model.md §4: the stress-free posture, the fibre slack and the connective share are required
// per muscle and bounded; the pre-stretch key of the old reading is refused with what replaced it.
TEST(ModelConfig, StressFreeStateKeysAreRequiredAndChecked) {
  const LoadedModel shipped = parse_model_config(default_text(), "a.toml");
  EXPECT_GE(shipped.config.biceps.geometry.stress_free_angle_deg, 135.0);
  EXPECT_LE(shipped.config.triceps.geometry.stress_free_angle_deg, 25.0);
  const std::string theta_s = "stress_free_angle_deg = [0-9.]+";
  EXPECT_NE(error_for(theta_s, "stress_free_angle_deg = 5.0").find("[biceps.geometry] key 'stress_free_angle_deg'"),
            std::string::npos);
  EXPECT_NE(error_for(theta_s, "stress_free_angle_deg = 151.0").find("key 'stress_free_angle_deg'"), std::string::npos);
  EXPECT_NE(error_for(theta_s + "[^\n]*\n", "").find("key 'stress_free_angle_deg': missing"), std::string::npos);
  EXPECT_NE(error_for("fibre_slack = [0-9.]+", "fibre_slack = 1.05").find("[biceps.material] key 'fibre_slack'"),
            std::string::npos);
  EXPECT_NE(error_for("fibre_slack = [0-9.]+", "fibre_slack = 0.7").find("key 'fibre_slack'"), std::string::npos);
  EXPECT_NE(error_for("connective_tissue_share = [0-9.]+", "connective_tissue_share = -0.1")
                .find("key 'connective_tissue_share'"),
            std::string::npos);
  EXPECT_NE(error_for("connective_tissue_share = [0-9.]+", "connective_tissue_share = 0.95")
                .find("key 'connective_tissue_share'"),
            std::string::npos);
  EXPECT_NE(error_for("fibre_slack = [0-9.]+", "lambda_pre = 1.3").find("key 'lambda_pre': is no longer a key"),
            std::string::npos);
  // Each key is part of the model's identity.
  for (const auto& [pattern, value] : {std::pair{theta_s, "stress_free_angle_deg = 147.5"},
                                       std::pair{std::string("connective_tissue_share = [0-9.]+"),
                                                 "connective_tissue_share = 0.25"}}) {
    const std::string changed =
        std::regex_replace(default_text(), std::regex(pattern), value, std::regex_constants::format_first_only);
    ASSERT_NE(changed, default_text());
    EXPECT_NE(parse_model_config(changed, "c.toml").sha256, shipped.sha256);
  }
}

TEST(ModelConfig, ContactOnsetIsOptionalAndChecked) {
  const LoadedModel shipped = parse_model_config(default_text(), "a.toml");
  EXPECT_DOUBLE_EQ(shipped.config.contact.onset_mm, 0.3);  // docs/contact.md, "Onset of the traction"
  // Files from before the key (and the models stored in older tables) still parse, with the
  // paper's plain penalty law; leaving it out is a different model.
  const std::string without = std::regex_replace(default_text(), std::regex("onset_mm = [0-9.]+[^\n]*\n"), "");
  ASSERT_NE(without, default_text());
  const LoadedModel old = parse_model_config(without, "b.toml");
  EXPECT_EQ(old.config.contact.onset_mm, 0.0);
  EXPECT_NE(old.sha256, shipped.sha256);
  EXPECT_NE(error_for("onset_mm = [0-9.]+", "onset_mm = -0.1").find("[contact] key 'onset_mm'"), std::string::npos);
  EXPECT_NE(error_for("onset_mm = [0-9.]+", "onset_mm = 2.0").find("key 'onset_mm'"), std::string::npos);
}

TEST(ModelConfig, TissueZonesAreOptionalAndChecked) {
  const LoadedModel shipped = parse_model_config(default_text(), "a.toml");
  EXPECT_EQ(shipped.config.biceps.geometry.tissue_zones, TissueZones::gauss_points);
  EXPECT_EQ(shipped.config.triceps.geometry.tissue_zones, TissueZones::gauss_points);
  // Files from before the key (and the models stored in older tables) keep their meaning:
  // zones at the element centres, a different model with a different hash.
  const std::string without = std::regex_replace(default_text(), std::regex("tissue_zones = [^\n]*\n"), "");
  ASSERT_NE(without, default_text());
  const LoadedModel old = parse_model_config(without, "b.toml");
  EXPECT_EQ(old.config.biceps.geometry.tissue_zones, TissueZones::element_centres);
  EXPECT_EQ(old.config.triceps.geometry.tissue_zones, TissueZones::element_centres);
  EXPECT_NE(old.sha256, shipped.sha256);
  EXPECT_NE(error_for("tissue_zones = \"gauss-points\"", "tissue_zones = \"nodes\"").find("[biceps.geometry] key 'tissue_zones'"),
            std::string::npos);
  // Zones per Gauss point allow any cell count; zones per element need the odd count that
  // gives the fat and the aponeurosis a central element.
  const auto doubled = [](std::string text) {  // every count doubled: 6 × 6 × 32
    text = std::regex_replace(text, std::regex("cells = \\[3, 3, 16\\]"), "cells = [6, 6, 32]");
    text = std::regex_replace(text, std::regex("cells_along_zones = \\[1, 2, 2, 8, 2, 1\\]"),
                              "cells_along_zones = [2, 4, 4, 16, 4, 2]");
    return std::regex_replace(text, std::regex("cells_along_zones = \\[2, 2, 2, 6, 2, 2\\]"),
                              "cells_along_zones = [4, 4, 4, 12, 4, 4]");
  };
  const std::string even = doubled(default_text());
  EXPECT_EQ(elbow::model::testing::parse_error(even), "");
  const std::string even_old = doubled(without);
  EXPECT_NE(elbow::model::testing::parse_error(even_old).find("need an odd element count"), std::string::npos);
}

TEST(ModelConfig, CellsAlongZonesAreOptionalAndChecked) {
  // The biceps' geometry without the key, then with counts for its six zone segments.
  const std::string plain = std::regex_replace(default_text(), std::regex("cells_along_zones = [^\n]*\n"), "");
  const LoadedModel uniform = parse_model_config(plain, "a.toml");
  EXPECT_TRUE(uniform.config.biceps.geometry.cells_along_zones.empty());
  const auto with = [&](const std::string& counts) {
    return std::regex_replace(plain, std::regex("cells = \\[3, 3, 16\\]"), "cells = [3, 3, 16]\ncells_along_zones = " + counts,
                              std::regex_constants::format_first_only);
  };
  const LoadedModel aligned = parse_model_config(with("[1, 2, 2, 8, 2, 1]"), "b.toml");
  EXPECT_EQ(aligned.config.biceps.geometry.cells_along_zones, (std::vector<int>{1, 2, 2, 8, 2, 1}));
  EXPECT_TRUE(aligned.config.triceps.geometry.cells_along_zones.empty());
  EXPECT_NE(aligned.sha256, uniform.sha256);  // another mesh: another model
  const auto error = [&](const std::string& counts) { return elbow::model::testing::parse_error(with(counts)); };
  EXPECT_NE(error("[1, 2, 2, 8, 3]").find("[biceps.geometry] key 'cells_along_zones': expected 6 counts"), std::string::npos);
  EXPECT_NE(error("[1, 2, 2, 8, 2, 2]").find("sum to 17, but cells has 16 along"), std::string::npos);
  EXPECT_NE(error("[1, 2, 2, 9, 2, 0]").find("key 'cells_along_zones': entries must be in [1, 64]"), std::string::npos);
  EXPECT_NE(error("[1, 2, 2.5, 8, 2, 1]").find("expected a non-empty array of integers"), std::string::npos);
  EXPECT_NE(error("[]").find("expected a non-empty array of integers"), std::string::npos);
}
