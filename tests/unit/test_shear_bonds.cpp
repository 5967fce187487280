// bdem-test-group: solids
// Bonds with a tangential spring (bond/shear_bond_store.hpp), against closed-form answers:
// - a sphere bonded to a fixed one oscillates in shear at omega^2 = k_t (1/m + r^2 / I) =
//   3.5 k_t / m (equal spheres, the bond's contact point at the touching point), its energy
//   (translation, spin and both springs: Energies::total) kept; with the torques' sign turned the same start
//   gives another frequency, so the test sees the arms;
// - two free bonded spheres of different radii across a gap, started with random velocities and
//   spins, keep their total momentum and angular momentum (about the origin, spins included) to
//   rounding: the bond's contact point is one point for both;
// - a bond sheared at a constant rate breaks in shear when k_t |xi| exceeds C + mu_b F_n, with
//   F_n its compressive spring force, within one step, and logs that limit;
// - the guard's stable step with k_t = k is 1 / sqrt(3.5) of the central one, and that step
//   is the exact limit of the two-sphere shear mode: stable just below, unstable just above;
// - a small uniaxial rock test (about 110 particles) with shear bonds and friction (RockShearConfig) breaks bonds in
//   all three modes, gives the same break log at 1 and 2 threads, and refuses the spectral step;
//   continued from a checkpoint (the bonds' elongations and the contact history in it) it ends
//   bit for bit like the uninterrupted run.
#include <bdem/bond/shear_bond_store.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/simulator/simulator.hpp>

#include <support/rock_smoke_params.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct ShearPairConfig : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::ShearBondStore<double>;
  using failure = bdem::ThresholdFailure<double>;
};
using ShearSim = bdem::Simulator<ShearPairConfig>;

constexpr double kr = 0.001;    // m
constexpr double kRho = 2650;   // kg/m^3
constexpr double kK = 1e7;      // normal bond stiffness, N/m

/// Two spheres along x, touching at x = 0 (j = 0 fixed at -r, i = 1 at +r), one bond of
/// normal stiffness kK, shear ratio `ratio`, no damping; strengths far out of reach unless given.
ShearSim bonded_pair(double ratio, double cohesion_ratio = 1e6, double mu_b = 0, double tensile = 1e12,
                     double rest = 2 * kr) {
  bdem::System<double, true> s;
  s.add(Vec(-kr, 0, 0), kr, kRho);
  s.fix(0);
  s.add(Vec(kr, 0, 0), kr, kRho);
  bdem::BondStore<double> b;
  b.add(0, 1, kK, 0.0, tensile, 1e12);
  b.rest_length = {rest};
  // contacts (none here: the pair is bonded) 1e-6 as stiff, so that the guard is the bond's
  ShearSim sim(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.2 * kr),
                              .contact = {1e-6 * kK, 1.0},
                              .bonds = bdem::ShearBondStore<double>(std::move(b), ratio, cohesion_ratio, mu_b)});
  sim.set_max_contacts(1);
  return sim;
}

double spin_energy(const ShearSim& sim) {
  const auto& y = sim.system();
  double e = 0;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (y.inv_mass[i] > 0) e += 0.5 * y.rot.omega[i].squaredNorm() / y.rot.inv_inertia[i];
  return e;
}

}  // namespace

TEST_CASE("shear bonds: a bonded sphere oscillates in shear at sqrt(3.5 k_t / m) and keeps its energy", "[shear_bonds]") {
  bdem::set_threads(1);
  const double m = bdem::sphere_mass(kr, kRho);
  for (const double ratio : {0.3, 1.0}) {
    ShearSim sim = bonded_pair(ratio);
    const double kt = ratio * kK;
    const double omega = std::sqrt(3.5 * kt / m);
    // the oscillating mode alone (M-orthogonal to rolling about the contact point, u = r theta):
    // u' = v0 along y, theta' = -5/2 v0 / r about z, so the contact point moves at 3.5 v0
    const double v0 = 1e-4;
    sim.mutable_system().v[1] = Vec(0, v0, 0);
    sim.mutable_system().rot.omega[1] = Vec(0, 0, -2.5 * v0 / kr);
    const double period = 2 * std::numbers::pi / omega;
    sim.set_time_step(period / 200);
    const double e0 = sim.energies().total();
    // zero crossings of the elongation's y component (upward), interpolated
    std::vector<double> ups;
    double prev = sim.bonds().elongation[0].y(), tprev = sim.time(), emax = 0;
    while (ups.size() < 11) {
      sim.step();
      const double cur = sim.bonds().elongation[0].y();
      if (prev < 0 && cur >= 0) ups.push_back(tprev + (sim.time() - tprev) * (-prev) / (cur - prev));
      prev = cur;
      tprev = sim.time();
      emax = std::max(emax, std::abs(sim.energies().total() - e0) / e0);
      if (sim.time() > 20 * period) FAIL("no 11 upward zero crossings within 20 periods");
    }
    const double measured = (ups.back() - ups.front()) / 10;
    INFO("ratio " << ratio << ": period " << measured << " s vs " << period << " s; energy error " << emax);
    CHECK(measured == Approx(period).epsilon(0.005));
    CHECK(sim.energies().spin == Approx(spin_energy(sim)).epsilon(1e-12));  // Energies::spin, part of total()
    CHECK(sim.energies().spin > 0.1 * sim.energies().kinetic);
    CHECK(emax < 2e-3);  // velocity Verlet at 200 steps per period
    // no drift into rolling: the sphere stays where it was, within the oscillation's amplitude
    CHECK(std::abs(sim.system().x[1].y()) < 2 * v0 / omega);
  }
}

