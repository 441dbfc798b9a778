#include "tabulate/column_solver.hpp"

#include <cmath>
#include <limits>

#include "common/errors.hpp"

namespace elbow::model {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PointResult point_from(const MuscleState& s, bool fields) {
  PointResult p;
  p.converged = s.converged ? 1 : 0;
  p.newton_iterations = s.newton_iterations;
  p.residual_norm = s.residual_N;
  if (s.converged) {
    p.force_N = s.force_N;
    p.hinge_moment_Nmm = s.hinge_moment_Nmm;
    p.contact_force_N = s.contact_force_N;
    p.contact_normal_integral_N = s.contact_normal_integral_N;
    p.reaction_N = {s.reaction_N[0], s.reaction_N[1], s.reaction_N[2]};
  } else {
    p.force_N = p.hinge_moment_Nmm = p.contact_force_N = p.contact_normal_integral_N = kNaN;
    p.reaction_N = {kNaN, kNaN, kNaN};
  }
  if (fields) p.fibre_stretch = s.fibre_stretch;  // NaN already when not converged
  return p;
}

}  // namespace

MuscleState NodeSolver::solve(MuscleModel& model, Approach, int, std::size_t, double theta_deg, double alpha) const {
  return model.solve(theta_deg, alpha);
}

MuscleState NodeSolver::not_reached(const MuscleModel& model) {
  MuscleState s;
  s.fibre_stretch.assign(std::size_t(model.mesh().mesh.n_elements()) * fe::n_gauss_points,
                         std::numeric_limits<float>::quiet_NaN());
  return s;
}

Eigen::VectorXd solve_reference_state(const ModelConfig& config, const std::string& muscle, bool contact) {
  MuscleModel m(config, muscle, contact);
  const MuscleState s = m.solve(m.stress_free_angle_deg(), 0.0);
  if (!s.converged)
    throw NotConverged(muscle + ": reference state (stress-free at theta_s" + (contact ? "" : ", no contact") +
                       ") failed: " + s.failure);
  return m.solver().state();
}

bool ColumnSolver::Walker::start() {
  chain = reference;
  chain_theta = model.stress_free_angle_deg();
  chain_alpha = 0.0;
  return model.restart_at(chain, chain_theta, chain_alpha);
}

bool ColumnSolver::Walker::step(double theta_deg, double alpha, MuscleState& at_chain) {
  at_chain = model.solve(theta_deg, alpha);
  chain = model.solver().state();  // the last converged state, also when this step failed
  chain_theta = model.theta_deg();
  chain_alpha = model.alpha();
  return at_chain.converged;
}

bool ColumnSolver::Walker::resume() { return model.restart_at(chain, chain_theta, chain_alpha); }

ColumnSolver::ColumnSolver(const ModelConfig& config, int muscle, const Eigen::VectorXd& reference_state,
                           const Eigen::VectorXd* no_contact_reference,
                           std::shared_ptr<const NodeSolver> node_solver)
    : muscle_(muscle), node_solver_(node_solver ? std::move(node_solver) : std::make_shared<const NodeSolver>()) {
  const std::string name = kMuscleNames.at(std::size_t(muscle));
  contact_.reset(new Walker{MuscleModel(config, name, true), reference_state, {}, 0.0});
  if (no_contact_reference) free_.reset(new Walker{MuscleModel(config, name, false), *no_contact_reference, {}, 0.0});
}

// One solve_segment call: the walk's state, and its stages in the order they run.
class ColumnSolver::SegmentWalk {
 public:
  // Every walker starts at its reference state.
  SegmentWalk(ColumnSolver& owner, const std::vector<double>& theta_axis, const std::vector<double>& alpha,
              const ColumnOutputs& out)
      : owner_(owner), theta_axis_(theta_axis), alpha_(alpha), out_(out),
        no_contact_(out.no_contact || out.no_contact_fields), name_(kMuscleNames[std::size_t(owner.muscle_)]),
        n_elements_(owner.contact_->model.mesh().mesh.n_elements()) {
    walkers_.push_back(owner.contact_.get());
    if (no_contact_) walkers_.push_back(owner.free_.get());
    for (Walker* w : walkers_)
      if (!w->start()) throw NotConverged(name_ + ": cached reference state did not converge");
    // The lowest rows (α ≤ kSweepAlphaMax) of every column but the outermost are reached in θ,
    // from the node one step outward at the same α, walking back toward θ₀ (walk_back); so the
    // forward pass descends only to the row above them, and no column is final before its
    // segment ends.
    while (n_sweep_ + 1 < alpha_.size() && alpha_[n_sweep_] <= kSweepAlphaMax) ++n_sweep_;
  }

