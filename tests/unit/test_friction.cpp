// bdem-test-group: solids
// The frictional contact law (contact/coulomb_spring_dashpot.hpp) and the Simulator's contact
// history, against closed-form answers on an incline (a very large fixed sphere, radius 1e4 m,
// is the ground: over the few centimetres travelled its normal turns by a few microradians):
// - a sphere rolls without slipping at a = 5/7 g sin(theta) when mu >= 2/7 tan(theta), with
//   v = omega r and its mechanical energy kept; below that it slides at g (sin - mu cos) and
//   spins up at 5 mu g cos / (2 r);
// - a rigid block of four spheres (RigidClusters) sticks when tan(theta) < mu, slides at
//   g (sin - mu cos) otherwise; forced neighbor-list rebuilds while it sticks change nothing
//   (the history is carried over), and losing the history would let it creep;
// - a frictional heap in a box gives the same bits at 1 and 2 threads and after a checkpoint.
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/integrator/rigid_clusters.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/simulator/simulator.hpp>

#include <catch2/catch.hpp>
#include <support/friction_heap.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct FreeFrictionConfig : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
  using walls = bdem::NoWalls<double>;
};

struct BoxFrictionConfig : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
};

struct BlockFrictionConfig : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
  using walls = bdem::NoWalls<double>;
  using integrator = bdem::RigidClusters<double>;
};

constexpr double kR = 1e4;       // ground sphere radius, m
constexpr double kr = 0.01;      // particle radius, m
constexpr double kRho = 2600;    // kg/m^3
constexpr double kK = 1e5;       // normal stiffness, N/m
constexpr double kG = 9.81;      // m/s^2
const double kTheta = 20.0 * std::numbers::pi / 180.0;

Vec tilted_gravity() { return kG * Vec(std::sin(kTheta), 0, -std::cos(kTheta)); }

/// The ground (index 0, fixed) and particles at the given heights above its top (m, centres at
/// z = r + lift - sag so they start touching at their static overlap).
bdem::System<double, true> ground_and(const std::vector<Vec>& centres) {
  bdem::System<double, true> s;
  s.add(Vec(0, 0, -kR), kR, kRho);
  s.fix(0);
  for (const Vec& c : centres) s.add(c, kr, kRho);
  return s;
}

struct Slope {
  double a = 0;       // mean acceleration along x over the measuring window, m/s^2
  double spin = 0;    // mean angular acceleration about y, rad/s^2
  double v = 0, w = 0;  // velocity along x and omega_y at the end
  double energy_drift = 0;  // |change of T + T_rot + V| / T at the end
};

/// One sphere on the incline: settle 0.02 s, then measure over 0.02 - 0.08 s.
Slope roll(double mu) {
  const double m = bdem::sphere_mass(kr, kRho);
  const double sag = m * kG * std::cos(kTheta) / kK;
  auto s = ground_and({Vec(0, 0, kr - sag)});
  bdem::Simulator<FreeFrictionConfig> sim(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.002),
                                                         .contact = {kK, 0.5, mu},
                                                         .body_force = {tilted_gravity()}});
  sim.set_time_step(0.05 * sim.critical_time_step());
  const double dt = sim.time_step();
  auto energy = [&] {
    const auto& y = sim.system();
    const double I = 0.4 * m * kr * kr;
    return 0.5 * m * y.v[1].squaredNorm() + 0.5 * I * y.rot.omega[1].squaredNorm() - m * tilted_gravity().dot(y.x[1]) +
           sim.energies().contact;
  };
  sim.run(std::size_t(0.02 / dt));
  const double t1 = sim.time(), v1 = sim.system().v[1].x(), w1 = sim.system().rot.omega[1].y();
  const double e1 = energy();
  sim.run(std::size_t(0.06 / dt));
  Slope out;
  const double t2 = sim.time();
  out.v = sim.system().v[1].x();
  out.w = sim.system().rot.omega[1].y();
  out.a = (out.v - v1) / (t2 - t1);
  out.spin = (out.w - w1) / (t2 - t1);
  out.energy_drift = std::abs(energy() - e1) / (0.5 * m * out.v * out.v);
  return out;
}

}  // namespace

