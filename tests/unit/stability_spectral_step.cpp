// The spectral time step (simulator/spectral_time_step.hpp) on a bonded rock specimen, as the
// scenes use it (RockParams::time_step_method = spectral): is the bound sharp and on the right
// side of the true stability limit?
//
// A small prism of the rock test (make_specimen, the shipped bond model, ~270 particles) is
// taken out of the scene and run undamped (bond and contact damping 0, no absolute damping, no
// walls, bonds that never fail) from random velocities that excite every normal mode, the
// displacements staying ~1e-9 of the radius (a linear system: the bond and contact springs
// acting now). Velocity Verlet is stable for omega_max h < 2; spectral_time_step's step without
// allowance is 2 / sqrt(lambda + residual), lambda the Lanczos estimate of omega_max^2:
//   * at 0.9 x that step the energy stays within the exact bound of the linear system,
//     E(t) / E(0) in [1 - c, 1 / (1 - c)], c = (omega_max h / 2)^2 (the argument of
//     stability_bonded_lattice.cpp), over 100,000 steps;
//   * at 1.1 x that step the highest mode grows (|lambda| up to 2.43 per step at omega h = 2.2):
//     the energy exceeds 1e6 E(0) within 1000 steps; and the Simulator's spectral check
//     (certify_time_step, which certifies up to the step with allowance) refuses it.
// If the Lanczos estimate were too high by 25 % in omega^2 (a step 10 % short of the limit),
// the second part fails; if it were too low, the first part diverges.
#include <bdem/bdem.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

namespace {

struct FreeCfg : bdem::scenes::RockConfig<double> {
  using walls = bdem::NoWalls<double>;
  using failure = bdem::NeverFails<double>;
  using integrator = bdem::VelocityVerlet<double>;
};
using FreeSim = bdem::Simulator<FreeCfg>;

const bdem::scenes::Specimen<double>& specimen() {
  static const bdem::scenes::Specimen<double> sp = [] {
    bdem::scenes::RockParams p;  // the shipped bond model, smoke-sized (tests/smoke: rock_test_uniaxial_small)
    p.width = 0.008;
    p.radius_min = 0.6e-3;
    p.radius_max = 1.0e-3;
    p.packing_rate_radius = 0;  // the packing rates as given (the packing this test was written with)
    std::mt19937_64 rng(3);
    return bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
  }();
  return sp;
}

/// The specimen, undamped, with random velocities (up to 0.01 m/s per component, zero momentum).
FreeSim make_free(std::uint64_t seed) {
  const auto& sp = specimen();
  bdem::System<double> s = sp.system;
  bdem::BondStore<double> b = sp.bonds;
  std::fill(b.damping.begin(), b.damping.end(), 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  bdem::Vec3<double> mean = bdem::Vec3<double>::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.v[i] = 0.01 * bdem::Vec3<double>(u(rng), u(rng), u(rng));
    mean += s.v[i];
  }
  mean /= double(s.size());
  for (auto& v : s.v) v -= mean;
  FreeSim sim(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.4 * sp.mean_radius),
                             .contact = {sp.mean_bond_stiffness, 1.0},
                             .bonds = std::move(b)});
  sim.set_max_contacts(6);
  return sim;
}

}  // namespace

TEST_CASE("Undamped bonded rock specimen: stable at 0.9 x the spectral step, divergent (and refused) at 1.1 x",
          "[stability][timestep][rock_test]") {
  const bdem::ScopedThreads one(1);
  FreeSim probe = make_free(7);
  REQUIRE(probe.system().size() > 150);
  const bdem::SpectralTimeStep st = bdem::spectral_time_step(probe);
  const double guard = probe.critical_time_step();
  const double lam = st.omega_max_squared + st.residual;
  std::cout << "[stability_spectral_step] " << probe.system().size() << " particles, " << probe.bonds().size()
            << " bonds: spectral step " << st.time_step << " s (" << st.time_step / guard << " x guard, " << st.iterations
            << " Lanczos iterations, residual / estimate " << st.residual / st.omega_max_squared << "), with allowance "
            << st.time_step_with_allowance << " s (" << st.time_step_with_allowance / guard << " x guard)\n";
  REQUIRE(st.damping_ratio == 0.0);
  REQUIRE(st.residual <= 1e-3 * st.omega_max_squared);  // a converged estimate: the step is sharp to 0.05 %
  CHECK(st.time_step > guard);                            // the point of the spectral step
  CHECK(st.time_step_with_allowance >= guard);
  CHECK(st.time_step_with_allowance < st.time_step);

  SECTION("0.9 x the spectral step without allowance: energy within the exact bound over 100,000 steps") {
    FreeSim sim = make_free(7);
    const double h = 0.9 * st.time_step;
    sim.set_time_step(h, bdem::TimeStepCheck::allow_unstable);  // above the certified step with allowance
    const double c = 0.25 * lam * h * h;                         // 0.81
    const double e0 = sim.energies().total();
    double lo = 1, hi = 1;
    for (int k = 0; k < 1000; ++k) {
      sim.run(100);
      const double r = sim.energies().total() / e0;
      REQUIRE(std::isfinite(r));
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    std::cout << "[stability_spectral_step] at 0.9 x spectral: E / E0 in [" << lo << ", " << hi << "] (exact bound ["
              << 1 - c << ", " << 1 / (1 - c) << "])\n";
    CHECK(sim.steps() == 100000);
    // 10 % on the bound for the sampling and the contacts that open and close
    CHECK(hi <= 1.1 / (1 - c));
    CHECK(lo >= 0.9 * (1 - c));
  }

  SECTION("1.1 x the spectral step without allowance diverges, and the spectral check refuses it") {
    FreeSim sim = make_free(7);
    const double h = 1.1 * st.time_step;
    CHECK_THROWS_AS(sim.set_time_step(h, bdem::certify_time_step(sim)), bdem::UnstableTimeStep);
    CHECK(sim.time_step() == 0.0);
    // the step the scenes use passes the same check
    CHECK_NOTHROW(sim.set_time_step(0.9 * st.time_step_with_allowance, bdem::certify_time_step(sim)));
    sim.set_time_step(h, bdem::TimeStepCheck::allow_unstable);
    const double e0 = sim.energies().total();
    std::size_t diverged_at = 0;
    for (std::size_t s = 1; s <= 1000 && diverged_at == 0; ++s) {
      sim.step();
      if (!(sim.energies().total() < 1e6 * e0)) diverged_at = s;
    }
    std::cout << "[stability_spectral_step] at 1.1 x spectral: energy > 1e6 E0 after " << diverged_at << " steps\n";
    CHECK(diverged_at > 0);
  }
}
