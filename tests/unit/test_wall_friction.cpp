// bdem-test-group: solids
// Friction at walls (wall/plane_walls.hpp, PlaneWalls::set_friction) against closed-form answers,
// a sphere of radius r = 0.01 m on a plane wall under gravity tilted by theta = 20 deg:
// - spheres that spin (a config with rotation): it rolls without slipping at a = 5/7 g sin(theta)
//   with v = omega r when mu >= 2/7 tan(theta); below that it slides at g (sin - mu cos) and spins
//   up at 5 mu g cos / (2 r); the same with a frictional contact law between particles (the
//   wall torques then add to the contacts');
// - spheres that do not spin (no rotation, the bonded scenes' configs): it sticks when
//   tan(theta) < mu and slides at g (sin - mu cos) otherwise; the top face of a moving solid box
//   carries a sphere at its speed; a sphere that leaves the wall keeps no elongation;
// - the spectral time step of a sphere in a corner of three frictional walls is sqrt((k + 2 k_t)
//   / m) (each wall adds k n n^T + k_t (I - n n^T));
// - restarts from a checkpoint and 1 or 2 threads give the same bits; bad parameters are refused.
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/simulator/simulator.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

namespace {

using Vec = bdem::Vec3<double>;

struct SpinConfig : bdem::DefaultConfig<double> {  // frictionless particles that spin
  static constexpr bool rotation = true;
};
struct SpinFrictionConfig : bdem::DefaultConfig<double> {  // frictional particles that spin
  static constexpr bool rotation = true;
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
};
using LockedConfig = bdem::DefaultConfig<double>;  // no rotation: the spheres do not spin

constexpr double kr = 0.01;    // particle radius, m
constexpr double kRho = 2600;  // kg/m^3
constexpr double kK = 1e5;     // wall stiffness, N/m
constexpr double kG = 9.81;    // m/s^2
const double kTheta = 20.0 * std::numbers::pi / 180.0;

Vec tilted_gravity() { return kG * Vec(std::sin(kTheta), 0, -std::cos(kTheta)); }

template <class Config>
bdem::Simulator<Config> on_floor(double mu, double contact_mu = 0) {
  using Sys = typename bdem::Simulator<Config>::system_type;
  const double m = bdem::sphere_mass(kr, kRho);
  const double sag = m * kG * std::cos(kTheta) / kK;
  Sys s;
  s.add(Vec(0, 0, kr - sag), kr, kRho);
  bdem::PlaneWalls<double> w;
  w.add_plane("floor", Vec(0, 0, 0), Vec(0, 0, 1), kK, 0.5);
  w.set_friction_all(mu);
  typename Config::contact law = [&] {
    if constexpr (std::is_same_v<typename Config::contact, bdem::CoulombSpringDashpot<double>>)
      return bdem::CoulombSpringDashpot<double>(kK, 0.5, contact_mu);
    else
      return bdem::LinearSpringDashpot<double>(kK, 0.5);
  }();
  bdem::Simulator<Config> sim(std::move(s), {.neighbor = typename Config::neighbor(0.002),
                                             .contact = law,
                                             .walls = std::move(w),
                                             .body_force = {tilted_gravity()}});
  sim.set_time_step(0.05 * sim.critical_time_step());
  return sim;
}

struct Slope {
  double a = 0;     // mean acceleration along x over 0.02-0.08 s, m/s^2
  double spin = 0;  // mean angular acceleration about y, rad/s^2 (0 without rotation)
  double v = 0, w = 0, travel = 0;
};

template <class Sim>
Slope measure(Sim& sim) {
  const double dt = sim.time_step();
  sim.run(std::size_t(0.02 / dt));
  const double t1 = sim.time(), v1 = sim.system().v[0].x(), x1 = sim.system().x[0].x();
  double w1 = 0;
  if constexpr (Sim::system_type::has_rotation) w1 = sim.system().rot.omega[0].y();
  sim.run(std::size_t(0.06 / dt));
  Slope out;
  const double t2 = sim.time();
  out.v = sim.system().v[0].x();
  out.a = (out.v - v1) / (t2 - t1);
  out.travel = sim.system().x[0].x() - x1;
  if constexpr (Sim::system_type::has_rotation) {
    out.w = sim.system().rot.omega[0].y();
    out.spin = (out.w - w1) / (t2 - t1);
  }
  return out;
}

}  // namespace

