// spectral_time_step (simulator/spectral_time_step.hpp) against closed forms: a bonded pair of
// unequal spheres, a free-free chain of bonds, a touching unbonded pair, a sphere on a wall, and
// the damping factor. The bonded FCC lattice with clusters against a dense eigensolver, and the
// sharpness of the limit, are in stability_bonded_lattice.cpp.
#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using Vec = bdem::Vec3<double>;
using bdem::ScopedThreads;

constexpr double kRho = 2650;  // kg/m^3

struct BondCfg : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::NeverFails<double>;
};

struct ContactCfg : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using body_force = bdem::NoBodyForce<double>;
};

/// Spheres on the x axis at the given positions, neighbours bonded with stiffness k and damping c.
bdem::Simulator<BondCfg> chain(const std::vector<double>& x, const std::vector<double>& r, double k, double c) {
  bdem::System<double> s;
  for (std::size_t p = 0; p < x.size(); ++p) s.add(Vec(x[p], 0, 0), r[p], kRho);
  bdem::BondStore<double> b;
  for (std::size_t p = 0; p + 1 < x.size(); ++p) b.add(bdem::Index(p), bdem::Index(p + 1), k, c, 1e9, 1e9, true);
  bdem::Simulator<BondCfg> sim(std::move(s), {.neighbor = {}, .contact = {1e3, 1.0}, .bonds = std::move(b)});
  sim.compute_forces();
  return sim;
}

}  // namespace

TEST_CASE("spectral_time_step: a bonded pair of unequal spheres", "[timestep][bonds]") {
  const ScopedThreads one(1);
  const double k = 3e6;
  auto sim = chain({0.0, 2.5e-3}, {1.0e-3, 1.5e-3}, k, 0.0);
  const double m0 = sim.system().mass[0], m1 = sim.system().mass[1];
  const double w2 = k * (1 / m0 + 1 / m1);
  const auto st = bdem::spectral_time_step(sim);
  CHECK(st.omega_max_squared == Approx(w2).epsilon(1e-12));
  CHECK(st.residual <= 1e-9 * w2);
  CHECK(st.damping_ratio == 0.0);
  CHECK(st.time_step == Approx(2 / std::sqrt(w2)).epsilon(1e-9));
}

TEST_CASE("spectral_time_step: a free-free chain of 30 bonds", "[timestep][bonds]") {
  const ScopedThreads one(1);
  const int n = 31;
  const double k = 1e6, r = 1e-3;
  std::vector<double> x, rad;
  for (int p = 0; p < n; ++p) {
    x.push_back(2 * r * p);
    rad.push_back(r);
  }
  auto sim = chain(x, rad, k, 0.0);
  const double m = sim.system().mass[0];
  // eigenvalues of the free-free chain: 4 k/m sin^2(j pi / (2 n)), j = 0..n-1
  const double w2 = 4 * k / m * std::pow(std::sin((n - 1) * std::numbers::pi / (2.0 * n)), 2);
  const auto st = bdem::spectral_time_step(sim, 200);
  INFO("iterations " << st.iterations << ", residual " << st.residual);
  CHECK(st.omega_max_squared == Approx(w2).epsilon(1e-8));
  CHECK(st.omega_max_squared <= w2 * (1 + 1e-12));  // a Ritz value never exceeds the top eigenvalue
  // Gershgorin (the guard, here without contacts or walls... it still adds 12 contacts)
  CHECK(st.time_step > sim.critical_time_step());
}

TEST_CASE("spectral_time_step: touching unbonded spheres and a wall contact; damping", "[timestep][contact]") {
  const ScopedThreads one(1);
  const double k = 2e5, kw = 5e5, r0 = 1e-3, r1 = 2e-3;
  bdem::System<double> s;
  s.add(Vec(0, 0, r0 - 1e-6), r0, kRho);              // on the floor z = 0
  s.add(Vec(r0 + r1 - 2e-6, 0, 0.01), r1, kRho);      // away from the floor, touching nothing
  SECTION("a sphere on the floor: omega^2 = k_w / m; the restitution's damping shortens the step") {
    bdem::PlaneWalls<double> walls;
    walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, 0.5);
    bdem::Simulator<ContactCfg> sim(bdem::System<double>(s), {.neighbor = {}, .contact = {k, 1.0}, .walls = walls});
    sim.compute_forces();
    const auto st = bdem::spectral_time_step(sim);
    const double m0 = sim.system().mass[0];
    CHECK(st.omega_max_squared == Approx(kw / m0).epsilon(1e-12));
    const double zeta = bdem::damping_ratio_from_restitution(0.5);
    CHECK(st.damping_ratio == Approx(zeta).epsilon(1e-12));
    CHECK(st.time_step == Approx(2 / std::sqrt(kw / m0) * (std::sqrt(1 + zeta * zeta) - zeta)).epsilon(1e-9));
    // allowance for contacts to come: the guard's 12 contacts of k against the lightest particle
    // (sphere 0 itself) and one wall, on the lighter sphere
    REQUIRE(sim.max_contacts() == 12);
    const double allowance = 12 * k * (2 / m0) + kw / m0;
    CHECK(st.allowance == Approx(allowance).epsilon(1e-12));
    // the present wall contact is in both terms, so here the guard's own step (the same contact
    // and wall terms, counted once) is the larger bound, and is taken
    const double weyl = 2 / std::sqrt(kw / m0 + st.residual + allowance) * (std::sqrt(1 + zeta * zeta) - zeta);
    CHECK(weyl < sim.critical_time_step());
    CHECK(st.time_step_with_allowance == sim.critical_time_step());
  }
  SECTION("two touching spheres: omega^2 = k (1/m_0 + 1/m_1)") {
    s.x[1] = Vec(r0 + r1 - 2e-6, 0, r0 - 1e-6);
    s.x[0].z() += 0.01;
    s.x[1].z() += 0.01;
    bdem::PlaneWalls<double> walls;
    walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, 1.0);
    bdem::Simulator<ContactCfg> sim(bdem::System<double>(s), {.neighbor = {}, .contact = {k, 1.0}, .walls = walls});
    sim.compute_forces();
    const auto st = bdem::spectral_time_step(sim);
    const double m0 = sim.system().mass[0], m1 = sim.system().mass[1];
    CHECK(st.omega_max_squared == Approx(k * (1 / m0 + 1 / m1)).epsilon(1e-12));
  }
  SECTION("nothing touches: no spring, no limit") {
    s.x[1].x() += 0.1;
    s.x[0].z() += 0.01;
    bdem::PlaneWalls<double> walls;
    walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, 1.0);
    bdem::Simulator<ContactCfg> sim(bdem::System<double>(s), {.neighbor = {}, .contact = {k, 1.0}, .walls = walls});
    sim.compute_forces();
    const auto st = bdem::spectral_time_step(sim);
    CHECK(st.omega_max_squared == Approx(0.0).margin(1e-9));
    CHECK(std::isinf(st.time_step));
  }
}

TEST_CASE("spectral_time_step: bad arguments name themselves", "[timestep]") {
  const ScopedThreads one(1);
  auto sim = chain({0.0, 2.5e-3}, {1.0e-3, 1.5e-3}, 3e6, 0.0);
  CHECK_THROWS_WITH(bdem::spectral_time_step(sim, 0), Catch::Contains("max_iterations"));
  CHECK_THROWS_WITH(bdem::spectral_time_step(sim, 80, -1.0), Catch::Contains("tolerance"));
}
