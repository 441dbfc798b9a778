#pragma once
// The equilibrium engine (docs/model.md §7): solve the moment balance of docs/model.md §1 for one of
// θ, α_B, α_T, F given the other three. Used by the CLI, and later by the service and the
// Python module. Forces come from a ForceSource: a table, or a table with live-FE fallback
// (model/live_force_source.hpp); PredictorCorrector (predictor_corrector.hpp) runs a whole
// equilibrium on live FE with the table's answer as predictor.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/domain.hpp"
#include "equilibrium/force_source.hpp"

namespace elbow::eq {

// The equilibrium methods (docs/equilibrium.md, "Methods"): the paper's secant, Newton on the
// interpolant's slope, Brent–Dekker on the sign-change bracket nearest the start, NLopt's
// PRAXIS minimising M² on that bracket, and every root by interpolation.
enum class Method { secant, newton, brent, praxis, interp };
// Each method once, with its name on the command line, in requests and in answers.
inline constexpr std::array<std::pair<Method, const char*>, 5> kMethods{{{Method::secant, "secant"},
                                                                         {Method::newton, "newton"},
                                                                         {Method::brent, "brent"},
                                                                         {Method::praxis, "praxis"},
                                                                         {Method::interp, "interp"}}};
// "secant | newton | brent | praxis | interp", for help texts.
std::string method_choices(const char* separator = " | ");
// Which moment balance is solved (docs/equilibrium.md, "Continuum moment"):
// lever_arm: M = B·l_B + T·l_T + F·l_F, lever arms from tendon excursion (docs/model.md §1, paper eq. 28);
// continuum: M = M_B + M_T + F·l_F, each muscle's hinge moment of its insertion reactions
// (the table's hinge_moment_Nmm, docs/model.md §5), which follows the force's direction and contact.
enum class MomentMode { lever_arm, continuum };
enum class Scenario { forward, inverse, state, series };  // docs/model.md §7
std::string scenario_name(Scenario scenario);
Method parse_method(const std::string& name);  // throws InputError naming the value
std::string method_name(Method method);
MomentMode parse_moment_mode(const std::string& name);  // "lever-arm" | "continuum"; throws InputError naming the value
std::string moment_mode_name(MomentMode mode);
Muscle parse_muscle(const std::string& name);
std::string muscle_name(Muscle muscle);

inline constexpr double kSecantTheta0_deg = 60.0;  // paper §2.6.1: θ⁽⁰⁾ = 60°
inline constexpr double kSecantAlphaOffset = 0.01; // paper eq. 33: α⁽⁰⁾ = |α⁽¹⁾ − 0.01|
inline constexpr const char* kSourceLive = "live";  // Answer::source when live FE gave a force

struct SolveOptions {
  Method method = Method::newton;
  // continuum needs a source with hinge moments (has_hinge_moments); otherwise InputError.
  MomentMode moment = MomentMode::lever_arm;
  double tol_Nmm = 1e-5;  // paper eq. 34
  std::optional<double> theta0_deg;  // start (newton) / auxiliary point θ⁽⁰⁾ (secant); default 60°
  std::optional<double> theta1_deg;  // secant's first iterate θ⁽¹⁾; default θ⁽⁰⁾ + 1°
  std::optional<double> alpha1;      // inverse: start α⁽¹⁾; default 0.5
  bool history = false;
  bool allow_untrusted = false;  // answer from untrusted evaluations, marked trusted = false
  int max_iterations = 100;
  // Secant only: dM/dx at the first iterate θ⁽¹⁾ (α⁽¹⁾), used for the first step instead of
  // an auxiliary point θ⁽⁰⁾ (α⁽⁰⁾): how a live solve starts from the table's answer and slope.
  std::optional<double> first_slope;
  // Let iterates and the grid scan leave the source's grid, up to [10°, 150°] (forward) or
  // [0, 1] (inverse). A table is untrusted there; a source with a live model solves there.
  bool beyond_grid = false;
};

struct ForwardQuery {
  double alpha_b = 0.0, alpha_t = 0.0, force_N = 0.0;
};
struct InverseQuery {
  Muscle muscle = Muscle::triceps;  // whose activation is solved
  double theta_deg = 0.0;
  double alpha_other = 0.0;  // the other muscle's activation
  double force_N = 0.0;
};
struct StateQuery {
  double theta_deg = 0.0, alpha_b = 0.0, alpha_t = 0.0;
};
struct SeriesStep {
  double t = 0.0, alpha_b = 0.0, alpha_t = 0.0, force_N = 0.0;
};

// One row of a Tables 2–5 style history: the iterate, the forces, M and the slope used.
struct HistoryRow {
  int i = 0;
  double x = 0.0;  // θ (deg) or α
  double triceps_force_N = 0.0, biceps_force_N = 0.0, moment_Nmm = 0.0, slope = 0.0;
};

// One equilibrium of M(θ) = 0 (or M(α) = 0) found by the interp scan.
struct RootInfo {
  double x = 0.0;
  double moment_Nmm = 0.0;
  double slope = 0.0;   // dM/dx
  bool stable = false;  // forward: dM/dθ < 0, a small flexion creates an extending moment
  bool trusted = false;  // every evaluation of this root's own bracketed solve was trusted
};

// The table's answer that predicted a live one (PredictorCorrector, `--live`).
struct Prediction {
  double value = 0.0;  // θ (deg) or α of the table's equilibrium
  double slope = 0.0;  // its dM/dx, the live secant's first slope
  int iterations = 0;
  bool converged = false;  // false: no prediction, the live secant started from θ⁽⁰⁾, θ⁽¹⁾
  bool trusted = false;
  double wall_s = 0.0;
};

struct Answer {
  Scenario scenario = Scenario::forward;
  std::string method;
  std::optional<Muscle> muscle;  // inverse only
  std::optional<double> t;       // series only
  MomentMode moment = MomentMode::lever_arm;
  double theta_deg = 0.0, alpha_b = 0.0, alpha_t = 0.0, force_N = 0.0;
  double moment_Nmm = 0.0;  // by docs/model.md §1's sign (the paper prints the opposite sign)
  double slope = 0.0;       // dM/d(solved quantity) at the answer
  double biceps_force_N = 0.0, triceps_force_N = 0.0;
  // Each muscle's share of M at the answer: B·l_B and T·l_T (lever_arm) or the hinge moments
  // M_B and M_T (continuum), N·mm.
  double biceps_moment_Nmm = 0.0, triceps_moment_Nmm = 0.0;
  double biceps_lever_mm = 0.0, triceps_lever_mm = 0.0, force_lever_mm = 0.0;
  int iterations = 0;
  bool converged = false;
  bool trusted = false;
  // Where the forces of the solve came from: "live" (kSourceLive) when any force of any of
  // its evaluations came from a live FE solve, else the source's name() ("table"). The CLI,
  // the service and the Python module all report this one word.
  std::string source;
  int fe_solves = 0;    // muscle FE solves the answer cost (0 on a table; cached states are free)
  double wall_s = 0.0;  // wall time of the solve (with --live: predictor and live stage)
  std::optional<Prediction> prediction;  // PredictorCorrector answers only
  double error_estimate = 0.0;             // of the solved quantity (deg, activation or N)
  double error_estimate_moment_Nmm = 0.0;  // interpolation error of M at the answer
  std::vector<HistoryRow> history;
  std::vector<RootInfo> roots;  // interp only
  std::string message;          // why not converged
};

// A series step's start: the previous step's equilibrium (secant: θ⁽¹⁾ = previous, θ⁽⁰⁾ one
// degree below it, as the paper's Table 5 suggests; other methods: θ⁽⁰⁾ = previous).
SolveOptions series_step_options(SolveOptions options, double previous_theta_deg);
// Throws InputError naming the step's t for a non-finite t or F or an activation outside [0, 1].
void validate_series(const std::vector<SeriesStep>& steps);
// The series loop of docs/model.md §7 shared by Engine and the live predictor–corrector: validates
// every step first, solves each with `forward` from the previous step's θ, and stops at the
// first failed step. A step whose solve throws NotConverged comes back failed, labelled with
// failed_method and failed_source.
std::vector<Answer> solve_series(const std::vector<SeriesStep>& steps, const SolveOptions& options,
                                 const std::function<Answer(const ForwardQuery&, const SolveOptions&)>& forward,
                                 const std::string& failed_method, const std::string& failed_source);

// The four scenarios of docs/model.md §7, whatever the forces come from: the table engine
// (Engine, with or without live fallback) and the whole live solve the table predicts
// (PredictorCorrector). Front ends hold one of these and never ask which.
class EquilibriumSolver {
 public:
  virtual ~EquilibriumSolver() = default;
  // Each returns converged = false with a message when the solve fails, and throws
  // elbow::NotConverged for an untrusted answer unless options.allow_untrusted. An answer is
  // trusted only if every evaluation of its solve was (start points, iterates, grid scan).
  virtual Answer forward(const ForwardQuery& q, const SolveOptions& options) const = 0;
  virtual Answer inverse(const InverseQuery& q, const SolveOptions& options) const = 0;
  virtual Answer state(const StateQuery& q, const SolveOptions& options) const = 0;
  // Each step warm-starts at the previous converged θ; stops at the first failed step,
  // which is returned with converged = false (an untrusted step included: its message says so).
  virtual std::vector<Answer> series(const std::vector<SeriesStep>& steps, const SolveOptions& options) const = 0;
  // Throws InputError for continuum on forces without hinge moments (every solve checks this
  // first; front ends call it before a batch so that no row is solved in vain).
  virtual void require_moment_data(MomentMode mode) const = 0;
};

class Engine final : public EquilibriumSolver {
 public:
  explicit Engine(std::shared_ptr<const ForceSource> source);
  static Engine from_table(const std::string& path, std::optional<std::string> expected_model_sha256 = {});

