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

  // Nodes whose contact state the column keeps (docs/tabulate.md, "Warm-start states"): flags
  // over the job's θ and α axes; empty: none.
  std::vector<bool> warm_theta, warm_alpha;

  bool carries(eq::Solve s) const { return s == eq::Solve::contact || no_contact; }  // the solve's values
  bool carries_warm_state(int theta_index, std::size_t alpha_index) const {
    return std::size_t(theta_index) < warm_theta.size() && warm_theta[std::size_t(theta_index)] &&
           alpha_index < warm_alpha.size() && warm_alpha[alpha_index];
  }
  bool carries_fibres(eq::Solve s) const { return s == eq::Solve::contact ? fields : no_contact_fields; }
};

// A converged contact state of the column, at one of its α nodes.
struct WarmState {
  std::int32_t alpha_index = 0;
  std::vector<float> U;
};

struct ColumnResult : ColumnOutputs {
  int muscle = 0;       // index into kMuscleNames
  int theta_index = 0;  // into the job's θ axis
  int n_elements = 0;   // of the fibre fields; 0 without fields
  std::vector<PointResult> points;  // one per α, rising
  std::vector<WarmState> warm_states;  // α rising
};

// The nodes of an axis nearest to each of targets (each target's nearest, the lower one of a
// tie), as flags over the axis: where the tabulator keeps warm-start states.
std::vector<bool> nearest_nodes(const std::vector<double>& axis, const std::vector<double>& targets);

// Binary, host byte order (the checkpoint and MPI peers run the same build). decode throws
// InputError for bytes that are not a complete encoding.
std::string encode_column(const ColumnResult& column);
ColumnResult decode_column(std::string_view bytes);

}  // namespace elbow::model
