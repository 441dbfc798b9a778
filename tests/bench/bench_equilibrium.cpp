// Forward-query latency and batch throughput of the equilibrium engine on the paper's tables
// (and, per moment balance, on the shipped default table).
// Run on one core, e.g.: taskset -c 0 build/tests/bench_equilibrium --benchmark_repetitions=10
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "equilibrium/answer_json.hpp"
#include "equilibrium/engine.hpp"
#include "equilibrium/json_writer.hpp"
#include "equilibrium/paper_import.hpp"

namespace {

using namespace elbow::eq;

const Engine& engine() {
  static const Engine e(std::make_shared<TableForceSource>(import_paper_csv(std::string(ELBOW_TEST_DATA) +
                                                                            "/paper_force_tables.csv")));
  return e;
}

// One interpolant evaluation of both muscles (the inner kernel of every solver).
void BM_ForceEvaluate(benchmark::State& state) {
  const auto& src = engine().source();
  double th = 57.3;
  for (auto _ : state) {
    benchmark::DoNotOptimize(src.evaluate(th, 0.8858, 0.29));
    th = th < 140 ? th + 0.37 : 12.0;
  }
}
BENCHMARK(BM_ForceEvaluate);

// Table 5 step 1 (α_B = 0.8858, α_T = 0.29, F = 44 N) from θ⁽⁰⁾ = 60°, per method.
void BM_ForwardQuery(benchmark::State& state) {
  SolveOptions o;
  o.method = static_cast<Method>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(engine().forward({0.8858, 0.29, 44.0}, o));
  state.SetLabel(method_name(o.method));
}
BENCHMARK(BM_ForwardQuery)->DenseRange(0, 3);

// Many different forward queries in one process (what `--batch` does, minus I/O).
void BM_ForwardBatch(benchmark::State& state) {
  std::vector<ForwardQuery> qs;
  for (int i = 0; i < 1000; ++i) qs.push_back({0.05 + 0.9 * (i % 37) / 36.0, 0.1 + 0.8 * (i % 11) / 10.0, 10.0 + (i % 7) * 8.0});
  SolveOptions o;
  for (auto _ : state)
    for (const auto& q : qs) benchmark::DoNotOptimize(engine().forward(q, o));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(qs.size()));
}
BENCHMARK(BM_ForwardBatch)->Unit(benchmark::kMillisecond);

// One forward answer as text, by the DOM-free writer (what batches answer with) and by
// nlohmann's DOM and dump (what a single query answers with).
void BM_AnswerJsonText(benchmark::State& state) {
  const Answer a = engine().forward({0.8858, 0.29, 44.0}, {});
  std::string out;
  for (auto _ : state) {
    out.clear();
    JsonWriter w(out);
    write_answer_json(a, w);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_AnswerJsonText);

void BM_AnswerJsonDom(benchmark::State& state) {
  const Answer a = engine().forward({0.8858, 0.29, 44.0}, {});
  for (auto _ : state) benchmark::DoNotOptimize(answer_to_json(a).dump());
}
BENCHMARK(BM_AnswerJsonDom);

// Table 5 step 1 on the shipped default table (it has hinge moments), newton from 60°, in the
// lever-arm (0) and the continuum (1) balance: the continuum one interpolates two more surfaces.
void BM_ForwardMoment(benchmark::State& state) {
  static const Engine e = Engine::from_table(std::string(ELBOW_SOURCE_DIR) + "/data/elbow_table.h5");
  SolveOptions o;
  o.moment = static_cast<MomentMode>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(e.forward({0.8858, 0.29, 44.0}, o));
  state.SetLabel(moment_mode_name(o.moment));
}
BENCHMARK(BM_ForwardMoment)->DenseRange(0, 1);

}  // namespace

BENCHMARK_MAIN();
