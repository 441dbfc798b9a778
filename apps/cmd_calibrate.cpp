// `elbow calibrate`: fit the parametric geometry to the paper's force tables (NLopt), or
// with --check compare the current model with them on a dense grid, or with --lever-arms fit
// the muscles' lines of action to the paper's lever-arm polynomials.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <exception>
#include <functional>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "common/data_files.hpp"
#include "equilibrium/output_file.hpp"
#include "equilibrium/paper_import.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"
#include "model/calibration.hpp"
#include "model/lever_arm_fit.hpp"
#include "tabulate/tabulator.hpp"
#include "model/validate_model.hpp"

namespace elbow::app {
namespace {

struct CalibrateOptions {
  std::string model = shipped_file_or_empty(kDefaultModelFile);  // empty: resolved (or refused) when run
  std::string paper = shipped_file_or_empty(kPaperTablesFile);
  std::vector<std::string> muscles{"biceps", "triceps"};
  int max_evaluations = 16;
  int global_evaluations = model::CalibrationOptions{}.global_evaluations;
  bool no_contact = false;  // fit without contact (faster; the table has contact)
  double reference_weight = model::CalibrationOptions{}.reference_weight;
  bool max_evaluations_given = false;  // --lever-arms keeps its own default (LeverArmFitOptions) unless given
  std::string check_theta = "10:150:10", check_alpha = "0:1:0.1";
  std::string table;  // --check against a tabulated table instead of new solves
  bool write = false, check = false, json = false;
  bool lever_arms = false, cylinder_only = false;
  int starts = model::LeverArmFitOptions{}.starts;
};

// One thread per muscle; an exception in any of them is rethrown here after all joined.
void run_per_muscle(std::size_t n, const std::function<void(std::size_t)>& work) {
  std::vector<std::exception_ptr> errors(n);
  std::vector<std::thread> workers;
  for (std::size_t i = 0; i < n; ++i)
    workers.emplace_back([&, i] {
      try {
        work(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    });
  for (auto& w : workers) w.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Writes text over the model file through a temporary: the model file is replaced only after
// the whole text is flushed and closed without error (never a half-written model).
void replace_model_file(const std::string& path, const std::string& text) {
  eq::check_output_path(path);  // a symlinked model is not replaced by a copy
  const std::string tmp = eq::temporary_path(path);
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out) out.write(text.data(), std::streamsize(text.size()));
    if (out) out.flush();
    if (out) out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw InputError("calibrate: cannot write " + tmp + "; " + path + " left unchanged");
    }
  }
  eq::commit_temporary(tmp, path);
}

// --lever-arms: fits each muscle's line of action; --write puts them into the model file.
void fit_lever_arms(const CalibrateOptions& opt, const model::LoadedModel& loaded) {
  model::LeverArmFitOptions fo;
  fo.cylinder_only = opt.cylinder_only;
  fo.starts = opt.starts;
  if (opt.max_evaluations_given) fo.max_evaluations = opt.max_evaluations;
  const std::size_t n = opt.muscles.size();
  std::vector<model::LeverArmFitResult> results(n);
  run_per_muscle(n, [&](std::size_t i) { results[i] = model::fit_line_of_action(loaded.config, opt.muscles[i], fo); });
  std::string text = loaded.text;
  nlohmann::json out = nlohmann::json::object();
  const auto vec = [](const std::optional<model::Vec3>& p) {
    return p ? nlohmann::json{p->x(), p->y(), p->z()} : nlohmann::json(nullptr);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = results[i];
    const model::WrapCylinder& w = *r.line.wrap;
    text = model::write_line_of_action_into(text, opt.muscles[i], r.line);
    if (opt.json) {
      out[opt.muscles[i]] = {{"wrap_centre_mm", {w.centre_mm.x(), w.centre_mm.y()}}, {"wrap_radius_mm", w.radius_mm},
                             {"humerus_via_mm", vec(r.line.humerus_via_mm)}, {"forearm_via_mm", vec(r.line.forearm_via_mm)},
                             {"max_error_mm", r.max_error_mm}, {"straight_line_max_error_mm", r.straight_max_error_mm},
                             {"min_clearance_mm", r.min_clearance_mm}, {"clearance_theta_deg", r.clearance_theta_deg},
                             {"clearance_point", r.clearance_point}, {"feasible", r.feasible},
                             {"evaluations", r.n_evaluations}, {"best_start", r.best_start}, {"nlopt_status", r.status}};
      continue;
    }
    std::printf("%s: max |l - l_paper| over 10..150 deg: %.3f mm (straight centroid line: %.2f mm); %d evaluations, "
                "best start %d (%s)\n",
                opt.muscles[i].c_str(), r.max_error_mm, r.straight_max_error_mm, r.n_evaluations, r.best_start,
                r.status.c_str());
    std::printf("  wrap cylinder: centre (y, z) = (%.3f, %.3f) mm, radius %.3f mm\n", w.centre_mm.x(), w.centre_mm.y(),
                w.radius_mm);
    if (r.line.humerus_via_mm)
      std::printf("  humerus via point: (%.3f, %.3f, %.3f) mm\n", r.line.humerus_via_mm->x(), r.line.humerus_via_mm->y(),
                  r.line.humerus_via_mm->z());
    if (r.line.forearm_via_mm)
      std::printf("  forearm via point at theta_0: (%.3f, %.3f, %.3f) mm\n", r.line.forearm_via_mm->x(),
                  r.line.forearm_via_mm->y(), r.line.forearm_via_mm->z());
    std::printf("  smallest clearance from the cylinder over 10..150 deg: %.4f mm (%s at theta = %.2f deg)%s\n",
                r.min_clearance_mm, r.clearance_point.c_str(), r.clearance_theta_deg, r.feasible ? "" : "  NOT USABLE");
  }
  model::parse_model_config(text, opt.model);  // the rewritten file must still be a valid model
  if (opt.write) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto& r = results[i];
      if (r.feasible) continue;
      char why[200];
      std::snprintf(why, sizeof why, "max error %g mm, clearance %g mm (needs >= %g mm)", r.max_error_mm,
                    r.min_clearance_mm, fo.min_clearance_mm);
      throw InputError("calibrate --lever-arms: the " + opt.muscles[i] + " fit found no usable path (" + why +
                       "); " + opt.model + " left unchanged");
    }
    replace_model_file(opt.model, text);
    if (!opt.json) std::printf("wrote the fitted lines of action into %s\n", opt.model.c_str());
  }
  if (opt.json) std::printf("%s\n", out.dump(2).c_str());
}

