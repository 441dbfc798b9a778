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

// What a column solve produces besides forces, and so what its points carry.
struct ColumnOutputs {
  bool fields = false;             // fibre stretch of the contact solve at every Gauss point
  bool no_contact = false;         // companion solves without contact (force, convergence)
  bool no_contact_fields = false;  // and their fibre stretch (implies no_contact)

  bool carries(eq::Solve s) const { return s == eq::Solve::contact || no_contact; }  // the solve's values
  bool carries_fibres(eq::Solve s) const { return s == eq::Solve::contact ? fields : no_contact_fields; }
};

struct ColumnResult : ColumnOutputs {
  int muscle = 0;       // index into kMuscleNames
  int theta_index = 0;  // into the job's θ axis
  int n_elements = 0;   // of the fibre fields; 0 without fields
  std::vector<PointResult> points;  // one per α, rising
};

// Binary, host byte order (the checkpoint and MPI peers run the same build). decode throws
// InputError for bytes that are not a complete encoding.
std::string encode_column(const ColumnResult& column);
ColumnResult decode_column(std::string_view bytes);

}  // namespace elbow::model
