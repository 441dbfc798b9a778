#pragma once
// The product's domain, declared once: the elbow angles and activations that tables, queries
// and solves accept (docs/model.md §1), and the two muscles by name, in the order every
// per-muscle array uses.
#include <array>
#include <cstdio>
#include <string>
#include <string_view>

#include "common/errors.hpp"

namespace elbow {

inline constexpr double kThetaMin_deg = 10.0;
inline constexpr double kThetaMax_deg = 150.0;
inline constexpr double kAlphaMin = 0.0;
inline constexpr double kAlphaMax = 1.0;

inline constexpr std::array<const char*, 2> kMuscleNames{"biceps", "triceps"};

// The index into kMuscleNames of a muscle's name, the one parser of muscle names. Throws
// InputError("<what> \"<name>\" is not biceps or triceps") for any other name.
inline int muscle_index(std::string_view name, std::string_view what = "muscle") {
  for (std::size_t i = 0; i < kMuscleNames.size(); ++i)
    if (name == kMuscleNames[i]) return static_cast<int>(i);
  throw InputError(std::string(what) + " \"" + std::string(name) + "\" is not " + kMuscleNames[0] + " or " +
                   kMuscleNames[1]);
}

// "[10, 150]": the θ range as messages print it.
inline std::string theta_range_text() {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "[%g, %g]", kThetaMin_deg, kThetaMax_deg);
  return buffer;
}

}  // namespace elbow
