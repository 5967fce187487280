// Contact law tests: restitution and contact duration of the repulsive-only linear
// spring-dashpot (measured in full simulations and checked against an independent integration
// of the contact ODE), the restitution <-> damping-ratio relations, a sphere settling on a plane
// under gravity, and a sphere compressed by a moving plane (platen).
#include <bdem/bdem.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

constexpr double kDensity = 2600.0;  // kg/m^3, granite-like ballast
constexpr double kGravity = 9.81;    // m/s^2

/// Runs the enclosed code with n OpenMP threads and restores the previous setting. The systems
/// here hold one or two particles: a parallel region per loop would only add fork/join cost.
using bdem::ScopedThreads;

/// Two free spheres, nothing else: no walls, no gravity, every pair tested.
struct PairConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
};

/// One sphere and planes, no gravity.
struct WallConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using body_force = bdem::NoBodyForce<double>;
};

/// One sphere and planes with gravity.
struct GravityWallConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
};

struct CollisionResult {
  double restitution = 0;       ///< relative separation speed / approach speed
  double duration = 0;          ///< (steps with a non-zero force on particle 0) * dt, s
  double expected_duration = 0; ///< bdem::contact_duration(k, m_eff, zeta), s
  bool ever_pulled = false;     ///< force on particle 0 pointed towards particle 1 at some step
  bool off_axis = false;        ///< force had a component off the line of centres
  int clamped_steps = 0;        ///< steps with geometric overlap but zero force
  int force_steps = 0;
};

/// Head-on collision of spheres of radii r0, r1 approaching at relative speed v0 along x.
CollisionResult head_on(double e, double r0, double r1) {
  const ScopedThreads one(1);
  const double k = 1e5;  // N/m
  const double v0 = 1.0; // m/s approach speed
  bdem::System<double> sys;
  const double m0 = bdem::sphere_mass(r0, kDensity), m1 = bdem::sphere_mass(r1, kDensity);
  const double m_eff = m0 * m1 / (m0 + m1);
  const double zeta = bdem::damping_ratio_from_restitution(e);
  const double tc = bdem::contact_duration(k, m_eff, zeta);
  const double dt = tc / 500;
  // Start separated by a gap that is not a whole number of steps, zero total momentum.
  const double gap = v0 * dt * 10.37;
  sys.add(Vec(-r0 - 0.5 * gap, 0, 0), r0, kDensity, Vec(v0 * m1 / (m0 + m1), 0, 0));
  sys.add(Vec(r1 + 0.5 * gap, 0, 0), r1, kDensity, Vec(-v0 * m0 / (m0 + m1), 0, 0));
  bdem::Simulator<PairConfig> sim(std::move(sys), {.neighbor = {}, .contact = {k, e}});
  sim.set_time_step(dt);  // far below the (12-contact) guard: must be accepted

  CollisionResult res;
  res.expected_duration = tc;
  bool started = false;
  int quiet = 0;
  for (int step = 0; step < 5000 && quiet < 50; ++step) {
    sim.step();
    const auto& s = sim.system();
    const Vec f0 = s.f[0];
    const Vec d = s.x[0] - s.x[1];
    const double overlap = r0 + r1 - d.norm();
    if (f0.norm() > 0) {
      started = true;
      ++res.force_steps;
      if (f0.dot(d) < 0) res.ever_pulled = true;
      if (f0.y() != 0 || f0.z() != 0) res.off_axis = true;
    } else {
      if (overlap > 0) ++res.clamped_steps;
      if (started) ++quiet;
    }
  }
  const auto& s = sim.system();
  res.restitution = (s.v[1] - s.v[0]).dot(Vec(1, 0, 0)) / v0;
  res.duration = res.force_steps * dt;
  return res;
}

