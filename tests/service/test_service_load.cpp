// A bounded load test on loopback: 2 clients × 10⁵ keep-alive POST /v1/forward requests,
// zero errors, and the server's resident memory flat (≤ 5 MB growth after a warm-up).
// Throughput is measured by tests/bench/bench_service.cpp, not here.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "server_process.hpp"
#include "service_fixtures.hpp"

using elbow::service::HttpClient;
using namespace elbow::service_test;

TEST(ServiceLoad, TwoClientsTimesTenToTheFiveRequestsNoErrorsFlatMemory) {
  ServerProcess server({"--table", paper_table("load.h5"), "--threads", "4"});
  constexpr int kClients = 2, kRequests = 100000, kWarmup = 10000;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(150);  // a bound, not a target
  std::atomic<int> errors{0}, warm{0};
  std::atomic<long> rss_warm_kB{-1};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c)
    clients.emplace_back([&, c] {
      HttpClient client("127.0.0.1", server.port());
      // Each client its own force, so the answers can be told apart and checked.
      const std::string body = R"({"alpha_b":0.8858,"alpha_t":0.29,"force_N":)" + std::to_string(40 + 4 * c) + "}";
      std::string first;
      for (int i = 0; i < kRequests && std::chrono::steady_clock::now() < deadline; ++i) {
        try {
          const auto r = client.post("/v1/forward", body);
          const std::size_t at = r.body.find("\"theta_deg\":");
          const std::string theta = at == std::string::npos ? "" : r.body.substr(at, 30);
          if (first.empty()) first = theta;
          if (r.status != 200 || theta.empty() || theta != first) ++errors;
        } catch (const std::exception&) {
          ++errors;
        }
        if (i == kWarmup && ++warm == kClients) rss_warm_kB = server.rss_kB();
      }
      if (std::chrono::steady_clock::now() >= deadline) ++errors;
    });
  for (auto& t : clients) t.join();
  const long rss_end_kB = server.rss_kB();
  EXPECT_EQ(errors, 0);
  ASSERT_GT(rss_warm_kB, 0);
  EXPECT_LE(rss_end_kB - rss_warm_kB, 5 * 1024) << "RSS " << rss_warm_kB << " kB after the warm-up, " << rss_end_kB
                                                 << " kB at the end";
  std::printf("server RSS: %ld kB after %d requests per client, %ld kB after %d\n", rss_warm_kB.load(), kWarmup,
              rss_end_kB, kRequests);
}
