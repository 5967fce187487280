// bdem-test-group: scenes
// The sleeper test on rigid stones (scenes/rigid_sleeper.hpp) against a known answer: one rigid
// stone of seven spheres, four on top in a square and three below in an equilateral triangle
// under its centre, none of them above another, on the frictionless floor of a box. Once the
// sleeper touches the four top spheres it presses the stone down on the three below: for a
// rigid body the four top and three bottom wall springs (k_w each) act in series, so the
// sleeper force past the touch is F = K d with K = (4 k_w)(3 k_w) / (7 k_w) = 12/7 k_w, d the
// sleeper's displacement past the touch, and the floor carries F + M g. The dashpots add a
// constant force at the constant speed v: the stone moves at u = 4/7 v (the top springs are
// compressed at v - u, the bottom ones at u, at equal force rates), each wall dashpot has c = 2
// zeta sqrt(k_w M) (the stone's mass M, ContactMass::body), so F_c = 4 c (v - u) = 12/7 c v. Spheres free to move
// alone would slide off each other (the contacts between the layers would be inclined and
// frictionless), so the answer needs the stone to move as one body.
#include <bdem/scenes/rigid_sleeper.hpp>
#include <bdem/scenes/sleeper.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

namespace {

using bdem::scenes::OedometerAssembly;
using bdem::scenes::RigidSleeperParams;
using bdem::scenes::SleeperParams;

constexpr double kR = 0.01, kRho = 2650, kBondStiffness = 1e6;

/// The seven-sphere stone (header comment) centred in an 8 r x 8 r box, resting on the floor.
OedometerAssembly seven_sphere_stone() {
  OedometerAssembly a;
  const double c = 4 * kR;  // box centre in x and y
  for (int i = 0; i < 3; ++i) {
    const double phi = 2 * std::numbers::pi * i / 3;
    a.system.add(bdem::Vec3<double>(c + 1.2 * kR * std::cos(phi), c + 1.2 * kR * std::sin(phi), kR), kR, kRho);
  }
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) a.system.add(bdem::Vec3<double>(c + (2 * i - 1) * kR, c + (2 * j - 1) * kR, 3 * kR), kR, kRho);
  a.stone_of.assign(a.system.size(), 0);
  a.cluster.assign(a.system.size(), -1);
  a.stone_volume = {7 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR};
  a.length = a.width = 8 * kR;
  a.lid = a.box_height = 4 * kR;
  a.mean_radius = kR;
  a.mean_bond_stiffness = kBondStiffness;
  for (std::size_t i = 0; i < a.system.size(); ++i) a.total_mass += double(a.system.mass[i]);
  return a;
}

SleeperParams seven_sphere_params() {
  SleeperParams p;
  p.sleeper_length_ratio = 0.75;  // 6 r long: over the whole stone
  p.strain_rate = 0.1;            // 1/s: 4e-3 m/s, the stone's vertical mode (13 ms) 40 times over the run
  p.max_strain = 0.05;            // 2e-3 m = 0.2 r
  p.sample_every = 10;
  p.bed.rest_check_every = 20;   // the rest checks of the settling: 20 steps apart (the time step is ~1e-4 s here)
  p.settle_time = 1;              // s
  return p;
}

}  // namespace

TEST_CASE("rigid sleeper: a rigid stone of seven spheres carries the sleeper on its top and bottom springs in series",
          "[sleeper][rigid]") {
  const auto a = seven_sphere_stone();
  const SleeperParams p = seven_sphere_params();
  const double kw = p.wall_stiffness_factor * kBondStiffness, K = 12.0 / 7.0 * kw, g = p.bed.gravity;
  const double v = p.strain_rate * a.lid, Fc = 12.0 / 7.0 * 2 * p.bed.stone.rock.damping_ratio * std::sqrt(kw * a.total_mass) * v;
  for (double mu : {0.0, 0.5}) {
    INFO("friction " << mu);
    RigidSleeperParams q;
    q.friction = mu;  // one stone: no contact between stones, so friction must change nothing
    const auto r = bdem::scenes::run_rigid_sleeper(p, q, a);
    const auto& res = r.sleeper;
    REQUIRE(res.stopped_by == "max_strain");
    REQUIRE(res.settled);
    CHECK(res.h0 == 4 * kR);
    CHECK(res.sleeper_length == Approx(6 * kR));
    // the sleeper starts 1e-6 r above the top of the settled stone: the stone sank by M g / (3 k_w)
    CHECK(res.sleeper_start == Approx(4 * kR - a.total_mass * g / (3 * kw) + 1e-6 * kR).epsilon(1e-6));
    const double area = res.sleeper_length * res.sleeper_width, floor_area = a.box_length() * a.width;
    const auto& s = res.samples.back();
    const double d = s.displacement - (res.sleeper_start - res.top_after_settling);  // past the touch
    REQUIRE(d > 0.19 * kR);
    CHECK(s.stress * area == Approx(K * d + Fc).epsilon(1e-4));  // Fc: 0.2 % of it
    CHECK(s.floor_stress * floor_area == Approx(K * d + Fc + a.total_mass * g).epsilon(1e-4));
    // the largest contact force on one particle: a bottom sphere's, (F + M g) / 3 (a top one carries F / 4)
    CHECK(r.max_particle_force_overall == Approx((K * d + Fc + a.total_mass * g) / 3).epsilon(1e-4));
    // the linear rise throughout: the stress at half the displacement is half
    for (const auto& t : res.samples) {
      const double dt = t.displacement - (res.sleeper_start - res.top_after_settling);
      if (dt > 0.05 * kR) CHECK(t.stress * area == Approx(K * dt + Fc).epsilon(1e-3));
    }
    CHECK(res.kinetic_to_work_max < 1e-3);  // quasi-static
  }
}

