// The live FE pool's limits, in process with jobs that stand in for FE solves: a job that
// overruns its caller's time limit gets a replacement worker, so the next query is served at
// once; at most `workers` overrunning jobs are replaced; a full pool refuses at once.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "service/live_pool.hpp"

namespace elbow::service {
namespace {

using namespace std::chrono_literals;

// A job that runs until released: an FE solve that takes longer than the caller waits.
struct Gate {
  std::atomic<bool> open{false};
  std::atomic<int> entered{0};
  LivePool::Job job() {
    return [this](LiveWorker&) {
      ++entered;
      while (!open) std::this_thread::sleep_for(1ms);
    };
  }
};

TEST(LivePool, AnOverrunningJobHandsItsPlaceToAFreshWorker) {
  Gate gate;
  LivePool pool(1, 0, 100ms);
  EXPECT_EQ(pool.run(gate.job()), LivePool::Outcome::timed_out);
  EXPECT_EQ(gate.entered, 1);
  EXPECT_EQ(pool.overrunning(), 1);
  // The stuck job still runs, yet the next query is answered by the replacement.
  std::atomic<int> ran{0};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(pool.run([&](LiveWorker&) { ++ran; }), LivePool::Outcome::done);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 100ms);
  EXPECT_EQ(ran, 1);
  gate.open = true;
  for (int i = 0; i < 1000 && pool.overrunning() > 0; ++i) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(pool.overrunning(), 0);  // the old thread left when its job ended
  // And the pool goes on: one worker, as configured.
  EXPECT_EQ(pool.run([&](LiveWorker&) { ++ran; }), LivePool::Outcome::done);
  EXPECT_EQ(ran, 2);
}

TEST(LivePool, AtMostWorkersOverrunningJobsAreReplaced) {
  Gate gate;
  LivePool pool(1, 0, 50ms);
  EXPECT_EQ(pool.run(gate.job()), LivePool::Outcome::timed_out);  // replaced
  EXPECT_EQ(pool.run(gate.job()), LivePool::Outcome::timed_out);  // its replacement is stuck too: kept
  EXPECT_EQ(pool.overrunning(), 1);
  EXPECT_EQ(gate.entered, 2);
  EXPECT_EQ(pool.run([](LiveWorker&) {}), LivePool::Outcome::queue_full);  // no worker free, no queue
  gate.open = true;
  for (int i = 0; i < 1000 && pool.overrunning() > 0; ++i) std::this_thread::sleep_for(1ms);
  LivePool::Outcome later = LivePool::Outcome::queue_full;  // until the kept worker is back
  for (int i = 0; i < 1000 && later == LivePool::Outcome::queue_full; ++i) {
    later = pool.run([](LiveWorker&) {});
    if (later == LivePool::Outcome::queue_full) std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(later, LivePool::Outcome::done);
}

int threads_of_this_process() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

TEST(LivePool, RepeatedOverrunsDoNotPileUpThreads) {
  LivePool pool(1, 0, 5ms);
  const int before = threads_of_this_process();
  for (int k = 0; k < 50; ++k) {
    Gate gate;
    EXPECT_EQ(pool.run(gate.job()), LivePool::Outcome::timed_out);
    gate.open = true;
    for (int i = 0; i < 1000 && pool.overrunning() > 0; ++i) std::this_thread::sleep_for(1ms);
    ASSERT_EQ(pool.overrunning(), 0);
  }
  EXPECT_EQ(pool.run([](LiveWorker&) {}), LivePool::Outcome::done);
  EXPECT_LE(threads_of_this_process(), before + 1);  // the replacement, and the last one not yet joined
}

}  // namespace
}  // namespace elbow::service