// docs/model.md §8: the column figures and the shape features of a comparison grid.
nlohmann::json metric_json(const model::Comparison& c) {
  const model::ColumnErrors e = model::column_errors(c);
  const model::ShapeFeatures f = model::shape_features(c);
  nlohmann::json columns = nlohmann::json::array();
  for (std::size_t j = 0; j < e.alpha.size(); ++j) columns.push_back({{"alpha", e.alpha[j]}, {"e", e.e[j]}});
  return {{"passive", e.passive},
          {"active", e.active},
          {"mean_alpha_ge_0_5", e.mean_high},
          {"columns", columns},
          {"shape",
           {{"theta_rises", f.theta_rises},
            {"alpha_falls", f.alpha_falls},
            {"passive_at_max_theta_N", f.at_max_theta_passive_N},
            {"passive_ratio_90_10", f.passive_ratio},
            {"peak_theta_deg_alpha_1", f.peak_theta_deg},
            {"peak_N_alpha_1", f.peak_N}}}};
}

nlohmann::json comparison_json(const model::Comparison& c) {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : c.points)
    pts.push_back({{"theta_deg", p.theta_deg}, {"alpha", p.alpha}, {"paper_N", p.paper_N}, {"model_N", p.model_N},
                   {"converged", p.converged}});
  return {{"n_points", c.points.size()},           {"rms_relative", c.rms_relative},
          {"max_relative", c.max_relative},        {"n_failed", c.n_failed},
          {"mean_stretch_all_points", c.mean_stretch_all}, {"mean_stretch_muscle", c.mean_stretch_muscle},
          {"wall_s", c.wall_s},                    {"metric", metric_json(c)},
          {"points", pts}};
}

