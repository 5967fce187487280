// Hard case 2: walls of very different stiffness in one run (the seed's platens: 2x and 0.01x
// the bond stiffness), at 0.9 x the step the guard proposes.
//
// A stress-free bonded FCC block of 40 spheres stands on a stiff lower platen (2 k_b) and is
// pressed by a soft upper platen (0.01 k_b) moving down slowly, then held. The soft platen is
// where most of the compliance is (its 10 contacts of 0.01 k_b are ~100x softer than the block),
// so its contacts overlap most; the stiff platen and the 5x cluster bonds set the step.
//
// Energy ledger: E = kinetic + bond + contact + wall energy (Simulator::energies()), W = work of
// the moving platen on the particles, integrated per step (trapezoid of -F_wall . v_wall dt).
// Without damping E - E0 - W stays at the integration error; with damping it may only fall
// (dissipation D = E0 + W - E >= 0): a step that is too large, a wall force that does not match
// its energy or a reaction that does not match the force on the particles shows up here.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct PlatenCfg : bdem::DefaultConfig<double> {
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::NeverFails<double>;
};
using Sim = bdem::Simulator<PlatenCfg>;

constexpr double kR = 1e-3, kRho = 2650, kSpacing = 2 * kR;

struct Result {
  double dt_ratio = 0;        // h / critical_time_step()
  double max_excess = -1e300; // max (E - E0 - W), J
  double min_excess = 1e300;  // min (E - E0 - W), J
  double kick = 0;            // M v_p^2, J: twice the kinetic energy of the block at the platen's speed
  double impulse_error = 0;   // |sum of trapezoid (F_low - F_up) h - (P_z(end) - P_z(start of hold))| / sum |F| h
  double work = 0;            // W at the end, J
  double f_up = 0, f_low = 0; // platen reactions at the end, N
  double max_imbalance_hold = 0;  // max |F_up - F_low| / F_up over the last tenth of the hold
  double mean_up_hold = 0, mean_low_hold = 0;  // mean reactions over the hold, N
  double max_overlap_soft = 0, max_overlap_stiff = 0;  // / r
  bool finite = true;
};