/// Sphere of radius r hitting a plane z = 0 at speed v0; m_eff is the sphere's mass.
CollisionResult wall_impact(double e) {
  const ScopedThreads one(1);
  const double kw = 2e5, r = 0.01, v0 = 1.0;
  bdem::System<double> sys;
  const double m = bdem::sphere_mass(r, kDensity);
  const double zeta = bdem::damping_ratio_from_restitution(e);
  const double tc = bdem::contact_duration(kw, m, zeta);
  const double dt = tc / 500;
  sys.add(Vec(0, 0, r + v0 * dt * 7.61), r, kDensity, Vec(0, 0, -v0));
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, e);
  bdem::Simulator<WallConfig> sim(std::move(sys), {.neighbor = {}, .contact = {1e5, 0.5}, .walls = walls});
  sim.set_time_step(dt);
  CollisionResult res;
  res.expected_duration = tc;
  bool started = false;
  int quiet = 0;
  for (int step = 0; step < 5000 && quiet < 50; ++step) {
    sim.step();
    const auto& s = sim.system();
    const Vec f = s.f[0];
    if (f.norm() > 0) {
      started = true;
      ++res.force_steps;
      if (f.z() < 0) res.ever_pulled = true;
      if (f.x() != 0 || f.y() != 0) res.off_axis = true;
    } else {
      if (r - s.x[0].z() > 0) ++res.clamped_steps;
      if (started) ++quiet;
    }
  }
  res.restitution = sim.system().v[0].z() / v0;
  res.duration = res.force_steps * dt;
  return res;
}

/// Independent reference: integrates y'' + 2 zeta y' + y = 0, y(0) = 0, y'(0) = 1 (time in
/// units of 1/omega0) with classical RK4 until the repulsive-only force y + 2 zeta y' reaches
/// zero; returns {restitution -y'(t_end), t_end}.
struct OdeContact {
  double restitution, duration;
};
OdeContact integrate_contact_ode(double zeta) {
  auto rk4 = [zeta](double& y, double& v, double h) {
    auto acc = [zeta](double yy, double vv) { return -yy - 2 * zeta * vv; };
    const double k1y = v, k1v = acc(y, v);
    const double k2y = v + 0.5 * h * k1v, k2v = acc(y + 0.5 * h * k1y, v + 0.5 * h * k1v);
    const double k3y = v + 0.5 * h * k2v, k3v = acc(y + 0.5 * h * k2y, v + 0.5 * h * k2v);
    const double k4y = v + h * k3v, k4v = acc(y + h * k3y, v + h * k3v);
    y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  };
  auto force = [zeta](double y, double v) { return y + 2 * zeta * v; };
  const double h = 1e-4;
  double y = 0, v = 1, t = 0;
  // Step forward until the next step would make the force negative.
  for (;;) {
    double yn = y, vn = v;
    rk4(yn, vn, h);
    if (force(yn, vn) <= 0) break;
    y = yn;
    v = vn;
    t += h;
  }
  // Bisect the length of the last step.
  double lo = 0, hi = h;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    double yn = y, vn = v;
    rk4(yn, vn, mid);
    (force(yn, vn) > 0 ? lo : hi) = mid;
  }
  double yn = y, vn = v;
  rk4(yn, vn, lo);
  return {-vn, t + lo};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Head-on collisions
// ---------------------------------------------------------------------------------------------

TEST_CASE("A head-on collision of two spheres reproduces the set restitution and contact duration",
          "[contact][collision]") {
  const double e = GENERATE(0.3, 0.5, 0.7, 0.9);
  // Equal spheres, and unequal ones (mass ratio 3.375) to check the effective mass is used.
  const double r1 = GENERATE(0.01, 0.015);
  const CollisionResult c = head_on(e, 0.01, r1);
  INFO("e = " << e << ", r1 = " << r1 << ": measured e = " << c.restitution << " (relative error "
              << (c.restitution - e) / e << "), duration " << c.duration << " s vs "
              << c.expected_duration << " s (relative error "
              << (c.duration - c.expected_duration) / c.expected_duration << ")");
  // Tolerance 1 %: dt = t_c/500; the error of velocity Verlet with a dashpot seen at the
  // half-step velocity and with a contact starting between two steps is O(omega dt) ~ 0.5 %.
  CHECK(std::abs(c.restitution - e) <= 0.01 * e);
  // Tolerance 1 %: the duration is counted in whole steps, resolution dt = t_c/500 = 0.2 %.
  CHECK(std::abs(c.duration - c.expected_duration) <= 0.01 * c.expected_duration);
  CHECK_FALSE(c.ever_pulled);
  CHECK_FALSE(c.off_axis);  // head-on: the force lies exactly on the x axis
  // The law k delta + c delta_dot reaches zero while the spheres still overlap: the clamp must
  // have been active for a few steps (this is what makes the "never pulls" check meaningful).
  CHECK(c.clamped_steps > 0);
}

