#pragma once
// 2D convex hull, polygon area, and the seed's platen contact area (section 4).
//
// convex_hull: Andrew's monotone chain. Deterministic (the output depends only on the set of
// input points, not on their order), O(n log n). Exact duplicates are removed and collinear
// points on the hull boundary are dropped (collinear within a relative tolerance: a turn whose
// sine is below 1e-10, which absorbs the rounding of the input coordinates), so the result is the list of strict corners in
// counter-clockwise order, starting from the lexicographically smallest point (smallest x,
// then smallest y), without repeating it at the end. Degenerate inputs: 0 points -> {}, 1
// distinct point -> {p}, all points on one line -> its 2 end points. Area 0 in those cases.
//
// Contact area (seed section 4, model.md §7.7): "the smallest convex polygon enclosing a
// point-discretization of the perimeters of all contact particles". The centres of the
// particles touching a platen are projected onto the platen plane, K points are placed on the
// circle of radius r_i around each projected centre (the particle's full cross-section, not the
// smaller circle where the sphere cuts the plane: the seed compares the hull area with "the
// cross-sectional area of all particles in contact", i.e. sum pi r_i^2), and the area of the
// hull of all these points is returned. An inscribed K-gon has area (K/2) r^2 sin(2 pi / K),
// 0.64 % below pi r^2 at K = 32, so the hull area is a slight underestimate of the area
// enclosed by the circles. The seed finds hull area ~ 2 x sum pi r_i^2 (model.md §8.2:
// 1.5-2.5).
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdem {

/// z-component of (b - o) x (c - o): > 0 if o -> b -> c turns counter-clockwise, 0 if collinear.
template <class S>
S cross2(const Eigen::Vector2<S>& o, const Eigen::Vector2<S>& b, const Eigen::Vector2<S>& c) {
  return (b.x() - o.x()) * (c.y() - o.y()) - (b.y() - o.y()) * (c.x() - o.x());
}

/// Convex hull of a set of 2D points (units of the input), counter-clockwise, strict corners
/// only, starting at the lexicographically smallest point; see the file comment.
template <class S>
std::vector<Eigen::Vector2<S>> convex_hull(std::vector<Eigen::Vector2<S>> pts) {
  for (const auto& p : pts)
    if (!p.allFinite()) throw InvalidParameter("convex_hull: points must be finite");
  auto less = [](const Eigen::Vector2<S>& a, const Eigen::Vector2<S>& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  std::sort(pts.begin(), pts.end(), less);
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [](const Eigen::Vector2<S>& a, const Eigen::Vector2<S>& b) { return a == b; }),
            pts.end());
  const std::size_t n = pts.size();
  if (n < 3) return pts;
  // o -> b -> c is not a strict left turn: the sine of the turn is below the tolerance, so
  // points off a line by rounding only (e.g. 0.5 + 0.1 i) count as collinear.
  const S sin_tol = std::max(S(1e-10), S(64) * std::numeric_limits<S>::epsilon());
  auto not_left = [&](const Eigen::Vector2<S>& o, const Eigen::Vector2<S>& b, const Eigen::Vector2<S>& c) {
    return cross2(o, b, c) <= sin_tol * std::sqrt((b - o).squaredNorm() * (c - o).squaredNorm());
  };
  std::vector<Eigen::Vector2<S>> h(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && not_left(h[k - 2], h[k - 1], pts[i])) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = n - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && not_left(h[k - 2], h[k - 1], pts[i])) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);  // the last point is the first one again
  return h;         // all collinear: k - 1 == 2, the two end points
}

/// Signed area of a simple polygon given by its vertices in order (shoelace formula):
/// > 0 counter-clockwise, < 0 clockwise; 0 for fewer than 3 vertices. Units: input^2.
template <class S>
S polygon_signed_area(const std::vector<Eigen::Vector2<S>>& poly) {
  const std::size_t n = poly.size();
  if (n < 3) return S(0);
  S a2 = 0;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    a2 += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  return a2 / S(2);
}

/// Absolute area of a simple polygon (shoelace), units input^2.
template <class S>
S polygon_area(const std::vector<Eigen::Vector2<S>>& poly) {
  return std::abs(polygon_signed_area(poly));
}

/// Area of the convex hull of the points, units input^2 (0 for fewer than 3 non-collinear points).
template <class S>
S convex_hull_area(std::vector<Eigen::Vector2<S>> pts) {
  return polygon_signed_area(convex_hull(std::move(pts)));
}

/// A right-handed orthonormal basis (e1, e2) of the plane with normal n (need not be unit):
/// e1 = unit(n x a), e2 = unit(n) x e1, where a is the coordinate axis along which n has its
/// smallest absolute component (the first such axis on ties). Deterministic.
template <class S>
std::pair<Vec3<S>, Vec3<S>> plane_basis(const Vec3<S>& normal) {
  const S len = normal.norm();
  if (!(len > 0) || !normal.allFinite()) throw InvalidParameter("plane_basis: normal must be a finite non-zero vector");
  const Vec3<S> n = normal / len;
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) < std::abs(n[k])) k = i;
  const Vec3<S> axis = Vec3<S>::Unit(k);
  const Vec3<S> e1 = n.cross(axis).normalized();
  const Vec3<S> e2 = n.cross(e1);
  return {e1, e2};
}

