// bdem-test-group: scenes
// Checkpoint and restart: a run restarted from a checkpoint continues bit for bit like the
// uninterrupted run (a settling box with gravity, walls, damping, escapes; a bonded specimen
// crushed by a moving platen whose bonds break during the run; checkpoints right after a Verlet
// rebuild and between rebuilds; at 1 and 2 threads), and unreadable checkpoints are refused
// with a message naming the problem.
#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/settle.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using Vec = bdem::Vec3<double>;

using bdem::ScopedThreads;

/// A fresh folder under the system temp dir, removed at scope exit.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("bdem_test_checkpoint_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

std::vector<char> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& p, const std::vector<char>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// Everything the tests compare, as raw bytes where it matters.
template <class Sim>
void require_same_state(const Sim& a, const Sim& b) {
  const auto& sa = a.system();
  const auto& sb = b.system();
  CHECK(bitwise_equal(sa.x, sb.x));
  CHECK(bitwise_equal(sa.v, sb.v));
  CHECK(bitwise_equal(sa.f, sb.f));
  CHECK(bitwise_equal(sa.flags, sb.flags));
  CHECK(bitwise_equal(sa.inv_mass, sb.inv_mass));
  const double ta = a.time(), tb = b.time();
  CHECK(std::memcmp(&ta, &tb, sizeof(double)) == 0);
  CHECK(a.steps() == b.steps());
  if constexpr (requires { a.neighbor().rebuilds(); }) CHECK(a.neighbor().rebuilds() == b.neighbor().rebuilds());
  if constexpr (Sim::has_walls) {
    REQUIRE(a.walls().size() == b.walls().size());
    for (std::size_t w = 0; w < a.walls().size(); ++w) {
      CHECK(std::memcmp(a.walls()[w].point.data(), b.walls()[w].point.data(), 3 * sizeof(double)) == 0);
      CHECK(std::memcmp(a.walls()[w].force.data(), b.walls()[w].force.data(), 3 * sizeof(double)) == 0);
    }
  }
  if constexpr (Sim::has_bonds) CHECK(bitwise_equal(a.bonds().alive, b.bonds().alive));
  const auto& la = a.break_log();
  const auto& lb = b.break_log();
  REQUIRE(la.size() == lb.size());
  for (std::size_t k = 0; k < la.size(); ++k) {
    CHECK(la[k].i == lb[k].i);
    CHECK(la[k].j == lb[k].j);
    CHECK(la[k].step == lb[k].step);
    CHECK(std::memcmp(&la[k].time, &lb[k].time, sizeof(double)) == 0);
    CHECK(std::memcmp(&la[k].force, &lb[k].force, sizeof(double)) == 0);
    CHECK(std::memcmp(la[k].position.data(), lb[k].position.data(), 3 * sizeof(double)) == 0);
  }
  REQUIRE(a.escapes().size() == b.escapes().size());
  for (std::size_t k = 0; k < a.escapes().size(); ++k) CHECK(a.escapes()[k].particle == b.escapes()[k].particle);
}

// ---- (a) a settling box: gravity, six walls, absolute damping, a fixed particle, a named field,
// escape bounds that remove the top layer ----

struct BoxConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::HalfVerletList<double>;
  using integrator = bdem::AbsoluteDamping<bdem::VelocityVerlet<double>>;
};
using BoxSim = bdem::Simulator<BoxConfig>;

BoxSim make_box() {
  bdem::scenes::SettleParams p;
  p.particles = 400;
  p.initial_speed = 1.0;
  std::mt19937_64 rng(7);
  auto setup = bdem::scenes::make_settle<double>(p, rng);
  setup.system.fix(0);
  auto& tag = setup.system.field("tag");
  for (std::size_t i = 0; i < tag.size(); ++i) tag[i] = double(i) * 0.5;
  const double skin = 0.1 * 2 * p.radius_max;
  BoxSim sim(std::move(setup.system), {.neighbor = bdem::HalfVerletList<double>(skin), .contact = {p.stiffness, p.restitution},
                                       .walls = setup.walls, .integrator = {.eta = 5.0}});
  sim.set_time_step(0.5 * sim.critical_time_step());
  sim.set_finite_check_every(50);
  // the highest layer starts above this box: removed at the first check, logged in escapes()
  Vec hi = setup.box_hi;
  hi.z() -= 3 * p.radius_max;
  sim.set_escape_bounds(setup.box_lo - Vec::Constant(1e-3), hi, bdem::EscapeAction::remove);
  return sim;
}
/// A Simulator of the same type to load into: empty system, placeholder parts.
BoxSim placeholder_box() { return BoxSim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 0.5}}); }