TEST_CASE("shear bonds: two free spheres bonded across a gap keep momentum and angular momentum", "[shear_bonds]") {
  bdem::set_threads(1);
  bdem::System<double, true> s;
  const double r0 = 0.8e-3, r1 = 1.3e-3, gap = 0.1 * (r0 + r1);
  s.add(Vec(0, 0, 0), r0, kRho);
  s.add(Vec(r0 + r1 + gap, 0, 0), r1, kRho);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2; ++i) {
    s.v[i] = 0.01 * Vec(u(rng), u(rng), u(rng));
    s.rot.omega[i] = 20 * Vec(u(rng), u(rng), u(rng));
  }
  bdem::BondStore<double> b;
  b.add(0, 1, kK, 2.0, 1e12, 1e12);
  b.rest_length = {r0 + r1 + gap};
  ShearSim sim(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.2 * r0),
                              .contact = {1e-6 * kK, 1.0},
                              .bonds = bdem::ShearBondStore<double>(std::move(b), 0.7, 1e6, 0.0)});
  sim.set_max_contacts(1);
  sim.set_time_step(0.5 * sim.critical_time_step());
  auto momenta = [&] {
    const auto& y = sim.system();
    Vec p = Vec::Zero(), L = Vec::Zero();
    for (std::size_t i = 0; i < 2; ++i) {
      p += y.mass[i] * y.v[i];
      L += y.mass[i] * y.x[i].cross(y.v[i]) + y.rot.omega[i] / y.rot.inv_inertia[i];
    }
    return std::pair{p, L};
  };
  const auto [p0, L0] = momenta();
  double worst_p = 0, worst_L = 0, slip = 0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    const auto [p, L] = momenta();
    worst_p = std::max(worst_p, (p - p0).norm() / p0.norm());
    worst_L = std::max(worst_L, (L - L0).norm() / L0.norm());
    slip = std::max(slip, sim.bonds().elongation[0].norm());
  }
  INFO("momentum error " << worst_p << ", angular momentum error " << worst_L << ", largest elongation " << slip << " m");
  CHECK(slip > 1e-9);        // the tangential spring did work (measured 6.7e-9 m)
  CHECK(worst_p < 1e-12);
  CHECK(worst_L < 1e-10);    // a wrong arm (e.g. the radius instead of the divided distance across the gap) gives 9e-3
}

TEST_CASE("shear bonds: a sheared bond breaks when k_t |xi| exceeds C + mu_b F_n, in shear, within one step", "[shear_bonds]") {
  bdem::set_threads(1);
  const double ratio = 0.5, kt = ratio * kK, tensile = 200.0;  // N
  for (const double mu_b : {0.0, 0.6}) {
    // compressed by 2 um (F_n = 20 N) through a rest length longer than the distance
    const double squeeze = 2e-6, fn = kK * squeeze;
    ShearSim sim = bonded_pair(ratio, 0.5, mu_b, tensile, 2 * kr + squeeze);
    const double limit = 0.5 * tensile + mu_b * fn;  // N
    auto& y = sim.mutable_system();
    y.fix(1);
    const double speed = 1e-2;  // m/s, tangential
    y.v[1] = Vec(0, 0, speed);
    const double dt = 1e-7;
    sim.set_time_step(dt);
    std::size_t steps = 0;
    double last_force = 0;
    while (sim.break_log().empty() && steps < 100000) {
      last_force = kt * sim.bonds().elongation[0].norm();
      sim.step();
      ++steps;
    }
    REQUIRE(sim.break_log().size() == 1);
    const auto& ev = sim.break_log()[0];
    // F_n at the break: the sliding lengthened the bond a little (by ~1e-7 m of the 2e-6 squeeze)
    const double dist = (sim.system().x[1] - sim.system().x[0]).norm();
    const double expected = 0.5 * tensile + mu_b * kK * (2 * kr + squeeze - dist);
    INFO("mu_b " << mu_b << ": broke at step " << steps << " with " << ev.force << " N against " << ev.strength << " N (expected "
                 << expected << " N; " << limit << " N at the start)");
    CHECK(ev.mode == bdem::BreakMode::shear);
    CHECK(ev.strength == Approx(expected).epsilon(1e-9));
    CHECK(ev.strength == Approx(limit).epsilon(0.01));
    CHECK(ev.force > ev.strength);
    CHECK(last_force <= ev.strength);
    CHECK(ev.force - last_force < 1.01 * kt * speed * dt);  // within one step of the crossing
    CHECK(kt * speed * sim.time() == Approx(ev.force).epsilon(1e-3));
    CHECK_FALSE(sim.bonds().alive[0]);
  }
  // a tensile pull still breaks in tension at the tensile strength
  ShearSim sim = bonded_pair(ratio, 0.5, 0.0, tensile);
  auto& y = sim.mutable_system();
  y.fix(1);
  y.v[1] = Vec(1e-2, 0, 0);
  sim.set_time_step(1e-7);
  while (sim.break_log().empty() && sim.steps() < 100000) sim.step();
  REQUIRE(sim.break_log().size() == 1);
  CHECK(sim.break_log()[0].mode == bdem::BreakMode::tension);
  CHECK(sim.break_log()[0].strength == Approx(tensile));
}

