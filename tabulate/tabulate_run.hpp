#pragma once
// `elbow tabulate` as a library call: builds the job, resumes from or starts a checkpoint,
// solves the remaining columns on threads (and MPI ranks), then writes the table through
// eq::write_table (temp file + rename) and removes the checkpoint.
#include <string>
#include <vector>

namespace elbow::model {

struct TabulateOptions {
  std::string model_path;              // TOML; empty: the shipped default
  std::string out_path;                // TABLE.h5; the checkpoint is out_path + ".ckpt"
  std::vector<std::string> muscles;    // empty: both
  std::string theta = "10:150:1";      // parse_axis syntax
  std::string alpha = "0:1:0.1";
  bool fields = false;
  bool no_contact = false;             // also solve every point without contact (Fig. 10 comparison)
  bool no_contact_fields = false;      // and store their fibre stretch (implies no_contact)
  int threads = 0;                     // 0: one per core (one per rank under MPI)
  bool resume = false;
  bool only_changed = false;
  std::string from_path;               // old table for only_changed
  bool quiet = false;                  // no progress or summary on stderr
};

struct TabulateSummary {
  std::size_t points = 0, non_converged = 0;
  std::size_t non_converged_no_contact = 0;  // of the companion solves without contact
  std::size_t columns_solved = 0, columns_restored = 0;  // this run / from the checkpoint
  std::vector<std::string> copied_muscles;               // taken over from --from
  double wall_s = 0.0;
  bool wrote_table = false;                              // false on MPI ranks other than 0
};

// Throws InputError (bad options, foreign checkpoint) or NotConverged (reference state).
TabulateSummary run_tabulation(const TabulateOptions& options);

inline std::string checkpoint_path(const std::string& out_path) { return out_path + ".ckpt"; }

}  // namespace elbow::model
