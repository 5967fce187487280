// Simulator: the time-step guard, bitwise reproducibility across thread counts, compile-time
// removal of unused slots, and rejection of bad input.
#include <bdem/bdem.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <regex>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;
constexpr double kDensity = 2600.0;

using bdem::ScopedThreads;

struct WithWallsConfig : bdem::DefaultConfig<double> {};  // default neighbor: a Verlet list
struct FullListConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::VerletList<double>;      // full lists: every pair under both particles
};
struct HalfListConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::HalfVerletList<double>;  // each pair once, forces gathered per particle
};
struct NoWallsConfig : bdem::DefaultConfig<double> {
  using walls = bdem::NoWalls<double>;
};
struct BareConfig : bdem::DefaultConfig<double> {
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
};
struct BruteBareConfig : BareConfig {
  using neighbor = bdem::BruteForce<double>;
};
struct TwoWallConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using body_force = bdem::NoBodyForce<double>;
};

/// The numbers in a message, in order.
std::vector<double> numbers_in(const std::string& s) {
  static const std::regex num(R"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)");
  std::vector<double> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), num); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}
/// Whether one of the numbers equals x to the 6 significant digits the message prints
/// (relative tolerance 1e-5 > half a unit in the 6th digit).
bool mentions(const std::vector<double>& nums, double x) {
  for (double v : nums)
    if (std::abs(v - x) <= 1e-5 * std::abs(x)) return true;
  return false;
}

/// Message of the InvalidParameter thrown by f, or "" if none was thrown.
template <class F>
std::string invalid_parameter_message(F&& f) {
  try {
    f();
  } catch (const bdem::InvalidParameter& e) {
    return e.what();
  }
  return "";
}

template <class Sys>
concept HasAngularFields = requires(Sys s) {
  s.rot.omega;
  s.rot.torque;
  s.rot.inv_inertia;
};

bool names(const std::string& message, const std::string& parameter) {
  return message.find("'" + parameter + "'") != std::string::npos;
}

/// A small system with a box, for the guard tests.
bdem::Simulator<WithWallsConfig> small_box_sim() {
  bdem::System<double> s;
  s.add(Vec(0.01, 0.01, 0.01), 1e-3, kDensity);
  s.add(Vec(0.012, 0.01, 0.01), 2e-3, kDensity);
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec::Constant(0.05), 2e3, 0.5);
  using Sim = bdem::Simulator<WithWallsConfig>;
  return Sim(std::move(s), {.neighbor = Sim::neighbor_type(1e-4),
                                                         .contact = {1e3, 0.7}, .walls = walls});
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Time-step guard
// ---------------------------------------------------------------------------------------------

TEST_CASE("The time-step guard refuses a step above the critical one and states both numbers", "[simulator][timestep]") {
  auto sim = small_box_sim();
  const double dc = sim.critical_time_step();
  REQUIRE(std::isfinite(dc));
  REQUIRE(dc > 0);
  sim.set_time_step(0.5 * dc);
  const double dt = 1.37 * dc;
  std::string msg;
  try {
    sim.set_time_step(dt);
    FAIL("a time step of 1.37 x the critical one was accepted");
  } catch (const bdem::UnstableTimeStep& e) {
    msg = e.what();
  }
  INFO("message: " << msg);
  const auto nums = numbers_in(msg);
  CHECK(mentions(nums, dt));
  CHECK(mentions(nums, dc));
  CHECK(sim.time_step() == 0.5 * dc);  // a refused step leaves the previous one in place
  // UnstableTimeStep is an InvalidParameter (one catch handles all bad parameters).
  CHECK_THROWS_AS(sim.set_time_step(dt), bdem::InvalidParameter);
  // The limit itself is accepted; anything above is not.
  CHECK_NOTHROW(sim.set_time_step(dc));
  CHECK_THROWS_AS(sim.set_time_step(std::nextafter(dc, 1.0)), bdem::UnstableTimeStep);
}