TEST_CASE("friction: a sphere rolls down an incline at 5/7 g sin, v = omega r, energy kept; it slides below mu = 2/7 tan",
          "[friction]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  {
    const Slope r = roll(0.5);  // 2/7 tan 20 deg = 0.104: rolls
    INFO("rolling: a " << r.a << " m/s^2, v " << r.v << " m/s, omega r " << r.w * kr << " m/s, energy drift " << r.energy_drift);
    CHECK(r.a == Approx(5.0 / 7.0 * kG * s).epsilon(0.005));
    CHECK(r.w * kr == Approx(r.v).epsilon(0.005));  // omega_y r = v_x: the contact point is at rest
    CHECK(r.energy_drift < 1e-6);  // measured 1.3e-9: rolling without slip does no work against friction
  }
  {
    const Slope r = roll(0.05);  // slides and spins up
    INFO("sliding: a " << r.a << " m/s^2, spin " << r.spin << " rad/s^2");
    CHECK(r.a == Approx(kG * (s - 0.05 * c)).epsilon(0.005));
    CHECK(r.spin == Approx(5 * 0.05 * kG * c / (2 * kr)).epsilon(0.005));
    CHECK(r.w * kr < 0.9 * r.v);
  }
  {
    const Slope r = roll(0);  // frictionless: no spin at all
    CHECK(r.a == Approx(kG * s).epsilon(0.005));
    CHECK(r.w == 0);
  }
}

namespace {

struct BlockRun {
  double a = 0;           // acceleration along x over the window, m/s^2
  double travel = 0;      // x displacement of the centre over the window, m
  double end_speed = 0;   // |v| at the end, m/s
  double max_spin = 0;    // largest |omega| seen, rad/s
};

/// A rigid square block of 2 x 2 spheres on the incline; rebuild_every > 0 forces a neighbor
/// rebuild (mutable_system) every that many steps.
BlockRun block(double mu, std::size_t rebuild_every = 0) {
  const double m = bdem::sphere_mass(kr, kRho);
  const double sag = m * kG * std::cos(kTheta) / kK;
  std::vector<Vec> c;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) c.emplace_back((a - 0.5) * 2.02 * kr, (b - 0.5) * 2.02 * kr, kr - sag);
  auto s = ground_and(c);
  const std::vector<std::int32_t> body_of = {-1, 0, 0, 0, 0};
  bdem::RigidClusters<double> rc(s, body_of);
  bdem::Simulator<BlockFrictionConfig> sim(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.002),
                                                          .contact = {kK, 0.5, mu},
                                                          .body_force = {tilted_gravity()},
                                                          .integrator = std::move(rc)});
  sim.set_time_step(0.05 * sim.critical_time_step());
  const double dt = sim.time_step();
  auto centre = [&] { return sim.integrator().body(0).position(); };
  auto velocity = [&] { return sim.integrator().body(0).velocity(); };
  BlockRun out;
  auto advance = [&](double t) {
    const std::size_t n = std::size_t(t / dt);
    for (std::size_t k = 0; k < n; ++k) {
      sim.step();
      if (rebuild_every > 0 && sim.steps() % rebuild_every == 0) (void)sim.mutable_system();
      out.max_spin = std::max(out.max_spin, sim.integrator().body(0).angular_velocity().norm());
    }
  };
  advance(0.02);
  const double t1 = sim.time(), v1 = velocity().x(), x1 = centre().x();
  advance(0.06);
  out.a = (velocity().x() - v1) / (sim.time() - t1);
  out.travel = centre().x() - x1;
  out.end_speed = velocity().norm();
  return out;
}

}  // namespace

