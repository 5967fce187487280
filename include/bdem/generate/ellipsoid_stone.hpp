#pragma once
// Angular ballast stones from tangent planes of an ellipsoid (seed section 3, Fig. 2;
// model.md §7.9).
//
// Construction (make_stone):
//   1. Ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 in its body frame, a >= b >= c, with
//      b/a = aspect_ba, c/b = aspect_cb and 2 (abc)^(1/3) = size (the equivalent diameter of
//      the ellipsoid, i.e. of the sphere of equal volume). With the defaults (size 50 mm, 0.8,
//      0.8): a = 31.25 mm, b = 25 mm, c = 20 mm.
//   2. The six axis points (+-a,0,0), (0,+-b,0), (0,0,+-c), in the order +x -x +y -y +z -z,
//      are moved on the surface. The surface is parametrised as p = diag(a,b,c) u with u on the
//      unit sphere (model.md §7.9: u = (sin t cos f, sin t sin f, cos t)); the axis direction
//      u0 = +-e_i is rotated by exactly angle_perturbation (rad) towards a uniformly random
//      tangent direction: u = cos(alpha) u0 + sin(alpha) (cos(psi) e_j + sin(psi) e_k).
//   3. At the moved point p the outward normal is n = unit(p_x/a^2, p_y/b^2, p_z/c^2) and the
//      tangent plane is at distance h = n.p from the centre. The plane is shifted along n by
//      s = normal_perturbation * h * U(-1, 1) (h equals the semi-axis for an unmoved point, so
//      the shift is a fraction of the "local semi-axis"; s > -h keeps the centre inside).
//      Half-space: n.x <= h + s.
//   4. Steps 2-3 are done `passes` times on the same ellipsoid (the seed: twice, 12 planes).
//      The stone is the intersection of the half-spaces, rotated by a uniformly random rotation
//      (or axis aligned) and placed at `centre`.
// Random numbers: 3 uniforms for the orientation (always drawn, so a seed gives the same body
// shape whether or not the orientation is random), then per base point 2 uniforms (psi, s),
// pass by pass, in the order above. Uniforms are built from the raw 64-bit output of the
// std::mt19937_64 (53 bits), so a stone is reproducible across compilers and platforms.
//
// With zero perturbations the planes are x = +-a, y = +-b, z = +-c: the box circumscribing the
// ellipsoid, volume 8abc = 1.91 x the ellipsoid's. Perturbed planes cut corners off that box,
// but three tilted planes can also meet in a sharp, protruding corner. At the defaults (2000
// stones): polytope volume / ellipsoid volume 1.43 / 1.62 / 1.89 (5th / 50th / 95th
// percentile), so the polytope's equivalent diameter is ~1.17 x size (~59 mm at size 50 mm);
// farthest vertex from the centre 1.39 / 1.65 / 2.13 x a (box corner: 1.42 a). A packing that
// a stone is cut from must cover stone_polytope(s).max_radius around its centre.
//
// Cutting a stone from a packing (cut_stone): centre_inside keeps particle i if its centre
// satisfies every inequality (n.x_i <= d); sphere_inside if the whole sphere does
// (n.x_i <= d - r_i). The seed says only that stones "are extracted from a large sphere
// packing by removal of the unnecessary particles"; it most probably used centre_inside (the
// simplest test, the one model.md §7.9 describes; its remark that edges are "blurred to a small
// extent by model resolution" fits either). centre_inside is the default.
//
// Shape descriptors (describe_stone):
//   * polytope_volume: exact volume of the intersection of the half-spaces (every face is the
//     polygon its plane's big square leaves after clipping by all other planes; V = sum over
//     faces of d_f A_f / 3 about the centre). equivalent_diameter = (6 V / pi)^(1/3).
//   * particle_volume = sum 4/3 pi r^3 of the kept particles; solid_fraction = that / V.
//   * axis_lengths L >= I >= S: full axes of the uniform solid ellipsoid with the same second
//     moments as the kept particles (volume-weighted, each sphere counted with its own r^2/5 per
//     axis): L = 2 sqrt(5 lambda_1) etc. from the eigenvalues of the covariance.
//     elongation = I/L, flatness = S/I (Zingg ratios, 1 = isometric); for the base ellipsoid
//     they are aspect_ba and aspect_cb.
//   * polytope_faces: planes whose face on the polytope has a non-zero area (> 1e-10 of the
//     squared size); a plane cut away entirely by the others, or a duplicate plane, has none.
//   * surviving_faces: planes that own at least one surface particle, where particle i is
//     owned by the plane that bounds it most tightly (argmax_j of n_j.x_i - d_j) if its centre
//     is within one particle diameter (2 r_i) of that plane. This is the number of faces that
//     are visible in the particle stone; a face much smaller than a particle owns none.
//
// Particle count (fit_stone_to_particle_count): in a homogeneous packing of solid fraction phi
// and mean particle volume v, the expected number of centres inside a region of volume V is
// phi V / v, so a stone holds N ~ phi E[V] / v particles (centre_inside), E[V] being the mean
// polytope volume over random stones of the given parameters (estimated from `samples` stones
// of a fixed internal seed: deterministic). For sphere_inside, V is the volume of the inner
// polytope (every plane moved in by the radius of the mean-volume sphere).
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace bdem {

/// A closed half-space n.x <= offset (unit outward normal n; offset in m).
struct HalfSpace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit outward normal
  double offset = 0;                                  ///< d, m

  /// n.x - d, m: < 0 inside, 0 on the plane, > 0 outside.
  template <class S>
  [[nodiscard]] double signed_distance(const Vec3<S>& x) const { return normal.dot(x.template cast<double>()) - offset; }
  /// Whether x is inside with at least `margin` (m) to spare.
  template <class S>
  [[nodiscard]] bool contains(const Vec3<S>& x, double margin = 0) const { return signed_distance(x) <= -margin; }
};

