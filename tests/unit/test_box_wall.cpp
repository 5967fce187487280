// Solid box walls (PlaneWalls::add_solid_box, the sleeper of scenes/sleeper.hpp): contact
// geometry against a face, an edge and a corner and from inside (hand-computed), a sphere
// resting on a box under gravity (overlap m g / k), the skin skipping of the Simulator with
// boxes in the scene (bit for bit the brute-force search, which tests every wall), a checkpoint
// round trip, and bad input.
#include <bdem/bdem.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/simulator/simulator.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

namespace {
using Vec = bdem::Vec3<double>;
constexpr double kRho = 2650.0;
}  // namespace

TEST_CASE("A box wall's contact: face, edge, corner and a centre inside", "[walls][box]") {
  bdem::PlaneWalls<double> w;
  const std::size_t b = w.add_solid_box("sleeper", Vec(0, 0, 0), Vec(1, 2, 3), Vec(0, 0, -1), 1e6, 0.5);
  const double r = 0.5;
  // above the top face (z = 3) by 0.3: overlap 0.2, normal +z
  CHECK(w.overlap(b, Vec(0.2, -1.0, 3.3), r) == Approx(0.2));
  CHECK(w.contact_normal(b, Vec(0.2, -1.0, 3.3)) == Vec(0, 0, 1));
  CHECK(w.touches(b, Vec(0.2, -1.0, 3.3), r));
  CHECK_FALSE(w.touches(b, Vec(0.2, -1.0, 3.6), r));
  // beside the edge x = 1, y = 2 (along z): distance sqrt(0.2^2 + 0.2^2)
  {
    const Vec x(1.2, 2.2, 0.0);
    CHECK(w.overlap(b, x, r) == Approx(r - std::sqrt(0.08)));
    CHECK(w.contact_normal(b, x).isApprox(Vec(1, 1, 0).normalized()));
  }
  // off the corner (1, 2, 3) by (0.1, 0.2, 0.2): distance 0.3
  {
    const Vec x(1.1, 2.2, 3.2);
    CHECK(w.overlap(b, x, r) == Approx(0.2));
    CHECK(w.contact_normal(b, x).isApprox(Vec(0.1, 0.2, 0.2) / 0.3));
    CHECK(w.clearance(b, x, r) == Approx(-0.2));
  }
  // a centre inside, nearest face x = -1 at depth 0.1: pushed out along -x with overlap r + 0.1
  {
    const Vec x(-0.9, 0.5, 1.0);
    CHECK(w.overlap(b, x, r) == Approx(0.6));
    CHECK(w.contact_normal(b, x) == Vec(-1, 0, 0));
    const Vec f = w.force_on(b, x, r, Vec::Zero(), 1.0);
    CHECK(f.x() == Approx(-1e6 * 0.6));
    CHECK(f.y() == 0.0);
    CHECK(f.z() == 0.0);
  }
  // far away: no force, clearance = distance - r
  CHECK(w.force_on(b, Vec(5, 0, 0), r, Vec::Zero(), 1.0) == Vec::Zero());
  CHECK(w.clearance(b, Vec(5, 0, 0), r) == Approx(3.5));
  // a dashpot acts along the contact normal only: a sphere sliding along the top face at 1 m/s
  // (the box still) gets no tangential force
  {
    const Vec f = w.force_on(b, Vec(0, 0, 3.4), r, Vec(1, 0, 0), 1.0);
    CHECK(f.x() == 0.0);
    CHECK(f.z() == Approx(1e6 * 0.1));
  }
  // the reported push is along the given normal (a sleeper pressing down: -z)
  w[b].force = Vec(0, 0, 123.0);
  CHECK(w[b].normal_force() == Approx(123.0));
}

