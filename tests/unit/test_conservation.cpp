// Conservation laws: momentum of a closed, damped system to round-off; total energy of an
// undamped system in a box bounded over 1e5 velocity Verlet steps (no secular drift).
#include <bdem/bdem.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;
constexpr double kDensity = 2600.0;

/// Small systems (a few hundred particles) run serially: threads would only add fork/join cost.
using bdem::ScopedThreads;

/// A free cloud: no walls, no gravity.
struct CloudConfig : bdem::DefaultConfig<double> {
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
};
struct BoxConfig : bdem::DefaultConfig<double> {
  using body_force = bdem::NoBodyForce<double>;
};
struct GravityBoxConfig : bdem::DefaultConfig<double> {};

/// Random sequential addition of n spheres (radii uniform in [rmin, rmax]) with centres in
/// `inside(p, r)`, rejecting overlaps above 2 % of the smaller radius.
template <class Inside, class Gen>
bdem::System<double> random_spheres(std::size_t n, double rmin, double rmax, Inside inside, Gen gen,
                                    std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  bdem::System<double> s;
  while (s.size() < n) {
    const double r = rmin + (rmax - rmin) * u01(rng);
    const Vec p = gen(r);
    if (!inside(p, r)) continue;
    bool ok = true;
    for (std::size_t j = 0; j < s.size() && ok; ++j)
      ok = (p - s.x[j]).norm() > s.radius[j] + r - 0.02 * std::min(r, s.radius[j]);
    if (ok) s.add(p, r, kDensity);
  }
  return s;
}

Vec total_momentum(const bdem::System<double>& s) {
  Vec p = Vec::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) p += s.mass[i] * s.v[i];
  return p;
}

}  // namespace

TEST_CASE("A closed damped cloud of colliding spheres conserves momentum to round-off", "[conservation][momentum]") {
  const ScopedThreads one(1);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::size_t n = 400;
  const double rmin = 1e-3, rmax = 2e-3, cloud = 0.017;  // solid fraction ~0.3
  auto sys = random_spheres(
      n, rmin, rmax, [&](const Vec& p, double) { return p.norm() < cloud; },
      [&](double) { return Vec(cloud * (2 * u01(rng) - 1), cloud * (2 * u01(rng) - 1), cloud * (2 * u01(rng) - 1)); },
      rng);
  // Collapsing cloud (0.5 m/s inwards at the rim) with random thermal motion and a common drift,
  // so the total momentum is not zero.
  const Vec drift(0.3, -0.2, 0.1);
  for (std::size_t i = 0; i < n; ++i)
    sys.v[i] = drift - 0.5 / cloud * sys.x[i] + 0.2 * Vec(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
  // The default neighbor search (a Verlet list with a skin, whichever layout the default is).
  using Sim = bdem::Simulator<CloudConfig>;
  Sim sim(std::move(sys), {.neighbor = Sim::neighbor_type(0.3 * rmin),
                                                    .contact = {1e3, 0.5}});  // dashpot on
  sim.set_time_step(2e-5);  // guard ~4e-5 s
  sim.compute_forces();

  const Vec p0 = total_momentum(sim.system());
  double scale = 0;  // sum of |m v| at the start
  for (std::size_t i = 0; i < n; ++i) scale += sim.system().mass[i] * sim.system().v[i].norm();
  const double m_total = [&] { double m = 0; for (double mi : sim.system().mass) m += mi; return m; }();
  auto internal_kinetic = [&] {
    const Vec vc = total_momentum(sim.system()) / m_total;
    double e = 0;
    for (std::size_t i = 0; i < n; ++i) e += 0.5 * sim.system().mass[i] * (sim.system().v[i] - vc).squaredNorm();
    return e;
  };
  const double ek0 = internal_kinetic();

  double worst_p = 0, worst_f = 0, max_coordination = 0;
  for (int step = 1; step <= 5000; ++step) {
    sim.step();
    const auto& s = sim.system();
    worst_p = std::max(worst_p, (total_momentum(s) - p0).norm() / scale);
    Vec fsum = Vec::Zero();
    double fabs = 0;
    for (std::size_t i = 0; i < n; ++i) {
      fsum += s.f[i];
      fabs += s.f[i].norm();
    }
    if (fabs > 0) worst_f = std::max(worst_f, fsum.norm() / fabs);
    if (step % 100 == 0) max_coordination = std::max(max_coordination, sim.mean_coordination());
  }
  const double ek1 = internal_kinetic();
  INFO("max |P(t) - P(0)| / sum |m v| = " << worst_p << "; max |sum f| / sum |f| = " << worst_f
                                          << "; internal kinetic energy " << ek0 << " -> " << ek1
                                          << " J; max mean coordination " << max_coordination);
  std::cout << "[conservation] momentum: max |P(t)-P(0)|/sum|m v| = " << worst_p
            << " over 5000 steps (N = " << n << ")\n";
  // Tolerance 1e-13 (brief): the pair forces are exactly antisymmetric (same operands, negated
  // normal), so only the rounding of each particle's force sum and velocity update remains,
  // ~eps per particle and step, growing like a random walk: ~1e-16 sqrt(steps / N) ~ 4e-16.
  CHECK(worst_p <= 1e-13);
  // Each step's contact forces sum to zero up to the rounding of the N-term sum.
  CHECK(worst_f <= 1e-13);
  // The test is only meaningful with many dissipative collisions: the internal kinetic energy
  // fell by more than 20 % and particles had, on average, more than half a contact.
  CHECK(ek1 < 0.8 * ek0);
  CHECK(max_coordination > 0.5);
}

namespace {

struct EnergyRun {
  double max_rel_error = 0;  ///< max |E(t) - E(0)| / E_kin(0) over the samples
  double drift = 0;          ///< (mean of last 10 % - mean of first 10 % of samples) / E_kin(0)
  double omega_dt = 0;       ///< omega dt of the stiffest particle-particle contact
  std::size_t contacts_seen = 0;
  std::size_t wall_hits_seen = 0;
};

/// 100 spheres in a closed box, e = 1 for particles and walls, optionally with gravity;
/// `steps` velocity Verlet steps of t_c / steps_per_contact, energy sampled every 100 steps.
template <class Config>
EnergyRun energy_run(std::size_t steps, double steps_per_contact, Vec g) {
  const ScopedThreads one(1);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::size_t n = 100;
  const double rmin = 1e-3, rmax = 1.5e-3, k = 1e3, L = 0.016;  // solid fraction ~0.2
  auto sys = random_spheres(
      n, rmin, rmax,
      [&](const Vec& p, double r) { return (p.array() > r).all() && (p.array() < L - r).all(); },
      [&](double) { return Vec(L * u01(rng), L * u01(rng), L * u01(rng)); }, rng);
  for (auto& v : sys.v) v = Vec(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);  // |v| ~ 0.5 m/s
  const double m_min = sys.min_mobile_mass();
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec::Constant(L), k, 1.0);
  using Sim = bdem::Simulator<Config>;
  typename Sim::Parts parts{.neighbor = typename Sim::neighbor_type(0.3 * rmin), .contact = {k, 1.0},
                                                .walls = walls};
  if constexpr (bdem::Simulator<Config>::has_body_force) parts.body_force.g = g;
  bdem::Simulator<Config> sim(std::move(sys), parts);
  // The shortest contact: two of the lightest spheres, t_c = pi sqrt(m_eff / k).
  const double tc = bdem::contact_duration(k, m_min / 2, 0.0);
  const double dt = tc / steps_per_contact;
  sim.set_time_step(dt);
  sim.compute_forces();  // energies() needs an up-to-date neighbor list

  EnergyRun res;
  res.omega_dt = std::sqrt(k / (m_min / 2)) * dt;
  const double ek0 = sim.kinetic_energy();
  const double e0 = sim.energies().total();
  std::vector<double> samples;
  for (std::size_t s = 0; s < steps; s += 100) {
    sim.run(100);
    const bdem::Energies e = sim.energies();
    samples.push_back(e.total());
    res.max_rel_error = std::max(res.max_rel_error, std::abs(e.total() - e0) / ek0);
    if (e.contact > 0) ++res.contacts_seen;
    if (e.wall > 0) ++res.wall_hits_seen;
  }
  const std::size_t tenth = samples.size() / 10;
  double first = 0, last = 0;
  for (std::size_t i = 0; i < tenth; ++i) {
    first += samples[i];
    last += samples[samples.size() - 1 - i];
  }
  res.drift = (last - first) / double(tenth) / ek0;
  return res;
}

}  // namespace