  // The chain through the first `last` nodes, each wanted column descended in α. Columns are
  // held back until the segment ends, with their converged states, for the walk back: the
  // lowest rows are solved there and failed nodes retried. Only a job with no row at or below
  // kSweepAlphaMax emits its columns before its first failure as they come.
  void forward_pass(const std::vector<int>& theta_indices, const std::vector<bool>& wanted, std::size_t last,
                    const Emit& emit) {
    for (std::size_t k = 0; k < last; ++k) {
      if (!wanted[k] && held_.empty()) {  // only the chain passes through
        chain_step(k, theta_axis_.at(std::size_t(theta_indices[k])));
        continue;
      }
      Held h = solve_column(k, theta_indices[k], wanted[k], k + 1 == last ? 0 : n_sweep_);
      if (held_.empty() && !h.failed && n_sweep_ == 0) {
        emit(release(h));
        continue;
      }
      held_.push_back(std::move(h));
    }
  }

  // The outermost held column has no neighbour in the segment: if it failed somewhere, one
  // more chain step to the node beyond (the next column, or the next segment's first; -1 for
  // none) gives it one, solved down to the lowest failed α and never emitted.
  void column_beyond(std::size_t k, int beyond) {
    if (held_.empty() || !held_.back().failed || beyond < 0) return;
    std::size_t j_min = alpha_.size() - 1;
    for (std::size_t w = 0; w < walkers_.size(); ++w)
      for (std::size_t j = 0; j < alpha_.size(); ++j)
        if (held_.back().state[w][j].size() == 0) j_min = std::min(j_min, j);
    held_.push_back(solve_column(k, beyond, false, j_min));
  }

  // Walking back toward θ₀, column by column from the outermost: a node of the lowest rows
  // starts from the node one θ step outward at the same α, and where that fails (or there is
  // none) descends from the node above it; a node of the other rows whose descent failed is
  // retried from the node outward. Approached in θ from the slack side, the passive biceps in
  // flexion is pulled taut step by step and stays on a regular branch in 2–4 Newton
  // iterations, where the α descent at fixed θ runs into a fold of the buckled muscle and
  // takes 100–250 (docs/tabulate.md). Held columns are consecutive, and wanted nodes always
  // form the end of a segment (a resumed segment misses exactly its unemitted suffix), so a
  // resumed segment walks back exactly as an uninterrupted one.
  void walk_back() {
    for (std::size_t i = held_.size(); i-- > 1;)
      for (std::size_t w = 0; w < walkers_.size(); ++w)
        for (std::size_t j = alpha_.size(); j-- > 0;)
          if (held_[i - 1].state[w][j].size() == 0) walk_back_node(held_[i], held_[i - 1], w, j);
  }

  // A node still not reached is retried from the nearest converged node below it in its column
  // (an ascent in α). Descents and steps from outward can miss a node their neighbours reach:
  // the zone-aligned triceps at 150° converges at α = 1 and 0.8 by the descent from α = 1, but
  // not at 0.9 (a model calibrated earlier; CHANGELOG.md), and at the end of the grid there is
  // no outward. Rows ascend in order, so a node reached this way is the start of the next.
  void ascend() {
    for_each_unreached(1, [&](Held& h, std::size_t w, std::size_t j) {
      if (MuscleState s; take_contact_free(h, w, j, s)) return keep_if_converged(h, w, j, s);
      std::size_t below = j - 1;
      while (below > 0 && h.state[w][below].size() == 0) --below;
      if (h.state[w][below].size() == 0) return;  // nothing converged below
      // A fresh factorisation at the start (restart_at), not the walk's last one: a segment
      // resumed after some of its columns were emitted holds only the rest, and its ascents
      // must not depend on those the full run made before them.
      if (!walkers_[w]->model.restart_at(h.state[w][below], h.theta_deg, alpha_[below])) return;
      keep_if_converged(h, w, j, solve_node(w, Approach::ascent, h.column.theta_index, j, h.theta_deg));
    });
  }