// ---- (b) a bonded FCC block between a fixed floor and a platen moving down; bonds break ----

struct RockConfig : bdem::DefaultConfig<double> {
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::ProgressiveFailure<double>;
};
using RockSim = bdem::Simulator<RockConfig>;

RockSim make_rock() {
  const double r = 1e-3, a = 1.95 * r * std::sqrt(2.0);  // FCC cell: neighbours 1.95 r apart (overlap 0.05 r)
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jit(-1.0, 1.0);
  bdem::System<double> s;
  const int nx = 4, ny = 4, nz = 5;
  const Vec basis[4] = {Vec(0, 0, 0), Vec(0.5, 0.5, 0), Vec(0.5, 0, 0.5), Vec(0, 0.5, 0.5)};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const Vec& b : basis) {
          const Vec c = (Vec(i, j, k) + b) * a + Vec::Constant(r) + 0.01 * r * Vec(jit(rng), jit(rng), jit(rng));
          s.add(c, r * (1 + 0.02 * jit(rng)), 2650.0);
        }
  bdem::BondParams bp;
  bp.modulus = 5e9;
  bp.tensile_strength = 4e6;
  bp.compressive_strength = 20e6;
  bp.cluster_fraction = 0.1;
  auto bonding = bdem::bond_overlaps(s, bp, rng);
  auto& bonds = bonding.bonds;
  bonds.rest_length.resize(bonds.size());  // stress-free at bonding
  for (std::size_t b = 0; b < bonds.size(); ++b) bonds.rest_length[b] = (s.x[bonds.i[b]] - s.x[bonds.j[b]]).norm();
  double zmin = 1e9, zmax = -1e9;
  for (std::size_t i = 0; i < s.size(); ++i) {
    zmin = std::min(zmin, s.x[i].z() - s.radius[i]);
    zmax = std::max(zmax, s.x[i].z() + s.radius[i]);
  }
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", Vec(0, 0, zmin), Vec(0, 0, 1), 2e7, 0.5);
  walls.add_plane("platen", Vec(0, 0, zmax), Vec(0, 0, -1), 2e7, 0.5, Vec(0, 0, -0.2));
  RockSim sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.1 * r), .contact = {2e6, 0.5}, .walls = walls,
                             .bonds = std::move(bonds), .failure = bdem::ProgressiveFailure<double>(1.0, 3.0)});
  sim.set_time_step(0.4 * sim.critical_time_step());
  return sim;
}
RockSim placeholder_rock() { return RockSim(bdem::System<double>{}, {.neighbor = bdem::VerletList<double>(1.0), .contact = {1.0, 0.5}}); }

/// Runs `make()` for `total` steps, saving checkpoints at the steps in `at` (into dir), and
/// returns the final simulator. Records the steps right after each Verlet rebuild.
template <class Make>
auto reference_run(Make make, std::size_t total, const std::vector<std::size_t>& at, const fs::path& dir,
                   std::vector<std::size_t>* rebuild_steps = nullptr) {
  auto sim = make();
  std::size_t last = sim.neighbor().rebuilds();
  for (std::size_t s = 1; s <= total; ++s) {
    sim.step();
    if (rebuild_steps && sim.neighbor().rebuilds() != last) rebuild_steps->push_back(s);
    last = sim.neighbor().rebuilds();
    if (std::find(at.begin(), at.end(), s) != at.end())
      bdem::io::save_checkpoint(dir / ("ck-" + std::to_string(s) + ".bin"), sim);
  }
  return sim;
}

/// Steps after a rebuild and between two rebuilds, picked from the rebuild steps of a run.
std::vector<std::size_t> checkpoint_steps(const std::vector<std::size_t>& rebuilds, std::size_t total) {
  std::vector<std::size_t> out;
  REQUIRE(rebuilds.size() >= 4);
  const std::size_t a = rebuilds[rebuilds.size() / 3];  // right after a rebuild
  out.push_back(a);
  for (std::size_t k = rebuilds.size() / 2; k + 1 < rebuilds.size(); ++k)
    if (rebuilds[k + 1] - rebuilds[k] >= 4) {  // mid-way between two rebuilds
      out.push_back((rebuilds[k] + rebuilds[k + 1]) / 2);
      break;
    }
  out.push_back(total / 5);
  out.push_back(total - 1);
  REQUIRE(out.size() == 4);
  return out;
}

}  // namespace

