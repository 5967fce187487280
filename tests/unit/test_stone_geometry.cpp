// bdem-test-group: solids
// Convex hull and platen contact area (seed section 4), ellipsoid tangent-plane stones
// (seed section 3).
#include <bdem/data/system.hpp>
#include <bdem/generate/ellipsoid_stone.hpp>
#include <bdem/geometry/convex_hull.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using Catch::Matchers::Contains;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

namespace {

double kgon_area(int K, double r) { return 0.5 * K * r * r * std::sin(2 * pi / K); }

std::vector<V2> circle_points(V2 c, double r, int K, double phase = 0) {
  std::vector<V2> p;
  for (int k = 0; k < K; ++k) {
    const double t = phase + 2 * pi * k / K;
    p.emplace_back(c.x() + r * std::cos(t), c.y() + r * std::sin(t));
  }
  return p;
}

/// Face-centred cubic lattice of touching spheres of radius r filling [-h, h]^3 (shifted by
/// `offset`): solid fraction pi / (3 sqrt 2) = 0.7405 in the bulk.
bdem::System<double> fcc_packing(double r, double h, const V3& offset = V3::Zero()) {
  bdem::System<double> s;
  const double A = 2 * std::sqrt(2.0) * r;
  const int n = int(std::ceil(2 * h / A)) + 1;
  const V3 basis[4] = {V3(0, 0, 0), V3(0.5, 0.5, 0), V3(0.5, 0, 0.5), V3(0, 0.5, 0.5)};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          const V3 x = V3(-h, -h, -h) + A * (V3(i, j, k) + b) + offset;
          if ((x.array().abs() <= h).all()) s.add(x, r, 2650.0);
        }
  return s;
}

constexpr double fcc_fraction = pi / (3 * 1.4142135623730951);

}  // namespace

// ---------------------------------------------------------------------------------------------
// Convex hull
// ---------------------------------------------------------------------------------------------

TEST_CASE("hull of N points on a circle has the regular N-gon area (N/2) r^2 sin(2 pi/N)") {
  std::mt19937_64 rng(7);
  for (int N : {3, 4, 7, 64, 1000}) {
    const double r = 0.7;
    auto pts = circle_points(V2(1.3, -2.1), r, N, 0.3);
    std::shuffle(pts.begin(), pts.end(), rng);
    const auto h = bdem::convex_hull(pts);
    CAPTURE(N);
    CHECK(h.size() == std::size_t(N));
    CHECK(bdem::polygon_signed_area(h) > 0);  // counter-clockwise
    CHECK(bdem::convex_hull_area(pts) == Approx(kgon_area(N, r)).epsilon(1e-12));
  }
}

TEST_CASE("hull of four circles at the corners of a square") {
  // Hull of the union of translates of a convex K-gon Q by the corners of an axis-aligned
  // square of side s = the Minkowski sum square + Q, area s^2 + s (w_x + w_y) + A(Q), where
  // w_x, w_y are the widths of Q. With K divisible by 4 and a vertex at angle 0, w_x = w_y = 2r:
  // exactly s^2 + 4 s r + (K/2) r^2 sin(2 pi/K). Continuum limit (K -> inf): s^2 + 4 s r + pi r^2;
  // for any phase of the K-gon, w >= 2 r cos(pi/K), so the K-point hull is within
  // 4 s r (1 - cos(pi/K)) + (pi r^2 - A_K) below the limit (and never above it).
  const double s = 0.03, r = 0.004;
  const double limit = s * s + 4 * s * r + pi * r * r;
  for (int K : {4, 8, 32, 128}) {
    std::vector<V2> pts;
    for (V2 c : {V2(0, 0), V2(s, 0), V2(s, s), V2(0, s)}) {
      auto q = circle_points(c, r, K);
      pts.insert(pts.end(), q.begin(), q.end());
    }
    CAPTURE(K);
    const double exact_k = s * s + 4 * s * r + kgon_area(K, r);
    CHECK(bdem::convex_hull_area(pts) == Approx(exact_k).epsilon(1e-12));
    // Arbitrary phase: bounded by the discretisation error.
    pts.clear();
    for (V2 c : {V2(0, 0), V2(s, 0), V2(s, s), V2(0, s)}) {
      auto q = circle_points(c, r, K, 0.123);
      pts.insert(pts.end(), q.begin(), q.end());
    }
    const double a = bdem::convex_hull_area(pts);
    const double bound = 4 * s * r * (1 - std::cos(pi / K)) + (pi * r * r - kgon_area(K, r));
    CHECK(a <= limit * (1 + 1e-12));
    CHECK(a >= limit - bound * (1 + 1e-9));
  }
  // K = 32: the discretisation error bound is 0.3 % of the limit for this square.
  CHECK(4 * s * r * (1 - std::cos(pi / 32)) + (pi * r * r - kgon_area(32, r)) < 0.003 * limit);
}