/// Parameters of a stone (SI units).
struct StoneParams {
  double size = 0.05;                ///< equivalent diameter of the base ellipsoid, 2 (abc)^(1/3), m
  double aspect_ba = 0.8;            ///< b/a, (0, 1]
  double aspect_cb = 0.8;            ///< c/b, (0, 1]
  double angle_perturbation = 0.35;  ///< angle (rad) by which each base point is moved on the surface, [0, 0.6]
  double normal_perturbation = 0.1;  ///< max normal shift as a fraction of the plane's distance h, [0, 0.9]
  int passes = 2;                    ///< sets of 6 planes on the same ellipsoid (the seed: 2), [1, 16]
  bool random_orientation = true;    ///< uniformly random rotation; false: axes along x, y, z

  void validate() const {
    require_positive("stone_size", size, "m");
    require_range("stone_aspect_ba", aspect_ba, 0.0, 1.0, false, true);
    require_range("stone_aspect_cb", aspect_cb, 0.0, 1.0, false, true);
    require_range("stone_angle_perturbation", angle_perturbation, 0.0, 0.6, true, true, "rad");
    require_range("stone_normal_perturbation", normal_perturbation, 0.0, 0.9);
    require_range("stone_passes", passes, 1, 16);
  }

  /// Semi-axes (a, b, c) of the base ellipsoid, m.
  [[nodiscard]] Eigen::Vector3d semi_axes() const {
    const double a = 0.5 * size / std::cbrt(aspect_ba * aspect_ba * aspect_cb);
    const double b = aspect_ba * a;
    return {a, b, aspect_cb * b};
  }
};

/// The polytope of a set of half-spaces: one face polygon per plane.
struct StonePolytope {
  std::vector<std::vector<Eigen::Vector3d>> faces;  ///< per plane: vertices (m), counter-clockwise seen from outside; empty if the plane has no face
  std::vector<double> face_area;                    ///< per plane, m^2
  double volume = 0;                                ///< m^3
  double surface_area = 0;                          ///< m^2
  std::size_t face_count = 0;                       ///< planes with a face of non-zero area
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();     ///< bounding box of the vertices, m
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  double max_radius = 0;                            ///< largest vertex distance from the reference point, m
};

/// A stone: the intersection of half-spaces (world frame), and the ellipsoid it was built on.
struct StoneShape {
  std::vector<HalfSpace> planes;                   ///< world frame; pass-major, +x -x +y -y +z -z in each pass
  std::vector<Eigen::Vector3d> surface_points;     ///< moved base point on the ellipsoid, per plane (world), m
  std::vector<double> shifts;                      ///< normal shift s of each plane, m
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();///< centre of the ellipsoid, m
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: world directions of the a, b, c axes
  double a = 0, b = 0, c = 0;                      ///< semi-axes of the ellipsoid, m