  // Last resort for a node that no neighbour reached: the cold solve from the reference state
  // (passive in θ, then in α), as `elbow muscle-force` solves it. An earlier calibration's biceps
  // without contact had 22 such nodes in the full table (all converge cold); a node that fails
  // this too is emitted as not converged.
  void solve_cold() {
    for_each_unreached(0, [&](Held& h, std::size_t w, std::size_t j) {
      if (MuscleState s; take_contact_free(h, w, j, s)) return keep_if_converged(h, w, j, s);
      if (!walkers_[w]->start()) return;
      keep_if_converged(h, w, j, solve_node(w, Approach::cold, h.column.theta_index, j, h.theta_deg));
    });
  }

  void emit_held(const Emit& emit) {
    for (Held& h : held_)
      if (h.emit) emit(release(h));
  }

 private:
  struct Held {
    double theta_deg;
    bool emit;
    ColumnResult column;
    std::vector<std::vector<Eigen::VectorXd>> state;  // [walker][α], empty where not converged
    bool failed = false;
    bool descended = false;  // down to the lowest α (else the sweep rows are left to the walk back)
  };

  // visit(h, w, j) for every node of an emitted column that walker w has not reached, column
  // by column, α rising from index j_first. A node is checked when its turn comes, so one
  // reached by the visit of the node below it is skipped (the ascent's order relies on it).
  template <typename Visit>
  void for_each_unreached(std::size_t j_first, Visit&& visit) {
    for (Held& h : held_) {
      if (!h.emit) continue;
      for (std::size_t w = 0; w < walkers_.size(); ++w)
        for (std::size_t j = j_first; j < alpha_.size(); ++j)
          if (h.state[w][j].size() == 0) visit(h, w, j);
    }
  }

  // The column, with the converged contact states it keeps (ColumnOutputs::carries_warm_state).
  ColumnResult release(Held& h) const {
    for (std::size_t j = 0; j < alpha_.size(); ++j) {
      const Eigen::VectorXd& U = h.state[0][j];
      if (!out_.carries_warm_state(h.column.theta_index, j) || U.size() == 0) continue;
      const Eigen::VectorXf u = U.cast<float>();
      h.column.warm_states.push_back({std::int32_t(j), std::vector<float>(u.data(), u.data() + u.size())});
    }
    return std::move(h.column);
  }

  // Node (θ index, α index j) by walker w, from where the walk has put its model.
  MuscleState solve_node(std::size_t w, Approach approach, int theta_index, std::size_t j, double theta) const {
    return owner_.node_solver_->solve(walkers_[w]->model, approach, theta_index, j, theta, alpha_[j]);
  }

  // A contact solution that touches no bone (no contact traction anywhere, so not a single
  // contact term) solves the equations without contact as well.
  static bool touches_no_bone(bool converged, double contact_normal_integral_N) {
    return converged && contact_normal_integral_N == 0.0;
  }

  // The companion (walker 1) at a node whose contact solution touches no bone takes that
  // state, measured by its own model, instead of solving the node: the same equilibrium,
  // where a walk of its own could end on a neighbouring one (docs/tabulate.md, "The
  // companions without contact"). Its walk goes on from there, keeping its LU factors (the
  // walk's order is fixed). False, with s untouched, where it does not apply.
  bool take_contact_free(const Held& h, std::size_t w, std::size_t j, MuscleState& s) const {
    const PointResult& p = h.column.points[j];
    if (w == 0 || h.state[0][j].size() == 0 || !touches_no_bone(p.converged == 1, p.contact_normal_integral_N))
      return false;
    walkers_[w]->model.continue_from(h.state[0][j], h.theta_deg, alpha_[j]);
    s = walkers_[w]->model.solve(h.theta_deg, alpha_[j]);
    return true;
  }