TEST_CASE("hull: collinear and duplicate points, degenerate inputs, order independence") {
  // Points on a line (with duplicates): the two end points, area 0.
  std::vector<V2> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0.5 + i * 0.1, 1.0 - i * 0.2);
  line.push_back(line[3]);
  line.push_back(line[0]);
  const auto hl = bdem::convex_hull(line);
  REQUIRE(hl.size() == 2);
  CHECK(hl[0] == line[0]);
  CHECK(hl[1] == line[9]);
  CHECK(bdem::convex_hull_area(line) == 0.0);

  // A unit square with points on its edges, repeated corners and interior points: 4 corners.
  std::vector<V2> sq{V2(0, 0), V2(1, 0), V2(1, 1), V2(0, 1)};
  for (int i = 1; i < 10; ++i) {
    const double t = i / 10.0;
    sq.emplace_back(t, 0);
    sq.emplace_back(1, t);
    sq.emplace_back(t, 1);
    sq.emplace_back(0, t);
    sq.emplace_back(t, 0.5 * t + 0.2);
  }
  sq.emplace_back(0, 0);
  sq.emplace_back(1, 1);
  std::mt19937_64 rng(3);
  const auto h1 = bdem::convex_hull(sq);
  std::shuffle(sq.begin(), sq.end(), rng);
  const auto h2 = bdem::convex_hull(sq);
  REQUIRE(h1.size() == 4);
  CHECK(h1 == h2);
  CHECK(h1[0] == V2(0, 0));  // lexicographically smallest first, then counter-clockwise
  CHECK(h1[1] == V2(1, 0));
  CHECK(h1[2] == V2(1, 1));
  CHECK(h1[3] == V2(0, 1));
  CHECK(bdem::convex_hull_area(sq) == Approx(1.0).epsilon(1e-15));

  CHECK(bdem::convex_hull(std::vector<V2>{}).empty());
  CHECK(bdem::convex_hull(std::vector<V2>{V2(1, 2), V2(1, 2)}).size() == 1);
  CHECK(bdem::convex_hull_area(std::vector<V2>{V2(1, 2), V2(3, 4)}) == 0.0);
  CHECK_THROWS_AS(bdem::convex_hull(std::vector<V2>{V2(0, 0), V2(NAN, 1), V2(1, 1)}), bdem::InvalidParameter);
}

// ---------------------------------------------------------------------------------------------
// Contact area
// ---------------------------------------------------------------------------------------------

