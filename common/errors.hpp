#pragma once
// Error classes shared by every layer. The CLI maps them to exit codes:
// InputError -> 2 (bad input), NotConverged -> 3 (a solve that did not converge or an
// answer that cannot be trusted). Messages are one line and name the offending item.
#include <stdexcept>
#include <string>

namespace elbow {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct NotConverged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace elbow
