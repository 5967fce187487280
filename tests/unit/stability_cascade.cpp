// Hard case 4: breakage cascades in a prestressed bonded specimen.
//
// Specimen: 320 spheres on FCC sites (nearest-neighbour distance d = 2 mm), radius 0.49 d (a
// gap of 0.02 d = 40 um between neighbours, so a broken pair does not touch), every
// nearest-neighbour pair bonded (1498 bonds, added in increasing (i, j)) with rest length
// d (1 - 1e-3): every bond is in tension, k_b * 1e-3 d = F_p. The outer layer of particles is
// fixed, so the prestressed lattice is exactly in equilibrium (by symmetry every interior particle
// feels no net force). No damping anywhere (bonds, contacts): the energy ledger is exact.
//
//  * all at once: ThresholdFailure with strengths 0.5 F_p: every bond exceeds its strength at
//    the first force evaluation and breaks in that same step.
//  * cascade: ProgressiveFailure (alpha = 3, b = 3) with strengths F_p / 0.95, one bond of an
//    interior particle weaker (F_p / 1.1) to trigger. Once a particle has lost one of its 12
//    bonds the others' strength factor is (11/12)^3 = 0.77 < 0.95 and they break in the
//    following steps: the failure runs through the whole specimen, step by step.
//
// Energy ledger (velocity Verlet, no dashpots). With f_n the force at the end of step n,
// velocity Verlet gives exactly K_n+1 - K_n = (f_n + f_n+1) . (x_n+1 - x_n) / 2 + h^2 / (8 m)
// (|f_n+1|^2 - |f_n|^2) per particle. So K~ = K - sum h^2 |f|^2 / (8 m) changes by the
// trapezoid work of the forces, which equals minus the change of a quadratic potential exactly,
// and of the central springs here up to their geometric nonlinearity (~1e-3 strain, rotations
// ~1e-3 rad). Hence L = K~ + U_bond(intact) + U_contact + sum over broken bonds of their energy at
// breaking F^2 / (2 k_b) (the log gives F) is conserved, except that a bond breaking at the end
// of step n still acts through f_n in the first half kick of step n+1 (velocity Verlet uses the
// force of the instant it existed), which moves energy |F| (|dx_i| + |dx_j|) / 2 at most; the
// test adds up that allowance from the log and the displacements. So: |L_n - L_0| <=
// allowance_n + round-off, and in particular the particles never gain more than the bonds held.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

template <class Failure>
struct CascadeCfg : bdem::DefaultConfig<double> {
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = Failure;
};

constexpr double kD = 2e-3, kRho = 2650, kStrain = 1e-3;
constexpr double kK = 1.5e8;  // bond stiffness, N/m (a 1 mm bond of E_b = 100 GPa: 1.57e8)
constexpr double kFp = kK * kStrain * kD;  // prestress force, N

struct Specimen {
  bdem::System<double> sys;
  bdem::BondStore<double> bonds;
  std::size_t trigger = 0;  // the weak bond of the cascade
};

Specimen make_specimen(double strength, double trigger_strength) {
  Specimen sp;
  const double h = 0.5 * std::sqrt(2.0) * kD;
  const int nx = 10, ny = 8, nz = 8;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if ((i + j + k) % 2 == 0) {
          const auto p = sp.sys.add(Vec(h * i, h * j, h * k), 0.49 * kD, kRho);
          if (i <= 1 || j <= 1 || k <= 1 || i >= nx - 2 || j >= ny - 2 || k >= nz - 2) sp.sys.fix(p);
        }
  const std::size_t n = sp.sys.size();
  // the interior particle nearest the centre, for the trigger
  const Vec c(h * 4.5, h * 3.5, h * 3.5);
  std::size_t centre = 0;
  for (std::size_t p = 0; p < n; ++p)
    if (sp.sys.is_mobile(p) && (sp.sys.x[p] - c).norm() < (sp.sys.x[centre] - c).norm()) centre = p;
  bool have_trigger = false;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if ((sp.sys.x[a] - sp.sys.x[b]).norm() < 1.01 * kD) {
        const bool trig = !have_trigger && (a == centre || b == centre);
        have_trigger = have_trigger || trig;
        const double s = trig ? trigger_strength : strength;
        const auto bi = sp.bonds.add(bdem::Index(a), bdem::Index(b), kK, 0.0, s, s);
        if (trig) sp.trigger = bi;
        sp.bonds.rest_length.push_back((1 - kStrain) * (sp.sys.x[a] - sp.sys.x[b]).norm());
      }
  return sp;
}