TEST_CASE("wall friction: a spinning sphere rolls down a frictional wall at 5/7 g sin, slides below mu = 2/7 tan", "[friction][walls]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  SECTION("frictionless particles: the wall torque alone spins the sphere") {
    auto sim = on_floor<SpinConfig>(0.5);  // 2/7 tan 20 deg = 0.104: rolls
    const Slope r = measure(sim);
    INFO("rolling: a " << r.a << " m/s^2, v " << r.v << " m/s, omega r " << r.w * kr << " m/s");
    CHECK(r.a == Approx(5.0 / 7.0 * kG * s).epsilon(0.005));
    CHECK(r.w * kr == Approx(r.v).epsilon(0.005));  // the contact point is at rest
    auto slide = on_floor<SpinConfig>(0.05);
    const Slope q = measure(slide);
    INFO("sliding: a " << q.a << " m/s^2, spin-up " << q.spin << " rad/s^2");
    CHECK(q.a == Approx(kG * (s - 0.05 * c)).epsilon(0.005));
    CHECK(q.spin == Approx(5 * 0.05 * kG * c / (2 * kr)).epsilon(0.005));
    CHECK(q.w * kr < 0.9 * q.v);  // slips
  }
  SECTION("frictional particles: the wall torque adds to the contacts' (none here)") {
    auto sim = on_floor<SpinFrictionConfig>(0.5, 0.5);
    const Slope r = measure(sim);
    CHECK(r.a == Approx(5.0 / 7.0 * kG * s).epsilon(0.005));
    CHECK(r.w * kr == Approx(r.v).epsilon(0.005));
  }
  SECTION("a frictionless wall gives the frictionless answer") {
    auto sim = on_floor<SpinConfig>(0.0);
    const Slope r = measure(sim);
    CHECK(r.a == Approx(kG * s).epsilon(1e-6));
    CHECK(r.w == 0.0);
  }
}

TEST_CASE("wall friction: a sphere that does not spin sticks below tan theta = mu and slides above it", "[friction][walls]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  auto stick = on_floor<LockedConfig>(0.5);  // tan 20 deg = 0.364 < 0.5
  const Slope r = measure(stick);
  INFO("stick: travel " << r.travel << " m, v " << r.v << " m/s");
  // a frictionless sphere would travel 0.5 g sin (0.08^2 - 0.02^2) = 0.010 m in the window
  CHECK(std::abs(r.travel) < 1e-9);
  CHECK(std::abs(r.v) < 1e-7);
  // the spring holds the downhill weight: k_t |xi| = m g sin
  const double m = bdem::sphere_mass(kr, kRho);
  const auto& wl = stick.walls();
  CHECK(wl.elongation(0, 0).norm() * wl[0].tangential_stiffness() == Approx(m * kG * s).epsilon(1e-4));
  CHECK(wl[0].force.x() == Approx(m * kG * s).epsilon(1e-4));  // the reaction on the wall carries the friction
  CHECK(stick.energies().wall > 0.5 * wl[0].tangential_stiffness() * wl.elongation(0, 0).squaredNorm() * 0.999);

  auto slide = on_floor<LockedConfig>(0.2);  // tan 20 deg > 0.2
  const Slope q = measure(slide);
  INFO("slide: a " << q.a << " m/s^2");
  CHECK(q.a == Approx(kG * (s - 0.2 * c)).epsilon(0.005));
}

