#pragma once
// Force table file, schema v1 (MODEL.md §9): a plain in-memory ForceTable and the only two
// functions that touch the HDF5 files. write_table() is the only code that creates table
// files, read_table() the only code that opens them; HDF5 itself stays inside table_file.cpp.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace elbow::eq {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXu8 = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi32 = Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline constexpr const char* kTableSchema = "elbow-force-table";
inline constexpr int kTableSchemaVersion = 1;
inline constexpr double kDefaultForearmLength_mm = 282.5;  // MODEL.md §1

// One muscle's surface: force_N and converged are [n_theta, n_alpha], theta-major.
// The optional datasets of MODEL.md §9 are empty (size 0) when the file lacks them.
struct MuscleTable {
  std::vector<double> alpha;
  RowMatrixXd force_N;
  RowMatrixXu8 converged;

  RowMatrixXd contact_force_N, contact_normal_integral_N, hinge_moment_Nmm, residual_norm;  // [n_theta, n_alpha]
  RowMatrixXi32 newton_iterations;                                                        // [n_theta, n_alpha]
  RowMatrixXd reaction_N;  // [n_theta · n_alpha, 3]: row i · n_alpha + j is node (θ_i, α_j); file shape [n_theta, n_alpha, 3]
  int n_elements = 0;      // of the fibre fields; 0 when absent
  std::vector<float> fibre_stretch;             // [n_theta, n_alpha, n_elements, 27] flattened, or empty
  std::vector<float> fibre_stretch_no_contact;  // same shape, from solves without contact, or empty
  // Extra (allowed by MODEL.md §9): the same grid solved without contact (paper Fig. 10),
  // [n_theta, n_alpha]; the force is NaN where converged_no_contact is 0. Empty when absent.
  RowMatrixXd force_no_contact_N;
  RowMatrixXu8 converged_no_contact;
};

// Sampled lever arms; source is "paper-polynomial" or "model-geometry".
struct LeverArmTable {
  std::vector<double> theta_deg;
  std::vector<double> biceps_mm;
  std::vector<double> triceps_mm;
  double forearm_length_mm = kDefaultForearmLength_mm;
  std::string source = "paper-polynomial";
};

struct ForceTable {
  std::string schema = kTableSchema;
  int schema_version = kTableSchemaVersion;
  std::string model_sha256;
  std::string created_utc;
  std::string generator;
  std::string model_config;
  std::vector<double> theta_deg;
  MuscleTable biceps;
  MuscleTable triceps;
  LeverArmTable lever_arms;
};

// Throws elbow::InputError("<label>: <problem>") for the first violation of schema v1:
// wrong schema, newer version, non-increasing axes, shape mismatches, NaN forces.
void validate_table(const ForceTable& table, const std::string& label);

// Reads and validates a schema-v1 file. Errors are one line naming the file and problem.
ForceTable read_table(const std::string& path);

// Test hook: lets a test produce each malformed-file class through the one writer.
struct TableWriteOptions {
  bool validate = true;                    // false: write the table as given, even if invalid
  bool fixed_length_strings = false;       // true: fixed-length attributes (reader must accept)
  bool fixed_length_utf8 = false;          // with fixed_length_strings: UTF-8 rather than ASCII character set
  std::vector<std::string> omit_datasets;  // HDF5 paths to leave out, e.g. "/triceps/converged"
  std::vector<std::string> omit_attributes;  // "<object>@<name>" to leave out, e.g. "/lever_arms@source"
  bool array_attributes = false;           // true: every attribute as a 2-element array (reader must refuse)
};

// Writes to "<path>.tmp-<pid>" and renames it over path, so a reader never sees a partial file.
// The root attributes, schema first, are written last: a file cut short at any point lacks
// them and is rejected, whatever wrote it.
void write_table(const std::string& path, const ForceTable& table, const TableWriteOptions& options = {});

}  // namespace elbow::eq
