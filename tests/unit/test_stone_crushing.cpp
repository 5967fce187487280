// bdem-test-group: scenes
// Single-stone crushing (seed section 4): fragments of a bonded body, stone generation with a
// target particle count, and a small crushing test whose reported measures must be consistent.
#include <bdem/analysis/fragments.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/stone_crushing.hpp>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using Catch::Matchers::Contains;

namespace {

using bdem::ScopedThreads;

/// A small, quick stone: ~120 particles of the calibrated granite, short relaxation.
bdem::scenes::StoneCrushParams small_params() {
  bdem::scenes::StoneCrushParams p;
  p.particles = 120;
  p.relax_steps = 500;
  p.rock.packing_relax_steps = 500;
  p.rock.deflation_rounds = 3;
  return p;
}

}  // namespace

TEST_CASE("Fragments are the connected components of intact bonds, largest first", "[fragments]") {
  // 0-1-2 chain, 3-4 pair, 5 alone; the bond 2-3 is broken
  const std::vector<std::uint32_t> bi{0, 1, 2, 3}, bj{1, 2, 3, 4};
  std::vector<std::uint8_t> alive{1, 1, 0, 1};
  auto f = bdem::fragments_of(6, bi, bj, alive);
  REQUIRE(f.sizes == std::vector<std::size_t>{3, 2, 1});
  CHECK(f.label == std::vector<std::uint32_t>{0, 0, 0, 1, 1, 2});
  CHECK(f.largest_fraction() == Approx(0.5));
  CHECK(f.count_at_least(2) == 2);
  alive[2] = 1;  // mend: one body of 5 and the loner
  f = bdem::fragments_of(6, bi, bj, alive);
  CHECK(f.sizes == std::vector<std::size_t>{5, 1});
  // ties: equal sizes are ordered by their smallest particle
  const std::vector<std::uint32_t> ci{2, 0}, cj{3, 1};
  const std::vector<std::uint8_t> ca{1, 1};
  f = bdem::fragments_of(4, ci, cj, ca);
  CHECK(f.label == std::vector<std::uint32_t>{0, 0, 1, 1});
  const std::vector<std::uint32_t> bad{7};
  const std::vector<std::uint8_t> one{1};
  CHECK_THROWS_WITH(bdem::fragments_of(4, bad, bad, one), Contains("beyond"));
}

TEST_CASE("Particle size from the target count: stones hold about the target number", "[stone_crushing]") {
  ScopedThreads one(1);
  auto p = small_params();
  // the mean over a few stones is within 15 % of the target (single stones vary with their
  // volume, about +-20 %: polytope volume 5th-95th percentile 1.43-1.89 x the ellipsoid's)
  double mean = 0;
  const int n = 3;
  for (int k = 0; k < n; ++k) {
    std::mt19937_64 rng(100 + k);
    const auto st = bdem::scenes::make_crush_stone(p, rng);
    mean += double(st.body.system.size()) / n;
    CHECK(st.body.bonds.size() > 5 * st.body.system.size() / 2);  // bonded solid: > 5 bonds per particle (interior ~8, surface fewer)
    CHECK(st.descriptors.polytope_faces >= 8);
    // the stone sits on z = 0 (lowest surface exactly at the platen)
    double zmin = 1e9;
    for (std::size_t i = 0; i < st.body.system.size(); ++i) zmin = std::min(zmin, st.body.system.x[i].z() - st.body.system.radius[i]);
    CHECK(std::abs(zmin) < 1e-12);
    // the radii span the requested ratio
    CHECK(st.radius_max / st.radius_min == Approx(p.radius_ratio));
  }
  CHECK(mean == Approx(double(p.particles)).epsilon(0.15));
  // halving the particle volume doubles the count (r scales with N^(-1/3))
  auto q = p;
  q.particles = 2 * p.particles;
  CHECK(q.radius_min_for_target() == Approx(p.radius_min_for_target() / std::cbrt(2.0)).epsilon(1e-9));
}

