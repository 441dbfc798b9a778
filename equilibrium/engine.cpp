#include "equilibrium/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <new>
#include <type_traits>

#include "equilibrium/root_solvers.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::eq {
namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_finite(double v, const char* name) {
  if (!std::isfinite(v)) throw InputError(std::string(name) + " = " + fmt(v) + " is not a finite number");
}

void require_activation(double v, const char* name) {
  require_finite(v, name);
  if (v < 0.0 || v > 1.0) throw InputError(std::string(name) + " = " + fmt(v) + " is outside [0, 1]");
}

void require_angle(double v, const char* name) {
  require_finite(v, name);
  if (v < kThetaMin_deg || v > kThetaMax_deg)
    throw InputError(std::string(name) + " = " + fmt(v) + " deg is outside " + theta_range_text());
}

void require_tolerance(const SolveOptions& o) {
  // Above 1e3 N*mm (a few N at the hand) any starting angle would pass as an equilibrium.
  constexpr double kMaxTol_Nmm = 1e3;
  if (!(o.tol_Nmm > 0.0) || !(o.tol_Nmm <= kMaxTol_Nmm))
    throw InputError("tol = " + fmt(o.tol_Nmm) + " N*mm must be in (0, 1000]");
  if (o.max_iterations < 1) throw InputError("max_iterations must be >= 1");
  if (o.first_slope) {
    if (o.method != Method::secant) throw InputError("a first slope is for the secant method only");
    if (!std::isfinite(*o.first_slope) || *o.first_slope == 0.0)
      throw InputError("first slope = " + fmt(*o.first_slope) + " must be finite and non-zero");
  }
}

// Picks the bracket closest to x (distance 0 if x lies inside it).
const Bracket* nearest_bracket(const std::vector<Bracket>& bs, double x) {
  const Bracket* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& b : bs) {
    const double d = x < b.lo ? b.lo - x : (x > b.hi ? x - b.hi : 0.0);
    if (d < best_d) {
      best_d = d;
      best = &b;
    }
  }
  return best;
}

// Runs the chosen method on one scalar unknown in [lo, hi]; interp also collects every root.
// The result is trusted only if every evaluation was, the scan's included: a bracket found
// (or a root missed) on untrusted data is as unreliable as an untrusted final point.
// first_slope (secant only) replaces the auxiliary point x_aux by a known slope at x_start.
RootResult run_method(Method method, const ProbeFn& f, double x_aux, double x_start, const std::vector<double>& nodes,
                      const RootOptions& ro, std::vector<RootResult>* all_roots, std::optional<double> first_slope) {
  switch (method) {
    case Method::secant:
      return first_slope ? solve_secant_from_slope(f, x_start, *first_slope, ro)
                         : solve_secant_paper(f, x_aux, x_start, ro);
    case Method::newton:
      return solve_newton(f, x_start, ro);
    case Method::brent:
    case Method::praxis:
    case Method::interp: {
      const SignChangeScan scan = scan_sign_changes(f, nodes, ro.lo, ro.hi);
      RootResult primary;
      if (scan.brackets.empty()) {
        primary.message = "M does not change sign on [" + fmt(ro.lo) + ", " + fmt(ro.hi) + "]: no equilibrium in range";
      } else if (method == Method::brent || method == Method::praxis) {
        const Bracket* b = nearest_bracket(scan.brackets, x_start);
        primary = method == Method::brent ? solve_brent_dekker(f, b->lo, b->hi, ro) : solve_praxis_bracket(f, b->lo, b->hi, ro);
      } else {
        double best_d = std::numeric_limits<double>::infinity();
        std::string failed;  // a bracket without a root: the list of all equilibria would be incomplete
        for (const auto& b : scan.brackets) {
          RootResult r =
              b.lo == b.hi ? solve_newton(f, b.lo, ro) : solve_newton(f, 0.5 * (b.lo + b.hi), ro, b.lo, b.hi);
          if (all_roots) all_roots->push_back(r);
          if (!r.converged && failed.empty())
            failed = "the sign change on [" + fmt(b.lo) + ", " + fmt(b.hi) + "] did not reach |M| <= tol (" + r.message +
                     "), so the list of equilibria would be incomplete";
          const double d = std::abs(r.x - x_start);
          if (r.converged && d < best_d) {
            best_d = d;
            primary = r;
          }
        }
        if (!failed.empty()) {
          primary.converged = false;
          primary.message = failed;
        } else if (!primary.converged) {
          primary.message = "no bracketed root reached |M| <= tol";
        }
      }
      primary.trusted = primary.trusted && scan.trusted;
      return primary;
    }
  }
  return {};
}

