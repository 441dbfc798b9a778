#pragma once
// The HTTP transport of the lookup service behind one small interface: a threaded server that
// hands every request to one handler, and a keep-alive client for tests and benchmarks.
// cpp-httplib (Debian's libcpp-httplib-dev) is included by http.cpp only.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace elbow::service {

struct HttpRequest {
  std::string method;  // "GET", "POST", ...
  std::string path;    // without the query string
  std::multimap<std::string, std::string> query;
  std::string body;
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

using HttpHandler = std::function<HttpResponse(const HttpRequest&)>;

struct HttpServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                            // 0: any free port
  int threads = 8;                            // each keep-alive connection holds one while open
  std::size_t max_body_bytes = 64u << 20;     // larger bodies: 413
  int keep_alive_timeout_s = 1;               // also bounds how long an idle connection delays stop()
};

class HttpServer {
 public:
  // too_large_body: the body of the 413 answer (the transport refuses those before the handler).
  HttpServer(const HttpServerOptions& options, HttpHandler handler, std::string too_large_body);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds the listening socket; returns the port. Throws InputError when it cannot.
  int bind();
  // Serves until stop(); requests in flight finish before it returns.
  void run();
  // Safe from any thread (not from a signal handler).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One keep-alive connection to a server. Throws std::runtime_error when the request fails at
// the transport level (no connection, reset, timeout).
class HttpClient {
 public:
  HttpClient(const std::string& host, int port, double timeout_s = 30.0);
  ~HttpClient();
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  HttpResponse get(const std::string& path_and_query);
  HttpResponse post(const std::string& path, const std::string& body, const std::string& content_type = "application/json");
  // Any method, for the tests of unknown routes.
  HttpResponse send(const std::string& method, const std::string& path, const std::string& body = "",
                    const std::string& content_type = "application/json");
  // The value of a response header, empty when absent.
  static std::string header(const HttpResponse& r, const std::string& name);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace elbow::service
