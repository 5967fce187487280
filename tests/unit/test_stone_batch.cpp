// bdem-test-group: scenes
// Several stones cut from one packing (make_crush_stone_batch, make_oedometer_stones with
// stones_per_packing > 1): the stones are disjoint parts of the packing, each inside its own
// half-spaces, reproducible and independent of the thread count.
#include <bdem/core/parallel.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <bdem/scenes/stone_crushing.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <set>
#include <vector>

using Catch::Matchers::Contains;

namespace {

/// Small stones from a fast packing: the properties tested here are geometric and do not need
/// the packing's quality (growth 8x the default, short relaxation).
bdem::scenes::StoneCrushParams fast_params(std::size_t particles) {
  bdem::scenes::StoneCrushParams p;
  p.particles = particles;
  p.rock.growth_rate *= 8;
  p.rock.packing_relax_steps = 500;
  p.rock.deflation_rounds = 2;
  return p;
}

bool same_stone(const bdem::scenes::CrushStone& a, const bdem::scenes::CrushStone& b) {
  if (a.body.system.size() != b.body.system.size() || a.body.bonds.size() != b.body.bonds.size()) return false;
  for (std::size_t i = 0; i < a.body.system.size(); ++i)
    if (a.body.system.x[i] != b.body.system.x[i] || a.body.system.radius[i] != b.body.system.radius[i]) return false;
  for (std::size_t k = 0; k < a.body.bonds.size(); ++k)
    if (a.body.bonds.i[k] != b.body.bonds.i[k] || a.body.bonds.j[k] != b.body.bonds.j[k]) return false;
  return a.packing_index == b.packing_index && a.rotation == b.rotation;
}

}  // namespace

TEST_CASE("polytopes_intersect: overlapping, touching and separated boxes", "[stone_batch]") {
  // the unit cube as 6 half-spaces
  std::vector<bdem::HalfSpace> cube;
  for (int d = 0; d < 3; ++d)
    for (double s : {1.0, -1.0}) {
      bdem::HalfSpace h;
      h.normal = Eigen::Vector3d::Unit(d) * s;
      h.offset = s > 0 ? 1.0 : 0.0;
      cube.push_back(h);
    }
  using bdem::scenes::detail::polytopes_intersect;
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  CHECK(polytopes_intersect(cube, o, cube, Eigen::Vector3d(0.5, 0.5, 0.5), 1e-9));
  CHECK(polytopes_intersect(cube, o, cube, Eigen::Vector3d(0.999, 0, 0), 1e-9));
  CHECK(polytopes_intersect(cube, o, cube, Eigen::Vector3d(1.0, 0, 0), 1e-9));  // touching counts
  CHECK_FALSE(polytopes_intersect(cube, o, cube, Eigen::Vector3d(1.001, 0, 0), 1e-9));
  // bounding boxes overlap, the polytopes do not: a cube and a corner-cut cube (x + y + z <= 1.2)
  // shifted so that only their bounding boxes meet near the cut corner
  auto cut = cube;
  bdem::HalfSpace c;
  c.normal = Eigen::Vector3d(1, 1, 1).normalized();
  c.offset = 1.2 / std::sqrt(3.0);
  cut.push_back(c);
  CHECK_FALSE(polytopes_intersect(cut, o, cube, Eigen::Vector3d(0.9, 0.9, 0.9), 1e-9));
  CHECK(polytopes_intersect(cut, o, cube, Eigen::Vector3d(0.3, 0.3, 0.3), 1e-9));
}