TEST_CASE("contact_area of a single particle is the K-gon area ~ pi r^2") {
  const double r = 0.0023;
  for (int K : {8, 32}) {
    const auto c = bdem::contact_area<double>(V3(0.3, -1.0, 2.0), {V3(0.01, 0.02, 0.03)}, {r}, K);
    CAPTURE(K);
    CHECK(c.particles == 1);
    CHECK(c.hull_vertices == std::size_t(K));
    CHECK(c.hull_area == Approx(kgon_area(K, r)).epsilon(1e-12));
    CHECK(c.circle_area == Approx(pi * r * r).epsilon(1e-15));
  }
  const auto c32 = bdem::contact_area<double>(V3(0, 0, 1), {V3::Zero()}, {r});  // default K = 32
  CHECK(c32.ratio() == Approx(32 * std::sin(2 * pi / 32) / (2 * pi)).epsilon(1e-12));  // 0.99359
  CHECK(c32.ratio() > 0.993);
  CHECK(c32.equivalent_radius() == Approx(r * std::sqrt(c32.ratio())).epsilon(1e-12));
}

TEST_CASE("contact_area on a tilted plane: square of particles, projection, touching selection") {
  // Four particles at the corners of a square lying in a tilted plane, at different heights
  // above it (the projection removes the height).
  const V3 n = V3(1, 2, 2).normalized();
  const auto [e1, e2] = bdem::plane_basis<double>(n);
  CHECK(std::abs(e1.dot(n)) < 1e-15);
  CHECK(std::abs(e2.dot(n)) < 1e-15);
  CHECK(e1.cross(e2).isApprox(n, 1e-14));
  // The square's axes are not aligned with (e1, e2): the area lies between the K-point bounds.
  const V3 u = (0.6 * e1 + 0.8 * e2), v = n.cross(u);
  const double s = 0.03, r = 0.004;
  std::vector<V3> c;
  std::vector<double> rr;
  const double heights[4] = {0.001, -0.002, 0.0005, 0.003};
  const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int q = 0; q < 4; ++q) {
    c.push_back(V3(0.1, 0.2, 0.3) + s * corner[q][0] * u + s * corner[q][1] * v + heights[q] * n);
    rr.push_back(r);
  }
  const int K = 32;
  const auto a = bdem::contact_area(n, c, rr, K);
  const double limit = s * s + 4 * s * r + pi * r * r;
  const double bound = 4 * s * r * (1 - std::cos(pi / K)) + (pi * r * r - kgon_area(K, r));
  CHECK(a.hull_area <= limit * (1 + 1e-12));
  CHECK(a.hull_area >= limit - bound * (1 + 1e-9));
  CHECK(a.circle_area == Approx(4 * pi * r * r));
  CHECK(a.ratio() == Approx(limit / (4 * pi * r * r)).epsilon(0.003));

  // Through a System: only the particles overlapping the plane z = 0 (normal +z) count.
  bdem::System<double> sys;
  sys.add(V3(0, 0, 0.0019), 0.002, 2650);   // overlaps by 0.1 mm
  sys.add(V3(0.01, 0, 0.0015), 0.002, 2650);  // overlaps
  sys.add(V3(0.02, 0, 0.0021), 0.002, 2650);  // 0.1 mm gap: not a contact
  sys.add(V3(0.05, 0, 0.01), 0.002, 2650);    // far
  const auto idx = bdem::particles_touching_plane(sys, V3::Zero(), V3(0, 0, 1));
  CHECK(idx == std::vector<bdem::Index>{0, 1});
  CHECK(bdem::particles_touching_plane(sys, V3::Zero(), V3(0, 0, 1), 0.00011).size() == 3);
  const auto ca = bdem::contact_area(sys, V3::Zero(), V3(0, 0, 1), 32);
  CHECK(ca.particles == 2);
  // Two circles of radius r at distance L: the stadium's K-point area L 2 r + A_K exactly
  // (the distance is along e1 or e2, which K = 32 points resolve exactly).
  CHECK(ca.hull_area == Approx(0.01 * 0.004 + kgon_area(32, 0.002)).epsilon(1e-12));

  CHECK_THROWS_AS(bdem::contact_area<double>(V3(0, 0, 1), {V3::Zero()}, {}), bdem::InvalidParameter);
  CHECK_THROWS_AS(bdem::contact_area<double>(V3(0, 0, 1), {V3::Zero()}, {-1.0}), bdem::InvalidParameter);
  CHECK_THROWS_AS(bdem::contact_area<double>(V3(0, 0, 0), {V3::Zero()}, {1.0}), bdem::InvalidParameter);
  CHECK_THROWS_AS(bdem::contact_area<double>(V3(0, 0, 1), {V3::Zero()}, {1.0}, 2), bdem::InvalidParameter);
  const auto none = bdem::contact_area<double>(V3(0, 0, 1), {}, {});
  CHECK(none.hull_area == 0.0);
  CHECK(none.ratio() == 0.0);
}

