#pragma once
// The request fields of the lookup service: one table (query_fields.cpp, kFields) says, for
// every key, its JSON type, where it may appear, where it is required, its range and what it
// sets. The keys are those of `elbow solve`'s options in snake_case and of its --json answer
// (docs/service.md). Adding an engine option is one line of that table.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "equilibrium/engine.hpp"
#include "common/errors.hpp"

namespace elbow::service {

// Bad input that names the offending field ("[2].alpha_b", "steps[0].t"; empty: the body).
class FieldError : public InputError {
 public:
  FieldError(std::string field, const std::string& message)
      : InputError(field.empty() ? message : field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// Where a key may appear: the body of a solve endpoint, a series step, or a GET's query string.
enum Scope : unsigned {
  kForward = 1u << 0,
  kInverse = 1u << 1,
  kState = 1u << 2,
  kSeries = 1u << 3,
  kStep = 1u << 4,
  kForces = 1u << 5,
  kSurface = 1u << 6,
};
Scope scope_of(eq::Scenario scenario);

// Every value one object (or query string) can carry, before a scenario assembles its query.
struct QueryValues {
  std::optional<double> alpha_b, alpha_t, force_N, theta_deg, t;
  std::optional<std::string> muscle, table, field;
  std::vector<QueryValues> steps;
  eq::SolveOptions options;
  bool live = false;              // whole equilibrium on live FE, the table as predictor (--live)
  bool no_live_fallback = false;  // never solve FE: an untrusted answer is a 422
};

// One solve endpoint's query, ready for app::SolveBackend.
struct SolveQuery {
  eq::Scenario scenario = eq::Scenario::forward;
  eq::ForwardQuery forward;
  eq::InverseQuery inverse;
  eq::StateQuery state;
  std::vector<eq::SeriesStep> steps;
  eq::SolveOptions options;
  bool live = false, no_live_fallback = false;
  std::string table;  // table id; empty: the first table
};

// Parses a solve endpoint's body: one query object or an array of them (*was_array says which).
// Throws FieldError naming the field (prefixed by "[i]." inside an array) for malformed JSON,
// a missing, unknown or mistyped key, a non-finite number or a value out of range.
std::vector<SolveQuery> parse_solve_body(eq::Scenario scenario, const std::string& body, bool* was_array);

// One key and scalar value of a flat query object, as the streaming reader (body_reader.hpp)
// found them; value holds what nlohmann would have parsed there.
struct FlatField {
  std::string_view key;
  nlohmann::json value;
};

// The query of one flat object of a solve endpoint's body, through the same table and checks
// as parse_solve_body; nullopt wherever those would refuse it (or a key is given twice), so
// that parse_solve_body can name the error.
std::optional<SolveQuery> assemble_flat(eq::Scenario scenario, const FlatField* fields, std::size_t n);

// Parses a GET's query string (every value a string) for kForces or kSurface.
QueryValues parse_query_string(Scope scope, const std::vector<std::pair<std::string, std::string>>& params);

// Every key allowed in a scope, in the table's order (for documents and error messages).
std::vector<std::string> keys_of(Scope scope);

}  // namespace elbow::service
