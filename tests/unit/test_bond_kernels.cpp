// bdem-test-group: solids
// The bond kernels of Simulator::bond_phase (scalar, SSE2 two bonds per pass, AVX2 four per pass,
// bond/bond_kernel_simd.hpp) give the same bits: on a random bond set with broken bonds,
// coincident centres and a bond count that is no multiple of four, with and without per-bond
// rest lengths, and on a small uniaxial rock test run to failure (forces, breaks and peak).
#include <bdem/bdem.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <support/rock_smoke_params.hpp>

#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct Config : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::ProgressiveFailure<double>;
};

class ScopedSimd {
 public:
  explicit ScopedSimd(bdem::SimdLevel l) { bdem::set_simd_level(l); }
  ~ScopedSimd() { bdem::set_simd_level(bdem::SimdLevel::avx2); }
  ScopedSimd(const ScopedSimd&) = delete;
  ScopedSimd& operator=(const ScopedSimd&) = delete;
};

bool same_bits(const Vec& a, const Vec& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }

struct KernelResult {
  std::vector<Vec> force;
  std::vector<bdem::BreakEvent> breaks;
};

// 61 particles, 203 random bonds (a few with coincident centres, some killed), one step.
KernelResult random_bonds(bdem::SimdLevel level, bool rest_lengths) {
  ScopedSimd simd(level);
  bdem::ScopedThreads one(1);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  bdem::System<double> sys;
  const std::size_t n = 61;
  for (std::size_t p = 0; p < n; ++p) {
    Vec x(2e-3 * u(rng), 2e-3 * u(rng), 2e-3 * u(rng));
    if (p % 20 == 5) x = sys.x[p - 1];  // coincident with the previous particle
    sys.add(x, 1e-3 * (0.8 + 0.2 * u(rng)), 2650.0, Vec(u(rng), u(rng), u(rng)));
  }
  bdem::BondStore<double> bonds;
  std::set<std::pair<bdem::Index, bdem::Index>> seen;
  for (std::size_t b = 0; bonds.size() < 203; ++b) {
    bdem::Index i = bdem::Index(rng() % n), j = bdem::Index(rng() % n);
    if (i == j) j = (j + 1) % bdem::Index(n);
    if (b % 37 == 0) { i = bdem::Index(5 + 20 * (b % 3)); j = i - 1; }  // a coincident pair
    if (!seen.insert({std::min(i, j), std::max(i, j)}).second) continue;
    const double k = 1e6 * (1 + 0.5 * u(rng));
    // strengths near the bonds' forces so that some, not all, are over
    bonds.add(i, j, k, 10.0 * (1 + 0.5 * u(rng)), /*tensile N*/ 6000.0 * (1.2 + u(rng)), /*compressive N*/ 12000.0 * (1.2 + u(rng)),
              /*breakable*/ b % 5 != 0);
  }
  if (rest_lengths) {
    bonds.rest_length.resize(bonds.size());
    for (std::size_t b = 0; b < bonds.size(); ++b) bonds.rest_length[b] = 1e-3 * (1.5 + u(rng));
  }
  for (std::size_t b = 3; b < bonds.size(); b += 17) bonds.kill(b);
  bdem::Simulator<Config> sim(std::move(sys), {.neighbor = {}, .contact = {1e6, 0.5}, .bonds = std::move(bonds)});
  sim.set_time_step(1e-9, bdem::TimeStepCheck::allow_unstable);
  sim.compute_forces();
  KernelResult r;
  for (std::size_t b = 0; b < sim.bonds().size(); ++b) r.force.push_back(sim.bond_force(b));
  sim.step();
  r.breaks = sim.break_log();
  return r;
}

}  // namespace

TEST_CASE("The scalar, SSE2 and AVX2 bond kernels give the same bits on random bonds", "[bonds][simd][determinism]") {
  INFO("processor level: " << bdem::simd_level_name(bdem::simd_level()));
  if (bdem::simd_level() != bdem::SimdLevel::avx2) WARN("no AVX2 on this processor: its kernel is not exercised");
  for (const bool rest : {false, true}) {
    INFO("per-bond rest lengths: " << rest);
    const auto ref = random_bonds(bdem::SimdLevel::scalar, rest);
    INFO("breaks: " << ref.breaks.size());
    REQUIRE(ref.breaks.size() > 3);
    REQUIRE(ref.breaks.size() < 140);  // some bonds over their strength, not all
    for (const auto level : {bdem::SimdLevel::sse2, bdem::SimdLevel::avx2}) {
      INFO("level " << bdem::simd_level_name(level));
      const auto got = random_bonds(level, rest);
      REQUIRE(got.force.size() == ref.force.size());
      std::size_t differ = 0;
      for (std::size_t b = 0; b < ref.force.size(); ++b) differ += !same_bits(got.force[b], ref.force[b]);
      CHECK(differ == 0);
      REQUIRE(got.breaks.size() == ref.breaks.size());
      for (std::size_t e = 0; e < ref.breaks.size(); ++e) {
        CHECK(got.breaks[e].i == ref.breaks[e].i);
        CHECK(got.breaks[e].j == ref.breaks[e].j);
        CHECK(got.breaks[e].mode == ref.breaks[e].mode);
      }
    }
  }
}

TEST_CASE("A small uniaxial test to failure is the same bit for bit with every bond kernel", "[bonds][simd][determinism]") {
  auto p = bdem_test::smoke_params();
  p.strain_rate = 80;  // shorter; the comparison is what matters here
  p.relax_steps = 500;
  for (const bool gap_bonds : {false, true}) {
    INFO("bonds across gaps with stress-free rest lengths (the shipped rule): " << gap_bonds);
    auto q = p;
    if (gap_bonds) {
      q.bond_gap = 0.08;
      q.prestress_fraction = 0;
    }
    std::mt19937_64 rng(7);
    const auto sp = [&] {
      bdem::ScopedThreads one(1);
      return bdem::scenes::make_specimen<double>(q, bdem::scenes::RockTestKind::uniaxial, rng);
    }();
    auto run = [&](bdem::SimdLevel level) {
      ScopedSimd simd(level);
      bdem::ScopedThreads one(1);
      std::vector<bdem::BreakEvent> log;
      bdem::scenes::RockCallbacks cb;
      cb.on_step = [&](const bdem::scenes::RockSim& sim, bool) {
        for (std::size_t e = log.size(); e < sim.break_log().size(); ++e) log.push_back(sim.break_log()[e]);
      };
      const auto res = bdem::scenes::run_rock_test(q, bdem::scenes::RockTestKind::uniaxial, sp, cb);
      return std::pair{log, res};
    };
    const auto [log0, res0] = run(bdem::SimdLevel::scalar);
    REQUIRE(log0.size() > 10);
    for (const auto level : {bdem::SimdLevel::sse2, bdem::SimdLevel::avx2}) {
      INFO("level " << bdem::simd_level_name(level));
      const auto [log, res] = run(level);
      REQUIRE(log.size() == log0.size());
      for (std::size_t e = 0; e < log0.size(); ++e) {
        INFO("break " << e);
        CHECK(log[e].step == log0[e].step);
        CHECK(log[e].i == log0[e].i);
        CHECK(log[e].j == log0[e].j);
        CHECK(log[e].force == log0[e].force);  // bitwise
      }
      CHECK(res.peak_stress == res0.peak_stress);
      CHECK(res.loading_steps == res0.loading_steps);
    }
  }
}
