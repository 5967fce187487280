// The cost of spectral_time_step() against a step, and the steps it allows against the guard's,
// on the scenes' own bonded specimens (Google Benchmark).
//
//   build/bench/bench_time_step [--benchmark_filter=...]
//
// Specimens: the shipped uniaxial rock test (rock_test defaults, seed 1: ~2,160 particles) and
// a single crushing stone of ~300 particles (stone_crushing defaults otherwise, seed 1) after
// 200 steps of their runs (platens touching). Counters: `spectral_over_guard` =
// SpectralTimeStep::time_step / Simulator::critical_time_step(), `allowance_over_guard` the
// same for time_step_with_allowance, `lanczos_iterations`; BM_*Step times one step of the same
// run, so the cost of an estimate is the ratio of the two timings in one session.
#include <benchmark/benchmark.h>

#include <bdem/bdem.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/scenes/stone_crushing.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <memory>
#include <random>

namespace {

bdem::scenes::RockTestRun& rock_run() {
  static std::unique_ptr<bdem::scenes::RockTestRun> run = [] {
    bdem::set_threads(1);
    std::mt19937_64 rng(1);
    bdem::scenes::RockParams p;  // the defaults of the measurement in docs/design.md
    p.dt_fraction = 0.5;
    p.strain_rate = 10;
    auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
    auto r = std::make_unique<bdem::scenes::RockTestRun>(p, bdem::scenes::RockTestKind::uniaxial, std::move(sp));
    for (int k = 0; k < 200; ++k) r->advance();
    return r;
  }();
  return *run;
}

bdem::scenes::StoneCrushRun& stone_run() {
  static std::unique_ptr<bdem::scenes::StoneCrushRun> run = [] {
    bdem::set_threads(1);
    std::mt19937_64 rng(1);
    bdem::scenes::StoneCrushParams p;
    p.particles = 300;
    p.rock.dt_fraction = 0.5;
    p.platen_speed = 0.2;
    auto st = bdem::scenes::make_crush_stone(p, rng);
    bdem::scenes::place_stone(p, st);
    auto r = std::make_unique<bdem::scenes::StoneCrushRun>(p, std::move(st));
    for (int k = 0; k < 200; ++k) r->advance();
    return r;
  }();
  return *run;
}

template <class Run>
void spectral(benchmark::State& state, Run& run) {
  bdem::set_threads(1);
  bdem::SpectralTimeStep st;
  for (auto _ : state) {
    st = bdem::spectral_time_step(run.sim());
    benchmark::DoNotOptimize(st);
  }
  const double guard = double(run.sim().critical_time_step());
  state.counters["particles"] = double(run.sim().system().size());
  state.counters["spectral_over_guard"] = st.time_step / guard;
  state.counters["allowance_over_guard"] = st.time_step_with_allowance / guard;
  state.counters["lanczos_iterations"] = st.iterations;
}

template <class Run>
void one_step(benchmark::State& state, Run& run) {
  bdem::set_threads(1);
  auto sim = run.sim();  // a copy: the benchmark does not move the shared run on
  for (auto _ : state) sim.step();
  state.counters["particles"] = double(sim.system().size());
}

void BM_RockSpectral(benchmark::State& s) { spectral(s, rock_run()); }
void BM_RockStep(benchmark::State& s) { one_step(s, rock_run()); }
void BM_StoneSpectral(benchmark::State& s) { spectral(s, stone_run()); }
void BM_StoneStep(benchmark::State& s) { one_step(s, stone_run()); }

}  // namespace

BENCHMARK(BM_RockSpectral)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RockStep)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_StoneSpectral)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StoneStep)->Unit(benchmark::kMicrosecond)->UseRealTime();

BENCHMARK_MAIN();
