// Dense packing by radius expansion (seed Eq. 1): the growth law, the random start, a packing
// reaching its target solid fraction with small overlaps, thread-count independence, and
// parameter validation.
#include <bdem/generate/radius_expansion.hpp>
#include <bdem/wall/plane_walls.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace {

/// Runs the enclosed code with n OpenMP threads and restores the previous setting.
using bdem::ScopedThreads;

/// Cubic box edge (m) that gives the initial solid fraction phi0 for p's particles.
double edge_for(const bdem::RadiusExpansionParams& p, double phi0) {
  return std::cbrt(double(p.particles) * p.mean_initial_volume() / phi0);
}

/// Particle-particle contacts of every particle, by testing all pairs with the same expression
/// as Simulator::for_each_contact.
std::vector<int> brute_force_contacts(const bdem::System<double>& s) {
  std::vector<int> c(s.size(), 0);
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j) {
      if (i == j) continue;
      const bdem::Vec3<double> d = s.x[i] - s.x[j];
      const double rs = s.radius[i] + s.radius[j];
      if (d.squaredNorm() < rs * rs) ++c[i];
    }
  return c;
}

/// Checks that validate() and radius_expansion() both throw InvalidParameter naming `name`.
void require_rejected(const bdem::RadiusExpansionParams& p, const std::string& name) {
  INFO("parameter " << name);
  REQUIRE_THROWS_AS(p.validate(), bdem::InvalidParameter);
  REQUIRE_THROWS_WITH(p.validate(), Catch::Contains("'" + name + "'"));
  std::mt19937_64 rng(1);
  REQUIRE_THROWS_AS(bdem::radius_expansion<double>(p, rng), bdem::InvalidParameter);
}

}  // namespace

TEST_CASE("The growth rate follows Eq. 1 and is zero once a particle has c_hat contacts", "[radius_expansion]") {
  const double Rdot = 500.0;  // 1/s
  const double c_hat = 10.0;
  // Exact values: the formula is one multiply-add, so equality up to one rounding (1e-15).
  CHECK(bdem::normalized_growth_rate(0, Rdot, c_hat) == Rdot);
  CHECK(bdem::normalized_growth_rate(5, Rdot, c_hat) == Approx(0.5 * Rdot).epsilon(1e-15));
  CHECK(bdem::normalized_growth_rate(9, Rdot, c_hat) == Approx(0.1 * Rdot).epsilon(1e-14));
  CHECK(bdem::normalized_growth_rate(10, Rdot, c_hat) == 0.0);
  CHECK(bdem::normalized_growth_rate(11, Rdot, c_hat) == 0.0);
  CHECK(bdem::normalized_growth_rate(40, Rdot, c_hat) == 0.0);
  // non-integer c_hat: 7 contacts of 7.5 still grow, 8 do not
  CHECK(bdem::normalized_growth_rate(7, Rdot, 7.5) > 0.0);
  CHECK(bdem::normalized_growth_rate(8, Rdot, 7.5) == 0.0);
  // radius update r (1 + dt rate): unchanged, bit for bit, at c_n >= c_hat
  const double r = 1.234e-3, dt = 2e-8;
  CHECK(bdem::grown_radius(r, 10, Rdot, c_hat, dt) == r);
  CHECK(bdem::grown_radius(r, 12, Rdot, c_hat, dt) == r);
  CHECK(bdem::grown_radius(r, 0, Rdot, c_hat, dt) == r * (1 + dt * Rdot));
}

