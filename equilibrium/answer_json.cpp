#include "equilibrium/answer_json.hpp"

#include <vector>

namespace elbow::eq {
namespace {

using nlohmann::json;

void visit_prediction(const Answer& a, AnswerSink& s) {
  const Prediction& p = *a.prediction;
  s.begin("prediction", false);
  s.boolean("converged", p.converged);
  if (p.converged) {
    s.number(solved_key(a), p.value);
    s.number("slope", p.slope);
    s.integer("iterations", p.iterations);
    s.boolean("trusted", p.trusted);
    s.number("wall_s", p.wall_s);
  }
  s.end();
}

void visit_history(const Answer& a, AnswerSink& s) {
  s.begin("history", true);
  for (const auto& r : a.history) {
    s.begin(nullptr, false);
    s.integer("i", r.i);
    s.number(solved_key(a), r.x);
    s.number("triceps_force_N", r.triceps_force_N);
    s.number("biceps_force_N", r.biceps_force_N);
    s.number("moment_Nmm", r.moment_Nmm);
    s.number("slope", r.slope);
    s.end();
  }
  s.end();
}

void visit_roots(const Answer& a, AnswerSink& s) {
  s.begin("roots", true);
  for (const auto& r : a.roots) {
    s.begin(nullptr, false);
    s.number(solved_key(a), r.x);
    s.number("moment_Nmm", r.moment_Nmm);
    s.number("slope", r.slope);
    s.boolean("trusted", r.trusted);
    if (a.scenario != Scenario::inverse) s.boolean("stable", r.stable);
    s.end();
  }
  s.end();
}

// Builds the nlohmann DOM; a stack of the containers being filled.
class DomSink final : public AnswerSink {
 public:
  explicit DomSink(json& root) : root_(root) {}
  void number(const char* key, double x) override { put(key, x); }
  void integer(const char* key, long long x) override { put(key, x); }
  void boolean(const char* key, bool b) override { put(key, b); }
  void text(const char* key, std::string_view s) override { put(key, std::string(s)); }
  void begin(const char* key, bool array) override {
    json fresh = array ? json::array() : json::object();
    if (open_.empty()) {
      root_ = std::move(fresh);
      open_.push_back(&root_);
    } else if (key) {
      open_.push_back(&((*open_.back())[key] = std::move(fresh)));
    } else {
      open_.back()->push_back(std::move(fresh));
      open_.push_back(&open_.back()->back());
    }
  }
  void end() override { open_.pop_back(); }

 private:
  void put(const char* key, json v) {
    if (key)
      (*open_.back())[key] = std::move(v);
    else
      open_.back()->push_back(std::move(v));
  }
  json& root_;
  std::vector<json*> open_;
};

class TextSink final : public AnswerSink {
 public:
  explicit TextSink(JsonWriter& w) : w_(w) {}
  void number(const char* key, double x) override { at(key).number(x); }
  void integer(const char* key, long long x) override { at(key).integer(x); }
  void boolean(const char* key, bool b) override { at(key).boolean(b); }
  void text(const char* key, std::string_view s) override { at(key).string(s); }
  void begin(const char* key, bool array) override {
    JsonWriter& w = at(key);
    array ? w.begin_array() : w.begin_object();
    ++depth_;
    arrays_ = array ? arrays_ | (std::uint64_t(1) << depth_) : arrays_ & ~(std::uint64_t(1) << depth_);
  }
  void end() override {
    (arrays_ >> depth_) & 1 ? w_.end_array() : w_.end_object();
    --depth_;
  }

 private:
  JsonWriter& at(const char* key) { return key ? w_.key(key) : w_; }
  JsonWriter& w_;
  std::uint64_t arrays_ = 0;  // bit d: the container at depth d is an array
  int depth_ = 0;
};

}  // namespace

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

void visit_answer(const Answer& a, AnswerSink& s, std::string_view error) {
  s.begin(nullptr, false);
  s.text("scenario", scenario_name(a.scenario));
  s.text("method", a.method);
  s.text("moment", moment_mode_name(a.moment));
  if (a.t) s.number("t", *a.t);
  if (a.muscle) {
    s.text("muscle", muscle_name(*a.muscle));
    s.number("alpha", solved_value(a));
  }
  s.number("theta_deg", a.theta_deg);
  s.number("alpha_b", a.alpha_b);
  s.number("alpha_t", a.alpha_t);
  s.number("force_N", a.force_N);
  s.number("moment_Nmm", a.moment_Nmm);
  const char* slope_key = a.scenario == Scenario::inverse ? "dM_dalpha_Nmm"
                          : a.scenario == Scenario::state ? "dM_dF_mm"
                                                          : "dM_dtheta_Nmm_per_deg";
  s.number(slope_key, a.slope);
  s.integer("iterations", a.iterations);
  s.boolean("converged", a.converged);
  s.boolean("trusted", a.trusted);
  s.text("source", a.source);
  s.integer("fe_solves", a.fe_solves);
  s.number("wall_s", a.wall_s);
  if (a.prediction) visit_prediction(a, s);
  s.number("biceps_force_N", a.biceps_force_N);
  s.number("triceps_force_N", a.triceps_force_N);
  s.begin("muscle_moments_Nmm", false);
  s.number("biceps", a.biceps_moment_Nmm);
  s.number("triceps", a.triceps_moment_Nmm);
  s.end();
  s.begin("lever_arms_mm", false);
  s.number("biceps", a.biceps_lever_mm);
  s.number("triceps", a.triceps_lever_mm);
  s.number("force", a.force_lever_mm);
  s.end();
  s.number("error_estimate", a.error_estimate);
  s.number("error_estimate_moment_Nmm", a.error_estimate_moment_Nmm);
  if (!a.history.empty()) visit_history(a, s);
  if (a.method == method_name(Method::interp)) visit_roots(a, s);
  if (!error.empty()) s.text("error", error);
  s.end();
}

json answer_to_json(const Answer& a) {
  json j;
  DomSink sink(j);
  visit_answer(a, sink);
  return j;
}

void write_answer_json(const Answer& a, JsonWriter& w, std::string_view error) {
  TextSink sink(w);
  visit_answer(a, sink, error);
}

}  // namespace elbow::eq
