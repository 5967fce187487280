// bdem-test-group: solids
// RigidClusters: rigid bodies of spheres integrated inside the Simulator. A torque-free spinning
// body against RigidBody alone, a stone falling on a floor against settle_on_plane, the
// sedimentation of stones in a box, and bitwise reproducibility at 1 and 2 threads.
#include <bdem/bdem.hpp>
#include <bdem/generate/ellipsoid_stone.hpp>
#include <bdem/integrator/rigid_clusters.hpp>
#include <bdem/rigid/rigid_body.hpp>
#include <bdem/rigid/settle_on_plane.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <vector>

using Catch::Matchers::Contains;
using V3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
constexpr double pi = std::numbers::pi;
constexpr double kDensity = 2650.0;

namespace {

using bdem::ScopedThreads;

struct FreeSpaceConfig : bdem::DefaultConfig<double> {
  using integrator = bdem::RigidClusters<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
};
struct StoneConfig : bdem::DefaultConfig<double> {  // gravity, plane walls, full Verlet lists
  using integrator = bdem::RigidClusters<double>;
};
struct StoneHalfConfig : bdem::DefaultConfig<double> {
  using integrator = bdem::RigidClusters<double>;
  using neighbor = bdem::HalfVerletList<double>;
};
struct PlainConfig : bdem::DefaultConfig<double> {};
struct AllFreeConfig : bdem::DefaultConfig<double> {
  using integrator = bdem::RigidClusters<double>;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Simple cubic lattice of spheres of radius r at touching distance 2 r, inside [-h, h]^3.
bdem::System<double> lattice(double r, double h) {
  bdem::System<double> s;
  const int n = int(std::ceil(h / (2 * r)));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) s.add(2 * r * V3(i, j, k), r, kDensity);
  return s;
}

/// A stone of spheres: member centres (about the origin, not the centre of mass), radii.
struct StoneSpheres {
  std::vector<V3> x;
  std::vector<double> r;
  double reach = 0;  ///< max |x_k| + r_k, m
  double polytope_volume = 0;  ///< volume of the cut polytope, m^3
};

/// Stones cut (centre_inside) from a cubic lattice of radius r, each turned by a random
/// rotation so that its lattice rows are not aligned with the box.
/// Stones whose members reach farther than max_reach (m) from the origin are drawn again.
std::vector<StoneSpheres> make_stones(int count, double size, double r, std::uint64_t seed,
                                      double max_reach = std::numeric_limits<double>::infinity()) {
  const auto pack = lattice(r, 1.6 * size);
  std::mt19937_64 rng(seed);
  bdem::StoneParams sp;
  sp.size = size;
  std::vector<StoneSpheres> out;
  while (int(out.size()) < count) {
    const auto shape = bdem::make_stone(sp, rng);
    const auto members = bdem::cut_stone(pack, shape);
    const double u1 = double(rng() >> 11) * 0x1.0p-53, u2 = double(rng() >> 11) * 0x1.0p-53,
                 u3 = double(rng() >> 11) * 0x1.0p-53;
    const Quat q = Quat(std::sqrt(1 - u1) * std::sin(2 * pi * u2), std::sqrt(1 - u1) * std::cos(2 * pi * u2),
                        std::sqrt(u1) * std::sin(2 * pi * u3), std::sqrt(u1) * std::cos(2 * pi * u3))
                       .normalized();
    StoneSpheres st;
    st.polytope_volume = bdem::stone_polytope(shape).volume;
    for (bdem::Index i : members) {
      st.x.push_back(q * pack.x[i]);
      st.r.push_back(pack.radius[i]);
      st.reach = std::max(st.reach, st.x.back().norm() + r);
    }
    if (st.reach <= max_reach) out.push_back(std::move(st));
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// (a) Torque-free rigid body in the Simulator
// ---------------------------------------------------------------------------------------------

TEST_CASE("RigidClusters: a torque-free asymmetric body spins exactly like RigidBody alone and conserves E and L",
          "[rigid_clusters]") {
  // Five spheres (not touching: no contact forces at all) in an asymmetric arrangement.
  const double r = 0.002;
  const std::vector<V3> x0{{0, 0, 0}, {0.012, 0.001, 0}, {-0.007, 0.009, 0.002}, {0.002, -0.004, 0.011}, {0.02, 0.01, -0.006}};
  bdem::System<double> s;
  const V3 v0(0.3, -0.1, 0.2), w0(8.0, -21.0, 13.0);  // m/s, rad/s
  std::vector<double> radii, masses;
  for (const V3& p : x0) {
    s.add(p, r, kDensity);
    radii.push_back(r);
    masses.push_back(s.mass.back());
  }
  const auto P = bdem::rigid_body_properties(x0, radii, masses);
  for (std::size_t k = 0; k < s.size(); ++k) s.v[k] = v0 + w0.cross(x0[k] - P.centre_of_mass);
  // Reference: the same body alone. The System has no spin fields, so the members' velocities
  // carry L = sum m d x (w0 x d) (the point-mass part); the integrator takes exactly that.
  bdem::RigidBody ref(x0, radii, masses);
  V3 L0 = V3::Zero();
  for (std::size_t k = 0; k < s.size(); ++k) L0 += masses[k] * (x0[k] - P.centre_of_mass).cross(s.v[k] - v0);
  ref.set_velocity(v0);
  ref.set_angular_momentum(L0);
  CHECK((P.principal_moments.array() > 0).all());
  CHECK(P.principal_moments[0] < 0.9 * P.principal_moments[1]);  // really asymmetric
  CHECK(P.principal_moments[1] < 0.9 * P.principal_moments[2]);

  bdem::RigidClusters<double> rc(s, std::vector<std::int32_t>(s.size(), 7));
  REQUIRE(rc.body_count() == 1);
  CHECK(rc.body_id(0) == 7);
  CHECK((rc.body(0).angular_momentum() - L0).norm() <= 1e-15 * L0.norm());
  CHECK(s.inv_mass[0] == Approx(1.0 / P.mass).epsilon(1e-15));  // ContactMass::body

  using Sim = bdem::Simulator<FreeSpaceConfig>;
  Sim sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.5 * r), .contact = {1e5, 0.5}, .integrator = rc});
  const double wmax = ref.angular_velocity().norm();
  const double dt = 0.01 / wmax;  // |omega| dt = 0.01, as in test_rigid_body.cpp
  sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);
  const double E0 = ref.kinetic_energy();
  const std::size_t steps = 20000;
  double max_dx = 0, max_dE = 0, max_dL = 0, max_ke_id = 0, max_Lp = 0;
  bdem::Wrench zero;
  for (std::size_t n = 1; n <= steps; ++n) {
    sim.step();
    ref.step(dt, zero, [](const bdem::RigidBody&) { return bdem::Wrench{}; });
    if (n % 100 != 0) continue;
    const auto& sys = sim.system();
    const auto& body = sim.integrator().body(0);
    const auto members = ref.member_positions();
    for (std::size_t k = 0; k < sys.size(); ++k) max_dx = std::max(max_dx, (sys.x[k] - members[k]).norm());
    max_dE = std::max(max_dE, std::abs(body.kinetic_energy() / E0 - 1));
    max_dL = std::max(max_dL, (body.angular_momentum() - L0).norm() / L0.norm());
    // The particle velocities are the rigid motion: their kinetic energy is the body's minus the
    // members' own spin, and their angular momentum plus the spin is L.
    const V3 w = body.angular_velocity();
    double spin = 0;
    V3 Lp = V3::Zero();
    for (std::size_t k = 0; k < sys.size(); ++k) {
      spin += 0.2 * sys.mass[k] * r * r * w.squaredNorm();
      Lp += sys.mass[k] * (sys.x[k] - body.position()).cross(sys.v[k] - body.velocity()) + 0.4 * sys.mass[k] * r * r * w;
    }
    max_ke_id = std::max(max_ke_id, std::abs((sim.kinetic_energy() + spin) / body.kinetic_energy() - 1));
    max_Lp = std::max(max_Lp, (Lp - L0).norm() / L0.norm());
  }
  const double t = sim.time();
  std::cout << "[rigid_clusters] free rotor, " << steps << " steps: max |x - x_ref| " << max_dx << " m, max |E/E0 - 1| "
            << max_dE << ", max |L - L0|/|L0| " << max_dL << ", particle KE identity " << max_ke_id
            << ", particle L identity " << max_Lp << "\n";
  // The Simulator's forces are exactly zero, so the step is RigidBody::step: identical poses.
  CHECK(max_dx <= 1e-15);
  CHECK(max_dE < 1e-5);   // splitting: bounded energy error (5.5e-7 measured for RigidBody alone)
  CHECK(max_dL < 1e-14);  // world L is exact without torque
  CHECK(max_ke_id < 1e-12);
  CHECK(max_Lp < 1e-10);
  // The centre of mass moves uniformly.
  const double dcm = (sim.integrator().body(0).position() - (P.centre_of_mass + v0 * t)).norm();
  INFO("centre of mass off the uniform motion by " << dcm << " m after " << (v0 * t).norm() << " m");
  CHECK(dcm < 1e-13 * double(steps) * (v0 * t).norm());  // rounding of the accumulated drifts only
  // The body really turned (many revolutions), so the comparisons above mean something.
  CHECK(wmax * t > 100);
}

