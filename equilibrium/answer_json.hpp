#pragma once
// One equilibrium answer as JSON: the keys and meanings of `elbow solve ... --json`, which the
// lookup service and the Python module answer with too (docs/equilibrium.md). visit_answer
// is the one list of those keys; the DOM (answer_to_json) and the text writer
// (write_answer_json, for batches) both walk it.
#include <string_view>

#include <nlohmann/json.hpp>

#include "equilibrium/engine.hpp"
#include "equilibrium/json_writer.hpp"

namespace elbow::eq {

// The key of the solved quantity (and of the history's x column): θ, the inverse's α, or F.
const char* solved_key(const Answer& a);
double solved_value(const Answer& a);

// Receives an answer's keys and values in order; key is null for an element of an array.
class AnswerSink {
 public:
  virtual ~AnswerSink() = default;
  virtual void number(const char* key, double x) = 0;
  virtual void integer(const char* key, long long x) = 0;
  virtual void boolean(const char* key, bool b) = 0;
  virtual void text(const char* key, std::string_view s) = 0;
  virtual void begin(const char* key, bool array) = 0;
  virtual void end() = 0;
};

// The answer as one object; error, when not empty, is its last key "error".
void visit_answer(const Answer& a, AnswerSink& sink, std::string_view error = {});

nlohmann::json answer_to_json(const Answer& a);
// The same keys and values as answer_to_json(a) (in visit order; numbers in shortest form).
void write_answer_json(const Answer& a, JsonWriter& w, std::string_view error = {});

}  // namespace elbow::eq
