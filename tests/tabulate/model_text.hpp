#pragma once
// The shipped model file's text, for tests that edit a copy of it.
#include <fstream>
#include <sstream>
#include <string>

#include "tabulate/model_config.hpp"

namespace elbow::model::testing {

inline std::string default_text() {
  std::ifstream in(default_model_path());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace elbow::model::testing
