#include "apps/series_export.hpp"

#include <filesystem>

#include "apps/sto_writer.hpp"
#include "common/errors.hpp"

namespace elbow::app {
namespace {

// The one list of the forces file's columns after time: label and value of an answer.
struct ForceColumn {
  const char* label;
  double (*value)(const eq::Answer&);
};
constexpr ForceColumn kForceColumns[] = {
    {"r_elbow_flex", [](const eq::Answer& a) { return a.theta_deg; }},
    {"BIClong_activation", [](const eq::Answer& a) { return a.alpha_b; }},
    {"TRIlong_activation", [](const eq::Answer& a) { return a.alpha_t; }},
    {"BIClong_force_N", [](const eq::Answer& a) { return a.biceps_force_N; }},
    {"TRIlong_force_N", [](const eq::Answer& a) { return a.triceps_force_N; }},
    {"external_force_N", [](const eq::Answer& a) { return a.force_N; }},
};

StoTable motion(const std::vector<eq::Answer>& answers) {
  StoTable t{"elbow_series", true, {{"DataType", "double"}}, {"time", "r_elbow_flex"}, {}};
  for (const auto& a : answers) t.rows.push_back({*a.t, a.theta_deg});
  return t;
}

StoTable forces(const std::vector<eq::Answer>& answers) {
  StoTable t{"elbow_series_forces", true, {{"DataType", "double"}}, {"time"}, {}};
  for (const auto& c : kForceColumns) t.columns.push_back(c.label);
  for (const auto& a : answers) {
    std::vector<double> row{*a.t};
    for (const auto& c : kForceColumns) row.push_back(c.value(a));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace

void check_series_exports(const SeriesExportPaths& paths, const std::vector<eq::SeriesStep>& steps) {
  for (const std::string* p : {&paths.sto, &paths.mot, &paths.sto_forces}) {
    if (p->empty()) continue;
    const std::filesystem::path dir = std::filesystem::path(*p).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
      throw InputError(*p + ": directory " + dir.string() + " does not exist");
  }
  if (!paths.any()) return;
  for (std::size_t k = 1; k < steps.size(); ++k)
    if (!(steps[k].t > steps[k - 1].t))
      throw InputError("series step " + std::to_string(k + 1) + ": t must increase strictly for --sto/--mot (it is OpenSim's time)");
}

void write_series_exports(const SeriesExportPaths& paths, const std::vector<eq::Answer>& answers) {
  if (!paths.sto.empty()) write_sto(paths.sto, motion(answers));
  if (!paths.mot.empty()) write_sto(paths.mot, motion(answers));
  if (!paths.sto_forces.empty()) write_sto(paths.sto_forces, forces(answers));
}

}  // namespace elbow::app
