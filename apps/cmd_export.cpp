// `elbow export-table` (force surfaces and lever arms as OpenSim .sto tables over θ) and
// `elbow export-fields` (a table's fibre-stretch fields as a ParaView .pvd series): the table's
// data in the formats of the tools its users already have (docs/exports.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "apps/commands.hpp"
#include "apps/field_export.hpp"
#include "apps/sto_writer.hpp"
#include "equilibrium/engine.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "model/model_config.hpp"
#include "model/muscle_mesh.hpp"
#include "model/validate_model.hpp"

namespace elbow::app {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string alpha_label(double alpha) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "alpha_%.6g", alpha);
  return buf;
}

// Header lines every exported table carries: what the time column is and where the data is from.
StoTable table_sto(const std::string& name, const eq::ForceTable& t) {
  StoTable s;
  s.name = name;
  s.header = {{"DataType", "double"},
              {"independent_variable", "theta_deg"},
              {"unconverged", "NaN"},
              {"model_sha256", t.model_sha256},
              {"created_utc", t.created_utc}};
  s.columns = {"time"};
  return s;
}

// One muscle's [n_theta, n_alpha] surface: a row per θ, a column per α, NaN where not converged.
StoTable surface_sto(const std::string& name, const eq::ForceTable& t, const eq::MuscleTable& m,
                     const eq::RowMatrixXd& values) {
  StoTable s = table_sto(name, t);
  for (double a : m.alpha) s.columns.push_back(alpha_label(a));
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i) {
    std::vector<double> row{t.theta_deg[i]};
    for (std::size_t j = 0; j < m.alpha.size(); ++j) row.push_back(m.converged(i, j) ? values(i, j) : NAN);
    s.rows.push_back(row);
  }
  return s;
}

StoTable lever_arm_sto(const eq::ForceTable& t) {
  const eq::LeverArmTable& l = t.lever_arms;
  StoTable s = table_sto("elbow_lever_arms", t);
  s.header.push_back({"forearm_length_mm", std::to_string(l.forearm_length_mm)});
  s.header.push_back({"source", l.source});
  s.columns = {"time", "biceps_mm", "triceps_mm", "force_mm"};
  for (std::size_t i = 0; i < l.theta_deg.size(); ++i)  // l_F = −L_F sin θ (docs/model.md §1)
    s.rows.push_back({l.theta_deg[i], l.biceps_mm[i], l.triceps_mm[i],
                      -l.forearm_length_mm * std::sin(l.theta_deg[i] * kPi / 180.0)});
  return s;
}

void export_table(const std::string& table_path, const std::string& dir) {
  const eq::ForceTable t = eq::read_table(table_path);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw InputError(dir + ": cannot create the output directory");
  std::vector<std::pair<std::string, StoTable>> files;
  for (eq::Muscle muscle : {eq::Muscle::biceps, eq::Muscle::triceps}) {
    const std::string name = eq::muscle_name(muscle);
    const eq::MuscleTable& m = muscle == eq::Muscle::biceps ? t.biceps : t.triceps;
    files.emplace_back(name + "_force_N.sto", surface_sto(name + "_force_N", t, m, m.force_N));
    if (m.contact_force_N.size() > 0)
      files.emplace_back(name + "_contact_force_N.sto", surface_sto(name + "_contact_force_N", t, m, m.contact_force_N));
  }
  files.emplace_back("lever_arms_mm.sto", lever_arm_sto(t));
  for (const auto& [file, sto] : files) {
    const std::string path = (std::filesystem::path(dir) / file).string();
    write_sto(path, sto);
    std::printf("wrote %s (%zu rows, %zu columns)\n", path.c_str(), sto.rows.size(), sto.columns.size());
  }
}

struct FieldOptions {
  std::string table, muscle, pvd, model;
  double alpha = 0.0;
  std::optional<double> theta_deg;
};

void export_fields_command(const FieldOptions& o) {
  const eq::ForceTable t = eq::read_table(o.table);
  const FieldSelection sel{eq::parse_muscle(o.muscle), o.alpha, o.theta_deg};
  require_fields(t, sel.muscle);  // before the model: an imported table has none to parse
  // The mesh is the model's: the one the table was made with unless --model says otherwise.
  const model::LoadedModel loaded = o.model.empty() ? model::parse_model_config(t.model_config, o.table + " model_config")
                                                    : model::load_model_config(o.model);
  const model::MuscleMesh mesh = model::build_muscle_mesh(loaded.config.muscle(o.muscle).geometry);
  const std::filesystem::path dir = std::filesystem::path(o.pvd).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir)) throw InputError(o.pvd + ": directory does not exist");
  const FieldExportReport r = export_fields(t, mesh.mesh, sel, o.pvd);
  std::printf("wrote %s: %zu VTU files (%s alpha %g)\n", o.pvd.c_str(), r.vtu_files.size(), o.muscle.c_str(), o.alpha);
  if (!r.skipped_theta_deg.empty()) {
    std::printf("skipped %zu unconverged nodes at theta_deg", r.skipped_theta_deg.size());
    for (double th : r.skipped_theta_deg) std::printf(" %g", th);
    std::printf("\n");
  }
}

}  // namespace

void register_export_commands(CLI::App& app) {
  auto table = std::make_shared<std::string>();
  auto dir = std::make_shared<std::string>();
  auto* et = app.add_subcommand("export-table", "force surfaces and lever arms as OpenSim .sto tables over theta");
  et->add_option("table", *table, "force table (HDF5)")->required();
  et->add_option("--sto", *dir, "output directory (created if missing)")->required();
  et->callback([table, dir] { export_table(*table, *dir); });

  auto o = std::make_shared<FieldOptions>();
  auto* ef = app.add_subcommand("export-fields", "a table's fibre-stretch fields as a ParaView .pvd series over theta");
  ef->add_option("table", o->table, "force table (HDF5) tabulated with --fields")->required();
  ef->add_option("--muscle", o->muscle, "biceps | triceps")->required();
  ef->add_option("--alpha", o->alpha, "the activation column (a node of the table)")->required();
  ef->add_option("--theta", o->theta_deg, "only this theta node (deg); default: every node of the column");
  ef->add_option("--pvd", o->pvd, "output .pvd file; the VTU files go beside it as <stem>_<theta index>.vtu")->required();
  ef->add_option("--model", o->model, "model configuration (TOML) for the mesh; default: the table's model_config");
  ef->callback([o] { export_fields_command(*o); });
}

}  // namespace elbow::app
