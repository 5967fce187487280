// Microbenchmarks of the force kernels and whole steps (Google Benchmark).
//
//   build/bench/bench_kernels [--benchmark_filter=...]
//
// Scenes: the dense box of docs/performance.md, monodisperse spheres r = 1 mm, density
// 2650 kg/m^3, k = 1e5 N/m, e = 0.5, gravity, closed box, dt = 1e-6 s, skin 0.1 d. The packing
// is read from $BDEM_BENCH_PACKING_DIR/packing-N.txt when that file exists (written by
// `settle --save-packing`, see bench/run_performance.sh); otherwise a dense jittered lattice is
// built and briefly relaxed (not settled: the label says so).
#include <benchmark/benchmark.h>

#include <bdem/bdem.hpp>
#include <bdem/io/packing.hpp>
#include <bdem/scenes/settle.hpp>

#include <cstdlib>
#include <filesystem>
#include <map>

namespace {

using S = double;
constexpr S kRadius = 1e-3, kDensity = 2650, kStiffness = 1e5, kRestitution = 0.5, kDt = 1e-6;
constexpr S kSkin = 0.1 * 2 * kRadius;

struct BoxConfig : bdem::DefaultConfig<S> {  // half Verlet lists
  using neighbor = bdem::HalfVerletList<S>;
};
struct FullListConfig : bdem::DefaultConfig<S> {
  using neighbor = bdem::VerletList<S>;
};
// Full lists, as the hand-written loop below, so the two differ only in the composition.
struct NoWallConfig : bdem::DefaultConfig<S> {
  using neighbor = bdem::VerletList<S>;
  using walls = bdem::NoWalls<S>;
};

struct DenseBox {
  bdem::System<S> system;
  bdem::PlaneWalls<S> walls;
  bool settled = false;
};

/// The dense box with n particles (cached per n).
const DenseBox& dense_box(std::size_t n) {
  static std::map<std::size_t, DenseBox> cache;
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  DenseBox box;
  const char* dir = std::getenv("BDEM_BENCH_PACKING_DIR");
  const std::filesystem::path file = dir ? std::filesystem::path(dir) / ("packing-" + std::to_string(n) + ".txt") : "";
  if (dir && std::filesystem::exists(file)) {
    const auto pk = bdem::io::read_packing(file);
    for (std::size_t i = 0; i < pk.x.size(); ++i) box.system.add(pk.x[i], S(pk.r[i]), kDensity);
    box.walls.add_box(pk.box_lo, pk.box_hi, kStiffness, kRestitution);
    box.settled = true;
  } else {
    bdem::scenes::SettleParams p;
    p.particles = n;
    p.radius_min = p.radius_max = kRadius;
    p.lattice_spacing = 1.001;
    std::mt19937_64 rng(7);
    auto setup = bdem::scenes::make_settle<S>(p, rng);
    bdem::Simulator<BoxConfig> sim(std::move(setup.system),
                                   {.neighbor = bdem::HalfVerletList<S>(kSkin), .contact = {kStiffness, kRestitution}, .walls = setup.walls});
    sim.set_time_step(kDt);
    sim.run(2000);
    box.walls = sim.walls();
    box.system = std::move(sim).release_system();
  }
  return cache.emplace(n, std::move(box)).first->second;
}

template <class Config>
auto make_sim(const DenseBox& box) {
  using Sim = bdem::Simulator<Config>;
  typename Sim::Parts parts{.neighbor = typename Sim::neighbor_type(kSkin), .contact = {kStiffness, kRestitution}};
  if constexpr (Sim::has_walls) parts.walls = box.walls;
  Sim sim(box.system, std::move(parts));
  sim.set_time_step(kDt);
  sim.compute_forces();
  return sim;
}

void label(benchmark::State& state, const DenseBox& box, double z) {
  state.SetLabel(std::string(box.settled ? "settled packing" : "relaxed lattice (not settled)") +
                 ", threads=" + std::to_string(bdem::max_threads()) + ", z=" + std::to_string(z).substr(0, 4));
}

/// Whole step of the dense box: items = particle-steps.
void BM_Step(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  auto sim = make_sim<BoxConfig>(box);
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  label(state, box, sim.mean_coordination());
}
BENCHMARK(BM_Step)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same step with full Verlet lists (each pair evaluated twice, no pair-force array).
void BM_StepFullLists(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  auto sim = make_sim<FullListConfig>(box);
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  label(state, box, sim.mean_coordination());
}
BENCHMARK(BM_StepFullLists)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

/// Contact kernel only (forces from fixed neighbor lists): items = candidate pair evaluations.
void BM_ContactKernel(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  auto sim = make_sim<NoWallConfig>(box);
  for (auto _ : state) sim.compute_forces();
  const double pairs = sim.neighbor().mean_list_length() * double(n);
  state.SetItemsProcessed(static_cast<int64_t>(double(state.iterations()) * pairs));
  label(state, box, sim.mean_coordination());
}
BENCHMARK(BM_ContactKernel)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

/// Verlet list build from scratch: items = particles binned and listed.
void BM_NeighborBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  bdem::VerletList<S> list(kSkin);
  for (auto _ : state) {
    list.invalidate();
    list.update(box.system);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
}
BENCHMARK(BM_NeighborBuild)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

/// "Pays nothing for what it does not use": the Simulator with `walls = NoWalls` against a
/// hand-written velocity-Verlet loop over the same Verlet list without walls. Same physics, same
/// arithmetic; the ratio of the two is the cost of the composition.
void BM_NoWallsSimulator(benchmark::State& state) {
  bdem::set_threads(1);
  const DenseBox& box = dense_box(10000);
  auto sim = make_sim<NoWallConfig>(box);
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 10000);
}
BENCHMARK(BM_NoWallsSimulator)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NoWallsHandWritten(benchmark::State& state) {
  bdem::set_threads(1);
  const DenseBox& box = dense_box(10000);
  bdem::System<S> s = box.system;
  bdem::VerletList<S> list(kSkin);
  const bdem::LinearSpringDashpot<S> law(kStiffness, kRestitution);
  const bdem::Vec3<S> g(0, 0, -9.81);
  const std::size_t n = s.size();
  auto forces = [&] {
    list.update(s);
    for (std::size_t i = 0; i < n; ++i) {
      const bdem::Vec3<S> xi = s.x[i], vi = s.v[i];
      const S ri = s.radius[i], imi = s.inv_mass[i];
      bdem::Vec3<S> fi = s.mass[i] * g;
      list.for_each_candidate(bdem::Index(i), [&](bdem::Index j) {
        const bdem::Vec3<S> d = xi - s.x[j];
        const S rs = ri + s.radius[j], r2 = d.squaredNorm();
        if (r2 >= rs * rs) return;
        const S dist = std::sqrt(r2);
        const bdem::Vec3<S> nrm = d / dist;
        fi += law.force(rs - dist, -(vi - s.v[j]).dot(nrm), imi + s.inv_mass[j]) * nrm;
      });
      s.f[i] = fi;
    }
  };
  forces();
  const S h = 0.5 * kDt;
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) {
      s.v[i] += h * s.inv_mass[i] * s.f[i];
      s.x[i] += kDt * s.v[i];
    }
    forces();
    for (std::size_t i = 0; i < n; ++i) s.v[i] += h * s.inv_mass[i] * s.f[i];
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 10000);
}
BENCHMARK(BM_NoWallsHandWritten)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
