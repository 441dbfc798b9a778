#include "service/lookup_service.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <exception>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

#include "equilibrium/answer_json.hpp"
#include "equilibrium/json_writer.hpp"
#include "equilibrium/node_fields.hpp"
#include "service/assets.hpp"
#include "service/body_reader.hpp"

namespace elbow::service {
namespace {

using nlohmann::json;

constexpr double kNoRetry = 0.0;

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

HttpResponse json_response(int status, const json& body) {
  HttpResponse r;
  r.status = status;
  r.body = body.dump();
  return r;
}

std::vector<std::pair<std::string, std::string>> query_pairs(const HttpRequest& r) {
  return {r.query.begin(), r.query.end()};
}

void tag_table(HttpResponse& r, const LoadedTable& t) {
  r.headers.emplace_back("Elbow-Table", t.id);
  r.headers.emplace_back("Elbow-Model-Sha256", t.setup->table.model_sha256);
}

// The optional datasets of docs/model.md §9 (and the no-contact companion) a table holds, by their
// names in the file, as equilibrium/node_fields.hpp declares them. A solve's converged flags are
// not listed: they qualify its force and come with it.
json optional_fields(const eq::MuscleTable& m) {
  json names = json::array();
  eq::for_each_node_field([&](const auto& f) {
    if (f.presence == eq::Presence::optional && f.role != eq::Role::converged && (m.*f.table).size() > 0)
      names.push_back(f.name);
  });
  for (const eq::FibreField& f : eq::kFibreFields)
    if (!(m.*f.table).empty()) names.push_back(f.name);
  return names;
}

// The surfaces /v1/surface plots: each value matrix with the converged flags that qualify it.
struct SurfaceField {
  const char* name;
  const eq::RowMatrixXd& (*values)(const eq::MuscleTable& m);
  const eq::RowMatrixXu8& (*converged)(const eq::MuscleTable& m);
};
const SurfaceField kSurfaceFields[] = {
    {"force_N", [](const eq::MuscleTable& m) -> const eq::RowMatrixXd& { return m.force_N; },
     [](const eq::MuscleTable& m) -> const eq::RowMatrixXu8& { return m.converged; }},
    {"contact_force_N", [](const eq::MuscleTable& m) -> const eq::RowMatrixXd& { return m.contact_force_N; },
     [](const eq::MuscleTable& m) -> const eq::RowMatrixXu8& { return m.converged; }},
    {"force_no_contact_N", [](const eq::MuscleTable& m) -> const eq::RowMatrixXd& { return m.force_no_contact_N; },
     [](const eq::MuscleTable& m) -> const eq::RowMatrixXu8& { return m.converged_no_contact; }},
};

std::vector<eq::Answer> run_query(const app::SolveBackend& b, const SolveQuery& q, const eq::SolveOptions& o) {
  switch (q.scenario) {
    case eq::Scenario::forward: return {b.forward(q.forward, o)};
    case eq::Scenario::inverse: return {b.inverse(q.inverse, o)};
    case eq::Scenario::state: return {b.state(q.state, o)};
    case eq::Scenario::series: return b.series(q.steps, o);
  }
  return {};
}

}  // namespace

// One query's outcome: its answers (one, or a series' steps) and the status they earn.
struct LookupService::Solved {
  std::vector<eq::Answer> answers;
  int status = 200;  // 200, 400, 422 or 503
  std::string error;
  double retry_after_s = kNoRetry;
};

namespace {

// 422 when an answer did not converge, or is untrusted and the query did not allow that; the
// first such answer names why.
void classify(LookupService::Solved& s, bool allow_untrusted) {
  for (const eq::Answer& a : s.answers) {
    if (!a.converged) {
      s.status = 422;
      s.error = eq::scenario_name(a.scenario) + " (" + a.method + "): " + a.message;
      return;
    }
    if (!a.trusted && !allow_untrusted) {
      s.status = 422;
      s.error = eq::scenario_name(a.scenario) + " answer relies on untrusted table data (outside the grid, a "
                "non-converged node in the stencil, or a model hash mismatch) and no live FE model fell back there; "
                "allow_untrusted answers anyway";
      return;
    }
  }
  s.status = 200;
}

// The JSON of one query's answers: an object, or a series' array; a failed answer carries
// the error too.
void write_answers(eq::JsonWriter& w, const SolveQuery& q, const LookupService::Solved& s) {
  auto one = [&](const eq::Answer& a) {
    const bool failed = s.status == 422 && (!a.converged || (!a.trusted && !q.options.allow_untrusted));
    eq::write_answer_json(a, w, failed ? std::string_view(s.error) : std::string_view());
  };
  if (s.answers.empty()) return w.raw("null");  // the solve threw: no partial answer to show
  if (q.scenario != eq::Scenario::series) return one(s.answers.front());
  w.begin_array();
  for (const eq::Answer& a : s.answers) one(a);
  w.end_array();
}

// Reserves a text buffer of tens of MB in 2 MB pages where the system allows it: with 4 kB
// pages the first touch of each page costs a fault, and on a virtual machine those faults
// took longer than formatting the text that fills them.
void reserve_large(std::string& s, std::size_t bytes) {
  s.reserve(bytes);
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(s.data()) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(s.data()) + s.capacity()) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

// Below this many queries a body is solved on the request's own thread.
constexpr std::size_t kParallelBatch = 4096;

}  // namespace

const LookupService::Route LookupService::kRoutes[] = {
    {"GET", "/healthz", &LookupService::healthz},
    {"GET", "/v1/tables", &LookupService::tables},
    {"GET", "/v1/forces", &LookupService::forces},
    {"GET", "/v1/surface", &LookupService::surface},
    {"POST", "/v1/forward", &LookupService::forward},
    {"POST", "/v1/inverse", &LookupService::inverse},
    {"POST", "/v1/state", &LookupService::state},
    {"POST", "/v1/series", &LookupService::series},
    {"POST", "/v1/reload", &LookupService::reload},
};

LookupService::LookupService(TableSet& tables, LivePool* pool) : tables_(tables), pool_(pool) {}

HttpResponse LookupService::error(int status, const std::string& message, const std::string& field) {
  json body = {{"error", message}};
  if (!field.empty()) body["field"] = field;
  return json_response(status, body);
}

HttpResponse LookupService::handle(const HttpRequest& request) const {
  try {
    bool path_known = false;
    for (const Route& route : kRoutes) {
      if (request.path != route.path) continue;
      path_known = true;
      if (request.method == route.method) return (this->*route.handler)(request);
    }
    for (const Asset& a : assets()) {
      if (request.path != a.path) continue;
      path_known = true;
      if (request.method == "GET") return {200, std::string(a.content_type), std::string(a.body), {}};
    }
    if (path_known) return error(405, request.method + " is not allowed on " + request.path);
    return error(404, "no such path: " + request.path);
  } catch (const FieldError& e) {
    return error(400, e.what(), e.field());
  } catch (const InputError& e) {
    return error(400, e.what());
  } catch (const std::exception& e) {
    return error(500, std::string("internal error: ") + e.what());
  }
}

HttpResponse LookupService::healthz(const HttpRequest&) const { return json_response(200, {{"status", "ok"}}); }

HttpResponse LookupService::tables(const HttpRequest&) const {
  const TableSnapshot snap = tables_.snapshot();
  json list = json::array();
  for (const LoadedTable& t : *snap) {
    const eq::ForceTable& ft = t.setup->table;
    list.push_back({{"id", t.id},
                    {"path", t.setup->table_path},
                    {"schema_version", ft.schema_version},
                    {"model_sha256", ft.model_sha256},
                    {"created_utc", ft.created_utc},
                    {"generator", ft.generator},
                    {"grid",
                     {{"theta_deg", {{"n", ft.theta_deg.size()}, {"min", ft.theta_deg.front()}, {"max", ft.theta_deg.back()}}},
                      {"alpha_biceps", {{"n", ft.biceps.alpha.size()}, {"min", ft.biceps.alpha.front()}, {"max", ft.biceps.alpha.back()}}},
                      {"alpha_triceps", {{"n", ft.triceps.alpha.size()}, {"min", ft.triceps.alpha.front()}, {"max", ft.triceps.alpha.back()}}}}},
                    {"optional_fields", {{"biceps", optional_fields(ft.biceps)}, {"triceps", optional_fields(ft.triceps)}}},
                    {"lever_arms_source", ft.lever_arms.source},
                    {"model", t.setup->model_path},
                    {"model_matches", t.setup->hash_matches()},
                    {"live_fe", t.setup->model.has_value() && pool_ != nullptr}});
  }
  return json_response(200, {{"tables", list}});
}

HttpResponse LookupService::forces(const HttpRequest& r) const {
  const QueryValues v = parse_query_string(kForces, query_pairs(r));
  const TableSnapshot snap = tables_.snapshot();
  const LoadedTable* t = find_table(*snap, v.table.value_or(""));
  if (!t) return error(404, "table: no such table " + *v.table, "table");
  const double F = v.force_N.value_or(0.0);
  const eq::Engine::MomentState m = t->engine->moment(*v.theta_deg, *v.alpha_b, *v.alpha_t, F);
  const eq::ForceSample& s = m.forces;
  json body = {{"theta_deg", *v.theta_deg},
               {"alpha_b", *v.alpha_b},
               {"alpha_t", *v.alpha_t},
               {"biceps_force_N", number_or_null(s.biceps.value)},
               {"triceps_force_N", number_or_null(s.triceps.value)},
               {"lever_arms_mm", {{"biceps", s.levers.biceps_mm}, {"triceps", s.levers.triceps_mm}, {"force", s.levers.force_mm}}},
               {"trusted", s.trusted()},
               {"error_estimate", {{"biceps_force_N", number_or_null(s.biceps.error_estimate)},
                                   {"triceps_force_N", number_or_null(s.triceps.error_estimate)}}},
               {"source", t->engine->source().name()}};
  if (v.force_N) {  // the moment balance of docs/model.md §1 at this state, for plotting M(θ)
    body["force_N"] = F;
    body["moment_Nmm"] = number_or_null(m.moment_Nmm);
    body["dM_dtheta_Nmm_per_deg"] = number_or_null(m.dM_dtheta_per_deg);
    body["error_estimate_moment_Nmm"] = number_or_null(m.error_estimate_Nmm);
  }
  HttpResponse out = json_response(200, body);
  tag_table(out, *t);
  return out;
}

HttpResponse LookupService::surface(const HttpRequest& r) const {
  const QueryValues v = parse_query_string(kSurface, query_pairs(r));
  const TableSnapshot snap = tables_.snapshot();
  const LoadedTable* t = find_table(*snap, v.table.value_or(""));
  if (!t) return error(404, "table: no such table " + *v.table, "table");
  const eq::Muscle muscle = [&] {
    try {
      return eq::parse_muscle(*v.muscle);
    } catch (const InputError& e) {
      throw FieldError("muscle", e.what());
    }
  }();
  const std::string name = v.field.value_or("force_N");
  const SurfaceField* field = nullptr;
  for (const auto& f : kSurfaceFields)
    if (name == f.name) field = &f;
  if (!field) throw FieldError("field", "\"" + name + "\" is not one of force_N, contact_force_N, force_no_contact_N");
  const eq::ForceTable& ft = t->setup->table;
  const eq::MuscleTable& mt = muscle == eq::Muscle::biceps ? ft.biceps : ft.triceps;
  const eq::RowMatrixXd& values = field->values(mt);
  const eq::RowMatrixXu8& converged = field->converged(mt);
  if (values.size() == 0) return error(404, "field: table " + t->id + " has no " + name + " for the " + *v.muscle, "field");
  json rows = json::array(), flags = json::array();
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    json row = json::array(), flag = json::array();
    for (Eigen::Index j = 0; j < values.cols(); ++j) {
      row.push_back(number_or_null(values(i, j)));
      flag.push_back(converged.size() ? int(converged(i, j)) : 1);
    }
    rows.push_back(std::move(row));
    flags.push_back(std::move(flag));
  }
  HttpResponse out = json_response(200, {{"table", t->id},
                                         {"muscle", *v.muscle},
                                         {"field", name},
                                         {"theta_deg", ft.theta_deg},
                                         {"alpha", mt.alpha},
                                         {"values", rows},
                                         {"converged", flags}});
  tag_table(out, *t);
  return out;
}