TEST_CASE("RigidClusters: free particles follow velocity Verlet bitwise", "[rigid_clusters]") {
  auto make = [] {
    bdem::System<double> s;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k)
          s.add(0.0042 * V3(i + 1, j + 1, k + 1) + 1e-4 * V3(u(rng), u(rng), u(rng)), 0.002, kDensity,
                0.1 * V3(u(rng), u(rng), u(rng)));
    return s;
  };
  bdem::PlaneWalls<double> walls;
  walls.add_box(V3::Zero(), V3(0.021, 0.021, 0.03), 2e4, 0.5);
  bdem::Simulator<PlainConfig> a(make(), {.neighbor = bdem::VerletList<double>(2e-4), .contact = {1e4, 0.5}, .walls = walls});
  auto s = make();
  bdem::RigidClusters<double> rc(s, std::vector<std::int32_t>(s.size(), -1));
  bdem::Simulator<AllFreeConfig> b(std::move(s), {.neighbor = bdem::VerletList<double>(2e-4), .contact = {1e4, 0.5},
                                                  .walls = walls, .integrator = rc});
  a.set_time_step(0.5 * a.critical_time_step());
  b.set_time_step(0.5 * a.critical_time_step());
  a.run(5000);
  b.run(5000);
  CHECK(std::memcmp(a.system().x.data(), b.system().x.data(), a.system().size() * sizeof(V3)) == 0);
  CHECK(std::memcmp(a.system().v.data(), b.system().v.data(), a.system().size() * sizeof(V3)) == 0);
  CHECK(a.walls()[4].force.norm() > 0);  // the particles did reach the floor
}

