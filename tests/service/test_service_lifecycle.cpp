// `elbow serve` over time: hot reload under load (POST /v1/reload and SIGHUP), a torn table
// refused while the old one keeps serving, SIGTERM draining the requests in flight, and the
// live FE pool (coarse model, the paper's table: every force there is live).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "server_process.hpp"
#include "service_fixtures.hpp"
#include "tests/coarse_model_text.hpp"

namespace {

using nlohmann::json;
using elbow::service::HttpClient;
using elbow::service::HttpResponse;
using namespace elbow::service_test;
using namespace std::chrono_literals;

const std::string kForward = R"({"alpha_b":0.8858,"alpha_t":0.29,"force_N":44})";

std::string sha_of(const HttpResponse& r) { return HttpClient::header(r, "Elbow-Model-Sha256"); }

// Writes a table over path the way a crashed or copying writer leaves it: the first half of
// a valid file, in place.
void write_torn(const std::string& path, const elbow::eq::ForceTable& t) {
  const std::string whole = scratch("whole.h5");
  elbow::eq::write_table(whole, t);
  const std::string bytes = slurp(whole);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size() / 2));
}

}  // namespace

TEST(ServiceLifecycle, ReloadUnderLoadSwitchesTablesWithoutAFailedRequest) {
  const std::string path = scratch("live_table.h5");
  const std::string sha_a = std::string(64, 'a'), sha_b = std::string(64, 'b');
  elbow::eq::write_table(path, scaled_table_data(1.0, sha_a));
  ServerProcess server({"--table", path});
  HttpClient control("127.0.0.1", server.port());

  std::atomic<bool> stop{false};
  std::atomic<int> ok{0}, failed{0}, on_b{0};
  std::thread load([&] {
    HttpClient c("127.0.0.1", server.port());
    while (!stop) {
      try {
        const HttpResponse r = c.post("/v1/forward", kForward);
        if (r.status != 200) {
          ++failed;
          continue;
        }
        ++ok;
        const std::string sha = sha_of(r);
        if (sha == sha_b) ++on_b;
        else if (sha != sha_a) ++failed;
      } catch (const std::exception&) {
        ++failed;
      }
    }
  });
  while (ok < 200) std::this_thread::sleep_for(1ms);
  elbow::eq::write_table(path, scaled_table_data(1.1, sha_b));  // atomic replace, as `elbow tabulate` writes
  const HttpResponse rr = control.post("/v1/reload", "");
  ASSERT_EQ(rr.status, 200) << rr.body;
  EXPECT_EQ(body_of(rr)["reloaded"], json::array({"live_table"}));
  const int before = ok;
  while (ok < before + 200) std::this_thread::sleep_for(1ms);
  // A torn file: refused, and the table it would have replaced keeps answering.
  write_torn(path, scaled_table_data(1.2, std::string(64, 'c')));
  const HttpResponse torn = control.post("/v1/reload", "");
  EXPECT_EQ(torn.status, 422) << torn.body;
  ASSERT_EQ(body_of(torn)["refused"].size(), 1u);
  const int after_torn = ok;
  while (ok < after_torn + 200) std::this_thread::sleep_for(1ms);
  stop = true;
  load.join();
  EXPECT_EQ(failed, 0);
  EXPECT_GT(on_b, 200);
  const HttpResponse now = control.post("/v1/forward", kForward);
  EXPECT_EQ(now.status, 200);
  EXPECT_EQ(sha_of(now), sha_b);
  // The new table's answer is the scaled table's, not the old one's.
  const json tables = body_of(control.get("/v1/tables"))["tables"];
  EXPECT_EQ(tables[0]["model_sha256"], sha_b);
}

TEST(ServiceLifecycle, APortInUseIsBadInput) {
  const std::string path = paper_table("port.h5");
  ServerProcess first({"--table", path});
  const std::string err = scratch("port.err");
  const std::string cmd = std::string("'") + ELBOW_BIN + "' serve --table " + path + " --port " +
                          std::to_string(first.port()) + " >/dev/null 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 2);
  const std::string text = slurp(err);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find("cannot listen on 127.0.0.1:" + std::to_string(first.port())), std::string::npos) << text;
  HttpClient c("127.0.0.1", first.port());
  EXPECT_EQ(c.get("/healthz").status, 200);
}

TEST(ServiceLifecycle, SighupReloads) {
  const std::string path = scratch("hup_table.h5");
  elbow::eq::write_table(path, scaled_table_data(1.0, std::string(64, 'd')));
  ServerProcess server({"--table", path}, scratch("hup.err"));
  HttpClient c("127.0.0.1", server.port());
  EXPECT_EQ(sha_of(c.post("/v1/forward", kForward)), std::string(64, 'd'));
  elbow::eq::write_table(path, scaled_table_data(0.9, std::string(64, 'e')));
  server.signal(SIGHUP);
  std::string sha;
  for (int i = 0; i < 500 && sha != std::string(64, 'e'); ++i) {
    std::this_thread::sleep_for(10ms);
    sha = sha_of(c.post("/v1/forward", kForward));
  }
  EXPECT_EQ(sha, std::string(64, 'e'));
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait_exit(5s), 0);
  EXPECT_NE(slurp(scratch("hup.err")).find("reloaded table hup_table"), std::string::npos);
}

