// bdem-test-group: solids
// Rigid bodies of spheres: mass properties, the splitting integrator (conservation, order,
// intermediate-axis instability, free fall) and the placement of a stone on a plane.
#include <bdem/data/system.hpp>
#include <bdem/generate/ellipsoid_stone.hpp>
#include <bdem/rigid/rigid_body.hpp>
#include <bdem/rigid/settle_on_plane.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

using Catch::Matchers::Contains;
using V3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
constexpr double pi = std::numbers::pi;

namespace {

/// A body with given principal moments (kg m^2), mass 1 kg, one member sphere at the centre.
bdem::RigidBody rotor(const V3& moments) {
  bdem::RigidBodyProperties P;
  P.mass = 1.0;
  P.principal_moments = moments;
  P.inertia = moments.asDiagonal();
  P.masses = {1.0};
  P.radii = {0.1};
  return bdem::RigidBody(P, std::vector<V3>{V3::Zero()});
}

const auto no_wrench = [](const bdem::RigidBody&) { return bdem::Wrench{}; };

/// Rotation angle (rad) between two orientations.
double angle_between(const Quat& a, const Quat& b) { return a.angularDistance(b); }

/// Independent reference for the free rotor: classical RK4 on (q, Lb) with Euler's equations
/// dLb/dt = Lb x (Lb / I) and dq/dt = q (0, omega_b) / 2.
Quat rk4_rotor(Quat q, V3 Lb, const V3& I, double T, int n) {
  const double h = T / n;
  auto dLb = [&](const V3& L) { return V3(L.cross(L.cwiseQuotient(I))); };
  auto dq = [&](const Eigen::Vector4d& qc, const V3& L) {
    const Quat qq(qc[3], qc[0], qc[1], qc[2]);  // coeffs order x y z w
    const V3 w = L.cwiseQuotient(I);
    const Quat r = qq * Quat(0, w.x(), w.y(), w.z());
    return Eigen::Vector4d(0.5 * r.coeffs());
  };
  Eigen::Vector4d qc = q.coeffs();
  for (int s = 0; s < n; ++s) {
    const V3 k1L = dLb(Lb);
    const Eigen::Vector4d k1q = dq(qc, Lb);
    const V3 L2 = Lb + 0.5 * h * k1L;
    const Eigen::Vector4d q2 = qc + 0.5 * h * k1q;
    const V3 k2L = dLb(L2);
    const Eigen::Vector4d k2q = dq(q2, L2);
    const V3 L3 = Lb + 0.5 * h * k2L;
    const Eigen::Vector4d q3 = qc + 0.5 * h * k2q;
    const V3 k3L = dLb(L3);
    const Eigen::Vector4d k3q = dq(q3, L3);
    const V3 L4 = Lb + h * k3L;
    const Eigen::Vector4d q4 = qc + h * k3q;
    const V3 k4L = dLb(L4);
    const Eigen::Vector4d k4q = dq(q4, L4);
    Lb += h / 6 * (k1L + 2 * k2L + 2 * k3L + k4L);
    qc += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
  }
  qc.normalize();
  return Quat(qc[3], qc[0], qc[1], qc[2]);
}

/// Simple cubic lattice of spheres of radius r, spacing 2 r, centres where keep(x) holds,
/// inside [-h, h]^3.
template <class Keep>
bdem::System<double> cubic_spheres(double r, double h, Keep keep, double density = 2650.0) {
  bdem::System<double> s;
  const int n = int(std::ceil(h / (2 * r)));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const V3 x = 2 * r * V3(i, j, k);
        if (keep(x)) s.add(x, r, density);
      }
  return s;
}

/// nx x ny x nz box of touching spheres of radius r, centred at the origin.
bdem::System<double> box_spheres(int nx, int ny, int nz, double r, double density = 2650.0) {
  bdem::System<double> s;
  const V3 off = -r * V3(nx - 1, ny - 1, nz - 1);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) s.add(off + 2 * r * V3(i, j, k), r, density);
  return s;
}