TEST_CASE("An elastic head-on collision (e = 1) is elastic and lasts half a period", "[contact][collision]") {
  const CollisionResult c = head_on(1.0, 0.01, 0.012);
  INFO("measured e = " << c.restitution << ", duration " << c.duration << " vs " << c.expected_duration);
  // Tolerance 1e-4: without dashpot velocity Verlet conserves the energy of a collision up to
  // O((omega dt)^2) ~ 4e-5 (dt = t_c/500).
  CHECK(std::abs(c.restitution - 1.0) <= 1e-4);
  // Tolerance 1 %: whole-step counting, resolution 0.2 %.
  CHECK(std::abs(c.duration - c.expected_duration) <= 0.01 * c.expected_duration);
  CHECK_FALSE(c.ever_pulled);
  // Without a dashpot the force vanishes exactly when the overlap does: at most one sampled
  // instant can fall between the two.
  CHECK(c.clamped_steps <= 1);
}

TEST_CASE("A sphere hitting a plane reproduces the wall's restitution and contact duration", "[contact][wall]") {
  const double e = GENERATE(0.3, 0.5, 0.7, 0.9);
  const CollisionResult c = wall_impact(e);
  INFO("e = " << e << ": measured e = " << c.restitution << ", duration " << c.duration << " s vs "
              << c.expected_duration << " s");
  // Same tolerances and reasons as for the particle pair (dt = t_c/500).
  CHECK(std::abs(c.restitution - e) <= 0.01 * e);
  CHECK(std::abs(c.duration - c.expected_duration) <= 0.01 * c.expected_duration);
  CHECK_FALSE(c.ever_pulled);
  CHECK_FALSE(c.off_axis);
  CHECK(c.clamped_steps > 0);
}

TEST_CASE("The contact law never pulls and has the linear spring-dashpot form", "[contact][law]") {
  const double k = 2e5, e = 0.4;
  const bdem::LinearSpringDashpot<double> law(k, e);
  const double m1 = 0.01, m2 = 0.03;
  const double ims = 1 / m1 + 1 / m2;
  const double c = bdem::dashpot_coefficient(law.damping_ratio(), k, 1 / ims);
  // Approaching: spring plus dashpot. Relative tolerance 1e-14: a few roundings.
  CHECK(law.force(1e-4, 0.5, ims) == Approx(k * 1e-4 + c * 0.5).epsilon(1e-14));
  // Separating fast with little overlap: the unclamped law would pull; the force is exactly 0.
  REQUIRE(k * 1e-6 - c * 2.0 < 0);
  CHECK(law.force(1e-6, -2.0, ims) == 0.0);
  // Separating slowly: still repulsive.
  CHECK(law.force(1e-4, -1e-3, ims) == Approx(k * 1e-4 - c * 1e-3).epsilon(1e-14));
  // e = 1: pure spring.
  const bdem::LinearSpringDashpot<double> elastic(k, 1.0);
  CHECK(elastic.damping_ratio() == 0.0);
  CHECK(elastic.force(3e-5, -7.0, ims) == Approx(k * 3e-5).epsilon(1e-15));
}

// ---------------------------------------------------------------------------------------------
// Restitution <-> damping ratio
// ---------------------------------------------------------------------------------------------

