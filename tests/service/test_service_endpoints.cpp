// `elbow serve` on the paper's tables: every endpoint, every error status, and the same
// answers as `elbow solve --json` for the same queries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "equilibrium/engine.hpp"
#include "server_process.hpp"
#include "service_fixtures.hpp"

namespace {

using nlohmann::json;
using elbow::service::HttpClient;
using elbow::service::HttpResponse;
using namespace elbow::service_test;

const std::string& paper() {
  static const std::string p = paper_table();
  return p;
}

// The paper's tables with a hole: the biceps nodes at θ = 90° unconverged, so the table is
// untrusted there (and nothing can fall back: the server has no model).
const std::string& holey() {
  static const std::string p = [] {
    elbow::eq::ForceTable t = paper_table_data();
    for (std::size_t i = 0; i < t.theta_deg.size(); ++i)
      if (std::abs(t.theta_deg[i] - 90.0) < 1e-9) t.biceps.converged.row(static_cast<Eigen::Index>(i)).setZero();
    const std::string path = scratch("holey.h5");
    elbow::eq::write_table(path, t);
    return path;
  }();
  return p;
}

ServerProcess& server() {
  static ServerProcess s({"--table", paper(), "--table", holey(), "--max-body-bytes", "4096", "--threads", "4"});
  return s;
}

HttpClient& client() {
  static HttpClient c("127.0.0.1", server().port());
  return c;
}

struct CliOut {
  int code;
  std::string out;
};

CliOut run_cli(const std::string& args) {
  const std::string out = scratch("cli.out");
  const std::string cmd = std::string("'") + ELBOW_BIN + "' " + args + " >'" + out + "' 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out)};
}

// Every key of the CLI's answer, with the same value (wall_s is a measurement, not a value).
void expect_same_answer(const json& cli, const json& srv, double tol) {
  if (!cli.is_object()) {  // an element of an array of numbers
    if (cli.is_number()) EXPECT_NEAR(cli.get<double>(), srv.get<double>(), tol);
    else EXPECT_EQ(cli, srv);
    return;
  }
  for (const auto& [key, value] : cli.items()) {
    if (key == "wall_s") continue;
    ASSERT_TRUE(srv.contains(key)) << key;
    if (value.is_number_float()) {
      EXPECT_NEAR(value.get<double>(), srv[key].get<double>(), tol) << key;
    } else if (value.is_object()) {
      expect_same_answer(value, srv[key], tol);
    } else if (value.is_array()) {
      ASSERT_EQ(value.size(), srv[key].size()) << key;
      for (std::size_t i = 0; i < value.size(); ++i) expect_same_answer(value[i], srv[key][i], tol);
    } else {
      EXPECT_EQ(value, srv[key]) << key;
    }
  }
  for (const auto& [key, value] : srv.items()) EXPECT_TRUE(cli.contains(key)) << "extra key " << key;
}

void expect_error(const HttpResponse& r, int status, const std::string& field = "") {
  EXPECT_EQ(r.status, status) << r.body;
  const json j = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.body;
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_FALSE(j["error"].get<std::string>().empty());
  if (!field.empty()) {
    EXPECT_EQ(j.value("field", ""), field) << r.body;
    EXPECT_NE(j["error"].get<std::string>().find(field), std::string::npos) << r.body;
  }
}

}  // namespace