HttpResponse LookupService::reload(const HttpRequest& r) const {
  if (!r.body.empty() && r.body != "{}") throw FieldError("", "POST /v1/reload takes no body (or {})");
  const ReloadReport rep = tables_.reload();
  json refused = json::array();
  for (const auto& [id, why] : rep.refused) refused.push_back({{"id", id}, {"error", why}});
  json body = {{"reloaded", rep.reloaded}, {"refused", refused}};
  if (!rep.refused.empty()) body["error"] = std::to_string(rep.refused.size()) + " table(s) refused; the old ones keep serving";
  return json_response(rep.refused.empty() ? 200 : 422, body);
}

LookupService::Solved LookupService::solve_live(const LoadedTable& table, const SolveQuery& q, bool whole_live) const {
  auto result = std::make_shared<Solved>();  // shared: a timed-out job still writes it
  const auto setup = table.setup;
  const LivePool::Outcome outcome = pool_->run([result, setup, q, whole_live](LiveWorker& worker) {
    try {
      result->answers = run_query(worker.backend(setup, whole_live), q, q.options);
      classify(*result, q.options.allow_untrusted);
    } catch (const InputError& e) {
      result->status = 400;
      result->error = e.what();
    } catch (const NotConverged& e) {
      result->status = 422;
      result->error = e.what();
    }
  });
  if (outcome == LivePool::Outcome::done) return *result;
  Solved busy;
  busy.status = 503;
  busy.retry_after_s = std::max(1.0, std::ceil(pool_->time_limit().count() / 1000.0));
  busy.error = outcome == LivePool::Outcome::queue_full
                   ? "the live FE queue is full; retry later"
                   : "live FE did not answer within " + std::to_string(pool_->time_limit().count()) +
                         " ms (--live-timeout-s); retry later (the overrunning solve ends on its own thread while a fresh "
                         "worker takes its place)";
  return busy;
}

