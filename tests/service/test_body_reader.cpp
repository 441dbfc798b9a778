// The streaming reader of solve bodies against the DOM path (parse_solve_body): on random
// batches both give the same queries, bit for bit; on every documented kind of bad input the
// reader declines (so the DOM path's 400 names the field), and on random mutations of a good
// body it never accepts what the DOM path refuses or reads anything differently.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "equilibrium/json_writer.hpp"
#include "service/body_reader.hpp"
#include "service/query_fields.hpp"

namespace elbow::service {
namespace {

using nlohmann::json;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }
std::uint64_t bits(const std::optional<double>& x) { return x ? bits(*x) : 0x7ff8dead0000beefull; }

void expect_same(const SolveQuery& a, const SolveQuery& b) {
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(bits(a.forward.alpha_b), bits(b.forward.alpha_b));
  EXPECT_EQ(bits(a.forward.alpha_t), bits(b.forward.alpha_t));
  EXPECT_EQ(bits(a.forward.force_N), bits(b.forward.force_N));
  EXPECT_EQ(a.inverse.muscle, b.inverse.muscle);
  EXPECT_EQ(bits(a.inverse.theta_deg), bits(b.inverse.theta_deg));
  EXPECT_EQ(bits(a.inverse.alpha_other), bits(b.inverse.alpha_other));
  EXPECT_EQ(bits(a.inverse.force_N), bits(b.inverse.force_N));
  EXPECT_EQ(bits(a.state.theta_deg), bits(b.state.theta_deg));
  EXPECT_EQ(bits(a.state.alpha_b), bits(b.state.alpha_b));
  EXPECT_EQ(bits(a.state.alpha_t), bits(b.state.alpha_t));
  const eq::SolveOptions &p = a.options, &q = b.options;
  EXPECT_EQ(p.method, q.method);
  EXPECT_EQ(p.moment, q.moment);
  EXPECT_EQ(bits(p.tol_Nmm), bits(q.tol_Nmm));
  EXPECT_EQ(bits(p.theta0_deg), bits(q.theta0_deg));
  EXPECT_EQ(bits(p.theta1_deg), bits(q.theta1_deg));
  EXPECT_EQ(bits(p.alpha1), bits(q.alpha1));
  EXPECT_EQ(p.history, q.history);
  EXPECT_EQ(p.allow_untrusted, q.allow_untrusted);
  EXPECT_EQ(p.max_iterations, q.max_iterations);
  EXPECT_EQ(p.beyond_grid, q.beyond_grid);
  EXPECT_EQ(a.live, b.live);
  EXPECT_EQ(a.no_live_fallback, b.no_live_fallback);
  EXPECT_EQ(a.table, b.table);
}

// Both paths on one body: the reader's answer, when it gives one, is the DOM path's.
// Returns whether the reader took the body.
bool expect_paths_agree(eq::Scenario scenario, const std::string& body) {
  bool fast_array = false, dom_array = false;
  const auto fast = read_flat_body(scenario, body, &fast_array);
  std::vector<SolveQuery> dom;
  try {
    dom = parse_solve_body(scenario, body, &dom_array);
  } catch (const FieldError&) {
    EXPECT_FALSE(fast.has_value()) << "the reader took a body the DOM path refuses: " << body;
    return false;
  } catch (const InputError&) {
    EXPECT_FALSE(fast.has_value()) << "the reader took a body the DOM path refuses: " << body;
    return false;
  }
  if (!fast) return false;
  EXPECT_EQ(fast_array, dom_array);
  EXPECT_EQ(fast->size(), dom.size());
  for (std::size_t i = 0; i < std::min(fast->size(), dom.size()); ++i) expect_same((*fast)[i], dom[i]);
  return true;
}

std::string random_forward_body(std::mt19937_64& rng, int n, bool options) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), force(-80.0, 120.0), angle(10.0, 150.0);
  const char* spaces[] = {"", " ", "\n\t", "\r\n  "};
  auto ws = [&] { return std::string(spaces[rng() % 4]); };
  std::string body = ws() + "[";
  for (int i = 0; i < n; ++i) {
    if (i) body += ws() + "," + ws();
    body += "{" + ws();
    auto number = [&](const char* key, double x, bool last = false) {
      body += std::string("\"") + key + "\"" + ws() + ":" + ws();
      if (rng() % 5 == 0)
        body += std::to_string(static_cast<int>(x));  // an integer literal
      else
        eq::append_json_number(body, x);
      if (!last) body += ws() + "," + ws();
    };
    number("alpha_b", unit(rng));
    number("force_N", force(rng));
    if (options) {
      const char* methods[] = {"secant", "newton", "brent", "praxis", "interp"};
      body += std::string("\"method\":\"") + methods[rng() % 4] + "\",";
      number("theta0", angle(rng));
      body += std::string("\"allow_untrusted\":") + (rng() % 2 ? "true" : "false") + ",";
      body += "\"max_iterations\":" + std::to_string(1 + rng() % 200) + ",";
      number("tol", 1e-6 + unit(rng));
      if (rng() % 3 == 0) body += "\"moment\":\"continuum\",";
    }
    number("alpha_t", unit(rng), true);
    body += ws() + "}";
  }
  return body + ws() + "]" + ws();
}