TEST_CASE("A settling box restarted from checkpoints continues bit for bit", "[checkpoint]") {
  ScopedThreads one(1);
  TempDir dir("box");
  const std::size_t total = 1500;
  std::vector<std::size_t> rebuilds;
  const auto probe = reference_run(make_box, total, {}, dir.path, &rebuilds);
  const auto at = checkpoint_steps(rebuilds, total);
  const auto ref = reference_run(make_box, total, at, dir.path);
  require_same_state(probe, ref);  // sanity: saving does not disturb the run
  REQUIRE(!ref.escapes().empty());
  REQUIRE(ref.neighbor().rebuilds() > 5);
  for (std::size_t k : at) {
    INFO("checkpoint at step " << k);
    const fs::path file = dir.path / ("ck-" + std::to_string(k) + ".bin");
    auto sim = placeholder_box();
    bdem::io::load_checkpoint(file, sim);
    CHECK(sim.steps() == k);
    CHECK(sim.system().fields.at(0).name == "tag");
    // the loaded state writes back the same bytes
    bdem::io::save_checkpoint(dir.path / "again.bin", sim);
    CHECK(file_bytes(file) == file_bytes(dir.path / "again.bin"));
    sim.run(total - k);
    require_same_state(ref, sim);
    CHECK(bitwise_equal(ref.system().fields.at(0).values, sim.system().fields.at(0).values));
    const double ea = ref.kinetic_energy(), eb = sim.kinetic_energy();
    CHECK(std::memcmp(&ea, &eb, sizeof ea) == 0);
  }
}

TEST_CASE("A bonded specimen whose bonds break restarts bit for bit, also across thread counts", "[checkpoint][bonds]") {
  TempDir dir("rock");
  const std::size_t total = 2400;
  std::vector<std::size_t> rebuilds;
  std::vector<std::size_t> at;
  {
    ScopedThreads one(1);
    const auto probe = reference_run(make_rock, total, {}, dir.path, &rebuilds);
    at = checkpoint_steps(rebuilds, total);
    REQUIRE(!probe.break_log().empty());
    at.push_back(probe.break_log()[probe.break_log().size() / 2].step);  // in the middle of the breaking
  }
  ScopedThreads one(1);
  const auto ref = reference_run(make_rock, total, at, dir.path);
  const std::size_t broken = ref.break_log().size();
  INFO("bonds " << ref.bonds().size() << ", broken " << broken << ", rebuilds " << ref.neighbor().rebuilds());
  REQUIRE(broken > 10);
  REQUIRE(ref.bonds().alive_count() > 0);
  bool breaks_on_both_sides = false;
  for (std::size_t k : at) {
    INFO("checkpoint at step " << k);
    auto sim = placeholder_rock();
    bdem::io::load_checkpoint(dir.path / ("ck-" + std::to_string(k) + ".bin"), sim);
    REQUIRE(sim.steps() == k);
    if (!sim.break_log().empty() && sim.break_log().size() < broken) breaks_on_both_sides = true;
    sim.run(total - k);
    require_same_state(ref, sim);
    CHECK(sim.bonds().alive_count() == ref.bonds().alive_count());
    for (std::size_t b = 0; b < ref.bonds().size(); ++b) {
      const double fa = ref.bond_strength_factor(b), fb = sim.bond_strength_factor(b);
      if (std::memcmp(&fa, &fb, sizeof fa) != 0) FAIL("strength factor of bond " << b << " differs");
    }
  }
  CHECK(breaks_on_both_sides);

#if defined(_OPENMP)
  SECTION("restarted at 2 threads from a 1-thread checkpoint, and a 2-thread run restarted at 2 threads") {
    ScopedThreads two(2);
    REQUIRE(bdem::max_threads() == 2);
    for (std::size_t k : {at[0], at[1]}) {
      INFO("checkpoint at step " << k);
      auto sim = placeholder_rock();
      bdem::io::load_checkpoint(dir.path / ("ck-" + std::to_string(k) + ".bin"), sim);
      sim.run(total - k);
      require_same_state(ref, sim);
    }
    TempDir dir2("rock2");
    const auto ref2 = reference_run(make_rock, total, {at[1]}, dir2.path);
    require_same_state(ref, ref2);  // the thread count does not change the run
    auto sim = placeholder_rock();
    bdem::io::load_checkpoint(dir2.path / ("ck-" + std::to_string(at[1]) + ".bin"), sim);
    sim.run(total - at[1]);
    require_same_state(ref2, sim);
  }
#endif
}

