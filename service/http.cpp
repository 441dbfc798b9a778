// The one translation unit that includes cpp-httplib (0.11, Debian 12's libcpp-httplib-dev).
#include "service/http.hpp"

#include <pthread.h>
#include <signal.h>

#include <httplib.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <thread>
#include <cmath>
#include <stdexcept>

#include "common/errors.hpp"

namespace elbow::service {
namespace {

HttpRequest to_request(const httplib::Request& in) {
  HttpRequest r;
  r.method = in.method;
  r.path = in.path;
  for (const auto& [k, v] : in.params) r.query.emplace(k, v);
  r.body = in.body;
  return r;
}

// What httplib's set_content does, but the body moved, not copied: a batch's answer is tens of MB.
void fill(httplib::Response& out, HttpResponse&& r) {
  out.status = r.status;
  for (const auto& [k, v] : r.headers) out.set_header(k, v);
  out.body = std::move(r.body);
  const auto old = out.headers.equal_range("Content-Type");
  out.headers.erase(old.first, old.second);
  out.set_header("Content-Type", r.content_type);
}

}  // namespace

struct HttpServer::Impl {
  HttpServerOptions options;
  HttpHandler handler;
  std::string too_large_body;
  httplib::Server server;
  std::atomic<bool> run_called{false}, run_finished{false}, stop_requested{false};
};

HttpServer::HttpServer(const HttpServerOptions& options, HttpHandler handler, std::string too_large_body)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->handler = std::move(handler);
  impl_->too_large_body = std::move(too_large_body);
  auto& s = impl_->server;
  const int threads = options.threads;
  // The HTTP threads (and the batch helpers they start) block the stop and reload signals, so
  // the kernel hands those to a thread that is not in the middle of a request's poll or send:
  // an EINTR there would drop the answer of a request in flight.
  s.new_task_queue = [threads] {
    sigset_t stop, old;
    sigemptyset(&stop);
    for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&stop, sig);
    ::pthread_sigmask(SIG_BLOCK, &stop, &old);
    auto* pool = new httplib::ThreadPool(static_cast<std::size_t>(threads));  // its threads inherit the mask
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    return pool;
  };
  s.set_payload_max_length(options.max_body_bytes);
  // httplib closes a connection after 5 requests by default; clients of a lookup service keep
  // theirs for the whole session. An idle connection still ends after keep_alive_timeout_s.
  s.set_keep_alive_max_count(1u << 30);
  s.set_keep_alive_timeout(options.keep_alive_timeout_s);
  s.set_tcp_nodelay(true);
  // httplib's default sets SO_REUSEPORT, with which a second server binds the same port and
  // takes half its connections. SO_REUSEADDR alone allows a restart but not that.
  s.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Every method and path goes to the one handler, which routes and answers 404/405 itself.
  const httplib::Server::Handler route = [this](const httplib::Request& in, httplib::Response& out) {
    fill(out, impl_->handler(to_request(in)));
  };
  s.Get(".*", route).Post(".*", route).Put(".*", route).Patch(".*", route).Delete(".*", route);
  // The transport's own refusals (413 over the body limit, 400 for an unparsable request)
  // carry the service's JSON error body too; a handler's answer is left as it is.
  s.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request&, httplib::Response& out) {
    if (!out.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (out.status == 413)
      out.set_content(impl_->too_large_body, "application/json");
    else
      out.set_content(R"({"error":"the request could not be read"})", "application/json");
    return httplib::Server::HandlerResponse::Handled;
  }));
  // A handler never lets an exception escape; if one does it is the service's bug: a 500
  // that says so, never a crash.
  s.set_exception_handler([](const httplib::Request&, httplib::Response& out, std::exception_ptr) {
    out.status = 500;
    out.set_content(R"({"error":"internal error"})", "application/json");
  });
}

HttpServer::~HttpServer() = default;

int HttpServer::bind() {
  const auto& o = impl_->options;
  if (o.port == 0) {
    const int port = impl_->server.bind_to_any_port(o.host);
    if (port <= 0) throw InputError("cannot listen on " + o.host + " (any port)");
    return port;
  }
  if (!impl_->server.bind_to_port(o.host, o.port))
    throw InputError("cannot listen on " + o.host + ":" + std::to_string(o.port) + " (in use, or not a local address)");
  return o.port;
}

void HttpServer::run() {
  impl_->run_called = true;
  impl_->server.listen_after_bind();
  impl_->run_finished = true;
}

// httplib's stop() does nothing before the accept loop runs, and must not be repeated: wait
// for the loop if run() has been called, then stop once.
void HttpServer::stop() {
  if (impl_->stop_requested.exchange(true)) return;
  while (impl_->run_called && !impl_->run_finished && !impl_->server.is_running())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  impl_->server.stop();
}

struct HttpClient::Impl {
  explicit Impl(const std::string& host, int port) : client(host, port) {}
  httplib::Client client;
};

HttpClient::HttpClient(const std::string& host, int port, double timeout_s) : impl_(std::make_unique<Impl>(host, port)) {
  const auto sec = static_cast<time_t>(timeout_s);
  const auto usec = static_cast<time_t>((timeout_s - std::floor(timeout_s)) * 1e6);
  impl_->client.set_keep_alive(true);
  // Headers and body go out in separate writes: with Nagle's algorithm each request would
  // wait for the server's delayed ACK (40 ms on Linux).
  impl_->client.set_tcp_nodelay(true);
  impl_->client.set_read_timeout(sec, usec);
  impl_->client.set_write_timeout(sec, usec);
  impl_->client.set_connection_timeout(sec, usec);
}

HttpClient::~HttpClient() = default;

HttpResponse HttpClient::send(const std::string& method, const std::string& path, const std::string& body,
                              const std::string& content_type) {
  httplib::Request req;
  req.method = method;
  req.path = path;
  req.body = body;
  if (!body.empty()) req.set_header("Content-Type", content_type);
  auto res = impl_->client.send(req);
  if (!res) throw std::runtime_error(method + " " + path + ": " + httplib::to_string(res.error()));
  HttpResponse r;
  r.status = res->status;
  r.body = std::move(res->body);
  r.content_type = res->get_header_value("Content-Type");
  for (const auto& [k, v] : res->headers) r.headers.emplace_back(k, v);
  return r;
}

std::string HttpClient::header(const HttpResponse& r, const std::string& name) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (const auto& [k, v] : r.headers)
    if (lower(k) == lower(name)) return v;
  return {};
}

HttpResponse HttpClient::get(const std::string& path_and_query) { return send("GET", path_and_query); }

HttpResponse HttpClient::post(const std::string& path, const std::string& body, const std::string& content_type) {
  return send("POST", path, body, content_type);
}

}  // namespace elbow::service
