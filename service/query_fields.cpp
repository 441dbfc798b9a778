#include "service/query_fields.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace elbow::service {
namespace {

using nlohmann::json;

enum class Kind { number, integer, boolean, string, steps };

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr unsigned kSolve = kForward | kInverse | kState | kSeries;
constexpr unsigned kStart = kForward | kInverse | kSeries;  // where the CLI takes --theta0/--theta1/--alpha1

struct Field {
  const char* key;
  Kind kind;
  unsigned allowed;   // Scope bits
  unsigned required;  // Scope bits (inverse's activations: see assemble_inverse)
  double lo, hi;      // numbers: the closed range accepted
  void (*apply)(QueryValues& v, const json& j);
};

// Each key once: its type, scopes, range (docs/model.md §1: θ ∈ [10°, 150°], α ∈ [0, 1]) and target.
const Field kFields[] = {
    {"alpha_b", Kind::number, kForward | kInverse | kState | kStep | kForces, kForward | kState | kStep | kForces, 0, 1,
     [](QueryValues& v, const json& j) { v.alpha_b = j.get<double>(); }},
    {"alpha_t", Kind::number, kForward | kInverse | kState | kStep | kForces, kForward | kState | kStep | kForces, 0, 1,
     [](QueryValues& v, const json& j) { v.alpha_t = j.get<double>(); }},
    {"force_N", Kind::number, kForward | kInverse | kStep | kForces, kForward | kInverse | kStep, -kInf, kInf,
     [](QueryValues& v, const json& j) { v.force_N = j.get<double>(); }},
    {"theta_deg", Kind::number, kInverse | kState | kForces, kInverse | kState | kForces, kThetaMin_deg,
     kThetaMax_deg, [](QueryValues& v, const json& j) { v.theta_deg = j.get<double>(); }},
    {"muscle", Kind::string, kInverse | kSurface, kInverse | kSurface, 0, 0,
     [](QueryValues& v, const json& j) { v.muscle = j.get<std::string>(); }},
    {"t", Kind::number, kStep, kStep, -kInf, kInf, [](QueryValues& v, const json& j) { v.t = j.get<double>(); }},
    {"steps", Kind::steps, kSeries, kSeries, 0, 0, nullptr},
    {"field", Kind::string, kSurface, 0, 0, 0, [](QueryValues& v, const json& j) { v.field = j.get<std::string>(); }},
    {"table", Kind::string, kSolve | kForces | kSurface, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.table = j.get<std::string>(); }},
    {"method", Kind::string, kSolve, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.options.method = eq::parse_method(j.get<std::string>()); }},
    {"tol", Kind::number, kSolve, 0, 0, kInf, [](QueryValues& v, const json& j) { v.options.tol_Nmm = j.get<double>(); }},
    {"theta0", Kind::number, kStart, 0, kThetaMin_deg, kThetaMax_deg,
     [](QueryValues& v, const json& j) { v.options.theta0_deg = j.get<double>(); }},
    {"theta1", Kind::number, kStart, 0, kThetaMin_deg, kThetaMax_deg,
     [](QueryValues& v, const json& j) { v.options.theta1_deg = j.get<double>(); }},
    {"alpha1", Kind::number, kStart, 0, 0, 1, [](QueryValues& v, const json& j) { v.options.alpha1 = j.get<double>(); }},
    {"moment", Kind::string, kSolve, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.options.moment = eq::parse_moment_mode(j.get<std::string>()); }},
    {"max_iterations", Kind::integer, kSolve, 0, 1, 1e6,
     [](QueryValues& v, const json& j) { v.options.max_iterations = j.get<int>(); }},
    {"history", Kind::boolean, kSolve, 0, 0, 0, [](QueryValues& v, const json& j) { v.options.history = j.get<bool>(); }},
    {"allow_untrusted", Kind::boolean, kSolve, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.options.allow_untrusted = j.get<bool>(); }},
    {"beyond_grid", Kind::boolean, kSolve, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.options.beyond_grid = j.get<bool>(); }},
    {"live", Kind::boolean, kSolve, 0, 0, 0, [](QueryValues& v, const json& j) { v.live = j.get<bool>(); }},
    {"no_live_fallback", Kind::boolean, kSolve, 0, 0, 0,
     [](QueryValues& v, const json& j) { v.no_live_fallback = j.get<bool>(); }},
};

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::number: return "a number";
    case Kind::integer: return "an integer";
    case Kind::boolean: return "true or false";
    case Kind::string: return "a string";
    case Kind::steps: return "an array of step objects";
  }
  return "?";
}

