// Microbenchmarks of the force kernels and whole steps (Google Benchmark).
//
//   build/bench/bench_kernels [--benchmark_filter=...]
//
// BM_StepFriction is BM_Step with the frictional contact law (the cost of a contact history);
// BM_StepLockedSpin the same on spheres that do not spin (Config::locked_spin).
//
// Scenes: the dense box of docs/performance.md, monodisperse spheres r = 1 mm, density
// 2650 kg/m^3, k = 1e5 N/m, e = 0.5, gravity, closed box, dt = 1e-6 s, skin 0.1 d. The packing
// is read from $BDEM_BENCH_PACKING_DIR/packing-N.txt when that file exists (written by
// `settle --save-packing`, see bench/run_performance.sh); otherwise a dense jittered lattice is
// built and briefly relaxed (not settled: the label says so).
//
// Bonded specimen (issue 3, docs/performance.md "Bonded specimen"): the uniaxial test of
// scenes/rock_test.hpp with the shipped defaults (RockParams{}) on a cylinder, D = 20 mm,
// H = 40 mm, carved from the packing $BDEM_BENCH_PACKING_DIR/rock-cylinder-packing.txt (written
// by `rock_test --shape cylinder --particles 5730 --save-packing FILE`, seed 1, about 4,500
// spheres in the cylinder) and bonded with seed 1 as rock_test does; without that file the
// packing is made here (several minutes). The specimen is relaxed (relax_steps) once, then:
//   BM_BondKernel          the bond phase alone (force of every intact bond, strength test of
//                          the progressive failure model): items = bond evaluations;
//   BM_BondedUniaxialStep  RockTestRun::advance() of the loading phase (platen at constant
//                          strain rate, contacts, bonds, walls, breaks, sampling): items =
//                          particle-steps. Fixed iteration count (BDEM_BENCH_UCS_STEPS, default
//                          2000 loading steps from the start of loading, as the peer runs).
// With $BDEM_BENCH_SPECIMEN_OUT set, the relaxed specimen at the start of loading is written
// there (format in bench/peers/specimen_io.py) for the ESyS-Particle run of bench/peers.
#include <benchmark/benchmark.h>

#include <bdem/bdem.hpp>
#include <bdem/io/atomic_file.hpp>
#include <bdem/io/packing.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/scenes/settle.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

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

