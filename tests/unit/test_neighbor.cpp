// Neighbor searches: BruteForce, LinkedCells and VerletList (full and half layout) must report
// exactly the same touching pairs, on random polydisperse packings (static and in motion), and
// the Verlet lists must hold every pair within r_i + r_j + skin after each rebuild.
#include <bdem/bdem.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <utility>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;
using bdem::Index;
using Pair = std::pair<Index, Index>;

constexpr double kDensity = 2600.0;

/// Runs the enclosed code with n OpenMP threads and restores the previous setting. The motion
/// tests run serially: a thousand particles gain nothing from threads, while every parallel loop
/// pays a fork/join (milliseconds per step when the machine is oversubscribed). The parallel
/// Verlet rebuild is covered by the static tests, which keep the default thread count.
using bdem::ScopedThreads;

template <class N>
struct BoxConfig : bdem::DefaultConfig<double> {
  using neighbor = N;
  using body_force = bdem::NoBodyForce<double>;
};
template <class N>
struct GravityBoxConfig : bdem::DefaultConfig<double> {
  using neighbor = N;
};

/// Mean of r^3 for r uniform in [a, b].
double mean_r3(double a, double b) { return (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a)); }

/// Edge of the cubic box that gives solid fraction phi for n spheres with r uniform in [a, b].
double box_edge(std::size_t n, double a, double b, double phi) {
  return std::cbrt(double(n) * 4.0 / 3.0 * bdem::pi<double> * mean_r3(a, b) / phi);
}

/// Random positions in [0, L]^3, radii uniform in [rmin, ratio rmin]. Many pairs overlap. About
/// 5 % of the particles touch a face of the box (centre exactly r from it), a few sit in corners,
/// and a few are placed exactly on top of another particle (distance zero).
bdem::System<double> random_overlapping_system(std::size_t n, double rmin, double ratio, double phi,
                                               std::uint64_t seed, double& L) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double rmax = ratio * rmin;
  L = box_edge(n, rmin, rmax, phi);
  bdem::System<double> s;
  s.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = rmin + (rmax - rmin) * u01(rng);
    Vec p(r + (L - 2 * r) * u01(rng), r + (L - 2 * r) * u01(rng), r + (L - 2 * r) * u01(rng));
    const double kind = u01(rng);
    if (kind < 0.05) {  // touching one face
      const int d = int(3 * u01(rng)) % 3;
      p[d] = u01(rng) < 0.5 ? r : L - r;
    } else if (kind < 0.06) {  // in a corner
      for (int d = 0; d < 3; ++d) p[d] = u01(rng) < 0.5 ? r : L - r;
    } else if (kind < 0.065 && i > 0) {  // exactly on top of an earlier particle
      p = s.x[std::size_t(u01(rng) * double(i)) % i];
    }
    s.add(p, r, kDensity);
  }
  return s;
}

/// Random sequential addition in [0, L]^3 rejecting overlaps above 5 % of the smaller radius, with
/// random velocities of magnitude up to vmax: a gas that starts without violent overlaps.
bdem::System<double> random_gas(std::size_t n, double rmin, double ratio, double phi, double vmax,
                                std::uint64_t seed, double& L) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double rmax = ratio * rmin;
  L = box_edge(n, rmin, rmax, phi);
  bdem::System<double> s;
  s.reserve(n);
  while (s.size() < n) {
    const double r = rmin + (rmax - rmin) * u01(rng);
    const Vec p(r + (L - 2 * r) * u01(rng), r + (L - 2 * r) * u01(rng), r + (L - 2 * r) * u01(rng));
    bool ok = true;
    for (std::size_t j = 0; j < s.size() && ok; ++j)
      ok = (p - s.x[j]).norm() > s.radius[j] + r - 0.05 * std::min(r, s.radius[j]);
    if (!ok) continue;
    Vec v(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
    v *= 2 * vmax / std::sqrt(3.0);
    s.add(p, r, kDensity, v);
  }
  return s;
}

/// Number of ordered pairs in exactly one of the two sorted lists (0 iff equal). Used instead of
/// comparing the vectors in CHECK, whose failure message would print thousands of pairs.
std::size_t difference(const std::vector<Pair>& a, const std::vector<Pair>& b) {
  std::vector<Pair> d;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  return d.size();  // multiset difference: a repeated pair counts too
}