  /// max over planes of n.x - d, m: <= 0 inside. (Not the Euclidean distance outside the
  /// polytope near edges, but exact inside and on faces.)
  template <class S>
  [[nodiscard]] double signed_distance(const Vec3<S>& x) const {
    double s = -std::numeric_limits<double>::infinity();
    for (const auto& h : planes) s = std::max(s, h.signed_distance(x));
    return s;
  }
  /// Whether x satisfies every inequality with `margin` (m) to spare.
  template <class S>
  [[nodiscard]] bool contains(const Vec3<S>& x, double margin = 0) const { return signed_distance(x) <= -margin; }

  /// Moves the stone by `delta` (m).
  void translate(const Eigen::Vector3d& delta) {
    centre += delta;
    for (auto& h : planes) h.offset += h.normal.dot(delta);
    for (auto& p : surface_points) p += delta;
  }
};

namespace detail {

/// Uniform in [0, 1) from the top 53 bits of one draw: platform independent.
inline double stone_uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

inline std::pair<Eigen::Vector3d, Eigen::Vector3d> stone_plane_basis(const Eigen::Vector3d& n) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) < std::abs(n[k])) k = i;
  const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::Unit(k)).normalized();
  return {e1, n.cross(e1)};
}

/// Clips the polygon by n.x <= d (Sutherland-Hodgman); eps: tolerance of "on the plane", m.
inline std::vector<Eigen::Vector3d> stone_clip(const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& n,
                                               double d, double eps) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t m = poly.size();
  if (m == 0) return out;
  out.reserve(m + 2);
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector3d& prev = poly[(i + m - 1) % m];
    const Eigen::Vector3d& cur = poly[i];
    const double dp = n.dot(prev) - d, dc = n.dot(cur) - d;
    const bool pin = dp <= eps, cin = dc <= eps;
    if (pin != cin) {
      const double t = std::clamp(dp / (dp - dc), 0.0, 1.0);
      out.push_back(prev + t * (cur - prev));
    }
    if (cin) out.push_back(cur);
  }
  // Drop consecutive near-duplicates.
  std::vector<Eigen::Vector3d> clean;
  clean.reserve(out.size());
  for (const auto& v : out)
    if (clean.empty() || (v - clean.back()).norm() > eps) clean.push_back(v);
  while (clean.size() > 1 && (clean.front() - clean.back()).norm() <= eps) clean.pop_back();
  return clean;
}

}  // namespace detail

/// Faces, volume and bounding box of the intersection of `planes`, computed about `origin`
/// (m; any point, the volume does not depend on it; the stone centre is a good choice).
/// Throws bdem::Error if the intersection is unbounded (the normals do not surround a point) or
/// so nearly unbounded that a vertex lies more than 50 x max|d_j - n_j.origin| from `origin`.
inline StonePolytope polytope_of(const std::vector<HalfSpace>& planes, const Eigen::Vector3d& origin) {
  const std::size_t n = planes.size();
  StonePolytope P;
  P.faces.resize(n);
  P.face_area.assign(n, 0.0);
  if (n < 4) throw Error("polytope_of: fewer than 4 half-spaces cannot bound a volume");
  std::vector<double> d(n);
  double scale = 0;
  for (std::size_t j = 0; j < n; ++j) {
    d[j] = planes[j].offset - planes[j].normal.dot(origin);
    scale = std::max(scale, std::abs(d[j]));
  }
  if (!(scale > 0)) scale = 1.0;
  const double L = 100.0 * scale;  // half side of the initial square of each face
  const double eps = 1e-12 * scale;
  bool first = true;
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d& nj = planes[j].normal;
    const auto [e1, e2] = detail::stone_plane_basis(nj);
    const Eigen::Vector3d q = nj * d[j];
    std::vector<Eigen::Vector3d> poly{q - L * e1 - L * e2, q + L * e1 - L * e2, q + L * e1 + L * e2, q - L * e1 + L * e2};
    for (std::size_t k = 0; k < n && !poly.empty(); ++k) {
      if (k == j) continue;
      const Eigen::Vector3d& nk = planes[k].normal;
      if ((nk - nj).norm() <= 1e-12 && std::abs(d[k] - d[j]) <= eps) {  // the same plane twice
        if (k < j) poly.clear();  // the face belongs to the first copy
        continue;
      }
      poly = detail::stone_clip(poly, nk, d[k], eps);
    }
    if (poly.size() < 3) {
      poly.clear();
    }
    double area = 0;
    if (!poly.empty()) {
      Eigen::Vector3d acc = Eigen::Vector3d::Zero();
      for (std::size_t i = 0, m = poly.size(); i < m; ++i) acc += poly[i].cross(poly[(i + 1) % m]);
      area = 0.5 * std::abs(acc.dot(nj));
      for (const auto& v : poly) {
        if (std::abs((v - q).dot(e1)) >= 0.5 * L || std::abs((v - q).dot(e2)) >= 0.5 * L)
          throw Error("polytope_of: the half-spaces do not bound a finite volume, or a vertex lies more than 50 times the "
                      "largest plane distance away (reduce the stone's angle_perturbation)");
        const Eigen::Vector3d w = v + origin;
        if (first) {
          P.lo = P.hi = w;
          first = false;
        }
        P.lo = P.lo.cwiseMin(w);
        P.hi = P.hi.cwiseMax(w);
        P.max_radius = std::max(P.max_radius, v.norm());
      }
      for (auto& v : poly) v += origin;
    }
    P.face_area[j] = area;
    P.volume += d[j] * area / 3.0;
    P.surface_area += area;
    if (area > 1e-10 * scale * scale) ++P.face_count;
    P.faces[j] = std::move(poly);
  }
  if (P.volume < 0) P.volume = 0;
  return P;
}

