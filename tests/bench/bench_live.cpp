// A warm live FE solve on the shipped model (default mesh, contact on): from a converged state
// with its own LU factors at hand, as the live source and the tabulator's walk have them, to a
// nearby (θ, α). The start is the reference state of docs/model.md §7 (θ = 70°, α_B = 0.8858,
// α_T = 0.29), reached once by a cold solve outside the timing. Not run by CTest:
//
//   build/tests/bench_live --benchmark_filter=BM_LiveWarmStep
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "model/model_config.hpp"
#include "model/muscle_model.hpp"
#include "model/validate_model.hpp"

namespace {

using elbow::model::MuscleModel;
using elbow::model::MuscleState;

constexpr double kTheta = 70.0;

const elbow::model::LoadedModel& shipped() {
  static const elbow::model::LoadedModel m =
      elbow::model::load_model_config(std::string(ELBOW_SOURCE_DIR) + "/data/upper_limb.toml");
  return m;
}

struct Start {
  std::unique_ptr<MuscleModel> model;
  Eigen::VectorXd U;
  double alpha = 0.0;
};

// One model per muscle, at the reference state.
Start& start(int muscle) {
  static Start s[2];
  Start& st = s[muscle];
  if (!st.model) {
    st.alpha = muscle == 0 ? 0.8858 : 0.29;
    st.model = std::make_unique<MuscleModel>(shipped().config, muscle == 0 ? "biceps" : "triceps");
    if (!st.model->solve(kTheta, st.alpha).converged) return st;
    st.U = st.model->solver().state();
  }
  return st;
}

// range(0): muscle (0 biceps, 1 triceps); range(1): step kind (0: Δθ = 0.05°, 1: Δθ = 1°,
// 2: Δα = 0.05).
void BM_LiveWarmStep(benchmark::State& state) {
  Start& st = start(int(state.range(0)));
  if (st.U.size() == 0) {
    state.SkipWithError("the cold solve to the reference state did not converge");
    return;
  }
  const int kind = int(state.range(1));
  const double theta = kTheta + (kind == 0 ? 0.05 : kind == 1 ? 1.0 : 0.0);
  const double alpha = st.alpha + (kind == 2 ? 0.05 : 0.0);
  MuscleState s;
  for (auto _ : state) {
    state.PauseTiming();
    const bool at_start = st.model->restart_at(st.U, kTheta, st.alpha);  // factorises at the start
    state.ResumeTiming();
    if (!at_start) {
      state.SkipWithError("the reference state did not re-converge");
      return;
    }
    s = st.model->solve(theta, alpha);
    if (!s.converged) {
      state.SkipWithError(s.failure.c_str());
      return;
    }
  }
  state.counters["newton_iterations"] = s.newton_iterations;
  state.SetLabel(std::string(state.range(0) == 0 ? "biceps" : "triceps") +
                 (kind == 0 ? " dtheta 0.05" : kind == 1 ? " dtheta 1" : " dalpha 0.05"));
}
BENCHMARK(BM_LiveWarmStep)
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