TEST_CASE("A scene's own sections and an RNG state travel with the checkpoint", "[checkpoint]") {
  TempDir dir("extra");
  auto sim = make_box();
  sim.run(20);
  std::mt19937_64 rng(42);
  rng.discard(17);
  bdem::io::CheckpointSections extra;
  auto w = extra.add("scene/loop");
  w.put(std::uint64_t{123456});
  w.put(std::string("settle"));
  w.put(std::vector<double>{1.5, -2.25});
  auto w2 = extra.add("scene/rng");
  bdem::io::put_rng(w2, rng);
  CHECK_THROWS_AS(extra.add("scene/loop"), bdem::Error);
  CHECK_THROWS_AS(extra.add("bdem/system"), bdem::Error);
  bdem::io::save_checkpoint(dir.path / "ck.bin", sim, extra);

  auto back = placeholder_box();
  const auto got = bdem::io::load_checkpoint(dir.path / "ck.bin", back);
  CHECK(got.all().size() == 2);
  auto r = got.reader("scene/loop");
  CHECK(r.get<std::uint64_t>() == 123456);
  CHECK(r.get<std::string>() == "settle");
  CHECK(r.get<std::vector<double>>() == std::vector<double>{1.5, -2.25});
  r.expect_end();
  CHECK_THROWS_AS(r.get<double>(), bdem::io::CheckpointError);  // past the end
  std::mt19937_64 rng2;
  auto rr = got.reader("scene/rng");
  bdem::io::get_rng(rr, rng2);
  CHECK(rng2() == rng());
  CHECK_THROWS_WITH(got.reader("scene/missing"), Catch::Contains("no section 'scene/missing'"));
}