/// The touching test of Simulator::for_each_contact, for the standalone searches below.
bool touching(const bdem::System<double>& s, Index i, Index j) {
  const Vec d = s.x[i] - s.x[j];
  const double rs = s.radius[i] + s.radius[j];
  return d.squaredNorm() < rs * rs;
}

bool removed(const bdem::System<double>& s, std::size_t i) { return (s.flags[i] & bdem::flag::removed) != 0; }

/// Reference: every ordered pair (i, j), i != j, both present, that touches. O(N^2), no library code.
std::vector<Pair> reference_pairs(const bdem::System<double>& s) {
  std::vector<Pair> out;
  const Index n = Index(s.size());
  for (Index i = 0; i < n; ++i) {
    if (removed(s, i)) continue;
    for (Index j = 0; j < n; ++j)
      if (j != i && !removed(s, j) && touching(s, i, j)) out.emplace_back(i, j);
  }
  return out;  // sorted by construction
}

/// Ordered touching pairs as a Simulator reports them through for_each_contact. Also checks that
/// the reported overlap and normal are consistent with the positions (tolerances: a few roundings
/// of quantities of size r ~ 1e-3 m, resp. of a unit vector); REQUIREs that once per call.
template <class Sim>
std::vector<Pair> simulator_pairs(const Sim& sim) {
  std::vector<Pair> out;
  const auto& s = sim.system();
  std::size_t bad = 0;
  for (Index i = 0; i < Index(s.size()); ++i) {
    if (removed(s, i)) continue;
    sim.for_each_contact(i, [&](Index j, double delta, const Vec& nrm) {
      out.emplace_back(i, j);
      const Vec d = s.x[i] - s.x[j];
      const bool coincident = d.squaredNorm() == 0;
      if (!(delta > 0) || std::abs(delta - (s.radius[i] + s.radius[j] - d.norm())) > 1e-15 ||
          std::abs(nrm.norm() - 1) > 1e-15 || (!coincident && (nrm - d.normalized()).norm() > 1e-12))
        ++bad;
    });
  }
  REQUIRE(bad == 0);
  std::sort(out.begin(), out.end());
  return out;
}

/// Candidate lists of a standalone search after update(s): checks that no candidate is i itself,
/// none is repeated and none is removed, and returns the touching ordered pairs.
template <class N>
std::vector<Pair> search_pairs(N& search, const bdem::System<double>& s, bool& list_ok) {
  search.update(s);
  std::vector<Pair> out;
  list_ok = true;
  std::vector<Index> seen(s.size(), Index(-1));  // seen[j] == i: j already listed for i
  std::vector<Index> touch;
  for (Index i = 0; i < Index(s.size()); ++i) {
    if (removed(s, i)) continue;
    touch.clear();
    search.for_each_candidate(i, [&](Index j) {
      if (j == i || j >= s.size() || removed(s, j) || seen[j] == i) {
        list_ok = false;
        return;
      }
      seen[j] = i;
      if (touching(s, i, j)) touch.push_back(j);
    });
    std::sort(touch.begin(), touch.end());
    for (Index j : touch) out.emplace_back(i, j);
  }
  return out;
}

/// Every pair listed by a Verlet list right after a rebuild lies within r_i + r_j + skin, and every
/// pair within that distance is listed. Relative tolerance 1e-12 on the cut-off: the list compares
/// squared distances with (r_i + skin + r_j)^2, rounded differently from this test.
template <class Sim>
void check_verlet_list_complete(const Sim& sim, double skin, int& missing, int& spurious, std::size_t& listed) {
  const auto& s = sim.system();
  const Index n = Index(s.size());
  std::vector<char> in_list(s.size());
  for (Index i = 0; i < n; ++i) {
    if (removed(s, i)) continue;
    std::fill(in_list.begin(), in_list.end(), 0);
    sim.neighbor().for_each_candidate(i, [&](Index j) {
      in_list[j] = 1;
      ++listed;
    });
    for (Index j = 0; j < n; ++j) {
      if (j == i || removed(s, j)) continue;
      const double dist = (s.x[i] - s.x[j]).norm();
      const double cut = s.radius[i] + s.radius[j] + skin;
      if (dist < cut * (1 - 1e-12) && !in_list[j]) ++missing;
      if (in_list[j] && !(dist < cut * (1 + 1e-12))) ++spurious;
    }
  }
}