TEST_CASE("During a packing a particle grows only while it has fewer than c_hat contacts", "[radius_expansion]") {
  // Small and fast: 150 spheres, c_hat = 4 so that many particles reach it, Rdot dt ~ 1e-4.
  // The observer sees every step before its growth update; contacts are recounted here by brute
  // force and the next radius is checked against Eq. 1. One thread: tiny system (see below).
  ScopedThreads one(1);
  bdem::RadiusExpansionParams p;
  p.particles = 150;
  p.c_hat = 4;
  p.growth_rate = 5000;
  p.target_solid_fraction = 0.62;
  p.max_mean_overlap = 0.05;
  p.max_steps = 4000;
  p.observe_every = 1;
  p.box_x = p.box_y = p.box_z = edge_for(p, 0.2);
  std::vector<double> r_prev;
  std::vector<int> c_prev;
  double dt_prev = 0;
  std::size_t held = 0, grew = 0, bad = 0;
  std::mt19937_64 rng(7);
  auto observer = [&](const bdem::RadiusExpansionProgress& q, const bdem::System<double>& s) {
    if (!r_prev.empty()) {
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (c_prev[i] >= p.c_hat) {
          ++held;
          if (s.radius[i] != r_prev[i]) ++bad;  // must not change at all
        } else {
          ++grew;
          const double expect = bdem::grown_radius(r_prev[i], c_prev[i], p.growth_rate, p.c_hat, dt_prev);
          if (!(std::abs(s.radius[i] - expect) <= 1e-14 * expect)) ++bad;
        }
      }
    }
    r_prev = s.radius;
    c_prev = brute_force_contacts(s);
    dt_prev = q.time_step;
  };
  const auto res = bdem::radius_expansion<double>(p, rng, observer);
  INFO("stopped by " << bdem::to_string(res.stopped_by) << " after " << res.growth_steps << " steps; "
                     << held << " particle-steps held, " << grew << " grown");
  CHECK(bad == 0);
  // The check means something only if many particle-steps were held at c_n >= c_hat.
  CHECK(held > 1000);
  CHECK(grew > 1000);
}

TEST_CASE("Growth ceases when every particle has c_hat contacts", "[radius_expansion]") {
  // c_hat = 1: a particle stops as soon as it touches another one; the run must end by
  // growth_ceased with every particle touching, well before the solid-fraction target.
  ScopedThreads one(1);
  bdem::RadiusExpansionParams p;
  p.particles = 100;
  p.c_hat = 1;
  p.growth_rate = 5000;
  p.target_solid_fraction = 0.9;
  p.max_mean_overlap = 0.5;
  p.max_steps = 50000;
  p.box_x = p.box_y = p.box_z = edge_for(p, 0.2);
  std::mt19937_64 rng(3);
  const auto res = bdem::radius_expansion<double>(p, rng);
  INFO("stopped by " << bdem::to_string(res.stopped_by) << " after " << res.growth_steps << " steps; phi "
                     << res.at_stop.solid_fraction << ", Z " << res.at_stop.mean_coordination << ", rattlers "
                     << res.at_stop.rattler_fraction);
  REQUIRE(res.stopped_by == bdem::PackingStop::growth_ceased);
  const auto c = brute_force_contacts(res.system);
  for (int ci : c) CHECK(ci >= 1);
  CHECK(res.at_stop.solid_fraction < p.target_solid_fraction);
}

TEST_CASE("The random start has no overlapping pair and no particle crossing a wall", "[radius_expansion]") {
  bdem::RadiusExpansionParams p;
  p.particles = 600;
  p.box_x = 0.024;
  p.box_y = 0.030;
  p.box_z = 0.036;
  std::mt19937_64 rng(11);
  const auto s = bdem::detail::random_sequential_addition<double>(p, rng);
  REQUIRE(s.size() == p.particles);
  double vol = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(s.radius[i] >= p.radius_min);
    CHECK(s.radius[i] <= p.radius_max);
    const double L[3] = {p.box_x, p.box_y, p.box_z};
    for (int d = 0; d < 3; ++d) {
      CHECK(s.x[i][d] >= s.radius[i]);
      CHECK(s.x[i][d] <= L[d] - s.radius[i]);
    }
    vol += bdem::sphere_volume(s.radius[i]);
  }
  for (int c : brute_force_contacts(s)) CHECK(c == 0);
  // Radii uniform in [min, max]: the solid fraction of 600 draws lies within 5 % of its
  // expectation (the relative standard deviation of the mean of r^3 is ~1.3 % here).
  CHECK(vol / (p.box_x * p.box_y * p.box_z) == Approx(p.initial_solid_fraction()).epsilon(0.05));
}