LookupService::Solved LookupService::solve_one(const LoadedTable& table, const SolveQuery& q) const {
  const bool has_live = table.setup->model.has_value() && pool_ != nullptr;
  if (q.live) {
    if (!has_live) throw FieldError("live", "needs a live FE model: start elbow serve with --model FILE.toml and --live-workers >= 1");
    return solve_live(table, q, true);
  }
  // The table's answer, untrusted ones included: it is the answer, or the partial one of a 422.
  Solved s;
  eq::SolveOptions o = q.options;
  o.allow_untrusted = true;
  try {
    s.answers = run_query(*table.table_only, q, o);
  } catch (const NotConverged& e) {  // the engine's own refusals (a NaN in the stencil, ...)
    s.status = 422;
    s.error = e.what();
    return s;
  }
  classify(s, q.options.allow_untrusted);
  const bool untrusted_only = s.status == 422 && std::all_of(s.answers.begin(), s.answers.end(),
                                                             [](const eq::Answer& a) { return a.converged; });
  if (!untrusted_only || !has_live || q.no_live_fallback) return s;
  Solved live = solve_live(table, q, false);
  if (live.status == 422 && live.answers.empty()) live.answers = std::move(s.answers);  // the live solve threw
  return live;
}

// One contiguous part of a body's queries, solved on one thread: its answers' JSON, and what
// stops the whole request (a 400 or 503) at its first query that earns one.
struct LookupService::Part {
  std::size_t begin = 0, end = 0;
  std::string body;
  int status = 200, failed = 0;
  std::string first_error;
  std::optional<HttpResponse> stop;
  std::exception_ptr crashed;  // anything but bad input: rethrown on the request's thread (500)
};