/// Rotates and translates every particle of s.
void transform(bdem::System<double>& s, const Eigen::Matrix3d& R, const V3& t) {
  for (auto& x : s.x) x = R * x + t;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void print_settle(const char* name, const bdem::PlaneSettleResult& r, double wall) {
  std::cout << "[rigid] settle " << name << ": at_rest " << r.at_rest << ", " << r.steps << " steps, t = " << r.time
            << " s, dt = " << r.time_step << " s (bound " << r.time_step_bound << " s, min " << r.min_time_step
            << " s, reductions " << r.time_step_reductions << "), touching " << r.touching << " (max " << r.max_touching
            << "), max overlap/r " << r.max_overlap_ratio << ", plane force / Mg - 1 = " << r.plane_force / r.weight - 1
            << ", stable " << r.stable_face << " (margin " << r.stability_margin << " m), KE " << r.kinetic_energy
            << " J, wall " << wall << " s\n";
}

void check_settled(const bdem::PlaneSettleResult& r) {
  CHECK(r.at_rest);
  CHECK(r.touching >= 3);
  CHECK(r.force_balanced);
  CHECK(std::abs(r.plane_force / r.weight - 1) < 1e-3);
  CHECK(r.stable_face);
  CHECK(r.stability_margin > 0);
  CHECK(r.max_overlap_ratio > 0);
  CHECK(r.max_overlap_ratio < 1e-3);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Mass properties
// ---------------------------------------------------------------------------------------------

TEST_CASE("rigid_body_properties: one sphere has I = 2/5 m r^2 about its centre") {
  const double r = 0.003, rho = 2650;
  const std::vector<V3> x{V3(0.1, -0.2, 0.05)};
  const auto P = bdem::rigid_body_properties(x, std::vector<double>{r}, rho);
  const double m = 4.0 / 3.0 * pi * r * r * r * rho;
  CHECK(P.mass == Approx(m).epsilon(1e-14));
  CHECK((P.centre_of_mass - x[0]).norm() < 1e-15);
  CHECK((P.inertia - 0.4 * m * r * r * Eigen::Matrix3d::Identity()).norm() < 1e-14 * m * r * r);
  for (int i = 0; i < 3; ++i) CHECK(P.principal_moments[i] == Approx(0.4 * m * r * r).epsilon(1e-12));
  CHECK(P.principal_axes.determinant() == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("rigid_body_properties: two spheres on an axis follow the parallel axis theorem exactly") {
  const double r = 0.002, d = 0.007, m1 = 0.3, m2 = 0.1;
  const V3 e = V3(1, 2, -0.5).normalized();
  const V3 c0(0.01, 0.02, 0.03);
  const std::vector<V3> x{c0 - d * e, c0 + 2 * d * e};  // distance 3 d
  const auto P = bdem::rigid_body_properties(x, std::vector<double>{r, r}, std::vector<double>{m1, m2});
  const double M = m1 + m2;
  const V3 com = (m1 * x[0] + m2 * x[1]) / M;
  CHECK((P.centre_of_mass - com).norm() < 1e-16);
  const double Is = 0.4 * (m1 + m2) * r * r;
  const double mu_d2 = m1 * m2 / M * 9 * d * d;  // reduced mass x separation^2
  CHECK(P.principal_moments[0] == Approx(Is).epsilon(1e-12));
  CHECK(P.principal_moments[1] == Approx(Is + mu_d2).epsilon(1e-12));
  CHECK(P.principal_moments[2] == Approx(Is + mu_d2).epsilon(1e-12));
  CHECK(std::abs(P.principal_axes.col(0).dot(e)) == Approx(1.0).epsilon(1e-12));
  CHECK(P.principal_axes.determinant() == Approx(1.0).epsilon(1e-12));
  const Eigen::Matrix3d expect =
      Is * Eigen::Matrix3d::Identity() + mu_d2 * (Eigen::Matrix3d::Identity() - e * e.transpose());
  CHECK((P.inertia - expect).norm() < 1e-12 * expect.norm());
}

TEST_CASE("rigid_body_properties: principal axes diagonalise the inertia and are a proper rotation") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-0.02, 0.02), R(0.001, 0.003);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<V3> x;
    std::vector<double> r;
    for (int k = 0; k < 20; ++k) {
      x.emplace_back(U(rng), 0.5 * U(rng), 0.2 * U(rng));
      r.push_back(R(rng));
    }
    const auto P = bdem::rigid_body_properties(x, r, 2650.0);
    CHECK(P.principal_axes.determinant() == Approx(1.0).epsilon(1e-12));
    const Eigen::Matrix3d D = P.principal_axes.transpose() * P.inertia * P.principal_axes;
    CHECK((D - Eigen::Matrix3d(P.principal_moments.asDiagonal())).norm() < 1e-12 * P.principal_moments[2]);
    CHECK(P.principal_moments[0] <= P.principal_moments[1]);
    CHECK(P.principal_moments[1] <= P.principal_moments[2]);
    // The body built on them has a diagonal body inertia and puts members back where they were.
    const bdem::RigidBody b(P, x);
    for (std::size_t k = 0; k < x.size(); ++k) CHECK((b.member_position(k) - x[k]).norm() < 1e-15);
  }
}

TEST_CASE("rigid_body_properties: bad spheres throw InvalidParameter naming the parameter") {
  using bdem::InvalidParameter;
  const std::vector<V3> none;
  const std::vector<double> no_r;
  CHECK_THROWS_WITH(bdem::rigid_body_properties(none, no_r, 2650.0), Contains("positions"));
  CHECK_THROWS_AS(bdem::rigid_body_properties(none, no_r, 2650.0), InvalidParameter);
  const std::vector<V3> two{V3::Zero(), V3::UnitX()};
  CHECK_THROWS_WITH(bdem::rigid_body_properties(two, std::vector<double>{1e-3}, 2650.0), Contains("radii"));
  CHECK_THROWS_WITH(bdem::rigid_body_properties(two, std::vector<double>{1e-3, -1e-3}, 2650.0), Contains("radii[1]"));
  CHECK_THROWS_WITH(bdem::rigid_body_properties(two, std::vector<double>{1e-3, 1e-3}, -1.0), Contains("density"));
  CHECK_THROWS_WITH(bdem::rigid_body_properties(two, std::vector<double>{1e-3, 1e-3}, std::vector<double>{1.0, 0.0}),
                    Contains("masses[1]"));
  const std::vector<V3> nan{V3::Zero(), V3(std::nan(""), 0, 0)};
  CHECK_THROWS_WITH(bdem::rigid_body_properties(nan, std::vector<double>{1e-3, 1e-3}, 2650.0), Contains("positions[1]"));
  CHECK_THROWS_AS(bdem::rigid_body_properties(nan, std::vector<double>{1e-3, 1e-3}, 2650.0), InvalidParameter);
  bdem::RigidBody b = rotor(V3(1, 2, 3));
  CHECK_THROWS_WITH(b.set_damping_rate(-1), Contains("damping_rate"));
}

// ---------------------------------------------------------------------------------------------
// Integrator
// ---------------------------------------------------------------------------------------------

TEST_CASE("free asymmetric rotor: |L| exact, energy error bounded without drift over 1e5 steps") {
  const V3 I(1, 2, 3);
  auto b = rotor(I);
  b.set_orientation(Quat(Eigen::AngleAxisd(0.7, V3(1, -2, 0.5).normalized())));
  b.set_angular_velocity(b.orientation() * V3(0.9, 0.5, -0.4));  // body omega; a tumbling motion
  const V3 L0 = b.angular_momentum();
  const double E0 = b.kinetic_energy();
  const double dt = 0.01;
  const int N = 100000;
  double max_first = 0, max_last = 0, max_all = 0, max_L = 0, max_Lb = 0;
  bdem::Wrench w;
  for (int s = 1; s <= N; ++s) {
    b.step(dt, w, no_wrench);
    const double e = std::abs(b.kinetic_energy() - E0) / E0;
    max_all = std::max(max_all, e);
    if (s <= N / 10) max_first = std::max(max_first, e);
    if (s > N - N / 10) max_last = std::max(max_last, e);
    max_L = std::max(max_L, (b.angular_momentum() - L0).norm() / L0.norm());
    max_Lb = std::max(max_Lb, std::abs(b.body_angular_momentum().norm() - L0.norm()) / L0.norm());
  }
  std::cout << "[rigid] free rotor (I = 1, 2, 3; omega dt ~ 0.01, 1e5 steps): max |E - E0|/E0 = " << max_all
            << " (first tenth " << max_first << ", last tenth " << max_last << "), max |L - L0|/|L0| = " << max_L
            << ", max ||Lb| - |L0||/|L0| = " << max_Lb << ", |q| - 1 = " << b.orientation().norm() - 1 << "\n";
  CHECK(max_L < 1e-14);
  CHECK(max_Lb < 1e-12);
  CHECK(max_all < 1e-4);
  CHECK(max_last < 1.5 * max_first + 1e-12);  // bounded oscillation, no secular drift
  CHECK(std::abs(b.orientation().norm() - 1) < 1e-14);
}

TEST_CASE("free asymmetric rotor: orientation converges with order 2 towards an RK4 reference") {
  const V3 I(1, 2, 3);
  const Quat q0(Eigen::AngleAxisd(0.3, V3(0.2, 1, -0.4).normalized()));
  const V3 wb(0.9, 0.5, -0.4);
  const V3 Lb0 = I.cwiseProduct(wb);
  const double T = 5.0;
  const Quat ref = rk4_rotor(q0, Lb0, I, T, 40000);
  // RK4 self-check: the reference is converged far below the errors measured below.
  CHECK(angle_between(ref, rk4_rotor(q0, Lb0, I, T, 20000)) < 1e-12);
  std::vector<double> err;
  for (int n : {100, 200, 400, 800, 1600}) {
    auto b = rotor(I);
    b.set_orientation(q0);
    b.set_angular_momentum(q0 * Lb0);
    bdem::Wrench w;
    for (int s = 0; s < n; ++s) b.step(T / n, w, no_wrench);
    err.push_back(angle_between(b.orientation(), ref));
  }
  std::cout << "[rigid] rotor orientation error at T = 5 s, dt = 0.05 .. 0.003125:";
  for (double e : err) std::cout << ' ' << e;
  std::cout << "; observed orders:";
  for (std::size_t i = 1; i < err.size(); ++i) std::cout << ' ' << std::log2(err[i - 1] / err[i]);
  std::cout << "\n";
  for (std::size_t i = 2; i < err.size(); ++i) {
    const double order = std::log2(err[i - 1] / err[i]);
    CHECK(order > 1.9);
    CHECK(order < 2.1);
  }
  CHECK(err.back() < 1e-4);
}

TEST_CASE("intermediate-axis instability: spin about I_2 tumbles, spins about I_1 and I_3 are stable") {
  const V3 I(1, 2, 3);
  const double eps = 1e-4, dt = 0.005, T = 60.0;
  auto run = [&](const V3& wb) {
    auto b = rotor(I);
    b.set_angular_velocity(wb);  // identity orientation: world = body
    bdem::Wrench w;
    double lo = 1e300, hi = -1e300;
    const int axis = wb.cwiseAbs().maxCoeff() == std::abs(wb[0]) ? 0 : (std::abs(wb[1]) > std::abs(wb[2]) ? 1 : 2);
    for (int s = 0; s < int(T / dt); ++s) {
      b.step(dt, w, no_wrench);
      const double c = b.body_angular_velocity()[axis];
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    return std::pair{lo, hi};
  };
  const auto [lo2, hi2] = run(V3(eps, 1.0, eps));
  const auto [lo1, hi1] = run(V3(1.0, eps, eps));
  const auto [lo3, hi3] = run(V3(eps, eps, 1.0));
  std::cout << "[rigid] intermediate axis (60 s, dt 0.005 s): omega_2 in [" << lo2 << ", " << hi2
            << "] rad/s; about I_1: omega_1 - 1 in [" << lo1 - 1 << ", " << hi1 - 1 << "]; about I_3: omega_3 - 1 in ["
            << lo3 - 1 << ", " << hi3 - 1 << "] (initial 1 rad/s, perturbation 1e-4)\n";
  CHECK(lo2 < -0.9);  // flipped
  CHECK(lo1 > 0.99);
  CHECK(hi1 < 1.01);
  CHECK(lo3 > 0.99);
  CHECK(hi3 < 1.01);
}

TEST_CASE("free fall: velocity Verlet is exact for a constant force, and the damping is an exact exponential") {
  const auto stone = box_spheres(3, 2, 2, 0.002);
  bdem::RigidBody b(stone.x, stone.radius, stone.mass);
  const V3 x0 = b.position(), v0(0.3, -0.2, 1.5), g(0, 0, -9.81);
  b.set_velocity(v0);
  b.set_angular_velocity(V3(3, -1, 2));
  const auto gravity = [&](const bdem::RigidBody& rb) { return bdem::Wrench{rb.mass() * g, V3::Zero()}; };
  bdem::Wrench w = gravity(b);
  const double dt = 1e-3;
  const int N = 2000;
  double err_x = 0, err_v = 0;
  for (int s = 1; s <= N; ++s) {
    b.step(dt, w, gravity);
    const double t = s * dt;
    err_x = std::max(err_x, (b.position() - (x0 + v0 * t + 0.5 * g * t * t)).norm());
    err_v = std::max(err_v, (b.velocity() - (v0 + g * t)).norm());
  }
  std::cout << "[rigid] free fall 2000 steps: max position error " << err_x << " m, velocity error " << err_v << " m/s\n";
  CHECK(err_x < 1e-11);  // |x| ~ 17 m after 2 s: relative 1e-12
  CHECK(err_v < 1e-11);

  // With damping eta: v(t) = g/eta + (v0 - g/eta) e^{-eta t}, reproduced exactly by the kicks
  // (any step: eta dt = 50 here is far beyond what an explicit damping term would survive).
  for (double step : {1e-3, 0.5}) {
    bdem::RigidBody c(stone.x, stone.radius, stone.mass);
    const double eta = 100.0;
    c.set_damping_rate(eta);
    c.set_velocity(v0);
    c.set_angular_velocity(V3(3, -1, 2));
    const V3 L0 = c.angular_momentum();
    bdem::Wrench wc = gravity(c);
    double ev = 0, eL = 0;
    for (int s = 1; s <= 200; ++s) {
      c.step(step, wc, gravity);
      const double t = s * step;
      ev = std::max(ev, (c.velocity() - (g / eta + (v0 - g / eta) * std::exp(-eta * t))).norm());
      eL = std::max(eL, (c.angular_momentum() - L0 * std::exp(-eta * t)).norm());
    }
    INFO("dt " << step);
    CHECK(ev < 1e-13);
    CHECK(eL < 1e-15);
  }
}

TEST_CASE("accessors: point velocity, world angular velocity and energy are consistent") {
  const auto stone = box_spheres(4, 3, 2, 0.002);
  bdem::RigidBody b(stone.x, stone.radius, stone.mass);
  b.set_orientation(Quat(Eigen::AngleAxisd(0.4, V3(1, 1, 0).normalized())));
  const V3 w(2, -3, 1), v(0.1, 0.2, -0.3);
  b.set_velocity(v);
  b.set_angular_velocity(w);
  CHECK((b.angular_velocity() - w).norm() < 1e-12 * w.norm());
  CHECK((b.angular_momentum() - b.inertia_world() * w).norm() < 1e-12 * b.angular_momentum().norm());
  const double E = 0.5 * b.mass() * v.squaredNorm() + 0.5 * w.dot(b.inertia_world() * w);
  CHECK(b.kinetic_energy() == Approx(E).epsilon(1e-12));
  // Kinetic energy equals the sum over members of (1/2) m |v_k|^2 plus their own spin energy.
  double Es = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double m = b.masses()[k], r = b.radii()[k];
    Es += 0.5 * m * b.point_velocity(b.member_position(k)).squaredNorm() + 0.5 * 0.4 * m * r * r * w.squaredNorm();
  }
  CHECK(b.kinetic_energy() == Approx(Es).epsilon(1e-12));
  // Inertia in the world frame equals the mass-property tensor of the rotated members.
  const auto P = bdem::rigid_body_properties(b.member_positions(), b.radii(), b.masses());
  CHECK((P.inertia - b.inertia_world()).norm() < 1e-12 * P.inertia.norm());
}

// ---------------------------------------------------------------------------------------------
// Placement on a plane
// ---------------------------------------------------------------------------------------------

TEST_CASE("settle_on_plane: a tilted 6x4x2 box comes to rest on its largest face") {
  auto s = box_spheres(6, 4, 2, 0.0025);
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.7, V3(1, 0.4, 0).normalized()).toRotationMatrix();
  transform(s, R0, V3(0.01, -0.02, 0.05));
  bdem::PlaneSettleParams p;
  p.plane_z = 0.001;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = bdem::settle_on_plane(s, p);
  print_settle("box 6x4x2 (k = 1e9 N/m)", r, seconds_since(t0));
  check_settled(r);
  CHECK(r.touching == 24);  // the whole 6x4 face
  // The box's thin direction (initially R0 e_z) is vertical.
  CHECK(std::abs((r.rotation * R0 * V3::UnitZ()).z()) > 0.9999);
  // The lowest spheres sit on the plane with the tiny overlap of M g / (24 k).
  double lowest = 1e9;
  for (std::size_t k = 0; k < r.positions.size(); ++k) lowest = std::min(lowest, r.positions[k].z() - s.radius[k]);
  CHECK(lowest < p.plane_z);
  CHECK(lowest > p.plane_z - 1e-3 * 0.0025);
  // Rotation and translation reproduce the returned positions; the stone slid only vertically.
  for (std::size_t k = 0; k < r.positions.size(); ++k)
    CHECK((r.rotation * s.x[k] + r.translation - r.positions[k]).norm() < 1e-12);
  CHECK((r.rotation.transpose() * r.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  CHECK(r.rotation.determinant() == Approx(1.0).epsilon(1e-12));
  const auto P = bdem::rigid_body_properties(s.x, s.radius, s.mass);
  CHECK(std::hypot(r.centre_of_mass.x() - P.centre_of_mass.x(), r.centre_of_mass.y() - P.centre_of_mass.y()) < 1e-12);

  // apply_placement writes the pose back.
  auto moved = s;
  bdem::apply_placement(moved, bdem::active_particles(s), r);
  CHECK((moved.x[5] - r.positions[5]).norm() == 0);
}

TEST_CASE("settle_on_plane: a slender column tilted past its tipping angle falls over, below it stands") {
  // 2 x 2 x 10 spheres of radius 2.5 mm: the centre of mass is 22.5 mm above the bottom centres
  // and 2.5 mm inside them along x and y, so it tips beyond atan(2.5 sqrt(2) / 22.5) = 0.157 rad
  // about the diagonal and beyond atan(2.5 / 22.5) = 0.111 rad about x or y.
  for (const double tilt : {0.2, 0.05}) {
    auto s = box_spheres(2, 2, 10, 0.0025);
    const Eigen::Matrix3d R0 = Eigen::AngleAxisd(tilt, V3(0.3, 1, 0).normalized()).toRotationMatrix();
    transform(s, R0, V3::Zero());
    bdem::PlaneSettleParams p;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = bdem::settle_on_plane(s, p);
    print_settle(tilt > 0.1 ? "column 2x2x10 tilted 0.2 rad" : "column 2x2x10 tilted 0.05 rad", r, seconds_since(t0));
    check_settled(r);
    const double axis_z = std::abs((r.rotation * R0 * V3::UnitZ()).z());
    if (tilt > 0.1) {
      CHECK(axis_z < 1e-3);     // long axis horizontal
      CHECK(r.touching == 20);  // on a 2 x 10 side face
    } else {
      CHECK(axis_z > 0.9999);   // upright again
      CHECK(r.touching == 4);   // on its 2 x 2 base
    }
  }
}

TEST_CASE("settle_on_plane: an elongated ellipsoidal cluster ends with its longest axis horizontal") {
  const V3 semi(0.025, 0.012, 0.008);
  auto s = cubic_spheres(0.002, 0.03, [&](const V3& x) { return x.cwiseQuotient(semi).squaredNorm() <= 1.0; });
  // Long axis tilted 60 degrees up from the horizontal.
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(-pi / 3, V3(0.2, 1, 0.1).normalized()).toRotationMatrix();
  transform(s, R0, V3(0, 0, 0.2));
  const auto P0 = bdem::rigid_body_properties(s.x, s.radius, s.mass);
  const V3 long0 = P0.principal_axes.col(0);  // smallest moment: the longest axis
  CHECK(std::abs(long0.z()) > 0.8);
  bdem::PlaneSettleParams p;
  p.stiffness = 1e8;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = bdem::settle_on_plane(s, p);
  print_settle("ellipsoidal cluster (k = 1e8 N/m)", r, seconds_since(t0));
  std::cout << "[rigid]   " << s.size() << " spheres, long axis z-component after: " << (r.rotation * long0).z() << "\n";
  check_settled(r);
  CHECK(std::abs((r.rotation * long0).z()) < 0.05);
}

TEST_CASE("settle_on_plane: a stone cut from a cubic packing rests on a stable face") {
  bdem::StoneParams sp;  // 50 mm, random orientation
  const double rp = 0.0026;
  const auto pack = cubic_spheres(rp, 0.075, [](const V3&) { return true; });
  std::mt19937_64 rng(2024);
  double wall_total = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const auto shape = bdem::make_stone(sp, rng);
    const auto members = bdem::cut_stone(pack, shape);
    REQUIRE(members.size() > 300);
    bdem::PlaneSettleParams p;  // k = 1e9 N/m
    p.plane_z = -0.1;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = bdem::settle_on_plane(pack, members, p);
    const double wall = seconds_since(t0);
    wall_total += wall;
    std::cout << "[rigid] stone " << trial << ": " << members.size() << " spheres, M = " << r.mass << " kg, size "
              << r.size << " m\n";
    print_settle("stone (k = 1e9 N/m)", r, wall);
    check_settled(r);
    // Members keep their relative positions (rigid placement).
    for (std::size_t a = 0; a < members.size(); a += 37) {
      const std::size_t c = (a * 7 + 3) % members.size();
      CHECK(std::abs((r.positions[a] - r.positions[c]).norm() - (pack.x[members[a]] - pack.x[members[c]]).norm()) <
            1e-12);
    }
    if (trial == 0) {
      // A softer placement stiffness finds the same resting face.
      p.stiffness = 1e7;
      const auto t1 = std::chrono::steady_clock::now();
      const auto soft = bdem::settle_on_plane(pack, members, p);
      print_settle("same stone (k = 1e7 N/m)", soft, seconds_since(t1));
      check_settled(soft);
      const Eigen::Matrix3d rel = soft.rotation.transpose() * r.rotation;
      CHECK(Eigen::AngleAxisd(rel).angle() < 0.02);
    }
  }
  std::cout << "[rigid] stones: wall time " << wall_total << " s for 3 stones at k = 1e9 N/m\n";
}

TEST_CASE("settle_on_plane: bad inputs throw InvalidParameter naming the parameter") {
  using bdem::InvalidParameter;
  const auto s = box_spheres(3, 2, 2, 0.002);
  bdem::PlaneSettleParams p;
  p.stiffness = -1;
  CHECK_THROWS_AS(bdem::settle_on_plane(s, p), InvalidParameter);
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("stiffness"));
  p = {};
  p.restitution = 0;
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("restitution"));
  p = {};
  p.damping_rate = -2;
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("damping_rate"));
  p = {};
  const bdem::System<double> empty;
  CHECK_THROWS_AS(bdem::settle_on_plane(empty, p), InvalidParameter);
  CHECK_THROWS_WITH(bdem::settle_on_plane(empty, p), Contains("positions"));
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, std::vector<bdem::Index>{0, 99}, p), Contains("members"));
  // A time step above the bound is refused; one just below it is accepted.
  p.time_step = 1.0;
  CHECK_THROWS_AS(bdem::settle_on_plane(s, p), InvalidParameter);
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("time_step"));
  p.time_step = 0;
  p.max_time = 1e-4;
  const auto probe = bdem::settle_on_plane(s, p);
  CHECK_FALSE(probe.at_rest);
  CHECK(probe.time_step == Approx(0.5 * probe.time_step_bound));
  p.time_step = probe.time_step_bound * 1.01;
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("time_step"));
  p.time_step = probe.time_step_bound * 0.99;
  CHECK_NOTHROW(bdem::settle_on_plane(s, p));
  // A user step valid for max_contacts but not for the flat face that lands on the plane.
  p = {};
  p.max_contacts = 1;
  p.time_step = 0;
  p.max_time = 1e-4;
  const auto one = bdem::settle_on_plane(s, p);
  p.max_time = 10;
  p.time_step = 0.9 * one.time_step_bound;  // bound for a single contact
  CHECK_THROWS_WITH(bdem::settle_on_plane(s, p), Contains("time_step") && Contains("spheres touched"));
}