TEST_CASE("restitution_from_damping_ratio and damping_ratio_from_restitution are inverse functions",
          "[contact][restitution]") {
  double worst = 0;
  for (int i = 0; i <= 2000; ++i) {
    // e from 1 down to 0.01 (exclusive of 0.01 itself is not needed: include it)
    const double e = 0.01 + (1.0 - 0.01) * i / 2000.0;
    const double zeta = bdem::damping_ratio_from_restitution(e);
    const double back = bdem::restitution_from_damping_ratio(zeta);
    worst = std::max(worst, std::abs(back - e));
  }
  INFO("max |e(zeta(e)) - e| = " << worst);
  // Tolerance 1e-12 (absolute, e is O(1)): the bisection runs to full double precision.
  CHECK(worst <= 1e-12);
  CHECK(bdem::damping_ratio_from_restitution(1.0) == 0.0);
  CHECK(bdem::restitution_from_damping_ratio(0.0) == 1.0);

  // And the other way round, zeta -> e -> zeta, over both the under- and overdamped branches.
  double worst_z = 0;
  for (double zeta = 0.001; zeta < 4.5; zeta *= 1.07) {
    const double back = bdem::damping_ratio_from_restitution(bdem::restitution_from_damping_ratio(zeta));
    worst_z = std::max(worst_z, std::abs(back - zeta) / zeta);
  }
  INFO("max relative |zeta(e(zeta)) - zeta| = " << worst_z);
  // Tolerance 1e-10 relative: e(zeta) has slope ~ -1.5 near 0 and ~ -1/(2 zeta^3) at zeta = 4.5,
  // so the 1e-16 resolution of e maps to at most ~1e-13 in zeta; 1e-10 leaves margin.
  CHECK(worst_z <= 1e-10);
}

TEST_CASE("The restitution falls monotonically with the damping ratio", "[contact][restitution]") {
  double prev = bdem::restitution_from_damping_ratio(0.0);
  bool monotone = true;
  double first_bad = -1;
  for (int i = 1; i <= 10000; ++i) {
    const double zeta = 1e-3 * i;  // up to 10, across the critical point zeta = 1
    const double e = bdem::restitution_from_damping_ratio(zeta);
    if (!(e < prev) || !(e > 0)) {
      monotone = false;
      if (first_bad < 0) first_bad = zeta;
    }
    prev = e;
  }
  INFO("first non-decreasing point at zeta = " << first_bad);
  CHECK(monotone);
  // Continuity across the critical point (the three branches join). Tolerance 1e-6: the slope
  // de/dzeta there is ~ -0.18, so +-1e-6 in zeta moves e by ~2e-7.
  const double e_c = bdem::restitution_from_damping_ratio(1.0);
  CHECK(e_c == Approx(std::exp(-2.0)).epsilon(1e-15));
  CHECK(std::abs(bdem::restitution_from_damping_ratio(1.0 - 1e-6) - e_c) <= 1e-6);
  CHECK(std::abs(bdem::restitution_from_damping_ratio(1.0 + 1e-6) - e_c) <= 1e-6);
}

TEST_CASE("The exact repulsive-only restitution differs from the textbook formula", "[contact][restitution]") {
  // This is why bdem uses the exact relation: the textbook exp(-pi zeta / sqrt(1 - zeta^2))
  // belongs to a law that pulls at the end of the contact.
  const double exact = bdem::restitution_from_damping_ratio(0.2);
  const double textbook = bdem::restitution_textbook(0.2);
  INFO("zeta = 0.2: exact " << exact << ", textbook " << textbook);
  CHECK(std::abs(exact - textbook) / textbook > 0.05);
  // The repulsive-only law loses less energy (it stops dissipating when the force would pull).
  CHECK(exact > textbook);
  // Undamped, both are 1.
  CHECK(bdem::restitution_textbook(0.0) == 1.0);
}

TEST_CASE("The restitution and contact duration relations agree with a direct integration of the contact ODE",
          "[contact][restitution]") {
  // Under- and overdamped, avoiding the critical point itself (tested separately below).
  for (double zeta : {0.0, 0.05, 0.2, 0.5, 0.8, 0.99, 1.01, 1.5, 3.0}) {
    const OdeContact ref = integrate_contact_ode(zeta);
    INFO("zeta = " << zeta << ": ODE e = " << ref.restitution << ", t = " << ref.duration
                   << "; library e = " << bdem::restitution_from_damping_ratio(zeta)
                   << ", t = " << bdem::contact_duration_dimensionless(zeta));
    // Tolerance 1e-9: RK4 with h = 1e-4 has a global error ~1e-14; the end of the contact is
    // located by bisection to ~1e-16; 1e-9 leaves room for the accumulated round-off.
    CHECK(std::abs(bdem::restitution_from_damping_ratio(zeta) - ref.restitution) <= 1e-9);
    CHECK(std::abs(bdem::contact_duration_dimensionless(zeta) - ref.duration) <= 1e-9);
  }
  // Seconds: t = t* sqrt(m_eff / k). Tolerance 1e-14 relative: one multiplication and a sqrt.
  CHECK(bdem::contact_duration(4e5, 0.02, 0.3) ==
        Approx(bdem::contact_duration_dimensionless(0.3) * std::sqrt(0.02 / 4e5)).epsilon(1e-14));
}

