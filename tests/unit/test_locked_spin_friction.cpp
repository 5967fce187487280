// bdem-test-group: solids
// Frictional contacts on spheres that do not spin (Config::locked_spin, simulator/simulator.hpp):
// the tangential velocity is the centres' relative velocity and the tangential force acts on the
// centres, without a torque. Closed-form answers on the incline of test_friction.cpp (a fixed
// sphere of radius 1e4 m is the ground, 20 deg):
// - one sphere that cannot spin cannot roll either: it sticks when tan(theta) < mu (a spinning
//   sphere rolls at 5/7 g sin there) and slides at g (sin - mu cos) otherwise;
// - a tetrahedron of four spheres held by central bonds (the bonded stones of the sleeper) does
//   the same as one body: sticks at mu = 0.5, slides at g (sin - mu cos) at mu = 0.2;
// - the spectral time step includes the tangential springs of such contacts: its largest
//   eigenvalue is the one of the dense stiffness matrix k n n^T + k_t (I - n n^T) per contact
//   (and above the value of the normal springs alone, so dropping them fails the test);
// - a frictional heap of such spheres is bitwise the same at 1 and 2 threads.
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/simulator/simulator.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <catch2/catch.hpp>
#include <support/friction_heap.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct LockedSpinConfig : bdem::DefaultConfig<double> {
  static constexpr bool locked_spin = true;
  using neighbor = bdem::HalfVerletList<double>;
  using contact = bdem::CoulombSpringDashpot<double>;
  using walls = bdem::NoWalls<double>;
};

struct LockedSpinBondedConfig : LockedSpinConfig {
  using bonds = bdem::BondStore<double>;
};

struct LockedSpinBoxConfig : LockedSpinConfig {
  using walls = bdem::PlaneWalls<double>;
};

constexpr double kR = 1e4;       // ground sphere radius, m
constexpr double kr = 0.01;      // particle radius, m
constexpr double kRho = 2600;    // kg/m^3
constexpr double kK = 1e5;       // normal stiffness, N/m
constexpr double kG = 9.81;      // m/s^2
const double kTheta = 20.0 * std::numbers::pi / 180.0;

Vec tilted_gravity() { return kG * Vec(std::sin(kTheta), 0, -std::cos(kTheta)); }

struct Run {
  double a = 0;       // mean acceleration along x of the centre of mass over 0.02-0.08 s, m/s^2
  double travel = 0;  // x travel of the centre of mass over that window, m
};

/// Spheres at `centres` on the ground (index 0, fixed), bonded by `bonds` (pairs of indices into
/// `centres`, central bonds of stiffness 10 k, unbreakable) when given; settle 0.02 s, then
/// measure over 0.02-0.08 s.
template <class Config>
Run incline(double mu, const std::vector<Vec>& centres, const std::vector<std::pair<int, int>>& bonds) {
  bdem::System<double> s;
  s.add(Vec(0, 0, -kR), kR, kRho);
  s.fix(0);
  for (const Vec& c : centres) s.add(c, kr, kRho);
  const std::size_t n = s.size();
  typename bdem::Simulator<Config>::Parts parts{.neighbor = bdem::HalfVerletList<double>(0.002),
                                                .contact = {kK, 0.5, mu},
                                                .body_force = {tilted_gravity()}};
  if constexpr (bdem::Simulator<Config>::has_bonds) {
    const double m = s.mass[1];
    for (const auto& [a, b] : bonds)
      parts.bonds.add(bdem::Index(a + 1), bdem::Index(b + 1), 10 * kK, 2 * 0.2 * std::sqrt(10 * kK * m / 2), 1e12, 1e12, false);
  }
  bdem::Simulator<Config> sim(std::move(s), std::move(parts));
  sim.set_time_step(0.05 * sim.critical_time_step());
  const double dt = sim.time_step();
  auto com = [&](bool vel) {
    double x = 0;
    for (std::size_t i = 1; i < n; ++i) x += vel ? sim.system().v[i].x() : sim.system().x[i].x();
    return x / double(n - 1);
  };
  sim.run(std::size_t(0.02 / dt));
  const double t1 = sim.time(), v1 = com(true), x1 = com(false);
  sim.run(std::size_t(0.06 / dt));
  return {(com(true) - v1) / (sim.time() - t1), com(false) - x1};
}

double sag() { return bdem::sphere_mass(kr, kRho) * kG * std::cos(kTheta) / kK; }

}  // namespace

TEST_CASE("locked spin: a sphere that cannot spin sticks on an incline below its friction angle and slides at g (sin - mu cos) above it",
          "[friction][locked_spin]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  const std::vector<Vec> one = {Vec(0, 0, kr - sag())};
  const Run slide = incline<LockedSpinConfig>(0.2, one, {});
  INFO("sliding sphere: a " << slide.a << " m/s^2, expected " << kG * (s - 0.2 * c));
  CHECK(slide.a == Approx(kG * (s - 0.2 * c)).epsilon(0.005));
  const Run stick = incline<LockedSpinConfig>(0.5, one, {});  // a spinning sphere rolls at 5/7 g sin here
  INFO("sticking sphere: travel " << stick.travel << " m (rolling would travel ~4 mm)");
  CHECK(std::abs(stick.travel) < 1e-6);
  const Run free = incline<LockedSpinConfig>(0, one, {});
  CHECK(free.a == Approx(kG * s).epsilon(0.005));
}