TEST_CASE("A packing of 500 spheres reaches its target solid fraction with small overlaps and interior coordination above 6", "[radius_expansion]") {
  // 500 spheres, r0 uniform in [0.9, 1.5] mm, initial solid fraction 0.22, k = 4.8e8 N/m,
  // Rdot = 500 1/s (Rdot dt ~ 1.4e-5 per step), c_hat = 10, target box solid fraction 0.59.
  //
  // Why 0.59 and not 0.60, and why the interior coordination: a box this small (~7.5 diameters
  // per side) is dominated by its wall layer, which is looser than the bulk and whose particles
  // have fewer particle-particle contacts (wall contacts do not count). Measured with this
  // setup over six seeds (2012, 1-5): at a box-wide 0.59 the mean overlap is 1.38-1.57 % of the
  // radius (max 5.2-7.5 %), the interior (2 mean diameters from the walls, ~70 particles) holds
  // 0.64-0.67 and has 6.2-6.7 contacts per particle, while the box-wide coordination is 5.3-5.5.
  // A box-wide 0.60 needs ~1.9 % mean overlap at this size, too close to 2 % to assert; larger
  // boxes reach it with less (4000 spheres: 0.4-0.8 %). Note that such overlaps are stored
  // stress: ~1.1 GPa on the walls here, with the granite-like k = 4.8e8 N/m.
  //
  // One thread: the result does not depend on the thread count (tested below), and at 500
  // particles the parallel regions cost more than they save on a shared machine.
  ScopedThreads one(1);
  bdem::RadiusExpansionParams p;
  p.particles = 500;
  p.radius_min = 0.9e-3;
  p.radius_max = 1.5e-3;
  p.growth_rate = 500;
  p.c_hat = 10;
  p.target_solid_fraction = 0.59;
  p.max_mean_overlap = 0.05;  // not meant to stop this run
  p.max_steps = 200000;
  p.box_x = p.box_y = p.box_z = edge_for(p, 0.22);
  std::mt19937_64 rng(2012);
  const auto res = bdem::radius_expansion<double>(p, rng);
  const auto& st = res.at_stop;
  INFO("stopped by " << bdem::to_string(res.stopped_by) << " after " << res.growth_steps << " steps; phi "
                     << st.solid_fraction << ", interior phi " << st.interior_solid_fraction << ", mean overlap "
                     << st.mean_overlap << ", max overlap " << st.max_overlap << ", Z " << st.mean_coordination
                     << ", interior Z " << st.interior_mean_coordination << " (" << st.interior_particles
                     << " particles), rattlers " << st.rattler_fraction);
  REQUIRE(res.stopped_by == bdem::PackingStop::solid_fraction);
  REQUIRE(res.system.size() == p.particles);
  // The target is checked every step and one step scales every volume by at most
  // (1 + Rdot dt)^3, so the stop lands in [target, target (1 + Rdot dt)^3].
  const double overshoot = std::pow(1 + p.growth_rate * res.final_time_step, 3);
  CHECK(st.solid_fraction >= p.target_solid_fraction);
  CHECK(st.solid_fraction <= p.target_solid_fraction * overshoot);
  // Overlaps small (measured 1.4-1.6 %), no particle pushed deep into another (measured <= 7.5 %).
  CHECK(st.mean_overlap < 0.02);
  CHECK(st.max_overlap < 0.10);
  CHECK(st.max_wall_overlap < 0.10);
  // Above the isostatic 6 in the interior (measured 6.2-6.7); the bulk is denser than the box
  // (measured 0.64-0.67 against 0.59).
  CHECK(st.interior_particles >= 40);
  CHECK(st.interior_mean_coordination > 6.0);
  CHECK(st.interior_solid_fraction > 0.62);
  // Net solid fraction (lenses and wall caps removed) is below the plain sum, by little.
  CHECK(st.solid_fraction_net < st.solid_fraction);
  CHECK(st.solid_fraction_net > st.solid_fraction - 0.005);
  // The size ratio (initial 1.667) is roughly kept: Eq. 1 is a relative rate (measured 1.70-1.79).
  CHECK(st.radius_max / st.radius_min == Approx(p.radius_max / p.radius_min).epsilon(0.15));
  // The final dt is below the stable limit of the grown particles.
  bdem::Simulator<bdem::RadiusExpansionConfig<double>> check(
      res.system, {.neighbor = bdem::VerletList<double>(1e-4), .contact = {p.stiffness, p.restitution}, .walls = res.walls});
  CHECK(res.final_time_step <= p.time_step_fraction * check.critical_time_step());
}

