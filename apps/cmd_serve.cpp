// `elbow serve`: the lookup service (docs/service.md). SIGHUP reloads the tables, SIGTERM and
// SIGINT stop after the requests in flight. Neither is async-signal-safe, so the handler only
// writes the signal's number to a pipe and a thread of ours acts on it. (Blocking the signals
// and sigwait would not do: threads that libraries start before main, OpenBLAS's pool, keep
// them unblocked and would take the default action, termination.)
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.hpp"
#include "common/errors.hpp"
#include "service/http.hpp"
#include "service/live_pool.hpp"
#include "service/lookup_service.hpp"
#include "service/table_set.hpp"

namespace elbow::app {
namespace {

struct ServeFlags {
  std::vector<std::string> tables;
  std::string model;
  service::HttpServerOptions http;
  int live_workers = 1;
  int live_queue = 4;
  double live_timeout_s = 60.0;
};

void log_reload(const service::ReloadReport& r) {
  for (const auto& id : r.reloaded) std::fprintf(stderr, "elbow serve: reloaded table %s\n", id.c_str());
  for (const auto& [id, why] : r.refused)
    std::fprintf(stderr, "elbow serve: refused the new %s, the old one keeps serving: %s\n", id.c_str(), why.c_str());
}

int g_signal_pipe[2] = {-1, -1};

extern "C" void on_signal(int sig) {
  const unsigned char byte = static_cast<unsigned char>(sig);
  [[maybe_unused]] const auto n = ::write(g_signal_pipe[1], &byte, 1);  // async-signal-safe
}

void install_signal_handlers() {
  if (::pipe2(g_signal_pipe, O_CLOEXEC) != 0) throw std::runtime_error("cannot create the signal pipe");
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int s : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(s, &sa, nullptr);
}

// The next signal number from the pipe; 0 is ours, sent when the server stopped by itself.
int next_signal() {
  unsigned char byte = 0;
  while (::read(g_signal_pipe[0], &byte, 1) != 1) {
  }
  return byte;
}

void check(const ServeFlags& f) {
  if (f.http.port < 0 || f.http.port > 65535) throw InputError("--port " + std::to_string(f.http.port) + " is not 0..65535");
  if (f.http.threads < 1) throw InputError("--threads must be >= 1");
  if (f.live_workers < 0 || f.live_queue < 0) throw InputError("--live-workers and --live-queue must be >= 0");
  if (!(f.live_timeout_s > 0.0)) throw InputError("--live-timeout-s must be > 0");
  if (f.http.max_body_bytes < 2) throw InputError("--max-body-bytes must be >= 2");
}

void serve(const ServeFlags& f) {
  check(f);
  install_signal_handlers();

  service::TableSet tables(f.tables, f.model);
  const bool has_model = tables.snapshot()->front().setup->model.has_value();
  std::unique_ptr<service::LivePool> pool;
  if (has_model && f.live_workers > 0)
    pool = std::make_unique<service::LivePool>(
        f.live_workers, f.live_queue, std::chrono::milliseconds(static_cast<long>(f.live_timeout_s * 1000.0)));
  const service::LookupService lookup(tables, pool.get());
  service::HttpServer server(
      f.http, [&lookup](const service::HttpRequest& r) { return lookup.handle(r); },
      service::LookupService::error(413, "the body is larger than --max-body-bytes " +
                                             std::to_string(f.http.max_body_bytes)).body);
  const int port = server.bind();

  std::thread signal_thread([&] {
    for (;;) {
      const int sig = next_signal();
      if (sig == SIGHUP) {
        log_reload(tables.reload());
        continue;
      }
      if (sig != 0) server.stop();
      return;
    }
  });
  std::printf("elbow serve: listening on http://%s:%d/ (%zu table(s), live FE %s)\n", f.http.host.c_str(), port,
              tables.snapshot()->size(), pool ? "on" : "off");
  std::fflush(stdout);
  server.run();
  const unsigned char done = 0;  // ends the signal thread if run() ended by itself
  [[maybe_unused]] const auto n = ::write(g_signal_pipe[1], &done, 1);
  signal_thread.join();
}

}  // namespace

void register_serve_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "HTTP/JSON lookup service over the equilibrium engine, with its page at /");
  auto f = std::make_shared<ServeFlags>();
  cmd->add_option("--table", f->tables, "force table (HDF5); repeat for several; default: the shipped data/elbow_table.h5");
  cmd->add_option("--model", f->model,
                  "model configuration (TOML) for live FE where a table is untrusted; as `elbow solve --model`");
  cmd->add_option("--host", f->http.host, "address to listen on (loopback unless you mean otherwise)")->capture_default_str();
  cmd->add_option("--port", f->http.port, "TCP port; 0: any free port (the ready line names it)")->capture_default_str();
  cmd->add_option("--threads", f->http.threads, "HTTP threads; each open keep-alive connection holds one")
      ->capture_default_str();
  cmd->add_option("--live-workers", f->live_workers, "live FE models (each its own warm state); 0: no live FE")
      ->capture_default_str();
  cmd->add_option("--live-queue", f->live_queue, "live FE queries that may wait beyond the running ones (then 503)")
      ->capture_default_str();
  cmd->add_option("--live-timeout-s", f->live_timeout_s, "per-request limit on waiting for live FE (then 503)")
      ->capture_default_str();
  cmd->add_option("--max-body-bytes", f->http.max_body_bytes, "larger request bodies get 413")->capture_default_str();
  cmd->callback([f] { serve(*f); });
}

}  // namespace elbow::app
