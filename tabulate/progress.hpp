#pragma once
// Progress of a tabulation on stderr: a one-line bar (points, rate, ETA) redrawn in place
// when stderr is a terminal; plain periodic lines otherwise, so logs of batch jobs stay
// readable; a summary at the end.
#include <chrono>
#include <cstddef>
#include <string>

namespace elbow::model {

class Progress {
 public:
  // total_points includes already_done (points restored from a checkpoint), which do not
  // count towards the rate.
  Progress(std::size_t total_points, std::size_t already_done, std::size_t already_non_converged, bool quiet);

  void add(std::size_t points, std::size_t non_converged);
  void tick();  // redraws if due
  // Final line: points, non-converged count, wall time (and a note, e.g. what was copied).
  void finish(const std::string& note);

  std::size_t non_converged() const { return non_converged_; }
  double wall_s() const;

 private:
  void draw(bool final);

  std::size_t total_, done_, restored_, non_converged_;
  bool quiet_, terminal_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace elbow::model
