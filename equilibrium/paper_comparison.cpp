#include "equilibrium/paper_comparison.hpp"

#include <cstdio>

#include "common/errors.hpp"

namespace elbow::eq {
namespace {

// docs/model.md §8: the paper's Table 5 angles and secant iterations, step by step.
constexpr double kPaperTable5Theta_deg[] = {57.469, 38.273, 50.097};
constexpr int kPaperTable5Iterations[] = {4, 6, 7};

template <typename Solve>
ComparisonSide run_side(Solve&& solve) {
  ComparisonSide side;
  try {
    Answer a = solve();
    if (a.converged)
      side.answer = std::move(a);
    else
      side.error = a.message;
  } catch (const NotConverged& e) {
    side.error = e.what();
  }
  return side;
}

// The paper's start points for the scenario: secant θ⁽⁰⁾ = 60°, θ⁽¹⁾ = 61° (Table 4); the
// other methods start at θ⁽¹⁾ (docs/equilibrium.md).
SolveOptions table4_options(SolveOptions o) {
  if (o.method == Method::secant) {
    o.theta0_deg = kSecantTheta0_deg;
    o.theta1_deg = kPaperTable4Theta1_deg;
  } else {
    o.theta0_deg = kPaperTable4Theta1_deg;
  }
  return o;
}

SolveOptions inverse_options(SolveOptions o, double alpha1) {
  o.alpha1 = alpha1;
  return o;
}

SolveOptions series_options(SolveOptions o) {
  o.theta0_deg = kSecantTheta0_deg;  // docs/model.md §8: Table 5 starts at 60°
  o.theta1_deg.reset();
  return o;
}

}  // namespace

double ComparisonRow::value(const Answer& a) const {
  if (quantity == "force_N") return a.force_N;
  if (quantity == "alpha_t") return a.alpha_t;
  if (quantity == "alpha_b") return a.alpha_b;
  return a.theta_deg;
}

bool Comparison::all_converged() const {
  for (const auto& r : rows)
    if (!r.table.answer || !r.live.answer) return false;
  return true;
}

Comparison compare_paper_scenarios(const Engine& table, const PredictorCorrector& live,
                                   const std::vector<SeriesStep>& table5, const SolveOptions& table_options,
                                   const SolveOptions& live_options) {
  SolveOptions to = table_options;
  to.allow_untrusted = true;
  const SolveOptions& lo = live_options;
  Comparison c;

  const StateQuery ref{kPaperReferenceTheta_deg, kPaperReferenceAlphaB, kPaperReferenceAlphaT};
  ComparisonRow r0{"reference state", "force_N", 22.0, std::nullopt, {}, {}};  // docs/model.md §8: F = 22.0 N
  r0.table = run_side([&] { return table.state(ref, to); });
  r0.live = run_side([&] { return live.state(ref, lo); });
  c.reference_force_N = r0.table.answer ? r0.table.answer->force_N : r0.live.answer ? r0.live.answer->force_N : 22.0;
  c.rows.push_back(std::move(r0));
  const double F = c.reference_force_N;

  const InverseQuery t2{Muscle::triceps, kPaperReferenceTheta_deg, kPaperReferenceAlphaB, F};
  ComparisonRow r2{"Table 2", "alpha_t", kPaperReferenceAlphaT, 7, {}, {}};
  r2.table = run_side([&] { return table.inverse(t2, inverse_options(to, kPaperTable2Alpha1)); });
  r2.live = run_side([&] { return live.inverse(t2, inverse_options(lo, kPaperTable2Alpha1)); });
  c.rows.push_back(std::move(r2));

  const InverseQuery t3{Muscle::biceps, kPaperReferenceTheta_deg, kPaperReferenceAlphaT, F};
  ComparisonRow r3{"Table 3", "alpha_b", kPaperReferenceAlphaB, 6, {}, {}};
  r3.table = run_side([&] { return table.inverse(t3, inverse_options(to, kPaperTable3Alpha1)); });
  r3.live = run_side([&] { return live.inverse(t3, inverse_options(lo, kPaperTable3Alpha1)); });
  c.rows.push_back(std::move(r3));

  const ForwardQuery t4{kPaperReferenceAlphaB, kPaperReferenceAlphaT, F};
  ComparisonRow r4{"Table 4", "theta_deg", kPaperReferenceTheta_deg, 4, {}, {}};
  r4.table = run_side([&] { return table.forward(t4, table4_options(to)); });
  r4.live = run_side([&] { return live.forward(t4, table4_options(lo)); });
  c.rows.push_back(std::move(r4));

  // The series stop at their first failed step; the steps after it are reported as not reached.
  std::vector<Answer> ts, ls;
  std::string t_err, l_err;
  try {
    ts = table.series(table5, series_options(to));
  } catch (const NotConverged& e) {
    t_err = e.what();
  }
  try {
    ls = live.series(table5, series_options(lo));
  } catch (const NotConverged& e) {
    l_err = e.what();
  }
  const auto side_at = [](const std::vector<Answer>& v, std::size_t k, const std::string& err) {
    ComparisonSide s;
    if (k < v.size() && v[k].converged)
      s.answer = v[k];
    else if (k < v.size())
      s.error = v[k].message;
    else
      s.error = err.empty() ? "not reached: an earlier step failed" : err;
    return s;
  };
  for (std::size_t k = 0; k < table5.size(); ++k) {
    char name[48];
    std::snprintf(name, sizeof name, "Table 5 t=%g", table5[k].t);
    ComparisonRow r{name, "theta_deg", std::nullopt, std::nullopt, side_at(ts, k, t_err), side_at(ls, k, l_err)};
    if (k < std::size(kPaperTable5Theta_deg)) {
      r.paper_value = kPaperTable5Theta_deg[k];
      r.paper_iterations = kPaperTable5Iterations[k];
    }
    c.rows.push_back(std::move(r));
  }
  return c;
}

}  // namespace elbow::eq