// ---------------------------------------------------------------------------------------------
// Stones
// ---------------------------------------------------------------------------------------------

TEST_CASE("stone parameters: semi-axes from the equivalent diameter, validation") {
  bdem::StoneParams p;
  const V3 ax = p.semi_axes();
  CHECK(ax[0] == Approx(0.03125));
  CHECK(ax[1] == Approx(0.025));
  CHECK(ax[2] == Approx(0.020));
  CHECK(2 * std::cbrt(ax.prod()) == Approx(p.size));
  CHECK_NOTHROW(p.validate());
  auto bad = [](auto mutate) {
    bdem::StoneParams q;
    mutate(q);
    return q;
  };
  CHECK_THROWS_WITH(bad([](auto& q) { q.size = 0; }).validate(), Contains("stone_size"));
  CHECK_THROWS_WITH(bad([](auto& q) { q.aspect_ba = 1.2; }).validate(), Contains("stone_aspect_ba"));
  CHECK_THROWS_WITH(bad([](auto& q) { q.aspect_cb = 0; }).validate(), Contains("stone_aspect_cb"));
  CHECK_THROWS_WITH(bad([](auto& q) { q.angle_perturbation = 1.0; }).validate(), Contains("stone_angle_perturbation"));
  CHECK_THROWS_WITH(bad([](auto& q) { q.normal_perturbation = -0.1; }).validate(), Contains("stone_normal_perturbation"));
  CHECK_THROWS_WITH(bad([](auto& q) { q.passes = 0; }).validate(), Contains("stone_passes"));
  std::mt19937_64 rng(1);
  CHECK_THROWS_AS(bdem::make_stone(bad([](auto& q) { q.passes = 0; }), rng), bdem::InvalidParameter);
}

TEST_CASE("zero perturbation gives the box circumscribing the ellipsoid, twice") {
  bdem::StoneParams p;
  p.angle_perturbation = 0;
  p.normal_perturbation = 0;
  p.passes = 2;
  const V3 ax = p.semi_axes();
  for (bool random : {false, true}) {
    p.random_orientation = random;
    std::mt19937_64 rng(42);
    const V3 centre(0.1, -0.2, 0.05);
    const auto s = bdem::make_stone(p, rng, centre);
    REQUIRE(s.planes.size() == 12);
    CAPTURE(random);
    for (int k = 0; k < 6; ++k) {
      const int i = k / 2;
      const double sign = k % 2 == 0 ? 1.0 : -1.0;
      const V3 nb = sign * V3::Unit(i);
      // Body-frame plane: sign * x_i <= semi-axis i.
      CHECK((s.axes.transpose() * s.planes[k].normal - nb).norm() < 1e-14);
      CHECK(s.planes[k].offset - s.planes[k].normal.dot(centre) == Approx(ax[i]).epsilon(1e-14));
      CHECK(s.planes[k + 6].normal == s.planes[k].normal);  // second pass: the same 6 planes
      CHECK(s.planes[k + 6].offset == s.planes[k].offset);
      CHECK(s.shifts[k] == 0.0);
      CHECK((s.surface_points[k] - centre - s.axes * (sign * ax[i] * V3::Unit(i))).norm() < 1e-14);
    }
    if (!random) CHECK(s.axes == Eigen::Matrix3d::Identity());
    CHECK((s.axes.transpose() * s.axes - Eigen::Matrix3d::Identity()).norm() < 1e-14);
    CHECK(s.axes.determinant() == Approx(1.0));
    const auto P = bdem::stone_polytope(s);
    CHECK(P.face_count == 6);  // duplicates have no face of their own
    CHECK(P.volume == Approx(8 * ax.prod()).epsilon(1e-12));
    CHECK(P.surface_area == Approx(8 * (ax[0] * ax[1] + ax[1] * ax[2] + ax[0] * ax[2])).epsilon(1e-12));
    CHECK(P.max_radius == Approx(ax.norm()).epsilon(1e-12));
    CHECK(s.contains(V3(centre + s.axes * (0.99 * ax))));
    CHECK_FALSE(s.contains(V3(centre + s.axes * (1.01 * ax))));
    CHECK(s.signed_distance(V3(centre + s.axes * V3(ax[0] + 0.001, 0, 0))) == Approx(0.001).epsilon(1e-9));
  }
}