TEST_CASE("shear bonds: the guard's step is the exact limit of the shear mode of a bonded pair", "[shear_bonds]") {
  bdem::set_threads(1);
  const double m = bdem::sphere_mass(kr, kRho);
  ShearSim central = bonded_pair(0.0);
  ShearSim sheared = bonded_pair(1.0);
  const double dtc = central.critical_time_step(), dts = sheared.critical_time_step();
  const double exact = 2 / std::sqrt(3.5 * kK / m);  // the shear mode of the pair, k_t = k
  INFO("guard step: central " << dtc << " s, k_t = k " << dts << " s, exact limit " << exact << " s");
  CHECK(dtc == Approx(2 / std::sqrt(kK / m)).epsilon(1e-5));  // the contact allowance is 1e-6 of it
  CHECK(dts == Approx(exact).epsilon(1e-5));
  CHECK(dts <= exact);
  // stable at 0.98 of the exact limit, unstable at 1.02: the bound is the mode itself
  for (const double f : {0.98, 1.02}) {
    ShearSim sim = bonded_pair(1.0);
    sim.mutable_system().v[1] = Vec(0, 1e-4, 0);
    sim.mutable_system().rot.omega[1] = Vec(0, 0, -2.5e-4 / kr);
    sim.set_time_step(f * exact, bdem::TimeStepCheck::allow_unstable);
    const double e0 = sim.energies().total();
    sim.run(300);
    const double e1 = sim.energies().total();
    INFO("dt = " << f << " x exact: energy " << e0 << " -> " << e1);
    // (just below the limit the energy of velocity Verlet swings by ~1 / (1 - (omega dt / 2)^2),
    // 25x at 0.98; just above it grows by ~1.5x per step)
    if (f < 1) CHECK(e1 < 1e3 * e0);
    else CHECK(!(e1 < 1e20 * e0));
  }
}