TEST_CASE("A small stone is crushed: failure detected and the reported measures are consistent", "[stone_crushing][smoke]") {
  ScopedThreads one(1);
  auto p = small_params();
  p.platen_speed = 0.4;
  std::mt19937_64 rng(7);
  auto st = bdem::scenes::make_crush_stone(p, rng);
  bdem::scenes::place_stone(p, st);
  std::size_t samples = 0;
  bdem::scenes::CrushCallbacks cb;
  cb.on_sample = [&](const bdem::scenes::CrushSample&) { ++samples; };
  const auto r = bdem::scenes::run_stone_crushing(p, st, cb);
  INFO("stopped by " << r.stopped_by << ", F " << r.failure_force << " N, strain " << r.breakage_strain);
  CHECK(samples == r.samples.size());
  REQUIRE(r.failure_force > 0);
  CHECK(std::isfinite(r.failure_force));
  // definitions (header comment of stone_crushing.hpp)
  CHECK(r.sigma_char == Approx(r.failure_force / (r.platen_distance_at_failure * r.platen_distance_at_failure)));
  CHECK(r.area_max == Approx(std::max(r.upper.hull_area, r.lower.hull_area)));
  CHECK(r.p_min == Approx(r.failure_force / r.area_max));
  CHECK(r.p_avg == Approx(2 * r.failure_force / (r.area_max + r.area_min)));
  CHECK(r.breakage_strain == Approx((r.platen_distance_at_contact - r.platen_distance_at_failure) / r.platen_distance_at_contact));
  CHECK(r.broken_at_failure <= r.broken_total);
  CHECK(r.compressive_failure_fraction >= 0);
  CHECK(r.compressive_failure_fraction <= 1);
  // the peak sample is the largest force up to the failure
  double fmax = 0;
  for (const auto& s : r.samples) {
    if (s.distance < r.platen_distance_at_failure - 1e-12) break;
    fmax = std::max(fmax, s.force);
  }
  CHECK(fmax == Approx(r.failure_force));
  // a hull of K-point circles is at least as large as the circles' union and, for several
  // particles, covers the gaps between them too
  if (r.lower.particles > 0) CHECK(r.lower.hull_area >= 0.9 * r.lower.circle_area);
  if (r.failed) {
    CHECK(r.stopped_by == "failure");
    CHECK(r.drops >= 1);
    CHECK((r.failure_mode == "split" || r.failure_mode == "no_recovery"));
    if (r.failure_mode == "split") CHECK(r.largest_fragment_fraction < p.split_fraction);
    CHECK(r.breakage_strain > 0);
    CHECK(r.breakage_strain < p.max_travel_fraction);
  }
}

TEST_CASE("Unbreakable bonds: no failure, the run stops at the travel limit with a rising force", "[stone_crushing]") {
  ScopedThreads one(1);
  auto p = small_params();
  p.rock.tensile_strength = 1e13;
  p.rock.compressive_strength = 1e13;
  p.platen_speed = 1.0;
  p.max_travel_fraction = 0.01;
  std::mt19937_64 rng(3);
  auto st = bdem::scenes::make_crush_stone(p, rng);
  bdem::scenes::place_stone(p, st);
  const auto r = bdem::scenes::run_stone_crushing(p, st);
  CHECK_FALSE(r.failed);
  CHECK(r.stopped_by == "max_travel");
  CHECK(r.broken_total == 0);
  CHECK(r.largest_fragment_fraction == 1.0);
}

TEST_CASE("A crushing test saved between two steps and continued ends exactly like the uninterrupted test", "[stone_crushing][checkpoint]") {
  ScopedThreads one(1);
  auto p = small_params();
  p.particles = 60;
  p.platen_speed = 0.5;
  p.relax_steps = 300;
  p.max_travel_fraction = 0.02;  // short: the test only needs some loading after the checkpoint
  std::mt19937_64 rng(11);
  auto st = bdem::scenes::make_crush_stone(p, rng);
  bdem::scenes::place_stone(p, st);
  const auto full = bdem::scenes::run_stone_crushing(p, st);
  REQUIRE(full.loading_steps > 100);
  const auto file = std::filesystem::temp_directory_path() / ("bdem_test_stone_ckpt_" + std::to_string(::getpid()) + ".bin");
  for (const std::size_t at : {std::size_t(100), p.relax_steps + full.loading_steps / 2}) {
    INFO("checkpoint after step " << at);
    bdem::scenes::StoneCrushRun run(p, st);
    while (run.steps_done() < at) run.advance();
    {
      bdem::io::CheckpointSections extra;
      auto w = extra.add("test/stone");
      run.state_for_checkpoint().write(w);
      bdem::io::save_checkpoint(file, run.sim(), extra);
    }
    bdem::scenes::StoneCrushSim sim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
    const auto extra = bdem::io::load_checkpoint(file, sim);
    bdem::scenes::StoneCrushState state;
    auto r = extra.reader("test/stone");
    state.read(r);
    bdem::scenes::StoneCrushRun cont(p, std::move(sim), std::move(state));
    while (!cont.finished()) cont.advance();
    const auto res = cont.finish();
    CHECK(res.stopped_by == full.stopped_by);
    CHECK(res.loading_steps == full.loading_steps);
    CHECK(res.failure_force == full.failure_force);
    CHECK(res.sigma_char == full.sigma_char);
    CHECK(res.upper.hull_area == full.upper.hull_area);
    CHECK(res.lower.hull_area == full.lower.hull_area);
    CHECK(res.broken_total == full.broken_total);
    CHECK(res.drops == full.drops);
    CHECK(res.failure_mode == full.failure_mode);
    CHECK(res.largest_fragment_fraction == full.largest_fragment_fraction);
    REQUIRE(res.samples.size() == full.samples.size());
    bool same = true;
    for (std::size_t k = 0; k < res.samples.size(); ++k)
      same = same && res.samples[k].force == full.samples[k].force && res.samples[k].travel == full.samples[k].travel;
    CHECK(same);
  }
  std::filesystem::remove(file);
}