TEST_CASE("RigidClusters: the affine contraction maps body centres and free particles, leaves velocities and shapes",
          "[rigid_clusters]") {
  // Two bodies of three spheres and two free spheres, far apart (no contacts, no walls, no
  // gravity): after n steps with the contraction at rate c about C, a position moving at the
  // constant velocity v follows x_{n+1} = C + f (x_n + v dt - C), f = 1 - c dt.
  bdem::System<double> s;
  const double r = 0.002;
  const std::vector<V3> at{{0.1, 0, 0}, {0.104, 0.001, 0}, {0.102, 0.004, 0.001},   // body 0
                           {0, 0.2, 0.05}, {0.004, 0.2, 0.05}, {0, 0.204, 0.052},  // body 1
                           {-0.3, 0.1, 0.1}, {0.2, -0.25, 0.3}};                   // free
  for (const V3& x : at) s.add(x, r, kDensity, V3(0.01, -0.02, 0.005));
  const std::vector<std::int32_t> body_of{0, 0, 0, 1, 1, 1, -1, -1};
  bdem::RigidClusters<double> rc(s, body_of);
  const V3 C(0.05, 0.05, -0.1);
  const double rate = 3.0, dt = 1e-4;
  CHECK_THROWS_WITH(rc.set_affine_contraction(std::nan(""), C), Contains("affine contraction rate"));
  rc.set_affine_contraction(rate, C);
  CHECK(rc.affine_contraction_rate() == rate);
  const V3 c0 = rc.body(0).position(), c1 = rc.body(1).position();
  const auto d0 = rc.body(0).body_positions();
  bdem::Simulator<FreeSpaceConfig> sim(std::move(s), {.neighbor = bdem::VerletList<double>(5e-4), .contact = {1e4, 0.5}, .integrator = rc});
  sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);
  const int n = 2000;
  sim.run(n);
  const double f = 1 - rate * dt;
  auto expect = [&](V3 x, const V3& v) {
    for (int k = 0; k < n; ++k) x = C + f * (x + dt * v - C);
    return x;
  };
  const V3 v(0.01, -0.02, 0.005);
  CHECK((sim.integrator().body(0).position() - expect(c0, v)).norm() < 1e-12);
  CHECK((sim.integrator().body(1).position() - expect(c1, v)).norm() < 1e-12);
  CHECK((sim.system().x[6] - expect(at[6], v)).norm() < 1e-12);
  CHECK((sim.system().x[7] - expect(at[7], v)).norm() < 1e-12);
  // the distance between the bodies shrank by about f^n = exp(-rate n dt) (0.55)
  CHECK((sim.integrator().body(0).position() - sim.integrator().body(1).position()).norm() / (c0 - c1).norm() ==
        Approx(std::pow(f, n)).epsilon(1e-9));
  CHECK((sim.integrator().body(0).velocity() - v).norm() < 1e-15);
  CHECK((sim.system().v[7] - v).norm() < 1e-15);
  // the shape is unchanged: members at their body offsets
  for (std::size_t k = 0; k < 3; ++k)
    CHECK((sim.system().x[k] - sim.integrator().body(0).position()).norm() == Approx(d0[k].norm()).epsilon(1e-12));
  // rate 0 switches it off: plain motion again
  sim.integrator().set_affine_contraction(0, C);
  const V3 before = sim.integrator().body(1).position();
  sim.run(10);
  CHECK((sim.integrator().body(1).position() - (before + 10 * dt * v)).norm() < 1e-14);
}

TEST_CASE("RigidClusters: bad membership throws InvalidParameter naming the parameter", "[rigid_clusters]") {
  bdem::System<double> s;
  s.add(V3::Zero(), 0.001, kDensity);
  s.add(V3(0.003, 0, 0), 0.001, kDensity);
  CHECK_THROWS_WITH(bdem::RigidClusters<double>(s, {0}), Contains("body_of"));
  CHECK_THROWS_WITH(bdem::RigidClusters<double>(s, {0, -2}), Contains("body_of[1]"));
  CHECK_THROWS_WITH(bdem::RigidClusters<double>(s, {0, 0}, {.damping_rate = -1}), Contains("damping_rate"));
  s.fix(1);
  CHECK_THROWS_WITH(bdem::RigidClusters<double>(s, {0, 0}), Contains("fixed"));
  CHECK_THROWS_WITH(bdem::body_ids_from_members(2, {{0, 1}, {1}}), Contains("bodies"));
  CHECK(bdem::body_ids_from_members(3, {{2}, {0}}) == std::vector<std::int32_t>{1, -1, 0});
}

