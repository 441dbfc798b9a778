// `elbow block` end to end: the real binary's JSON against the uniaxial 3D law, and the
// exit code / one-line message contract for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "fe_core/material.hpp"

using namespace elbow::cli_test;

// A one-element-wide block is homogeneous, so the FE reaction is the closed form to round-off;
// the closed form printed is recomputed here from the library, not trusted from the output.
TEST(BlockCli, JsonReactionMatchesUniaxialLaw) {
  const CliRun r = run_elbow("block --muscle triceps --stretch 1.25 --alpha 0.4 --cells 1,1,2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"muscle", "stretch", "alpha", "force_N", "closed_form_N", "relative_error", "n_dofs",
                          "n_nonzeros", "load_steps", "newton_iterations", "converged", "wall_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  const elbow::fe::MuscleLaw law(elbow::fe::MuscleParams::triceps(), 0.4);
  const elbow::fe::TissuePoint muscle{1.0, 0, elbow::fe::Vec3(1, 0, 0)};
  const double area_mm2 = 10.0 * 10.0 / 1.25;  // the block's 10 × 10 mm section, incompressible
  const double expected_N = elbow::fe::uniaxial_fibre_stress(law, muscle, 1.25).sigma_total_MPa * area_mm2;
  EXPECT_NEAR(j.at("closed_form_N").get<double>() / expected_N, 1.0, 1e-14);
  EXPECT_NEAR(j.at("force_N").get<double>() / expected_N, 1.0, 1e-8);
  EXPECT_TRUE(j.at("converged").get<bool>());
  EXPECT_GE(j.at("newton_iterations").get<int>(), 1);
}

TEST(BlockCli, BadInputExitsTwoWithOneLine) {
  const char* bad[] = {
      "block --muscle deltoid",         // unknown muscle
      "block --stretch nan",            // NaN
      "block --stretch inf",            // not finite
      "block --stretch 0.3",            // below the supported range
      "block --stretch 2.5",            // above the supported range
      "block --stretch 1.2x",           // trailing junk
      "block --stretch",                // missing value
      "block --alpha 1.5",              // α > 1
      "block --alpha -0.1",             // α < 0
      "block --alpha nan",              // α NaN
      "block --cells 0,2,2",            // no elements along x
      "block --cells -1,1,1",           // negative count
      "block --cells 2,2,17",           // too many elements
      "block --cells 2,2",              // too few entries
      "block --cells 1,1,1,1",          // too many entries
      "block --cells 1.5,2,2",          // not an integer
      "block --cells a,b,c",            // not a number
      "block --no-such-option",         // unknown option
  };
  for (const char* args : bad) expect_bad_input(args);
}