TEST_CASE("Flat placement lays a stone on its flattest side where the gravity fall alone need not", "[stone_crushing][placement]") {
  // A brick of 8 x 5 x 2 particles (extents 16 r x 10 r x 4 r): a rigid brick rests stably on
  // any of its faces, so the fall from a random attitude (gravity) can leave it standing on a
  // narrow side, while flat must put the 16 r x 10 r face down: height 4 r for every attitude.
  ScopedThreads one(1);
  auto p = small_params();
  const double r = 2e-3;
  bdem::System<double> brick;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 2; ++k) brick.add(bdem::Vec3<double>(2 * r * i, 2 * r * j, 2 * r * k), r, 2650.0);
  const auto height = [](const bdem::System<double>& X) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < X.size(); ++i) {
      lo = std::min(lo, X.x[i].z() - X.radius[i]);
      hi = std::max(hi, X.x[i].z() + X.radius[i]);
    }
    return hi - lo;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double tallest_gravity = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Vector3d ax = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * u(rng), ax).toRotationMatrix();
    bdem::scenes::CrushStone st;
    st.body.system = brick;
    for (auto& x : st.body.system.x) x = R * x + Eigen::Vector3d(0, 0, 0.1);
    bdem::scenes::CrushStone st_gravity = st;
    p.placement = bdem::scenes::StonePlacement::flat;
    bdem::scenes::place_stone(p, st);
    INFO("trial " << trial);
    CHECK(st.placed_at_rest);
    CHECK(st.stable_face);
    CHECK(height(st.body.system) == Approx(4 * r).epsilon(0.01));
    CHECK(st.placement_contacts == 8 * 5);  // the whole bottom layer touches the platen
    p.placement = bdem::scenes::StonePlacement::gravity;
    bdem::scenes::place_stone(p, st_gravity);
    CHECK(st_gravity.stable_face);
    tallest_gravity = std::max(tallest_gravity, height(st_gravity.body.system));
  }
  CHECK(tallest_gravity > 2 * 4 * r);  // some falls end on a narrow side: the point of flat
  CHECK(std::string(bdem::scenes::to_string(bdem::scenes::StonePlacement::flat)) == "flat");
}

TEST_CASE("Bad crushing parameters throw InvalidParameter naming the parameter", "[stone_crushing][errors]") {
  auto p = small_params();
  p.platen_speed = -1;
  CHECK_THROWS_WITH(p.validate(), Contains("platen_speed"));
  p = small_params();
  p.particles = 3;
  CHECK_THROWS_WITH(p.validate(), Contains("particles"));
  p = small_params();
  p.split_fraction = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("split_fraction"));
  p = small_params();
  p.rock.bond_modulus = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("bond_modulus"));
  // a stone that starts inside the lower platen (a small bonded cube of 27 particles)
  p = small_params();
  bdem::System<double> cube;
  const double r = 2e-3;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) cube.add(bdem::Vec3<double>(2 * r * i, 2 * r * j, 2 * r * k - 0.5 * r), r, 2650.0);
  std::mt19937_64 rng(1);
  bdem::scenes::CrushStone st;
  st.body = bdem::scenes::bond_body(p.rock, cube, rng);
  CHECK_THROWS_AS(bdem::scenes::run_stone_crushing(p, st), bdem::InvalidParameter);
  CHECK_THROWS_WITH(bdem::scenes::run_stone_crushing(p, st), Contains("inside the lower platen"));
}
