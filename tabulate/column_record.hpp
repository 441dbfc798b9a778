#pragma once
// One finished θ column of one muscle: its per-point results, and their byte encoding shared
// by the checkpoint file and MPI messages.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace elbow::model {

// One (θ, α) node. Force-like values are NaN where the solve failed (converged = 0), so a
// failed node can never pass for data; iterations and residual stay as diagnostics.
struct PointResult {
  std::uint8_t converged = 0;
  std::int32_t newton_iterations = 0;
  double force_N = 0.0, hinge_moment_Nmm = 0.0, residual_N = 0.0;
  double contact_force_N = 0.0, contact_normal_integral_N = 0.0;
  std::array<double, 3> reaction_N{};
  std::vector<float> fibre_stretch;  // [n_elements × 27] with fields, else empty
  // The companion solve without contact (paper Fig. 10), when the job asks for it.
  std::uint8_t converged_no_contact = 0;
  double force_no_contact_N = 0.0;
  std::vector<float> fibre_stretch_no_contact;  // [n_elements × 27] with no-contact fields, else empty
};

struct ColumnResult {
  int muscle = 0;       // index into kMuscleNames
  int theta_index = 0;  // into the job's θ axis
  int n_elements = 0;   // of the fibre fields; 0 without fields
  bool fields = false, no_contact = false, no_contact_fields = false;  // what the points carry
  std::vector<PointResult> points;  // one per α, rising
};

// Binary, host byte order (the checkpoint and MPI peers run the same build). decode throws
// InputError for bytes that are not a complete encoding.
std::string encode_column(const ColumnResult& column);
ColumnResult decode_column(std::string_view bytes);

}  // namespace elbow::model