TEST_CASE("friction: a rigid block sticks on an incline below its friction angle and slides at g (sin - mu cos) above it",
          "[friction]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  const BlockRun slide = block(0.2);  // tan 20 deg = 0.364 > 0.2
  INFO("sliding block: a " << slide.a << " m/s^2 (expected " << kG * (s - 0.2 * c) << "), largest spin " << slide.max_spin);
  CHECK(slide.a == Approx(kG * (s - 0.2 * c)).epsilon(0.005));
  const BlockRun stick = block(0.5);
  INFO("sticking block: travel " << stick.travel << " m over 0.06 s, end speed " << stick.end_speed << " m/s");
  // a frictionless block would travel g sin t^2 / 2 = 6 mm in the window; the tangential springs
  // hold it within their static deflection m g sin / k_t = 1.3 um
  CHECK(std::abs(stick.travel) < 1e-6);
  CHECK(stick.end_speed < 1e-4);
  // rebuilding the lists every 50 steps carries the history over: the same motion to rounding
  const BlockRun rebuilt = block(0.5, 50);
  CHECK(rebuilt.travel == Approx(stick.travel).margin(1e-12));
  CHECK(std::abs(rebuilt.end_speed - stick.end_speed) < 1e-9);
}

TEST_CASE("friction: a frictional heap in a box is bitwise the same at 1 and 2 threads and after a checkpoint", "[friction][checkpoint]") {
  // 150 spheres (radii 4-6 mm) dropped into a 6 cm box: many contacts form, slide, break
  // and re-form across neighbor rebuilds
  auto make = [] { return bdem_test::frictional_heap<BoxFrictionConfig>(7, kK, 0.5); };
  const std::size_t steps = 24000, at = 9000;
  bdem::set_threads(1);
  auto a = make();
  const double dt = 0.5 * a.critical_time_step();
  a.set_time_step(dt);
  a.run(steps);
  REQUIRE(a.neighbor().rebuilds() > 5);
  INFO("heap: " << a.neighbor().rebuilds() << " rebuilds, mean coordination " << a.mean_coordination() << " at t = " << a.time() << " s");
  CHECK(a.mean_coordination() > 2);  // a heap, not a cloud
  double tangential = 0;
  for (std::size_t i = 0; i < a.system().size(); ++i) tangential += a.system().rot.omega[i].norm();
  CHECK(tangential > 0);  // the spheres spin: tangential forces acted
  bdem::set_threads(2);
  auto b = make();
  b.set_time_step(dt);
  b.run(steps);
  CHECK(b.system().x == a.system().x);
  CHECK(b.system().rot.omega == a.system().rot.omega);
  // saved at step `at`, loaded into a fresh Simulator, continued
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_friction_ckpt_" + std::to_string(::getpid()) + ".bin");
  bdem::set_threads(1);
  {
    auto c = make();
    c.set_time_step(dt);
    c.run(at);
    bdem::io::save_checkpoint(file, c);
  }
  bdem::Simulator<BoxFrictionConfig> d(bdem::System<double, true>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0, 0.0}});
  bdem::io::load_checkpoint(file, d);
  std::filesystem::remove(file);
  d.run(steps - at);
  CHECK(d.system().x == a.system().x);
  CHECK(d.system().rot.omega == a.system().rot.omega);
  CHECK(d.contact().friction() == 0.5);
}

TEST_CASE("friction: bad parameters of the frictional law name the parameter and its range", "[friction]") {
  using L = bdem::CoulombSpringDashpot<double>;
  CHECK_THROWS_WITH(L(1e5, 0.5, -0.1), Catch::Matchers::Contains("friction") && Catch::Matchers::Contains("[0, 10]"));
  CHECK_THROWS_WITH(L(1e5, 0.5, 0.5, 0.0), Catch::Matchers::Contains("stiffness_ratio") && Catch::Matchers::Contains("(0, 1]"));
  CHECK_THROWS_WITH(L(1e5, 0.5, 0.5, 1.5), Catch::Matchers::Contains("stiffness_ratio"));
  CHECK_THROWS_WITH(L(1e5, 0.5, std::nan("")), Catch::Matchers::Contains("friction"));
  CHECK_THROWS_WITH(L(-1, 0.5, 0.5), Catch::Matchers::Contains("stiffness"));
  // the guard's bound: k for kappa <= 2/7, 3.5 kappa k above
  CHECK(L(1e5, 0.5, 0.5).stiffness() == Approx(1e5));
  CHECK(L(1e5, 0.5, 0.5, 1.0).stiffness() == Approx(3.5e5));
  CHECK(L(1e5, 0.5, 0.5, 1.0).tangential_stiffness() == Approx(1e5));
}
