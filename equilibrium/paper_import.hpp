#pragma once
// Builds a schema-v1 ForceTable from a CSV shaped like tests/data/paper_force_tables.csv
// (columns muscle, alpha, theta_deg, force_N; force magnitudes are taken), with the paper's
// lever-arm polynomials sampled on the θ axis (/lever_arms@source = "paper-polynomial").
//
// model_sha256 is the SHA-256 of the CSV's bytes: the table's "model" is that CSV, so a
// --model check against the same CSV passes and against anything else fails.
// Every cell present in the CSV is converged = 1; a (θ, α) pair missing from the CSV is
// stored as NaN with converged = 0, so it can never be used as data.
#include <string>

#include "equilibrium/table_file.hpp"

namespace elbow::eq {

ForceTable import_paper_csv(const std::string& csv_path);

}  // namespace elbow::eq