TEST_CASE("stones are reproducible from a seed and differ between seeds") {
  const bdem::StoneParams p;
  auto planes = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    return bdem::make_stone(p, rng).planes;
  };
  const auto a = planes(11), b = planes(11), c = planes(12);
  REQUIRE(a.size() == 12);
  bool all_same = true, any_same = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    all_same = all_same && a[k].normal == b[k].normal && a[k].offset == b[k].offset;
    any_same = any_same || (a[k].normal - c[k].normal).norm() < 1e-6;
  }
  CHECK(all_same);
  CHECK_FALSE(any_same);
  // Consecutive stones from one generator differ too.
  std::mt19937_64 rng(5);
  const auto s1 = bdem::make_stone(p, rng), s2 = bdem::make_stone(p, rng);
  CHECK((s1.planes[0].normal - s2.planes[0].normal).norm() > 1e-6);
  // The orientation flag changes only the rotation: the body-frame planes are the same.
  bdem::StoneParams q = p;
  q.random_orientation = false;
  std::mt19937_64 r1(9), r2(9);
  const auto sr = bdem::make_stone(p, r1), sa = bdem::make_stone(q, r2);
  for (std::size_t k = 0; k < 12; ++k) {
    CHECK((sr.axes.transpose() * sr.planes[k].normal - sa.planes[k].normal).norm() < 1e-13);
    CHECK(sr.planes[k].offset == Approx(sa.planes[k].offset).epsilon(1e-13));
  }
}

TEST_CASE("perturbed stone planes: base points on the ellipsoid, tangent normals, shift bounds") {
  const bdem::StoneParams p;  // angle 0.35 rad, shift <= 10 % of h, 2 passes
  std::mt19937_64 rng(2024);
  for (int rep = 0; rep < 20; ++rep) {
    const V3 centre(0.01 * rep, 0, 0);
    const auto s = bdem::make_stone(p, rng, centre);
    REQUIRE(s.planes.size() == 12);
    const V3 ax(s.a, s.b, s.c);
    for (std::size_t k = 0; k < 12; ++k) {
      const V3 pb = s.axes.transpose() * (s.surface_points[k] - centre);  // body frame
      CHECK(pb.cwiseQuotient(ax).squaredNorm() == Approx(1.0).epsilon(1e-12));  // on the ellipsoid
      // Parametric angle from its axis is exactly the perturbation.
      const int i = int(k % 6) / 2;
      const double sign = k % 2 == 0 ? 1.0 : -1.0;
      CHECK(std::acos(sign * pb[i] / ax[i]) == Approx(p.angle_perturbation).epsilon(1e-9));
      const V3 nb = s.axes.transpose() * s.planes[k].normal;
      CHECK(nb.isApprox(pb.cwiseQuotient(ax.cwiseProduct(ax)).normalized(), 1e-12));
      const double h = nb.dot(pb);
      CHECK(std::abs(s.shifts[k]) <= p.normal_perturbation * h * (1 + 1e-12));
      CHECK(s.planes[k].signed_distance(s.surface_points[k]) == Approx(-s.shifts[k]).margin(1e-15));
    }
    const auto P = bdem::stone_polytope(s);
    CHECK(P.face_count >= 6);
    CHECK(P.face_count <= 12);
    CHECK(s.contains(centre));
  }
}

