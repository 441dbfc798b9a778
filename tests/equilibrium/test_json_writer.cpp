// The DOM-free JSON writer and the answer's text form: doubles read back bit for bit, strings
// read back as written, and write_answer_json says exactly what answer_to_json says, for
// every scenario and every optional part of an answer.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

#include "equilibrium/answer_json.hpp"
#include "equilibrium/json_writer.hpp"
#include "fixtures.hpp"

namespace elbow::eq {
namespace {

using nlohmann::json;
using testing::paper_engine;

void expect_round_trip(double x) {
  std::string s;
  append_json_number(s, x);
  const json j = json::parse(s);
  ASSERT_TRUE(j.is_number_float()) << s;  // a double stays a double for the reader, 44 as 44.0
  EXPECT_EQ(std::bit_cast<std::uint64_t>(j.get<double>()), std::bit_cast<std::uint64_t>(x)) << s;
}

TEST(JsonWriter, DoublesReadBackBitForBit) {
  for (double x : {0.0, -0.0, 1.0, -44.0, 0.1, 1e-5, 1e21, 1e22, 123456789012345678.0, 5e-324, 2.2250738585072014e-308,
                   std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), 60.0 + 1e-13})
    expect_round_trip(x);
  std::mt19937_64 rng(20261218);
  for (int k = 0; k < 200000; ++k) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) expect_round_trip(x);
  }
  std::uniform_real_distribution<double> angle(10.0, 150.0);
  for (int k = 0; k < 100000; ++k) expect_round_trip(angle(rng));
}

TEST(JsonWriter, NonFiniteIsNullAsInTheDom) {
  for (double x : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    std::string s;
    append_json_number(s, x);
    EXPECT_EQ(s, json(x).dump());
  }
}

TEST(JsonWriter, StringsReadBackAsWritten) {
  std::string all;
  for (int c = 1; c < 256; ++c) all += static_cast<char>(c < 128 ? c : 'x');
  for (const std::string& s : {std::string(), std::string("plain"), std::string("q\"uote\\back"), all,
                               std::string("tab\there\nnew line \x01\x1f"), std::string("\xce\xb8 = 60\xc2\xb0")}) {
    std::string out;
    append_json_string(out, s);
    EXPECT_EQ(json::parse(out).get<std::string>(), s) << out;
  }
}

TEST(JsonWriter, CommasAndNesting) {
  std::string out = "x";
  {
    JsonWriter w(out);
    w.begin_object();
    w.key("a").integer(-3);
    w.key("b").begin_array();
    w.number(1.5);
    w.begin_object();
    w.end_object();
    w.boolean(true);
    w.string("s\"");
    w.end_array();
    w.key("c").raw("null");
    w.end_object();
    w.begin_array();
    w.end_array();
  }
  EXPECT_EQ(out, "x"  R"({"a":-3,"b":[1.5,{},true,"s\""],"c":null},[])");
}

void expect_same_json(const Answer& a) {
  std::string text;
  {
    JsonWriter w(text);
    write_answer_json(a, w);
  }
  // The same keys and values, each double bit for bit (both dumps are of the same doubles;
  // a NaN is null in both, where == on the DOM would say NaN != null).
  EXPECT_EQ(json::parse(text).dump(), answer_to_json(a).dump()) << text;
}

TEST(AnswerJson, TextAndDomAgreeForEveryScenario) {
  const Engine e = paper_engine();
  SolveOptions o;
  o.history = true;
  expect_same_json(e.forward({0.8858, 0.29, 44.0}, o));
  o.method = Method::interp;
  expect_same_json(e.forward({0.8858, 0.29, 44.0}, o));
  expect_same_json(e.inverse({Muscle::biceps, 70.0, 0.29, 22.0}, o));
  o.method = Method::secant;
  expect_same_json(e.inverse({Muscle::triceps, 70.0, 0.8858, 22.0}, o));
  expect_same_json(e.state({70.0, 0.8858, 0.29}, {}));
  for (const Answer& a : e.series({{0.0, 0.8858, 0.29, 44.0}, {0.1, 0.5, 0.29, 30.0}}, o)) expect_same_json(a);

  Answer live = e.forward({0.5, 0.3, 20.0}, {});
  live.prediction = Prediction{61.5, -120.25, 4, true, true, 1e-6};
  live.source = "live";
  live.fe_solves = 7;
  expect_same_json(live);
  live.prediction = Prediction{};
  live.moment_Nmm = std::numeric_limits<double>::quiet_NaN();
  expect_same_json(live);
}

TEST(AnswerJson, ErrorIsTheLastKey) {
  const Answer a = paper_engine().forward({0.8858, 0.29, 44.0}, {});
  std::string text;
  {
    JsonWriter w(text);
    write_answer_json(a, w, "why \"not\"");
  }
  json expected = answer_to_json(a);
  expected["error"] = "why \"not\"";
  EXPECT_EQ(json::parse(text), expected);
  EXPECT_NE(text.find(R"(,"error":"why \"not\""})"), std::string::npos) << text;
}

}  // namespace
}  // namespace elbow::eq