TEST_CASE("A box wall rejects bad extents and normals", "[walls][box]") {
  bdem::PlaneWalls<double> w;
  CHECK_THROWS_WITH(w.add_solid_box("s", Vec(0, 0, 0), Vec(1, -1, 1), Vec(0, 0, -1), 1e6, 0.5),
                    Catch::Matchers::Contains("half extent") && Catch::Matchers::Contains("> 0"));
  CHECK_THROWS_WITH(w.add_solid_box("s", Vec(0, 0, 0), Vec(1, 0, 1), Vec(0, 0, -1), 1e6, 0.5), Catch::Matchers::Contains("half extent"));
  CHECK_THROWS_WITH(w.add_solid_box("s", Vec(0, 0, 0), Vec(1, 1, 1), Vec(0, 0, 0), 1e6, 0.5), Catch::Matchers::Contains("normal"));
  CHECK(w.size() == 0);
}

TEST_CASE("A sphere comes to rest on a box wall at the overlap m g / k", "[walls][box]") {
  // a sphere dropped onto the top face of a still box, with gravity and the box's own dashpot
  // (restitution 0.3): at rest the spring carries the weight, delta = m g / k
  struct Cfg : bdem::DefaultConfig<double> {
    using neighbor = bdem::BruteForce<double>;
  };
  const double r = 5e-3, k = 1e5, g = 9.81;
  bdem::System<double> s;
  s.add(Vec(0.01, 0.0, 0.02 + r + 1e-3), r, kRho);
  const double m = 1.0 / s.inv_mass[0];
  bdem::PlaneWalls<double> walls;
  walls.add_solid_box("block", Vec(0, 0, 0.01), Vec(0.05, 0.05, 0.01), Vec(0, 0, 1), k, 0.3);  // reports the push down on its top
  bdem::Gravity<double> grav;
  grav.g = Vec(0, 0, -g);
  bdem::Simulator<Cfg> sim(s, {.neighbor = bdem::BruteForce<double>(), .contact = {k, 0.3}, .walls = walls, .body_force = grav});
  sim.set_time_step(0.05 * std::sqrt(m / k));
  for (int i = 0; i < 200000; ++i) sim.step();
  const double delta = r - (sim.system().x[0].z() - 0.02);
  CHECK(delta == Approx(m * g / k).epsilon(1e-3));
  CHECK(sim.walls()[0].normal_force() == Approx(m * g).epsilon(1e-3));
  CHECK(sim.system().x[0].x() == Approx(0.01).margin(1e-12));  // a face pushes along its normal only
}