TEST_CASE("The contact duration is continuous at critical damping (zeta = 1)", "[contact][restitution]") {
  // KNOWN HEADER BUG (reported): contact/restitution.hpp, contact_duration_dimensionless()
  // returns 0.5 for zeta == 1; the force k d + c d' = m_eff omega0^2 v0 e^{-t}(2 - t) vanishes at
  // t = 2 (both neighbouring branches tend to 2). Fix: `if (zeta == 1) return 2.0;`.
  const OdeContact ref = integrate_contact_ode(1.0);
  INFO("ODE: t = " << ref.duration << ", library: t(1) = " << bdem::contact_duration_dimensionless(1.0)
                   << ", t(1 - 1e-9) = " << bdem::contact_duration_dimensionless(1.0 - 1e-9));
  // Tolerance 1e-9: as for the other ODE comparisons.
  CHECK(std::abs(bdem::restitution_from_damping_ratio(1.0) - ref.restitution) <= 1e-9);
  CHECK(std::abs(bdem::contact_duration_dimensionless(1.0) - ref.duration) <= 1e-9);
  // Tolerance 1e-6: the branches meet continuously; a 1e-9 step in zeta moves t by ~1e-9.
  CHECK(std::abs(bdem::contact_duration_dimensionless(1.0) - bdem::contact_duration_dimensionless(1.0 - 1e-9)) <= 1e-6);
}

TEST_CASE("A bad restitution throws InvalidParameter naming 'restitution'", "[contact][restitution][errors]") {
  for (double e : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    INFO("e = " << e);
    try {
      (void)bdem::damping_ratio_from_restitution(e);
      FAIL("damping_ratio_from_restitution accepted e = " << e);
    } catch (const bdem::InvalidParameter& ex) {
      CHECK(std::string(ex.what()).find("'restitution'") != std::string::npos);
    }
    try {
      bdem::LinearSpringDashpot<double> law(1e5, e);
      FAIL("LinearSpringDashpot accepted e = " << e);
    } catch (const bdem::InvalidParameter& ex) {
      CHECK(std::string(ex.what()).find("'restitution'") != std::string::npos);
    }
    bdem::PlaneWalls<double> walls;
    CHECK_THROWS_AS(walls.add_plane("w", Vec::Zero(), Vec(0, 0, 1), 1e5, e), bdem::InvalidParameter);
    CHECK(walls.size() == 0);
  }
}

// ---------------------------------------------------------------------------------------------
// Walls
// ---------------------------------------------------------------------------------------------

