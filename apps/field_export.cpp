#include "apps/field_export.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "equilibrium/engine.hpp"
#include "common/errors.hpp"
#include "model/vtu_output.hpp"

namespace elbow::app {
namespace {

constexpr int kPoints = 27;  // Gauss points per element in the table's fields (docs/model.md §9)

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Per cell: the mean over its Gauss points of the contact change λ − λ_no-contact, absolute
// and relative to λ_no-contact in percent (the paper's Fig. 10 colours the latter).
std::vector<model::VtuCellScalar> contact_change(const float* with, const float* without, int n_el) {
  model::VtuCellScalar without_mean{"fibre_stretch_no_contact_mean", std::vector<double>(n_el)};
  model::VtuCellScalar change{"fibre_stretch_change_mean", std::vector<double>(n_el)};
  model::VtuCellScalar percent{"fibre_stretch_change_percent_mean", std::vector<double>(n_el)};
  for (int e = 0; e < n_el; ++e) {
    double s0 = 0, d = 0, p = 0;
    for (int q = 0; q < kPoints; ++q) {
      const double a = with[e * kPoints + q], b = without[e * kPoints + q];
      s0 += b;
      d += a - b;
      p += 100.0 * (a - b) / b;
    }
    without_mean.values[e] = s0 / kPoints;
    change.values[e] = d / kPoints;
    percent.values[e] = p / kPoints;
  }
  return {without_mean, change, percent};
}

bool all_finite(const std::vector<float>& v, std::size_t at, std::size_t n) {
  for (std::size_t k = at; k < at + n; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

// A node whose solve (with or without contact) did not converge holds no data (docs/model.md §9);
// its fields are then NaN, which is checked too, as converged_no_contact is optional.
bool usable(const eq::MuscleTable& m, std::size_t i, std::size_t j, std::size_t at, std::size_t n) {
  if (!m.converged(i, j) || !all_finite(m.fibre_stretch, at, n)) return false;
  if (m.fibre_stretch_no_contact.empty()) return true;
  if (m.converged_no_contact.size() > 0 && !m.converged_no_contact(i, j)) return false;
  return all_finite(m.fibre_stretch_no_contact, at, n);
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path + ": cannot write the .pvd file");
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<Collection>\n";
    for (const auto& [theta, file] : entries)
      out << "<DataSet timestep=\"" << format_number(theta) << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
    out << "</Collection>\n</VTKFile>\n";
    if (!out.flush()) throw InputError(path + ": writing the .pvd file failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot move the .pvd file into place: " + ec.message());
}

}  // namespace

std::size_t grid_index(const std::vector<double>& axis, double value, const std::string& what) {
  for (std::size_t k = 0; k < axis.size(); ++k)
    if (std::abs(axis[k] - value) <= 1e-6) return k;
  std::string nodes;
  for (double a : axis) nodes += (nodes.empty() ? "" : ", ") + format_number(a);
  throw InputError(what + " " + format_number(value) + " is not a node of the table (nodes: " + nodes + ")");
}

void require_fields(const eq::ForceTable& table, eq::Muscle muscle) {
  const eq::MuscleTable& m = muscle == eq::Muscle::biceps ? table.biceps : table.triceps;
  if (m.fibre_stretch.empty())
    throw InputError(eq::muscle_name(muscle) + ": the table has no fibre_stretch fields (tabulate with --fields)");
}

FieldExportReport export_fields(const eq::ForceTable& table, const fe::Mesh& mesh, const FieldSelection& sel,
                                const std::string& pvd_path) {
  const std::string name = eq::muscle_name(sel.muscle);
  const eq::MuscleTable& m = sel.muscle == eq::Muscle::biceps ? table.biceps : table.triceps;
  require_fields(table, sel.muscle);
  if (m.n_elements != mesh.n_elements())
    throw InputError(name + ": the table's fields have " + std::to_string(m.n_elements) + " elements, the model's mesh " +
                     std::to_string(mesh.n_elements()) + " (give the --model the table was made with)");
  const std::size_t j = grid_index(m.alpha, sel.alpha, name + " alpha");
  std::vector<std::size_t> rows;
  if (sel.theta_deg)
    rows.push_back(grid_index(table.theta_deg, *sel.theta_deg, "theta"));
  else
    for (std::size_t i = 0; i < table.theta_deg.size(); ++i) rows.push_back(i);

  const std::filesystem::path pvd(pvd_path);
  const std::string stem = pvd.stem().string();
  const std::size_t n_alpha = m.alpha.size(), n_field = std::size_t(m.n_elements) * kPoints;
  FieldExportReport report;
  std::vector<std::pair<double, std::string>> entries;
  for (std::size_t i : rows) {
    const std::size_t at = (i * n_alpha + j) * n_field;
    if (!usable(m, i, j, at, n_field)) {
      report.skipped_theta_deg.push_back(table.theta_deg[i]);
      continue;
    }
    model::VtuFields fields;
    fields.fibre_stretch.assign(m.fibre_stretch.begin() + at, m.fibre_stretch.begin() + at + n_field);
    if (!m.fibre_stretch_no_contact.empty())
      fields.cell_scalars = contact_change(&m.fibre_stretch[at], &m.fibre_stretch_no_contact[at], m.n_elements);
    char index[16];
    std::snprintf(index, sizeof index, "%03zu", i);
    const std::string file = stem + "_" + index + ".vtu";
    model::write_vtu((pvd.parent_path() / file).string(), mesh, fields);
    entries.emplace_back(table.theta_deg[i], file);
    report.vtu_files.push_back((pvd.parent_path() / file).string());
  }
  if (entries.empty())
    throw NotConverged(name + " alpha " + format_number(sel.alpha) + ": no converged node to export");
  write_pvd(pvd_path, entries);
  return report;
}

}  // namespace elbow::app
