#pragma once
// The shipped model's text on another mesh: tests that want a coarse body rewrite every
// muscle's `cells` and, with them, its zone counts along the body (`cells_along_zones`, which
// must sum to the cells along), so that the copy stays a valid model of the same zones.
#include <regex>
#include <string>

namespace elbow::testing {

// cells: "n_ξ, n_η, n_along"; counts: one per zone segment, summing to n_along.
inline std::string with_cells(const std::string& text, const std::string& cells, const std::string& counts) {
  const std::string t = std::regex_replace(text, std::regex(R"(cells = \[[0-9, ]+\])"), "cells = [" + cells + "]");
  return std::regex_replace(t, std::regex(R"(cells_along_zones = \[[0-9, ]+\])"), "cells_along_zones = [" + counts + "]");
}

// The CI-sized mesh of the file-based fixtures: 3 × 1 across (odd: the fat between the heads
// gets a central column), 8 along with one element per zone segment and three in the belly.
// With one element per segment (6 along) the coarse biceps near 60° had neighbouring
// equilibria 0.08 N apart, and a secant path and a cold solve found roots 0.009° apart
// (docs/calibration.md, session 10).
inline std::string coarse_model_text(const std::string& text) { return with_cells(text, "3, 1, 8", "1, 1, 1, 3, 1, 1"); }

}  // namespace elbow::testing