TEST_CASE("exact polytope volume agrees with grid sampling") {
  std::mt19937_64 rng(77);
  bdem::StoneParams p;
  for (int rep = 0; rep < 3; ++rep) {
    const auto s = bdem::make_stone(p, rng);
    const auto P = bdem::stone_polytope(s);
    const int n = 72;
    const V3 d = (P.hi - P.lo) / n;
    long inside = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          inside += s.contains(V3(P.lo + d.cwiseProduct(V3(i + 0.5, j + 0.5, k + 0.5)))) ? 1 : 0;
    const double vg = double(inside) * d.prod();
    // Grid error ~ (surface cells) / (volume cells) ~ 6/n: with 72^3 points, < 1 %.
    CAPTURE(rep, P.volume, vg);
    CHECK(vg == Approx(P.volume).epsilon(0.01));
    // Every face vertex lies on its plane and inside all others.
    for (std::size_t j = 0; j < s.planes.size(); ++j)
      for (const auto& v : P.faces[j]) {
        CHECK(std::abs(s.planes[j].signed_distance(v)) < 1e-12);
        CHECK(s.signed_distance(v) < 1e-12);
      }
  }
}

TEST_CASE("cut_stone: every kept particle satisfies all 12 inequalities, no other does") {
  const double r = 0.0025, h = 0.055;
  const auto pack = fcc_packing(r, h);
  std::mt19937_64 rng(99);
  bdem::StoneParams p;
  p.size = 0.03;
  const auto s = bdem::make_stone(p, rng, V3(0.001, -0.002, 0.0005));
  REQUIRE(s.planes.size() == 12);
  REQUIRE(bdem::stone_polytope(s).max_radius + r < h);  // the packing covers the stone
  for (auto mode : {bdem::StoneCut::centre_inside, bdem::StoneCut::sphere_inside}) {
    const auto idx = bdem::cut_stone(pack, s, mode);
    const double margin = mode == bdem::StoneCut::sphere_inside ? r : 0.0;
    CHECK(std::is_sorted(idx.begin(), idx.end()));
    std::vector<char> kept(pack.size(), 0);
    for (auto i : idx) kept[i] = 1;
    std::size_t bad = 0;
    for (std::size_t i = 0; i < pack.size(); ++i) {
      bool all = true;
      for (const auto& h : s.planes) all = all && h.normal.dot(pack.x[i]) <= h.offset - margin;
      if (all != bool(kept[i])) ++bad;
    }
    CHECK(bad == 0);
    CHECK(idx.size() > 100);
  }
  const auto ci = bdem::cut_stone(pack, s);  // default: centre inside
  const auto si = bdem::cut_stone(pack, s, bdem::StoneCut::sphere_inside);
  CHECK(si.size() < ci.size());
  CHECK(std::includes(ci.begin(), ci.end(), si.begin(), si.end()));
  // Removed particles are skipped.
  auto pack2 = pack;
  pack2.flags[ci.front()] |= bdem::flag::removed;
  CHECK(bdem::cut_stone(pack2, s).size() == ci.size() - 1);
}

