// bdem-test-group: solids
// Bonds: the progressive failure law (seed Eqs. 2-3), the bonded pair's eigenfrequency,
// breakage at the tensile and compressive thresholds, unbreakable cluster bonds, the contact of
// a broken pair, and thread-count independence of the break log of a small uniaxial test.
#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <support/rock_smoke_params.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;
constexpr double kRho = 2650.0;

template <class Failure>
struct PairConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = Failure;
};

using bdem_test::smoke_params;  // tests/support/rock_smoke_params.hpp

using bdem::ScopedThreads;

/// Two particles of radii r1, r2 on the x axis at centre distance d, bonded (k, c, strengths).
template <class Failure>
bdem::Simulator<PairConfig<Failure>> bonded_pair(double r1, double r2, double d, double k, double c, double ft, double fc,
                                                 bool breakable = true, double kc = 1e6, double e = 1.0) {
  bdem::System<double> s;
  s.add(Vec(0, 0, 0), r1, kRho);
  s.add(Vec(d, 0, 0), r2, kRho);
  bdem::BondStore<double> b;
  b.add(0, 1, k, c, ft, fc, breakable);
  return bdem::Simulator<PairConfig<Failure>>(std::move(s), {.neighbor = {}, .contact = {kc, e}, .bonds = std::move(b)});
}

}  // namespace

TEST_CASE("ProgressiveFailure follows seed Eqs. 2-3 on hand-computed cases", "[bonds][failure]") {
  SECTION("no broken bond: factor 1, exponent 0") {
    const bdem::ProgressiveFailure<double> f(1.0, 3.0);
    CHECK(f.exponent(8, 7, 8, 7) == 0.0);
    CHECK(f.strength_factor(8, 7, 8, 7) == 1.0);
  }
  SECTION("alpha = 1, b = 3, one break at i: a = 1, R = 7*8/(8*8) = 0.875") {
    const bdem::ProgressiveFailure<double> f(1.0, 3.0);
    CHECK(f.exponent(7, 8, 8, 8) == 1.0);
    CHECK(f.strength_factor(7, 8, 8, 8) == Approx(0.875).epsilon(1e-14));
  }
  SECTION("alpha = 0.5, b = 2, two breaks at each end: a = min(0.5*4, 2) = 2, R = (6*5/(8*7))^2") {
    const bdem::ProgressiveFailure<double> f(0.5, 2.0);
    CHECK(f.exponent(6, 5, 8, 7) == 2.0);
    CHECK(f.strength_factor(6, 5, 8, 7) == Approx(std::pow(30.0 / 56.0, 2)).epsilon(1e-14));  // 0.286989...
    CHECK(f.strength_factor(6, 5, 8, 7) == Approx(0.28698979591836735).epsilon(1e-12));
  }
  SECTION("the exponent is capped at b: alpha = 1, b = 3, 5 breaks -> a = 3") {
    const bdem::ProgressiveFailure<double> f(1.0, 3.0);
    CHECK(f.exponent(5, 6, 8, 8) == 3.0);
    CHECK(f.strength_factor(5, 6, 8, 8) == Approx(std::pow(30.0 / 64.0, 3)).epsilon(1e-14));  // 0.103... (not ^5)
  }
  SECTION("alpha = 0.3: fractional exponent a = 0.9 for 3 breaks") {
    const bdem::ProgressiveFailure<double> f(0.3, 3.0);
    CHECK(f.exponent(4, 9, 6, 10) == Approx(0.9).epsilon(1e-14));
    CHECK(f.strength_factor(4, 9, 6, 10) == Approx(std::pow(36.0 / 60.0, 0.9)).epsilon(1e-14));
  }
  SECTION("bad alpha or b throws") {
    CHECK_THROWS_AS(bdem::ProgressiveFailure<double>(-1.0, 3.0), bdem::InvalidParameter);
    CHECK_THROWS_AS(bdem::ProgressiveFailure<double>(1.0, std::nan("")), bdem::InvalidParameter);
  }
}