TEST_CASE("TimeStepCheck::allow_unstable accepts a step above the critical one", "[simulator][timestep]") {
  auto sim = small_box_sim();
  const double dt = 3 * sim.critical_time_step();
  CHECK_NOTHROW(sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable));
  CHECK(sim.time_step() == dt);
}

TEST_CASE("A zero, negative or non-finite time step throws InvalidParameter naming 'time_step'", "[simulator][timestep][errors]") {
  auto sim = small_box_sim();
  for (double dt : {0.0, -1e-6, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    for (auto check : {bdem::TimeStepCheck::enforce, bdem::TimeStepCheck::allow_unstable}) {
      INFO("dt = " << dt << ", allow_unstable = " << (check == bdem::TimeStepCheck::allow_unstable));
      bool unstable_type = false;
      std::string msg;
      try {
        sim.set_time_step(dt, check);
      } catch (const bdem::UnstableTimeStep&) {
        unstable_type = true;  // wrong diagnosis: the value is invalid, not unstable
      } catch (const bdem::InvalidParameter& e) {
        msg = e.what();
      }
      CHECK_FALSE(unstable_type);
      CHECK(names(msg, "time_step"));
    }
  }
  CHECK(sim.time_step() == 0.0);
  // Stepping without a time step is refused too.
  CHECK_THROWS_AS(sim.step(), bdem::Error);
}

TEST_CASE("critical_time_step follows the stated Gershgorin bound", "[simulator][timestep]") {
  // Two species of mass m1 < m2: the heavier row of the bound is
  // z kc (1/m2 + 1/sqrt(m2 m1)) + 3 kw / m2 and the lighter z kc (2/m1) + 3 kw / m1.
  auto sim = small_box_sim();
  const double m1 = bdem::sphere_mass(1e-3, kDensity), m2 = bdem::sphere_mass(2e-3, kDensity);
  const double kc = 1e3, kw = 2e3;
  const double zeta = std::max(bdem::damping_ratio_from_restitution(0.7), bdem::damping_ratio_from_restitution(0.5));
  auto expected = [&](int z) {
    const double w2 = std::max(z * kc * 2 / m1 + 3 * kw / m1, z * kc * (1 / m2 + 1 / std::sqrt(m1 * m2)) + 3 * kw / m2);
    return 2 / std::sqrt(w2) * (std::sqrt(1 + zeta * zeta) - zeta);
  };
  // Tolerance 1e-12 relative: the same formula, evaluated in a different order (a few roundings;
  // zeta itself is computed identically).
  CHECK(sim.critical_time_step() == Approx(expected(12)).epsilon(1e-12));
  sim.set_max_contacts(4);
  CHECK(sim.critical_time_step() == Approx(expected(4)).epsilon(1e-12));
  // More damping, smaller step; a fixed particle does not count.
  sim.mutable_system().fix(0);
  const double dc_fixed = sim.critical_time_step();
  const double w2 = 4 * kc * (1 / m2 + 1 / std::sqrt(m2 * m2)) + 3 * kw / m2;  // m_min is now m2
  CHECK(dc_fixed == Approx(2 / std::sqrt(w2) * (std::sqrt(1 + zeta * zeta) - zeta)).epsilon(1e-12));
  sim.mutable_system().fix(1);
  CHECK(sim.critical_time_step() == std::numeric_limits<double>::infinity());  // nothing moves
  CHECK(names(invalid_parameter_message([&] { sim.set_max_contacts(0); }), "max_contacts"));
}

TEST_CASE("The critical time step is the true stability limit 2/omega of a sphere between two planes",
          "[simulator][timestep]") {
  const ScopedThreads one(1);
  // Sphere squeezed between two planes (both overlapping), no gravity, undamped: a harmonic
  // oscillator with omega = sqrt(2 kw / m). Velocity Verlet is stable iff omega dt < 2. With a
  // single allowed contact of negligible stiffness the guard reduces to that bound.
  const double r = 0.01, kw = 1e4, overlap = 1e-4;
  auto make = [&] {
    bdem::System<double> s;
    s.add(Vec(0, 0, 0.1 * overlap), r, kDensity);  // displaced by 10 % of the overlap, at rest
    bdem::PlaneWalls<double> walls;
    walls.add_plane("bottom", Vec(0, 0, -(r - overlap)), Vec(0, 0, 1), kw, 1.0);
    walls.add_plane("top", Vec(0, 0, r - overlap), Vec(0, 0, -1), kw, 1.0);
    bdem::Simulator<TwoWallConfig> sim(std::move(s), {.neighbor = {}, .contact = {1e-6, 1.0}, .walls = walls});
    sim.set_max_contacts(1);
    return sim;
  };
  auto sim = make();
  const double m = sim.system().mass[0];
  const double limit = 2 / std::sqrt(2 * kw / m);
  const double dc = sim.critical_time_step();
  INFO("critical_time_step " << dc << " s, 2/omega " << limit << " s");
  // Conservative, and tight here: the neglected contact stiffness 1e-6 N/m shifts it by ~1e-10.
  CHECK(dc <= limit);
  CHECK(dc >= limit * (1 - 1e-8));

  // Just below: bounded. Velocity Verlet's x_n = x0 cos(n theta) exactly for a harmonic
  // oscillator released at rest, so |x| <= x0 up to round-off (tolerance 1e-6 relative).
  sim.set_time_step(0.99 * dc);
  double worst = 0;
  for (int i = 0; i < 20000; ++i) {
    sim.step();
    worst = std::max(worst, std::abs(sim.system().x[0].z()));
  }
  CHECK(worst <= 0.1 * overlap * (1 + 1e-6));

  // Just above (allowed explicitly): while the sphere touches both planes the amplitude grows by
  // |cos theta| + sqrt(cos^2 theta - 1) = 1.33 per step (cos theta = 1 - (omega dt)^2 / 2), so it
  // passes 5 x0 within 6 steps and loses contact (|x| > overlap = 10 x0) soon after.
  auto bad = make();
  bad.set_time_step(1.01 * limit, bdem::TimeStepCheck::allow_unstable);
  double grown = 0;
  for (int i = 0; i < 20; ++i) {
    bad.step();
    grown = std::max(grown, std::abs(bad.system().x[0].z()) / (0.1 * overlap));
  }
  INFO("amplitude growth within 20 steps above the limit: " << grown);
  CHECK(!(grown <= 5));  // NaN counts as exploded too
}

// ---------------------------------------------------------------------------------------------
// Reproducibility across thread counts
// ---------------------------------------------------------------------------------------------

namespace {

struct Snapshot {
  std::vector<Vec> x, v, f;
  std::vector<Vec> wall_force;
  double energy = 0;
  double coordination = 0;
  std::size_t rebuilds = 0;
  int threads = 0;
};

/// A few thousand spheres (radii 1-2 mm) on a jittered lattice with random velocities, settling
/// in a box under gravity with a Verlet list, for `steps` steps at `threads` threads.
template <class Config>
Snapshot settle(int threads, int steps, bdem::ContactLoop loop = bdem::ContactLoop::automatic) {
  const ScopedThreads t(threads);
  std::mt19937_64 rng(2718);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int nx = 15, ny = 15, nz = 14;  // 3150 particles
  const double rmax = 2e-3, a = 2.1 * rmax;
  // Lattice sites in random order: the particles touching a given wall are spread over all
  // force blocks (and threads), so the per-block wall-reaction sums are really exercised.
  std::vector<Vec> sites;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) sites.push_back(a * Vec(i + 0.5, j + 0.5, k + 0.5));
  std::shuffle(sites.begin(), sites.end(), rng);
  bdem::System<double> s;
  s.reserve(sites.size());
  for (const Vec& site : sites) {
    const double r = rmax * (0.5 + 0.5 * u01(rng));
    const Vec p = site + 0.04 * rmax * Vec(u01(rng), u01(rng), u01(rng));
    s.add(p, r, kDensity, Vec(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5));
  }
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), a * Vec(nx + 0.2, ny + 0.2, nz + 0.2), 2e3, 0.5);
  using Sim = bdem::Simulator<Config>;
  Sim sim(std::move(s), {.neighbor = typename Sim::neighbor_type(0.2e-3),
                                                      .contact = {1e3, 0.5}, .walls = walls});
  sim.set_time_step(2e-5);
  sim.set_contact_loop(loop);
  sim.run(std::size_t(steps));
  Snapshot snap;
  snap.threads = bdem::max_threads();
  snap.x = sim.system().x;
  snap.v = sim.system().v;
  snap.f = sim.system().f;
  for (const auto& w : sim.walls()) snap.wall_force.push_back(w.force);
  snap.energy = sim.energies().total();
  snap.coordination = sim.mean_coordination();
  snap.rebuilds = sim.neighbor().rebuilds();
  return snap;
}

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