TEST_CASE("wall friction: the tangential spring follows a contact law changed after set_friction", "[friction][walls]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta);
  auto stick = on_floor<LockedConfig>(0.5);  // set_friction with k = kK
  auto& wl = stick.walls();
  wl[0].law = bdem::LinearSpringDashpot<double>(4 * kK, 0.5);  // a 4x stiffer wall afterwards
  CHECK(wl[0].tangential_stiffness() == Approx(4 * kK * 2.0 / 7.0));
  CHECK(wl.max_stiffness() == Approx(4 * kK));
  const Slope r = measure(stick);
  CHECK(std::abs(r.travel) < 1e-9);
  // the spring that holds the downhill weight is the new wall's: k_t = 2/7 x 4 kK
  const double m = bdem::sphere_mass(kr, kRho);
  CHECK(wl[0].friction_law.tangential_stiffness() == Approx(4 * kK * 2.0 / 7.0));
  CHECK(wl.elongation(0, 0).norm() * 4 * kK * 2.0 / 7.0 == Approx(m * kG * s).epsilon(1e-4));
}

TEST_CASE("wall friction: the top of a moving solid box carries a sphere; leaving the wall clears the elongation", "[friction][walls]") {
  bdem::set_threads(1);
  const double m = bdem::sphere_mass(kr, kRho);
  const double sag = m * kG / kK;
  bdem::System<double> s;
  s.add(Vec(0, 0, 0.05 + kr - sag), kr, kRho);  // on the top face z = 0.05 m
  bdem::PlaneWalls<double> w;
  const double u = 0.01;  // box speed along x, m/s
  w.add_solid_box("box", Vec(0, 0, 0), Vec(0.2, 0.2, 0.05), Vec(0, 0, -1), kK, 0.5, Vec(u, 0, 0));
  w.set_friction_all(0.5);
  bdem::Simulator<LockedConfig> sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.002),
                                                   .contact = {kK, 0.5},
                                                   .walls = std::move(w),
                                                   .body_force = {Vec(0, 0, -kG)}});
  sim.set_time_step(0.05 * sim.critical_time_step());
  sim.run(std::size_t(0.1 / sim.time_step()));
  INFO("sphere v_x " << sim.system().v[0].x() << " m/s against the box's " << u);
  CHECK(sim.system().v[0].x() == Approx(u).epsilon(1e-4));  // accelerated by friction only
  CHECK(sim.system().x[0].x() == Approx(u * sim.time()).margin(2e-4));  // it slipped at most while starting
  // throw it up: once it leaves the face its elongation is gone
  sim.mutable_system().v[0] = Vec(0, 0, 1.0);
  sim.run(std::size_t(0.01 / sim.time_step()));
  REQUIRE(sim.walls().clearance(0, sim.system().x[0], kr) > 0);
  CHECK(sim.walls().elongation(0, 0).norm() == 0.0);
}

TEST_CASE("wall friction: the spectral step in a corner of three frictional walls is sqrt((k + 2 k_t) / m)", "[friction][walls][time_step]") {
  bdem::set_threads(1);
  const double m = bdem::sphere_mass(kr, kRho);
  bdem::System<double> s;
  const double d = kr - 1e-4;  // overlaps each of the three walls by 0.1 mm
  s.add(Vec(d, d, d), kr, kRho);
  bdem::PlaneWalls<double> w;
  w.add_plane("x", Vec(0, 0, 0), Vec(1, 0, 0), kK, 0.5);
  w.add_plane("y", Vec(0, 0, 0), Vec(0, 1, 0), kK, 0.5);
  w.add_plane("z", Vec(0, 0, 0), Vec(0, 0, 1), kK, 0.5);
  const double kappa = 0.4;
  w.set_friction_all(0.5, kappa);
  bdem::Simulator<LockedConfig> sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.002),
                                                   .contact = {kK, 0.5},
                                                   .walls = std::move(w),
                                                   .body_force = {Vec::Zero()}});
  const auto st = bdem::spectral_time_step(sim);
  CHECK(st.omega_max_squared == Approx((1 + 2 * kappa) * kK / m).epsilon(1e-9));
  // frictionless walls: k / m
  sim.walls().set_friction_all(0.0);
  CHECK(bdem::spectral_time_step(sim).omega_max_squared == Approx(kK / m).epsilon(1e-9));
  // spinning spheres under frictional walls are refused (the spin is not in the model)
  auto spin = on_floor<SpinConfig>(0.5);
  CHECK_THROWS_AS(bdem::spectral_time_step(spin), bdem::InvalidParameter);
}