/// The same step with Coulomb friction (CoulombSpringDashpot, mu = 0.5, k_t = 2/7 k): contact
/// history per pair, torques and spin. Against BM_Step in the same run: the cost of friction.
struct FrictionBoxConfig : bdem::DefaultConfig<S> {
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<S>;
  using contact = bdem::CoulombSpringDashpot<S>;
};
void BM_StepFriction(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  bdem::Simulator<FrictionBoxConfig> sim(bdem::with_rotation<true>(box.system), {.neighbor = bdem::HalfVerletList<S>(kSkin),
                                                                                 .contact = {kStiffness, kRestitution, S(0.5)},
                                                                                 .walls = box.walls});
  sim.set_time_step(kDt);
  sim.compute_forces();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  label(state, box, sim.mean_coordination());
}
BENCHMARK(BM_StepFriction)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same frictional step on spheres that do not spin (Config::locked_spin, the friction of
/// the bonded stones in the sleeper and the oedometer): contact history, no rotation state, no
/// torques. Against BM_Step and BM_StepFriction in the same run.
struct LockedSpinBoxConfig : bdem::DefaultConfig<S> {
  static constexpr bool locked_spin = true;
  using neighbor = bdem::HalfVerletList<S>;
  using contact = bdem::CoulombSpringDashpot<S>;
};
void BM_StepLockedSpin(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  bdem::set_threads(static_cast<int>(state.range(1)));
  const DenseBox& box = dense_box(n);
  bdem::Simulator<LockedSpinBoxConfig> sim(box.system, {.neighbor = bdem::HalfVerletList<S>(kSkin),
                                                        .contact = {kStiffness, kRestitution, S(0.5)},
                                                        .walls = box.walls});
  sim.set_time_step(kDt);
  sim.compute_forces();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  label(state, box, sim.mean_coordination());
}
BENCHMARK(BM_StepLockedSpin)->ArgsProduct({{10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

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

// ---- bonded specimen (issue 3) -------------------------------------------------------------

using bdem::scenes::RockParams;
using bdem::scenes::RockTestKind;
using bdem::scenes::RockTestRun;

RockParams bonded_params() {
  RockParams p;  // the shipped defaults, with the time step and strain rate of the measurement in
                 // docs/performance.md (the defaults until 2026-12-13; the step's cost does not depend on them)
  p.dt_fraction = 0.5;
  p.strain_rate = 10;
  p.shape = bdem::scenes::SpecimenShape::cylinder;
  p.particles = 5730;  // in the packing box; about 4,500 of them lie in the cylinder
  return p;
}

/// Writes the test state for the peer code: platens, time step, contact and bond parameters,
/// particles and intact bonds (SI units; bench/peers/specimen_io.py reads it).
void write_bonded_specimen(const std::filesystem::path& file, const RockTestRun& run) {
  const auto& sim = run.sim();
  const auto& X = sim.system();
  const auto& B = sim.bonds();
  const auto& W = sim.walls();
  const auto& st = run.state();
  bdem::io::write_file_atomically(file, [&](std::ostream& os) {
    os.precision(17);
    os << "# bdem bonded specimen v1\n";
    os << "time_step " << sim.time_step() << "\n";
    os << "density " << run.params().density << "\n";
    os << "platen_bottom_z " << W[st.bottom].point.z() << "\n";
    os << "platen_top_z " << W[st.top].point.z() << "\n";
    os << "platen_velocity " << -W[st.top].velocity.z() << "\n";
    os << "platen_stiffness " << W[st.top].law.stiffness() << "\n";
    os << "contact_stiffness " << sim.contact().stiffness() << "\n";
    os << "contact_restitution " << sim.contact().restitution() << "\n";
    os << "skin " << sim.neighbor().skin() << "\n";
    os << "particles " << X.size() << "\n";
    for (std::size_t i = 0; i < X.size(); ++i)
      os << X.x[i].x() << ' ' << X.x[i].y() << ' ' << X.x[i].z() << ' ' << X.radius[i] << ' ' << X.v[i].x() << ' '
         << X.v[i].y() << ' ' << X.v[i].z() << '\n';
    os << "bonds " << B.alive_count() << "  # i j stiffness damping rest_length tensile compressive breakable\n";
    for (std::size_t b = 0; b < B.size(); ++b) {
      if (!B.alive[b]) continue;
      os << B.i[b] << ' ' << B.j[b] << ' ' << B.stiffness[b] << ' ' << B.damping[b] << ' '
         << B.reference(b, X.radius[B.i[b]] + X.radius[B.j[b]]) << ' ' << B.tensile_strength[b] << ' '
         << B.compressive_strength[b] << ' ' << int(B.breakable[b]) << '\n';
    }
  });
}

/// The bonded cylinder before its test (made once; clusters drawn with rock_test's default seed).
const bdem::scenes::Specimen<double>& bonded_specimen() {
  static std::unique_ptr<bdem::scenes::Specimen<double>> sp;
  if (sp) return *sp;
  const RockParams p = bonded_params();
  std::mt19937_64 rng(1);  // rock_test's default --seed
  bdem::scenes::RockPacking<double> pk;
  const char* dir = std::getenv("BDEM_BENCH_PACKING_DIR");
  const std::filesystem::path file = dir ? std::filesystem::path(dir) / "rock-cylinder-packing.txt" : "";
  if (dir && std::filesystem::exists(file)) {
    const auto f = bdem::io::read_packing(file);
    pk.box_lo = f.box_lo;
    pk.box_hi = f.box_hi;
    for (std::size_t i = 0; i < f.x.size(); ++i) pk.system.add(f.x[i], f.r[i], p.density);
  } else {
    pk = bdem::scenes::make_rock_packing<double>(p, RockTestKind::uniaxial, rng);
  }
  sp = std::make_unique<bdem::scenes::Specimen<double>>(bdem::scenes::make_specimen_from<double>(p, RockTestKind::uniaxial, pk, rng));
  return *sp;
}

/// The relaxed bonded cylinder at the start of loading (made once).
const RockTestRun& bonded_run() {
  static std::unique_ptr<RockTestRun> run;
  if (run) return *run;
  const RockParams p = bonded_params();
  const auto& sp = bonded_specimen();
  bdem::set_threads(1);
  run = std::make_unique<RockTestRun>(p, RockTestKind::uniaxial, sp);
  while (run->steps_done() <= p.relax_steps) run->advance();  // relaxation, then the first loading step
  if (const char* out = std::getenv("BDEM_BENCH_SPECIMEN_OUT")) write_bonded_specimen(out, *run);
  return *run;
}

/// The same cylinder with shear bonds (k_t = 0.3 k, cohesion = tensile strength, mu_b = 0.5;
/// frictionless contacts), relaxed at the guard's step x 0.5 (made once).
const bdem::scenes::RockShearTestRun& bonded_shear_run() {
  static std::unique_ptr<bdem::scenes::RockShearTestRun> run;
  if (run) return *run;
  RockParams p = bonded_params();
  p.time_step_method = bdem::scenes::TimeStepMethod::guard;
  p.bond_shear_stiffness_ratio = 0.3;
  p.bond_cohesion_ratio = 1.0;
  p.bond_friction = 0.5;
  bdem::set_threads(1);
  run = std::make_unique<bdem::scenes::RockShearTestRun>(p, RockTestKind::uniaxial, bonded_specimen());
  while (run->steps_done() <= p.relax_steps) run->advance();
  return *run;
}

template <class Run>
std::string bonded_label(const Run& run) {
  const auto& sim = run.sim();
  return "cylinder N=" + std::to_string(sim.system().size()) + ", bonds=" + std::to_string(sim.bonds().alive_count()) +
         ", dt=" + std::to_string(sim.time_step() * 1e9).substr(0, 6) + " ns, threads=" + std::to_string(bdem::max_threads());
}

/// Bond phase alone: items = bond evaluations (intact bonds).
void BM_BondKernel(benchmark::State& state) {
  const RockTestRun& base = bonded_run();
  bdem::set_threads(static_cast<int>(state.range(0)));
  bdem::scenes::RockSim sim = base.sim();
  for (auto _ : state) {
    sim.compute_bond_forces();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(sim.bonds().alive_count()));
  state.SetLabel(bonded_label(base));
}
BENCHMARK(BM_BondKernel)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

/// The bond phase of shear bonds (ShearBondStore: tangential springs, torques; a scalar loop) on
/// the same cylinder: items = bond evaluations. Against BM_BondKernel in the same run: their cost.
void BM_BondKernelShear(benchmark::State& state) {
  const auto& base = bonded_shear_run();
  bdem::set_threads(static_cast<int>(state.range(0)));
  bdem::scenes::RockShearSim sim = base.sim();
  for (auto _ : state) {
    sim.compute_bond_forces();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(sim.bonds().alive_count()));
  state.SetLabel(bonded_label(base));
}
BENCHMARK(BM_BondKernelShear)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

std::size_t ucs_steps() {
  const char* s = std::getenv("BDEM_BENCH_UCS_STEPS");
  return s ? std::size_t(std::strtoull(s, nullptr, 10)) : 2000;
}

/// Whole loading step of the uniaxial test: items = particle-steps.
void BM_BondedUniaxialStep(benchmark::State& state) {
  const RockTestRun& base = bonded_run();
  bdem::set_threads(static_cast<int>(state.range(0)));
  RockTestRun run(base.params(), base.sim(), base.state());
  // per-step wall times as well: their median is robust against the descheduling of a shared
  // machine (the peer script reports the same statistic for ESyS-Particle)
  std::vector<double> dts;
  dts.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    run.advance();
    dts.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(dts.begin(), dts.begin() + std::ptrdiff_t(dts.size() / 2), dts.end());
  state.counters["median_step_s"] = dts.empty() ? 0.0 : dts[dts.size() / 2];
  if (run.finished()) state.SkipWithError("the test finished inside the timed loop (fewer steps than iterations)");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(run.sim().system().size()));
  state.SetLabel(bonded_label(base) + ", breaks=" + std::to_string(run.sim().break_log().size() - base.sim().break_log().size()));
}
BENCHMARK(BM_BondedUniaxialStep)->Arg(1)->Arg(2)->Iterations(int64_t(ucs_steps()))->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same loading step with shear bonds (bonded_shear_run: k_t = 0.3 k; its guard step is
/// 0.67x the spectral step of BM_BondedUniaxialStep): items = particle-steps.
void BM_BondedUniaxialStepShear(benchmark::State& state) {
  const auto& base = bonded_shear_run();
  bdem::set_threads(static_cast<int>(state.range(0)));
  bdem::scenes::RockShearTestRun run(base.params(), base.sim(), base.state());
  for (auto _ : state) run.advance();
  if (run.finished()) state.SkipWithError("the test finished inside the timed loop (fewer steps than iterations)");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(run.sim().system().size()));
  state.SetLabel(bonded_label(base));
}
BENCHMARK(BM_BondedUniaxialStepShear)->Arg(1)->Arg(2)->Iterations(int64_t(ucs_steps()))->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