TEST(ServiceEndpoints, ReadyLineHealthAndTables) {
  EXPECT_NE(server().ready_line().find("listening on http://127.0.0.1:"), std::string::npos);
  EXPECT_EQ(body_of(client().get("/healthz")), json({{"status", "ok"}}));
  const HttpResponse r = client().get("/v1/tables");
  ASSERT_EQ(r.status, 200);
  const json tables = body_of(r)["tables"];
  ASSERT_EQ(tables.size(), 2u);
  const elbow::eq::ForceTable t = elbow::eq::read_table(paper());
  EXPECT_EQ(tables[0]["id"], "paper");
  EXPECT_EQ(tables[1]["id"], "holey");
  EXPECT_EQ(tables[0]["path"], paper());
  EXPECT_EQ(tables[0]["schema_version"], t.schema_version);
  EXPECT_EQ(tables[0]["model_sha256"], t.model_sha256);
  EXPECT_EQ(tables[0]["created_utc"], t.created_utc);
  EXPECT_EQ(tables[0]["grid"]["theta_deg"]["n"], t.theta_deg.size());
  EXPECT_EQ(tables[0]["grid"]["alpha_biceps"]["n"], t.biceps.alpha.size());
  EXPECT_EQ(tables[0]["grid"]["alpha_triceps"]["n"], t.triceps.alpha.size());
  EXPECT_EQ(tables[0]["optional_fields"]["biceps"].size(), 0u);  // the paper's CSV has forces only
  EXPECT_FALSE(tables[0]["live_fe"].get<bool>());
}

TEST(ServiceEndpoints, ForcesAreTheEnginesInterpolation) {
  const elbow::eq::Engine engine = elbow::eq::Engine::from_table(paper());
  const auto m = engine.moment(57.5, 0.8858, 0.29, 44.0);
  const HttpResponse r = client().get("/v1/forces?theta_deg=57.5&alpha_b=0.8858&alpha_t=0.29&force_N=44");
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["biceps_force_N"].get<double>(), m.forces.biceps.value);
  EXPECT_EQ(j["triceps_force_N"].get<double>(), m.forces.triceps.value);
  EXPECT_EQ(j["lever_arms_mm"]["biceps"].get<double>(), m.forces.levers.biceps_mm);
  EXPECT_EQ(j["lever_arms_mm"]["triceps"].get<double>(), m.forces.levers.triceps_mm);
  EXPECT_EQ(j["error_estimate"]["biceps_force_N"].get<double>(), m.forces.biceps.error_estimate);
  EXPECT_EQ(j["moment_Nmm"].get<double>(), m.moment_Nmm);
  EXPECT_TRUE(j["trusted"].get<bool>());
  EXPECT_EQ(HttpClient::header(r, "Elbow-Table"), "paper");
  // The holey table is untrusted at 90 deg: said so, not refused.
  const json h = body_of(client().get("/v1/forces?theta_deg=90&alpha_b=0.5&alpha_t=0.3&table=holey"));
  EXPECT_FALSE(h["trusted"].get<bool>());
}

TEST(ServiceEndpoints, SurfaceIsTheTablesGrid) {
  const elbow::eq::ForceTable t = elbow::eq::read_table(paper());
  const HttpResponse r = client().get("/v1/surface?muscle=triceps&field=force_N");
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["theta_deg"].get<std::vector<double>>(), t.theta_deg);
  EXPECT_EQ(j["alpha"].get<std::vector<double>>(), t.triceps.alpha);
  ASSERT_EQ(j["values"].size(), t.theta_deg.size());
  for (std::size_t i = 0; i < t.theta_deg.size(); ++i)
    for (std::size_t k = 0; k < t.triceps.alpha.size(); ++k)
      EXPECT_EQ(j["values"][i][k].get<double>(), t.triceps.force_N(Eigen::Index(i), Eigen::Index(k)));
  expect_error(client().get("/v1/surface?muscle=biceps&field=contact_force_N"), 404, "field");
  expect_error(client().get("/v1/surface?muscle=biceps&field=stress"), 400, "field");
  expect_error(client().get("/v1/surface?muscle=deltoid"), 400, "muscle");
}

