#pragma once
// The bounded pool of live FE models behind the lookup service (docs/service.md, "Live FE"):
// a fixed number of workers, each owning its own models (their warm state, and the live
// source's cache, persist between the jobs it runs), and a bounded queue. A caller waits at
// most the time limit; a full queue refuses at once. Table-only queries never come here.
//
// A job still running when its caller gives up keeps its thread to the end (an FE solve
// cannot be interrupted), but not its place: a fresh worker (cold models) takes over, so the
// pool keeps serving at full strength, and the old thread leaves when its job ends. At most
// `workers` such overrunning jobs are replaced at a time (the CPU they take is bounded);
// beyond that a stuck job holds its worker until it ends.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "apps/force_setup.hpp"
#include "apps/solve_backend.hpp"

namespace elbow::service {

// One worker's FE models; used only by its own thread.
class LiveWorker {
 public:
  // The backend for a table: with live-FE fallback, or (live) the table-predicted live solve.
  // Built on first use and rebuilt when the table was reloaded (a new setup).
  const app::SolveBackend& backend(const std::shared_ptr<const app::ForceSetup>& setup, bool live);

 private:
  std::shared_ptr<const app::ForceSetup> setup_;
  std::unique_ptr<app::SolveBackend> fallback_, live_;
};

class LivePool {
 public:
  using Job = std::function<void(LiveWorker&)>;
  enum class Outcome { done, queue_full, timed_out };

  // queue: jobs that may wait for a free worker beyond the running ones.
  LivePool(int workers, int queue, std::chrono::milliseconds time_limit);
  ~LivePool();  // finishes the running jobs, drops the waiting ones
  LivePool(const LivePool&) = delete;
  LivePool& operator=(const LivePool&) = delete;

  // Runs job on a worker and waits for it, at most the time limit. The job must own what it
  // writes (a timed-out job still runs to its end, and its result is dropped).
  Outcome run(Job job);
  std::chrono::milliseconds time_limit() const { return time_limit_; }
  // Jobs that overran their caller's limit and were handed a replacement worker, still running.
  int overrunning() const;

 private:
  struct Ticket;
  struct Task {
    Job job;
    std::shared_ptr<Ticket> ticket;
  };
  void work();
  void give_up(const std::shared_ptr<Ticket>& ticket);  // its caller timed out; under mutex_
  void replace_worker_of(Ticket& ticket);               // under mutex_
  void start_worker();                      // under mutex_

  int workers_;
  std::size_t capacity_;  // running + waiting
  std::chrono::milliseconds time_limit_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> waiting_;
  std::size_t running_ = 0;  // jobs on the workers that count, overrunning ones not
  int overrunning_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
  std::vector<std::thread::id> exited_;  // threads of overrunning jobs that have ended, to join
  // Ended threads taken out of threads_, joined by a caller once it has let go of mutex_: a
  // thread's way out (its FE models freed) must not hold up every other request.
  std::vector<std::thread> ended_;
};

}  // namespace elbow::service
