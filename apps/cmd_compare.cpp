// `elbow compare`: the paper's scenarios (reference state, Tables 2–5) on the force table and
// on live FE side by side, with the paper's published values (eq::compare_paper_scenarios),
// in the lever-arm or continuum moment balance, or both side by side (`--moment both`).
// Exit 0 when every scenario converged on both sides, 3 otherwise (after printing all rows).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "common/data_files.hpp"
#include "apps/force_setup.hpp"
#include "common/csv_table.hpp"
#include "equilibrium/effective_lever_arms.hpp"
#include "equilibrium/paper_comparison.hpp"
#include "equilibrium/predictor_corrector.hpp"
#include "common/errors.hpp"

namespace elbow::app {
namespace {

using nlohmann::json;
using namespace elbow::eq;

struct CompareFlags {
  std::string table, model, method = "secant", moment = "lever-arm", effective_lever_arms;
  std::optional<double> tol_Nmm;
  bool json = false, csv = false;
};

// --moment: one of the engine's names, or "both".
MomentMode compare_moment_mode(const std::string& name) {
  try {
    return parse_moment_mode(name);
  } catch (const InputError&) {
    throw InputError("--moment \"" + name + "\" is not " + moment_mode_name(MomentMode::lever_arm) + ", " +
                     moment_mode_name(MomentMode::continuum) + " or both");
  }
}

std::vector<SeriesStep> read_series(const std::string& path) {
  const CsvTable csv = CsvTable::read(path);
  const auto c_t = csv.column("t"), cb = csv.column("alpha_b"), ct = csv.column("alpha_t"), cf = csv.column("force_N");
  std::vector<SeriesStep> steps;
  for (std::size_t r = 0; r < csv.size(); ++r)
    steps.push_back({csv.number(r, c_t), csv.number(r, cb), csv.number(r, ct), csv.number(r, cf)});
  return steps;
}

json side_json(const ComparisonRow& r, const ComparisonSide& s) {
  if (!s.answer) return {{"converged", false}, {"error", s.error}};
  const Answer& a = *s.answer;
  json j{{"converged", true},   {"value", r.value(a)},   {"moment_Nmm", a.moment_Nmm}, {"iterations", a.iterations},
         {"fe_solves", a.fe_solves}, {"wall_s", a.wall_s}, {"trusted", a.trusted},     {"source", a.source},
         {"biceps_force_N", a.biceps_force_N}, {"triceps_force_N", a.triceps_force_N}};
  if (a.prediction) j["predicted_by_table"] = a.prediction->converged;
  return j;
}

std::optional<double> difference(const ComparisonRow& r) {
  if (!r.table.answer || !r.live.answer) return std::nullopt;
  return r.value(*r.live.answer) - r.value(*r.table.answer);
}

// One mode's rows, F̄, live totals and convergence.
json comparison_json(const Comparison& c) {
  json rows = json::array();
  int fe = 0;
  double wall = 0;
  for (const auto& r : c.rows) {
    json j{{"scenario", r.scenario}, {"quantity", r.quantity}, {"table", side_json(r, r.table)},
           {"live", side_json(r, r.live)}};
    j["paper"] = {{"value", r.paper_value ? json(*r.paper_value) : json(nullptr)},
                  {"iterations", r.paper_iterations ? json(*r.paper_iterations) : json(nullptr)}};
    const auto d = difference(r);
    j["live_minus_table"] = d ? json(*d) : json(nullptr);
    if (r.live.answer) {
      fe += r.live.answer->fe_solves;
      wall += r.live.answer->wall_s;
    }
    rows.push_back(j);
  }
  return {{"reference_force_N", c.reference_force_N},
          {"rows", rows},
          {"live_fe_solves", fe},
          {"live_wall_s", wall},
          {"all_converged", c.all_converged()}};
}

json setup_json(const ForceSetup& setup) {
  return {{"table", setup.table_path}, {"model", setup.model_path}, {"model_hash_matches", setup.hash_matches()}};
}

void print_json(const ForceSetup& setup, const Comparison& c, MomentMode mode) {
  json out = setup_json(setup);
  out["moment"] = moment_mode_name(mode);
  out.update(comparison_json(c));
  std::cout << out.dump(2) << "\n";
}

void print_csv(const Comparison& c) {
  std::printf(
      "scenario,quantity,paper_value,paper_iterations,table_value,table_moment_Nmm,table_iterations,table_wall_s,"
      "table_trusted,live_value,live_moment_Nmm,live_evaluations,live_fe_solves,live_wall_s,live_minus_table,error\n");
  for (const auto& r : c.rows) {
    std::printf("%s,%s,", r.scenario.c_str(), r.quantity.c_str());
    if (r.paper_value) std::printf("%.9g", *r.paper_value);
    std::printf(",");
    if (r.paper_iterations) std::printf("%d", *r.paper_iterations);
    std::printf(",");
    if (const auto& a = r.table.answer)
      std::printf("%.9g,%.6e,%d,%.6g,%d,", r.value(*a), a->moment_Nmm, a->iterations, a->wall_s, a->trusted ? 1 : 0);
    else
      std::printf(",,,,,");
    if (const auto& a = r.live.answer)
      std::printf("%.9g,%.6e,%d,%d,%.6g,", r.value(*a), a->moment_Nmm, a->iterations, a->fe_solves, a->wall_s);
    else
      std::printf(",,,,,");
    if (const auto d = difference(r)) std::printf("%.6e", *d);
    std::string err = !r.table.answer ? "table: " + r.table.error : (!r.live.answer ? "live: " + r.live.error : "");
    for (char& ch : err)
      if (ch == ',' || ch == '\n') ch = ';';
    std::printf(",%s\n", err.c_str());
  }
}

void print_text(const ForceSetup& setup, const Comparison& c, MomentMode mode) {
  std::printf("table %s (its model hash %s the live model's)\nlive FE model %s\n", setup.table_path.c_str(),
              setup.hash_matches() ? "matches" : "DIFFERS from", setup.model_path.c_str());
  std::printf("moment balance: %s\n", moment_mode_name(mode).c_str());
  std::printf("reference force F = %.6f N (the table's), used by Tables 2-4 on both sides; M by docs/model.md's sign\n\n",
              c.reference_force_N);
  std::printf("%-15s %-9s | %10s %5s | %11s %9s %5s %8s | %11s %9s %5s %4s %7s | %10s\n", "", "", "paper", "", "table",
              "", "", "", "live FE", "", "", "", "", "live-table");
  std::printf("%-15s %-9s | %10s %5s | %11s %9s %5s %8s | %11s %9s %5s %4s %7s | %10s\n", "scenario", "solves",
              "value", "iters", "value", "|M| N*mm", "iters", "wall s", "value", "|M| N*mm", "evals", "FE", "wall s",
              "");
  int fe = 0;
  double wall = 0;
  std::vector<std::string> notes;
  for (const auto& r : c.rows) {
    std::printf("%-15s %-9s | ", r.scenario.c_str(), r.quantity.c_str());
    if (r.paper_value)
      std::printf("%10.4f ", *r.paper_value);
    else
      std::printf("%10s ", "-");
    if (r.paper_iterations)
      std::printf("%5d | ", *r.paper_iterations);
    else
      std::printf("%5s | ", "-");
    if (const auto& a = r.table.answer)
      std::printf("%11.6f%s %8.1e %5d %8.1e | ", r.value(*a), a->trusted ? " " : "*", std::abs(a->moment_Nmm),
                  a->iterations, a->wall_s);
    else
      std::printf("%11s  %8s %5s %8s | ", "failed", "", "", "");
    if (const auto& a = r.live.answer) {
      std::printf("%11.6f %9.1e %5d %4d %7.2f | ", r.value(*a), std::abs(a->moment_Nmm), a->iterations, a->fe_solves,
                  a->wall_s);
      fe += a->fe_solves;
      wall += a->wall_s;
    } else {
      std::printf("%11s %9s %5s %4s %7s | ", "failed", "", "", "", "");
    }
    if (const auto d = difference(r))
      std::printf("%10.2e\n", *d);
    else
      std::printf("%10s\n", "-");
    if (!r.table.answer) notes.push_back(r.scenario + ", table: " + r.table.error);
    if (!r.live.answer) notes.push_back(r.scenario + ", live FE: " + r.live.error);
  }
  std::printf("\nlive FE total: %d FE solves, %.2f s wall; live evals = live FE evaluations of M (each solves the "
              "muscles whose state changed)\n",
              fe, wall);
  if (!setup.hash_matches()) std::printf("* table answer untrusted: the table was made from another model\n");
  for (const auto& n : notes) std::printf("failed: %s\n", n.c_str());
}

// --moment both: the same scenarios in the lever-arm (a) and continuum (b) balance, row by row.
struct BothModes {
  Comparison lever_arm, continuum;
};

// continuum − lever-arm of one side of row k, when both converged.
std::optional<double> mode_difference(const BothModes& m, std::size_t k, bool live) {
  const ComparisonRow& a = m.lever_arm.rows[k];
  const ComparisonRow& b = m.continuum.rows[k];
  const auto& sa = live ? a.live : a.table;
  const auto& sb = live ? b.live : b.table;
  if (!sa.answer || !sb.answer) return std::nullopt;
  return b.value(*sb.answer) - a.value(*sa.answer);
}

// The largest |continuum − lever-arm| over the angle rows (Table 4, Table 5) of one side.
struct LargestDifference {
  double value_deg = 0.0;
  std::string scenario;
};
std::optional<LargestDifference> largest_angle_difference(const BothModes& m, bool live) {
  std::optional<LargestDifference> best;
  for (std::size_t k = 0; k < m.lever_arm.rows.size(); ++k) {
    if (m.lever_arm.rows[k].quantity != "theta_deg") continue;
    const auto d = mode_difference(m, k, live);
    if (d && (!best || std::abs(*d) > std::abs(best->value_deg))) best = LargestDifference{*d, m.lever_arm.rows[k].scenario};
  }
  return best;
}

json optional_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

void print_both_json(const ForceSetup& setup, const BothModes& m) {
  json out = setup_json(setup);
  out["moment"] = "both";
  out[moment_mode_name(MomentMode::lever_arm)] = comparison_json(m.lever_arm);
  out[moment_mode_name(MomentMode::continuum)] = comparison_json(m.continuum);
  json diffs = json::array();
  for (std::size_t k = 0; k < m.lever_arm.rows.size(); ++k)
    diffs.push_back({{"scenario", m.lever_arm.rows[k].scenario},
                     {"quantity", m.lever_arm.rows[k].quantity},
                     {"table", optional_json(mode_difference(m, k, false))},
                     {"live", optional_json(mode_difference(m, k, true))}});
  out["continuum_minus_lever_arm"] = diffs;
  for (const bool live : {false, true}) {
    const auto d = largest_angle_difference(m, live);
    out["largest_angle_difference_deg"][live ? "live" : "table"] =
        d ? json{{"value", d->value_deg}, {"scenario", d->scenario}} : json(nullptr);
  }
  std::cout << out.dump(2) << "\n";
}

std::string cell9(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string cell(const ComparisonRow& r, const ComparisonSide& s) { return s.answer ? cell9(r.value(*s.answer)) : ""; }

std::string cell(const std::optional<double>& v) {
  if (!v) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.6e", *v);
  return b;
}

void print_both_csv(const BothModes& m) {
  std::printf("scenario,quantity,paper_value,lever_arm_table,continuum_table,table_difference,lever_arm_live,"
              "continuum_live,live_difference\n");
  for (std::size_t k = 0; k < m.lever_arm.rows.size(); ++k) {
    const ComparisonRow& a = m.lever_arm.rows[k];
    const ComparisonRow& b = m.continuum.rows[k];
    std::printf("%s,%s,%s,%s,%s,%s,%s,%s,%s\n", a.scenario.c_str(), a.quantity.c_str(),
                a.paper_value ? cell9(*a.paper_value).c_str() : "", cell(a, a.table).c_str(),
                cell(b, b.table).c_str(), cell(mode_difference(m, k, false)).c_str(), cell(a, a.live).c_str(),
                cell(b, b.live).c_str(), cell(mode_difference(m, k, true)).c_str());
  }
}

void print_value(const ComparisonRow& r, const ComparisonSide& s) {
  if (s.answer)
    std::printf(" %11.6f%s", r.value(*s.answer), s.answer->trusted ? " " : "*");
  else
    std::printf(" %11s ", "failed");
}

void print_both_text(const ForceSetup& setup, const BothModes& m) {
  std::printf("table %s (its model hash %s the live model's)\nlive FE model %s\n", setup.table_path.c_str(),
              setup.hash_matches() ? "matches" : "DIFFERS from", setup.model_path.c_str());
  std::printf("reference force F = %.6f N (lever-arm), %.6f N (continuum): each balance's own, used by its Tables 2-4\n\n",
              m.lever_arm.reference_force_N, m.continuum.reference_force_N);
  std::printf("%-15s %-9s | %10s | %25s | %25s | %23s\n", "", "", "", "lever-arm", "continuum",
              "continuum - lever-arm");
  std::printf("%-15s %-9s | %10s | %12s %12s | %12s %12s | %11s %11s\n", "scenario", "solves", "paper", "table",
              "live FE", "table", "live FE", "table", "live FE");
  std::vector<std::string> notes;
  for (std::size_t k = 0; k < m.lever_arm.rows.size(); ++k) {
    const ComparisonRow& a = m.lever_arm.rows[k];
    const ComparisonRow& b = m.continuum.rows[k];
    std::printf("%-15s %-9s | ", a.scenario.c_str(), a.quantity.c_str());
    if (a.paper_value)
      std::printf("%10.4f |", *a.paper_value);
    else
      std::printf("%10s |", "-");
    print_value(a, a.table);
    print_value(a, a.live);
    std::printf("|");
    print_value(b, b.table);
    print_value(b, b.live);
    std::printf("|");
    for (const bool live : {false, true}) {
      if (const auto d = mode_difference(m, k, live))
        std::printf(" %11.4e", *d);
      else
        std::printf(" %11s", "-");
    }
    std::printf("\n");
    for (const auto* r : {&a, &b}) {
      const std::string mode = moment_mode_name(r == &a ? MomentMode::lever_arm : MomentMode::continuum);
      if (!r->table.answer) notes.push_back(r->scenario + ", " + mode + " table: " + r->table.error);
      if (!r->live.answer) notes.push_back(r->scenario + ", " + mode + " live FE: " + r->live.error);
    }
  }
  for (const bool live : {false, true})
    if (const auto d = largest_angle_difference(m, live))
      std::printf("\nlargest angle difference (%s): %.4f deg at %s", live ? "live FE" : "table", d->value_deg,
                  d->scenario.c_str());
  std::printf("\n");
  if (!setup.hash_matches()) std::printf("* table answer untrusted: the table was made from another model\n");
  for (const auto& n : notes) std::printf("failed: %s\n", n.c_str());
}

}  // namespace

void register_compare_command(CLI::App& app) {
  auto f = std::make_shared<CompareFlags>();
  auto* cmd = app.add_subcommand("compare", "the paper's scenarios (reference state, Tables 2-5) on the table and on "
                                            "live FE side by side, with the paper's values");
  cmd->add_option("--table", f->table, "force table (HDF5); default: the shipped data/elbow_table.h5");
  cmd->add_option("--model", f->model, "model configuration (TOML) solved live; default: data/upper_limb.toml");
  cmd->add_option("--method", f->method, "the table's method (secant is the paper's)")->capture_default_str();
  cmd->add_option("--tol", f->tol_Nmm, "live |M| tolerance, N*mm (default 1e-3; the table uses the paper's 1e-5)");
  cmd->add_option("--moment", f->moment,
                  "lever-arm | continuum | both (each scenario both ways, with the difference)")
      ->capture_default_str();
  cmd->add_option("--effective-lever-arms", f->effective_lever_arms,
                  "also write the table's effective lever arms M/F beside the tendon-excursion ones (CSV)");
  auto* js = cmd->add_flag("--json", f->json, "JSON output");
  auto* cs = cmd->add_flag("--csv", f->csv, "CSV output, one row per scenario");
  js->excludes(cs);
  cmd->callback([f] {
    SolveOptions to;
    to.method = parse_method(f->method);
    const bool both = f->moment == "both";
    const MomentMode mode = both ? MomentMode::continuum : compare_moment_mode(f->moment);
    SolveOptions lo = to;
    lo.tol_Nmm = f->tol_Nmm.value_or(kLiveTol_Nmm);
    if (!(lo.tol_Nmm > 0.0) || !std::isfinite(lo.tol_Nmm)) throw InputError("--tol must be > 0");
    const std::vector<SeriesStep> table5 = read_series(shipped_file(kTable5SeriesFile));
    const ForceSetup setup = load_force_setup({f->table, f->model, true, eq::WarmStateRead::on_demand});
    const auto table = table_engine(setup);
    const PredictorCorrector live(table, live_engine(setup));
    // Refused before any FE solve: a table without hinge moments cannot give the continuum side.
    table->require_moment_data(mode);
    if (!f->effective_lever_arms.empty())
      write_effective_lever_arms_csv(f->effective_lever_arms, effective_lever_arms(setup.table));
    const auto run = [&](MomentMode mode) {
      SolveOptions t = to, l = lo;
      t.moment = l.moment = mode;
      return compare_paper_scenarios(*table, live, table5, t, l);
    };
    bool converged = true;
    if (both) {
      const BothModes m{run(MomentMode::lever_arm), run(MomentMode::continuum)};
      converged = m.lever_arm.all_converged() && m.continuum.all_converged();
      if (f->json)
        print_both_json(setup, m);
      else if (f->csv)
        print_both_csv(m);
      else
        print_both_text(setup, m);
    } else {
      const Comparison c = run(mode);
      converged = c.all_converged();
      if (f->json)
        print_json(setup, c, mode);
      else if (f->csv)
        print_csv(c);
      else
        print_text(setup, c, mode);
    }
    std::fflush(stdout);
    if (!converged) throw NotConverged("some scenarios did not converge (see the rows marked failed)");
  });
}

}  // namespace elbow::app