double bond_energy_all(const Specimen& sp) {
  double e = 0;
  for (std::size_t b = 0; b < sp.bonds.size(); ++b) {
    const double d = sp.bonds.rest_length[b] - (sp.sys.x[sp.bonds.i[b]] - sp.sys.x[sp.bonds.j[b]]).norm();
    e += 0.5 * sp.bonds.stiffness[b] * d * d;
  }
  return e;
}

/// K - sum h^2 |f|^2 / (8 m) over the mobile particles (file comment), J.
template <class Sim>
double modified_kinetic(const Sim& sim) {
  const auto& s = sim.system();
  const double h = sim.time_step();
  double k = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.is_mobile(i)) k += 0.5 * s.mass[i] * s.v[i].squaredNorm() - h * h * s.f[i].squaredNorm() * s.inv_mass[i] / 8;
  return k;
}

template <class Sim>
void check_log(const Sim& sim, std::size_t bonds) {
  const auto& log = sim.break_log();
  CHECK(log.size() == bonds);                 // every bond broke, each logged once
  CHECK(sim.bonds().alive_count() == 0);
  std::set<std::pair<bdem::Index, bdem::Index>> pairs;
  for (const auto& ev : log) {
    CHECK(ev.i < ev.j);
    pairs.insert({ev.i, ev.j});
    CHECK(std::abs(ev.force) > ev.strength);  // broke only beyond its (current) strength
    CHECK(ev.mode == bdem::BreakMode::tension);
  }
  CHECK(pairs.size() == log.size());          // no pair twice
  // Applied in time order and, within a force evaluation, in bond order = increasing (i, j)
  // here. (Sorted by time, not by BreakEvent::step: the breaks found by the constructor's force
  // evaluation and those of the first step() both carry step 0, see the report of this test.)
  for (std::size_t e = 1; e < log.size(); ++e)
    CHECK(std::tie(log[e - 1].time, log[e - 1].i, log[e - 1].j) < std::tie(log[e].time, log[e].i, log[e].j));
}

using bdem::ScopedThreads;

struct CascadeRun {
  std::vector<bdem::BreakEvent> log;
  std::vector<Vec> x, v;
  std::size_t steps_to_complete = 0, breaking_steps = 0, bonds = 0;
  double l0 = 0, max_dev = 0, max_dev_over_allowance = 0, allowance = 0, k_end = 0, max_contact = 0;
  double dead_work = 0;      // sum of the exact work of the dead bonds' last half kicks, J
  double max_exact_dev = 0;  // max |L - dead_work - L0|, J
};