TEST_CASE("rigid sleeper: bad parameters are refused with their name", "[sleeper][rigid]") {
  const auto a = seven_sphere_stone();
  SleeperParams p = seven_sphere_params();
  RigidSleeperParams q;
  q.friction = -0.1;
  CHECK_THROWS_WITH(bdem::scenes::run_rigid_sleeper(p, q, a), Catch::Contains("friction"));
  q.friction = 0.5;
  q.tangential_stiffness_ratio = 0;
  CHECK_THROWS_WITH(bdem::scenes::run_rigid_sleeper(p, q, a), Catch::Contains("tangential_stiffness_ratio"));
  q = {};
  auto b = a;
  b.stone_of.pop_back();
  CHECK_THROWS_WITH(bdem::scenes::run_rigid_sleeper(p, q, b), Catch::Contains("stone ids"));
  b = a;
  b.mean_bond_stiffness = 0;
  CHECK_THROWS_WITH(bdem::scenes::run_rigid_sleeper(p, q, b), Catch::Contains("bond stiffness"));
  p.strain_rate = -1;
  CHECK_THROWS_WITH(bdem::scenes::run_rigid_sleeper(p, q, a), Catch::Contains("strain_rate"));
}

namespace {

/// The seven-sphere stone with every pair bonded (stress free, stiffness k_b = 100 k_w, damping
/// ratio 0.2, unbreakable).
OedometerAssembly bonded_seven_sphere_stone(double kb) {
  OedometerAssembly a = seven_sphere_stone();
  const double m = a.system.mass[0];
  for (bdem::Index i = 0; i < a.system.size(); ++i)
    for (bdem::Index j = i + 1; j < a.system.size(); ++j)
      a.bonds.add(i, j, kb, 2 * 0.2 * std::sqrt(kb * m / 2), 1e12, 1e12, false, 0);
  bdem::scenes::detail::set_bond_rest_lengths(a.bonds, a.system, 0.0);
  return a;
}

}  // namespace

TEST_CASE("sleeper: the bonded seven-sphere stone nearly gives the rigid answer, and friction between stones changes nothing on one stone",
          "[sleeper][friction]") {
  SleeperParams p = seven_sphere_params();
  const double kw = p.wall_stiffness_factor * kBondStiffness, K = 12.0 / 7.0 * kw;
  const auto a = bonded_seven_sphere_stone(100 * kw);
  const bdem::scenes::SleeperResult plain = bdem::scenes::run_sleeper(p, a);
  REQUIRE(plain.stopped_by == "max_strain");
  const auto& s = plain.samples.back();
  const double d = s.displacement - (plain.sleeper_start - plain.top_after_settling);
  const double area = plain.sleeper_length * plain.sleeper_width;
  INFO("bonded stone: F " << s.stress * area << " N at " << d << " m past the touch; the rigid stone's spring part " << K * d << " N");
  REQUIRE(d > 0.19 * kR);
  // the rigid stone's 12/7 k_w d (its dashpot part is 0.2 % of it), less the stone's own
  // compliance: bonds 100 x stiffer than the walls take off about a per cent
  CHECK(s.stress * area < K * d * 1.003);
  CHECK(s.stress * area > K * d * 0.95);
  CHECK(plain.broken_total == 0);
  p.bed.bonded_friction = 0.5;
  CHECK_THROWS_WITH(bdem::scenes::run_sleeper(p, a), Catch::Contains("BondedFrictionSim"));
  const bdem::scenes::SleeperResult fr = bdem::scenes::run_sleeper_friction(p, a);
  REQUIRE(fr.samples.size() == plain.samples.size());
  CHECK(fr.time_step == plain.time_step);
  for (std::size_t k = 0; k < fr.samples.size(); ++k) {
    CHECK(fr.samples[k].stress == plain.samples[k].stress);
    CHECK(fr.samples[k].floor_stress == plain.samples[k].floor_stress);
  }
  p.bed.bonded_friction = 0;
  CHECK_THROWS_WITH(bdem::scenes::run_sleeper_friction(p, a), Catch::Contains("bonded_friction > 0"));
  p.bed.bonded_friction = 11;
  CHECK_THROWS_WITH(bdem::scenes::run_sleeper_friction(p, a), Catch::Contains("bonded_friction"));
  p.bed.bonded_friction = 0.5;
  p.bed.bonded_tangential_stiffness_ratio = 0;
  CHECK_THROWS_WITH(bdem::scenes::run_sleeper_friction(p, a), Catch::Contains("bonded_tangential_stiffness_ratio"));
}