TEST(ServiceEndpoints, PageAndOpenApiAreServed) {
  const HttpResponse page = client().get("/");
  ASSERT_EQ(page.status, 200);
  EXPECT_NE(page.content_type.find("text/html"), std::string::npos);
  EXPECT_NE(page.body.find("<canvas"), std::string::npos);
  const HttpResponse js = client().get("/app.js");
  ASSERT_EQ(js.status, 200);
  const HttpResponse api = client().get("/openapi.json");
  ASSERT_EQ(api.status, 200);
  const json doc = body_of(api);
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.", 0), 0u);
  for (const char* path : {"/healthz", "/v1/tables", "/v1/forces", "/v1/forward", "/v1/inverse", "/v1/state",
                           "/v1/series", "/v1/surface", "/v1/reload", "/openapi.json", "/"})
    EXPECT_TRUE(doc["paths"].contains(path)) << path;
  // The one vocabulary of an answer's source, the CLI's and the service's.
  EXPECT_EQ(doc["components"]["schemas"]["Answer"]["properties"]["source"]["enum"], json::array({"table", "live"}));
}

TEST(ServiceEndpoints, SeriesIsTheClisTable5) {
  const std::string csv = write_text("t5.csv", "t,alpha_b,alpha_t,force_N\n1,0.8858,0.29,44\n2,0.32,0.29,44\n3,0.65,0.29,44\n");
  const CliOut cli = run_cli("solve series --table " + paper() + " --input " + csv + " --method secant --json");
  ASSERT_EQ(cli.code, 0);
  std::vector<json> rows;
  std::istringstream lines(cli.out);
  for (std::string l; std::getline(lines, l);) rows.push_back(json::parse(l));
  ASSERT_EQ(rows.size(), 3u);
  const json q = {{"method", "secant"},
                  {"steps", {{{"t", 1}, {"alpha_b", 0.8858}, {"alpha_t", 0.29}, {"force_N", 44}},
                             {{"t", 2}, {"alpha_b", 0.32}, {"alpha_t", 0.29}, {"force_N", 44}},
                             {{"t", 3}, {"alpha_b", 0.65}, {"alpha_t", 0.29}, {"force_N", 44}}}}};
  const HttpResponse r = client().post("/v1/series", q.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  const json steps = body_of(r);
  ASSERT_EQ(steps.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(steps[k]["theta_deg"].get<double>(), rows[k]["theta_deg"].get<double>(), 1e-9);
    expect_same_answer(rows[k], steps[k], 1e-9);
  }
  // The same series twice in one body: an array of two arrays.
  const HttpResponse two = client().post("/v1/series", json::array({q, q}).dump());
  ASSERT_EQ(two.status, 200);
  EXPECT_EQ(body_of(two)[1][2]["theta_deg"], steps[2]["theta_deg"]);
}

TEST(ServiceEndpoints, ForwardInverseStateAreTheClis) {
  struct Case {
    const char* path;
    std::string cli;
    json query;
  };
  const Case cases[] = {
      {"/v1/forward", "solve forward --alpha-b 0.8858 --alpha-t 0.29 --force 44 --history",
       {{"alpha_b", 0.8858}, {"alpha_t", 0.29}, {"force_N", 44}, {"history", true}}},
      {"/v1/forward", "solve forward --alpha-b 0.5 --alpha-t 0.3 --force 20 --method interp",
       {{"alpha_b", 0.5}, {"alpha_t", 0.3}, {"force_N", 20}, {"method", "interp"}}},
      {"/v1/inverse", "solve inverse --muscle triceps --theta 70 --alpha-b 0.8858 --force 22 --method secant --alpha1 0.2",
       {{"muscle", "triceps"}, {"theta_deg", 70}, {"alpha_b", 0.8858}, {"force_N", 22}, {"method", "secant"}, {"alpha1", 0.2}}},
      {"/v1/state", "solve state --theta 70 --alpha-b 0.8858 --alpha-t 0.29",
       {{"theta_deg", 70}, {"alpha_b", 0.8858}, {"alpha_t", 0.29}}},
  };
  for (const Case& c : cases) {
    const CliOut cli = run_cli(c.cli + " --json --table " + paper());
    ASSERT_EQ(cli.code, 0) << c.cli;
    const HttpResponse r = client().post(c.path, c.query.dump());
    ASSERT_EQ(r.status, 200) << r.body;
    expect_same_answer(json::parse(cli.out), body_of(r), 1e-9);
    // An array of queries: an array of answers in the same order.
    const HttpResponse batch = client().post(c.path, json::array({c.query, c.query}).dump());
    ASSERT_EQ(batch.status, 200);
    ASSERT_EQ(body_of(batch).size(), 2u);
    expect_same_answer(json::parse(cli.out), body_of(batch)[1], 1e-9);
  }
}

// The engine's moment balance is a request key like the CLI's --moment: the paper's tables hold
// no hinge moments, so the continuum balance is bad input there, and an unknown name names the key.
TEST(ServiceEndpoints, MomentBalanceIsARequestKey) {
  const json q = {{"alpha_b", 0.8858}, {"alpha_t", 0.29}, {"force_N", 44}};
  json lever = q;
  lever["moment"] = "lever-arm";
  const HttpResponse r = client().post("/v1/forward", lever.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_of(r)["moment"], "lever-arm");
  EXPECT_EQ(body_of(r)["theta_deg"], body_of(client().post("/v1/forward", q.dump()))["theta_deg"]);
  json continuum = q;
  continuum["moment"] = "continuum";
  expect_error(client().post("/v1/forward", continuum.dump()), 400);
  json unknown = q;
  unknown["moment"] = "sideways";
  expect_error(client().post("/v1/forward", unknown.dump()), 400, "moment");
}

TEST(ServiceEndpoints, BadInputIs400NamingTheField) {
  const std::string fwd = "/v1/forward";
  expect_error(client().post(fwd, "{\"alpha_b\": 0.5,"), 400);
  expect_error(client().post(fwd, "[]"), 400);
  expect_error(client().post(fwd, "42"), 400);
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3})"), 400, "force_N");
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"colour":1})"), 400, "colour");
  expect_error(client().post(fwd, R"({"alpha_b":"0.5","alpha_t":0.3,"force_N":10})"), 400, "alpha_b");
  // A number beyond double is refused by the JSON parser itself, which does not know the key.
  const HttpResponse overflow = client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":1e999})");
  expect_error(overflow, 400);
  EXPECT_NE(overflow.body.find("1e999"), std::string::npos) << overflow.body;
  expect_error(client().post(fwd, R"({"alpha_b":1.5,"alpha_t":0.3,"force_N":10})"), 400, "alpha_b");
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"method":"bisect"})"), 400, "method");
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"history":1})"), 400, "history");
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"max_iterations":2.5})"), 400,
               "max_iterations");
  expect_error(client().post(fwd, R"([{"alpha_b":0.5,"alpha_t":0.3,"force_N":10},{"alpha_b":0.5,"force_N":10}])"), 400,
               "[1].alpha_t");
  expect_error(client().post("/v1/state", R"({"theta_deg":170,"alpha_b":0.5,"alpha_t":0.3})"), 400, "theta_deg");
  expect_error(client().post("/v1/state", R"({"theta_deg":70,"alpha_b":0.5,"alpha_t":0.3,"force_N":3})"), 400, "force_N");
  expect_error(client().post("/v1/inverse", R"({"muscle":"triceps","theta_deg":70,"alpha_t":0.3,"force_N":3})"), 400,
               "alpha_t");
  expect_error(client().post("/v1/inverse", R"({"muscle":"deltoid","theta_deg":70,"alpha_t":0.3,"force_N":3})"), 400,
               "muscle");
  expect_error(client().post("/v1/series", R"({"steps":[{"t":1,"alpha_b":0.5,"alpha_t":0.3}]})"), 400, "steps[0].force_N");
  expect_error(client().post("/v1/series", R"({"steps":[]})"), 400, "steps");
  expect_error(client().post(fwd, R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"live":true})"), 400, "live");
  expect_error(client().get("/v1/forces?theta_deg=nan&alpha_b=0.5&alpha_t=0.3"), 400, "theta_deg");
  expect_error(client().get("/v1/forces?theta_deg=60deg&alpha_b=0.5&alpha_t=0.3"), 400, "theta_deg");
  expect_error(client().get("/v1/forces?theta_deg=5&alpha_b=0.5&alpha_t=0.3"), 400, "theta_deg");
  expect_error(client().get("/v1/forces?theta_deg=60&alpha_b=0.5"), 400, "alpha_t");
  expect_error(client().get("/v1/forces?theta_deg=60&alpha_b=0.5&alpha_t=0.3&beta=1"), 400, "beta");
  expect_error(client().post("/v1/reload", "{\"now\":1}"), 400);
}