CascadeRun run_cascade(int threads, std::size_t steps) {
  ScopedThreads t(threads);
  using Cfg = CascadeCfg<bdem::ProgressiveFailure<double>>;
  using Sim = bdem::Simulator<Cfg>;
  Specimen sp = make_specimen(kFp / 0.95, kFp / 1.1);
  const double u_all = bond_energy_all(sp);
  CascadeRun res;
  res.bonds = sp.bonds.size();
  Sim sim(std::move(sp.sys), {.neighbor = bdem::VerletList<double>(0.1 * kD), .contact = {kK, 1.0},
                              .bonds = std::move(sp.bonds), .failure = bdem::ProgressiveFailure<double>(3.0, 3.0)});
  sim.set_time_step(0.9 * sim.critical_time_step());
  REQUIRE(sim.break_log().size() == 1);  // the trigger, at the first force evaluation
  auto broken_energy = [&] {
    double e = 0;
    for (const auto& ev : sim.break_log()) e += ev.force * ev.force / (2 * kK);
    return e;
  };
  auto ledger = [&] {
    const auto e = sim.energies();
    res.max_contact = std::max(res.max_contact, e.contact);
    return modified_kinetic(sim) + e.bond + e.contact + broken_energy();
  };
  res.l0 = ledger();
  CHECK(res.l0 == Approx(u_all).epsilon(1e-12));  // at rest: the ledger is all the bonds held
  std::size_t logged = sim.break_log().size();
  std::vector<std::size_t> per_step;
  for (std::size_t n = 1; n <= steps; ++n) {
    const std::vector<Vec> x_before = sim.system().x;
    const double t_before = sim.time();
    sim.step();
    // allowance for the bonds that broke at the end of the previous step (file comment): their
    // break was logged at the instant this step started from
    for (std::size_t e = 0; e < logged; ++e) {
      const auto& ev = sim.break_log()[e];
      if (ev.time != t_before) continue;
      const Vec dxi = sim.system().x[ev.i] - x_before[ev.i], dxj = sim.system().x[ev.j] - x_before[ev.j];
      const Vec nrm = (x_before[ev.i] - x_before[ev.j]).normalized();  // force on i: ev.force * nrm
      res.allowance += 0.5 * std::abs(ev.force) * (dxi.norm() + dxj.norm());
      res.dead_work += 0.5 * ev.force * nrm.dot(dxi - dxj);
    }
    if (sim.break_log().size() > logged) {
      ++res.breaking_steps;
      res.steps_to_complete = n;
    }
    logged = sim.break_log().size();
    const double l = ledger();
    const double dev = std::abs(l - res.l0);
    res.max_dev = std::max(res.max_dev, dev);
    res.max_dev_over_allowance = std::max(res.max_dev_over_allowance, dev / (res.allowance + 1e-12 * res.l0));
    res.max_exact_dev = std::max(res.max_exact_dev, std::abs(l - res.dead_work - res.l0));
  }
  check_log(sim, res.bonds);
  res.k_end = sim.kinetic_energy();
  res.log = sim.break_log();
  res.x = sim.system().x;
  res.v = sim.system().v;
  return res;
}

}  // namespace

TEST_CASE("All bonds of a prestressed specimen exceeding their strength at once break in one step, each logged once, releasing no energy",
          "[stability][bonds][failure][cascade]") {
  using Cfg = CascadeCfg<bdem::ThresholdFailure<double>>;
  using Sim = bdem::Simulator<Cfg>;
  auto run = [](int threads) {
    ScopedThreads t(threads);
    Specimen sp = make_specimen(0.5 * kFp, 0.5 * kFp);
    const std::size_t nb = sp.bonds.size();
    const double u_before = bond_energy_all(sp);
    Sim sim(std::move(sp.sys), {.neighbor = bdem::VerletList<double>(0.1 * kD), .contact = {kK, 1.0},
                                .bonds = std::move(sp.bonds)});
    sim.set_time_step(0.9 * sim.critical_time_step());
    // all break at the constructor's force evaluation, in one step (step 0)
    REQUIRE(sim.break_log().size() == nb);
    for (const auto& ev : sim.break_log()) CHECK(ev.step == 0);
    check_log(sim, nb);
    // the log is in bond order: bond b is the b-th entry
    for (std::size_t b = 0; b < nb; ++b) {
      CHECK(sim.break_log()[b].i == sim.bonds().i[b]);
      CHECK(sim.break_log()[b].j == sim.bonds().j[b]);
    }
    CHECK(u_before > 0);
    // The stored energy vanishes with the bonds: their pairs do not touch (gap 0.02 d), and the
    // last bond force acts for one half kick (velocity Verlet) on particles at rest, giving them
    // no more than that half kick's energy. Afterwards nothing acts: E = K is constant and far
    // below what the bonds held.
    const auto e0 = sim.energies();
    CHECK(e0.bond == 0.0);
    CHECK(e0.contact == 0.0);
    CHECK(e0.total() == 0.0);
    sim.run(200);
    const auto e1 = sim.energies();
    CHECK(e1.contact == 0.0);
    // That half kick carries the net bond force on each mobile particle, which is zero up to
    // round-off (every mobile particle has all 12 neighbours, symmetrically): K ~ (1e-16)^2 x
    // the prestress scale. Bound 1e-12 of the stored energy.
    CHECK(e1.kinetic <= 1e-12 * u_before);
    std::cout << "[stability_cascade] all at once (" << threads << " thread(s)): " << nb << " bonds, "
              << sim.break_log().size() << " breaks in step 0, stored bond energy " << u_before << " J, K after 200 steps "
              << e1.kinetic << " J\n";
    return std::pair{sim.break_log(), sim.system().x};
  };
  const auto [log1, x1] = run(1);
  const auto [log2, x2] = run(2);
  REQUIRE(log1.size() == log2.size());
  for (std::size_t e = 0; e < log1.size(); ++e) {
    CHECK(log1[e].step == log2[e].step);
    CHECK(log1[e].i == log2[e].i);
    CHECK(log1[e].j == log2[e].j);
    CHECK(std::memcmp(&log1[e].force, &log2[e].force, sizeof(double)) == 0);
  }
  REQUIRE(x1.size() == x2.size());
  CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(Vec)) == 0);
}