TEST_CASE("wall friction: 1 or 2 threads and a restart from a checkpoint give the same bits", "[friction][walls][checkpoint]") {
  // a column of spheres dragged by a moving frictional box under a frictional side wall
  auto build = [] {
    bdem::System<double, true> s;
    for (int iz = 0; iz < 5; ++iz)  // 2 x 2 x 5 spheres 0.5 mm apart, the first layer 0.5 mm above the box
      for (int iy = 0; iy < 2; ++iy)
        for (int ix = 0; ix < 2; ++ix) s.add(Vec(0.0205 * ix, 0.0205 * iy, 0.0605 + 0.0205 * iz), kr, kRho);
    bdem::PlaneWalls<double> w;
    w.add_solid_box("box", Vec(0, 0, 0), Vec(0.3, 0.3, 0.05), Vec(0, 0, -1), kK, 0.5, Vec(0.1, 0, 0));
    w.add_plane("side", Vec(0.0306, 0, 0), Vec(-1, 0, 0), kK, 0.5);  // the box drags the column against it
    w.set_friction_all(0.6);
    return bdem::Simulator<SpinFrictionConfig>(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.002),
                                                               .contact = {kK, 0.5, 0.4},
                                                               .walls = std::move(w),
                                                               .body_force = {Vec(0, 0, -kG)}});
  };
  const std::size_t steps = 6000, half = 3000;
  bdem::set_threads(1);
  auto a = build();
  a.set_time_step(0.2 * a.critical_time_step());
  a.run(steps);
  bdem::set_threads(2);
  auto b = build();
  b.set_time_step(0.2 * b.critical_time_step());
  b.run(half);
  const auto path = std::filesystem::temp_directory_path() / ("bdem_wall_friction_" + std::to_string(::getpid()) + ".ckpt");
  bdem::io::save_checkpoint(path.string(), b);
  auto c = build();
  bdem::io::load_checkpoint(path.string(), c);
  std::filesystem::remove(path);
  b.run(steps - half);
  c.run(steps - half);
  bdem::set_threads(1);
  bool on_box = false, on_side = false;
  for (std::size_t i = 0; i < a.system().size(); ++i) {
    CHECK(a.system().x[i] == b.system().x[i]);
    CHECK(c.system().x[i] == b.system().x[i]);
    CHECK(c.system().rot.omega[i] == b.system().rot.omega[i]);
    on_box = on_box || a.walls().elongation(0, i).norm() > 0;
    on_side = on_side || a.walls().elongation(1, i).norm() > 0;
  }
  CHECK(a.walls()[0].force == c.walls()[0].force);
  CHECK(on_box);  // the history was exercised on both walls
  CHECK(on_side);
  CHECK(a.walls()[1].force.z() != 0.0);  // the side wall carries friction
}

TEST_CASE("wall friction: bad parameters are refused with their names", "[friction][walls][errors]") {
  bdem::PlaneWalls<double> w;
  w.add_plane("floor", Vec(0, 0, 0), Vec(0, 0, 1), kK, 0.5);
  CHECK_THROWS_WITH(w.set_friction(0, -0.1), Catch::Contains("friction"));
  CHECK_THROWS_WITH(w.set_friction(0, 0.5, 0.0), Catch::Contains("stiffness_ratio"));
  CHECK_THROWS_WITH(w.set_friction(3, 0.5), Catch::Contains("wall index"));
  CHECK_THROWS_AS(w.set_friction(0, std::nan("")), bdem::InvalidParameter);
  w.set_friction(0, 0.5);
  CHECK(w.frictional(0));
  CHECK(w.max_stiffness() == Approx(kK));  // kappa 2/7: 3.5 kappa k = k
  w.set_friction(0, 0.5, 1.0);
  CHECK(w.max_stiffness() == Approx(3.5 * kK));  // the spin bound of a stiff tangential spring
}
