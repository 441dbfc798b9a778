// The lookup service over loopback, server and clients in this process (the same code as
// `elbow serve`): keep-alive POST /v1/forward throughput with 2 client threads, a batch body
// of 10⁵ forward queries per query end to end (the client's side included: building the
// body and checking the answers), and the resident memory over 10⁶ requests.
// On the paper's own tables (tests/data/paper_force_tables.csv). Run: build/tests/bench_service
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "equilibrium/engine.hpp"
#include "equilibrium/json_writer.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "service/http.hpp"
#include "service/lookup_service.hpp"
#include "service/table_set.hpp"

namespace {

using namespace elbow::service;
using elbow::eq::ForwardQuery;

const std::string kForward = R"({"alpha_b":0.8858,"alpha_t":0.29,"force_N":44})";

long rss_kB() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// One server for the whole program, on a free port.
struct Service {
  Service() {
    table_path = "/tmp/elbow_bench_service_" + std::to_string(::getpid()) + ".h5";
    elbow::eq::write_table(table_path, elbow::eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv"));
    tables = std::make_unique<TableSet>(std::vector<std::string>{table_path}, "");
    lookup = std::make_unique<LookupService>(*tables, nullptr);
    HttpServerOptions o;
    o.port = 0;
    o.threads = 4;
    o.max_body_bytes = 1u << 30;
    server = std::make_unique<HttpServer>(o, [this](const HttpRequest& r) { return lookup->handle(r); }, "{}");
    port = server->bind();
    thread = std::thread([this] { server->run(); });
  }
  ~Service() {
    server->stop();
    thread.join();
    std::remove(table_path.c_str());
  }
  std::string table_path;
  std::unique_ptr<TableSet> tables;
  std::unique_ptr<LookupService> lookup;
  std::unique_ptr<HttpServer> server;
  std::thread thread;
  int port = 0;
};

Service& service() {
  static Service s;
  return s;
}

void BM_ForwardKeepAlive(benchmark::State& state) {
  HttpClient client("127.0.0.1", service().port);
  for (auto _ : state) {
    const HttpResponse r = client.post("/v1/forward", kForward);
    if (r.status != 200) state.SkipWithError("not 200");
    benchmark::DoNotOptimize(r.body.data());
  }
  state.SetItemsProcessed(state.iterations());  // items/s summed over threads = requests/s
}
BENCHMARK(BM_ForwardKeepAlive)->Threads(2)->UseRealTime()->MinTime(3.0);

// The batch's queries: the spread of BM_ForwardBatch (bench_equilibrium.cpp), every one of
// which converges, trusted, on the paper's tables.
ForwardQuery batch_query(int i) {
  return {0.05 + 0.9 * (i % 37) / 36.0, 0.1 + 0.8 * (i % 11) / 10.0, 10.0 + (i % 7) * 8.0};
}

// The client's side of a batch, without a DOM either: the body written with to_chars, and
// the answer checked by its count and the sum of its θ against in-process solves.
std::string forward_batch_body(int n) {
  std::string body = "[";
  body.reserve(static_cast<std::size_t>(n) * 64);
  for (int i = 0; i < n; ++i) {
    const ForwardQuery q = batch_query(i);
    body += i ? ",{\"alpha_b\":" : "{\"alpha_b\":";
    elbow::eq::append_json_number(body, q.alpha_b);
    body += ",\"alpha_t\":";
    elbow::eq::append_json_number(body, q.alpha_t);
    body += ",\"force_N\":";
    elbow::eq::append_json_number(body, q.force_N);
    body += '}';
  }
  return body + "]";
}

struct Checksum {
  long count = 0;
  double theta_sum_deg = 0.0;
  bool operator==(const Checksum&) const = default;
};

// What the service must answer: the same queries solved in this process on the same table.
Checksum expected_checksum(int n) {
  const elbow::eq::Engine engine(std::make_shared<elbow::eq::TableForceSource>(
      elbow::eq::import_paper_csv(std::string(ELBOW_TEST_DATA) + "/paper_force_tables.csv")));
  Checksum c;
  for (int i = 0; i < n; ++i) {
    const elbow::eq::Answer a = engine.forward(batch_query(i), {});
    if (!a.converged || !a.trusted) return {};
    ++c.count;
    c.theta_sum_deg += a.theta_deg;
  }
  return c;
}

// Every "theta_deg" of a forward batch's answer (one per answer: no history, no roots).
Checksum answer_checksum(const std::string& body) {
  static constexpr std::string_view kKey = "\"theta_deg\":";
  Checksum c;
  for (std::size_t at = body.find(kKey); at != std::string::npos; at = body.find(kKey, at)) {
    at += kKey.size();
    double theta = 0.0;
    const auto r = std::from_chars(body.data() + at, body.data() + body.size(), theta);
    if (r.ec != std::errc()) return {};
    ++c.count;
    c.theta_sum_deg += theta;
  }
  return c;
}

// Items = queries, and their time per query in µs.
void count_queries(benchmark::State& state, int n) {
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["us_per_query"] =
      benchmark::Counter(double(state.iterations()) * n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert,
                         benchmark::Counter::kIs1000);
}

constexpr int kBatch = 100000;

const Checksum& expected() {
  static const Checksum c = expected_checksum(kBatch);
  return c;
}

// End to end: the client builds the body, posts it, and checks every answer it gets back.
void BM_ForwardBatch100k(benchmark::State& state) {
  if (expected().count != kBatch) return state.SkipWithError("a batch query does not converge in process");
  HttpClient client("127.0.0.1", service().port, 120.0);
  for (auto _ : state) {
    const HttpResponse r = client.post("/v1/forward", forward_batch_body(kBatch));
    if (r.status != 200) state.SkipWithError("not 200");
    if (!(answer_checksum(r.body) == expected())) state.SkipWithError("the answers differ from in-process solves");
  }
  count_queries(state, kBatch);
}
BENCHMARK(BM_ForwardBatch100k)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);

// The same batch handed to the service directly: the server's own time (parse, solve, JSON),
// without the transport and the client.
void BM_ForwardBatch100kServerOnly(benchmark::State& state) {
  HttpRequest request;
  request.method = "POST";
  request.path = "/v1/forward";
  request.body = forward_batch_body(kBatch);
  for (auto _ : state) {
    const HttpResponse r = service().lookup->handle(request);
    if (r.status != 200) state.SkipWithError("not 200");
    benchmark::DoNotOptimize(r.body.data());
  }
  count_queries(state, kBatch);
}
BENCHMARK(BM_ForwardBatch100kServerOnly)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);

// 10⁶ requests from 2 clients; the counter is the RSS growth after the first 10⁵ (kB).
void BM_MemoryOverAMillionRequests(benchmark::State& state) {
  for (auto _ : state) {
    long after_warmup_kB = 0;
    auto run = [&](int count) {
      HttpClient client("127.0.0.1", service().port);
      for (int i = 0; i < count; ++i)
        if (client.post("/v1/forward", kForward).status != 200) state.SkipWithError("not 200");
    };
    {
      std::thread a(run, 50000), b(run, 50000);
      a.join();
      b.join();
    }
    after_warmup_kB = rss_kB();
    std::thread a(run, 450000), b(run, 450000);
    a.join();
    b.join();
    state.counters["rss_growth_kB"] = double(rss_kB() - after_warmup_kB);
    state.counters["rss_kB"] = double(rss_kB());
  }
  state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_MemoryOverAMillionRequests)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