TEST_CASE("The packing is identical bit for bit at 1 and 2 threads", "[radius_expansion]") {
  // 400 spheres, fast growth so that contacts, overlaps and Verlet rebuilds happen within a
  // few hundred steps, then a short relaxation. Bitwise equality: no tolerance.
  bdem::RadiusExpansionParams p;
  p.particles = 400;
  p.growth_rate = 40000;
  p.max_steps = 150;
  p.relax_steps = 20;
  p.time_step_interval = 50;
  p.box_x = p.box_y = p.box_z = edge_for(p, 0.22);
  auto run = [&](int threads) {
    ScopedThreads t(threads);
    std::mt19937_64 rng(99);
    return bdem::radius_expansion<double>(p, rng);
  };
  const auto a = run(1);
  const auto b = run(2);
  REQUIRE(a.stopped_by == bdem::PackingStop::max_steps);
  REQUIRE(a.at_stop.contacts > 100);  // the growth law saw contacts
  REQUIRE(a.system.size() == b.system.size());
  std::size_t diff = 0;
  for (std::size_t i = 0; i < a.system.size(); ++i)
    diff += a.system.x[i] != b.system.x[i] || a.system.v[i] != b.system.v[i] ||
            a.system.radius[i] != b.system.radius[i] || a.system.mass[i] != b.system.mass[i];
  CHECK(diff == 0);
  CHECK(a.growth_steps == b.growth_steps);
  CHECK(a.final_time_step == b.final_time_step);
  CHECK(a.at_stop.solid_fraction == b.at_stop.solid_fraction);
  CHECK(a.at_stop.mean_overlap == b.at_stop.mean_overlap);
  CHECK(a.at_end.kinetic_energy == b.at_end.kinetic_energy);
  CHECK(a.at_end.contacts == b.at_end.contacts);
}