TEST_CASE("The Simulator applies Eq. 2 to the neighbours of a broken bond", "[bonds][failure]") {
  // chain 0-1-2 with bonds b0 = (0,1), b1 = (1,2); break b0 in tension by pulling particle 0 away
  using Cfg = PairConfig<bdem::ProgressiveFailure<double>>;
  bdem::System<double> s;
  const double r = 1e-3;
  s.add(Vec(0, 0, 0), r, kRho);
  s.add(Vec(2 * r, 0, 0), r, kRho);
  s.add(Vec(4 * r, 0, 0), r, kRho);
  bdem::BondStore<double> b;
  b.add(0, 1, 1e6, 0, 1.0, 10.0);
  b.add(1, 2, 1e6, 0, 1.0, 10.0);
  bdem::Simulator<Cfg> sim(std::move(s), {.neighbor = {}, .contact = {1e6, 1.0}, .bonds = std::move(b),
                                          .failure = bdem::ProgressiveFailure<double>(1.0, 3.0)});
  sim.compute_forces();
  CHECK(sim.bond_strength_factor(1) == 1.0);
  sim.mutable_system().x[0] = Vec(-2e-6, 0, 0);  // gap 2e-6 m: force 2 N > 1 N
  sim.compute_forces();
  REQUIRE(sim.break_log().size() == 1);
  // bond 1: particle 1 went from 2 bonds to 1 (n_b = 1), particle 2 has 1 of 1: a = 1, R = (1*1)/(2*1)
  CHECK(sim.bond_strength_factor(1) == Approx(0.5).epsilon(1e-14));
}

TEST_CASE("A bonded pair oscillates at sqrt(k / m_eff)", "[bonds][dynamics]") {
  const double r1 = 1.0e-3, r2 = 1.4e-3, k = 2.0e8;
  auto sim = bonded_pair<bdem::NeverFails<double>>(r1, r2, r1 + r2 + 1e-7, k, 0.0, 1.0, 1.0);
  const double m1 = sim.system().mass[0], m2 = sim.system().mass[1];
  const double omega = std::sqrt(k * (m1 + m2) / (m1 * m2));
  const double period = 2 * std::numbers::pi / omega;
  sim.set_time_step(period / 400);
  // zero crossings of the stretch (upward), interpolated
  auto stretch = [&] { return (sim.system().x[1] - sim.system().x[0]).norm() - (r1 + r2); };
  std::vector<double> up;
  double prev = stretch(), tprev = 0;
  while (up.size() < 11) {
    sim.step();
    const double cur = stretch();
    if (prev < 0 && cur >= 0) up.push_back(tprev + (sim.time() - tprev) * (-prev) / (cur - prev));
    prev = cur;
    tprev = sim.time();
    REQUIRE(sim.steps() < 100000);
  }
  const double measured = (up.back() - up.front()) / double(up.size() - 1);
  CHECK(measured == Approx(period).epsilon(0.005));
  CHECK(std::abs(measured / period - 1) < 1e-3);  // in fact far closer than 0.5 %
}

TEST_CASE("A bond breaks at its tensile threshold and not before (ThresholdFailure, pulled slowly)", "[bonds][failure]") {
  const double r = 1e-3, k = 1e8, ft = 50.0, fc = 400.0;
  auto sim = bonded_pair<bdem::ThresholdFailure<double>>(r, r, 2 * r, k, 0.0, ft, fc);
  const double inc = 1e-4 * ft / k;  // the spring force grows by 1e-4 ft per increment
  double gap = 0;
  for (int n = 0; n < 20000; ++n) {
    gap += inc;
    sim.mutable_system().x[1] = Vec(2 * r + gap, 0, 0);
    sim.compute_forces();
    if (!sim.break_log().empty()) break;
    REQUIRE(k * gap <= ft * (1 + 1e-12));  // intact while below the strength
  }
  REQUIRE(sim.break_log().size() == 1);
  const auto& ev = sim.break_log()[0];
  CHECK(ev.mode == bdem::BreakMode::tension);
  CHECK(ev.force < 0);
  CHECK(-ev.force > ft);                 // broke once beyond the strength ...
  CHECK(-ev.force < ft + 1.5 * k * inc); // ... at the first increment beyond it
  CHECK(ev.strength == Approx(ft));      // the tensile, not the compressive strength
  CHECK(sim.bonds().alive[0] == 0);
}

