#include "equilibrium/effective_lever_arms.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "equilibrium/engine.hpp"
#include "equilibrium/lever_arms.hpp"
#include "common/errors.hpp"

namespace elbow::eq {
namespace {

void add_muscle(std::vector<EffectiveLeverArm>& out, Muscle muscle, const MuscleTable& m,
                const std::vector<double>& theta_deg, const LeverArms& levers) {
  for (std::size_t j = 0; j < m.alpha.size(); ++j)
    for (std::size_t i = 0; i < theta_deg.size(); ++i) {
      const auto I = Eigen::Index(i), J = Eigen::Index(j);
      EffectiveLeverArm r;
      r.muscle = muscle;
      r.alpha = m.alpha[j];
      r.theta_deg = theta_deg[i];
      r.converged = m.converged(I, J) == 1;
      r.force_N = m.force_N(I, J);
      r.hinge_moment_Nmm = m.hinge_moment_Nmm(I, J);
      r.effective_lever_mm = r.converged && r.force_N != 0.0 ? r.hinge_moment_Nmm / r.force_N
                                                             : std::numeric_limits<double>::quiet_NaN();
      const LeverArmSample l = levers.evaluate(theta_deg[i]);
      r.tendon_excursion_lever_mm = muscle == Muscle::biceps ? l.biceps_mm : l.triceps_mm;
      out.push_back(r);
    }
}

std::string number(double v) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

std::vector<EffectiveLeverArm> effective_lever_arms(const ForceTable& table) {
  for (const MuscleTable* m : {&table.biceps, &table.triceps})
    if (m->hinge_moment_Nmm.size() == 0)
      throw InputError("effective lever arms need the table's hinge_moment_Nmm for both muscles, and this table has "
                       "none (a table from `elbow tabulate` has it)");
  const LeverArms levers = LeverArms::from_table(table.lever_arms);
  std::vector<EffectiveLeverArm> out;
  add_muscle(out, Muscle::biceps, table.biceps, table.theta_deg, levers);
  add_muscle(out, Muscle::triceps, table.triceps, table.theta_deg, levers);
  return out;
}

void write_effective_lever_arms_csv(const std::string& path, const std::vector<EffectiveLeverArm>& rows) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << "muscle,alpha,theta_deg,converged,force_N,hinge_moment_Nmm,effective_lever_mm,tendon_excursion_lever_mm\n";
    for (const auto& r : rows)
      out << muscle_name(r.muscle) << ',' << number(r.alpha) << ',' << number(r.theta_deg) << ','
          << (r.converged ? 1 : 0) << ',' << number(r.force_N) << ',' << number(r.hinge_moment_Nmm) << ','
          << number(r.effective_lever_mm) << ',' << number(r.tendon_excursion_lever_mm) << '\n';
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw InputError("cannot write " + path);
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError("cannot write " + path + " (" + ec.message() + ")");
  }
}

}  // namespace elbow::eq
