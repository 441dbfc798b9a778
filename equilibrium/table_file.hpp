#pragma once
// Force table file (docs/model.md §9; docs/equilibrium.md, "Table file"): a plain in-memory
// ForceTable and the only functions that touch the HDF5 files. write_table() is the only code
// that creates table files (schema version 2), read_table() and read_warm_states() the only
// code that reads them (versions 1 and 2); HDF5 itself stays inside table_file.cpp.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace elbow::eq {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXu8 = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi32 = Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline constexpr const char* kTableSchema = "elbow-force-table";
inline constexpr int kTableSchemaVersion = 2;        // what write_table writes
inline constexpr int kOldestTableSchemaVersion = 1;  // the oldest version read_table reads
inline constexpr double kDefaultForearmLength_mm = 282.5;  // docs/model.md §1

// Caps, checked against a file's declared dataset shapes before anything is allocated.
// 2001 nodes resolve 180° in 0.09° steps (the shipped grid has 141 x 11).
inline constexpr std::size_t kMaxAxisLength = 2001;
// Elements of one muscle mesh: the model refuses finer meshes (a [15, 15, 64] mesh needs
// gigabytes per solve) and a table's fibre fields may not declare more.
inline constexpr int kMaxMuscleElements = 2048;
// Values of one fibre field, n_theta * n_alpha * n_elements * 27: 2^27 float32 = 512 MB (the
// shipped grid with fields holds 6 million), so the two caps above cannot multiply into more.
inline constexpr std::size_t kMaxFibreValues = std::size_t(1) << 27;
// Values of one muscle's warm-start states, n_states * state_size (the shipped table holds
// 90 states of 5 123 values each).
inline constexpr std::size_t kMaxWarmStateValues = std::size_t(1) << 26;
// Domain rules (docs/model.md §9) every table must satisfy, whatever its version.
inline constexpr double kMaxTableTheta_deg = 180.0;
inline constexpr double kMaxLeverArm_mm = 200.0;
inline constexpr double kMinForearmLength_mm = 100.0, kMaxForearmLength_mm = 500.0;

// One muscle's surface. The per-node members (force_N ... converged_no_contact) are declared as
// datasets in equilibrium/node_fields.hpp: [n_theta, n_alpha] matrices, theta-major, except
// reaction_N. The optional datasets of docs/model.md §9 are empty (size 0) when the file lacks them.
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
  // Extra (allowed by docs/model.md §9): the same grid solved without contact (paper Fig. 10),
  // [n_theta, n_alpha]; the force is NaN where converged_no_contact is 0. Empty when absent.
  RowMatrixXd force_no_contact_N;
  RowMatrixXu8 converged_no_contact;
  // Extra: FE states of the contact solve at a few converged nodes, for live solves to start
  // from instead of the stress-free reference (docs/tabulate.md, "Warm-start states").
  // warm_state_node row k is node (θ index, α index), rising in θ-major order; warm_state holds
  // that node's solver state U (displacements, then pressures) as float32, state_size each.
  // Both empty when absent.
  RowMatrixXi32 warm_state_node;  // [n_states, 2]
  int warm_state_size = 0;
  std::vector<float> warm_state;  // [n_states, warm_state_size] flattened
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
  // The file whose warm-start states read_table(…, on_demand) did not read; empty otherwise.
  // write_table refuses a table that still has states left in a file.
  std::string warm_states_left_in;
};

// Throws elbow::InputError("<label>: <problem>") for the first violation of the schema: wrong
// schema, unknown version, axes not strictly increasing inside their domain or over the cap,
// shape mismatches, converged not 0/1, non-finite or negative forces at converged nodes,
// implausible lever arms or forearm length.
void validate_table(const ForceTable& table, const std::string& label);

// When read_table reads the warm-start states: with the rest, or only when read_warm_states
// asks. They are most of a shipped table's bytes (a read of 30 ms) and only a live solve uses them.
enum class WarmStateRead { with_table, on_demand };

// Reads and validates a schema-v1 or -v2 file: every dataset's type and declared shape are
// checked against the grid before it is read, v2 data against its Fletcher-32 checksums.
// Errors are one line naming the file, the dataset or attribute, and the problem. With
// on_demand the warm-start states stay in the file (warm_states_left_in names it).
ForceTable read_table(const std::string& path, WarmStateRead warm = WarmStateRead::with_table);

// Reads into table, which read_table(path, on_demand) gave, the warm-start states it left in
// path, checked as read_table checks them (InputError, table unchanged, for a state that
// fails). False, and table unchanged, if path no longer holds that table: removed, or renamed
// over by another file or by another table (model_sha256, created_utc or grid differ).
bool read_warm_states(const std::string& path, ForceTable& table);
// What read_warm_states needs of such a table, without its data: the header, the grid, the
// converged flags and warm_states_left_in. For a holder of the states to come that need not
// keep the whole table.
ForceTable warm_state_request(const ForceTable& table);

// The path of every dataset in a file, sorted. The file is opened, not validated: this lets tests
// and tools check which datasets a writer produced.
std::vector<std::string> table_datasets(const std::string& path);

// Test hook: lets a test produce each malformed-file class through the one writer.
struct TableWriteOptions {
  bool validate = true;                    // false: write the table as given, even if invalid
  bool legacy_v1 = false;                  // schema-v1 layout: variable-length strings, no checksums
  bool no_checksums = false;               // datasets without Fletcher-32 (a v2 reader must refuse)
  double schema_version_as_float = 0.0;    // nonzero: /@schema_version written as this float64
  bool fixed_length_ascii = false;         // fixed-length strings in the ASCII character set (h5py's bytes)
  bool converged_as_float = false;         // /<muscle>/converged as float64 (reader must refuse)
  std::string huge_dataset;                // HDF5 path declared huge, chunks never written: 2^40 entries
                                           // (1-D), 2^20 x 2^20 (2-D), kMaxMuscleElements elements (fibre)
  std::vector<std::string> omit_datasets;  // HDF5 paths to leave out, e.g. "/triceps/converged"
  std::vector<std::string> omit_attributes;  // "<object>@<name>" to leave out, e.g. "/lever_arms@source"
  bool array_attributes = false;           // true: every attribute as a 2-element array (reader must refuse)
};

// Writes schema version 2 to "<path>.tmp-<pid>" and renames it over path (output_file.hpp), so a
// reader never sees a partial file; refuses a path that is a symlink or not a regular file, and
// removes temporaries a killed writer of the same path left. The root attributes, schema last,
// are written after every dataset: a file cut short at any point lacks them and is rejected.
void write_table(const std::string& path, const ForceTable& table, const TableWriteOptions& options = {});

}  // namespace elbow::eq