nlohmann::json reference_json(const model::ComparisonPoint& p) {
  return {{"theta_deg", p.theta_deg}, {"alpha", p.alpha},      {"paper_N", p.paper_N},
          {"model_N", p.model_N},     {"converged", p.converged}, {"relative_error", p.relative_error()}};
}

void print_comparison(const std::string& muscle, const model::Comparison& c) {
  std::printf("%s: %zu points, %d not converged, %.0f s\n", muscle.c_str(), c.points.size(), c.n_failed, c.wall_s);
  const model::ColumnErrors e = model::column_errors(c);
  std::printf("  docs/model.md §8 column metric: passive %.3f, active %.3f, mean over alpha >= 0.5 %.3f\n  e_j:", e.passive,
              e.active, e.mean_high);
  for (std::size_t j = 0; j < e.alpha.size(); ++j) std::printf(" %g: %.3f", e.alpha[j], e.e[j]);
  std::printf("\n");
  const model::ShapeFeatures f = model::shape_features(c);
  std::printf("  shape: F rises with theta at %d places, falls with alpha at %d; F(max theta, 0) = %.1f N; "
              "F(90, 0)/F(10, 0) = %.3f; alpha = 1 peaks at %.0f deg, %.1f N\n",
              f.theta_rises, f.alpha_falls, f.at_max_theta_passive_N, f.passive_ratio, f.peak_theta_deg, f.peak_N);
  if (std::isfinite(c.mean_stretch_all))
    std::printf("  mean fibre stretch at theta_0, alpha 0: %.4f (muscle tissue), %.4f (all points)\n",
                c.mean_stretch_muscle, c.mean_stretch_all);
}

// The option rules a parse cannot express; fills the defaults of --model and --paper.
void check_calibrate_options(CalibrateOptions& opt, bool reference_weight_given) {
  if (!opt.table.empty() && !opt.check) throw InputError("--table needs --check");
  for (const auto& m : opt.muscles) muscle_index(m, "--muscles:");
  if (opt.max_evaluations < 1) throw InputError("--max-evaluations must be at least 1");
  if (opt.global_evaluations < 0) throw InputError("--global-evaluations must be at least 0");
  if (!(opt.reference_weight >= 0.0) || !std::isfinite(opt.reference_weight))
    throw InputError("--reference-weight must be a finite number >= 0");
  if (reference_weight_given && (opt.check || opt.lever_arms))
    throw InputError("--reference-weight applies to the force fit only, not to --check or --lever-arms");
  if ((opt.cylinder_only || opt.starts != model::LeverArmFitOptions{}.starts) && !opt.lever_arms)
    throw InputError("--cylinder-only and --starts need --lever-arms");
  if (opt.lever_arms && (opt.check || !opt.table.empty())) throw InputError("--lever-arms cannot be combined with --check");
  if (opt.starts < 1) throw InputError("--starts must be at least 1");
  if (opt.model.empty()) opt.model = model::default_model_path();
  if (opt.paper.empty()) opt.paper = shipped_file(kPaperTablesFile);
}

// --lever-arms: the model is read without the lines of action being refitted (the fit does not
// use them), so a path the model checks reject can be refitted; the write-back starts from the
// file's own text.
void run_lever_arm_fit(const CalibrateOptions& opt) {
  const std::string text = model::read_model_file(opt.model);
  std::string stripped = text;
  for (const auto& m : opt.muscles) stripped = model::remove_line_of_action(stripped, m);
  model::LoadedModel loaded = model::parse_model_config(stripped, opt.model);
  loaded.text = text;
  fit_lever_arms(opt, loaded);
}