template <class Config>
void check_threads_bitwise() {
  const int before = bdem::max_threads();
  const Snapshot one = settle<Config>(1, 300);
  const Snapshot two = settle<Config>(2, 300);
  CHECK(bdem::max_threads() == before);  // the setting is restored
  CHECK(one.threads == 1);
  CHECK(two.threads == 2);
  INFO("Verlet rebuilds " << one.rebuilds << " / " << two.rebuilds);
  CHECK(bitwise_equal(one.x, two.x));
  CHECK(bitwise_equal(one.v, two.v));
  CHECK(bitwise_equal(one.f, two.f));
  CHECK(bitwise_equal(one.wall_force, two.wall_force));
  CHECK(std::memcmp(&one.energy, &two.energy, sizeof(double)) == 0);
  CHECK(one.rebuilds == two.rebuilds);
  // Meaningful only if the lists were rebuilt in parallel a few times and the walls were loaded
  // (the bottom carries the weight that has settled so far).
  CHECK(two.rebuilds >= 3);
  CHECK(two.wall_force[4].norm() > 0);  // zmin
}

TEST_CASE("A run at 1 and at 2 threads is bitwise identical with full and with half Verlet lists",
          "[simulator][threads]") {
  SECTION("full lists") { check_threads_bitwise<FullListConfig>(); }
  SECTION("half lists") { check_threads_bitwise<HalfListConfig>(); }
}