/// Loads the block over `load_steps` (platen travel `travel`, m) and holds it `hold_steps`.
Result press(bool damped, std::size_t load_steps, std::size_t hold_steps, double travel) {
  bdem::set_threads(1);
  bdem::System<double> s;
  const double h_fcc = 0.5 * std::sqrt(2.0) * kSpacing;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i)
        if ((i + j + k) % 2 == 0) s.add(Vec(h_fcc * i, h_fcc * j, kR + h_fcc * k), kR * (1 + 1e-6), kRho);
  bdem::BondParams bp;
  bp.modulus = 100e9;
  bp.damping_ratio = damped ? 0.2 : 0.0;
  bp.cluster_fraction = 0.3;
  std::mt19937_64 rng(21);
  auto bonded = bdem::bond_overlaps(s, bp, rng);
  auto bonds = std::move(bonded.bonds);
  bonds.rest_length.resize(bonds.size());
  double kb = 1e300;
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    bonds.rest_length[b] = (s.x[bonds.i[b]] - s.x[bonds.j[b]]).norm();
    kb = std::min(kb, double(bonds.stiffness[b]));
  }
  const double top = kR + 3 * h_fcc;
  const double e_wall = damped ? 0.5 : 1.0;
  bdem::PlaneWalls<double> walls;
  const auto low = walls.add_plane("lower_platen", Vec(0, 0, 0), Vec(0, 0, 1), 2.0 * kb, e_wall);
  const auto up = walls.add_plane("upper_platen", Vec(0, 0, top + kR), Vec(0, 0, -1), 0.01 * kb, e_wall);
  Sim sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.2 * kR), .contact = {kb, damped ? 0.5 : 1.0},
                         .walls = walls, .bonds = std::move(bonds)});
  const double h = 0.9 * sim.critical_time_step();
  sim.set_time_step(h);
  Result res;
  res.dt_ratio = h / sim.critical_time_step();
  const double vp = travel / (double(load_steps) * h);
  sim.walls()[up].velocity = Vec(0, 0, -vp);

  const double e0 = sim.energies().total();
  double work = 0;
  Vec f_prev = sim.walls()[up].force;
  std::vector<double> excess;  // E - E0 - W, every 100 steps
  std::vector<double> up_hold, low_hold;
  auto momentum_z = [&] {
    double p = 0;
    for (std::size_t i = 0; i < sim.system().size(); ++i) p += sim.system().mass[i] * sim.system().v[i].z();
    return p;
  };
  double m_total = 0;
  for (double m : sim.system().mass) m_total += m;
  res.kick = m_total * vp * vp;
  double p_hold = 0, impulse = 0, impulse_abs = 0, net_prev = 0;
  const std::size_t total = load_steps + hold_steps;
  for (std::size_t n = 1; n <= total; ++n) {
    const Vec v_wall = sim.walls()[up].velocity;
    sim.step();
    const Vec f_now = sim.walls()[up].force;
    work += -0.5 * (f_prev + f_now).dot(v_wall) * h;  // force of the wall on the particles is -force
    f_prev = f_now;
    const double net = sim.walls()[low].normal_force() - sim.walls()[up].normal_force();  // on the particles, +z
    if (n == load_steps) {
      sim.walls()[up].velocity = Vec::Zero();
      p_hold = momentum_z();
    }
    if (n > load_steps) {
      up_hold.push_back(sim.walls()[up].normal_force());
      low_hold.push_back(sim.walls()[low].normal_force());
      impulse += 0.5 * (net_prev + net) * h;
      impulse_abs += 0.5 * (std::abs(net_prev) + std::abs(net) + 2 * sim.walls()[up].normal_force()) * h;
    }
    net_prev = net;
    if (n % 100 == 0) {
      const auto e = sim.energies();
      if (!std::isfinite(e.total())) {
        res.finite = false;
        break;
      }
      excess.push_back(e.total() - e0 - work);
      for (std::size_t i = 0; i < sim.system().size(); ++i) {
        const double z = sim.system().x[i].z(), r = sim.system().radius[i];
        res.max_overlap_stiff = std::max(res.max_overlap_stiff, (r - (z - sim.walls()[low].point.z())) / r);
        res.max_overlap_soft = std::max(res.max_overlap_soft, (r - (sim.walls()[up].point.z() - z)) / r);
      }
    }
  }
  res.finite = res.finite && [&] {
    try {
      sim.check_finite();
      return true;
    } catch (const bdem::NumericalError&) {
      return false;
    }
  }();
  res.work = work;
  res.impulse_error = std::abs(impulse - (momentum_z() - p_hold)) / impulse_abs;
  for (double x : excess) {
    res.max_excess = std::max(res.max_excess, x);
    res.min_excess = std::min(res.min_excess, x);
  }
  res.f_up = sim.walls()[up].normal_force();
  res.f_low = sim.walls()[low].normal_force();
  for (std::size_t k = 0; k < up_hold.size(); ++k) {
    res.mean_up_hold += up_hold[k] / double(up_hold.size());
    res.mean_low_hold += low_hold[k] / double(up_hold.size());
    if (k >= up_hold.size() - up_hold.size() / 10)
      res.max_imbalance_hold = std::max(res.max_imbalance_hold, std::abs(up_hold[k] - low_hold[k]) / up_hold[k]);
  }
  return res;
}

}  // namespace