void LookupService::solve_part(const std::vector<SolveQuery>& queries, const std::vector<const LoadedTable*>& on,
                               bool was_array, Part& part) const {
  try {
    solve_queries(queries, on, was_array, part);
  } catch (...) {  // on a batch thread an escaping exception would end the process
    part.crashed = std::current_exception();
  }
}

void LookupService::solve_queries(const std::vector<SolveQuery>& queries, const std::vector<const LoadedTable*>& on,
                                  bool was_array, Part& part) const {
  part.body = take_buffer();
  reserve_large(part.body, (part.end - part.begin) * 720);  // a forward answer is 600-700 bytes
  eq::JsonWriter w(part.body);
  for (std::size_t i = part.begin; i < part.end; ++i) {
    // A failure of one query of an array names it: "[i].field: ..." or "[i]: ...".
    const auto at = [&] { return was_array ? "[" + std::to_string(i) + "]" : std::string(); };
    Solved s;
    try {
      s = solve_one(*on[i], queries[i]);
    } catch (const FieldError& e) {
      const std::string field = was_array ? at() + "." + e.field() : e.field();
      part.stop = error(400, was_array ? at() + "." + e.what() : std::string(e.what()), field);
      return;
    } catch (const InputError& e) {
      s.status = 400;
      s.error = e.what();
    }
    if (s.status == 400) {
      part.stop = error(400, was_array ? at() + ": " + s.error : s.error);
      return;
    }
    if (s.status == 503) {
      part.stop = error(503, s.error);
      char ra[16];
      std::snprintf(ra, sizeof ra, "%.0f", s.retry_after_s);
      part.stop->headers.emplace_back("Retry-After", ra);
      return;
    }
    if (s.status == 422 && part.failed++ == 0) part.first_error = s.error;
    part.status = std::max(part.status, s.status);
    write_answers(w, queries[i], s);
  }
}