// --check: the §8 figures of the model (solved here) or of a table, per muscle.
void run_check(const CalibrateOptions& opt, const model::LoadedModel& loaded, const eq::ForceTable& paper) {
  const std::size_t n = opt.muscles.size();
  const std::vector<double> theta = model::parse_axis(opt.check_theta, "theta");
  const std::vector<double> alpha = model::parse_axis(opt.check_alpha, "alpha");
  for (double t : theta)
    for (double a : alpha) model::check_state_input(t, a);
  std::vector<model::Comparison> results(n);
  if (!opt.table.empty()) {
    const eq::ForceTable table = eq::read_table(opt.table);
    if (table.model_sha256 != loaded.sha256)
      std::fprintf(stderr, "calibrate: note: %s was tabulated from another model than %s (model_sha256 differs)\n",
                   opt.table.c_str(), opt.model.c_str());
    for (std::size_t i = 0; i < n; ++i)
      results[i] = model::compare_table_with_paper(table, opt.muscles[i], paper, theta, alpha);
  } else {
    run_per_muscle(n, [&](std::size_t i) {
      results[i] = model::compare_with_paper(loaded.config, opt.muscles[i], paper, theta, alpha);
    });
  }
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < n; ++i) {
    if (opt.json) out[opt.muscles[i]] = comparison_json(results[i]);
    else print_comparison(opt.muscles[i], results[i]);
  }
  if (opt.json) std::printf("%s\n", out.dump(2).c_str());
}

nlohmann::json fit_json(const model::CalibrationResult& r, const model::CalibrationOptions& co) {
  nlohmann::json j = {{"stress_free_angle_deg", r.best.stress_free_angle_deg},
                      {"fibre_slack", r.best.fibre_slack}, {"connective_tissue_share", r.best.connective_share},
                      {"section_scale", r.best.section_scale},
                      {"tendon_scale", r.best.tendon_scale},
                      {"tendon_section_scale", r.best.tendon_section_scale}, {"objective", r.objective},
                      {"evaluations", r.n_evaluations}, {"nlopt_status", r.status},
                      {"reference_weight", co.reference_weight},
                      {"fit", comparison_json(r.fit)}};
  if (!r.reference.points.empty()) j["reference"] = reference_json(r.reference.points[0]);
  return j;
}

void print_fit(const std::string& muscle, const model::CalibrationResult& r) {
  std::printf("%s: theta_s %.3f deg, fibre slack %.4f, connective share %.4f, section scale %.4f, tendon scale "
              "%.4f, tendon section scale %.4f; objective %.4g after %d evaluations (%s)\n",
              muscle.c_str(), r.best.stress_free_angle_deg, r.best.fibre_slack, r.best.connective_share,
              r.best.section_scale, r.best.tendon_scale,
              r.best.tendon_section_scale, r.objective, r.n_evaluations, r.status.c_str());
  print_comparison(muscle, r.fit);
  if (!r.reference.points.empty()) {
    const model::ComparisonPoint& p = r.reference.points[0];
    std::printf("  reference state (theta %g deg, alpha %g): model %.1f N, paper %.1f N (%+.1f %%)\n", p.theta_deg,
                p.alpha, p.model_N, p.paper_N, 100 * p.relative_error());
  }
}