TEST_CASE("A bond breaks at its compressive threshold and not before (ThresholdFailure, pushed slowly)", "[bonds][failure]") {
  const double r = 1e-3, k = 1e8, ft = 50.0, fc = 400.0;
  auto sim = bonded_pair<bdem::ThresholdFailure<double>>(r, r, 2 * r, k, 0.0, ft, fc);
  const double inc = 1e-4 * fc / k;
  double ov = 0;
  for (int n = 0; n < 20000; ++n) {
    ov += inc;
    sim.mutable_system().x[1] = Vec(2 * r - ov, 0, 0);
    sim.compute_forces();
    if (!sim.break_log().empty()) break;
    REQUIRE(k * ov <= fc * (1 + 1e-12));
  }
  REQUIRE(sim.break_log().size() == 1);
  const auto& ev = sim.break_log()[0];
  CHECK(ev.mode == bdem::BreakMode::compression);
  CHECK(ev.force > fc);
  CHECK(ev.force < fc + 1.5 * k * inc);
  CHECK(ev.strength == Approx(fc));
}

TEST_CASE("Cluster bonds never break", "[bonds][failure][clusters]") {
  SECTION("an unbreakable bond pulled and pushed to 100 x its strengths stays intact and linear") {
    const double r = 1e-3, k = 1e8, ft = 50.0, fc = 400.0;
    auto sim = bonded_pair<bdem::ProgressiveFailure<double>>(r, r, 2 * r, k, 0.0, ft, fc, /*breakable=*/false);
    for (double delta : {-100 * ft / k, 100 * fc / k}) {
      sim.mutable_system().x[1] = Vec(2 * r - delta, 0, 0);
      sim.compute_forces();
      CHECK(sim.break_log().empty());
      CHECK(sim.bonds().alive[0] == 1);
      // force on particle 0 (the bond's i) along -x for compression: f = k delta (pushes 0 to -x)
      CHECK(sim.system().f[0].x() == Approx(-k * delta).epsilon(1e-9));
    }
  }
  SECTION("bond_overlaps marks intracluster bonds unbreakable and 5x stiffer; none of them is in a test's break log") {
    ScopedThreads one(1);  // a shared 2-core machine: oversubscribed threads only slow this down
    auto p = smoke_params();
    p.cluster_fraction = 0.6;
    std::mt19937_64 rng(3);
    const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
    REQUIRE(sp.clusters > 0);
    std::size_t intra = 0;
    double kmin_intra = 1e300, kmax_inter = 0;
    for (std::size_t b = 0; b < sp.bonds.size(); ++b) {
      const auto i = sp.bonds.i[b], j = sp.bonds.j[b];
      const bool same = sp.cluster[i] >= 0 && sp.cluster[i] == sp.cluster[j];
      CHECK(bool(sp.bonds.breakable[b]) == !same);
      const double ri = sp.system.radius[i], rj = sp.system.radius[j], rb = 0.5 * (ri + rj);
      const double k0 = p.bond_modulus * std::numbers::pi * rb * rb / (ri + rj);
      CHECK(sp.bonds.stiffness[b] == Approx(same ? 5 * k0 : k0).epsilon(1e-12));
      if (same) {
        ++intra;
        kmin_intra = std::min(kmin_intra, double(sp.bonds.stiffness[b]));
      } else {
        kmax_inter = std::max(kmax_inter, double(sp.bonds.stiffness[b]));
      }
    }
    REQUIRE(intra > 0);
    std::vector<bdem::BreakEvent> log;
    bdem::scenes::RockCallbacks cb;
    cb.on_step = [&](const bdem::scenes::RockSim& sim, bool) {
      for (std::size_t e = log.size(); e < sim.break_log().size(); ++e) log.push_back(sim.break_log()[e]);
    };
    const auto res = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp, cb);
    REQUIRE(log.size() > 10);
    for (const auto& ev : log) CHECK_FALSE((sp.cluster[ev.i] >= 0 && sp.cluster[ev.i] == sp.cluster[ev.j]));
    (void)res;
  }
}