namespace {
struct FloatBoxConfig : bdem::DefaultConfig<float> {};
struct OtherNeighborConfig : BoxConfig {
  using neighbor = bdem::VerletList<double>;
};

/// Message of the CheckpointError thrown by loading `file` into a fresh box simulator; the
/// simulator must be left unchanged.
std::string refusal(const fs::path& file) {
  auto sim = make_box();
  sim.run(3);
  const auto x = sim.system().x;
  try {
    bdem::io::load_checkpoint(file, sim);
  } catch (const bdem::io::CheckpointError& e) {
    CHECK(bitwise_equal(x, sim.system().x));
    CHECK(sim.steps() == 3);
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST_CASE("Unreadable checkpoints are refused with a message naming the problem", "[checkpoint][errors]") {
  TempDir dir("bad");
  auto sim = make_box();
  sim.run(10);
  const fs::path good = dir.path / "good.bin";
  bdem::io::save_checkpoint(good, sim);
  const auto bytes = file_bytes(good);
  REQUIRE(bytes.size() > 1000);
  CHECK(refusal(good) == "(no error)");

  SECTION("missing file") {
    const auto msg = refusal(dir.path / "nope.bin");
    CHECK_THAT(msg, Catch::Contains("nope.bin") && Catch::Contains("no such file"));
  }
  SECTION("truncated file, at several lengths") {
    for (std::size_t len : {std::size_t(4), std::size_t(14), std::size_t(40), bytes.size() / 2, bytes.size() - 1}) {
      INFO("length " << len);
      write_bytes(dir.path / "short.bin", std::vector<char>(bytes.begin(), bytes.begin() + std::ptrdiff_t(len)));
      CHECK_THAT(refusal(dir.path / "short.bin"), Catch::Contains("short.bin") && Catch::Contains("truncated"));
    }
  }
  SECTION("empty file and garbage") {
    write_bytes(dir.path / "empty.bin", {});
    CHECK_THAT(refusal(dir.path / "empty.bin"), Catch::Contains("not a bdem checkpoint"));
    write_bytes(dir.path / "garbage.bin", std::vector<char>(5000, 'x'));
    CHECK_THAT(refusal(dir.path / "garbage.bin"), Catch::Contains("bad magic"));
  }
  SECTION("wrong magic") {
    auto b = bytes;
    b[0] = 'X';
    write_bytes(dir.path / "magic.bin", b);
    CHECK_THAT(refusal(dir.path / "magic.bin"), Catch::Contains("bad magic"));
  }
  SECTION("wrong version") {
    auto b = bytes;
    const std::uint32_t v = 99;
    std::memcpy(b.data() + 8, &v, sizeof v);
    write_bytes(dir.path / "version.bin", b);
    CHECK_THAT(refusal(dir.path / "version.bin"),
               Catch::Contains("checkpoint format version 99, this build reads " + std::to_string(bdem::io::checkpoint_format_version)));
  }
  SECTION("a flipped byte in the middle") {
    auto b = bytes;
    b[b.size() / 2] ^= 0x10;
    write_bytes(dir.path / "flip.bin", b);
    CHECK_THAT(refusal(dir.path / "flip.bin"), Catch::Contains("corrupted"));
  }
  SECTION("a float simulator's checkpoint read by a double one") {
    bdem::System<float> s;
    s.add(bdem::Vec3<float>(0.5f, 0.5f, 0.5f), 0.01f, 2600.0f);
    bdem::PlaneWalls<float> walls;
    walls.add_box(bdem::Vec3<float>::Zero(), bdem::Vec3<float>::Ones(), 1e5f, 0.5f);
    bdem::Simulator<FloatBoxConfig> fsim(std::move(s), {.neighbor = bdem::VerletList<float>(0.001f), .contact = {1e5f, 0.5f}, .walls = walls});
    bdem::io::save_checkpoint(dir.path / "float.bin", fsim);
    CHECK_THAT(refusal(dir.path / "float.bin"), Catch::Contains("4-byte scalars (float)") && Catch::Contains("8-byte scalars (double)"));
    // and the other way round
    bdem::Simulator<FloatBoxConfig> fsim2 = fsim;
    CHECK_THROWS_WITH(bdem::io::load_checkpoint(good, fsim2), Catch::Contains("8-byte scalars (double)"));
  }
  SECTION("another config of the same scalar") {
    bdem::System<double> s;
    s.add(Vec(0.5, 0.5, 0.5), 0.01, 2600.0);
    bdem::Simulator<OtherNeighborConfig> other(std::move(s), {.neighbor = bdem::VerletList<double>(0.001), .contact = {1e5, 0.5}});
    bdem::io::save_checkpoint(dir.path / "other.bin", other);
    CHECK_THAT(refusal(dir.path / "other.bin"), Catch::Contains("another config") && Catch::Contains("VerletList<double, true>"));
  }
  SECTION("a folder that does not exist cannot be written, and nothing is left behind") {
    CHECK_THROWS_AS(bdem::io::save_checkpoint(dir.path / "no" / "ck.bin", sim), bdem::io::CheckpointError);
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir.path)) files += e.is_regular_file();
    CHECK(files == 1);  // good.bin only: no temporary file
  }
}

namespace {
// Every other shipped policy: stateless ones (BruteForce, LinkedCells, SymplecticEuler,
// ThresholdFailure, NoWalls, NoBodyForce) and the rotation fields of the System.
template <class Neighbor>
struct OtherPoliciesConfig : bdem::DefaultConfig<double> {
  static constexpr bool rotation = true;
  using neighbor = Neighbor;
  using integrator = bdem::SymplecticEuler<double>;
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::ThresholdFailure<double>;
};

template <class Neighbor>
void round_trip_other_policies(const fs::path& dir) {
  using Sim = bdem::Simulator<OtherPoliciesConfig<Neighbor>>;
  bdem::System<double, true> s;
  for (int i = 0; i < 6; ++i) s.add(Vec(1.9e-3 * i, 0, 0), 1e-3, 2650.0, Vec(0, 1e-3 * i, 0));
  s.rot.omega[2] = Vec(1, 2, 3);
  bdem::BondStore<double> b;
  for (bdem::Index i = 0; i + 1 < 6; ++i) b.add(i, i + 1, 1e6, 0.1, 0.05, 1.0);
  auto make = [&] { return Sim(s, {.neighbor = Neighbor{}, .contact = {1e6, 0.8}, .bonds = b}); };
  auto sim = make();
  sim.set_time_step(0.2 * sim.critical_time_step());
  sim.run(200);
  const fs::path file = dir / "other.bin";
  bdem::io::save_checkpoint(file, sim);
  bdem::System<double, true> empty;
  Sim back(empty, {.neighbor = Neighbor{}, .contact = {1.0, 1.0}});
  bdem::io::load_checkpoint(file, back);
  CHECK(bitwise_equal(back.system().rot.omega, sim.system().rot.omega));
  sim.run(200);
  back.run(200);
  require_same_state(sim, back);
}
}  // namespace

TEST_CASE("Stateless policies and rotation fields restart bit for bit too", "[checkpoint]") {
  TempDir dir("other");
  round_trip_other_policies<bdem::BruteForce<double>>(dir.path);
  round_trip_other_policies<bdem::LinkedCells<double>>(dir.path);
}
