#include "tabulate/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace elbow::model {
namespace {

// A terminal redraw is cheap; a log line every few seconds keeps batch logs short.
constexpr double kTerminalPeriod_s = 0.25;
constexpr double kLogPeriod_s = 10.0;

std::string clock_text(double s) {
  if (!(s >= 0.0) || s > 1e7) return "--:--";
  const long t = long(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
  return buf;
}

}  // namespace

Progress::Progress(std::size_t total_points, std::size_t already_done, std::size_t already_non_converged, bool quiet)
    : total_(total_points),
      done_(already_done),
      restored_(already_done),
      non_converged_(already_non_converged),
      quiet_(quiet),
      terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

double Progress::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::add(std::size_t points, std::size_t non_converged) {
  done_ += points;
  non_converged_ += non_converged;
}

void Progress::tick() {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (since < (terminal_ ? kTerminalPeriod_s : kLogPeriod_s)) return;
  last_draw_ = now;
  draw(false);
}

void Progress::draw(bool final) {
  const double t = wall_s();
  const double rate = t > 0 ? double(done_ - restored_) / t : 0.0;
  const double eta = rate > 0 ? double(total_ - done_) / rate : -1.0;
  const double share = total_ ? double(done_) / double(total_) : 1.0;
  if (terminal_) {
    constexpr int width = 30;
    const int filled = int(share * width);
    std::string bar(std::size_t(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r[%s] %zu/%zu points  %.2f points/s  ETA %s  non-converged %zu\033[K%s", bar.c_str(), done_,
                 total_, rate, clock_text(eta).c_str(), non_converged_, final ? "\n" : "");
  } else if (!final) {
    std::fprintf(stderr, "tabulate: %zu/%zu points (%.0f%%), %.2f points/s, ETA %s, non-converged %zu\n", done_, total_,
                 100.0 * share, rate, clock_text(eta).c_str(), non_converged_);
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& note) {
  if (quiet_) return;
  if (terminal_) draw(true);
  std::fprintf(stderr, "tabulate: %zu points (%zu from the checkpoint), %zu non-converged, wall time %.1f s%s%s\n",
               done_, restored_, non_converged_, wall_s(), note.empty() ? "" : "; ", note.c_str());
  std::fflush(stderr);
}

}  // namespace elbow::model