TEST_CASE("A progressive-failure cascade runs through a prestressed specimen: every bond logged once, no energy from nowhere, same at 1 and 2 threads",
          "[stability][bonds][failure][cascade][parallel]") {
  const std::size_t steps = 100;
  const CascadeRun r1 = run_cascade(1, steps);
  std::cout << "[stability_cascade] cascade: " << r1.bonds << " bonds, all broken after " << r1.steps_to_complete
            << " steps, in " << r1.breaking_steps << " steps with breaks; ledger L0 = " << r1.l0 << " J, max |L - L0| = "
            << r1.max_dev << " J (" << r1.max_dev / r1.l0 << " of L0), allowance " << r1.allowance << " J, max dev/allowance "
            << r1.max_dev_over_allowance << ", K end " << r1.k_end << " J (" << r1.k_end / r1.l0
            << " of L0), max contact energy " << r1.max_contact << " J; exact: dead-bond work " << r1.dead_work
            << " J, max |L - W_dead - L0| / L0 = " << r1.max_exact_dev / r1.l0 << "\n";
  // A cascade: not all in one step, and complete well within the run.
  CHECK(r1.breaking_steps >= 3);
  CHECK(r1.steps_to_complete < steps / 2);
  // No contact during the run (the broken pairs have not closed their 40 um gap in 100 steps),
  // so the ledger below involves only bonds and velocity Verlet's exact kinetic identity.
  CHECK(r1.max_contact == 0.0);
  // The ledger (file comment), exactly: L - W_dead = L0 with W_dead the signed work of the dead
  // bonds' last half kicks, computed from the log and the displacements. Left: the geometric
  // nonlinearity of the trapezoid work of central springs (relative O(|dx|^2 / d^2) ~ 1e-12 of
  // a step's work) and round-off (~1e-16 x 1500 bonds x 100 steps): bound 1e-9 of L0.
  CHECK(r1.max_exact_dev <= 1e-9 * r1.l0);
  // ... and the bound on that work from |F| and the displacements holds at every step.
  CHECK(r1.max_dev_over_allowance <= 1.0);
  // No energy from nowhere: the particles end with at most what the bonds held (the ledger
  // says K_end = L0 - sum of broken energies + W_dead; here almost all of the stored energy
  // vanishes with the bonds that break before anything moves, and K_end is W_dead, ~0.8 % of it).
  CHECK(r1.k_end <= r1.l0);
  CHECK(r1.k_end > 1e-3 * r1.l0);  // something was released as motion
  // Same break log and state, bit for bit, at 2 threads (320 particles: two force blocks).
  const CascadeRun r2 = run_cascade(2, steps);
  REQUIRE(r1.log.size() == r2.log.size());
  bool same_log = true;
  for (std::size_t e = 0; e < r1.log.size(); ++e)
    same_log = same_log && r1.log[e].step == r2.log[e].step && r1.log[e].i == r2.log[e].i && r1.log[e].j == r2.log[e].j &&
               std::memcmp(&r1.log[e].force, &r2.log[e].force, sizeof(double)) == 0 &&
               std::memcmp(r1.log[e].position.data(), r2.log[e].position.data(), 3 * sizeof(double)) == 0;
  CHECK(same_log);
  CHECK(std::memcmp(r1.x.data(), r2.x.data(), r1.x.size() * sizeof(Vec)) == 0);
  CHECK(std::memcmp(r1.v.data(), r2.v.data(), r1.v.size() * sizeof(Vec)) == 0);
}