// ---------------------------------------------------------------------------------------------
// (b) A stone falling on a floor
// ---------------------------------------------------------------------------------------------

TEST_CASE("RigidClusters: a stone dropped on a floor rests on the face settle_on_plane finds, floor force = weight",
          "[rigid_clusters]") {
  const double r = 0.0025, k = 1e5, e = 0.5, eta = 5.0, g = 9.81;
  const auto stones = make_stones(2, 0.02, r, 77);
  double wall_total = 0;
  for (std::size_t trial = 0; trial < stones.size(); ++trial) {
    const auto& st = stones[trial];
    // Initial pose as settle_on_plane makes it: lowest sphere initial_gap x size above the plane.
    bdem::PlaneSettleParams p;
    p.stiffness = k;
    p.restitution = e;
    p.damping_rate = eta;
    p.gravity = g;
    const auto ref = bdem::settle_on_plane(st.x, st.r, [&] {
      std::vector<double> m;
      for (double ri : st.r) m.push_back(bdem::sphere_mass(ri, kDensity));
      return m;
    }(), p);
    REQUIRE(ref.at_rest);
    REQUIRE(ref.stable_face);
    double lowest = 1e9;
    for (std::size_t q = 0; q < st.x.size(); ++q) lowest = std::min(lowest, st.x[q].z() - st.r[q]);
    const V3 lift(0, 0, p.initial_gap * ref.size - lowest);
    bdem::System<double> s;
    for (std::size_t q = 0; q < st.x.size(); ++q) s.add(st.x[q] + lift, st.r[q], kDensity);
    bdem::RigidClusters<double> rc(s, std::vector<std::int32_t>(s.size(), 0), {.damping_rate = eta});
    const Eigen::Matrix3d R0 = rc.body(0).rotation();
    bdem::PlaneWalls<double> walls;
    walls.add_plane("floor", V3::Zero(), V3::UnitZ(), k, e);
    using Sim = bdem::Simulator<StoneConfig>;
    Sim sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.2 * r), .contact = {k, e}, .walls = walls,
                           .body_force = {V3(0, 0, -g)}, .integrator = rc});
    const int Zw = 24;  // wall contacts assumed per body (checked below)
    const double dt_rigid = sim.integrator().critical_time_step(sim, 0, Zw);
    const double dt = 0.5 * dt_rigid;
    sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);
    const double M = sim.integrator().body(0).mass(), W = M * g;
    const auto t0 = std::chrono::steady_clock::now();
    long quiet = 0;
    std::size_t max_touch = 0;
    bool rest = false;
    while (sim.time() < 3.0) {
      sim.step();
      if (sim.steps() % 10 != 0) continue;
      const auto c = bdem::max_contacts_per_body(sim);
      max_touch = std::max(max_touch, c.max_wall_contacts);
      const double ke = sim.integrator().kinetic_energy(sim.system());
      const double Fz = sim.walls()[0].normal_force();
      if (ke < 1e-9 * W * ref.size && std::abs(Fz - W) < 1e-4 * W && c.max_wall_contacts >= 3) {
        if (++quiet >= 200) {  // 2000 steps
          rest = true;
          break;
        }
      } else {
        quiet = 0;
      }
    }
    const double wall = seconds_since(t0);
    wall_total += wall;
    const auto& sys = sim.system();
    const auto& body = sim.integrator().body(0);
    std::set<std::size_t> touch_sim, touch_ref;
    double max_overlap = 0;
    for (std::size_t q = 0; q < sys.size(); ++q) {
      if (sys.radius[q] - sys.x[q].z() > 0) touch_sim.insert(q);
      if (st.r[q] - ref.positions[q].z() > 0) touch_ref.insert(q);
      max_overlap = std::max(max_overlap, (sys.radius[q] - sys.x[q].z()) / r);
    }
    // The stone's body-frame direction that points down at rest, in the initial frame.
    const V3 down_sim = (body.rotation() * R0.transpose()).transpose() * V3(0, 0, -1);
    const V3 down_ref = ref.rotation.transpose() * V3(0, 0, -1);
    const double angle = std::acos(std::clamp(down_sim.dot(down_ref), -1.0, 1.0));
    std::cout << "[rigid_clusters] stone " << trial << ": " << sys.size() << " spheres, M = " << M << " kg, dt = " << dt
              << " s (rigid bound " << dt_rigid << " s, Simulator per-sphere bound " << sim.critical_time_step()
              << " s), rest " << rest << " at t = " << sim.time() << " s (" << sim.steps() << " steps; settle_on_plane "
              << ref.time << " s), floor force / weight - 1 = " << sim.walls()[0].normal_force() / W - 1
              << ", touching " << touch_sim.size() << " (settle_on_plane " << touch_ref.size() << ", max during run "
              << max_touch << "), down-direction angle to settle_on_plane " << angle << " rad, max overlap/r "
              << max_overlap << ", wall " << wall << " s\n";
    CHECK(rest);
    CHECK(std::abs(sim.walls()[0].normal_force() / W - 1) < 1e-3);
    CHECK(touch_sim.size() >= 3);
    CHECK(touch_sim == touch_ref);  // the same resting face
    CHECK(angle < 1e-3);
    CHECK(max_touch <= std::size_t(Zw));  // the time-step bound's assumption held
    // Static overlap: the weight over the touching spheres, at most all of it on one.
    CHECK(max_overlap > 0);
    CHECK(max_overlap < W / (k * r));
    // Rigid: member distances unchanged.
    for (std::size_t a = 0; a + 1 < sys.size(); a += 3)
      CHECK(std::abs((sys.x[a] - sys.x[a + 1]).norm() - (st.x[a] - st.x[a + 1]).norm()) < 1e-15);
  }
  std::cout << "[rigid_clusters] floor drops: wall " << wall_total << " s\n";
}