TEST(BodyReader, RandomBatchesReadAsTheDomReadsThem) {
  std::mt19937_64 rng(7);
  for (int k = 0; k < 300; ++k) {
    const std::string body = random_forward_body(rng, 1 + static_cast<int>(rng() % 40), k % 2 == 1);
    EXPECT_TRUE(expect_paths_agree(eq::Scenario::forward, body)) << body;
  }
}

TEST(BodyReader, OneObjectAndOtherScenarios) {
  EXPECT_TRUE(expect_paths_agree(eq::Scenario::forward, R"( {"alpha_b":0.8858,"alpha_t":0.29,"force_N":44} )"));
  EXPECT_TRUE(expect_paths_agree(eq::Scenario::state, R"([{"theta_deg":70,"alpha_b":0.5,"alpha_t":0.3}])"));
  EXPECT_TRUE(expect_paths_agree(eq::Scenario::inverse,
                                 R"({"muscle":"biceps","theta_deg":70.5,"alpha_t":0.3,"force_N":-3e1,"alpha1":0.4})"));
  EXPECT_TRUE(expect_paths_agree(eq::Scenario::forward,
                                 R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"table":"paper","no_live_fallback":true})"));
}

// Every kind of bad input of docs/service.md: the reader declines, the DOM path names the field.
TEST(BodyReader, BadInputIsLeftToTheDomPathWhichNamesTheField) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"alpha_b": 0.5,)", ""},
      {"[]", ""},
      {"42", ""},
      {R"([{"alpha_b":0.5,"alpha_t":0.3,"force_N":10}] x)", ""},
      {R"([{"alpha_b":0.5,"alpha_t":0.3,"force_N":10},])", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":01})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":1.})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":.5})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":+5})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":NaN})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":Infinity})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":1e999})", ""},
      {R"({"alpha_b":0.5,"alpha_t":0.3})", "force_N"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"colour":1})", "colour"},
      {R"({"alpha_b":"0.5","alpha_t":0.3,"force_N":10})", "alpha_b"},
      {R"({"alpha_b":null,"alpha_t":0.3,"force_N":10})", "alpha_b"},
      {R"({"alpha_b":[0.5],"alpha_t":0.3,"force_N":10})", "alpha_b"},
      {R"({"alpha_b":1.5,"alpha_t":0.3,"force_N":10})", "alpha_b"},
      {R"({"alpha_b":-1e-300,"alpha_t":0.3,"force_N":10})", "alpha_b"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"theta0":5})", "theta0"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"method":"bisect"})", "method"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"history":1})", "history"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"max_iterations":2.5})", "max_iterations"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"theta_deg":60})", "theta_deg"},
      {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"live":true,"no_live_fallback":true})", "live"},
      {R"([{"alpha_b":0.5,"alpha_t":0.3,"force_N":10},{"alpha_b":0.5,"force_N":10}])", "[1].alpha_t"},
      {R"([{"alpha_b":0.5,"alpha_t":0.3,"force_N":10},{"alpha_b":0.5,"alpha_t":2,"force_N":10}])", "[1].alpha_t"},
  };
  for (const auto& [body, field] : cases) {
    bool was_array = false;
    EXPECT_FALSE(read_flat_body(eq::Scenario::forward, body, &was_array).has_value()) << body;
    try {
      parse_solve_body(eq::Scenario::forward, body, &was_array);
      ADD_FAILURE() << "accepted: " << body;
    } catch (const FieldError& e) {
      EXPECT_EQ(e.field(), field) << body << ": " << e.what();
    }
  }
}

// What the reader leaves to the DOM path although it is good JSON: the DOM path answers it.
TEST(BodyReader, EscapesNestingAndRepeatsAreTheDomPaths) {
  for (const char* body : {R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"method":"n\u0065wton"})",
                           R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"alpha_b":0.25})",
                           R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"table":"p\u00e4per"})",
                           R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":123456789012345678901234567890})"}) {
    bool was_array = false;
    EXPECT_FALSE(read_flat_body(eq::Scenario::forward, body, &was_array).has_value()) << body;
    EXPECT_NO_THROW(parse_solve_body(eq::Scenario::forward, body, &was_array)) << body;
  }
}

// Random byte edits of good bodies: whenever the reader takes one, the DOM path reads the same.
TEST(BodyReader, MutatedBodiesNeverDisagree) {
  std::mt19937_64 rng(11);
  const std::string alphabet = "{}[],:\" \n0123456789.eE+-truefalsnalpha_bforce_Nmethod\\\x80\x01";
  int taken = 0;
  for (int k = 0; k < 20000; ++k) {
    std::string body = random_forward_body(rng, 1 + static_cast<int>(rng() % 3), k % 2 == 1);
    for (int e = 0, edits = 1 + static_cast<int>(rng() % 3); e < edits; ++e) {
      const std::size_t at = rng() % (body.size() + 1);
      switch (rng() % 3) {
        case 0: body.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        case 1: if (at < body.size()) body.erase(at, 1); break;
        default: if (at < body.size()) body[at] = alphabet[rng() % alphabet.size()]; break;
      }
    }
    taken += expect_paths_agree(eq::Scenario::forward, body);
  }
  EXPECT_GT(taken, 100);  // the mutations also leave bodies the reader takes
}

}  // namespace
}  // namespace elbow::service