/// Static comparison of the three searches on one system, through Simulator::for_each_contact and
/// through the searches used on their own.
void compare_static(bdem::System<double> sys, double L, double skin) {
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec::Constant(L), 1e3, 0.5);
  const auto ref = reference_pairs(sys);
  INFO("N = " << sys.size() << ", touching ordered pairs " << ref.size());
  REQUIRE(ref.size() > 4 * sys.size());  // dense: on average more than 4 contacts per particle

  bdem::Simulator<BoxConfig<bdem::BruteForce<double>>> bf(sys, {.neighbor = {}, .contact = {1e3, 0.5}, .walls = walls});
  bdem::Simulator<BoxConfig<bdem::LinkedCells<double>>> lc(sys, {.neighbor = {}, .contact = {1e3, 0.5}, .walls = walls});
  bdem::Simulator<BoxConfig<bdem::VerletList<double>>> vl(sys, {.neighbor = bdem::VerletList<double>(skin),
                                                                .contact = {1e3, 0.5}, .walls = walls});
  bdem::Simulator<BoxConfig<bdem::HalfVerletList<double>>> hl(sys, {.neighbor = bdem::HalfVerletList<double>(skin),
                                                                    .contact = {1e3, 0.5}, .walls = walls});
  bf.compute_forces();  // brings the searches up to date
  lc.compute_forces();
  vl.compute_forces();
  hl.compute_forces();
  CHECK(difference(simulator_pairs(bf), ref) == 0);
  CHECK(difference(simulator_pairs(lc), ref) == 0);
  CHECK(difference(simulator_pairs(vl), ref) == 0);
  CHECK(difference(simulator_pairs(hl), ref) == 0);
  // Every search yields the same forces. Relative tolerance 1e-12 of the particle's largest
  // pair-force scale: the per-particle sums run in different orders (a few roundings each).
  std::size_t force_mismatch = 0;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const Vec fr = bf.system().f[i];
    const double tol = 1e-12 * (fr.norm() + 1e3 * 1e-3);  // k * (1 mm): a typical pair force
    for (const Vec& fo : {lc.system().f[i], vl.system().f[i], hl.system().f[i]})
      if ((fo - fr).norm() > tol) ++force_mismatch;
  }
  CHECK(force_mismatch == 0);
  // The half layout stores each pair once, under its smaller index, and the reverse lists hold
  // exactly the other halves.
  std::size_t own = 0, bad_owner = 0, rev = 0, bad_rev = 0;
  const auto& h = hl.neighbor();
  for (Index i = 0; i < Index(sys.size()); ++i) {
    for (Index k = h.pair_begin(i); k < h.pair_end(i); ++k, ++own)
      if (!(h.partner(k) > i)) ++bad_owner;
    h.for_each_reverse(i, [&](Index k) {
      ++rev;
      if (h.partner(k) != i) ++bad_rev;
    });
  }
  CHECK(bad_owner == 0);
  CHECK(bad_rev == 0);
  CHECK(own == h.pair_count());
  CHECK(rev == h.pair_count());

  bool ok = false;
  bdem::BruteForce<double> b;
  CHECK(difference(search_pairs(b, sys, ok), ref) == 0);
  CHECK(ok);
  bdem::LinkedCells<double> c;
  CHECK(difference(search_pairs(c, sys, ok), ref) == 0);
  CHECK(ok);
  bdem::VerletList<double> v(skin);
  CHECK(difference(search_pairs(v, sys, ok), ref) == 0);
  CHECK(ok);
  bdem::HalfVerletList<double> hv(skin);
  CHECK(difference(search_pairs(hv, sys, ok), ref) == 0);
  CHECK(ok);

  int missing = 0, spurious = 0;
  std::size_t listed = 0;
  check_verlet_list_complete(vl, skin, missing, spurious, listed);
  CHECK(missing == 0);
  CHECK(spurious == 0);
  CHECK(listed > ref.size());  // the skin adds pairs beyond contact
  int missing_h = 0, spurious_h = 0;
  std::size_t listed_h = 0;
  check_verlet_list_complete(hl, skin, missing_h, spurious_h, listed_h);
  CHECK(missing_h == 0);
  CHECK(spurious_h == 0);
  CHECK(listed_h == listed);
  CHECK(listed_h == 2 * h.pair_count());
}