// ---------------------------------------------------------------------------------------------
// (c) Sedimentation of stones in a box, (d) threads
// ---------------------------------------------------------------------------------------------

namespace {

struct Sediment {
  bdem::System<double> sys;
  std::vector<std::int32_t> body_of;
  bdem::PlaneWalls<double> walls;
  V3 lo, hi;
  double polytope_volume = 0;  // sum over stones, m^3
  double particle_volume = 0;  // sum over stone spheres, m^3
};

constexpr double kSedR = 0.0025, kSedK = 3e4, kSedE = 0.5;
constexpr int kStones = 6;

/// 6 stones (~40 spheres of radius 2.5 mm each, size 18 mm, reaching at most 16.2 mm from
/// their centre) in a column of slots of diameter D = 2 x 16.2 mm + 1 mm, in a closed box of
/// D x D x 7 D: two of them side by side already fill its floor, so they must stack. Optional
/// random velocities of the stones (rigid: translation and spin), and n_free free spheres above.
Sediment sediment_scene(int n_free, double velocity_jitter) {
  const double size = 0.018, max_reach = 0.9 * size;
  const auto stones = make_stones(kStones, size, kSedR, 4242, max_reach);
  const double D = 2 * max_reach + 0.001;
  Sediment sc;
  sc.lo = V3::Zero();
  sc.hi = V3(D, D, 7 * D);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.1, 0.9), j(-1, 1);
  std::vector<std::vector<bdem::Index>> members;
  for (std::size_t b = 0; b < stones.size(); ++b) {
    const V3 c(0.5 * D, 0.5 * D, D * (double(b) + 0.5));
    const V3 v = velocity_jitter * V3(j(rng), j(rng), j(rng)), w = velocity_jitter / kSedR * 0.1 * V3(j(rng), j(rng), j(rng));
    members.emplace_back();
    for (std::size_t q = 0; q < stones[b].x.size(); ++q) {
      members.back().push_back(sc.sys.add(c + stones[b].x[q], stones[b].r[q], kDensity, v + w.cross(stones[b].x[q])));
      sc.particle_volume += bdem::sphere_volume(stones[b].r[q]);
    }
    sc.polytope_volume += stones[b].polytope_volume;
  }
  for (int f = 0; f < n_free; ++f) sc.sys.add(V3(D * u(rng), D * u(rng), D * (6.1 + 0.8 * u(rng))), kSedR, kDensity);
  sc.body_of = bdem::body_ids_from_members(sc.sys.size(), members);
  sc.walls.add_box(sc.lo, sc.hi, kSedK, kSedE);
  return sc;
}

template <class Config>
struct SedimentRun {
  using Sim = bdem::Simulator<Config>;
  Sim sim;
  static constexpr int Z = 40, Zw = 16;  // contacts per body assumed in the step bound (checked)
  double dt = 0, dt_rigid = 0;
  explicit SedimentRun(Sediment sc, double eta)
      : sim(make(std::move(sc), eta)) {
    dt_rigid = sim.integrator().critical_time_step(sim, Z, Zw);
    dt = 0.5 * dt_rigid;
    sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);
  }
  static Sim make(Sediment sc, double eta) {
    // Particle masses in the dashpots: the absolute damping does the settling, and the step
    // bound is not limited by body-mass dashpots (file comment of rigid_clusters.hpp).
    bdem::RigidClusters<double> rc(sc.sys, sc.body_of, {.damping_rate = eta, .contact_mass = bdem::ContactMass::particle});
    return Sim(std::move(sc.sys), {.neighbor = typename Sim::neighbor_type(0.2 * kSedR), .contact = {kSedK, kSedE},
                                   .walls = sc.walls, .integrator = rc});
  }
};

}  // namespace

