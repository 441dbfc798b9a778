// call_isolated: a crash, a hang or an exception in the child is a status, never the end of
// the calling process.
#include <gtest/gtest.h>

#include <csignal>
#include <stdexcept>
#include <thread>

#include "equilibrium/isolated_call.hpp"

namespace elbow::eq {
namespace {

using namespace std::chrono_literals;

TEST(IsolatedCall, ReturnsTheChildsBytes) {
  const IsolatedResult r = call_isolated([] { return std::string("abc\0def", 7); }, 5000ms);
  EXPECT_EQ(r.status, IsolatedStatus::finished);
  EXPECT_EQ(r.bytes, std::string("abc\0def", 7));
  const std::string big(1 << 20, 'x');  // more than a pipe holds at once
  EXPECT_EQ(call_isolated([&] { return big; }, 5000ms).bytes, big);
}

TEST(IsolatedCall, ACrashOrAnExceptionIsAFailure) {
  const IsolatedResult crash = call_isolated(
      [] {
        std::raise(SIGSEGV);
        return std::string("never");
      },
      5000ms);
  EXPECT_EQ(crash.status, IsolatedStatus::failed);
  EXPECT_TRUE(crash.bytes.empty());
  const IsolatedResult thrown = call_isolated([]() -> std::string { throw std::runtime_error("x"); }, 5000ms);
  EXPECT_EQ(thrown.status, IsolatedStatus::failed);
}

TEST(IsolatedCall, AHangIsKilledAtTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const IsolatedResult r = call_isolated(
      [] {
        std::this_thread::sleep_for(60s);
        return std::string("late");
      },
      200ms);
  EXPECT_EQ(r.status, IsolatedStatus::timed_out);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 30s);
}

}  // namespace
}  // namespace elbow::eq