TEST_CASE("particle count follows fit_stone_to_particle_count") {
  // FCC packing of radius 2.5 mm: number density phi / v. Target N = 300 per stone. Stones at
  // random centres within a lattice cell and random orientations. Tolerances: the mean count of
  // 24 stones within 4 standard errors (measured spread of the counts) + 2 % (the fit's
  // 256-stone Monte Carlo estimate of E[V], ~0.6 %, and the lattice's discreteness); each stone's
  // count within 8 % of density x its own exact polytope (inner polytope) volume.
  const double r = 0.0025, h = 0.06;
  const double v = bdem::sphere_volume(r);
  const auto pack = fcc_packing(r, h);
  const double N = 300;
  for (auto mode : {bdem::StoneCut::centre_inside, bdem::StoneCut::sphere_inside}) {
    bdem::StoneParams p;  // 50 mm: ~ 1000 particles at this radius
    const auto fit = bdem::fit_stone_to_particle_count(N, v, fcc_fraction, p, mode);
    CAPTURE(int(mode), fit.stone_size, fit.length_scale, fit.particles_at_size);
    CHECK(fit.stone_size < p.size);
    CHECK(fit.length_scale == Approx(p.size / fit.stone_size));
    CHECK(fit.particles_at_size > N);
    CHECK(fit.expected_volume * fcc_fraction / v == Approx(N).epsilon(1e-6));
    if (mode == bdem::StoneCut::centre_inside)  // pure volume scaling
      CHECK(fit.particles_at_size * std::pow(fit.length_scale, -3) == Approx(N).epsilon(1e-9));
    p.size = fit.stone_size;

    std::mt19937_64 rng(31);
    const double A = 2 * std::sqrt(2.0) * r;
    const int stones = 24;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < stones; ++k) {
      const V3 c = A * V3(bdem::detail::stone_uniform01(rng), bdem::detail::stone_uniform01(rng),
                          bdem::detail::stone_uniform01(rng));
      auto s = bdem::make_stone(p, rng, c);
      REQUIRE(bdem::stone_polytope(s).max_radius + r < h);
      const double n = double(bdem::cut_stone(pack, s, mode).size());
      auto inner = s.planes;
      if (mode == bdem::StoneCut::sphere_inside)
        for (auto& h : inner) h.offset -= r;
      const double expect = fcc_fraction / v * bdem::polytope_of(inner, c).volume;
      CAPTURE(k, n, expect);
      CHECK(n == Approx(expect).epsilon(0.08));
      sum += n;
      sum2 += n * n;
    }
    const double mean = sum / stones;
    const double sd = std::sqrt((sum2 - stones * mean * mean) / (stones - 1));
    CAPTURE(mean, sd);
    CHECK(std::abs(mean - N) <= 4 * sd / std::sqrt(double(stones)) + 0.02 * N);
  }
  CHECK_THROWS_AS(bdem::fit_stone_to_particle_count(0, 1e-9, 0.6, bdem::StoneParams{}), bdem::InvalidParameter);
  CHECK_THROWS_AS(bdem::fit_stone_to_particle_count(100, 1e-9, 1.5, bdem::StoneParams{}), bdem::InvalidParameter);
}