TEST_CASE("The contact counts recorded in the force phase equal a walk of the neighbor lists", "[radius_expansion]") {
  // RadiusExpansionConfig records every particle's contacts while it computes the forces
  // (Config::contact_counts); count_contacts reads them instead of walking the lists again. On a
  // start (solid fraction 0.2) grown by 25 % (many contacts, particles across the walls) and
  // stepped, with a removed particle, the recorded counts, overlap sums and maxima equal the
  // walk's bit for bit, the particle counts those of a brute-force test of all pairs, and a
  // changed radius makes count_contacts walk the lists again.
  using Sim = bdem::Simulator<bdem::RadiusExpansionConfig<double>>;
  bdem::RadiusExpansionParams p;
  p.particles = 300;
  p.box_x = p.box_y = p.box_z = edge_for(p, 0.2);
  std::mt19937_64 rng(5);
  auto start = bdem::detail::random_sequential_addition<double>(p, rng);
  for (std::size_t i = 0; i < start.size(); ++i) start.set_radius(bdem::Index(i), 1.25 * start.radius[i]);
  start.flags[7] |= bdem::flag::removed;
  bdem::PlaneWalls<double> walls;
  walls.add_box(bdem::Vec3<double>::Zero(), bdem::Vec3<double>(p.box_x, p.box_y, p.box_z), p.wall_stiffness, p.restitution);
  Sim sim(std::move(start), {.neighbor = bdem::VerletList<double>(0.4 * 2 * p.radius_max),
                             .contact = {p.stiffness, p.restitution},
                             .walls = walls});
  sim.compute_forces();
  sim.set_time_step(0.2 * sim.critical_time_step());
  auto same = [&](const char* when) {
    INFO(when);
    bdem::detail::ContactCounts fused, walked;
    bdem::detail::count_contacts(sim, fused);
    bdem::detail::count_contacts(sim, walked, false);
    CHECK(fused.particle == walked.particle);
    CHECK(fused.wall == walked.wall);
    CHECK(fused.overlap == walked.overlap);
    CHECK(fused.max_overlap == walked.max_overlap);
    return fused;
  };
  REQUIRE(sim.contact_counts_current());
  auto c0 = same("after compute_forces");
  int contacts = 0, walls_crossed = 0;
  for (std::size_t i = 0; i < sim.system().size(); ++i) contacts += c0.particle[i], walls_crossed += c0.wall[i];
  CHECK(contacts > 300);      // the grown start is crowded
  CHECK(walls_crossed > 20);  // and pokes through the walls
  sim.run(50);
  REQUIRE(sim.contact_counts_current());
  const auto c1 = same("after 50 steps");
  // all pairs, the removed particle left out (the lists leave it out)
  auto brute_without_removed = [&] {
    auto X = sim.system();
    X.x[7] = bdem::Vec3<double>::Constant(1e3);
    auto c = brute_force_contacts(X);
    c[7] = 0;
    return c;
  };
  auto brute = brute_without_removed();
  CHECK(c1.particle == brute);
  sim.set_radius(3, 1.1 * sim.system().radius[3]);
  CHECK_FALSE(sim.contact_counts_current());
  const auto c2 = same("after a radius changed");
  brute = brute_without_removed();
  CHECK(c2.particle == brute);
  sim.step();
  CHECK(sim.contact_counts_current());
  same("after the next step");
}

TEST_CASE("Bad packing parameters throw InvalidParameter naming the parameter", "[radius_expansion]") {
  const bdem::RadiusExpansionParams good;
  REQUIRE_NOTHROW(good.validate());
  auto with = [&](auto&& change) {
    bdem::RadiusExpansionParams p = good;
    change(p);
    return p;
  };
  require_rejected(with([](auto& p) { p.radius_min = -1e-3; }), "radius_min");
  require_rejected(with([](auto& p) { p.radius_max = -1e-3; }), "radius_max");
  require_rejected(with([](auto& p) { p.radius_max = 0.5 * p.radius_min; }), "radius_max");
  require_rejected(with([](auto& p) { p.c_hat = 0; }), "c_hat");
  require_rejected(with([](auto& p) { p.c_hat = -10; }), "c_hat");
  require_rejected(with([](auto& p) { p.growth_rate = 0; }), "growth_rate");
  require_rejected(with([](auto& p) { p.growth_rate = -500; }), "growth_rate");
  require_rejected(with([](auto& p) { p.growth_rate = std::nan(""); }), "growth_rate");
  // box smaller than the largest particle (diameter 3 mm)
  require_rejected(with([](auto& p) { p.box_x = 2e-3; }), "box_x");
  require_rejected(with([](auto& p) { p.box_z = 1e-3; }), "box_z");
  require_rejected(with([](auto& p) { p.box_y = -0.03; }), "box_y");
  // too many particles for the box: random sequential addition would jam
  require_rejected(with([](auto& p) { p.particles = 5000; }), "initial_solid_fraction");
  require_rejected(with([](auto& p) { p.density = 0; }), "density");
  require_rejected(with([](auto& p) { p.stiffness = -1; }), "stiffness");
  require_rejected(with([](auto& p) { p.restitution = 0; }), "restitution");
  require_rejected(with([](auto& p) { p.time_step_fraction = 1.5; }), "time_step_fraction");
  require_rejected(with([](auto& p) { p.target_solid_fraction = 0.1; }), "target_solid_fraction");
  require_rejected(with([](auto& p) { p.max_mean_overlap = 0; }), "max_mean_overlap");
  require_rejected(with([](auto& p) { p.damping_rate = -1; }), "damping_rate");
}
