// The domain declared once (common/domain.hpp): muscle names parse in one place, in the order
// every per-muscle array uses, and the engine's Muscle follows it.
#include <gtest/gtest.h>

#include <string>

#include "common/domain.hpp"
#include "common/errors.hpp"
#include "equilibrium/engine.hpp"

namespace elbow {
namespace {

std::string rejection(const std::string& name, const std::string& what) {
  try {
    muscle_index(name, what);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Domain, MuscleNamesParseToTheirIndexAndNothingElseParses) {
  EXPECT_EQ(muscle_index("biceps"), 0);
  EXPECT_EQ(muscle_index("triceps"), 1);
  for (std::size_t i = 0; i < kMuscleNames.size(); ++i) EXPECT_EQ(muscle_index(kMuscleNames[i]), int(i));
  EXPECT_EQ(rejection("deltoid", "--muscle"), "--muscle \"deltoid\" is not biceps or triceps");
  for (const char* bad : {"", "Biceps", "biceps ", "tri"}) EXPECT_NE(rejection(bad, "muscle"), "") << bad;
}

TEST(Domain, EngineMusclesFollowTheDomainOrder) {
  for (const char* name : kMuscleNames) EXPECT_EQ(eq::muscle_name(eq::parse_muscle(name)), name);
  EXPECT_EQ(eq::parse_muscle("biceps"), eq::Muscle::biceps);
  EXPECT_EQ(eq::parse_muscle("triceps"), eq::Muscle::triceps);
  EXPECT_THROW(eq::parse_muscle("elbow"), InputError);
}

TEST(Domain, ThetaRangeTextPrintsTheDeclaredBounds) { EXPECT_EQ(theta_range_text(), "[10, 150]"); }

}  // namespace
}  // namespace elbow