// The last state a solve's probe evaluated. Every root finder ends on a point it probed, so
// the answer's own state is usually this one: taken from here, not evaluated again (the same
// input gives the same state, and its forces were already counted in the tally).
struct LastProbe {
  double x = std::numeric_limits<double>::quiet_NaN();  // NaN: none yet (never equal)
  Engine::MomentState m{};
  // The state is built where it is kept (placement new of the prvalue), not assigned from a
  // temporary: copying its few hundred bytes at every probe cost about a tenth of a solve.
  template <typename StateAt>
  const Engine::MomentState& take(double x_probe, const StateAt& state_at) {
    static_assert(std::is_trivially_destructible_v<Engine::MomentState>);
    x = std::numeric_limits<double>::quiet_NaN();  // the slot holds no probe if state_at throws
    const Engine::MomentState& built = *::new (static_cast<void*>(&m)) Engine::MomentState(state_at(x_probe));
    x = x_probe;
    return built;
  }
  // The state at the answer: the last probe's, or evaluated into the slot when it is not there.
  template <typename StateAt>
  const Engine::MomentState& at(double x_answer, const StateAt& state_at) {
    return x_answer == x ? m : take(x_answer, state_at);
  }
};

// Copies what the engine knows at the answer's state: M, forces, lever arms, trust, error of M.
void record_state(Answer& a, const Engine::MomentState& m) {
  a.moment_Nmm = m.moment_Nmm;
  a.biceps_moment_Nmm = m.biceps_moment_Nmm;
  a.triceps_moment_Nmm = m.triceps_moment_Nmm;
  a.biceps_force_N = m.forces.biceps.value;
  a.triceps_force_N = m.forces.triceps.value;
  a.biceps_lever_mm = m.forces.levers.biceps_mm;
  a.triceps_lever_mm = m.forces.levers.triceps_mm;
  a.force_lever_mm = m.forces.levers.force_mm;
  a.trusted = m.forces.trusted();
  a.error_estimate_moment_Nmm = m.error_estimate_Nmm;
}

// Fills a solved answer from the root finder's result r and the state m at r.x; a.slope must
// already hold dM/dx there. state_at(x) gives the forces of each history row.
template <typename StateAt>
void record_solve(Answer& a, const SolveOptions& o, const RootResult& r, const Engine::MomentState& m,
                  const StateAt& state_at) {
  a.method = method_name(o.method);
  a.iterations = r.iterations;
  // Checked again at the reported state, so no solver's bookkeeping can pass off |M| > tol.
  a.converged = r.converged && std::abs(m.moment_Nmm) <= o.tol_Nmm;  // paper eq. 34
  a.message = r.converged && !a.converged ? "|M| = " + fmt(std::abs(m.moment_Nmm)) + " N*mm > tol at the reported point"
                                          : r.message;
  record_state(a, m);
  a.trusted = a.trusted && r.trusted;  // untrusted if any evaluation of the solve was, not only the last
  a.error_estimate = m.error_estimate_Nmm / std::abs(a.slope);  // δx ≈ δM / |dM/dx|
  int i = 0;
  for (const auto& h : r.history) {
    const auto s = state_at(h.x).forces;
    a.history.push_back({++i, h.x, s.triceps.value, s.biceps.value, h.moment_Nmm, h.slope});
  }
}

}  // namespace