TEST_CASE("Box walls are skipped by the skin test only out of everyone's reach, bit for bit", "[walls][box][spatial_order]") {
  // A dilute gas of 64 spheres in a closed box with gravity around a still solid block in its
  // middle and a moving box pressed down from above (a sleeper): with a Verlet list each particle
  // tests only the walls of its mask (the clearance from a box is the distance to its nearest
  // point); the brute-force search tests every wall for every particle. Forces on the particles
  // and wall reactions must agree exactly, and both boxes must be hit.
  struct VerletGas : bdem::DefaultConfig<double> {
    using neighbor = bdem::HalfVerletList<double>;
  };
  struct BruteGas : bdem::DefaultConfig<double> {
    using neighbor = bdem::BruteForce<double>;
  };
  const double r = 1e-3, skin = 0.2e-3, dt = 1e-6, L = 21e-3;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> vel(-0.3, 0.3);
  bdem::System<double> s;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c)
        s.add(Vec(1.6e-3 + 5.9e-3 * a, 1.6e-3 + 5.9e-3 * b, 1.6e-3 + 5.9e-3 * c), r, kRho, Vec(vel(rng), vel(rng), vel(rng)));
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec(0, 0, 0), Vec(L, L, L), 1e6, 0.8);
  // the block: centre of the box, half 2.25 mm (the nearest start positions are 1.13 mm from its corners)
  const std::size_t block = walls.add_solid_box("block", Vec(0.5 * L, 0.5 * L, 0.5 * L), Vec(2.25e-3, 2.25e-3, 2.25e-3), Vec(0, 0, 1), 1e6, 0.8);
  const std::size_t sleeper =
      walls.add_solid_box("sleeper", Vec(0.5 * L, 0.5 * L, L + 2e-3), Vec(4e-3, 0.6 * L, 2e-3), Vec(0, 0, -1), 1e6, 0.8, Vec(0, 0, -1.0));
  const std::size_t far = walls.add_solid_box("far", Vec(0, 0, 1.0), Vec(1e-3, 1e-3, 1e-3), Vec(0, 0, -1), 1e6, 0.8);
  bdem::Simulator<VerletGas> a(s, {.neighbor = bdem::HalfVerletList<double>(skin), .contact = {1e6, 0.8}, .walls = walls});
  bdem::Simulator<BruteGas> b(s, {.neighbor = bdem::BruteForce<double>(), .contact = {1e6, 0.8}, .walls = walls});
  a.set_time_step(dt);
  b.set_time_step(dt);
  std::vector<int> wall_hits(walls.size(), 0);
  for (int k = 1; k <= 12000; ++k) {
    a.step();
    b.step();
    for (std::size_t i = 0; i < s.size(); ++i) {
      INFO("step " << k << ", particle " << i);
      REQUIRE(a.system().f[i] == b.system().f[i]);
      REQUIRE(a.system().x[i] == b.system().x[i]);
    }
    for (std::size_t w = 0; w < walls.size(); ++w) {
      INFO("step " << k << ", wall " << a.walls()[w].name);
      REQUIRE(a.walls()[w].force == b.walls()[w].force);
      if (a.walls()[w].force != Vec::Zero()) ++wall_hits[w];
    }
  }
  CHECK(wall_hits[block] > 0);
  CHECK(wall_hits[sleeper] > 0);
  CHECK(wall_hits[far] == 0);
  CHECK(a.neighbor().rebuilds() > 5);
  // no particle ended inside a box, and no two touched (the two searches would sum pairs in other orders)
  for (std::size_t i = 0; i < s.size(); ++i) {
    CHECK(a.walls().overlap(block, a.system().x[i], 0.0) < 0.5 * r);
    for (std::size_t j = i + 1; j < s.size(); ++j) REQUIRE((a.system().x[i] - a.system().x[j]).norm() > 2 * r);
  }
}

TEST_CASE("Box walls survive a checkpoint round trip", "[walls][box][checkpoint]") {
  struct Cfg : bdem::DefaultConfig<double> {
    using neighbor = bdem::BruteForce<double>;
  };
  bdem::System<double> s;
  s.add(Vec(0, 0, 0.028), 5e-3, kRho, Vec(0, 0, 0.1));  // 2 mm below the sleeper, closing at 0.3 m/s
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec(0, 0, 0), Vec(0, 0, 1), 1e6, 0.5);
  walls.add_solid_box("sleeper", Vec(0, 0, 0.04), Vec(0.01, 0.02, 0.005), Vec(0, 0, -1), 2e6, 0.4, Vec(0, 0, -0.2));
  bdem::Simulator<Cfg> a(s, {.neighbor = bdem::BruteForce<double>(), .contact = {1e6, 0.5}, .walls = walls});
  a.set_time_step(1e-6);
  for (int i = 0; i < 1000; ++i) a.step();
  const auto file = std::filesystem::temp_directory_path() / "bdem_box_wall_checkpoint.bin";
  bdem::io::save_checkpoint(file, a);
  bdem::Simulator<Cfg> b(bdem::System<double>{}, {.neighbor = bdem::BruteForce<double>(), .contact = {1.0, 1.0}});
  bdem::io::load_checkpoint(file, b);
  std::filesystem::remove(file);
  REQUIRE(b.walls().size() == 2);
  CHECK_FALSE(b.walls()[0].solid_box);
  CHECK(b.walls()[1].solid_box);
  CHECK(b.walls()[1].half_extent == Vec(0.01, 0.02, 0.005));
  CHECK(b.walls()[1].point == a.walls()[1].point);
  for (int i = 0; i < 20000; ++i) {
    a.step();
    b.step();
  }
  CHECK(a.system().x[0] == b.system().x[0]);
  CHECK(a.walls()[1].force == b.walls()[1].force);
  CHECK(b.system().v[0].z() < -0.2);  // it met the sleeper after the restart and was knocked down
}