template <class Config>
void check_contact_loops_bitwise() {
  using bdem::ContactLoop;
  const Snapshot pairwise = settle<Config>(1, 1500, ContactLoop::pairwise);
  INFO("mean coordination " << pairwise.coordination);
  // the loops really computed contact forces: 0.11 here, i.e. about 180 touching pairs among the
  // listed ones at the end, more during the first impacts
  CHECK(pairwise.coordination > 0.05);
  for (const auto& [loop, threads] : {std::pair{ContactLoop::compacted, 1}, std::pair{ContactLoop::automatic, 1},
                                      std::pair{ContactLoop::automatic, 2}}) {
    const Snapshot other = settle<Config>(threads, 1500, loop);
    INFO("loop " << int(loop) << ", threads " << threads);
    CHECK(bitwise_equal(pairwise.x, other.x));
    CHECK(bitwise_equal(pairwise.v, other.v));
    CHECK(bitwise_equal(pairwise.f, other.f));
    CHECK(bitwise_equal(pairwise.wall_force, other.wall_force));
  }
}

TEST_CASE("The pairwise, compacted and automatic contact loops give the same run bit for bit", "[simulator][threads]") {
  SECTION("full lists") { check_contact_loops_bitwise<FullListConfig>(); }
  SECTION("half lists") { check_contact_loops_bitwise<HalfListConfig>(); }
}

// ---------------------------------------------------------------------------------------------
// Compile-time structure
// ---------------------------------------------------------------------------------------------