TEST_CASE("locked spin: a tetrahedron of centrally bonded spheres sticks at mu = 0.5 and slides at g (sin - mu cos) at mu = 0.2",
          "[friction][locked_spin]") {
  bdem::set_threads(1);
  const double s = std::sin(kTheta), c = std::cos(kTheta);
  // three spheres on the ground in a triangle (side 2 r, touching), one on top of them, six bonds
  const double z0 = kr - sag(), a = 2 * kr;
  const std::vector<Vec> tet = {Vec(0, 0, z0), Vec(a, 0, z0), Vec(0.5 * a, std::sqrt(3.0) / 2 * a, z0),
                                Vec(0.5 * a, std::sqrt(3.0) / 6 * a, z0 + std::sqrt(2.0 / 3.0) * a)};
  const std::vector<std::pair<int, int>> bonds = {{0, 1}, {0, 2}, {1, 2}, {0, 3}, {1, 3}, {2, 3}};
  const Run slide = incline<LockedSpinBondedConfig>(0.2, tet, bonds);
  INFO("sliding tetrahedron: a " << slide.a << " m/s^2, expected " << kG * (s - 0.2 * c));
  CHECK(slide.a == Approx(kG * (s - 0.2 * c)).epsilon(0.005));
  const Run stick = incline<LockedSpinBondedConfig>(0.5, tet, bonds);
  INFO("sticking tetrahedron: travel " << stick.travel << " m");
  // frictionless it would travel g sin t^2 / 2 = 6 mm in the window (and more from its speed)
  CHECK(std::abs(stick.travel) < 1e-6);
}

TEST_CASE("locked spin: the spectral time step includes the tangential springs of the frictional contacts", "[friction][locked_spin][spectral]") {
  bdem::set_threads(1);
  // a compressed cluster of 20 spheres (radii 8-12 mm) in a ball: many touching pairs
  bdem::System<double> sys;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  while (sys.size() < 20) {
    const Vec p(0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng));
    if (p.norm() < 0.02) sys.add(p, 0.008 + 0.002 * (u(rng) + 1), kRho);
  }
  for (const double kappa : {1.0, 2.0 / 7.0}) {
    bdem::Simulator<LockedSpinConfig> sim(sys, {.neighbor = bdem::HalfVerletList<double>(0.002), .contact = {kK, 0.5, 0.5, kappa},
                                                .body_force = {Vec::Zero()}});
    const bdem::SpectralTimeStep st = bdem::spectral_time_step(sim, 200, 1e-12);
    // the dense 3n x 3n matrix M^-1/2 K M^-1/2
    const std::size_t n = sys.size();
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * n, 3 * n), Kn = K;
    std::size_t touching = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const Vec d = sys.x[i] - sys.x[j];
        if (d.norm() >= sys.radius[i] + sys.radius[j]) continue;
        ++touching;
        const Eigen::Vector3d e = d.normalized();
        const Eigen::Matrix3d kn = kK * e * e.transpose();
        const Eigen::Matrix3d kf = kn + kappa * kK * (Eigen::Matrix3d::Identity() - e * e.transpose());
        const double wi = 1 / std::sqrt(sys.mass[i]), wj = 1 / std::sqrt(sys.mass[j]);
        for (auto* M : {&K, &Kn}) {
          const Eigen::Matrix3d& k = M == &K ? kf : kn;
          M->block<3, 3>(3 * i, 3 * i) += wi * wi * k;
          M->block<3, 3>(3 * j, 3 * j) += wj * wj * k;
          M->block<3, 3>(3 * i, 3 * j) -= wi * wj * k;
          M->block<3, 3>(3 * j, 3 * i) -= wi * wj * k;
        }
      }
    REQUIRE(touching > 10);
    const double full = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(K).eigenvalues().maxCoeff();
    const double normal = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Kn).eigenvalues().maxCoeff();
    INFO("kappa " << kappa << ": " << touching << " contacts, spectral " << st.omega_max_squared << ", dense " << full
                  << ", normal springs alone " << normal);
    CHECK(st.omega_max_squared == Approx(full).epsilon(1e-6));
    CHECK(full > 1.01 * normal);
  }
}

TEST_CASE("locked spin: a frictional heap of spheres that do not spin is bitwise the same at 1 and 2 threads", "[friction][locked_spin]") {
  auto make = [] { return bdem_test::frictional_heap<LockedSpinBoxConfig>(11, kK, 0.5); };
  bdem::set_threads(1);
  auto a = make();
  const double dt = 0.5 * a.critical_time_step();
  a.set_time_step(dt);
  a.run(24000);
  REQUIRE(a.neighbor().rebuilds() > 5);
  CHECK(a.mean_coordination() > 2);
  bdem::set_threads(2);
  auto b = make();
  b.set_time_step(dt);
  b.run(24000);
  CHECK(b.system().x == a.system().x);
  CHECK(b.system().v == a.system().v);
  bdem::set_threads(1);
}