TEST(ServiceLifecycle, SigtermFinishesTheRequestInFlightAndExitsZero) {
  const std::string path = paper_table("drain.h5");
  ServerProcess server({"--table", path, "--max-body-bytes", "100000000"});
  std::string batch = "[";
  const int n = 20000;  // a request of a few tenths of a second: in flight when the signal comes
  for (int i = 0; i < n; ++i) batch += std::string(i ? "," : "") + kForward;
  batch += "]";
  HttpResponse r;
  std::thread request([&] {
    HttpClient c("127.0.0.1", server.port(), 60.0);
    r = c.post("/v1/forward", batch);
  });
  std::this_thread::sleep_for(50ms);  // the body is sent; its solves are under way
  const auto t0 = std::chrono::steady_clock::now();
  server.signal(SIGTERM);
  request.join();
  const int code = server.wait_exit(5s);
  const double exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 0);
  EXPECT_LE(exit_s, 2.0) << "the request in flight took " << exit_s << " s after the signal";
  ASSERT_EQ(r.status, 200);
  const json answers = json::parse(r.body);
  ASSERT_EQ(answers.size(), std::size_t(n));
  EXPECT_EQ(answers[n - 1]["theta_deg"], answers[0]["theta_deg"]);
  // After the drain, nothing listens.
  HttpClient late("127.0.0.1", server.port(), 1.0);
  EXPECT_THROW(late.get("/healthz"), std::runtime_error);
}

namespace {

// The shipped model's text on the coarse test mesh, without contact (as tests/cli/test_cli_live.cpp).
std::string coarse_model() {
  std::string text = slurp(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml");
  text = elbow::testing::coarse_model_text(text);
  const std::string on = "[contact]\nenabled = true";
  const std::size_t at = text.find(on);
  if (at != std::string::npos) text.replace(at, on.size(), "[contact]\nenabled = false");
  return write_text("coarse.toml", text);
}

}  // namespace

TEST(ServiceLifecycle, LivePoolAnswersUntrustedQueriesAndRefusesWhenFull) {
  // The paper's table is another model's: for this model every table answer is untrusted.
  const std::string table = paper_table("live_paper.h5");
  ServerProcess server({"--table", table, "--model", coarse_model(), "--live-workers", "1", "--live-queue", "0"});
  HttpClient a("127.0.0.1", server.port(), 120.0), b("127.0.0.1", server.port());
  EXPECT_TRUE(body_of(a.get("/v1/tables"))["tables"][0]["live_fe"].get<bool>());
  const std::string state = R"({"theta_deg":60,"alpha_b":0.5,"alpha_t":0.3})";
  HttpResponse live;
  std::thread first([&] { live = a.post("/v1/state", state); });
  std::this_thread::sleep_for(300ms);  // its cold FE start takes seconds on the coarse mesh
  // While the worker solves (a cold start), a second live query is refused at once, and a
  // table-only one is answered without waiting.
  HttpResponse busy;
  for (int i = 0; i < 200; ++i) {
    busy = b.post("/v1/state", R"({"theta_deg":61,"alpha_b":0.5,"alpha_t":0.3})");
    if (busy.status == 503) break;
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(busy.status, 503) << busy.body;
  EXPECT_FALSE(HttpClient::header(busy, "Retry-After").empty());
  const auto t0 = std::chrono::steady_clock::now();
  const HttpResponse table_only = b.post("/v1/state", R"({"theta_deg":61,"alpha_b":0.5,"alpha_t":0.3,"allow_untrusted":true})");
  const double table_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(table_only.status, 200);
  EXPECT_EQ(body_of(table_only)["source"], "table");
  first.join();
  EXPECT_LT(table_s, 0.5);
  ASSERT_EQ(live.status, 200) << live.body;
  const json j = body_of(live);
  EXPECT_EQ(j["source"], "live");
  EXPECT_TRUE(j["trusted"].get<bool>());
  EXPECT_EQ(j["fe_solves"], 2);
  // The whole equilibrium live, predicted by the table: back at 60 deg with this F.
  const json fwd = {{"alpha_b", 0.5}, {"alpha_t", 0.3}, {"force_N", j["force_N"]}, {"live", true}};
  const HttpResponse lv = a.post("/v1/forward", fwd.dump());
  ASSERT_EQ(lv.status, 200) << lv.body;
  EXPECT_EQ(body_of(lv)["source"], "live");
  EXPECT_NEAR(body_of(lv)["theta_deg"].get<double>(), 60.0, 1e-4);
  EXPECT_TRUE(body_of(lv).contains("prediction"));
  // no_live_fallback: the table's untrusted answer is a 422, not a live solve.
  const HttpResponse nofb = b.post("/v1/state", R"({"theta_deg":62,"alpha_b":0.5,"alpha_t":0.3,"no_live_fallback":true})");
  EXPECT_EQ(nofb.status, 422);
  EXPECT_EQ(body_of(nofb)["answer"]["source"], "table");
}

TEST(ServiceLifecycle, LiveTimeLimitIs503) {
  const std::string table = paper_table("timeout_paper.h5");
  ServerProcess server({"--table", table, "--model", coarse_model(), "--live-timeout-s", "0.01"});
  HttpClient c("127.0.0.1", server.port());
  const HttpResponse r = c.post("/v1/state", R"({"theta_deg":60,"alpha_b":0.5,"alpha_t":0.3})");
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_NE(body_of(r)["error"].get<std::string>().find("did not answer within"), std::string::npos);
  EXPECT_EQ(HttpClient::header(r, "Retry-After"), "1");
}