/// The polytope of a stone, about its centre.
inline StonePolytope stone_polytope(const StoneShape& s) { return polytope_of(s.planes, s.centre); }

/// Draws a stone with the parameters p, centred at `centre` (m); see the file comment.
/// Throws InvalidParameter for invalid p, bdem::Error if the planes happen not to bound a
/// finite volume (see polytope_of). In 20000 draws per case this never happened for angles
/// <= 0.52 rad (1 pass) or <= 0.6 rad (2 passes) with aspect ratios down to 0.4; at 0.6 rad
/// with 1 pass it happens to ~0.1-1 % of the stones (a caller may simply draw again).
inline StoneShape make_stone(const StoneParams& p, std::mt19937_64& rng,
                             const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  p.validate();
  if (!centre.allFinite()) throw InvalidParameter("make_stone: centre must be finite");
  const Eigen::Vector3d ax = p.semi_axes();
  StoneShape s;
  s.a = ax[0];
  s.b = ax[1];
  s.c = ax[2];
  s.centre = centre;

  // Uniform random rotation (Shoemake): 3 uniforms, always drawn.
  const double u1 = detail::stone_uniform01(rng), u2 = detail::stone_uniform01(rng), u3 = detail::stone_uniform01(rng);
  if (p.random_orientation) {
    const double tau = 2.0 * std::numbers::pi;
    const Eigen::Quaterniond q(std::sqrt(1 - u1) * std::sin(tau * u2), std::sqrt(1 - u1) * std::cos(tau * u2),
                               std::sqrt(u1) * std::sin(tau * u3), std::sqrt(u1) * std::cos(tau * u3));
    s.axes = q.normalized().toRotationMatrix();
  }

  const double ca = std::cos(p.angle_perturbation), sa = std::sin(p.angle_perturbation);
  for (int pass = 0; pass < p.passes; ++pass) {
    for (int i = 0; i < 3; ++i) {
      for (int sign : {+1, -1}) {
        const double psi = 2.0 * std::numbers::pi * detail::stone_uniform01(rng);
        const double shift_u = 2.0 * detail::stone_uniform01(rng) - 1.0;
        const Eigen::Vector3d u0 = double(sign) * Eigen::Vector3d::Unit(i);
        const Eigen::Vector3d t = std::cos(psi) * Eigen::Vector3d::Unit((i + 1) % 3) +
                                  std::sin(psi) * Eigen::Vector3d::Unit((i + 2) % 3);
        const Eigen::Vector3d u = ca * u0 + sa * t;
        const Eigen::Vector3d pt = ax.cwiseProduct(u);             // on the ellipsoid
        const Eigen::Vector3d nb = u.cwiseQuotient(ax).normalized();  // (x/a^2, y/b^2, z/c^2) direction
        const double h = nb.dot(pt);                               // > 0
        const double shift = p.normal_perturbation * h * shift_u;
        HalfSpace hs;
        hs.normal = s.axes * nb;
        hs.offset = h + shift + hs.normal.dot(centre);
        s.planes.push_back(hs);
        s.surface_points.push_back(centre + s.axes * pt);
        s.shifts.push_back(shift);
      }
    }
  }
  (void)stone_polytope(s);  // throws if unbounded
  return s;
}