std::string LookupService::take_buffer() const {
  const std::lock_guard<std::mutex> lock(buffers_mutex_);
  if (buffers_.empty()) return {};
  std::string b = std::move(buffers_.back());
  buffers_.pop_back();
  return b;
}

void LookupService::give_back(std::string buffer) const {
  constexpr std::size_t kKept = 2;                     // buffers kept for the next batch
  constexpr std::size_t kKeptBytes = std::size_t(64) << 20;  // each: a larger one goes back to the system
  if (buffer.capacity() > kKeptBytes) return;
  buffer.clear();
  const std::lock_guard<std::mutex> lock(buffers_mutex_);
  if (buffers_.size() < kKept) buffers_.push_back(std::move(buffer));
}

HttpResponse LookupService::solve(eq::Scenario scenario, const HttpRequest& r) const {
  bool was_array = false;
  std::optional<std::vector<SolveQuery>> fast = read_flat_body(scenario, r.body, &was_array);
  const std::vector<SolveQuery> queries = fast ? std::move(*fast) : parse_solve_body(scenario, r.body, &was_array);
  const TableSnapshot snap = tables_.snapshot();  // every query of the body on the same tables
  std::vector<const LoadedTable*> on(queries.size());
  bool may_go_live = false;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    on[i] = find_table(*snap, queries[i].table);
    if (!on[i]) {
      const std::string field = was_array ? "[" + std::to_string(i) + "].table" : "table";
      return error(404, field + ": no such table " + queries[i].table, field);
    }
    const bool has_live = on[i]->setup->model.has_value() && pool_ != nullptr;
    may_go_live = may_go_live || (has_live && (queries[i].live || !queries[i].no_live_fallback));
  }
  // A large table-only batch is split over the cores; the parts are joined in order, so the
  // answer (and which failure stops it) is the same as on one thread. A batch that may reach
  // live FE stays on one thread: its parts would compete for the pool's few workers (and its
  // queue), and live answers depend on the order of the solves on a worker's warm state.
  const std::size_t n = queries.size();
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t parts = n >= kParallelBatch && !may_go_live ? std::min<std::size_t>(cores, 8) : 1;
  std::vector<Part> split(parts);
  for (std::size_t k = 0; k < parts; ++k) {
    split[k].begin = n * k / parts;
    split[k].end = n * (k + 1) / parts;
  }
  {
    std::vector<std::thread> helpers;
    // Joined however this block is left (a thread that cannot be started throws).
    struct JoinAll {
      std::vector<std::thread>& threads;
      ~JoinAll() {
        for (auto& t : threads)
          if (t.joinable()) t.join();
      }
    } join_all{helpers};
    for (std::size_t k = 1; k < parts; ++k)
      helpers.emplace_back([&, k] { solve_part(queries, on, was_array, split[k]); });
    solve_part(queries, on, was_array, split[0]);
  }
  for (const Part& p : split)
    if (p.crashed) std::rethrow_exception(p.crashed);

  std::size_t size = 2;
  for (const Part& p : split) size += p.body.size() + 1;
  std::string body;
  reserve_large(body, size);
  body += was_array ? "[" : "";
  int status = 200, failed = 0;
  std::string first_error;
  for (Part& p : split) {
    if (p.stop) return std::move(*p.stop);
    if (p.failed && failed == 0) first_error = p.first_error;
    failed += p.failed;
    status = std::max(status, p.status);
    if (p.begin != 0 && p.begin != p.end) body += ',';
    body += p.body;
    give_back(std::move(p.body));
  }
  if (was_array) body += ']';
  HttpResponse out;
  out.status = status;
  if (status == 422) {
    const std::string msg = was_array ? std::to_string(failed) + " of " + std::to_string(n) +
                                            " queries did not converge or were untrusted; first: " + first_error
                                      : first_error;
    out.body = "{\"error\":";
    eq::append_json_string(out.body, msg);
    out.body += ",\"answer\":" + body + "}";
  } else {
    out.body = std::move(body);
  }
  tag_table(out, *on.front());
  return out;
}

}  // namespace elbow::service
