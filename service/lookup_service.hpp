#pragma once
// The lookup service's endpoints (docs/service.md, service/openapi.json): every request of
// the HTTP transport goes to handle(), which routes it through one table of routes. Solves
// run on the table alone; an answer the table cannot give with trust goes to the live FE
// pool when there is a model, and the JSON of every answer is eq::answer_to_json's, the
// `elbow solve --json` one.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "service/http.hpp"
#include "service/live_pool.hpp"
#include "service/query_fields.hpp"
#include "service/table_set.hpp"

namespace elbow::service {

class LookupService {
 public:
  // pool may be null: no live FE (no model, or --live-workers 0).
  LookupService(TableSet& tables, LivePool* pool);

  // Never throws: every failure is an HTTP status with {"error": ...}.
  HttpResponse handle(const HttpRequest& request) const;

  // The JSON error body {"error": message} (and "field" when one is named).
  static HttpResponse error(int status, const std::string& message, const std::string& field = "");

  struct Solved;  // one query's answers and status (lookup_service.cpp)
  struct Part;    // a contiguous part of a batch, solved on one thread (lookup_service.cpp)

 private:
  HttpResponse healthz(const HttpRequest& r) const;
  HttpResponse tables(const HttpRequest& r) const;
  HttpResponse forces(const HttpRequest& r) const;
  HttpResponse surface(const HttpRequest& r) const;
  HttpResponse reload(const HttpRequest& r) const;
  HttpResponse solve(eq::Scenario scenario, const HttpRequest& r) const;
  HttpResponse forward(const HttpRequest& r) const { return solve(eq::Scenario::forward, r); }
  HttpResponse inverse(const HttpRequest& r) const { return solve(eq::Scenario::inverse, r); }
  HttpResponse state(const HttpRequest& r) const { return solve(eq::Scenario::state, r); }
  HttpResponse series(const HttpRequest& r) const { return solve(eq::Scenario::series, r); }
  Solved solve_one(const LoadedTable& table, const SolveQuery& q) const;
  Solved solve_live(const LoadedTable& table, const SolveQuery& q, bool whole_live) const;
  // One part of a batch, any exception kept in the part; solve_queries does the work.
  void solve_part(const std::vector<SolveQuery>& queries, const std::vector<const LoadedTable*>& on, bool was_array,
                  Part& part) const;
  void solve_queries(const std::vector<SolveQuery>& queries, const std::vector<const LoadedTable*>& on, bool was_array,
                     Part& part) const;

  struct Route {
    const char* method;
    const char* path;
    HttpResponse (LookupService::*handler)(const HttpRequest&) const;
  };
  static const Route kRoutes[];

  // The batch parts' text buffers, kept between requests: a fresh buffer of tens of MB costs
  // more in page faults than the formatting that fills it.
  std::string take_buffer() const;
  void give_back(std::string buffer) const;

  TableSet& tables_;
  LivePool* pool_;
  mutable std::mutex buffers_mutex_;
  mutable std::vector<std::string> buffers_;
};

}  // namespace elbow::service