/// Membership test used to cut a stone from a packing.
enum class StoneCut {
  centre_inside,  ///< the particle's centre satisfies every inequality (default; most probably the seed's)
  sphere_inside,  ///< the whole sphere does: n.x_i <= d - r_i for every plane
};

/// Indices (ascending) of the particles of `packing` that belong to the stone. Particles
/// flagged removed are skipped.
template <class S, bool R>
std::vector<Index> cut_stone(const System<S, R>& packing, const StoneShape& shape,
                             StoneCut mode = StoneCut::centre_inside) {
  const double rb = stone_polytope(shape).max_radius;
  std::vector<Index> out;
  for (std::size_t i = 0; i < packing.size(); ++i) {
    if (packing.flags[i] & flag::removed) continue;
    const Eigen::Vector3d x = packing.x[i].template cast<double>();
    const double r = double(packing.radius[i]);
    const double reach = rb + r;
    if ((x - shape.centre).squaredNorm() > reach * reach) continue;  // cannot be inside
    const double margin = mode == StoneCut::sphere_inside ? r : 0.0;
    if (shape.contains(x, margin)) out.push_back(Index(i));
  }
  return out;
}

/// Shape descriptors of a stone cut from a packing; see the file comment for the definitions.
struct StoneDescriptors {
  std::size_t particles = 0;
  double particle_volume = 0;       ///< sum of 4/3 pi r^3 of the kept particles, m^3
  double polytope_volume = 0;       ///< exact volume of the half-space intersection, m^3
  double equivalent_diameter = 0;   ///< (6 polytope_volume / pi)^(1/3), m
  double solid_fraction = 0;        ///< particle_volume / polytope_volume
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< volume-weighted centre of the kept particles, m
  Eigen::Vector3d axis_lengths = Eigen::Vector3d::Zero();  ///< L >= I >= S, m (equal-second-moment ellipsoid)
  Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity();  ///< columns: directions of L, I, S
  double elongation = 0;            ///< I / L, (0, 1]
  double flatness = 0;              ///< S / I, (0, 1]
  std::size_t polytope_faces = 0;   ///< planes with a non-empty face on the polytope
  std::size_t surviving_faces = 0;  ///< planes owning at least one surface particle
  std::vector<std::size_t> face_particles;  ///< per plane, surface particles it owns
};

template <class S, bool R>
StoneDescriptors describe_stone(const System<S, R>& packing, const std::vector<Index>& members,
                                const StoneShape& shape) {
  StoneDescriptors D;
  const StonePolytope P = stone_polytope(shape);
  D.polytope_volume = P.volume;
  D.equivalent_diameter = std::cbrt(6.0 * P.volume / std::numbers::pi);
  D.polytope_faces = P.face_count;
  D.face_particles.assign(shape.planes.size(), 0);
  D.particles = members.size();
  if (members.empty()) return D;

  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (Index i : members) {
    if (i >= packing.size()) throw InvalidParameter("describe_stone: member index " + std::to_string(i) + " beyond the packing");
    const double r = double(packing.radius[i]);
    const double w = sphere_volume(r);
    D.particle_volume += w;
    sum += w * packing.x[i].template cast<double>();
  }
  D.centroid = sum / D.particle_volume;
  D.solid_fraction = P.volume > 0 ? D.particle_volume / P.volume : 0.0;

  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (Index i : members) {
    const double r = double(packing.radius[i]);
    const double w = sphere_volume(r);
    const Eigen::Vector3d dx = packing.x[i].template cast<double>() - D.centroid;
    C += w * (dx * dx.transpose() + (r * r / 5.0) * Eigen::Matrix3d::Identity());

    // Face ownership.
    std::size_t best = 0;
    double bd = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < shape.planes.size(); ++j) {
      const double sd = shape.planes[j].signed_distance(packing.x[i]);
      if (sd > bd) {
        bd = sd;
        best = j;
      }
    }
    if (-bd <= 2.0 * r) ++D.face_particles[best];
  }
  C /= D.particle_volume;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  for (int k = 0; k < 3; ++k) {
    D.axis_lengths[k] = 2.0 * std::sqrt(5.0 * std::max(ev[2 - k], 0.0));
    D.principal_axes.col(k) = es.eigenvectors().col(2 - k);
  }
  D.elongation = D.axis_lengths[0] > 0 ? D.axis_lengths[1] / D.axis_lengths[0] : 0.0;
  D.flatness = D.axis_lengths[1] > 0 ? D.axis_lengths[2] / D.axis_lengths[1] : 0.0;
  for (std::size_t n : D.face_particles) D.surviving_faces += n > 0 ? 1 : 0;
  return D;
}

