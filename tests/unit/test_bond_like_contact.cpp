// BondLikeSpringDashpot: the contact law whose stiffness is that of a bond between the two
// spheres, k_ij = E_c pi (r_i + r_j) / 4. Checked: the force law by hand; a collision of
// unequal spheres restitutes with e and lasts the analytic contact time of k_ij (which a
// single-stiffness law with another k would miss); the contact energy of Simulator::energies
// uses k_ij (an elastic collision conserves the total); a pair whose bond is killed repels with
// the force the bond had; both neighbor paths (full and half lists) give the same forces.
#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using Vec = bdem::Vec3<double>;
using bdem::ScopedThreads;

constexpr double kDensity = 2650.0;  // kg/m^3
constexpr double kModulus = 1e9;     // E_c, Pa

template <class Neighbor>
struct PairConfig : bdem::DefaultConfig<double> {
  using neighbor = Neighbor;
  using contact = bdem::BondLikeSpringDashpot<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
};

struct BondedPairConfig : PairConfig<bdem::BruteForce<double>> {
  using bonds = bdem::BondStore<double>;
  using failure = bdem::NeverFails<double>;
};

double pair_k(double ri, double rj) { return kModulus * std::numbers::pi * (ri + rj) / 4; }

struct Collision {
  double restitution = 0, duration = 0, expected_duration = 0, max_energy_error = 0;
};

/// Head-on collision at 0.5 m/s of spheres r0, r1 with zero total momentum.
Collision head_on(double e, double r0, double r1) {
  const ScopedThreads one(1);
  const double v0 = 0.5;
  const double m0 = bdem::sphere_mass(r0, kDensity), m1 = bdem::sphere_mass(r1, kDensity);
  const double m_eff = m0 * m1 / (m0 + m1);
  const double zeta = bdem::damping_ratio_from_restitution(e);
  const double tc = bdem::contact_duration(pair_k(r0, r1), m_eff, zeta);
  const double dt = tc / 1000;
  bdem::System<double> sys;
  const double gap = v0 * dt * 5.37;
  sys.add(Vec(-r0 - 0.5 * gap, 0, 0), r0, kDensity, Vec(v0 * m1 / (m0 + m1), 0, 0));
  sys.add(Vec(r1 + 0.5 * gap, 0, 0), r1, kDensity, Vec(-v0 * m0 / (m0 + m1), 0, 0));
  bdem::Simulator<PairConfig<bdem::BruteForce<double>>> sim(
      std::move(sys), {.neighbor = {}, .contact = {kModulus, e, std::max(r0, r1)}});
  sim.set_time_step(dt);
  const double e_start = sim.energies().total();
  Collision res;
  res.expected_duration = tc;
  int force_steps = 0, quiet = 0;
  bool started = false;
  for (int step = 0; step < 20000 && quiet < 20; ++step) {
    sim.step();
    if (sim.system().f[0].norm() > 0) {
      started = true;
      ++force_steps;
    } else if (started) {
      ++quiet;
    }
    res.max_energy_error = std::max(res.max_energy_error, std::abs(sim.energies().total() - e_start) / e_start);
  }
  const auto& s = sim.system();
  res.restitution = (s.v[1] - s.v[0]).x() / v0;
  res.duration = force_steps * dt;
  return res;
}

}  // namespace

TEST_CASE("BondLikeSpringDashpot: the force law by hand", "[contact]") {
  const double ri = 1e-3, rj = 0.6e-3, e = 0.5;
  const bdem::BondLikeSpringDashpot<double> law(kModulus, e, 1.25e-3);
  const double k = kModulus * std::numbers::pi * (ri + rj) / 4;  // E pi r_b^2 / (r_i + r_j)
  CHECK(law.pair_stiffness(ri, rj) == Approx(k).epsilon(1e-14));
  CHECK(law.stiffness() == Approx(kModulus * std::numbers::pi * 2.5e-3 / 4).epsilon(1e-14));
  const double ims = 1 / bdem::sphere_mass(ri, kDensity) + 1 / bdem::sphere_mass(rj, kDensity);
  // no rate: spring only
  CHECK(law.force(1e-6, 0, ims, ri, rj) == Approx(k * 1e-6).epsilon(1e-14));
  // dashpot: c = 2 zeta sqrt(k m_eff)
  const double c = 2 * law.damping_ratio() * std::sqrt(k / ims);
  CHECK(law.force(1e-6, 0.01, ims, ri, rj) == Approx(k * 1e-6 + c * 0.01).epsilon(1e-13));
  // repulsive only: a fast separation gives zero, never a pull
  CHECK(law.force(1e-9, -10.0, ims, ri, rj) == 0.0);
  // the same bond between the two spheres has the same stiffness (generate/bonding.hpp)
  bdem::System<double> sys;
  sys.add(Vec(0, 0, 0), ri, kDensity);
  sys.add(Vec(ri + rj - 1e-6, 0, 0), rj, kDensity);
  bdem::BondParams bp;
  bp.modulus = kModulus;
  std::mt19937_64 rng(1);
  const auto bonded = bdem::bond_overlaps(sys, bp, rng);
  REQUIRE(bonded.bonds.size() == 1);
  CHECK(bonded.bonds.stiffness[0] == Approx(law.pair_stiffness(ri, rj)).epsilon(1e-12));
}