  // Walker 0 (with contact) owns the point; walker 1 fills its no-contact companion.
  void store(PointResult& p, std::size_t w, const MuscleState& s) const {
    if (w == 0) {
      PointResult q = point_from(s, out_.fields);
      eq::for_each_node_field([&](const auto& f) {  // the no-contact companion, already stored, stays
        if (f.solve == eq::Solve::no_contact) q.*f.value = p.*f.value;
      });
      q.fibre_stretch_no_contact = std::move(p.fibre_stretch_no_contact);
      q.newton_iterations += p.newton_iterations;  // a retry reports the node's whole effort
      p = std::move(q);
    } else {
      p.converged_no_contact = s.converged ? 1 : 0;
      p.force_no_contact_N = s.converged ? s.force_N : kNaN;
      if (out_.no_contact_fields) p.fibre_stretch_no_contact = s.fibre_stretch;
    }
  }

  // A converged solve of node (h, j) by walker w is stored with its state.
  void keep_if_converged(Held& h, std::size_t w, std::size_t j, const MuscleState& s) {
    if (!s.converged) return;
    store(h.column.points[j], w, s);
    h.state[w][j] = walkers_[w]->model.solver().state();
  }

  // The companion's chain step where the contact chain state touches no bone (see
  // take_contact_free): it takes that state, positioned with a fresh factorisation as every
  // chain step begins, so that the column's descent does not depend on what it solved before.
  // False, with its own chain state kept (the model is not at it: resume it), if the state
  // does not re-converge without contact.
  bool adopt_chain_state(Walker& companion, double theta, MuscleState& at_chain) const {
    const Walker& with_contact = *walkers_[0];
    if (!companion.model.restart_at(with_contact.chain, with_contact.chain_theta, with_contact.chain_alpha))
      return false;
    companion.chain = with_contact.chain;
    companion.chain_theta = with_contact.chain_theta;
    companion.chain_alpha = with_contact.chain_alpha;
    at_chain = companion.model.solve(theta, alpha_.back());
    return true;
  }

  // Every walker's chain step to a node (the k-th of the walk), at the highest α.
  std::vector<MuscleState> chain_step(std::size_t k, double theta) {
    std::vector<MuscleState> at_chain(walkers_.size());
    for (std::size_t w = 0; w < walkers_.size(); ++w) {
      bool restart = k > 0;  // the first step starts from the reference, where start() put it
      if (w > 0 && touches_no_bone(at_chain[0].converged, at_chain[0].contact_normal_integral_N)) {
        if (adopt_chain_state(*walkers_[w], theta, at_chain[w])) continue;
        restart = true;
      }
      if (restart && !walkers_[w]->resume())
        throw NotConverged(name_ + ": chain state at " + std::to_string(walkers_[w]->chain_theta) +
                           " deg did not re-converge");
      walkers_[w]->step(theta, alpha_.back(), at_chain[w]);
    }
    return at_chain;
  }

  // The chain step to a node and its α descent (down to α index j_min), with the states.
  Held solve_column(std::size_t k, int theta_index, bool emit_it, std::size_t j_min) {
    const double theta = theta_axis_.at(std::size_t(theta_index));
    const std::vector<MuscleState> at_chain = chain_step(k, theta);
    Held h{theta, emit_it, {},
           std::vector<std::vector<Eigen::VectorXd>>(walkers_.size(), std::vector<Eigen::VectorXd>(alpha_.size()))};
    ColumnResult& c = h.column;
    c.muscle = owner_.muscle_;
    c.theta_index = theta_index;
    c.fields = out_.fields;
    c.no_contact = no_contact_;
    c.no_contact_fields = out_.no_contact_fields;
    c.n_elements = out_.fields || out_.no_contact_fields ? n_elements_ : 0;
    c.points.resize(alpha_.size());
    h.descended = j_min == 0;
    for (std::size_t w = 0; w < walkers_.size(); ++w)
      for (std::size_t j = alpha_.size(); j-- > j_min;) {
        // Without a converged chain state at this θ there is nothing to descend from.
        const bool top = j + 1 == alpha_.size();
        MuscleState s;
        if (!at_chain[w].converged || top)
          s = at_chain[w];
        else if (!take_contact_free(h, w, j, s))
          s = solve_node(w, Approach::descent, theta_index, j, theta);
        store(c.points[j], w, s);
        if (s.converged) h.state[w][j] = walkers_[w]->model.solver().state();
        h.failed = h.failed || !s.converged;
      }
    return h;
  }

