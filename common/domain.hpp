#pragma once
// The product's domain, declared once: the elbow angles and activations that tables, queries
// and solves accept (docs/model.md §1), and the two muscles by name, in the order every
// per-muscle array uses.
#include <array>
#include <cstdio>
#include <string>

namespace elbow {

inline constexpr double kThetaMin_deg = 10.0;
inline constexpr double kThetaMax_deg = 150.0;
inline constexpr double kAlphaMin = 0.0;
inline constexpr double kAlphaMax = 1.0;

inline constexpr std::array<const char*, 2> kMuscleNames{"biceps", "triceps"};

// "[10, 150]": the θ range as messages print it.
inline std::string theta_range_text() {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "[%g, %g]", kThetaMin_deg, kThetaMax_deg);
  return buffer;
}

}  // namespace elbow
