// `elbow import-table` and `elbow solve forward|inverse|state|series`: thin CLI over eq::Engine
// (on the table, or the table with live-FE fallback) and eq::PredictorCorrector (--live).
// Exit codes (via main): 0 converged, 2 bad input (InputError), 3 not converged or untrusted.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <future>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/batch_output.hpp"
#include "apps/commands.hpp"
#include "apps/series_export.hpp"
#include "apps/solve_backend.hpp"
#include "common/domain.hpp"
#include "equilibrium/answer_json.hpp"
#include "common/csv_table.hpp"
#include "equilibrium/engine.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"

namespace elbow::app {
namespace {

using nlohmann::json;
using namespace elbow::eq;

// Flags shared by every `solve` scenario.
struct CommonFlags {
  std::string table;
  std::string method = "newton";
  std::string moment = "lever-arm";
  std::optional<double> tol_Nmm;
  std::optional<double> theta0, theta1, alpha1;
  bool json = false;
  bool history = false;
  bool allow_untrusted = false;
  std::string model;
  int max_iterations = 100;
  bool live = false, no_live_fallback = false, beyond_grid = false;
};

void add_common(CLI::App* cmd, CommonFlags& f, bool with_start) {
  cmd->add_option("--table", f.table, "force table (HDF5, schema v1); default: the shipped data/elbow_table.h5");
  cmd->add_option("--method", f.method, eq::method_choices() + " (with --live: the table predictor's)")
      ->capture_default_str();
  cmd->add_option("--moment", f.moment,
                  "lever-arm (the paper's, tendon-excursion lever arms) | continuum (the table's hinge moments)")
      ->capture_default_str();
  cmd->add_option("--tol", f.tol_Nmm, "stop when |M| <= tol, N*mm; default 1e-5 (paper eq. 34), 1e-3 with --live");
  if (with_start) {
    cmd->add_option("--theta0", f.theta0, "start angle (deg); secant: auxiliary theta(0), default 60");
    cmd->add_option("--theta1", f.theta1, "secant's first iterate theta(1) (deg), default theta0 + 1");
    cmd->add_option("--alpha1", f.alpha1, "inverse: first iterate alpha(1), default 0.5");
  }
  cmd->add_flag("--json", f.json, "JSON output (one object, or one line per query)");
  cmd->add_flag("--history", f.history, "per-iteration x, forces, M and slope (Tables 2-5 columns)");
  cmd->add_flag("--allow-untrusted", f.allow_untrusted, "answer from untrusted table cells, marked trusted=false");
  cmd->add_option("--model", f.model,
                  "model configuration (TOML): checked against the table's model_sha256 and solved live where the "
                  "table is untrusted; default with the default table or --live: data/upper_limb.toml");
  cmd->add_option("--max-iterations", f.max_iterations, "iteration limit")->capture_default_str();
  auto* live = cmd->add_flag("--live", f.live,
                             "whole equilibrium on live FE, the table's answer as predictor (each secant step an FE solve)");
  auto* nofb = cmd->add_flag("--no-live-fallback", f.no_live_fallback,
                             "never solve FE: untrusted table data is an error (or, with --allow-untrusted, used)");
  live->excludes(nofb);
  cmd->add_flag("--beyond-grid", f.beyond_grid,
                "let the solve leave the table's grid (to " + theta_range_text() +
                    " deg or [0, 1]); solved live there, needs a model");
}

SolveOptions options_from(const CommonFlags& f) {
  SolveOptions o;
  o.method = parse_method(f.method);
  o.moment = parse_moment_mode(f.moment);
  o.tol_Nmm = f.tol_Nmm.value_or(f.live ? kLiveTol_Nmm : 1e-5);  // docs/equilibrium.md, Live FE
  o.theta0_deg = f.theta0;
  o.theta1_deg = f.theta1;
  o.alpha1 = f.alpha1;
  o.history = f.history;
  o.allow_untrusted = f.allow_untrusted;
  o.max_iterations = f.max_iterations;
  o.beyond_grid = f.beyond_grid;
  return o;
}

// What a `solve` runs on, from its flags.
SolveBackend backend_from(const CommonFlags& f) {
  return SolveBackend(load_force_setup({f.table, f.model, f.live, eq::WarmStateRead::on_demand}),
                      {f.live, f.no_live_fallback, f.beyond_grid});
}

void print_text(const Answer& a) {
  const bool inverse = a.scenario == Scenario::inverse;
  std::printf("%s = %.6f  (M = %.3e N*mm, B = %.4f N, T = %.4f N, %d iterations, %s, %s, error estimate %.2e)\n",
              solved_key(a), solved_value(a), a.moment_Nmm, a.biceps_force_N, a.triceps_force_N, a.iterations,
              a.method.c_str(), a.trusted ? "trusted" : "UNTRUSTED", a.error_estimate);
  std::printf("source %s, %d FE solves, wall %.3g s, moment %s", a.source.c_str(), a.fe_solves, a.wall_s,
              moment_mode_name(a.moment).c_str());
  if (a.prediction && a.prediction->converged)
    std::printf("; predicted by the table: %s = %.6f (%d iterations, live - table = %.3e)", solved_key(a),
                a.prediction->value, a.prediction->iterations, solved_value(a) - a.prediction->value);
  else if (a.prediction)
    std::printf("; no table prediction (started from the paper's secant points)");
  std::printf("\n");
  if (!a.history.empty()) {
    std::printf("%3s %12s %14s %14s %14s %14s\n", "i", solved_key(a), "F_T_N", "F_B_N",
                "M_Nmm", "slope");
    for (const auto& r : a.history)
      std::printf("%3d %12.6f %14.6e %14.6e %14.6e %14.6e\n", r.i, r.x, r.triceps_force_N, r.biceps_force_N,
                  r.moment_Nmm, r.slope);
  }
  if (a.method == method_name(Method::interp))
    for (const auto& r : a.roots)
      std::printf("root %s = %.6f  dM/dx = %.4e  %s%s\n", solved_key(a), r.x, r.slope,
                  inverse ? "" : (r.stable ? "stable" : "unstable"), r.trusted ? "" : " UNTRUSTED");
}

// Single answer: printed only when converged; otherwise the failure is the (exit 3) error.
void emit_single(const Answer& a, const CommonFlags& f) {
  if (!a.converged) throw NotConverged(scenario_name(a.scenario) + " (" + a.method + "): " + a.message);
  if (f.json)
    std::cout << answer_to_json(a).dump(2) << "\n";
  else
    print_text(a);
}

// Batch: one line per query; a failed query prints an error object instead of a result.
struct BatchTally {
  int bad_input = 0, not_converged = 0;
  void add(const BatchTally& o) {
    bad_input += o.bad_input;
    not_converged += o.not_converged;
  }
  void finish(std::size_t n) const {
    if (bad_input) throw InputError(std::to_string(bad_input) + " of " + std::to_string(n) + " batch queries had bad input");
    if (not_converged)
      throw NotConverged(std::to_string(not_converged) + " of " + std::to_string(n) +
                         " batch queries did not converge or were untrusted");
  }
};

const char* kCsvColumns =
    "theta_deg,alpha_b,alpha_t,force_N,moment_Nmm,iterations,converged,trusted,biceps_force_N,triceps_force_N,"
    "error_estimate,source,fe_solves";

void emit_row(const Answer& a, bool as_json) {
  if (as_json) {
    std::cout << answer_to_json(a).dump() << "\n";
    return;
  }
  if (a.t) std::printf("%.9g,", *a.t);  // not std::to_string: its fixed 6 decimals print t = 1e-7 as 0.000000
  std::printf("%.9g,%.9g,%.9g,%.9g,%.6e,%d,%d,%d,%.9g,%.9g,%.3e,%s,%d\n", a.theta_deg, a.alpha_b, a.alpha_t,
              a.force_N, a.moment_Nmm, a.iterations, a.converged ? 1 : 0, a.trusted ? 1 : 0, a.biceps_force_N,
              a.triceps_force_N, a.error_estimate, a.source.c_str(), a.fe_solves);
}

// A batch's own flags: its input, where its lines go and in which form.
struct BatchFlags {
  std::string input, out;
  bool csv = false;
};

CLI::Option* add_batch(CLI::App* cmd, BatchFlags& b, const char* columns) {
  auto* bo = cmd->add_option("--batch", b.input, columns);
  auto* csv = cmd->add_flag("--csv", b.csv,
                            "with --batch: CSV lines, every number in its shortest exact form (the fastest output)");
  auto* out = cmd->add_option("--out", b.out, "with --batch: write the lines to FILE, replaced only when complete");
  csv->excludes(cmd->get_option("--json"))->needs(bo);
  out->needs(bo);
  return bo;
}

// One thread's share of a block of rows: its lines, in row order, and its failures.
struct BatchPart {
  std::string lines;
  BatchTally tally;
  std::exception_ptr error;  // anything but bad input or no convergence: rethrown by the caller
};

template <typename Solve>
void solve_rows(std::size_t begin, std::size_t end, BatchFormat format, const Solve& solve, BatchPart& part) {
  try {
    for (std::size_t r = begin; r < end; ++r) {
      try {
        const Answer a = solve(r);
        if (a.converged) {
          format_answer(format, a, part.lines);
        } else {
          ++part.tally.not_converged;
          format_failure(format, r, scenario_name(a.scenario) + " (" + a.method + "): " + a.message, part.lines);
        }
      } catch (const InputError& e) {
        ++part.tally.bad_input;
        format_failure(format, r, e.what(), part.lines);
      } catch (const NotConverged& e) {
        ++part.tally.not_converged;
        format_failure(format, r, e.what(), part.lines);
      }
    }
  } catch (...) {
    part.error = std::current_exception();
  }
}

// One block's rows split over parts.size() threads, each formatting its share into its part.
template <typename Solve>
void solve_block(std::size_t begin, std::size_t rows, BatchFormat format, const Solve& solve,
                 std::vector<BatchPart>& parts) {
  const std::size_t n = parts.size();
  auto share = [&](std::size_t k) { solve_rows(begin + rows * k / n, begin + rows * (k + 1) / n, format, solve, parts[k]); };
  std::vector<std::thread> helpers;
  try {
    for (std::size_t k = 1; k < n; ++k) helpers.emplace_back(share, k);
  } catch (...) {  // a thread that could not start: the started ones are joined, not terminated
    for (auto& t : helpers) t.join();
    throw;
  }
  share(0);
  for (auto& t : helpers) t.join();
}

// Rows are solved and formatted a block at a time and written in row order. On a table-only
// backend (the engine is const, the table read-only) each block is split over the cores.
// A block is written while the next one is solved: the write (mostly the kernel copying the
// lines into the page cache) used to leave the solving threads idle; 135 MB of JSON lines
// for 2·10⁵ queries. The two blocks' buffers alternate, so their pages are faulted in once.
template <typename Solve>
void run_batch(const CsvTable& csv, const CommonFlags& f, const BatchFlags& b, bool table_only, Solve&& solve) {
  constexpr std::size_t kBlockRows = 16384;
  const BatchFormat format = b.csv ? BatchFormat::csv : (f.json ? BatchFormat::json : BatchFormat::text);
  BatchOutput out(b.out);
  if (format != BatchFormat::json) out.write(std::string(kCsvColumns) + "\n");
  const std::size_t threads =
      table_only && csv.size() >= 2 * kBlockRows ? std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8) : 1;
  std::array<std::vector<BatchPart>, 2> blocks{std::vector<BatchPart>(threads), std::vector<BatchPart>(threads)};
  // Room for a block's lines from the start: grown by doubling, each buffer was copied and
  // faulted in twice its size. Pages not written are never touched.
  const std::size_t line_bytes = format == BatchFormat::json ? 1024 : 256;
  const std::size_t part_rows = std::min(kBlockRows, csv.size()) / threads + 1;
  for (std::size_t k = 0; k < (csv.size() > kBlockRows ? 2 : 1); ++k)
    for (BatchPart& p : blocks[k]) p.lines.reserve(part_rows * line_bytes);
  auto write_block = [&out](std::vector<BatchPart>& parts) {
    for (BatchPart& p : parts) {
      out.write(p.lines);
      p.lines.clear();
    }
  };
  std::future<void> writing;  // the previous block's write; declared after out, so finished before out closes
  BatchTally tally;
  for (std::size_t begin = 0, k = 0; begin < csv.size(); begin += kBlockRows, k ^= 1) {
    std::vector<BatchPart>& parts = blocks[k];
    solve_block(begin, std::min(kBlockRows, csv.size() - begin), format, solve, parts);
    if (writing.valid()) writing.get();  // rethrows its write error
    const auto failed = std::find_if(parts.begin(), parts.end(), [](const BatchPart& p) { return p.error != nullptr; });
    if (failed != parts.end()) {
      // The lines before the failure are written, as when every block was written in turn.
      for (auto p = parts.begin(); p != failed; ++p) out.write(p->lines);
      std::rethrow_exception(failed->error);
    }
    for (BatchPart& p : parts) {
      tally.add(p.tally);
      p.tally = {};
    }
    writing = std::async(std::launch::async, write_block, std::ref(parts));
  }
  if (writing.valid()) writing.get();
  out.commit();
  tally.finish(csv.size());
}

void register_import(CLI::App& app) {
  auto* cmd = app.add_subcommand("import-table", "convert a paper-style force CSV into a force table (schema v2)");
  auto csv = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--csv", *csv, "CSV with columns muscle, alpha, theta_deg, force_N")->required();
  cmd->add_option("--out", *out, "output table (HDF5)")->required();
  cmd->callback([csv, out] {
    const ForceTable t = import_paper_csv(*csv);
    write_table(*out, t);
    std::printf("wrote %s: %zu theta x (%zu biceps, %zu triceps) alpha nodes, model_sha256 %s\n", out->c_str(),
                t.theta_deg.size(), t.biceps.alpha.size(), t.triceps.alpha.size(), t.model_sha256.c_str());
  });
}

void register_forward(CLI::App* solve) {
  auto* cmd = solve->add_subcommand("forward", "solve theta from alpha_b, alpha_t, F (also the force-driven case)");
  auto f = std::make_shared<CommonFlags>();
  auto q = std::make_shared<ForwardQuery>();
  auto batch = std::make_shared<BatchFlags>();
  add_common(cmd, *f, true);
  auto* ab = cmd->add_option("--alpha-b", q->alpha_b, "biceps activation");
  auto* at = cmd->add_option("--alpha-t", q->alpha_t, "triceps activation");
  auto* fo = cmd->add_option("--force", q->force_N, "external force F, N");
  auto* bo = add_batch(cmd, *batch, "CSV with columns alpha_b, alpha_t, force_N");
  ab->excludes(bo);
  at->excludes(bo);
  fo->excludes(bo);
  cmd->callback([=] {
    const SolveBackend engine = backend_from(*f);
    const SolveOptions o = options_from(*f);
    engine.require_supported(o);
    if (!batch->input.empty()) {
      const CsvTable csv = CsvTable::read(batch->input);
      const auto cb = csv.column("alpha_b"), ct = csv.column("alpha_t"), cf = csv.column("force_N");
      run_batch(csv, *f, *batch, engine.table_only(), [&](std::size_t r) {
        return engine.forward({csv.number(r, cb), csv.number(r, ct), csv.number(r, cf)}, o);
      });
      return;
    }
    if (!ab->count() || !at->count() || !fo->count())
      throw InputError("solve forward needs --alpha-b, --alpha-t and --force (or --batch FILE)");
    emit_single(engine.forward(*q, o), *f);
  });
}

void register_inverse(CLI::App* solve) {
  auto* cmd = solve->add_subcommand("inverse", "solve one muscle's activation from theta, the other alpha, F");
  auto f = std::make_shared<CommonFlags>();
  auto muscle = std::make_shared<std::string>();
  auto theta = std::make_shared<double>(0.0);
  auto alpha_b = std::make_shared<double>(0.0);
  auto alpha_t = std::make_shared<double>(0.0);
  auto force = std::make_shared<double>(0.0);
  auto batch = std::make_shared<BatchFlags>();
  add_common(cmd, *f, true);
  cmd->add_option("--muscle", *muscle, "biceps | triceps: whose activation is solved")->required();
  auto* th = cmd->add_option("--theta", *theta, "elbow angle, deg");
  auto* ab = cmd->add_option("--alpha-b", *alpha_b, "biceps activation (when solving triceps)");
  auto* at = cmd->add_option("--alpha-t", *alpha_t, "triceps activation (when solving biceps)");
  auto* fo = cmd->add_option("--force", *force, "external force F, N");
  auto* bo = add_batch(cmd, *batch, "CSV with columns theta_deg, alpha_t|alpha_b (the other), force_N");
  for (auto* single : {th, ab, at, fo}) single->excludes(bo);
  cmd->callback([=] {
    const Muscle m = parse_muscle(*muscle);
    // The solved muscle's own activation is the unknown: a value for it would be silently ignored.
    const auto* solved = m == Muscle::biceps ? ab : at;
    if (solved->count())
      throw InputError(std::string(solved->get_name()) + " is what --muscle " + *muscle + " solves for; give the other "
                       "muscle's activation (and --alpha1 for the start)");
    const SolveBackend engine = backend_from(*f);
    const SolveOptions o = options_from(*f);
    engine.require_supported(o);
    const std::string other = m == Muscle::biceps ? "alpha_t" : "alpha_b";
    if (!bo->empty()) {
      const CsvTable csv = CsvTable::read(batch->input);
      const auto ct = csv.column("theta_deg"), co = csv.column(other), cf = csv.column("force_N");
      run_batch(csv, *f, *batch, engine.table_only(), [&](std::size_t r) {
        return engine.inverse({m, csv.number(r, ct), csv.number(r, co), csv.number(r, cf)}, o);
      });
      return;
    }
    const auto* given = m == Muscle::biceps ? at : ab;
    if (!th->count() || !given->count() || !fo->count())
      throw InputError("solve inverse --muscle " + *muscle + " needs --theta, --" +
                       std::string(m == Muscle::biceps ? "alpha-t" : "alpha-b") + " and --force (or --batch FILE)");
    emit_single(engine.inverse({m, *theta, m == Muscle::biceps ? *alpha_t : *alpha_b, *force}, o), *f);
  });
}

void register_state(CLI::App* solve) {
  auto* cmd = solve->add_subcommand("state", "external force F in equilibrium at theta, alpha_b, alpha_t (eq. 35)");
  auto f = std::make_shared<CommonFlags>();
  auto q = std::make_shared<StateQuery>();
  add_common(cmd, *f, false);
  cmd->add_option("--theta", q->theta_deg, "elbow angle, deg")->required();
  cmd->add_option("--alpha-b", q->alpha_b, "biceps activation")->required();
  cmd->add_option("--alpha-t", q->alpha_t, "triceps activation")->required();
  cmd->callback([=] { emit_single(backend_from(*f).state(*q, options_from(*f)), *f); });
}

void register_series(CLI::App* solve) {
  auto* cmd = solve->add_subcommand("series", "time series of activations, each step warm-started");
  auto f = std::make_shared<CommonFlags>();
  auto input = std::make_shared<std::string>();
  add_common(cmd, *f, true);
  cmd->add_option("--input", *input, "CSV with columns t, alpha_b, alpha_t, force_N")->required();
  auto exports = std::make_shared<SeriesExportPaths>();
  cmd->add_option("--sto", exports->sto, "also write the motion (time, r_elbow_flex) as OpenSim .sto");
  cmd->add_option("--mot", exports->mot, "also write the motion as OpenSim .mot");
  cmd->add_option("--sto-forces", exports->sto_forces, "also write activations and forces as OpenSim .sto");
  cmd->callback([=] {
    const CsvTable csv = CsvTable::read(*input);
    const auto c_t = csv.column("t"), cb = csv.column("alpha_b"), ct = csv.column("alpha_t"),
               cf = csv.column("force_N");
    std::vector<SeriesStep> steps;
    for (std::size_t r = 0; r < csv.size(); ++r)
      steps.push_back({csv.number(r, c_t), csv.number(r, cb), csv.number(r, ct), csv.number(r, cf)});
    check_series_exports(*exports, steps);
    const SolveBackend engine = backend_from(*f);
    const SolveOptions o = options_from(*f);
    engine.require_supported(o);
    const auto answers = engine.series(steps, o);
    if (!f->json) std::printf("t,%s\n", kCsvColumns);
    for (const auto& a : answers) {
      if (!a.converged) {
        std::fflush(stdout);
        char t[32];
        std::snprintf(t, sizeof t, "%.9g", *a.t);
        throw NotConverged(std::string("series step t = ") + t + " (" + a.method + "): " + a.message);
      }
      emit_row(a, f->json);
    }
    write_series_exports(*exports, answers);
  });
}

}  // namespace

void register_equilibrium_commands(CLI::App& app) {
  register_import(app);
  auto* solve = app.add_subcommand("solve", "equilibrium of the elbow moment balance (docs/model.md §7)");
  solve->require_subcommand(1);
  register_forward(solve);
  register_inverse(solve);
  register_state(solve);
  register_series(solve);
}

}  // namespace elbow::app
