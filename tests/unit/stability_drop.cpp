// Hard case 3: a bonded angular stone dropped onto a plane at 10 m/s, at 0.9 x the guard's step,
// onto a stiff (2 k_b) and onto a soft (0.01 k_b) plane (the seed's two platen stiffnesses).
//
// The stone: bdem::make_stone (size 7 mm, two passes of planes) cut with cut_stone from an FCC
// lattice of 1 mm spheres, nearest neighbours bonded by bond_overlaps (30 % of the particles in
// 5x stiff clusters), stress-free rest lengths, NeverFails, bond damping ratio 0.1. Gravity on.
//
// Overlap bound (energy): the plane's elastic energy can never exceed the energy the stone
// brings, so k_w delta^2 / 2 <= M v^2 / 2 + M g h_fall (h_fall ~ the overlap itself, g delta <<
// v^2: negligible), i.e. delta_max <= v sqrt(M / k_w) for the whole stone of mass M. A single
// free particle of mass m would reach v sqrt(m / k_w); the stone's contacting particles are
// pushed by the rest of the stone, so the measured overlap lies between the two (both printed).
// With the soft plane the stone bound is 0.19 r: no centre can reach the plane.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/generate/ellipsoid_stone.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct DropCfg : bdem::DefaultConfig<double> {  // gravity, plane walls, Verlet lists
  using bonds = bdem::BondStore<double>;
  using failure = bdem::NeverFails<double>;
};
using Sim = bdem::Simulator<DropCfg>;

constexpr double kR = 1e-3, kRho = 2650;

struct Stone {
  bdem::System<double> sys;
  bdem::BondStore<double> bonds;
  double k_bond = 0;
};

Stone make_bonded_stone() {
  // FCC lattice (nearest-neighbour distance 2 r) over a cube of +-11 mm, covering the stone
  bdem::System<double> lattice;
  const double h = 0.5 * std::sqrt(2.0) * 2 * kR;
  for (int k = -8; k <= 8; ++k)
    for (int j = -8; j <= 8; ++j)
      for (int i = -8; i <= 8; ++i)
        if (((i + j + k) % 2 + 2) % 2 == 0) lattice.add(Vec(h * i, h * j, h * k), kR * (1 + 1e-6), kRho);
  bdem::StoneParams sp;
  sp.size = 7e-3;
  std::mt19937_64 rng(2024);
  const bdem::StoneShape shape = bdem::make_stone(sp, rng, Eigen::Vector3d(0.1e-3, 0.2e-3, 0.3e-3));
  REQUIRE(bdem::stone_polytope(shape).max_radius < 8 * h - kR);  // the lattice covers it
  const auto members = bdem::cut_stone(lattice, shape);
  Stone st;
  for (auto i : members) st.sys.add(lattice.x[i], lattice.radius[i], kRho);
  bdem::BondParams bp;
  bp.modulus = 100e9;
  bp.damping_ratio = 0.1;
  bp.cluster_fraction = 0.3;
  std::mt19937_64 crng(5);
  auto bonded = bdem::bond_overlaps(st.sys, bp, crng);
  st.bonds = std::move(bonded.bonds);
  st.bonds.rest_length.resize(st.bonds.size());
  st.k_bond = 1e300;
  for (std::size_t b = 0; b < st.bonds.size(); ++b) {
    st.bonds.rest_length[b] = (st.sys.x[st.bonds.i[b]] - st.sys.x[st.bonds.j[b]]).norm();
    st.k_bond = std::min(st.k_bond, double(st.bonds.stiffness[b]));
  }
  return st;
}

struct DropResult {
  std::size_t particles = 0, bonds = 0;
  double min_centre_z = 1e300;     // lowest centre over all steps, m (plane at z = 0)
  double max_overlap = 0;          // max over steps and particles of (r - z) / r
  double stone_bound = 0;          // v sqrt(M / k_w) / r
  double particle_bound = 0;       // v sqrt(m / k_w) / r
  double e0 = 0;                   // total energy at the start, J
  double max_gain = -1e300;        // max (E(t) - E0) / E0
  double e_end = 0;                // total energy at the end, J
  double vz_end = 0;               // centre-of-mass velocity at the end, m/s
  double vz_impact_min = 0;
  std::size_t touching_end = 0;    // particles touching the plane at the end
  bool contact_seen = false;
  bool finite = true;
};