// One bit per field in assemble_flat's record of the keys seen.
constexpr std::size_t kFieldCount = sizeof kFields / sizeof kFields[0];
static_assert(kFieldCount <= 32);

const Field* find_field(std::string_view key) {
  for (const Field& f : kFields)
    if (key == f.key) return &f;
  return nullptr;
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

bool has_kind(const json& j, Kind k) {
  switch (k) {
    case Kind::number: return j.is_number();
    case Kind::integer: return j.is_number_integer();
    case Kind::boolean: return j.is_boolean();
    case Kind::string: return j.is_string();
    case Kind::steps: return j.is_array();
  }
  return false;
}

std::string scope_label(Scope scope) {
  switch (scope) {
    case kForward: return "POST /v1/forward";
    case kInverse: return "POST /v1/inverse";
    case kState: return "POST /v1/state";
    case kSeries: return "POST /v1/series";
    case kStep: return "a series step";
    case kForces: return "GET /v1/forces";
    case kSurface: return "GET /v1/surface";
  }
  return "?";
}

void check_value(const Field& f, const json& j, const std::string& name) {
  if (!has_kind(j, f.kind)) throw FieldError(name, std::string("expected ") + kind_name(f.kind) + ", got " + j.dump());
  if (f.kind != Kind::number && f.kind != Kind::integer) return;
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw FieldError(name, "is not a finite number");
  if (x < f.lo || x > f.hi) throw FieldError(name, fmt(x) + " is outside [" + fmt(f.lo) + ", " + fmt(f.hi) + "]");
}

void parse_steps(const json& array, QueryValues& v, const std::string& prefix);

// Applies every key of one object for a scope; prefix names the object in messages.
QueryValues parse_object(const json& obj, Scope scope, const std::string& prefix) {
  if (!obj.is_object()) throw FieldError(prefix, "expected a query object, got " + obj.dump().substr(0, 40));
  QueryValues v;
  for (const auto& [key, value] : obj.items()) {
    const Field* f = find_field(key);
    if (!f || !(f->allowed & scope)) throw FieldError(prefix + key, "unknown field for " + scope_label(scope));
    check_value(*f, value, prefix + key);
    try {
      if (f->kind == Kind::steps)
        parse_steps(value, v, prefix + key);
      else
        f->apply(v, value);
    } catch (const FieldError&) {
      throw;
    } catch (const InputError& e) {  // a value the engine's parser refuses (method, ...)
      throw FieldError(prefix + key, e.what());
    }
  }
  for (const Field& f : kFields)
    if ((f.required & scope) && !obj.contains(f.key)) throw FieldError(prefix + f.key, "missing");
  return v;
}

void parse_steps(const json& array, QueryValues& v, const std::string& prefix) {
  if (array.empty()) throw FieldError(prefix, "a series needs at least one step");
  for (std::size_t i = 0; i < array.size(); ++i)
    v.steps.push_back(parse_object(array[i], kStep, prefix + "[" + std::to_string(i) + "]."));
}

// The solved muscle's own activation is the unknown: a value for it would be silently ignored.
void assemble_inverse(const QueryValues& v, SolveQuery& q, const std::string& prefix) {
  try {
    q.inverse.muscle = eq::parse_muscle(*v.muscle);
  } catch (const InputError& e) {
    throw FieldError(prefix + "muscle", e.what());
  }
  const bool biceps = q.inverse.muscle == eq::Muscle::biceps;
  const char* solved = biceps ? "alpha_b" : "alpha_t";
  const char* given = biceps ? "alpha_t" : "alpha_b";
  if (biceps ? v.alpha_b.has_value() : v.alpha_t.has_value())
    throw FieldError(prefix + solved, std::string("is what muscle ") + *v.muscle + " solves for; give " + given +
                                          " (and alpha1 for the start)");
  const auto& other = biceps ? v.alpha_t : v.alpha_b;
  if (!other) throw FieldError(prefix + given, "missing");
  q.inverse.theta_deg = *v.theta_deg;
  q.inverse.alpha_other = *other;
  q.inverse.force_N = *v.force_N;
}

SolveQuery assemble(eq::Scenario scenario, const QueryValues& v, const std::string& prefix) {
  SolveQuery q;
  q.scenario = scenario;
  q.options = v.options;
  q.live = v.live;
  q.no_live_fallback = v.no_live_fallback;
  q.table = v.table.value_or("");
  if (q.live && q.no_live_fallback) throw FieldError(prefix + "live", "excludes no_live_fallback");
  switch (scenario) {
    case eq::Scenario::forward: q.forward = {*v.alpha_b, *v.alpha_t, *v.force_N}; break;
    case eq::Scenario::inverse: assemble_inverse(v, q, prefix); break;
    case eq::Scenario::state: q.state = {*v.theta_deg, *v.alpha_b, *v.alpha_t}; break;
    case eq::Scenario::series:
      for (const QueryValues& s : v.steps) q.steps.push_back({*s.t, *s.alpha_b, *s.alpha_t, *s.force_N});
      break;
  }
  return q;
}

// A query-string value as the JSON value its field's kind expects; numbers must be whole strings.
json from_text(const Field& f, const std::string& text, const std::string& name) {
  if (f.kind == Kind::string) return text;
  if (f.kind == Kind::boolean) {
    if (text == "true" || text == "false") return text == "true";
    throw FieldError(name, "expected true or false, got \"" + text + "\"");
  }
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw FieldError(name, std::string("expected ") + kind_name(f.kind) + ", got \"" + text + "\"");
  if (!std::isfinite(x)) throw FieldError(name, "is not a finite number");
  return x;
}

}  // namespace