/// A gas of particles in a box with gravity, compressed by a top platen moving down at constant
/// speed (solid fraction ~0.2 -> 0.65, so contacts become dense and persistent), with a Verlet list
/// that rebuilds on its own. After every step its contacts are compared with LinkedCells
/// recomputed on the same positions, at 8 checkpoints also with the O(N^2) reference, and after
/// every 10th rebuild the list is checked to hold every pair within r_i + r_j + skin.
template <class List>
void compare_in_motion(std::size_t n, double ratio, std::size_t steps, std::uint64_t seed) {
  const ScopedThreads serial(1);
  const double rmin = 1e-3, k = 1e3, skin = 0.3 * rmin, dt = 2e-5;
  double L = 0;
  auto sys = random_gas(n, rmin, ratio, 0.3, 0.5, seed, L);
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec::Constant(L), k, 0.9);
  // The platen travels down to the height at which the solid fraction reaches 0.65 (the random
  // sequential addition under-samples large spheres, so the start is below 0.3; measure it).
  double volume = 0;
  for (double r : sys.radius) volume += bdem::sphere_volume(r);
  const double top_final = volume / (L * L * 0.65);
  const double vp = (L - top_final) / (double(steps) * dt);
  walls[walls.find("zmax")].velocity = Vec(0, 0, -vp);
  bdem::Simulator<GravityBoxConfig<List>> sim(std::move(sys),
                                              {.neighbor = List(skin), .contact = {k, 0.9}, .walls = walls});
  sim.set_time_step(dt);  // guard ~4e-5 s
  sim.compute_forces();

  bdem::LinkedCells<double> cells;
  std::size_t mismatches_cells = 0, mismatches_ref = 0, bad_lists = 0, checkpoints = 0;
  std::size_t touching_first = 0, touching_last = 0;
  int missing = 0, spurious = 0;
  std::size_t listed = 0, rebuilds_checked = 0;
  std::size_t last_rebuilds = sim.neighbor().rebuilds();
  for (std::size_t step = 1; step <= steps; ++step) {
    sim.step();
    const auto pairs = simulator_pairs(sim);
    if (step == 1) touching_first = pairs.size();
    touching_last = pairs.size();
    bool ok = true;
    if (difference(search_pairs(cells, sim.system(), ok), pairs) != 0) ++mismatches_cells;
    if (!ok) ++bad_lists;
    if (step % (steps / 8) == 0) {
      ++checkpoints;
      if (difference(reference_pairs(sim.system()), pairs) != 0) ++mismatches_ref;
    }
    const std::size_t rb = sim.neighbor().rebuilds();
    if (rb != last_rebuilds && (rb % 10 == 0)) {
      check_verlet_list_complete(sim, skin, missing, spurious, listed);
      ++rebuilds_checked;
    }
    last_rebuilds = rb;
  }
  const auto& s = sim.system();
  double vmax = 0;
  for (const auto& v : s.v) vmax = std::max(vmax, v.norm());
  const double top = sim.walls()[sim.walls().find("zmax")].point.z();
  INFO("N = " << n << ", ratio 1:" << ratio << ", " << steps << " steps, " << sim.neighbor().rebuilds()
              << " Verlet rebuilds, mean list length " << sim.neighbor().mean_list_length()
              << ", touching ordered pairs first/last step " << touching_first << "/" << touching_last
              << ", max |v| " << vmax << " m/s");
  CHECK(mismatches_cells == 0);
  CHECK(bad_lists == 0);
  CHECK(checkpoints >= 8);
  CHECK(mismatches_ref == 0);
  CHECK(rebuilds_checked >= 2);
  CHECK(missing == 0);
  CHECK(spurious == 0);
  // The test is only meaningful if the list was rebuilt many times by motion and the packing got
  // dense: at the end more than 1.5 contacts per particle (ordered pairs count each contact twice).
  CHECK(sim.neighbor().rebuilds() >= 20);
  CHECK(touching_last >= 3 * n);
  // Nobody escaped the box (walls work, time step fine): a sanity check of the run itself.
  std::size_t outside = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!((s.x[i].array() > 0).all() && s.x[i].x() < L && s.x[i].y() < L && s.x[i].z() < top)) ++outside;
  CHECK(outside == 0);
}

}  // namespace

