#pragma once
// The paper's validation scenarios (docs/model.md §7–8; inputs as in docs/equilibrium.md) run on a
// table and on live FE side by side, with the paper's published values: `elbow compare`.
//
// Tables 2–4 perturb the reference state and solve back, so they take the reference force F̄
// of the table (paper: 22.0 N) on both sides: the table then returns the reference state to
// solver precision, and the live answer's distance from it is the table's error there.
// Table 5 uses its own inputs (F = 44 N, data/table5_series.csv).
#include <optional>
#include <string>
#include <vector>

#include "equilibrium/engine.hpp"
#include "equilibrium/predictor_corrector.hpp"

namespace elbow::eq {

// docs/model.md §8: the reference state and the starts of Tables 2–4.
inline constexpr double kPaperReferenceTheta_deg = 70.0;
inline constexpr double kPaperReferenceAlphaB = 0.8858;
inline constexpr double kPaperReferenceAlphaT = 0.29;
inline constexpr double kPaperTable2Alpha1 = 0.20;  // α_T start
inline constexpr double kPaperTable3Alpha1 = 0.56;  // α_B start
inline constexpr double kPaperTable4Theta1_deg = 61.0;

struct ComparisonSide {
  std::optional<Answer> answer;  // empty when the solve failed
  std::string error;             // why it failed
};

struct ComparisonRow {
  std::string scenario;  // "reference state", "Table 2", …, "Table 5 t=1"
  std::string quantity;  // the solved key: force_N, alpha_t, alpha_b, theta_deg
  std::optional<double> paper_value;
  std::optional<int> paper_iterations;
  ComparisonSide table, live;
  double value(const Answer& a) const;  // the solved quantity of a
};

struct Comparison {
  double reference_force_N = 0.0;  // F̄ used by Tables 2–4 (the table's; the live one if the table failed)
  std::vector<ComparisonRow> rows;
  bool all_converged() const;
};

// table_options: method and tolerance of the table column (start points are the paper's);
// live_options: the same for the live column (its tolerance is the live one). The table
// column allows untrusted answers (marked so): it still shows what the table says.
Comparison compare_paper_scenarios(const Engine& table, const PredictorCorrector& live,
                                   const std::vector<SeriesStep>& table5, const SolveOptions& table_options,
                                   const SolveOptions& live_options);

}  // namespace elbow::eq