TEST_CASE("RigidClusters: stones sedimented in a box come to rest, overlaps bounded, none outside the box",
          "[rigid_clusters]") {
  Sediment sc = sediment_scene(0, 0.0);
  const V3 lo = sc.lo, hi = sc.hi;
  const double Vpoly = sc.polytope_volume, Vpart = sc.particle_volume;
  const double eta = 20.0, g = 9.81;
  SedimentRun<StoneConfig> run(std::move(sc), eta);
  auto& sim = run.sim;
  const auto& rc = sim.integrator();
  REQUIRE(rc.body_count() == kStones);
  double M = 0;
  std::size_t smin = 1000, smax = 0;
  for (std::size_t b = 0; b < rc.body_count(); ++b) {
    M += rc.body(b).mass();
    smin = std::min(smin, rc.body(b).size());
    smax = std::max(smax, rc.body(b).size());
  }
  CHECK(smin >= 30);
  CHECK(smax <= 60);
  const double W = M * g;
  const auto t0 = std::chrono::steady_clock::now();
  bdem::BodyContactCounts worst;
  // Rest: for 10 consecutive checks 100 steps apart, kinetic energy < 1e-9 W L (L the box
  // width) and the floor carrying the whole weight within 1e-4 (frictionless: the side walls
  // push horizontally only). Falls take ~0.4 s (terminal speed g / eta = 0.5 m/s over at most
  // 5 D), then the frictionless stones creep into place; limit 2.5 s.
  const double L = hi.x() - lo.x();
  const std::size_t zmin = sim.walls().find("zmin");
  int quiet = 0;
  while (sim.time() < 2.5 && quiet < 10) {
    sim.run(100);
    const auto c = bdem::max_contacts_per_body(sim);
    worst.max_particle_contacts = std::max(worst.max_particle_contacts, c.max_particle_contacts);
    worst.max_wall_contacts = std::max(worst.max_wall_contacts, c.max_wall_contacts);
    const bool still = rc.kinetic_energy(sim.system()) < 1e-9 * W * L &&
                       std::abs(sim.walls()[zmin].normal_force() / W - 1) < 1e-4;
    quiet = still ? quiet + 1 : 0;
  }
  const double wall = seconds_since(t0);
  const auto& sys = sim.system();
  // Rest: kinetic energy, and the floor carries the whole weight (frictionless: the side walls
  // push horizontally only).
  const double ke = rc.kinetic_energy(sys);
  double vmax = 0;
  for (std::size_t b = 0; b < rc.body_count(); ++b) vmax = std::max(vmax, rc.body(b).velocity().norm());
  const double floor = sim.walls()[zmin].normal_force();
  double max_overlap = 0, top = 0;
  bool inside = true;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    for (std::size_t w = 0; w < sim.walls().size(); ++w) {
      const auto& pl = sim.walls()[w];
      max_overlap = std::max(max_overlap, (sys.radius[i] - pl.normal.dot(sys.x[i] - pl.point)) / sys.radius[i]);
    }
    sim.for_each_contact(bdem::Index(i), [&](bdem::Index j, double d, const V3&) {
      if (rc.body_index(j) != rc.body_index(bdem::Index(i))) max_overlap = std::max(max_overlap, d / sys.radius[i]);
    });
    inside = inside && (sys.x[i].array() > lo.array()).all() && (sys.x[i].array() < hi.array()).all();
    top = std::max(top, sys.x[i].z() + sys.radius[i]);
  }
  // Coordination between stones: pairs of bodies with at least one sphere contact.
  std::set<std::pair<int, int>> pairs;
  std::size_t wall_touching_stones = 0;
  for (std::size_t b = 0; b < rc.body_count(); ++b) {
    bool wt = false;
    for (bdem::Index i : rc.members(b)) {
      sim.for_each_contact(i, [&](bdem::Index j, double, const V3&) {
        const int bj = rc.body_index(j);
        if (bj != int(b)) pairs.insert({std::min(int(b), bj), std::max(int(b), bj)});
      });
      for (std::size_t w = 0; w < sim.walls().size(); ++w) wt = wt || sim.walls().touches(w, sys.x[i], sys.radius[i]);
    }
    wall_touching_stones += wt;
  }
  const double area = (hi.x() - lo.x()) * (hi.y() - lo.y());
  const double bound = W / (kSedK * kSedR);  // the whole weight on one contact, / radius
  std::cout << "[rigid_clusters] sedimentation: " << kStones << " stones of " << smin << "-" << smax << " spheres, M = " << M
            << " kg, dt = " << run.dt << " s (rigid bound " << run.dt_rigid << " s, Simulator per-sphere bound "
            << sim.critical_time_step() << " s), " << sim.steps() << " steps, t = " << sim.time() << " s, wall " << wall
            << " s\n[rigid_clusters]   KE " << ke << " J (= " << ke / (W * L) << " W L; max body speed " << vmax << " m/s), floor force / weight - 1 = "
            << floor / W - 1 << ", max overlap / r " << max_overlap << " (bound W/(k r) = " << bound
            << "), max contacts per body: " << worst.max_particle_contacts << " particle, " << worst.max_wall_contacts
            << " wall (assumed " << run.Z << ", " << run.Zw << ")\n[rigid_clusters]   stone-stone contacts " << pairs.size()
            << ", coordination " << 2.0 * double(pairs.size()) / kStones << ", stones touching a wall " << wall_touching_stones
            << ", packing height " << top << " m, solid fraction (stone polytopes) " << Vpoly / (area * top)
            << ", (spheres) " << Vpart / (area * top) << "\n";
  CHECK(std::isfinite(ke));
  CHECK(quiet >= 10);
  CHECK(ke < 1e-9 * W * L);
  CHECK(std::abs(floor / W - 1) < 1e-3);
  CHECK(inside);
  CHECK(max_overlap > 0);
  CHECK(max_overlap < bound);
  CHECK(worst.max_particle_contacts <= std::size_t(run.Z));
  CHECK(worst.max_wall_contacts <= std::size_t(run.Zw));
  CHECK(pairs.size() >= 3);  // stacked: at least the upper stones rest on others
  CHECK(top < 0.5 * hi.z()); // they did settle down

  // Back to particles: positions as they are, particle masses restored, stone ids kept.
  const auto out = bdem::to_system_bodies(sys, rc);
  CHECK(out.system.size() == sys.size());
  for (std::size_t i = 0; i < sys.size(); i += 17) {
    CHECK(out.system.x[i] == sys.x[i]);
    CHECK(out.system.inv_mass[i] == Approx(1.0 / sys.mass[i]).epsilon(1e-15));
    CHECK(out.body_of[i] == rc.body_of()[i]);
  }
  const auto& fld = out.system.fields.back();
  CHECK(fld.name == "body");
  CHECK(fld.values[sys.size() - 1] == double(kStones - 1));
}

