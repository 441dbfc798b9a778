#include "service/live_pool.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>

namespace elbow::service {

struct LivePool::Ticket {
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  bool abandoned = false;
  // Under the pool's mutex: a worker took the job / finished it; its worker was replaced.
  bool started = false, ran = false, replaced = false;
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
    : workers_(workers), capacity_(static_cast<std::size_t>(workers + queue)), time_limit_(time_limit) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (int i = 0; i < workers; ++i) start_worker();
}

int LivePool::overrunning() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return overrunning_;
}

void LivePool::start_worker() {
  // The threads of ended overrunning jobs leave threads_ here, so they do not pile up; run()
  // joins them outside the lock.
  for (auto it = threads_.begin(); it != threads_.end();) {
    const auto gone = std::find(exited_.begin(), exited_.end(), it->get_id());
    if (gone == exited_.end()) {
      ++it;
      continue;
    }
    exited_.erase(gone);
    ended_.push_back(std::move(*it));  // it has left work() and takes no lock on its way out
    it = threads_.erase(it);
  }
  threads_.emplace_back([this] { work(); });
}

void LivePool::give_up(const std::shared_ptr<Ticket>& ticket) {
  if (!ticket->started) {  // still waiting: it leaves the queue now, not when a worker reaches it
    waiting_.erase(std::remove_if(waiting_.begin(), waiting_.end(), [&](const Task& t) { return t.ticket == ticket; }),
                   waiting_.end());
    return;
  }
  replace_worker_of(*ticket);
}

void LivePool::replace_worker_of(Ticket& ticket) {
  if (ticket.ran || stopping_ || overrunning_ >= workers_) return;
  ticket.replaced = true;
  ++overrunning_;
  --running_;
  start_worker();
}

LivePool::~LivePool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    waiting_.clear();
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
  for (auto& t : ended_) t.join();
}

LivePool::Outcome LivePool::run(Job job) {
  auto ticket = std::make_shared<Ticket>();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (threads_.empty() || running_ + waiting_.size() >= capacity_) return Outcome::queue_full;
    waiting_.push_back({std::move(job), ticket});
  }
  wake_.notify_one();
  {
    std::unique_lock<std::mutex> lock(ticket->mutex);
    if (ticket->finished.wait_for(lock, time_limit_, [&] { return ticket->done; })) return Outcome::done;
    ticket->abandoned = true;
  }
  std::vector<std::thread> ended;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    give_up(ticket);
    ended.swap(ended_);
  }
  for (auto& t : ended) t.join();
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
      task.ticket->started = true;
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
    bool leave = false;
    {
      // Free before the caller hears of it: its next query must find the worker free.
      const std::lock_guard<std::mutex> lock(mutex_);
      task.ticket->ran = true;
      leave = task.ticket->replaced;
      if (leave)
        --overrunning_;
      else
        --running_;
    }
    {
      const std::lock_guard<std::mutex> lock(task.ticket->mutex);
      task.ticket->done = true;
    }
    task.ticket->finished.notify_all();
    if (leave) {  // a replacement has this worker's place
      const std::lock_guard<std::mutex> lock(mutex_);
      exited_.push_back(std::this_thread::get_id());
      return;
    }
  }
}

}  // namespace elbow::service
