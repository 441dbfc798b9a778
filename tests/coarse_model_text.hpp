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

// The CI-sized mesh of the file-based fixtures: 3 × 2 across (odd across the width: the fat
// between the heads gets a central column), 8 along: one element per tendon and transition
// segment, two for the proximal stretch that holds the fat between the heads, two for the belly.
// A body this coarse can have neighbouring equilibria, and then a secant path and a cold solve
// find roots apart, which the live-solve tests (test_cli_live.cpp) take for an error: with
// one element in depth the shipped model's roots came 0.006° apart (0.0008° with three
// elements in the belly); with two in depth both ways agree to 2e-8°.
inline std::string coarse_model_text(const std::string& text) { return with_cells(text, "3, 2, 8", "1, 1, 2, 2, 1, 1"); }

}  // namespace elbow::testing