TEST_CASE("An undamped system in a box keeps its total energy bounded over 1e5 velocity Verlet steps",
          "[conservation][energy]") {
  // dt = t_c / 40 for the stiffest contact (omega dt = pi / 40 = 0.079).
  const bool gravity = GENERATE(false, true);
  const EnergyRun r = gravity ? energy_run<GravityBoxConfig>(100000, 40, Vec(0, 0, -9.81))
                              : energy_run<BoxConfig>(100000, 40, Vec::Zero());
  std::cout << "[conservation] energy" << (gravity ? " (gravity)" : "") << ": 1e5 steps, omega dt = " << r.omega_dt
            << ", max |E(t)-E(0)|/E_kin(0) = " << r.max_rel_error << ", drift (last 10% - first 10%) = " << r.drift
            << "\n";
  INFO("gravity " << gravity << ": max relative energy error " << r.max_rel_error << ", drift " << r.drift
                  << ", samples with contacts " << r.contacts_seen << ", with wall contacts " << r.wall_hits_seen);
  // Velocity Verlet is symplectic: it conserves a shadow energy that differs from E by
  // O((omega dt)^2) while a contact is active (relative amplitude ~ (omega dt)^2 / 8 ~ 8e-4 of the
  // colliding pair's energy), with no secular drift. The contact onset is a kink (force C0, not
  // C1), which adds a small random error per collision, O((omega dt)^3), i.e. a random walk of
  // ~sqrt(collisions) * 5e-4 * (pair energy / total) -- well below 1e-3 of the total here.
  // Bound 5e-3 of the initial kinetic energy for both: a factor ~5 above these estimates, and
  // an order of magnitude below what a first-order scheme (or any dashpot) would produce.
  CHECK(r.max_rel_error <= 5e-3);
  CHECK(std::abs(r.drift) <= 5e-3);
  // Meaningful only with many collisions between particles and with the walls.
  CHECK(r.contacts_seen >= 100);
  CHECK(r.wall_hits_seen >= 100);
}
