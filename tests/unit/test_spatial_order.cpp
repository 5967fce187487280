// bdem-test-group: solids
// Spatial order of a bonded body (generate/spatial_order.hpp) and the bond and wall phases that
// depend on data layout: the Morton permutation, the particle and bond remapping (the same body
// under new indices), the two-lane bond kernel against the scalar formula bit for bit, and the
// skipping of walls out of reach (a wall that comes into reach is felt at once).
#include <bdem/bdem.hpp>
#include <bdem/bond/bond_store.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/generate/spatial_order.hpp>
#include <bdem/simulator/simulator.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;
using bdem::Index;
constexpr double kRho = 2650.0;

struct BondedConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::HalfVerletList<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::ThresholdFailure<double>;
};
using BondedSim = bdem::Simulator<BondedConfig>;

/// A jittered cubic lattice of n^3 spheres (spacing 2 mm, radii 1.0-1.1 mm, so neighbours
/// overlap), in random order, with random velocities.
bdem::System<double> random_lattice(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jit(-0.05e-3, 0.05e-3), rad(1.0e-3, 1.1e-3), vel(-0.01, 0.01);
  std::vector<Vec> x;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) x.emplace_back(2e-3 * a + jit(rng), 2e-3 * b + jit(rng), 2e-3 * c + jit(rng));
  std::shuffle(x.begin(), x.end(), rng);
  bdem::System<double> s;
  for (const Vec& p : x) s.add(p, rad(rng), kRho, Vec(vel(rng), vel(rng), vel(rng)));
  return s;
}

/// Bonds of the overlapping pairs, every property a function of the pair's ids, so that the
/// same body under another order gets the same bonds.
bdem::BondStore<double> bond_all(const bdem::System<double>& s) {
  bdem::BondStore<double> B;
  for (const auto& [i, j] : bdem::overlapping_pairs(s)) {
    const double key = double((s.id[i] * 7919u + s.id[j] * 104729u) % 1000u) / 1000.0;
    B.add(i, j, 1e6 * (1 + key), 0.5 * key, 2 * (1 + key), 8 * (1 + key), s.id[i] % 3 != 0, std::int32_t(s.id[i] % 5));
    B.rest_length.push_back((s.x[i] - s.x[j]).norm() * (1 + 0.01 * key));
  }
  return B;
}

using BondKey = std::tuple<Index, Index, double, double, double, double, int, int, double>;

