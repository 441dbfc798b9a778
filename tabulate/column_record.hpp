#pragma once
// One finished θ column of one muscle: its per-point results, and their byte encoding shared
// by the checkpoint file and MPI messages.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "equilibrium/node_fields.hpp"

namespace elbow::model {

// One (θ, α) node: the outputs of equilibrium/node_fields.hpp, whose declaration the codec walks.
struct PointResult : eq::NodeValues, eq::NodeFibres {};

struct ColumnResult {
  int muscle = 0;       // index into kMuscleNames
  int theta_index = 0;  // into the job's θ axis
  int n_elements = 0;   // of the fibre fields; 0 without fields
  bool fields = false, no_contact = false, no_contact_fields = false;  // what the points carry
  std::vector<PointResult> points;  // one per α, rising

  bool carries(eq::Solve s) const { return s == eq::Solve::contact || no_contact; }  // the solve's values
  bool carries_fibres(eq::Solve s) const { return s == eq::Solve::contact ? fields : no_contact_fields; }
};

// Binary, host byte order (the checkpoint and MPI peers run the same build). decode throws
// InputError for bytes that are not a complete encoding.
std::string encode_column(const ColumnResult& column);
ColumnResult decode_column(std::string_view bytes);

}  // namespace elbow::model