DropResult drop(double wall_factor, std::size_t steps) {
  bdem::set_threads(1);
  Stone st = make_bonded_stone();
  DropResult res;
  res.particles = st.sys.size();
  res.bonds = st.bonds.size();
  // lowest sphere 0.05 r above the plane, whole stone at 10 m/s downwards
  double zmin = 1e300;
  for (std::size_t i = 0; i < st.sys.size(); ++i) zmin = std::min(zmin, st.sys.x[i].z() - st.sys.radius[i]);
  const double v0 = 10;
  double m_total = 0;
  for (std::size_t i = 0; i < st.sys.size(); ++i) {
    st.sys.x[i].z() += 0.05 * kR - zmin;
    st.sys.v[i] = Vec(0, 0, -v0);
    m_total += st.sys.mass[i];
  }
  const double kw = wall_factor * st.k_bond;
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, 0.5);
  Sim sim(std::move(st.sys), {.neighbor = bdem::VerletList<double>(0.2 * kR), .contact = {st.k_bond, 0.5}, .walls = walls,
                              .bonds = std::move(st.bonds)});
  sim.set_time_step(0.9 * sim.critical_time_step());
  res.stone_bound = v0 * std::sqrt(m_total / kw) / kR;
  res.particle_bound = v0 * std::sqrt(sim.system().mass[0] / kw) / kR;
  res.e0 = sim.energies().total();
  auto vz_cm = [&] {
    double p = 0;
    for (std::size_t i = 0; i < sim.system().size(); ++i) p += sim.system().mass[i] * sim.system().v[i].z();
    return p / m_total;
  };
  for (std::size_t n = 0; n < steps; ++n) {
    sim.step();
    const auto& s = sim.system();
    for (std::size_t i = 0; i < s.size(); ++i) {
      res.min_centre_z = std::min(res.min_centre_z, s.x[i].z());
      const double ov = (s.radius[i] - s.x[i].z()) / s.radius[i];
      res.max_overlap = std::max(res.max_overlap, ov);
      if (ov > 0) res.contact_seen = true;
    }
    const double e = sim.energies().total();
    if (!std::isfinite(e)) {
      res.finite = false;
      break;
    }
    res.max_gain = std::max(res.max_gain, (e - res.e0) / res.e0);
  }
  res.e_end = sim.energies().total();
  res.vz_end = vz_cm();
  for (std::size_t i = 0; i < sim.system().size(); ++i) res.touching_end += sim.system().x[i].z() < sim.system().radius[i];
  try {
    sim.check_finite();
  } catch (const bdem::NumericalError&) {
    res.finite = false;
  }
  return res;
}

}  // namespace

TEST_CASE("A bonded stone dropped at 10 m/s onto a stiff or a soft plane does not tunnel, overlaps within the energy bound and gains no energy",
          "[stability][walls][bonds][impact]") {
  const double wall_factor = GENERATE(2.0, 0.01);
  const DropResult r = drop(wall_factor, wall_factor > 1 ? 4000 : 8000);
  std::cout << "[stability_drop] plane " << wall_factor << " k_b: " << r.particles << " particles, " << r.bonds
            << " bonds; min centre z/r = " << r.min_centre_z / kR << ", max overlap/r = " << r.max_overlap
            << " (single-particle v sqrt(m/k_w) = " << r.particle_bound << ", stone v sqrt(M/k_w) = " << r.stone_bound
            << "), max (E - E0)/E0 = " << r.max_gain << ", E_end/E0 = " << r.e_end / r.e0 << ", v_cm,z end = " << r.vz_end
            << " m/s, touching at end " << r.touching_end << "\n";
  REQUIRE(r.finite);
  REQUIRE(r.particles >= 30);
  REQUIRE(r.particles <= 80);
  REQUIRE(r.contact_seen);
  // No tunnelling: every centre stays above the plane at every step (here it could only happen
  // through an overlap above r, excluded by the bound below).
  CHECK(r.min_centre_z > 0);
  // The energy bound on the overlap (file comment), and the overlap is at least what a single
  // particle would reach at its share of the impact (the stone is not softer than that).
  CHECK(r.max_overlap <= r.stone_bound);
  CHECK(r.max_overlap >= 0.5 * r.particle_bound);
  // No energy from nowhere: with dashpots in the bonds and at the plane the total energy
  // (kinetic + bond + wall + contact + gravity) may only fall, up to velocity Verlet's bounded
  // fluctuation of the vibration set off by the impact (at most c / (1 - c) ~ 0.25 of it, see
  // stability_bonded_lattice). The free fall before the impact is integrated exactly (constant
  // force), and the dashpots take energy out faster than the fluctuation can put it above E0:
  // measured max (E - E0) / E0 <= 0 beyond round-off. Bound 1e-3.
  CHECK(r.max_gain <= 1e-3);
  CHECK(r.e_end < r.e0);
  // It rebounded: out of contact and moving up at the end.
  CHECK(r.touching_end == 0);
  CHECK(r.vz_end > 0);
  CHECK(r.vz_end < 10.0);  // and not faster than it came
}