std::string method_choices(const char* separator) {
  std::string out;
  for (const auto& [method, name] : kMethods) out += (out.empty() ? "" : separator) + std::string(name);
  return out;
}

Method parse_method(const std::string& name) {
  for (const auto& [method, method_text] : kMethods)
    if (name == method_text) return method;
  throw InputError("method \"" + name + "\" is not one of " + method_choices(", "));
}

std::string method_name(Method m) {
  for (const auto& [method, name] : kMethods)
    if (method == m) return name;
  return "?";
}

MomentMode parse_moment_mode(const std::string& name) {
  if (name == "lever-arm") return MomentMode::lever_arm;
  if (name == "continuum") return MomentMode::continuum;
  throw InputError("moment \"" + name + "\" is not lever-arm or continuum");
}

std::string moment_mode_name(MomentMode m) { return m == MomentMode::continuum ? "continuum" : "lever-arm"; }

std::string scenario_name(Scenario s) {
  switch (s) {
    case Scenario::forward: return "forward";
    case Scenario::inverse: return "inverse";
    case Scenario::state: return "state";
    case Scenario::series: return "series";
  }
  return "?";
}

// Muscle's enumerators follow kMuscleNames.
Muscle parse_muscle(const std::string& name) { return static_cast<Muscle>(muscle_index(name)); }

std::string muscle_name(Muscle m) { return kMuscleNames[static_cast<std::size_t>(m)]; }

Engine::Engine(std::shared_ptr<const ForceSource> source) : source_(std::move(source)) {}

Engine Engine::from_table(const std::string& path, std::optional<std::string> expected_model_sha256) {
  return Engine(std::make_shared<TableForceSource>(TableForceSource::from_file(path, std::move(expected_model_sha256))));
}

Engine::MomentState Engine::moment(double theta_deg, double alpha_b, double alpha_t, double force_N,
                                   MomentMode mode) const {
  if (mode == MomentMode::continuum) require_moment_data(mode);
  // forces is initialised by the source's call itself, not copied: this runs at every probe.
  MomentState m{.forces = mode == MomentMode::continuum ? source_->evaluate_with_hinge_moments(theta_deg, alpha_b, alpha_t)
                                                        : source_->evaluate(theta_deg, alpha_b, alpha_t)};
  if (mode == MomentMode::continuum) {
    const auto& MB = m.forces.biceps_moment;
    const auto& MT = m.forces.triceps_moment;
    m.biceps_moment_Nmm = MB.value;
    m.triceps_moment_Nmm = MT.value;
    m.dM_dtheta_per_deg = MB.d_dtheta_per_deg + MT.d_dtheta_per_deg;
    m.dM_dalpha_b = MB.d_dalpha;
    m.dM_dalpha_t = MT.d_dalpha;
    m.error_estimate_Nmm = std::abs(MB.error_estimate) + std::abs(MT.error_estimate);
  } else {
    const auto& B = m.forces.biceps;
    const auto& T = m.forces.triceps;
    const auto& l = m.forces.levers;
    m.biceps_moment_Nmm = B.value * l.biceps_mm;    // docs/model.md §1 (paper eq. 28)
    m.triceps_moment_Nmm = T.value * l.triceps_mm;  // docs/model.md §1
    m.dM_dtheta_per_deg = B.d_dtheta_per_deg * l.biceps_mm + B.value * l.d_biceps_mm_per_deg +
                          T.d_dtheta_per_deg * l.triceps_mm + T.value * l.d_triceps_mm_per_deg;
    m.dM_dalpha_b = B.d_dalpha * l.biceps_mm;   // d/dα_B of docs/model.md §1
    m.dM_dalpha_t = T.d_dalpha * l.triceps_mm;  // d/dα_T of docs/model.md §1
    m.error_estimate_Nmm = std::abs(B.error_estimate * l.biceps_mm) + std::abs(T.error_estimate * l.triceps_mm);
  }
  const auto& l = m.forces.levers;
  m.moment_Nmm = m.biceps_moment_Nmm + m.triceps_moment_Nmm + force_N * l.force_mm;  // docs/model.md §1, either balance
  m.dM_dtheta_per_deg += force_N * l.d_force_mm_per_deg;
  return m;
}