TEST_CASE("Unused slots and rotation fields carry no state", "[simulator][compile-time]") {
  STATIC_REQUIRE(bdem::Simulator<WithWallsConfig>::has_walls);
  STATIC_REQUIRE_FALSE(bdem::Simulator<NoWallsConfig>::has_walls);
  STATIC_REQUIRE(bdem::Simulator<NoWallsConfig>::has_body_force);
  STATIC_REQUIRE_FALSE(bdem::Simulator<BareConfig>::has_body_force);
  // The empty slots hold no data ...
  STATIC_REQUIRE(std::is_empty_v<bdem::NoWalls<double>>);
  STATIC_REQUIRE(std::is_empty_v<bdem::NoBodyForce<double>>);
  // ... so a simulator without walls is smaller than one with a PlaneWalls slot.
  STATIC_REQUIRE(sizeof(bdem::Simulator<NoWallsConfig>) < sizeof(bdem::Simulator<WithWallsConfig>));
  // The whole PlaneWalls object is saved, less at most one alignment unit: the empty NoWalls
  // member still occupies a padded byte, since Parts does not mark its slots [[no_unique_address]]
  // (measured with GCC 12: 848 vs 864 bytes, PlaneWalls 24).
  STATIC_REQUIRE(sizeof(bdem::Simulator<NoWallsConfig>) + sizeof(bdem::PlaneWalls<double>) <=
                 sizeof(bdem::Simulator<WithWallsConfig>) + alignof(bdem::PlaneWalls<double>));

  // A translational system has no angular fields at all: no members, no bytes.
  using Translational = bdem::System<double, false>;
  using Rotational = bdem::System<double, true>;
  STATIC_REQUIRE_FALSE(Translational::has_rotation);
  STATIC_REQUIRE(Rotational::has_rotation);
  STATIC_REQUIRE(std::is_empty_v<bdem::NoRotationFields>);
  STATIC_REQUIRE(sizeof(Rotational) - sizeof(Translational) == sizeof(bdem::RotationFields<double>));
  STATIC_REQUIRE_FALSE(HasAngularFields<Translational>);
  STATIC_REQUIRE(HasAngularFields<Rotational>);
  // The default system is the translational one.
  STATIC_REQUIRE(std::is_same_v<bdem::System<double>, Translational>);
  STATIC_REQUIRE(std::is_same_v<bdem::Simulator<BareConfig>::system_type, Translational>);
}