TEST(ServiceEndpoints, UnknownPathTableMethodAndSizeStatuses) {
  expect_error(client().get("/v2/forward"), 404);
  expect_error(client().get("/v1/forces?theta_deg=60&alpha_b=0.5&alpha_t=0.3&table=nope"), 404, "table");
  expect_error(client().post("/v1/forward", R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"table":"nope"})"), 404,
               "table");
  expect_error(client().get("/v1/forward"), 405);
  expect_error(client().send("DELETE", "/v1/tables"), 405);
  const std::string big = "[" + std::string(5000, ' ') + "]";
  expect_error(client().post("/v1/forward", big), 413);
  // The connection, or a new one, still serves after a refusal.
  HttpClient fresh("127.0.0.1", server().port());
  EXPECT_EQ(fresh.get("/healthz").status, 200);
}

TEST(ServiceEndpoints, NotConvergedAndUntrustedAre422WithThePartialAnswer) {
  const HttpResponse nc = client().post("/v1/forward", R"({"alpha_b":0.8858,"alpha_t":0.29,"force_N":44,"max_iterations":1})");
  ASSERT_EQ(nc.status, 422) << nc.body;
  const json j = body_of(nc);
  EXPECT_FALSE(j["error"].get<std::string>().empty());
  EXPECT_FALSE(j["answer"]["converged"].get<bool>());
  EXPECT_EQ(j["answer"]["iterations"], 1);
  // The CLI says exit 3 for the same query.
  EXPECT_EQ(run_cli("solve forward --alpha-b 0.8858 --alpha-t 0.29 --force 44 --max-iterations 1 --table " + paper()).code, 3);
  // Untrusted: the state at 90 deg on the holey table; allowed, it is answered and marked.
  const json q = {{"theta_deg", 90}, {"alpha_b", 0.5}, {"alpha_t", 0.3}, {"table", "holey"}};
  const HttpResponse un = client().post("/v1/state", q.dump());
  ASSERT_EQ(un.status, 422) << un.body;
  EXPECT_FALSE(body_of(un)["answer"]["trusted"].get<bool>());
  EXPECT_TRUE(body_of(un)["answer"]["converged"].get<bool>());
  json allowed = q;
  allowed["allow_untrusted"] = true;
  const HttpResponse ok = client().post("/v1/state", allowed.dump());
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_FALSE(body_of(ok)["trusted"].get<bool>());
  EXPECT_EQ(run_cli("solve state --theta 90 --alpha-b 0.5 --alpha-t 0.3 --table " + holey()).code, 3);
  // In a batch the good answers come back beside the failed one, in order.
  const json good = {{"theta_deg", 70}, {"alpha_b", 0.5}, {"alpha_t", 0.3}, {"table", "holey"}};
  const HttpResponse mixed = client().post("/v1/state", json::array({good, q}).dump());
  ASSERT_EQ(mixed.status, 422);
  const json answers = body_of(mixed)["answer"];
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_TRUE(answers[0]["trusted"].get<bool>());
  EXPECT_FALSE(answers[0].contains("error"));
  EXPECT_TRUE(answers[1].contains("error"));
}