void Engine::require_moment_data(MomentMode mode) const {
  if (mode == MomentMode::continuum && !source_->has_hinge_moments())
    throw InputError("the continuum moment needs the table's hinge_moment_Nmm for both muscles, and this table has "
                     "none (a table from `elbow tabulate` has it; or use --moment lever-arm)");
}

void Engine::SourceTally::add(const ForceSample& s) {
  live_samples += int(s.biceps_live) + int(s.triceps_live);
  table_samples += int(!s.biceps_live) + int(!s.triceps_live);
  fe_solves += s.fe_solves;
}

Engine::MomentState Engine::moment_counted(double theta_deg, double alpha_b, double alpha_t, double force_N,
                                           MomentMode mode, SourceTally& tally) const {
  MomentState m = moment(theta_deg, alpha_b, alpha_t, force_N, mode);
  tally.add(m.forces);
  return m;
}

// In place: an Answer (strings, vectors, a few hundred bytes) moved in and out of here at
// every query was measurable in a batch.
void Engine::finish(Answer& a, const SolveOptions& options, const SourceTally& tally, double start_s) const {
  a.source = tally.live_samples == 0 ? source_->name() : kSourceLive;
  a.fe_solves = tally.fe_solves;
  a.wall_s = now_s() - start_s;
  if (a.converged && !a.trusted && !options.allow_untrusted)
    throw NotConverged(scenario_name(a.scenario) + " answer at theta = " + fmt(a.theta_deg) +
                       " deg, alpha_b = " + fmt(a.alpha_b) +
                       ", alpha_t = " + fmt(a.alpha_t) +
                       " relies on untrusted table data (outside the grid, a non-converged node in the stencil, or "
                       "a model hash mismatch) and no live FE model falls back there (give --model FILE.toml without "
                       "--no-live-fallback, or --allow-untrusted to answer anyway)");
}

Answer Engine::forward(const ForwardQuery& q, const SolveOptions& o) const {
  const double start_s = now_s();
  require_activation(q.alpha_b, "alpha_b");
  require_activation(q.alpha_t, "alpha_t");
  require_finite(q.force_N, "force_N");
  require_tolerance(o);
  require_moment_data(o.moment);
  const double theta0 = o.theta0_deg.value_or(kSecantTheta0_deg);
  require_angle(theta0, "theta0");
  const double theta1 = o.theta1_deg.value_or(theta0 + 1.0 <= kThetaMax_deg ? theta0 + 1.0 : theta0 - 1.0);
  require_angle(theta1, "theta1");
  if (o.method == Method::secant && !o.first_slope && theta1 == theta0)
    throw InputError("theta1 must differ from theta0 (paper eq. 30)");

  const auto& nodes = source_->theta_nodes();
  RootOptions ro{o.tol_Nmm, o.beyond_grid ? kThetaMin_deg : std::max(kThetaMin_deg, nodes.front()),
                 o.beyond_grid ? kThetaMax_deg : std::min(kThetaMax_deg, nodes.back()), o.max_iterations, o.history};
  SourceTally tally;
  const auto state_at = [&](double th) { return moment_counted(th, q.alpha_b, q.alpha_t, q.force_N, o.moment, tally); };
  LastProbe last;
  const ProbeFn f = [&](double th) {
    const auto& m = last.take(th, state_at);
    return Probe{m.moment_Nmm, m.dM_dtheta_per_deg, m.forces.trusted()};
  };
  std::vector<RootResult> roots;
  // Secant: θ⁽⁰⁾ auxiliary, θ⁽¹⁾ first iterate (paper §2.6.1); the others start at θ⁽⁰⁾.
  const double start = o.method == Method::secant ? theta1 : theta0;
  const RootResult r = run_method(o.method, f, theta0, start, nodes, ro, &roots, o.first_slope);

  Answer a;
  a.scenario = Scenario::forward;
  a.moment = o.moment;
  a.alpha_b = q.alpha_b;
  a.alpha_t = q.alpha_t;
  a.force_N = q.force_N;
  a.theta_deg = r.x;
  const auto& m = last.at(r.x, state_at);
  a.slope = m.dM_dtheta_per_deg;
  record_solve(a, o, r, m, state_at);
  for (const auto& rr : roots)
    if (rr.converged) a.roots.push_back({rr.x, rr.moment_Nmm, rr.slope, rr.slope < 0.0, rr.trusted});
  finish(a, o, tally, start_s);
  return a;
}