TEST_CASE("A sphere resting on a plane under gravity settles at overlap m g / k and loads the plane with m g",
          "[contact][wall][gravity]") {
  const ScopedThreads one(1);
  const double r = 0.01, kw = 1e5, e = 0.3;
  bdem::System<double> sys;
  // Released touching the plane with zero overlap at rest: it sinks into the plane, oscillates
  // with amplitude m g / k < equilibrium overlap (never leaves contact), and the dashpot
  // (zeta ~ 0.5, decay rate ~1500 1/s) damps that within a few ms.
  sys.add(Vec(0, 0, r), r, kDensity);
  const double m = sys.mass[0];
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), kw, e);
  bdem::Simulator<GravityWallConfig> sim(std::move(sys), {.neighbor = {}, .contact = {1e5, e}, .walls = walls,
                                                          .body_force = {Vec(0, 0, -kGravity)}});
  sim.set_time_step(1e-5);  // guard: ~8e-5 s
  sim.run(5000);            // 50 ms = ~75 decay times
  const double overlap = r - sim.system().x[0].z();
  const double expected = m * kGravity / kw;
  INFO("overlap " << overlap << " m, expected " << expected << " m; wall load " << sim.walls()[0].normal_force()
                  << " N, m g = " << m * kGravity << " N");
  // Tolerance 0.1 %: the transient has decayed by exp(-75); the static equilibrium k delta = m g
  // is a fixed point of velocity Verlet, so only round-off remains.
  CHECK(std::abs(overlap - expected) <= 1e-3 * expected);
  CHECK(std::abs(sim.walls()[0].normal_force() - m * kGravity) <= 1e-3 * m * kGravity);
  // The reaction is a pure normal push (a vector, pointing into the plane).
  CHECK(sim.walls()[0].force.x() == 0.0);
  CHECK(sim.walls()[0].force.y() == 0.0);
  CHECK(sim.walls()[0].force.z() < 0.0);
  // At rest: |v| below 1e-6 of the free-fall speed scale sqrt(2 g delta) (transient decayed).
  CHECK(sim.system().v[0].norm() <= 1e-6 * std::sqrt(2 * kGravity * expected));
}

TEST_CASE("A platen moving at constant velocity compresses a sphere against a fixed plane with equal reactions",
          "[contact][wall][platen]") {
  const ScopedThreads one(1);
  const double r = 0.01, kw = 1e5, e = 0.3, vp = 0.01;
  bdem::System<double> sys;
  sys.add(Vec(0, 0, r), r, kDensity);  // touching both planes with zero overlap, at rest
  const double m = sys.mass[0];
  bdem::PlaneWalls<double> walls;
  walls.add_plane("bottom", Vec::Zero(), Vec(0, 0, 1), kw, e);
  walls.add_plane("platen", Vec(0, 0, 2 * r), Vec(0, 0, -1), kw, e, Vec(0, 0, -vp));
  bdem::Simulator<WallConfig> sim(std::move(sys), {.neighbor = {}, .contact = {1e5, e}, .walls = walls});
  const double dt = 1e-5;
  sim.set_time_step(dt);
  const std::size_t n = 3000;  // 30 ms: the transient (decay rate ~2100 1/s) dies out as exp(-64)
  sim.run(n);
  const auto& bottom = sim.walls()[sim.walls().find("bottom")];
  const auto& platen = sim.walls()[sim.walls().find("platen")];
  const double t = double(n) * dt;
  const double zeta = bdem::damping_ratio_from_restitution(e);
  // Quasi-static: the sphere sits midway and moves at vp/2; each overlap is vp t / 2 and grows
  // at vp/2, so each reaction is k vp t/2 + c vp/2 with c = 2 zeta sqrt(k m).
  const double expected = kw * vp * t / 2 + bdem::dashpot_coefficient(zeta, kw, m) * vp / 2;
  INFO("bottom " << bottom.normal_force() << " N, platen " << platen.normal_force() << " N, expected "
                 << expected << " N");
  CHECK(bottom.normal_force() > 0);
  CHECK(platen.normal_force() > 0);
  // Tolerance 1e-9 relative: the transient has decayed to exp(-64); what remains is round-off
  // of the accumulated plane position and the particle's position (~1e-13 relative).
  CHECK(std::abs(bottom.normal_force() - platen.normal_force()) <= 1e-9 * platen.normal_force());
  CHECK(std::abs(platen.normal_force() - expected) <= 1e-9 * expected);
  // Newton's third law at the sphere: the reactions on the two planes balance the sphere's force.
  CHECK((bottom.force + platen.force + sim.system().f[0]).norm() <= 1e-9 * expected);
  // The platen moved by v t: point += v dt per step, each addition rounds by at most
  // ulp(2 r)/2, so the accumulated error is below n * eps * 2r.
  const Vec disp = platen.displacement();
  CHECK(disp.x() == 0.0);
  CHECK(disp.y() == 0.0);
  CHECK(std::abs(disp.z() - (-vp * t)) <= double(n) * std::numeric_limits<double>::epsilon() * 2 * r);
  CHECK(bottom.displacement() == Vec::Zero());
}
