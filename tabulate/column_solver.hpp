#pragma once
// The tabulator's unit of work (docs/model.md §5 continuation): a segment, i.e. a run of one
// muscle's θ nodes walked away from its stress-free posture θ_s (docs/model.md §4). The
// segment's states at the job's highest α form a chain: the first is reached from the
// converged reference state (the stress-free mesh at θ_s, α = 0), every next one from the
// previous one; each node's α column descends from its chain state, except at the lowest
// activations, which are walked back in θ from the segment's outermost column. Every chain
// step and column begins by re-solving at a stored converged state (fresh factorisation); a
// walk-back step starts from a stored state keeping the LU factors of the step before it,
// which lies outward of it in the same segment. So a column's numbers depend only on the
// job's fixed segment layout, never on which thread or rank solved it, what it solved before,
// or whether earlier columns were skipped on --resume: tables are bit-identical for any
// thread or rank count (docs/tabulate.md, "How the work is ordered").
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/domain.hpp"
#include "tabulate/column_record.hpp"
#include "model/model_config.hpp"
#include "model/muscle_model.hpp"

namespace elbow::model {


// Rows at or below this activation are reached by a walk in θ toward θ₀ rather than by the
// α descent (solve_segment): the passive biceps goes slack and buckles in flexion, and the
// descent to α = 0 there runs into folds (docs/tabulate.md, "The walk back").
inline constexpr double kSweepAlphaMax = 0.1;


// How a segment walk approaches a node that is not a chain node (docs/tabulate.md, "How the
// work is ordered"), in the order the stages try them.
enum class Approach {
  descent,             // forward pass: down the column from the chain state at the highest α
  step_in_theta,       // walk back, lowest rows: from the node one θ step outward, same α
  descent_in_walk_back,  // walk back, lowest rows: from the nearest converged node above
  retry_from_outward,  // walk back: a failed descent retried from the node outward, same α
  ascent,              // from the nearest converged node below in the column
  cold,                // from the reference state: passive in θ, then in α
};

// Solves one node once the walk has put the model at the approach's start. The tabulator's is
// the model's own Newton solve. A test substitutes one that fails chosen approaches without
// solving, as a fold would, so that the fallbacks and retries can be checked on a coarse
// model whose nodes all converge.
class NodeSolver {
 public:
  virtual ~NodeSolver() = default;
  virtual MuscleState solve(MuscleModel& model, Approach approach, int theta_index, std::size_t alpha_index,
                            double theta_deg, double alpha) const;
  // A node no approach reached: not converged, NaN fibre stretch like any failed solve.
  static MuscleState not_reached(const MuscleModel& model);
};

// The converged reference state of a muscle (with or without contact), solved once per
// process and copied to every column.
Eigen::VectorXd solve_reference_state(const ModelConfig& config, const std::string& muscle, bool contact = true);

// Owns one muscle's FE model (the solver is not shareable between threads) and solves
// segments with it, each restarted at the reference state. With a no-contact reference it
// also owns a model without contact that walks the same chain in lockstep.
class ColumnSolver {
 public:
  // node_solver: null for the model's own solve (NodeSolver).
  ColumnSolver(const ModelConfig& config, int muscle, const Eigen::VectorXd& reference_state,
               const Eigen::VectorXd* no_contact_reference = nullptr,
               std::shared_ptr<const NodeSolver> node_solver = nullptr);

  using Emit = std::function<void(ColumnResult)>;
  // Walks the chain through theta_axis[theta_indices[k]] (in this order, away from θ₀) and
  // solves the α column of every k with wanted[k]: at the lowest rows (α ≤ kSweepAlphaMax)
  // only in the segment's outermost column, elsewhere down to the row above them. A chain node
  // that fails stays non-converged and the walk goes on from the last converged chain state; a
  // point that fails inside a column leaves the next lower α to start from the last converged
  // one. At the segment's end the columns are walked back toward θ₀ from the outermost: a
  // lowest-row node starts from node k + 1 at the same α and, if that fails, descends from the
  // nearest converged node above it; any other failed node is retried from node k + 1 at the same α; a node that
  // fails again is solved cold from the reference state (passive in θ, then in α), and one that fails
  // that too is emitted as not converged. Then the columns are handed to emit, in walk
  // order. If the outermost column failed somewhere, the chain takes one more step to
  // theta_axis[outer_index] (the next segment's first node; -1 for none) to retry it from
  // there; that column is never emitted. The numbers do not depend on resuming because a
  // resumed segment wants exactly its unemitted columns, a suffix.
  void solve_segment(const std::vector<int>& theta_indices, const std::vector<double>& theta_axis,
                     const std::vector<bool>& wanted, const std::vector<double>& alpha, const ColumnOutputs& out,
                     const Emit& emit, int outer_index = -1);
  // One column from the reference state: a segment of one node.
  ColumnResult solve(int theta_index, double theta_deg, const std::vector<double>& alpha, bool fields);

 private:
  // One model's walk: chain state, and the model that owns it.
  struct Walker {
    MuscleModel model;
    Eigen::VectorXd reference, chain;
    double chain_theta = 0.0;
    bool start();                       // at the reference
    double chain_alpha = 0.0;
    bool step(double theta_deg, double alpha, MuscleState& at_chain);  // chain step to (θ, α)
    bool resume();                      // at the chain state, fresh factorisation
  };
  class SegmentWalk;  // one solve_segment call: its state and stages (column_solver.cpp)
  int muscle_;
  std::unique_ptr<Walker> contact_, free_;  // free_: without contact, may be null
  std::shared_ptr<const NodeSolver> node_solver_;
};

}  // namespace elbow::model