Answer Engine::inverse(const InverseQuery& q, const SolveOptions& o) const {
  const double start_s = now_s();
  require_angle(q.theta_deg, "theta");
  require_activation(q.alpha_other, q.muscle == Muscle::biceps ? "alpha_t" : "alpha_b");
  require_finite(q.force_N, "force_N");
  require_tolerance(o);
  require_moment_data(o.moment);
  const double alpha1 = o.alpha1.value_or(0.5);
  require_activation(alpha1, "alpha1");
  const double alpha0 = std::abs(alpha1 - kSecantAlphaOffset);  // paper eq. 33 remark: α⁽⁰⁾ = |α⁽¹⁾ − 0.01|
  if (o.method == Method::secant && !o.first_slope && alpha0 == alpha1)
    throw InputError("alpha1 = " + fmt(alpha1) +
                     " gives alpha0 = |alpha1 - 0.01| = alpha1 (paper eq. 33 needs them to differ)");

  const bool solve_b = q.muscle == Muscle::biceps;
  const auto& nodes = source_->alpha_nodes(q.muscle);
  RootOptions ro{o.tol_Nmm, o.beyond_grid ? 0.0 : std::max(0.0, nodes.front()),
                 o.beyond_grid ? 1.0 : std::min(1.0, nodes.back()), o.max_iterations, o.history};
  SourceTally tally;
  const auto state_at = [&](double alpha) {
    return solve_b ? moment_counted(q.theta_deg, alpha, q.alpha_other, q.force_N, o.moment, tally)
                   : moment_counted(q.theta_deg, q.alpha_other, alpha, q.force_N, o.moment, tally);
  };
  LastProbe last;
  const ProbeFn f = [&](double alpha) {
    const auto& m = last.take(alpha, state_at);
    return Probe{m.moment_Nmm, solve_b ? m.dM_dalpha_b : m.dM_dalpha_t, m.forces.trusted()};
  };
  std::vector<RootResult> roots;
  const RootResult r = run_method(o.method, f, alpha0, alpha1, nodes, ro, &roots, o.first_slope);

  Answer a;
  a.scenario = Scenario::inverse;
  a.moment = o.moment;
  a.muscle = q.muscle;
  a.theta_deg = q.theta_deg;
  a.force_N = q.force_N;
  (solve_b ? a.alpha_b : a.alpha_t) = r.x;
  (solve_b ? a.alpha_t : a.alpha_b) = q.alpha_other;
  const auto& m = last.at(r.x, state_at);
  a.slope = solve_b ? m.dM_dalpha_b : m.dM_dalpha_t;
  record_solve(a, o, r, m, state_at);
  for (const auto& rr : roots)
    if (rr.converged) a.roots.push_back({rr.x, rr.moment_Nmm, rr.slope, false, rr.trusted});
  finish(a, o, tally, start_s);
  return a;
}