/// The bonds as a set keyed by the ids of their ends.
std::vector<BondKey> bond_set(const bdem::System<double>& s, const bdem::BondStore<double>& B) {
  std::vector<BondKey> out;
  for (std::size_t b = 0; b < B.size(); ++b) {
    const Index a = s.id[B.i[b]], c = s.id[B.j[b]];
    out.emplace_back(std::min(a, c), std::max(a, c), B.stiffness[b], B.damping[b], B.tensile_strength[b],
                     B.compressive_strength[b], int(B.breakable[b]), int(B.group[b]), B.rest_length[b]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("morton_order is a permutation that makes bonded neighbours close in memory", "[spatial_order]") {
  std::mt19937_64 rng(3);
  const bdem::System<double> s = random_lattice(10, rng);
  const std::vector<Index> perm = bdem::morton_order(s);
  REQUIRE(perm.size() == s.size());
  std::vector<Index> sorted = perm;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) REQUIRE(sorted[k] == Index(k));

  // index distance of the bond ends: random order ~ n/3, Morton order a small multiple of n^(2/3)
  bdem::System<double> t = s;
  bdem::permute_particles(t, perm);
  auto median_gap = [](const bdem::System<double>& sys) {
    std::vector<long> gap;
    for (const auto& [i, j] : bdem::overlapping_pairs(sys)) gap.push_back(long(j) - long(i));
    std::nth_element(gap.begin(), gap.begin() + long(gap.size() / 2), gap.end());
    return gap[gap.size() / 2];
  };
  const long before = median_gap(s), after = median_gap(t);
  INFO("median |i - j| of overlapping pairs: " << before << " in the random order, " << after << " in Morton order");
  CHECK(before > 150);
  CHECK(after < 40);

  SECTION("bad input") {
    CHECK_THROWS_AS(bdem::morton_order(s, -1.0), bdem::InvalidParameter);
    bdem::System<double> u = s;
    CHECK_THROWS_AS(bdem::permute_particles(u, std::vector<Index>(s.size(), 0)), bdem::InvalidParameter);
    CHECK_THROWS_AS(bdem::permute_particles(u, std::vector<Index>(3, 0)), bdem::InvalidParameter);
  }
}

TEST_CASE("permute_particles and BondStore::remap_particles give the same body under new indices", "[spatial_order]") {
  std::mt19937_64 rng(5);
  const bdem::System<double> s = random_lattice(6, rng);
  const bdem::BondStore<double> B = bond_all(s);
  REQUIRE(B.size() > 300);
  const std::vector<Index> perm = bdem::morton_order(s);
  bdem::System<double> t = s;
  bdem::permute_particles(t, perm);
  bdem::BondStore<double> C = B;
  const std::vector<std::size_t> old_of_new = C.remap_particles(bdem::inverse_permutation(perm));

  for (std::size_t k = 0; k < t.size(); ++k) {
    const Index o = perm[k];
    REQUIRE(t.id[k] == s.id[o]);
    REQUIRE(t.x[k] == s.x[o]);
    REQUIRE(t.v[k] == s.v[o]);
    REQUIRE(t.radius[k] == s.radius[o]);
    REQUIRE(t.mass[k] == s.mass[o]);
  }
  CHECK(bond_set(t, C) == bond_set(s, B));
  for (std::size_t b = 0; b < C.size(); ++b) {
    REQUIRE(C.i[b] < C.j[b]);
    if (b > 0) REQUIRE(std::pair(C.i[b - 1], C.j[b - 1]) < std::pair(C.i[b], C.j[b]));
    REQUIRE(C.stiffness[b] == B.stiffness[old_of_new[b]]);
  }
  CHECK_THROWS_AS(C.remap_particles(std::vector<Index>(3, 0)), bdem::InvalidParameter);
}

TEST_CASE("The bond kernel gives the scalar formula's bits, and a reordered body the same forces", "[spatial_order][bonds]") {
  std::mt19937_64 rng(7);
  bdem::System<double> s = random_lattice(5, rng);
  bdem::BondStore<double> B = bond_all(s);
  const bool rest = GENERATE(true, false);  // rest lengths, or the touching distance r_i + r_j
  if (!rest) B.rest_length.clear();
  if (B.size() % 2 == 0) B.kill(B.size() - 1);  // an odd count (the scalar tail) and a broken bond
  B.kill(3);
  REQUIRE(B.size() % 2 == 1);
  const bdem::System<double> s0 = s;
  const bdem::BondStore<double> B0 = B;
  BondedSim sim(s, {.neighbor = bdem::HalfVerletList<double>(0.2e-3), .contact = {1e6, 0.5}, .bonds = B});

  // the bond force as the Simulator's scalar code writes it (Eigen expressions)
  std::size_t flagged = 0;
  for (std::size_t b = 0; b < B0.size(); ++b) {
    const Vec& f = sim.bond_force(b);
    if (!B0.alive[b]) {
      REQUIRE(f == Vec::Zero());
      continue;
    }
    const Index i = B0.i[b], j = B0.j[b];
    const Vec d = s0.x[i] - s0.x[j];
    const double dist = d.norm();
    const Vec nrm = dist > 0 ? Vec(d / dist) : Vec(0, 0, 1);
    const double ref = rest ? B0.rest_length[b] : s0.radius[i] + s0.radius[j];
    const double spring = B0.stiffness[b] * (ref - dist);
    const double rate = -(s0.v[i] - s0.v[j]).dot(nrm);
    const Vec expect = (spring + B0.damping[b] * rate) * nrm;
    INFO("bond " << b << (rest ? " (rest lengths)" : " (touching distance)"));
    REQUIRE(f.x() == expect.x());
    REQUIRE(f.y() == expect.y());
    REQUIRE(f.z() == expect.z());
    flagged += B0.breakable[b] && std::abs(spring) > (spring > 0 ? B0.compressive_strength[b] : B0.tensile_strength[b]);
  }
  INFO("bonds over their strength in the first force computation: " << flagged);
  CHECK(flagged > 0);  // the break test runs on this body (rest lengths up to 1 % above the distance; overlaps)
  CHECK(sim.break_log().size() == flagged);

  // the same body in Morton order: the same force on every particle (by id), up to the order of
  // the sums
  const std::vector<Index> perm = bdem::morton_order(s0);
  bdem::System<double> t = s0;
  bdem::permute_particles(t, perm);
  bdem::BondStore<double> C = B0;
  C.remap_particles(bdem::inverse_permutation(perm));
  BondedSim sim2(t, {.neighbor = bdem::HalfVerletList<double>(0.2e-3), .contact = {1e6, 0.5}, .bonds = C});
  double fmax = 0;
  for (const Vec& f : sim.system().f) fmax = std::max(fmax, f.norm());
  REQUIRE(fmax > 0);
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Vec& a = sim2.system().f[k];
    const Vec& b = sim.system().f[perm[k]];
    REQUIRE((a - b).norm() <= 1e-12 * fmax);
  }
  CHECK(sim2.break_log().size() == sim.break_log().size());
}

TEST_CASE("A wall out of reach is skipped only while no particle can touch it", "[spatial_order][walls]") {
  struct FreeConfig : bdem::DefaultConfig<double> {
    using neighbor = bdem::HalfVerletList<double>;
    using body_force = bdem::NoBodyForce<double>;
  };
  const double r = 1e-3, skin = 0.2e-3, v = 2.0, dt = 1e-6;
  bdem::System<double> s;
  s.add(Vec(0, 0, 0), r, kRho, Vec(v, 0, 0));  // flies towards the plane x = X at 2 m/s
  s.add(Vec(0, 5e-3, 0), r, kRho);
  bdem::PlaneWalls<double> walls;
  const double X = 0.05;  // 25 skins away at the start: skipped, then in reach after rebuilds
  walls.add_plane("far", Vec(X, 0, 0), Vec(-1, 0, 0), 1e6, 1.0);
  walls.add_plane("parked", Vec(0, 1.0, 0), Vec(0, -1, 0), 1e6, 1.0);
  bdem::Simulator<FreeConfig> sim(s, {.neighbor = bdem::HalfVerletList<double>(skin), .contact = {1e6, 1.0}, .walls = walls});
  sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);

  SECTION("a particle flying at a still wall feels it in the first step it overlaps") {
    std::size_t first_touch = 0;
    for (std::size_t k = 1; k <= 30000 && first_touch == 0; ++k) {
      sim.step();
      const double overlap = r - (X - sim.system().x[0].x());
      const bool touching = sim.walls()[0].force.x() != 0;
      INFO("step " << k << ", overlap " << overlap << " m");
      REQUIRE(touching == sim.walls().touches(0, sim.system().x[0], r));
      if (touching) first_touch = k;
    }
    CHECK(first_touch > 20000);  // (X - r) / v / dt = 24,500 steps
    CHECK(sim.neighbor().rebuilds() > 10);
  }
  SECTION("a wall moved by the scene onto a particle acts in the next step") {
    sim.step();
    CHECK(sim.walls()[1].force == Vec::Zero());
    sim.walls()[1].point = Vec(0, 5e-3 + 0.9 * r, 0);  // onto particle 1, between two rebuilds
    const auto rebuilds = sim.neighbor().rebuilds();
    sim.step();
    CHECK(sim.neighbor().rebuilds() == rebuilds);
    CHECK(sim.walls()[1].force.y() > 0);
    CHECK(sim.system().f[1].y() < 0);
  }
}