/// Result of contact_area.
struct ContactArea {
  double hull_area = 0;     ///< area of the convex hull of the K-point circles, m^2
  double circle_area = 0;   ///< sum of pi r_i^2 over the contact particles, m^2
  std::size_t particles = 0;      ///< number of contact particles
  std::size_t hull_vertices = 0;  ///< corners of the hull polygon
  std::vector<Eigen::Vector2d> hull;  ///< the hull polygon in plane coordinates (e1, e2 of plane_basis), m
  /// hull_area / circle_area (the seed reports ~2); 0 if there are no particles.
  [[nodiscard]] double ratio() const { return circle_area > 0 ? hull_area / circle_area : 0.0; }
  /// Radius of the circle of area hull_area, m (the seed: ~14 mm for 600 mm^2).
  [[nodiscard]] double equivalent_radius() const { return std::sqrt(hull_area / std::numbers::pi); }
};

/// Contact area of the particles (centres in m, radii in m) touching a platen with normal
/// `normal` (either sign; need not be unit): centres projected onto the plane, K =
/// points_per_circle (>= 3) points on each circle of radius r_i, convex hull, shoelace area.
/// Circle point k of particle i is at angle 2 pi k / K from e1 of plane_basis(normal).
/// Computed in double whatever S is.
template <class S>
ContactArea contact_area(const Vec3<S>& normal, const std::vector<Vec3<S>>& centres,
                         const std::vector<S>& radii, int points_per_circle = 32) {
  if (centres.size() != radii.size())
    throw InvalidParameter("contact_area: " + std::to_string(centres.size()) + " centres but " +
                           std::to_string(radii.size()) + " radii");
  require_range("points_per_circle", points_per_circle, 3, 1 << 20);
  const Eigen::Vector3d nd = normal.template cast<double>();
  const auto [e1, e2] = plane_basis<double>(nd);
  const int K = points_per_circle;
  std::vector<double> cs(K), sn(K);
  for (int k = 0; k < K; ++k) {
    const double t = 2.0 * std::numbers::pi * k / K;
    cs[k] = std::cos(t);
    sn[k] = std::sin(t);
  }
  ContactArea out;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(centres.size() * std::size_t(K));
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Eigen::Vector3d c = centres[i].template cast<double>();
    if (!c.allFinite()) throw InvalidParameter("contact_area: centres must be finite");
    const double r = require_positive("radius", double(radii[i]), "m");
    const Eigen::Vector2d q(c.dot(e1), c.dot(e2));
    for (int k = 0; k < K; ++k) pts.emplace_back(q.x() + r * cs[k], q.y() + r * sn[k]);
    out.circle_area += std::numbers::pi * r * r;
  }
  out.particles = centres.size();
  out.hull = convex_hull(std::move(pts));
  out.hull_vertices = out.hull.size();
  out.hull_area = polygon_signed_area(out.hull);
  return out;
}

/// Indices (ascending) of the particles of `s` touching the plane through `point` with unit or
/// non-unit normal `normal` pointing towards the particles: overlap r_i - n.(x_i - point) >
/// -tolerance (m; 0 = strictly overlapping, as the seed's "contact particles"). Particles
/// flagged removed are skipped.
template <class S, bool R>
std::vector<Index> particles_touching_plane(const System<S, R>& s, const std::type_identity_t<Vec3<S>>& point,
                                            const std::type_identity_t<Vec3<S>>& normal,
                                            std::type_identity_t<S> tolerance = S(0)) {
  const S len = normal.norm();
  if (!(len > 0) || !normal.allFinite()) throw InvalidParameter("particles_touching_plane: normal must be a finite non-zero vector");
  const Vec3<S> n = normal / len;
  std::vector<Index> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.flags[i] & flag::removed) continue;
    if (s.radius[i] - n.dot(s.x[i] - point) > -tolerance) out.push_back(Index(i));
  }
  return out;
}

/// Contact area between the particles of `s` and the plane (point, normal towards the
/// particles): particles_touching_plane, then contact_area. m^2.
template <class S, bool R>
ContactArea contact_area(const System<S, R>& s, const std::type_identity_t<Vec3<S>>& point,
                         const std::type_identity_t<Vec3<S>>& normal, int points_per_circle = 32,
                         std::type_identity_t<S> tolerance = S(0)) {
  const auto idx = particles_touching_plane(s, point, normal, tolerance);
  std::vector<Vec3<S>> c;
  std::vector<S> r;
  c.reserve(idx.size());
  r.reserve(idx.size());
  for (Index i : idx) {
    c.push_back(s.x[i]);
    r.push_back(s.radius[i]);
  }
  return contact_area<S>(normal, c, r, points_per_circle);
}

}  // namespace bdem