Answer Engine::state(const StateQuery& q, const SolveOptions& o) const {
  const double start_s = now_s();
  require_angle(q.theta_deg, "theta");
  require_activation(q.alpha_b, "alpha_b");
  require_activation(q.alpha_t, "alpha_t");
  require_moment_data(o.moment);
  SourceTally tally;
  // Paper eq. 35, or its continuum form F = −(M_B + M_T)/l_F: the muscles' moment at F = 0.
  const auto muscles = moment_counted(q.theta_deg, q.alpha_b, q.alpha_t, 0.0, o.moment, tally);
  const auto& l = muscles.forces.levers;
  Answer a;
  a.scenario = Scenario::state;
  a.moment = o.moment;
  a.method = "direct";
  a.theta_deg = q.theta_deg;
  a.alpha_b = q.alpha_b;
  a.alpha_t = q.alpha_t;
  a.force_N = -(muscles.biceps_moment_Nmm + muscles.triceps_moment_Nmm) / l.force_mm;
  const auto m = moment_counted(q.theta_deg, q.alpha_b, q.alpha_t, a.force_N, o.moment, tally);
  record_state(a, m);
  a.slope = l.force_mm;  // dM/dF
  a.iterations = 0;
  // A NaN hole in the stencil gives a NaN force: never an answer, even with allow_untrusted.
  a.converged = std::isfinite(a.force_N);
  if (!a.converged)
    a.message = o.moment == MomentMode::continuum
                    ? "the table has no force or hinge-moment data at this state (a NaN hole in the stencil)"
                    : "the table has no force data at this state (a NaN hole in the stencil)";
  a.error_estimate = m.error_estimate_Nmm / std::abs(l.force_mm);  // δF = δM / |l_F|
  finish(a, o, tally, start_s);
  return a;
}

SolveOptions series_step_options(SolveOptions o, double prev) {
  if (o.method == Method::secant) {
    // Paper Table 5: each later step's first iterate is the previous equilibrium.
    o.theta1_deg = prev;
    o.theta0_deg = prev - 1.0 >= kThetaMin_deg ? prev - 1.0 : prev + 1.0;
  } else {
    o.theta0_deg = prev;
  }
  return o;
}

void validate_series(const std::vector<SeriesStep>& steps) {
  for (const auto& st : steps) {
    try {
      require_finite(st.t, "t");
      require_activation(st.alpha_b, "alpha_b");
      require_activation(st.alpha_t, "alpha_t");
      require_finite(st.force_N, "force_N");
    } catch (const InputError& e) {
      throw InputError("series step t = " + fmt(st.t) + ": " + e.what());
    }
  }
}

std::vector<Answer> solve_series(const std::vector<SeriesStep>& steps, const SolveOptions& options,
                                 const std::function<Answer(const ForwardQuery&, const SolveOptions&)>& forward,
                                 const std::string& failed_method, const std::string& failed_source) {
  validate_series(steps);  // before any step is solved: a bad row is reported with its t, no work wasted
  std::vector<Answer> out;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto& st = steps[k];
    const SolveOptions o = k == 0 ? options : series_step_options(options, out.back().theta_deg);
    Answer a;
    try {
      a = forward({st.alpha_b, st.alpha_t, st.force_N}, o);
    } catch (const NotConverged& e) {
      // Untrusted or failed step: keep the steps already solved, report this one as failed.
      a.method = failed_method;
      a.moment = o.moment;
      a.alpha_b = st.alpha_b;
      a.alpha_t = st.alpha_t;
      a.force_N = st.force_N;
      a.message = e.what();
      a.source = failed_source;
    }
    a.scenario = Scenario::series;
    a.t = st.t;
    const bool ok = a.converged;
    out.push_back(std::move(a));
    if (!ok) break;
  }
  return out;
}

std::vector<Answer> Engine::series(const std::vector<SeriesStep>& steps, const SolveOptions& options) const {
  return solve_series(
      steps, options, [this](const ForwardQuery& q, const SolveOptions& o) { return forward(q, o); },
      method_name(options.method), source_->name());
}

}  // namespace elbow::eq