TEST_CASE("A bonded block pressed between a 2 k_b and a 0.01 k_b platen is stable at 0.9 x the guard's step and balances the platens",
          "[stability][walls][bonds]") {
  // Platen travel 2e-5 m = 0.02 r in 5e4 steps (v_p ~ 9e-3 m/s; the slowest mode of the block
  // on its platens has a period of a few hundred steps), then held for 5e4 steps.
  // Energy bound for both runs: starting and stopping the platen at v_p sets the block ringing
  // with an energy of the order of 2 x (M v_p^2 / 2) = M v_p^2 (kick); velocity Verlet's energy
  // error on an oscillation is at most c / (1 - c) of its energy, < 0.3 at omega h < 1 (see
  // stability_bonded_lattice). So |E - E0 - W| <= kick is a bound with a margin of ~3, where W
  // is 5e4 to 1e5 x kick: an error of 2e-5 relative in the wall energy or work would break it.
  SECTION("damped: energy only dissipated, reactions balanced once quasi-static") {
    const Result r = press(true, 50000, 50000, 2e-5);
    std::cout << "[stability_mixed_stiffness] damped: h = " << r.dt_ratio << " x guard, W = " << r.work
              << " J, kick M v_p^2 = " << r.kick << " J, E - E0 - W in [" << r.min_excess << ", " << r.max_excess
              << "] J, F_up = " << r.f_up << " N, F_low = " << r.f_low
              << " N, max |F_up - F_low|/F_up (last tenth of hold) = " << r.max_imbalance_hold << ", max overlap/r soft "
              << r.max_overlap_soft << " stiff " << r.max_overlap_stiff << ", impulse error " << r.impulse_error << "\n";
    REQUIRE(r.finite);
    CHECK(r.work > 1e4 * r.kick);
    // Dissipation only: E <= E0 + W up to the integration error (bound above) ...
    CHECK(r.max_excess <= r.kick);
    // ... and the dashpots did dissipate something.
    CHECK(r.min_excess < 0);
    // Quasi-static: after 5e4 steps of hold (hundreds of damped periods) the reactions are equal
    // within 1e-6 (the net force on the block is its mass times an acceleration that decays
    // like exp(-zeta omega t)); the force is ~300 N: 10 contacts x 0.01 k_b x ~0.02 r.
    CHECK(r.f_up > 100);
    CHECK(r.max_imbalance_hold <= 1e-6);
    // The platen reactions are the forces on the particles: their impulse is the block's change
    // of momentum (velocity Verlet: P_n+1 - P_n = h (F_n + F_n+1) / 2 exactly, up to round-off).
    CHECK(r.impulse_error <= 1e-12);
    // The soft platen takes the travel; no contact overlaps more than its 0.02 r (+ the block's
    // own shortening, ~1e-4 r) and the stiff platen's contacts ~100x less.
    CHECK(r.max_overlap_soft <= 0.021);
    CHECK(r.max_overlap_stiff <= 0.1 * r.max_overlap_soft);
  }
  SECTION("undamped: E - E0 - W stays at the integration error; the reactions' impulse is the block's momentum") {
    const Result r = press(false, 50000, 50000, 2e-5);
    std::cout << "[stability_mixed_stiffness] undamped: h = " << r.dt_ratio << " x guard, W = " << r.work
              << " J, kick " << r.kick << " J, E - E0 - W in [" << r.min_excess << ", " << r.max_excess
              << "] J, mean F_up = " << r.mean_up_hold << " N, mean F_low = " << r.mean_low_hold
              << " N, impulse error " << r.impulse_error << "\n";
    REQUIRE(r.finite);
    CHECK(r.work > 1e4 * r.kick);
    // Without damping every joule of work is stored (bound above).
    CHECK(std::abs(r.max_excess) <= r.kick);
    CHECK(std::abs(r.min_excess) <= r.kick);
    CHECK(r.impulse_error <= 1e-12);
    // The block keeps ringing, but its momentum stays bounded: the mean reactions agree.
    CHECK(std::abs(r.mean_up_hold - r.mean_low_hold) <= 1e-3 * r.mean_up_hold);
  }
}