TEST_CASE("Brute force, linked cells and Verlet lists find the same contacts in a random packing (radii 1:3)",
          "[neighbor]") {
  double L = 0;
  auto sys = random_overlapping_system(3000, 1e-3, 3.0, 0.6, 12345, L);
  compare_static(std::move(sys), L, 0.2e-3);
}

TEST_CASE("Brute force, linked cells and Verlet lists find the same contacts with extreme polydispersity (radii 1:5)",
          "[neighbor]") {
  double L = 0;
  auto sys = random_overlapping_system(3000, 1e-3, 5.0, 0.6, 777, L);
  compare_static(std::move(sys), L, 0.2e-3);
}

TEST_CASE("The searches agree on degenerate geometries: a flat layer, a line and a far outlier", "[neighbor]") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  bdem::System<double> layer, line, outlier;
  for (int i = 0; i < 1000; ++i) {
    const double r = 1e-3 * (1 + 2 * u01(rng));
    // One cell thick in z: the grid has a single layer, neighbour ranges are clamped.
    layer.add(Vec(0.06 * u01(rng), 0.06 * u01(rng), 0.0), r, kDensity);
    line.add(Vec(0.5 * u01(rng), 0, 0), r, kDensity);
    // A cloud plus one particle 1000 box lengths away: the cell count cap enlarges the cells.
    outlier.add(i == 0 ? Vec(30.0, -20.0, 10.0) : Vec(0.03 * u01(rng), 0.03 * u01(rng), 0.03 * u01(rng)), r, kDensity);
  }
  for (auto* s : {&layer, &line, &outlier}) {
    const auto ref = reference_pairs(*s);
    REQUIRE(ref.size() > 0);
    bool ok = false;
    bdem::BruteForce<double> b;
    bdem::LinkedCells<double> c;
    bdem::VerletList<double> v(0.2e-3);
    bdem::HalfVerletList<double> hv(0.2e-3);
    CHECK(difference(search_pairs(hv, *s, ok), ref) == 0);
    CHECK(ok);
    CHECK(difference(search_pairs(b, *s, ok), ref) == 0);
    CHECK(ok);
    CHECK(difference(search_pairs(c, *s, ok), ref) == 0);
    CHECK(ok);
    CHECK(difference(search_pairs(v, *s, ok), ref) == 0);
    CHECK(ok);
  }
}

TEST_CASE("The searches keep finding the same contacts while particles move (radii 1:3)", "[neighbor][motion]") {
  SECTION("full Verlet lists") { compare_in_motion<bdem::VerletList<double>>(1000, 3.0, 2500, 2024); }
  SECTION("half Verlet lists") { compare_in_motion<bdem::HalfVerletList<double>>(1000, 3.0, 2500, 2024); }
}

TEST_CASE("The searches keep finding the same contacts while particles move (radii 1:5)", "[neighbor][motion]") {
  SECTION("full Verlet lists") { compare_in_motion<bdem::VerletList<double>>(800, 5.0, 2500, 4242); }
  SECTION("half Verlet lists") { compare_in_motion<bdem::HalfVerletList<double>>(800, 5.0, 2500, 4242); }
}