TEST_CASE("BondLikeSpringDashpot: bad parameters name themselves", "[contact]") {
  CHECK_THROWS_WITH(bdem::BondLikeSpringDashpot<double>(-1.0, 0.5, 1e-3), Catch::Contains("contact_modulus"));
  CHECK_THROWS_WITH(bdem::BondLikeSpringDashpot<double>(1e9, 1.5, 1e-3), Catch::Contains("restitution"));
  CHECK_THROWS_WITH(bdem::BondLikeSpringDashpot<double>(1e9, 0.5, 0.0), Catch::Contains("max_radius"));
}

TEST_CASE("BondLikeSpringDashpot: unequal spheres restitute with e in the contact time of k_ij", "[contact]") {
  for (const double e : {0.3, 0.7, 1.0}) {
    CAPTURE(e);
    const Collision c = head_on(e, 2e-3, 0.8e-3);
    CHECK(c.restitution == Approx(e).epsilon(5e-3));
    // the duration scales as 1/sqrt(k): a 2 % error in k gives 1 %
    CHECK(c.duration == Approx(c.expected_duration).epsilon(5e-3));
  }
}

TEST_CASE("BondLikeSpringDashpot: an elastic collision conserves kinetic + contact energy", "[contact]") {
  // energies() must use k_ij; with the largest stiffness instead the total would jump by a
  // factor (2 r_max) / (r_0 + r_1) = 1.43 of the contact energy at the deepest overlap.
  const Collision c = head_on(1.0, 2e-3, 0.8e-3);
  CHECK(c.max_energy_error < 1e-3);
}

TEST_CASE("BondLikeSpringDashpot: a pair whose bond broke repels with the force the bond had", "[contact][bonds]") {
  const ScopedThreads one(1);
  const double ri = 1e-3, rj = 0.7e-3, overlap = 2e-6;
  bdem::System<double> sys;
  sys.add(Vec(0, 0, 0), ri, kDensity);
  sys.add(Vec(ri + rj - overlap, 0, 0), rj, kDensity);
  bdem::BondParams bp;
  bp.modulus = kModulus;
  std::mt19937_64 rng(1);
  auto bonded = bdem::bond_overlaps(sys, bp, rng);
  REQUIRE(bonded.bonds.size() == 1);
  bdem::Simulator<BondedPairConfig> intact(bdem::System<double>(sys),
                                           {.neighbor = {}, .contact = {kModulus, 0.5, ri}, .bonds = bonded.bonds});
  auto broken_bonds = bonded.bonds;
  broken_bonds.kill(0);
  bdem::Simulator<BondedPairConfig> broken(bdem::System<double>(sys),
                                           {.neighbor = {}, .contact = {kModulus, 0.5, ri}, .bonds = broken_bonds});
  intact.compute_forces();
  broken.compute_forces();
  const double f_bond = intact.system().f[0].x(), f_contact = broken.system().f[0].x();
  CHECK(f_bond < 0);  // pushed away from particle 1
  CHECK(f_contact == Approx(f_bond).epsilon(1e-12));
  CHECK(f_contact == Approx(-pair_k(ri, rj) * overlap).epsilon(1e-9));
}

TEST_CASE("BondLikeSpringDashpot: full and half neighbor lists give the same forces", "[contact][neighbor]") {
  const ScopedThreads one(1);
  bdem::System<double> sys;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  // a jittered cubic lattice of polydisperse spheres (radius ratio 1:3), spacing below 2 r_max
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      for (int c = 0; c < 6; ++c)
        sys.add(Vec(a, b, c) * 1.6e-3 + Vec(u(rng), u(rng), u(rng)) * 0.2e-3, 0.4e-3 + 0.8e-3 * u(rng), kDensity,
                Vec(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 0.1);
  const double skin = 0.2e-3;
  bdem::Simulator<PairConfig<bdem::VerletList<double>>> full(bdem::System<double>(sys),
                                                            {.neighbor = bdem::VerletList<double>(skin),
                                                             .contact = {kModulus, 0.4, 1.2e-3}});
  bdem::Simulator<PairConfig<bdem::HalfVerletList<double>>> half(bdem::System<double>(sys),
                                                                {.neighbor = bdem::HalfVerletList<double>(skin),
                                                                 .contact = {kModulus, 0.4, 1.2e-3}});
  full.compute_forces();
  half.compute_forces();
  double fmax = 0, diff = 0;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    fmax = std::max(fmax, full.system().f[i].norm());
    diff = std::max(diff, (full.system().f[i] - half.system().f[i]).norm());
  }
  REQUIRE(fmax > 0);
  CHECK(diff <= 1e-12 * fmax);
}
