#pragma once
// The shipped model file's text, for tests that edit a copy of it.
#include <fstream>
#include <sstream>
#include <string>

#include "common/errors.hpp"
#include "model/model_config.hpp"
#include "model/validate_model.hpp"

namespace elbow::model::testing {

inline std::string default_text() {
  std::ifstream in(default_model_path());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The one-line error parsing a model text gives ("" if it parses).
inline std::string parse_error(const std::string& text) {
  try {
    parse_model_config(text, "test.toml");
  } catch (const elbow::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace elbow::model::testing