template <class Config>
void check_rigid_threads() {
  auto run = [](int threads) {
    const ScopedThreads t(threads);
    SedimentRun<Config> r(sediment_scene(40, 0.5), 2.0);
    std::size_t touched = 0;  // most particle contacts of a body seen during the run
    double floor = 0;
    for (int k = 0; k < 40; ++k) {
      r.sim.run(100);
      touched = std::max(touched, bdem::max_contacts_per_body(r.sim).max_particle_contacts);
      for (const auto& w : r.sim.walls()) floor = std::max(floor, w.force.norm());
    }
    const auto& rc = r.sim.integrator();
    std::vector<double> bodies;
    for (std::size_t b = 0; b < rc.body_count(); ++b) {
      const auto& B = rc.body(b);
      for (int d = 0; d < 3; ++d) bodies.insert(bodies.end(), {B.position()[d], B.velocity()[d], B.angular_momentum()[d]});
      for (int d = 0; d < 4; ++d) bodies.push_back(B.orientation().coeffs()[d]);
    }
    return std::make_tuple(r.sim.system().x, r.sim.system().v, bodies, touched, bdem::max_threads(), floor);
  };
  const auto [x1, v1, b1, c1, n1, f1] = run(1);
  const auto [x2, v2, b2, c2, n2, f2] = run(2);
  CHECK(n1 == 1);
#if defined(_OPENMP)
  CHECK(n2 == 2);
#endif
  CHECK(x1.size() > 256);  // more than one force block
  CHECK(std::memcmp(x1.data(), x2.data(), x1.size() * sizeof(V3)) == 0);
  CHECK(std::memcmp(v1.data(), v2.data(), v1.size() * sizeof(V3)) == 0);
  CHECK(std::memcmp(b1.data(), b2.data(), b1.size() * sizeof(double)) == 0);
  CHECK(c1 > 0);   // stones were touching other stones or the free spheres
  CHECK(f1 > 0);   // and the walls
}

TEST_CASE("RigidClusters: stones and free spheres at 1 and 2 threads are bitwise identical", "[rigid_clusters][threads]") {
  SECTION("full lists") { check_rigid_threads<StoneConfig>(); }
  SECTION("half lists") { check_rigid_threads<StoneHalfConfig>(); }
}

// ---------------------------------------------------------------------------------------------
// (e) The per-body time-step bound (body_time_step)
// ---------------------------------------------------------------------------------------------

namespace {
struct StoneBodyListConfig : bdem::DefaultConfig<double> {  // gravity, plane walls, no pairs inside a body
  using integrator = bdem::RigidClusters<double>;
  using neighbor = bdem::BodyVerletList<double>;
};
using BodyListSim = bdem::Simulator<StoneBodyListConfig>;

/// Total energy of a rigid-body run: exact kinetic energy of bodies and free particles, contact,
/// wall and gravity energies (no pairs inside a body are listed, so no internal contacts).
double total_energy(BodyListSim& sim) {
  const auto e = sim.energies();
  return sim.integrator().kinetic_energy(sim.system()) + e.contact + e.wall + e.gravity;
}
}  // namespace