// The force fit of docs/calibration.md, every muscle at once; --write puts the values into
// the model file once the rewritten text has passed the model checks.
void run_force_fit(const CalibrateOptions& opt, const model::LoadedModel& loaded, const eq::ForceTable& paper) {
  const std::size_t n = opt.muscles.size();
  model::CalibrationOptions co;
  co.max_evaluations = opt.max_evaluations;
  co.global_evaluations = opt.global_evaluations;
  co.contact = !opt.no_contact;
  co.reference_weight = opt.reference_weight;
  std::vector<model::CalibrationResult> results(n);
  run_per_muscle(n, [&](std::size_t i) { results[i] = model::calibrate_muscle(loaded.config, opt.muscles[i], paper, co); });
  std::string text = loaded.text;
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < n; ++i) {
    const model::MuscleConfig calibrated = model::apply_knobs(loaded.config.muscle(opt.muscles[i]), results[i].best);
    text = model::write_knobs_into(text, opt.muscles[i], calibrated);
    if (opt.json) out[opt.muscles[i]] = fit_json(results[i], co);
    else print_fit(opt.muscles[i], results[i]);
  }
  model::parse_model_config(text, opt.model);  // the rewritten file must still be a valid model
  if (opt.write) {
    replace_model_file(opt.model, text);
    if (!opt.json) std::printf("wrote the calibrated values into %s\n", opt.model.c_str());
  }
  if (opt.json) std::printf("%s\n", out.dump(2).c_str());
}

}  // namespace

void register_calibrate_command(CLI::App& app) {
  auto opt = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Fit the model geometry to the paper's force tables (NLopt)");
  cmd->add_option("--model", opt->model, "model configuration (TOML)")->capture_default_str();
  cmd->add_option("--paper", opt->paper, "the paper's force tables (CSV)")->capture_default_str();
  cmd->add_option("--muscles", opt->muscles, "muscles to calibrate")->delimiter(',');
  CLI::Option* max_eval = cmd->add_option("--max-evaluations", opt->max_evaluations,
                                          "NLopt objective evaluations per muscle (--lever-arms: per NLopt run, default " +
                                              std::to_string(model::LeverArmFitOptions{}.max_evaluations) + ")")
                              ->capture_default_str();
  CLI::Option* ref_weight =
      cmd->add_option("--reference-weight", opt->reference_weight,
                      "weight of the reference state (docs/model.md §8, theta 70 deg) in the fit's objective; 0 drops it")
          ->capture_default_str();
  cmd->add_option("--global-evaluations", opt->global_evaluations,
                  "evaluations of the global CRS2 stage before BOBYQA (0: none)")
      ->capture_default_str();
  cmd->add_flag("--no-contact", opt->no_contact, "fit without muscle-humerus contact (faster)");
  cmd->add_flag("--write", opt->write, "write the calibrated values into the model file");
  cmd->add_flag("--check", opt->check, "only compare the current model with the paper on the --theta x --alpha grid");
  cmd->add_option("--theta", opt->check_theta, "--check: theta axis (start:stop:step or a list)")->capture_default_str();
  cmd->add_option("--alpha", opt->check_alpha, "--check: alpha axis (start:stop:step or a list)")->capture_default_str();
  cmd->add_option("--table", opt->table, "--check: compare this force table (e.g. from elbow tabulate) instead of solving");
  cmd->add_flag("--lever-arms", opt->lever_arms,
                "fit the lines of action (wrap cylinder, via points) to the paper's lever-arm polynomials instead");
  cmd->add_flag("--cylinder-only", opt->cylinder_only, "--lever-arms: fit the wrap cylinder without via points");
  cmd->add_option("--starts", opt->starts, "--lever-arms: NLopt starting points per muscle")->capture_default_str();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt, max_eval, ref_weight] {
    opt->max_evaluations_given = max_eval->count() > 0;
    check_calibrate_options(*opt, ref_weight->count() > 0);
    if (opt->lever_arms) return run_lever_arm_fit(*opt);
    const model::LoadedModel loaded = model::load_model_config(opt->model);
    const eq::ForceTable paper = eq::import_paper_csv(opt->paper);
    if (opt->check) return run_check(*opt, loaded, paper);
    run_force_fit(*opt, loaded, paper);
  });
}

}  // namespace elbow::app