TEST_CASE("Clusters grow over cluster_shells bond shells from their seed, up to max_cluster_size", "[bonds][clusters]") {
  // a chain of 15 spheres, each overlapping its two neighbours only: a cluster is a run of
  // consecutive particles within cluster_shells of its seed
  bdem::System<double> s;
  const double r = 1e-3;
  for (int i = 0; i < 15; ++i) s.add(Vec(i * 1.99 * r, 0, 0), r, 2650.0);
  for (int shells : {1, 2, 3}) {
    for (int cap : {0, 4}) {
      for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        INFO("shells " << shells << ", max size " << cap << ", rng seed " << seed);
        bdem::BondParams bp;
        bp.cluster_fraction = 1.0 / 15;  // one cluster
        bp.cluster_shells = shells;
        bp.max_cluster_size = cap;
        std::mt19937_64 rng(seed);
        const auto b = bdem::bond_overlaps(s, bp, rng);
        REQUIRE(b.clusters == 1);
        REQUIRE(b.bonds.size() == 14);
        std::vector<int> members;
        for (int i = 0; i < 15; ++i)
          if (b.cluster[i] == 0) members.push_back(i);
        const int lo = members.front(), hi = members.back();
        CHECK(hi - lo + 1 == int(members.size()));  // consecutive
        const int expected_max = cap > 0 ? std::min(cap, 2 * shells + 1) : 2 * shells + 1;
        CHECK(int(members.size()) <= expected_max);
        CHECK(int(members.size()) >= std::min(expected_max, shells + 1));
        // bonds inside the cluster are the unbreakable ones
        for (std::size_t k = 0; k < b.bonds.size(); ++k)
          CHECK(bool(b.bonds.breakable[k]) == !(b.cluster[b.bonds.i[k]] == 0 && b.cluster[b.bonds.j[k]] == 0));
      }
    }
  }
}

TEST_CASE("A broken pair repels but does not attract", "[bonds][contact]") {
  const double r = 1e-3, k = 1e8, kc = 3e7, ft = 50.0, fc = 400.0;
  auto sim = bonded_pair<bdem::ThresholdFailure<double>>(r, r, 2 * r, k, 0.0, ft, fc, true, kc);
  // break it in tension
  sim.mutable_system().x[1] = Vec(2 * r + 2 * ft / k, 0, 0);
  sim.compute_forces();
  REQUIRE(sim.break_log().size() == 1);
  for (double gap : {1e-7, 1e-6, 1e-5}) {  // apart: no force at all
    sim.mutable_system().x[1] = Vec(2 * r + gap, 0, 0);
    sim.compute_forces();
    CHECK(sim.system().f[0].norm() == 0.0);
    CHECK(sim.system().f[1].norm() == 0.0);
  }
  for (double ov : {1e-7, 1e-6}) {  // overlapping: repulsion kc * overlap (restitution 1: no dashpot)
    sim.mutable_system().x[1] = Vec(2 * r - ov, 0, 0);
    sim.compute_forces();
    CHECK(sim.system().f[1].x() == Approx(kc * ov).epsilon(1e-9));
    CHECK(sim.system().f[0].x() == Approx(-kc * ov).epsilon(1e-9));
  }
  // separating fast while still overlapping: the dashpot may not make the contact pull
  auto damped = bonded_pair<bdem::ThresholdFailure<double>>(r, r, 2 * r, k, 0.0, ft, fc, true, kc, 0.3);
  damped.mutable_system().x[1] = Vec(2 * r + 2 * ft / k, 0, 0);
  damped.compute_forces();
  REQUIRE(damped.break_log().size() == 1);
  damped.mutable_system().x[1] = Vec(2 * r - 1e-8, 0, 0);
  damped.mutable_system().v[1] = Vec(1.0, 0, 0);  // separating at 1 m/s: k delta + c delta_dot < 0
  damped.compute_forces();
  CHECK(damped.system().f[0].norm() == 0.0);
  CHECK(damped.system().f[1].norm() == 0.0);
}

