#pragma once
// The fast path of a solve endpoint's body: a streaming reader for one flat query object or
// an array of them (scalar values only: numbers, true/false, strings without escapes), with
// no DOM. Every key goes through the field table of query_fields.hpp (assemble_flat), so the
// keys, types and ranges are the DOM path's. It answers only what it is sure of: anything
// else (a syntax error, a bad field, a key given twice, an escape, a nested value, a number
// beyond double) makes it return nullopt, and the caller's DOM path (parse_solve_body) parses
// the body and names the error, so errors are exactly the documented ones.
#include <optional>
#include <string_view>
#include <vector>

#include "service/query_fields.hpp"

namespace elbow::service {

// The queries of body, or nullopt (see above); *was_array says whether the body was an array.
std::optional<std::vector<SolveQuery>> read_flat_body(eq::Scenario scenario, std::string_view body, bool* was_array);

}  // namespace elbow::service