/// Result of fit_stone_to_particle_count.
struct StoneFit {
  double stone_size = 0;        ///< StoneParams::size (m) that gives ~N particles in the given packing
  double length_scale = 0;      ///< factor on the packing's lengths (radii and positions) that gives ~N particles at p.size (= p.size / stone_size)
  double expected_volume = 0;   ///< mean stone volume (centre_inside) or inner volume (sphere_inside) at stone_size, m^3
  double particles_at_size = 0; ///< expected particles at p.size with the packing as given
};

namespace detail {

/// Mean volume of the polytopes `stones` (built at size s0) scaled to size s, with every plane
/// moved inwards by `inset` (m).
inline double stone_mean_volume(const std::vector<StoneShape>& stones, double scale, double inset) {
  double v = 0;
  for (const auto& st : stones) {
    std::vector<HalfSpace> h = st.planes;
    // About the centre; an inset larger than some plane's distance leaves the centre outside,
    // which the volume formula tolerates (it holds for any reference point).
    for (auto& hs : h) hs.offset = scale * (hs.offset - hs.normal.dot(st.centre)) - inset;
    v += polytope_of(h, Eigen::Vector3d::Zero()).volume;
  }
  return v / double(stones.size());
}

}  // namespace detail

/// Mean polytope volume (m^3) of stones with parameters p, over `samples` stones drawn from a
/// fixed seed (deterministic; the relative standard error is ~ 0.1/sqrt(samples) at the
/// defaults).
inline double mean_stone_volume(const StoneParams& p, int samples = 256, std::uint64_t seed = 0x5709e5eedULL) {
  p.validate();
  require_range("samples", samples, 1, 1 << 24);
  std::mt19937_64 rng(seed);
  StoneParams q = p;
  q.random_orientation = false;
  std::vector<StoneShape> st;
  st.reserve(std::size_t(samples));
  for (int k = 0; k < samples; ++k) st.push_back(make_stone(q, rng));
  return detail::stone_mean_volume(st, 1.0, 0.0);
}

/// The stone size (and, equivalently, the packing length scale) at which a stone of parameters
/// p cut from a packing of solid fraction `solid_fraction` and mean particle volume
/// `mean_particle_volume` (m^3) holds on average `n_particles` particles; see the file comment.
inline StoneFit fit_stone_to_particle_count(double n_particles, double mean_particle_volume, double solid_fraction,
                                            const StoneParams& p, StoneCut mode = StoneCut::centre_inside,
                                            int samples = 256, std::uint64_t seed = 0x5709e5eedULL) {
  require_positive("n_particles", n_particles);
  require_positive("mean_particle_volume", mean_particle_volume, "m^3");
  require_range("solid_fraction", solid_fraction, 0.0, 1.0, false, true);
  p.validate();
  require_range("samples", samples, 1, 1 << 24);
  std::mt19937_64 rng(seed);
  StoneParams q = p;
  q.random_orientation = false;
  std::vector<StoneShape> st;
  st.reserve(std::size_t(samples));
  for (int k = 0; k < samples; ++k) st.push_back(make_stone(q, rng));

  const double density = solid_fraction / mean_particle_volume;  // centres per m^3
  const double inset = mode == StoneCut::sphere_inside ? std::cbrt(3.0 * mean_particle_volume / (4.0 * std::numbers::pi)) : 0.0;
  auto count = [&](double scale) { return density * detail::stone_mean_volume(st, scale, inset); };

  StoneFit f;
  f.particles_at_size = count(1.0);
  const double v1 = detail::stone_mean_volume(st, 1.0, 0.0);
  double scale = std::cbrt(n_particles / (density * v1));  // exact for centre_inside
  if (mode == StoneCut::sphere_inside) {
    double lo = scale, hi = scale;  // count(lo) <= N since the inner body is smaller
    for (int i = 0; i < 200 && count(hi) < n_particles; ++i) hi *= 1.5;
    for (int i = 0; i < 100 && hi - lo > 1e-10 * hi; ++i) {
      const double mid = 0.5 * (lo + hi);
      (count(mid) < n_particles ? lo : hi) = mid;
    }
    scale = 0.5 * (lo + hi);
  }
  f.stone_size = p.size * scale;
  f.length_scale = 1.0 / scale;
  f.expected_volume = detail::stone_mean_volume(st, scale, inset);
  return f;
}

}  // namespace bdem
