#include "service/live_pool.hpp"

#include <cstdio>
#include <exception>

namespace elbow::service {

struct LivePool::Ticket {
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  bool abandoned = false;
};

const app::SolveBackend& LiveWorker::backend(const std::shared_ptr<const app::ForceSetup>& setup, bool live) {
  if (setup != setup_) {
    fallback_.reset();
    live_.reset();
    setup_ = setup;
  }
  auto& slot = live ? live_ : fallback_;
  if (!slot) slot = std::make_unique<app::SolveBackend>(*setup, app::BackendChoice{live, false, false});
  return *slot;
}

LivePool::LivePool(int workers, int queue, std::chrono::milliseconds time_limit)
    : capacity_(static_cast<std::size_t>(workers + queue)), time_limit_(time_limit) {
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

LivePool::~LivePool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    waiting_.clear();
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

LivePool::Outcome LivePool::run(Job job) {
  auto ticket = std::make_shared<Ticket>();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (threads_.empty() || running_ + waiting_.size() >= capacity_) return Outcome::queue_full;
    waiting_.push_back({std::move(job), ticket});
  }
  wake_.notify_one();
  std::unique_lock<std::mutex> lock(ticket->mutex);
  if (ticket->finished.wait_for(lock, time_limit_, [&] { return ticket->done; })) return Outcome::done;
  ticket->abandoned = true;
  return Outcome::timed_out;
}

void LivePool::work() {
  LiveWorker worker;
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
      if (stopping_) return;
      task = std::move(waiting_.front());
      waiting_.pop_front();
      ++running_;
    }
    bool skip;
    {
      const std::lock_guard<std::mutex> lock(task.ticket->mutex);
      skip = task.ticket->abandoned;  // its caller gave up while it waited
    }
    if (!skip) {
      try {
        task.job(worker);
      } catch (const std::exception& e) {  // a job reports its own errors; this is a bug guard
        std::fprintf(stderr, "elbow serve: live FE job failed: %s\n", e.what());
      }
    }
    {
      // Free before the caller hears of it: its next query must find the worker free.
      const std::lock_guard<std::mutex> lock(mutex_);
      --running_;
    }
    {
      const std::lock_guard<std::mutex> lock(task.ticket->mutex);
      task.ticket->done = true;
    }
    task.ticket->finished.notify_all();
  }
}

}  // namespace elbow::service