Scope scope_of(eq::Scenario scenario) {
  switch (scenario) {
    case eq::Scenario::forward: return kForward;
    case eq::Scenario::inverse: return kInverse;
    case eq::Scenario::state: return kState;
    case eq::Scenario::series: return kSeries;
  }
  return kForward;
}

std::vector<SolveQuery> parse_solve_body(eq::Scenario scenario, const std::string& body, bool* was_array) {
  json j;
  try {
    j = json::parse(body);
  } catch (const json::exception& e) {  // a syntax error, or a number beyond double (1e999)
    throw FieldError("", std::string("malformed JSON body: ") + e.what());
  }
  const Scope scope = scope_of(scenario);
  std::vector<SolveQuery> out;
  *was_array = j.is_array();
  if (!j.is_array()) {
    out.push_back(assemble(scenario, parse_object(j, scope, ""), ""));
    return out;
  }
  if (j.empty()) throw FieldError("", "an empty array has no query to answer");
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string prefix = "[" + std::to_string(i) + "].";
    out.push_back(assemble(scenario, parse_object(j[i], scope, prefix), prefix));
  }
  return out;
}

std::optional<SolveQuery> assemble_flat(eq::Scenario scenario, const FlatField* fields, std::size_t n) {
  const Scope scope = scope_of(scenario);
  QueryValues v;
  std::uint32_t seen = 0;
  try {
    for (std::size_t i = 0; i < n; ++i) {
      const Field* f = find_field(fields[i].key);
      if (!f || !(f->allowed & scope) || f->kind == Kind::steps) return std::nullopt;
      const std::uint32_t bit = std::uint32_t(1) << (f - kFields);
      if (seen & bit) return std::nullopt;  // nlohmann keeps the last; the DOM path decides
      seen |= bit;
      check_value(*f, fields[i].value, "");
      f->apply(v, fields[i].value);
    }
    for (std::size_t k = 0; k < kFieldCount; ++k)
      if ((kFields[k].required & scope) && !(seen & (std::uint32_t(1) << k))) return std::nullopt;
    return assemble(scenario, v, "");
  } catch (const InputError&) {
    return std::nullopt;
  }
}

QueryValues parse_query_string(Scope scope, const std::vector<std::pair<std::string, std::string>>& params) {
  json obj = json::object();
  for (const auto& [key, text] : params) {
    const Field* f = find_field(key);
    if (!f || !(f->allowed & scope)) throw FieldError(key, "unknown parameter for " + scope_label(scope));
    if (obj.contains(key)) throw FieldError(key, "given more than once");
    obj[key] = from_text(*f, text, key);
  }
  return parse_object(obj, scope, "");
}

std::vector<std::string> keys_of(Scope scope) {
  std::vector<std::string> keys;
  for (const Field& f : kFields)
    if (f.allowed & scope) keys.emplace_back(f.key);
  return keys;
}

}  // namespace elbow::service