TEST_CASE("The break log of a small uniaxial test is identical at 1 and 2 threads", "[bonds][parallel][determinism]") {
  auto p = smoke_params();
  p.strain_rate = 80;  // shorter; the comparison is what matters here
  p.relax_steps = 500;
  std::mt19937_64 rng(7);
  const auto sp = [&] {
    ScopedThreads one(1);
    return bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  }();
  auto run = [&](int threads) {
    ScopedThreads t(threads);
    std::vector<bdem::BreakEvent> log;
    std::map<std::size_t, double> clock{{0, 0.0}};  // simulator time at each step count seen by on_step
    bdem::scenes::RockCallbacks cb;
    cb.on_step = [&](const bdem::scenes::RockSim& sim, bool) {
      for (std::size_t e = log.size(); e < sim.break_log().size(); ++e) log.push_back(sim.break_log()[e]);
      clock[sim.steps()] = double(sim.time());
    };
    const auto res = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp, cb);
    return std::tuple{log, res, clock};
  };
  const auto [log1, res1, clock1] = run(1);
  const auto [log2, res2, clock2] = run(2);
  CHECK(clock1 == clock2);
  REQUIRE(log1.size() > 10);
  REQUIRE(log1.size() == log2.size());
  for (std::size_t e = 0; e < log1.size(); ++e) {
    INFO("break " << e);
    CHECK(log1[e].step == log2[e].step);
    // a break is logged with the simulator's step count n and its time at that count (the
    // spectral step, the default, changes as bonds break: the time is not n x a fixed dt)
    const auto t = clock1.find(log1[e].step);
    REQUIRE(t != clock1.end());
    CHECK(log1[e].time == Approx(t->second).epsilon(1e-12));
    CHECK(log1[e].i == log2[e].i);
    CHECK(log1[e].j == log2[e].j);
    CHECK(log1[e].mode == log2[e].mode);
    CHECK(log1[e].force == log2[e].force);  // bitwise
  }
  CHECK(res1.peak_stress == res2.peak_stress);
  CHECK(res1.loading_steps == res2.loading_steps);
}

