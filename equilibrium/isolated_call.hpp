#pragma once
// Runs a piece of work in a forked child process and hands back the bytes it produced, so
// that a crash or a hang inside a library (libhdf5 on a damaged file) ends the child, not the
// program. The child has no core file and its stderr goes to /dev/null; it must not need
// locks that another thread of the parent may hold at the fork.
#include <chrono>
#include <functional>
#include <string>

namespace elbow::eq {

enum class IsolatedStatus { finished, failed, timed_out };

struct IsolatedResult {
  IsolatedStatus status = IsolatedStatus::failed;
  std::string bytes;  // what work() returned (status finished)
};

// status failed: the child crashed, threw, or could not be started (errno-level failures of
// pipe/fork throw InputError naming what); timed_out: it was killed after timeout.
IsolatedResult call_isolated(const std::function<std::string()>& work, std::chrono::milliseconds timeout);

}  // namespace elbow::eq