TEST_CASE("A rotational system keeps its angular fields in step with the particles", "[simulator][rotation]") {
  bdem::System<double, true> s;
  s.add(Vec::Zero(), 0.01, kDensity);
  s.add(Vec(1, 0, 0), 0.02, kDensity);
  REQUIRE(s.rot.omega.size() == 2);
  REQUIRE(s.rot.inv_inertia.size() == 2);
  // I = 2/5 m r^2. Tolerance 1e-14 relative: a few roundings.
  CHECK(1 / s.rot.inv_inertia[1] == Approx(0.4 * s.mass[1] * 0.02 * 0.02).epsilon(1e-14));
  s.set_radius(1, 0.01);
  CHECK(s.mass[1] == Approx(s.mass[0]).epsilon(1e-14));
  CHECK(s.rot.inv_inertia[1] == Approx(s.rot.inv_inertia[0]).epsilon(1e-14));
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------

TEST_CASE("Bad particle, search, contact and wall parameters throw InvalidParameter naming the parameter",
          "[simulator][errors]") {
  bdem::System<double> s;
  s.add(Vec::Zero(), 1e-3, kDensity);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), -1e-3, kDensity); }), "radius"));
  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), 0.0, kDensity); }), "radius"));
  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), nan, kDensity); }), "radius"));
  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), 1e-3, 0.0); }), "density"));
  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), 1e-3, -5.0); }), "density"));
  CHECK(names(invalid_parameter_message([&] { s.add(Vec(1, 0, 0), 1e-3, inf); }), "density"));
  CHECK_THROWS_AS(s.add(Vec(nan, 0, 0), 1e-3, kDensity), bdem::InvalidParameter);
  CHECK_THROWS_AS(s.add(Vec::Zero(), 1e-3, kDensity, Vec(0, inf, 0)), bdem::InvalidParameter);
  CHECK(names(invalid_parameter_message([&] { s.set_radius(0, -1.0); }), "radius"));
  // A refused particle leaves the system untouched (every field still has one entry).
  CHECK(s.size() == 1);
  CHECK(s.v.size() == 1);
  CHECK(s.mass.size() == 1);
  CHECK(s.radius[0] == 1e-3);

  CHECK(names(invalid_parameter_message([] { bdem::VerletList<double> v(-1); }), "skin"));
  CHECK(names(invalid_parameter_message([] { bdem::VerletList<double> v(0); }), "skin"));
  CHECK(names(invalid_parameter_message([] { bdem::HalfVerletList<double> v(-1); }), "skin"));
  CHECK(names(invalid_parameter_message([] { bdem::LinearSpringDashpot<double> l(-1, 0.5); }), "stiffness"));
  CHECK(names(invalid_parameter_message([] { bdem::LinearSpringDashpot<double> l(0, 0.5); }), "stiffness"));
  CHECK(names(invalid_parameter_message([&] { bdem::LinearSpringDashpot<double> l(nan, 0.5); }), "stiffness"));

  bdem::PlaneWalls<double> walls;
  CHECK_THROWS_AS(walls.add_box(Vec(1, 1, 1), Vec(0, 2, 2), 1e3, 0.5), bdem::InvalidParameter);  // x inverted
  CHECK_THROWS_AS(walls.add_box(Vec(0, 0, 0), Vec(1, 1, 0), 1e3, 0.5), bdem::InvalidParameter);  // flat in z
  CHECK_THROWS_AS(walls.add_box(Vec(0, 0, 0), Vec(1, 1, 1), -1e3, 0.5), bdem::InvalidParameter);
  CHECK(walls.size() == 0);  // nothing half-added
  CHECK_THROWS_AS(walls.add_plane("w", Vec::Zero(), Vec::Zero(), 1e3, 0.5), bdem::InvalidParameter);
  CHECK_THROWS_AS(walls.add_plane("w", Vec::Zero(), Vec(0, 0, nan), 1e3, 0.5), bdem::InvalidParameter);
  CHECK_THROWS_AS(walls.add_plane("w", Vec::Zero(), Vec(0, 0, 1), 1e3, 0.5, Vec(inf, 0, 0)), bdem::InvalidParameter);
  CHECK(walls.size() == 0);
  walls.add_box(Vec::Zero(), Vec::Ones(), 1e3, 0.5);
  CHECK(walls.size() == 6);
  CHECK_THROWS_AS(walls.find("nope"), bdem::Error);
  CHECK(walls[walls.find("zmax")].normal == Vec(0, 0, -1));
}

TEST_CASE("Measurements right after construction see the existing contacts", "[simulator]") {
  // KNOWN HEADER BUG (reported): simulator/simulator.hpp, energies(), mean_coordination() and
  // for_each_contact() use the neighbor structure as last updated by a step; right after
  // construction (or after mutable_system() changed the particles) it is stale. With BruteForce
  // this silently reports no contacts (checked here); with LinkedCells and VerletList it reads
  // out of bounds (undefined behaviour, not exercised here). Workaround used by the other tests:
  // call compute_forces() first.
  bdem::System<double> s;
  s.add(Vec::Zero(), 1e-3, kDensity);
  s.add(Vec(1.5e-3, 0, 0), 1e-3, kDensity);  // overlap 0.5 mm
  bdem::Simulator<BruteBareConfig> sim(std::move(s), {.neighbor = {}, .contact = {1e3, 0.5}});
  CHECK(sim.mean_coordination() == 1.0);
  // 1/2 k delta^2. Tolerance 1e-12 relative: a few roundings.
  CHECK(sim.energies().contact == Approx(0.5 * 1e3 * 0.5e-3 * 0.5e-3).epsilon(1e-12));
}