TEST_CASE("Stones of one packing: disjoint, inside their half-spaces, near the target count", "[stone_batch]") {
  bdem::ScopedThreads one(1);
  const auto p = fast_params(40);
  const std::size_t m = 3;
  std::mt19937_64 rng(11);
  const auto b = bdem::scenes::make_crush_stone_batch(p, m, rng);
  REQUIRE(b.stones.size() == m);
  const auto& X = b.packing.system;
  INFO("packing of " << X.size() << " particles, box " << b.layout.box.transpose() << " m");
  std::set<bdem::Index> used;
  double mean = 0;
  for (std::size_t k = 0; k < m; ++k) {
    const auto& s = b.stones[k];
    REQUIRE(s.packing_index.size() == s.body.system.size());
    CHECK(s.packing_stones == m);
    CHECK(s.packing_particles == X.size());
    mean += double(s.body.system.size()) / double(m);
    // every kept particle's centre satisfies all 12 inequalities of its stone (packing frame)
    REQUIRE(s.shape.planes.size() == 12);
    for (bdem::Index i : s.packing_index) {
      REQUIRE(i < X.size());
      for (const auto& h : s.shape.planes) CHECK(h.signed_distance(X.x[i]) <= 0);
      // no particle in two stones
      CHECK(used.insert(i).second);
    }
    // the stone's particles are the packing's, rotated rigidly: pair distances kept
    const auto& Y = s.body.system;
    for (std::size_t a = 0; a + 1 < Y.size(); a += 5) {
      const double d0 = (X.x[s.packing_index[a]] - X.x[s.packing_index[a + 1]]).norm();
      CHECK((Y.x[a] - Y.x[a + 1]).norm() == Approx(d0).epsilon(1e-12));
      CHECK(Y.radius[a] == X.radius[s.packing_index[a]]);
    }
    // and the rotation differs from stone to stone
    if (k > 0) CHECK((s.rotation - b.stones[k - 1].rotation).norm() > 1e-6);
  }
  // the shapes' regions are disjoint: no packing particle's centre is inside two stones
  for (std::size_t i = 0; i < X.size(); ++i) {
    int inside = 0;
    for (const auto& s : b.stones) {
      bool in = true;
      for (const auto& h : s.shape.planes) in = in && h.signed_distance(X.x[i]) <= 0;
      inside += in;
    }
    CHECK(inside <= 1);
  }
  // near the target on average (single stones vary with their volume, about +-20 %, and lose
  // their under-bonded surface particles)
  INFO("mean particles per stone " << mean);
  CHECK(mean > 0.7 * double(p.particles));
  CHECK(mean < 1.3 * double(p.particles));
  // (reproducibility for the same seed: the last test case, at 1 and 2 threads)
}

TEST_CASE("One stone per packing is make_crush_stone", "[stone_batch]") {
  bdem::ScopedThreads one(1);
  const auto p = fast_params(20);
  std::mt19937_64 r1(5), r2(5);
  const auto a = bdem::scenes::make_crush_stone(p, r1);
  const auto b = bdem::scenes::make_crush_stone_batch(p, 1, r2);
  CHECK(same_stone(a, b.stones.front()));
  const auto P = bdem::stone_polytope(b.stones.front().shape);
  const double margin = p.packing_margin * b.stones.front().radius_max;
  for (int d = 0; d < 3; ++d) CHECK(b.layout.box[d] == Approx(P.hi[d] - P.lo[d] + 2 * margin).epsilon(1e-12));
}

TEST_CASE("Oedometer stones from shared packings: reproducible, independent of the thread count, validated parameter", "[stone_batch][oedometer]") {
  bdem::set_threads(1);
  bdem::scenes::OedometerParams p;
  p.stone = fast_params(20);
  p.stone.rigidify = true;
  p.stones = 3;
  p.stones_per_packing = 2;  // packings of 2 and 1 stones
  const auto s1 = bdem::scenes::make_oedometer_stones(p, 3, 1);
  const auto s2 = bdem::scenes::make_oedometer_stones(p, 3, 2);
  REQUIRE(s1.size() == 3);
  REQUIRE(s2.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(same_stone(s1[k], s2[k]));
    CHECK(s1[k].packing_stones == (k < 2 ? 2u : 1u));
    CHECK(s1[k].rigidity.floppy_after == 0);
  }
  // stones 0 and 1 share a packing, stone 2 has its own
  CHECK(s1[0].packing_particles == s1[1].packing_particles);
  CHECK(s1[0].packing_wall_seconds == s1[1].packing_wall_seconds);
  CHECK_FALSE(same_stone(s1[0], s1[2]));
  // one stone per packing: stone k from the stream seed_seq{seed, k} (the former scheme)
  p.stones_per_packing = 1;
  p.stones = 2;
  const auto s3 = bdem::scenes::make_oedometer_stones(p, 3, 2);
  std::seed_seq sq{3u, 0u, 1u, 0u};
  std::mt19937_64 rng(sq);
  CHECK(same_stone(s3[1], bdem::scenes::make_crush_stone(p.scaled_stone(), rng)));
  p.stones_per_packing = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("stones_per_packing"));
  p.stones_per_packing = 1001;
  CHECK_THROWS_WITH(p.validate(), Contains("stones_per_packing"));
}
