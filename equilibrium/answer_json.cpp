#include "equilibrium/answer_json.hpp"

namespace elbow::eq {

// The key of the solved quantity (and of the history's x column): θ, the inverse's α, or F.
const char* solved_key(const Answer& a) {
  switch (a.scenario) {
    case Scenario::inverse: return "alpha";
    case Scenario::state: return "force_N";
    case Scenario::forward:
    case Scenario::series: return "theta_deg";
  }
  return "?";
}

double solved_value(const Answer& a) {
  switch (a.scenario) {
    case Scenario::inverse: return *a.muscle == Muscle::biceps ? a.alpha_b : a.alpha_t;
    case Scenario::state: return a.force_N;
    case Scenario::forward:
    case Scenario::series: return a.theta_deg;
  }
  return a.theta_deg;
}

nlohmann::json answer_to_json(const Answer& a) {
  nlohmann::json j;
  j["scenario"] = scenario_name(a.scenario);
  j["method"] = a.method;
  j["moment"] = moment_mode_name(a.moment);
  if (a.t) j["t"] = *a.t;
  if (a.muscle) {
    j["muscle"] = muscle_name(*a.muscle);
    j["alpha"] = solved_value(a);
  }
  j["theta_deg"] = a.theta_deg;
  j["alpha_b"] = a.alpha_b;
  j["alpha_t"] = a.alpha_t;
  j["force_N"] = a.force_N;
  j["moment_Nmm"] = a.moment_Nmm;
  const bool inverse = a.scenario == Scenario::inverse;
  j[inverse ? "dM_dalpha_Nmm" : (a.scenario == Scenario::state ? "dM_dF_mm" : "dM_dtheta_Nmm_per_deg")] = a.slope;
  j["iterations"] = a.iterations;
  j["converged"] = a.converged;
  j["trusted"] = a.trusted;
  j["source"] = a.source;
  j["fe_solves"] = a.fe_solves;
  j["wall_s"] = a.wall_s;
  if (a.prediction) {
    const Prediction& p = *a.prediction;
    j["prediction"] = {{"converged", p.converged}};
    if (p.converged)
      j["prediction"].update({{solved_key(a), p.value}, {"slope", p.slope}, {"iterations", p.iterations},
                              {"trusted", p.trusted}, {"wall_s", p.wall_s}});
  }
  j["biceps_force_N"] = a.biceps_force_N;
  j["triceps_force_N"] = a.triceps_force_N;
  j["muscle_moments_Nmm"] = {{"biceps", a.biceps_moment_Nmm}, {"triceps", a.triceps_moment_Nmm}};
  j["lever_arms_mm"] = {{"biceps", a.biceps_lever_mm}, {"triceps", a.triceps_lever_mm}, {"force", a.force_lever_mm}};
  j["error_estimate"] = a.error_estimate;
  j["error_estimate_moment_Nmm"] = a.error_estimate_moment_Nmm;
  if (!a.history.empty()) {
    nlohmann::json h = nlohmann::json::array();
    for (const auto& r : a.history)
      h.push_back({{"i", r.i},
                   {solved_key(a), r.x},
                   {"triceps_force_N", r.triceps_force_N},
                   {"biceps_force_N", r.biceps_force_N},
                   {"moment_Nmm", r.moment_Nmm},
                   {"slope", r.slope}});
    j["history"] = h;
  }
  if (a.method == method_name(Method::interp)) {
    nlohmann::json roots = nlohmann::json::array();
    for (const auto& r : a.roots) {
      nlohmann::json o = {{solved_key(a), r.x},
                {"moment_Nmm", r.moment_Nmm},
                {"slope", r.slope},
                {"trusted", r.trusted}};
      if (!inverse) o["stable"] = r.stable;
      roots.push_back(o);
    }
    j["roots"] = roots;
  }
  return j;
}

}  // namespace elbow::eq