  Answer forward(const ForwardQuery& q, const SolveOptions& options) const override;
  Answer inverse(const InverseQuery& q, const SolveOptions& options) const override;
  Answer state(const StateQuery& q, const SolveOptions& options) const override;
  std::vector<Answer> series(const std::vector<SeriesStep>& steps, const SolveOptions& options) const override;
  void require_moment_data(MomentMode mode) const override;

  // M and its derivatives at one state (docs/model.md §1, or the continuum balance), for tests and
  // tools. Throws InputError for continuum on a source without hinge moments.
  struct MomentState {
    double moment_Nmm = 0.0, dM_dtheta_per_deg = 0.0, dM_dalpha_b = 0.0, dM_dalpha_t = 0.0, error_estimate_Nmm = 0.0;
    double biceps_moment_Nmm = 0.0, triceps_moment_Nmm = 0.0;  // each muscle's share of moment_Nmm
    ForceSample forces;
  };
  MomentState moment(double theta_deg, double alpha_b, double alpha_t, double force_N,
                     MomentMode mode = MomentMode::lever_arm) const;

  const ForceSource& source() const { return *source_; }

  // Where one solve's forces came from, summed over every evaluation it made.
  struct SourceTally {
    int table_samples = 0, live_samples = 0, fe_solves = 0;
    void add(const ForceSample& s);
  };

 private:
  MomentState moment_counted(double theta_deg, double alpha_b, double alpha_t, double force_N, MomentMode mode,
                             SourceTally& tally) const;
  void finish(Answer& a, const SolveOptions& options, const SourceTally& tally, double start_s) const;
  std::shared_ptr<const ForceSource> source_;
};

}  // namespace elbow::eq