  // Solves (θ, α) from a converged state; false, with s untouched, if there is no start. The
  // LU factors of the walk's previous step stay as preconditioner (a factorisation saved per
  // step; the walk's order is fixed, so the numbers still are).
  bool from(std::size_t w, Approach approach, const Eigen::VectorXd& start, double theta_start, double alpha_start,
            const Held& to, std::size_t j, MuscleState& s) const {
    if (start.size() == 0) return false;
    walkers_[w]->model.continue_from(start, theta_start, alpha_start);
    s = solve_node(w, approach, to.column.theta_index, j, to.theta_deg);
    return true;
  }

  // One node (inner, j) of the walk back, for walker w, from the column outward of it.
  void walk_back_node(Held& outer, Held& inner, std::size_t w, std::size_t j) {
    Walker& walker = *walkers_[w];
    PointResult& p = inner.column.points[j];
    const auto keep = [&](const MuscleState& s) {
      store(p, w, s);
      if (s.converged) inner.state[w][j] = walker.model.solver().state();
      return s.converged;
    };
    MuscleState s;
    if (take_contact_free(inner, w, j, s)) {
      keep(s);
      return;
    }
    if (j >= n_sweep_ || inner.descended) {  // a failed descent, retried from outward
      if (from(w, Approach::retry_from_outward, outer.state[w][j], outer.theta_deg, alpha_[j], inner, j, s) &&
          s.converged)
        keep(s);
      return;
    }
    // The step from outward first, then the descent from the nearest converged node above, as
    // in the forward pass.
    bool tried = false;
    if (from(w, Approach::step_in_theta, outer.state[w][j], outer.theta_deg, alpha_[j], inner, j, s)) {
      tried = true;
      if (keep(s)) return;
    }
    std::size_t above = j + 1;
    while (above + 1 < alpha_.size() && inner.state[w][above].size() == 0) ++above;
    if (from(w, Approach::descent_in_walk_back, inner.state[w][above], inner.theta_deg, alpha_[above], inner, j, s)) {
      tried = true;
      keep(s);
    }
    if (!tried) store(p, w, NodeSolver::not_reached(walker.model));  // no start at all: not converged
  }

  ColumnSolver& owner_;
  const std::vector<double>& theta_axis_;
  const std::vector<double>& alpha_;
  const ColumnOutputs& out_;
  bool no_contact_;
  std::string name_;
  int n_elements_;
  std::vector<Walker*> walkers_;
  std::size_t n_sweep_ = 0;
  std::vector<Held> held_;
};

void ColumnSolver::solve_segment(const std::vector<int>& theta_indices, const std::vector<double>& theta_axis,
                                 const std::vector<bool>& wanted, const std::vector<double>& alpha,
                                 const ColumnOutputs& out, const Emit& emit, int outer_index) {
  if (wanted.size() != theta_indices.size()) throw std::logic_error("solve_segment: wanted of the wrong size");
  if ((out.no_contact || out.no_contact_fields) && !free_)
    throw std::logic_error("solve_segment: no-contact outputs need a no-contact reference");
  std::size_t last = theta_indices.size();
  while (last > 0 && !wanted[last - 1]) --last;
  if (last == 0) return;
  SegmentWalk walk(*this, theta_axis, alpha, out);
  walk.forward_pass(theta_indices, wanted, last, emit);
  walk.column_beyond(last, last < theta_indices.size() ? theta_indices[last] : outer_index);
  walk.walk_back();
  walk.ascend();
  walk.solve_cold();
  walk.emit_held(emit);
}

ColumnResult ColumnSolver::solve(int theta_index, double theta_deg, const std::vector<double>& alpha, bool fields) {
  std::vector<double> axis(std::size_t(theta_index) + 1, 0.0);
  axis[std::size_t(theta_index)] = theta_deg;
  ColumnResult result;
  ColumnOutputs out;
  out.fields = fields;
  solve_segment({theta_index}, axis, {true}, alpha, out, [&](ColumnResult c) { result = std::move(c); });
  return result;
}

}  // namespace elbow::model