TEST_CASE("The per-particle wall masks give the forces of testing every wall, bit for bit", "[spatial_order][walls]") {
  // A dilute gas of 64 spheres (no two touch within the run) in a closed box with gravity: six
  // still walls, the lid moving down, and a side wall moved by the scene between two rebuilds.
  // With a Verlet list each particle tests only the walls of its mask (simulator.hpp, "walls
  // out of reach"); the brute-force search has no reference positions, so every wall is tested
  // for every particle. Forces on the particles and wall reactions must agree exactly.
  struct VerletGas : bdem::DefaultConfig<double> {
    using neighbor = bdem::HalfVerletList<double>;
  };
  struct BruteGas : bdem::DefaultConfig<double> {
    using neighbor = bdem::BruteForce<double>;
  };
  const double r = 1e-3, skin = 0.2e-3, dt = 1e-6, L = 21e-3;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> vel(-0.3, 0.3);
  bdem::System<double> s;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c)
        s.add(Vec(1.6e-3 + 5.9e-3 * a, 1.6e-3 + 5.9e-3 * b, 1.6e-3 + 5.9e-3 * c), r, kRho, Vec(vel(rng), vel(rng), vel(rng)));
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec(0, 0, 0), Vec(0, 0, 1), 1e6, 0.8);
  walls.add_plane("x-", Vec(0, 0, 0), Vec(1, 0, 0), 1e6, 0.8);
  walls.add_plane("x+", Vec(L, 0, 0), Vec(-1, 0, 0), 1e6, 0.8);
  walls.add_plane("y-", Vec(0, 0, 0), Vec(0, 1, 0), 1e6, 0.8);
  walls.add_plane("y+", Vec(0, L, 0), Vec(0, -1, 0), 1e6, 0.8);
  walls.add_plane("lid", Vec(0, 0, L), Vec(0, 0, -1), 1e6, 0.8, Vec(0, 0, -0.3));
  walls.add_plane("far", Vec(0, 0, 1.0), Vec(0, 0, -1), 1e6, 0.8);  // out of everyone's reach
  bdem::Simulator<VerletGas> a(s, {.neighbor = bdem::HalfVerletList<double>(skin), .contact = {1e6, 0.8}, .walls = walls});
  bdem::Simulator<BruteGas> b(s, {.neighbor = bdem::BruteForce<double>(), .contact = {1e6, 0.8}, .walls = walls});
  a.set_time_step(dt);
  b.set_time_step(dt);
  std::vector<int> wall_hits(walls.size(), 0);
  for (int k = 1; k <= 4000; ++k) {
    if (k == 300) {  // the scene pushes x+ inwards by 0.5 mm at once (to 0.1-0.2 mm of the nearest spheres)
      a.walls()[2].point.x() -= 0.5e-3;
      b.walls()[2].point.x() -= 0.5e-3;
    }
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
  // the test means something: the floor (gravity), the lid, the pushed wall and some side
  // walls were touched, the far wall never, and the Verlet list was rebuilt many times
  CHECK(wall_hits[0] > 0);
  CHECK(wall_hits[2] > 0);
  CHECK(wall_hits[5] > 0);
  CHECK(wall_hits[6] == 0);
  CHECK(a.neighbor().rebuilds() > 5);
  // no two particles touched (otherwise the two searches would sum pairs in different orders)
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) REQUIRE((a.system().x[i] - a.system().x[j]).norm() > 2 * r);
}