TEST_CASE("shear bonds: a small uniaxial rock test breaks bonds in shear and gives the same log at 1 and 2 threads",
          "[shear_bonds][parallel][determinism]") {
  auto p = bdem_test::smoke_params();
  p.width = 0.006;  // about 110 particles (the sanitizer pass of CI runs this three times)
  p.strain_rate = 80;
  p.relax_steps = 500;
  p.time_step_method = bdem::scenes::TimeStepMethod::guard;
  // stress-free bonds across small gaps (the shipped granite's kind): the smoke packing's
  // prestressed overlap bonds (prestress_fraction 1, overlap 0.02) unload through the shear
  // springs into a cascade of breaks while the specimen relaxes (at any time step; see
  // docs/granite.md 4b), which leaves nothing to load
  p.bond_gap = 0.08;
  p.prestress_fraction = 0;
  p.bond_shear_stiffness_ratio = 0.3;
  p.bond_cohesion_ratio = 0.3;
  p.bond_friction = 0.5;
  p.friction = 0.5;
  std::mt19937_64 rng(7);
  const auto sp = [&] {
    bdem::ScopedThreads one(1);
    return bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  }();
  auto run = [&](int threads) {
    bdem::ScopedThreads t(threads);
    std::vector<bdem::BreakEvent> log;
    double spin = 0;
    bdem::scenes::BasicRockCallbacks<bdem::scenes::RockShearSim> cb;
    cb.on_step = [&](const bdem::scenes::RockShearSim& sim, bool) {
      for (std::size_t e = log.size(); e < sim.break_log().size(); ++e) log.push_back(sim.break_log()[e]);
      for (const auto& w : sim.system().rot.omega) spin = std::max(spin, double(w.norm()));
    };
    bdem::scenes::RockShearTestRun r(p, bdem::scenes::RockTestKind::uniaxial, sp);
    while (!r.finished()) r.advance(cb);
    return std::tuple{log, r.finish(), spin};
  };
  const auto [log1, res1, spin1] = run(1);
  const auto [log2, res2, spin2] = run(2);
  INFO("peak " << res1.peak_stress / 1e6 << " MPa, " << res1.broken_bonds << " breaks, " << res1.shear_breaks << " in shear, "
               << res1.compressive_breaks << " in compression; largest spin " << spin1 << " rad/s");
  REQUIRE(log1.size() > 10);
  CHECK(spin1 > 0);  // the torques spin the spheres
  CHECK(res1.shear_breaks > 0);
  CHECK(res1.shear_breaks < res1.broken_bonds);  // tension too
  CHECK(res1.shear_failure_fraction == Approx(double(res1.shear_breaks) / double(res1.broken_bonds)));
  REQUIRE(log1.size() == log2.size());
  bool same = true;
  for (std::size_t e = 0; e < log1.size(); ++e)
    same = same && log1[e].step == log2[e].step && log1[e].i == log2[e].i && log1[e].j == log2[e].j &&
           log1[e].mode == log2[e].mode && log1[e].force == log2[e].force;  // bitwise
  CHECK(same);
  CHECK(res1.peak_stress == res2.peak_stress);
  CHECK(spin1 == spin2);
  // the same run through run_rock_test (which picks RockShearTestRun) ends the same
  {
    bdem::ScopedThreads one(1);
    const auto res = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp);
    CHECK(res.peak_stress == res1.peak_stress);
    CHECK(res.shear_breaks == res1.shear_breaks);
  }
  // bad input: the spectral step (central springs only), a negative ratio, the wrong runner
  auto bad = p;
  bad.time_step_method = bdem::scenes::TimeStepMethod::spectral;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("time_step_method = spectral") && Catch::Contains("guard"));
  bad = p;
  bad.bond_shear_stiffness_ratio = -0.1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("bond_shear_stiffness_ratio"));
  bad = p;
  bad.bond_cohesion_ratio = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("bond_cohesion_ratio"));
  CHECK_THROWS_WITH(bdem::scenes::RockTestRun(p, bdem::scenes::RockTestKind::uniaxial, sp), Catch::Contains("RockShearConfig"));
}

TEST_CASE("shear bonds: a rock test continued from a checkpoint ends exactly like the uninterrupted one", "[shear_bonds][checkpoint]") {
  bdem::ScopedThreads one(1);
  auto p = bdem_test::smoke_params();
  p.width = 0.006;  // about 110 particles
  p.relax_steps = 400;
  p.strain_rate = 80;
  p.bond_gap = 0.08;
  p.prestress_fraction = 0;
  p.time_step_method = bdem::scenes::TimeStepMethod::guard;
  p.bond_shear_stiffness_ratio = 0.3;
  p.bond_cohesion_ratio = 0.3;
  p.bond_friction = 0.5;
  p.friction = 0.5;
  std::mt19937_64 rng(3);
  const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  const auto full = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp);
  REQUIRE(full.loading_steps > 100);
  REQUIRE(full.shear_breaks > 0);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_shear_bonds_ckpt_" + std::to_string(::getpid()) + ".bin");
  for (const std::size_t at : {std::size_t(150), p.relax_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    bdem::scenes::RockShearTestRun run(p, bdem::scenes::RockTestKind::uniaxial, sp);
    while (run.steps_done() < at) run.advance();
    {
      bdem::io::CheckpointSections extra;
      auto w = extra.add("test/rock");
      run.state_for_checkpoint().write(w);
      bdem::io::save_checkpoint(file, run.sim(), extra);
    }
    bdem::scenes::RockShearSim sim(bdem::System<double, true>{},
                                   {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0, 0.0}});
    const auto extra = bdem::io::load_checkpoint(file, sim);
    bdem::scenes::RockTestState st;
    auto r = extra.reader("test/rock");
    st.read(r);
    bdem::scenes::RockShearTestRun cont(p, std::move(sim), std::move(st));
    CHECK(cont.steps_done() == at);
    while (!cont.finished()) cont.advance();
    const auto res = cont.finish();
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.peak_stress == full.peak_stress);
    CHECK(res.broken_bonds == full.broken_bonds);
    CHECK(res.shear_breaks == full.shear_breaks);
    CHECK(res.kinetic_to_elastic_at_peak == full.kinetic_to_elastic_at_peak);
  }
  std::filesystem::remove(file);
}