TEST_CASE("RigidClusters: at the per-body bound stacked stones with elastic contacts keep their energy",
          "[rigid_clusters]") {
  // The 6 stones of (c) stacked in their column (damped sedimentation for 0.8 s), then elastic
  // contacts (restitution 1, no damping: the hard case, nothing removes an instability), every
  // stone kicked with a random rigid velocity of 2 cm/s, and run for 20,000 steps at exactly the
  // per-body bound (fraction 1) with the contacts within 0.2 r. Energy error of a stable
  // symplectic step: bounded and small; an unstable mode grows exponentially.
  Sediment sc = sediment_scene(0, 0.0);
  const auto walls = sc.walls;
  const auto body_of = sc.body_of;
  bdem::RigidClusters<double> rc0(sc.sys, sc.body_of, {.damping_rate = 20.0, .contact_mass = bdem::ContactMass::particle});
  BodyListSim settle(std::move(sc.sys), {.neighbor = bdem::BodyVerletList<double>(0.2 * kSedR, body_of),
                                         .contact = {kSedK, kSedE}, .walls = walls, .integrator = rc0});
  settle.set_time_step(0.5 * settle.integrator().critical_time_step(settle, 40, 16), bdem::TimeStepCheck::allow_unstable);
  settle.run(std::size_t(0.8 / settle.time_step()));
  REQUIRE(bdem::max_contacts_per_body(settle).max_particle_contacts >= 3);  // stacked: stones touch stones

  // returns the largest |E - E0| / KE0 over the first and over the second half of the run
  auto run = [&](double fraction, std::size_t steps, double& dt_body, double& dt_gersh) -> std::pair<double, double> {
    auto sys = bdem::to_system_bodies(settle.system(), settle.integrator()).system;
    bdem::PlaneWalls<double> ew;
    ew.add_box(V3::Zero(), walls[walls.find("xmax")].point.cwiseMax(walls[walls.find("ymax")].point).cwiseMax(walls[walls.find("zmax")].point),
               kSedK, 1.0);
    bdem::RigidClusters<double> rc(sys, body_of, {.damping_rate = 0.0, .contact_mass = bdem::ContactMass::particle});
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t b = 0; b < rc.body_count(); ++b) {
      auto& body = rc.mutable_body(b);
      body.set_velocity(0.02 * V3(u(rng), u(rng), u(rng)));
      body.set_angular_momentum(body.mass() * kSedR * 0.02 * V3(u(rng), u(rng), u(rng)) * 0.004);
    }
    rc.sync(sys);
    BodyListSim sim(std::move(sys), {.neighbor = bdem::BodyVerletList<double>(0.2 * kSedR, body_of),
                                     .contact = {kSedK, 1.0}, .walls = ew, .integrator = rc});
    dt_body = sim.integrator().body_time_step(sim, 0.2 * kSedR);
    dt_gersh = sim.integrator().critical_time_step(sim, 40, 16);
    sim.set_time_step(fraction * dt_body, bdem::TimeStepCheck::allow_unstable);
    sim.run(1);
    const double e0 = total_energy(sim), ke0 = sim.integrator().kinetic_energy(sim.system());
    double worst[2] = {0, 0};
    const double inf = std::numeric_limits<double>::infinity();
    for (std::size_t n = 0; n < steps / 100; ++n) {
      sim.run(100);
      const double e = total_energy(sim);
      if (!std::isfinite(e)) return {worst[0], inf};
      double& w = worst[2 * n < steps / 100 ? 0 : 1];
      w = std::max(w, std::abs(e - e0) / ke0);
      if (w > 1e3) return {worst[0], inf};
    }
    return {worst[0], worst[1]};
  };
  double dt_body = 0, dt_gersh = 0;
  const auto [e1a, e1b] = run(1.0, 20000, dt_body, dt_gersh);
  double d1 = 0, d2 = 0;
  const auto [e5a, e5b] = run(0.5, 20000, d1, d2);
  const auto [e6a, e6b] = run(6.0, 20000, d1, d2);
  std::cout << "[rigid_clusters] per-body bound " << dt_body << " s (Gershgorin bound with Z = 40, Zw = 16: " << dt_gersh
            << " s); elastic stack, 20000 steps, max |E - E0| / KE0 over the first / second 10000 steps: at the bound "
            << e1a << " / " << e1b << ", at 0.5 x the bound " << e5a << " / " << e5b << ", at 6 x the bound " << e6a << " / "
            << e6b << "\n";
  CHECK(dt_body > 1.5 * dt_gersh);  // sharper than the Gershgorin bound
  // at the bound: the energy error of the step (~ (omega dt)^2, large near the limit) but no growth
  CHECK(e1b < 5.0);
  CHECK(e1b < 3.0 * e1a);  // an unstable mode grows by orders of magnitude in 10000 steps
  // at the fraction the oedometer uses: small, no growth
  CHECK(e5b < 0.2);
  CHECK(e5b < 3.0 * e5a);
  // the test can fail: far above the bound the same run blows up
  CHECK(e6b > 1e3);
}