TEST_CASE("The Verlet list stays complete while particles grow", "[neighbor][growth]") {
  // Stone inflation: radii grow in place. The rebuild criterion must count radius growth, not only
  // displacement: without it, grown pairs would be missed. The contact and wall springs are made
  // negligible (1e-6 N/m: the particles move by < 1e-9 m) so that only growth can trigger a rebuild.
  const ScopedThreads serial(1);
  double L = 0;
  auto sys = random_gas(1000, 1e-3, 3.0, 0.3, 0.0, 31, L);
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec::Constant(L), 1e-6, 0.5);
  bdem::Simulator<BoxConfig<bdem::VerletList<double>>> sim(
      std::move(sys), {.neighbor = bdem::VerletList<double>(0.3e-3), .contact = {1e-6, 0.5}, .walls = walls});
  sim.set_time_step(1e-5);
  sim.compute_forces();
  const std::vector<Vec> x0 = sim.system().x;
  const std::size_t rb0 = sim.neighbor().rebuilds();
  std::size_t mismatches = 0, mismatches_ref = 0, max_pairs = 0;
  bdem::LinkedCells<double> cells;
  for (int step = 1; step <= 300; ++step) {
    auto& s = sim.mutable_system();
    for (Index i = 0; i < Index(s.size()); ++i) s.set_radius(i, s.radius[i] * 1.001);  // x1.35 in total
    sim.step();
    const auto pairs = simulator_pairs(sim);
    max_pairs = std::max(max_pairs, pairs.size());
    bool ok = true;
    if (difference(search_pairs(cells, sim.system(), ok), pairs) != 0 || !ok) ++mismatches;
    if (step % 50 == 0 && difference(reference_pairs(sim.system()), pairs) != 0) ++mismatches_ref;
  }
  double moved = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) moved = std::max(moved, (sim.system().x[i] - x0[i]).norm());
  INFO("rebuilds during growth " << sim.neighbor().rebuilds() - rb0 << ", max touching ordered pairs " << max_pairs
                                 << ", max displacement " << moved << " m");
  CHECK(mismatches == 0);
  CHECK(mismatches_ref == 0);
  CHECK(moved < 1e-3 * 0.3e-3);                  // displacement far below the skin: growth did it
  CHECK(sim.neighbor().rebuilds() - rb0 >= 3);  // growth alone triggered rebuilds
  CHECK(max_pairs > 2000);                        // and created many new contacts (> 1 per particle)
}

TEST_CASE("A particle flagged removed stops interacting at once with every neighbor search",
          "[neighbor][removed]") {
  // KNOWN HEADER BUG (reported): neighbor/verlet_list.hpp. VerletList (both layouts) drops removed
  // particles only when it rebuilds; for_each_candidate() and the half-layout pair lists do not
  // check flag::removed (BruteForce and LinkedCells do), setting the flag does not trigger a
  // rebuild, and Simulator offers no way to call invalidate(). Until the next rebuild the removed
  // particle still pushes its neighbours.
  double L = 0;
  auto sys = random_overlapping_system(500, 1e-3, 3.0, 0.5, 5, L);
  bdem::Simulator<BoxConfig<bdem::BruteForce<double>>> bf(sys, {.neighbor = {}, .contact = {1e3, 0.5}});
  bdem::Simulator<BoxConfig<bdem::LinkedCells<double>>> lc(sys, {.neighbor = {}, .contact = {1e3, 0.5}});
  bdem::Simulator<BoxConfig<bdem::VerletList<double>>> vl(sys, {.neighbor = bdem::VerletList<double>(1e-3),
                                                                .contact = {1e3, 0.5}});
  bdem::Simulator<BoxConfig<bdem::HalfVerletList<double>>> hl(sys, {.neighbor = bdem::HalfVerletList<double>(1e-3),
                                                                    .contact = {1e3, 0.5}});
  // Build every search once with everybody present, then take every 7th particle out.
  bf.compute_forces();
  lc.compute_forces();
  vl.compute_forces();
  hl.compute_forces();
  for (auto* set : {&bf.mutable_system(), &lc.mutable_system(), &vl.mutable_system(), &hl.mutable_system()})
    for (std::size_t i = 0; i < set->size(); i += 7) set->flags[i] |= bdem::flag::removed;
  bf.compute_forces();
  lc.compute_forces();
  vl.compute_forces();
  hl.compute_forces();
  const auto ref = reference_pairs(bf.system());
  CHECK(difference(simulator_pairs(bf), ref) == 0);
  CHECK(difference(simulator_pairs(lc), ref) == 0);
  CHECK(difference(simulator_pairs(vl), ref) == 0);
  CHECK(difference(simulator_pairs(hl), ref) == 0);
  // Forces on the remaining particles are the same. Tolerance 1e-12 of the force scale (the
  // particle's force plus a typical pair force k * 1 mm): the per-particle sums run in different
  // orders, a few roundings each.
  std::size_t differ = 0;
  for (std::size_t i = 0; i < bf.system().size(); ++i) {
    if (removed(bf.system(), i)) continue;
    const Vec fr = bf.system().f[i];
    const double tol = 1e-12 * (fr.norm() + 1e3 * 1e-3);
    for (const Vec& fo : {lc.system().f[i], vl.system().f[i], hl.system().f[i]})
      if ((fo - fr).norm() > tol) ++differ;
  }
  CHECK(differ == 0);
}
