#pragma once
// Effective lever arms of the continuum moment (docs/equilibrium.md, "Continuum moment"): at
// every table node, a muscle's hinge moment divided by its force, M/F, beside the
// tendon-excursion lever arm l(θ) the lever-arm balance uses (docs/model.md §2). Where the two
// differ, the reaction's direction and the contact-shifted point of action move the moment
// away from F·l. `elbow compare --effective-lever-arms FILE.csv` writes them.
#include <string>
#include <vector>

#include "equilibrium/force_source.hpp"
#include "equilibrium/table_file.hpp"

namespace elbow::eq {

struct EffectiveLeverArm {
  Muscle muscle = Muscle::biceps;
  double alpha = 0.0, theta_deg = 0.0;
  bool converged = false;
  double force_N = 0.0, hinge_moment_Nmm = 0.0;
  double effective_lever_mm = 0.0;          // hinge_moment_Nmm / force_N; NaN where F = 0 or not converged
  double tendon_excursion_lever_mm = 0.0;   // the table's /lever_arms at θ
};

// Every node of both muscles, biceps first, α-major then θ (one curve over θ per α).
// Throws InputError for a table without hinge_moment_Nmm.
std::vector<EffectiveLeverArm> effective_lever_arms(const ForceTable& table);

// The rows as CSV (header: muscle,alpha,theta_deg,converged,force_N,hinge_moment_Nmm,
// effective_lever_mm,tendon_excursion_lever_mm; an undefined M/F is an empty field), written
// through "<path>.tmp-<pid>" and a rename, so the file is whole or untouched.
void write_effective_lever_arms_csv(const std::string& path, const std::vector<EffectiveLeverArm>& rows);

}  // namespace elbow::eq
