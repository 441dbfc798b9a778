#include "equilibrium/paper_import.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "common/csv_table.hpp"
#include "equilibrium/lever_arms.hpp"
#include "common/sha256.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::eq {
namespace {

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Index of v on an axis built from the same parsed values (exact match by construction).
std::size_t index_of(const std::vector<double>& axis, double v) {
  return static_cast<std::size_t>(std::lower_bound(axis.begin(), axis.end(), v) - axis.begin());
}

}  // namespace

ForceTable import_paper_csv(const std::string& csv_path) {
  const CsvTable csv = CsvTable::read(csv_path);
  const auto c_muscle = csv.column("muscle"), c_alpha = csv.column("alpha"), c_theta = csv.column("theta_deg"),
             c_force = csv.column("force_N");
  struct Row {
    bool biceps;
    double alpha, theta, force;
  };
  std::vector<Row> rows;
  std::set<double> thetas, alpha_b, alpha_t;
  for (std::size_t r = 0; r < csv.size(); ++r) {
    const std::string m(csv.text(r, c_muscle));
    const int muscle = muscle_index(m, csv_path + ": row " + std::to_string(r + 1) + ": muscle");
    Row row{muscle == 0, csv.number(r, c_alpha), csv.number(r, c_theta), std::abs(csv.number(r, c_force))};
    if (!std::isfinite(row.force) || !std::isfinite(row.alpha) || !std::isfinite(row.theta))
      throw InputError(csv_path + ": row " + std::to_string(r + 1) + " has a non-finite value");
    thetas.insert(row.theta);
    (row.biceps ? alpha_b : alpha_t).insert(row.alpha);
    rows.push_back(row);
  }
  if (alpha_b.empty() || alpha_t.empty()) throw InputError(csv_path + ": needs rows for both biceps and triceps");

  ForceTable t;
  t.theta_deg.assign(thetas.begin(), thetas.end());
  t.biceps.alpha.assign(alpha_b.begin(), alpha_b.end());
  t.triceps.alpha.assign(alpha_t.begin(), alpha_t.end());
  const auto nt = static_cast<Eigen::Index>(t.theta_deg.size());
  for (MuscleTable* m : {&t.biceps, &t.triceps}) {
    const auto na = static_cast<Eigen::Index>(m->alpha.size());
    m->force_N = RowMatrixXd::Constant(nt, na, std::numeric_limits<double>::quiet_NaN());
    m->converged = RowMatrixXu8::Zero(nt, na);
  }
  for (const Row& row : rows) {
    MuscleTable& m = row.biceps ? t.biceps : t.triceps;
    const auto i = static_cast<Eigen::Index>(index_of(t.theta_deg, row.theta));
    const auto j = static_cast<Eigen::Index>(index_of(m.alpha, row.alpha));
    if (m.converged(i, j) != 0)
      throw InputError(csv_path + ": duplicate entry for " + (row.biceps ? "biceps" : "triceps") +
                       " at theta_deg = " + std::to_string(row.theta) + ", alpha = " + std::to_string(row.alpha));
    m.force_N(i, j) = row.force;
    m.converged(i, j) = 1;
  }
  t.lever_arms = LeverArms::sample_paper_polynomial(t.theta_deg);
  t.model_sha256 = sha256_file_hex(csv_path);
  t.created_utc = utc_now();
  t.generator = "elbow import-table 0.1.0";
  t.model_config = "import-table --csv " + csv_path + " (paper force tables; lever arms: paper polynomials)";
  return t;
}

}  // namespace elbow::eq