namespace {

/// Every pair of `sim` that touches and is not joined by an intact bond, as (i < j).
template <class Sim>
std::vector<std::pair<bdem::Index, bdem::Index>> touching_unbonded(const Sim& sim) {
  std::vector<std::pair<bdem::Index, bdem::Index>> out;
  const auto& s = sim.system();
  for (bdem::Index i = 0; i < s.size(); ++i)
    for (bdem::Index j = i + 1; j < s.size(); ++j) {
      const double rs = s.radius[i] + s.radius[j];
      if ((s.x[i] - s.x[j]).squaredNorm() < rs * rs && !sim.bonds().excluded(i, j)) out.emplace_back(i, j);
    }
  return out;
}

template <class N>
std::vector<std::pair<bdem::Index, bdem::Index>> listed_pairs(const N& nl, std::size_t n) {
  std::vector<std::pair<bdem::Index, bdem::Index>> out;
  for (bdem::Index i = 0; i < n; ++i)
    nl.for_each_candidate(i, [&](bdem::Index j) {
      if (i < j) out.emplace_back(i, j);
    });
  std::sort(out.begin(), out.end());
  return out;
}

template <bool Half>
void check_unbonded_insertion() {
  // a row of touching particles (plus one far away), bonded along the row; pair (2, 3) has two
  // bonds, pair (5, 6) is bonded across a gap wider than the skin
  const double r = 1e-3, skin = 0.2e-3;
  bdem::System<double> s;
  for (int k = 0; k < 5; ++k) s.add(Vec(2 * r * k, 0, 0), r, kRho);
  s.add(Vec(8 * r + 0.5 * r, 0, 0), r, kRho);   // 5: gap 0.5 r to particle 4
  s.add(Vec(10 * r + 1.0 * r, 0, 0), r, kRho);  // 6: gap 0.5 r to particle 5
  bdem::BondStore<double> b;
  for (bdem::Index k = 0; k + 1 < 7; ++k) b.add(k, k + 1, 1e8, 0, 10, 100);
  b.add(2, 3, 1e8, 0, 10, 100);  // bond 6: a second bond on (2, 3)
  b.finalize(s.size());
  bdem::VerletList<double, Half> nl(skin);
  REQUIRE(nl.update(s, b));
  CHECK(listed_pairs(nl, s.size()).empty());  // every neighbor is bonded
  const std::size_t rebuilds = nl.rebuilds();
  // kill (0, 1), (3, 4) and one of the two bonds of (2, 3), and (5, 6), whose gap exceeds the skin
  std::vector<std::pair<bdem::Index, bdem::Index>> pairs;
  for (std::size_t bond : {0u, 3u, 2u, 5u}) {
    b.kill(bond);
    pairs.emplace_back(b.i[bond], b.j[bond]);
  }
  REQUIRE(nl.pairs_unbonded(s, b, pairs));
  using P = std::pair<bdem::Index, bdem::Index>;
  CHECK(listed_pairs(nl, s.size()) == std::vector<P>{{0, 1}, {3, 4}});
  CHECK_FALSE(nl.update(s, b));  // current: no rebuild
  CHECK(nl.rebuilds() == rebuilds);
  // the same lists as a rebuild from scratch at these positions
  bdem::VerletList<double, Half> fresh(skin);
  fresh.update(s, b);
  CHECK(listed_pairs(fresh, s.size()) == listed_pairs(nl, s.size()));
  // a break the lists were not told about (or told incompletely): they rebuild at the next update
  b.kill(6);
  b.kill(1);
  CHECK_FALSE(nl.pairs_unbonded(s, b, {{1, 2}}));
  CHECK(nl.update(s, b));
  CHECK(listed_pairs(nl, s.size()) == std::vector<P>{{0, 1}, {1, 2}, {2, 3}, {3, 4}});
}

}  // namespace

TEST_CASE("Verlet lists take the pairs of broken bonds without a rebuild (full and half layout)", "[bonds][neighbor]") {
  check_unbonded_insertion<false>();
  check_unbonded_insertion<true>();
}

TEST_CASE("The neighbor lists stay complete while a specimen breaks (every touching unbonded pair listed)",
          "[bonds][neighbor]") {
  auto p = smoke_params();
  p.strain_rate = 80;
  p.relax_steps = 500;
  std::mt19937_64 rng(7);
  const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  std::size_t seen = 0, checks = 0, missing = 0, steps_with_breaks = 0, insertions = 0;
  bdem::scenes::RockCallbacks cb;
  cb.on_step = [&](const bdem::scenes::RockSim& sim, bool) {
    insertions = sim.neighbor().insertions();
    if (sim.break_log().size() == seen) return;
    seen = sim.break_log().size();
    ++steps_with_breaks;
    if (steps_with_breaks % 4 != 0) return;  // a brute-force check every 4th step with breaks
    ++checks;
    const auto listed = listed_pairs(sim.neighbor(), sim.system().size());
    for (const auto& pr : touching_unbonded(sim))
      if (!std::binary_search(listed.begin(), listed.end(), pr)) ++missing;
  };
  const auto res = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp, cb);
  INFO("steps with breaks " << steps_with_breaks << ", checks " << checks << ", loading steps " << res.loading_steps);
  REQUIRE(checks >= 10);
  CHECK(insertions > 0);  // the breaks went through pairs_unbonded, not only through rebuilds
  CHECK(missing == 0);
}