TEST_CASE("descriptors of a cube and of a sphere-like stone are sane") {
  const double r = 0.0025, h = 0.06;
  const auto pack = fcc_packing(r, h);
  {  // Cube of side 30 mm (aspect 1, no perturbation), randomly oriented: a cube aligned with
     // the lattice would hold a quantised count (364 instead of phi V / v = 306 here).
    bdem::StoneParams p;
    p.size = 0.03;
    p.aspect_ba = p.aspect_cb = 1;
    p.angle_perturbation = p.normal_perturbation = 0;
    std::mt19937_64 rng(1);
    const auto s = bdem::make_stone(p, rng, V3(0.0003, 0.0007, -0.0002));
    const auto idx = bdem::cut_stone(pack, s);
    const auto D = bdem::describe_stone(pack, idx, s);
    CAPTURE(D.particles, D.solid_fraction, D.elongation, D.flatness, D.axis_lengths.transpose());
    CHECK(D.particles == idx.size());
    CHECK(D.polytope_volume == Approx(0.03 * 0.03 * 0.03).epsilon(1e-12));
    CHECK(D.equivalent_diameter == Approx(0.03 * std::cbrt(6 / pi)).epsilon(1e-12));
    CHECK(D.polytope_faces == 6);
    CHECK(D.surviving_faces == 6);
    CHECK(D.solid_fraction == Approx(fcc_fraction).epsilon(0.06));
    CHECK(D.elongation > 0.95);
    CHECK(D.flatness > 0.95);
    // Second moments of a cube of side L: L^2/12 per axis -> equal-moment ellipsoid axis
    // 2 sqrt(5/12) L = 1.29 L (the cut is one particle spacing rough).
    CHECK(D.axis_lengths[0] == Approx(2 * std::sqrt(5.0 / 12.0) * 0.03).epsilon(0.06));
    CHECK((D.centroid - s.centre).norm() < r);
  }
  {  // Sphere-like stones: aspect 1 with the default perturbations, random orientation.
    bdem::StoneParams p;
    p.size = 0.03;
    p.aspect_ba = p.aspect_cb = 1;
    std::mt19937_64 rng(8);
    const int n = 8;
    double e = 0, f = 0;
    for (int k = 0; k < n; ++k) {
      const auto s = bdem::make_stone(p, rng);
      REQUIRE(bdem::stone_polytope(s).max_radius + r < h);
      const auto idx = bdem::cut_stone(pack, s);
      const auto D = bdem::describe_stone(pack, idx, s);
      CAPTURE(k, D.particles, D.equivalent_diameter, D.elongation, D.flatness, D.polytope_faces, D.surviving_faces,
              D.solid_fraction);
      // Tangent planes of a sphere of diameter 30 mm shifted by <= 10 %: the inscribed ball has
      // a diameter >= 0.9 size; the polytope is mostly smaller than the cube grown by 10 %.
      CHECK(D.equivalent_diameter > 0.9 * p.size);
      CHECK(D.equivalent_diameter < 1.1 * std::cbrt(6 / pi) * p.size);
      CHECK(D.solid_fraction == Approx(fcc_fraction).epsilon(0.08));
      CHECK(D.elongation > 0.5);
      CHECK(D.elongation <= 1.0);
      CHECK(D.flatness > 0.5);
      CHECK(D.flatness <= 1.0);
      CHECK(D.axis_lengths[0] >= D.axis_lengths[1]);
      CHECK(D.axis_lengths[1] >= D.axis_lengths[2]);
      CHECK(D.polytope_faces >= 6);
      CHECK(D.polytope_faces <= 12);
      CHECK(D.surviving_faces >= 6);
      CHECK(D.surviving_faces <= D.polytope_faces);
      std::size_t owned = 0;
      for (auto c : D.face_particles) owned += c;
      CHECK(owned < D.particles);  // interior particles own no face
      CHECK(owned > D.particles / 10);
      e += D.elongation / n;
      f += D.flatness / n;
    }
    CHECK(e > 0.75);
    CHECK(f > 0.75);
  }
  {  // Default (elongated) stones: mean elongation and flatness near the aspect ratios 0.8, 0.8.
    bdem::StoneParams p;
    p.size = 0.03;
    std::mt19937_64 rng(4);
    double e = 0, f = 0;
    const int n = 8;
    for (int k = 0; k < n; ++k) {
      const auto s = bdem::make_stone(p, rng);
      REQUIRE(bdem::stone_polytope(s).max_radius + r < h);
      const auto D = bdem::describe_stone(pack, bdem::cut_stone(pack, s), s);
      e += D.elongation / n;
      f += D.flatness / n;
    }
    CAPTURE(e, f);
    CHECK(e == Approx(0.8).margin(0.1));
    CHECK(f == Approx(0.8).margin(0.1));
  }
  // Empty member list: polytope descriptors only.
  std::mt19937_64 rng(3);
  const auto s = bdem::make_stone(bdem::StoneParams{}, rng);
  const auto D = bdem::describe_stone(pack, {}, s);
  CHECK(D.particles == 0);
  CHECK(D.polytope_volume > 0);
  CHECK(D.surviving_faces == 0);
}
