#pragma once
// Scene: an angular ballast stone cut from the bonded granular solid and crushed between two
// parallel platens (seed sections 3 and 4; model.md §7.7-7.9, §8.2).
//
// Stone (make_crush_stone):
//   1. Particle size from the target particle count N: a stone of the shape parameters holds on
//      average phi E[V] / v particles (centres inside), E[V] the mean polytope volume
//      (mean_stone_volume), phi the packing's solid fraction (solid_fraction_guess of the rock
//      parameters) and v the mean particle volume of radii uniform in [r_min, r_max] with
//      r_max / r_min = radius_ratio. So v = phi E[V] / N fixes r_min and r_max. The count of one
//      stone varies with its volume (about +-20 %); the summary reports the actual count.
//   2. The stone's half-spaces are drawn axis aligned (make_stone, random_orientation off), a
//      dense packing (radius expansion, seed Eq. 1, make_box_packing) fills the polytope's
//      bounding box plus packing_margin x r_max on every side (so the wall-ordered layers of the
//      packing box stay outside the stone), and the particles whose centres (or spheres, see
//      `cut`) satisfy all 12 inequalities form the stone. make_crush_stone_batch cuts several
//      stones from one packing instead (the seed: "single ballast stones are extracted from a
//      large sphere packing by removal of the unnecessary particles"): their polytopes are laid
//      out disjoint in one box (stone_heap_layout), the box plus the same margin is packed once,
//      and each stone is cut, pruned, bonded and rotated as below (cut_crush_stone, shared with
//      make_crush_stone, which is the batch of one).
//   3. Particles with fewer than min_bonds (3) bonding partners inside the stone are dropped,
//      repeatedly, and so is everything outside the largest bonded component: with central
//      bonds such a particle is a mechanism (it swings freely; a platen would push it aside).
//   4. The stone's particles are bonded (bond_body: the bond law, strengths, clusters and rest
//      lengths of the rock parameters, i.e. the calibrated granite of rock_test) and rotated by
//      a uniformly random rotation about their centroid: the packing is isotropic, so this is
//      the same as cutting a randomly oriented stone, at a fraction of the packing cost.
//   5. Optionally (rigidify; off by default, the oedometer turns it on) stress-free bonds are
//      added across the smallest gaps (up to rigidity_max_gap x (r_i + r_j)) until the stone,
//      as a central-force network, has no deformation mode of zero stiffness
//      (generate/rigidity.hpp). Without them a stone of a few hundred particles has several
//      such modes (its surface particles have few bonds) and flattens under a distributed load.
//   Time-like packing rates (growth_rate, packing_damping_rate) are given for particles of mean
//   radius reference_radius and scaled by reference_radius / r_mean, so the expansion is the
//   same process in units of the contact period (which is proportional to r).
//   Bond stiffness k = E_b pi r_b^2 / (r_i + r_j) and strength sigma pi r_b^2 make the
//   macroscopic modulus and strength independent of the particle size for the same packing
//   structure; the strength of a stone made of fewer, larger particles still differs (the size
//   effect of Table 2).
//
// Placement (placement = gravity, the default): the stone falls onto the lower platen as one
// rigid body and comes to rest on a stable face (see place_on_platen below); then it becomes the
// bonded solid again. placement = flat: the same fall, but the stone is first turned about its
// centroid so that its shortest principal axis (the smallest eigenvalue of the second moments of
// its particles, each sphere with its own r^2/5 per axis) is vertical, as a stone is laid down by
// hand on its flattest side; it then settles on the stable face nearest that attitude.
// placement = as_cut: the stone is only moved down until its lowest particle touches the platen.
//
// Test (run_stone_crushing; StoneCrushRun is the same test advanced step by step, whose state
// StoneCrushState a checkpoint saves, docs/checkpoint.md):
//   * Lower platen: plane z = 0, normal +z. Gravity g along -z acts on every particle.
//   * Relaxation: relax_steps damped steps (absolute damping eta = pi sqrt(E_b / rho) / H,
//     H the stone height) with the upper platen out of reach.
//   * Loading: the upper platen (normal -z) is put at the top of the highest particle, so the
//     first contact is at the start, and moves down at platen_speed (m/s). Damping is off.
//   * Force F = mean of the two platen reaction forces; platen distance d = z_top - z_bottom;
//     travel = d0 - d (d0 at the start of loading, i.e. first contact).
//   * Failure criterion: a force peak followed by a drop. The peak is the largest F so far; a
//     drop is a sample with F < drop_fraction x peak. Local crushing at a contact (a corner or
//     a chip pushed off) also makes F drop, after which the stone is loaded again and may reach
//     a higher peak. A drop is therefore the failure if (a) the stone has split: the largest
//     fragment (connected component of intact bonds, analysis/fragments.hpp) holds less than
//     split_fraction of the particles ("split"), or (b) the force has not risen above the peak
//     again within a further travel of max(recovery_travel_ratio x the travel at the peak,
//     recovery_min_strain x d0) while at least min_failure_breaks of the bonds broke since the
//     peak ("no_recovery"; the absolute travel keeps the bounces of the first contacts from
//     counting, the broken bonds a stone that tips or slides on the frictionless platens). failure_force = that peak, the largest force of the test up to the
//     failure; platen_distance_at_failure = d at the peak.
//   * After the failure the platen moves post_failure_travel_ratio x the travel at failure
//     further (to record the post-peak curve), then the run stops. Also stops at
//     max_travel_fraction x d0 of travel ("max_travel", failed = false) or max_steps.
//   * Contact areas (seed §4, model.md §7.7): at the peak sample, for each platen, the particles
//     overlapping it (strictly), K = points_per_circle points on each particle's perimeter
//     projected onto the platen, the area of their convex hull (geometry/convex_hull.hpp).
//     A_max = the larger, A_min = the smaller of the two. sigma_char = F / d^2 (Eq. 4),
//     p_min = F / A_max, p_avg = 2 F / (A_min + A_max).
//   * breakage_strain = (d0 - d_failure) / d0.
//   * compressive_failure_fraction: of the bonds broken from the start of loading up to the
//     peak, the share broken in compression (a few bonds per stone: noisy);
//     compressive_failure_fraction_test: the same share of all bonds broken in the test (to the
//     end of the run, shortly after the failure), the measure the rock tests report under
//     compressive_failure_fraction. The seed's ~30 % does not say which it is.
#include <bdem/analysis/fragments.hpp>
#include <bdem/bond/bond_store.hpp>
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>
#include <bdem/force/body_force.hpp>
#include <bdem/generate/ellipsoid_stone.hpp>
#include <bdem/generate/rigidity.hpp>
#include <bdem/geometry/convex_hull.hpp>
#include <bdem/rigid/settle_on_plane.hpp>
#include <bdem/scenes/rock_test.hpp>
#include <bdem/simulator/simulator.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace bdem::scenes {

/// Simulator configuration of the crushing test: the rock test's, with gravity.
template <class S = double>
struct StoneCrushConfig : RockConfig<S> {
  using body_force = Gravity<S>;
};

enum class StonePlacement {
  gravity,  ///< rigid-body fall onto the lower platen to a stable face (default)
  as_cut,   ///< moved straight down until the lowest particle touches the platen
  flat,     ///< turned with its shortest principal axis vertical, then the rigid-body fall
};

inline const char* to_string(StonePlacement p) {
  switch (p) {
    case StonePlacement::gravity: return "gravity";
    case StonePlacement::as_cut: return "as_cut";
    case StonePlacement::flat: return "flat";
  }
  return "unknown";
}

/// Unit direction of the shortest principal axis of the particles (mass-weighted second moments
/// about their centre of mass, each sphere adding r^2/5 per axis; the eigenvector of the
/// smallest eigenvalue), and that centre. Sign arbitrary.
template <class S, bool R>
std::pair<Eigen::Vector3d, Eigen::Vector3d> shortest_principal_axis(const System<S, R>& X) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (std::size_t i = 0; i < X.size(); ++i) {
    c += double(X.mass[i]) * X.x[i].template cast<double>();
    m += double(X.mass[i]);
  }
  if (!(m > 0)) throw InvalidParameter("shortest_principal_axis: the particles have no mass");
  c /= m;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < X.size(); ++i) {
    const Eigen::Vector3d d = X.x[i].template cast<double>() - c;
    const double r = double(X.radius[i]);
    M += double(X.mass[i]) * (d * d.transpose() + Eigen::Matrix3d::Identity() * (r * r / 5));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M / m);  // eigenvalues ascending
  return {es.eigenvectors().col(0).normalized(), c};
}

/// Parameters of one single-stone crushing test, SI units.
struct StoneCrushParams {
  RockParams rock;                 ///< material, packing and bond parameters (radius_min/max and particles are set from `particles`)
  StoneParams stone;               ///< stone shape (size about 50 mm by default)
  StoneCut cut = StoneCut::centre_inside;
  std::size_t particles = 700;     ///< target particles per stone (the seed: 300, 500, 700, 1000)
  double radius_ratio = 5.0 / 3.0; ///< r_max / r_min of the packing, [1, 10]
  double reference_radius = 1e-3;  ///< mean radius at which rock.growth_rate and rock.packing_damping_rate are given, m
  double packing_margin = 3.0;     ///< packing box = polytope bounding box + this x r_max on every side
  int min_bonds = 3;               ///< particles of the cut with fewer bonding partners are dropped (repeatedly), [0, 12]
  bool rigidify = false;           ///< add stress-free bonds until the stone has no floppy mode (generate/rigidity.hpp; step 5 of the header)
  double rigidity_max_gap = 0.5;   ///< ... across gaps up to this x (r_i + r_j), [0, 10]
  StonePlacement placement = StonePlacement::gravity;
  double placement_stiffness = 1e7;   ///< sphere-platen stiffness of the rigid placement only, N/m (it sets the resting face, not the test)
  double placement_damping_rate = 5;  ///< absolute damping of the rigid placement, 1/s
  double gravity = 9.81;           ///< m/s^2, along -z
  double platen_speed = 0.1;       ///< m/s (docs/speed-vs-error.md)
  /// Beyond the seed (frictionless platens): Coulomb coefficient at both platens in the crushing,
  /// [0, 10]; 0 = frictionless. PlaneWalls::set_friction (kappa 2/7; the stone's spheres do not
  /// spin, the force acts on their centres); the rigid placement stays frictionless.
  double platen_friction = 0;
  double drop_fraction = 0.5;      ///< a drop: F < this x peak, (0, 1)
  double split_fraction = 0.85;    ///< a drop with the largest fragment below this share of the particles is a failure, (0, 1]
  double recovery_travel_ratio = 0.5;  ///< ... and so is a drop not followed by a new peak within this x the travel at the peak ...
  double recovery_min_strain = 0.01;   ///< ... or within this x d0 of travel, whichever is larger (the first contacts bounce) ...
  double min_failure_breaks = 0.005;   ///< ... and if at least this share of the bonds (at least 1) broke since the peak
  double post_failure_travel_ratio = 0.1;  ///< travel after the failure, x travel at failure
  double max_travel_fraction = 0.25;  ///< stop after this x d0 of platen travel
  std::size_t relax_steps = 2000;  ///< damped steps on the lower platen before loading
  std::size_t max_steps = 50'000'000;  ///< hard limit of loading steps
  std::size_t sample_every = 20;   ///< steps between samples (CSV rows)
  int points_per_circle = 32;      ///< K of the contact-area hull

  void validate() const {
    rock.validate();
    stone.validate();
    if (particles < 10 || particles > 10'000'000) throw_invalid("particles", double(particles), "in [10, 1e7]");
    require_range("radius_ratio", radius_ratio, 1.0, 10.0);
    require_positive("reference_radius", reference_radius, "m");
    require_range("packing_margin", packing_margin, 0.0, 100.0);
    require_range("gravity", gravity, 0.0, 1e4, true, true, "m/s^2");
    require_range("platen_speed", platen_speed, 0.0, 1e3, false, true, "m/s");
    require_range("platen_friction", platen_friction, 0.0, 10.0);
    require_range("drop_fraction", drop_fraction, 0.0, 1.0, false, false);
    require_range("split_fraction", split_fraction, 0.0, 1.0, false, true);
    require_range("recovery_travel_ratio", recovery_travel_ratio, 0.0, 100.0, false, true);
    require_range("recovery_min_strain", recovery_min_strain, 0.0, 0.9);
    require_range("min_failure_breaks", min_failure_breaks, 0.0, 1.0);
    require_range("post_failure_travel_ratio", post_failure_travel_ratio, 0.0, 100.0);
    require_range("max_travel_fraction", max_travel_fraction, 0.0, 0.9, false, true);
    if (max_steps < 1) throw_invalid("max_steps", 0.0, ">= 1", "steps");
    if (sample_every < 1) throw_invalid("sample_every", 0.0, ">= 1", "steps");
    require_range("points_per_circle", points_per_circle, 3, 4096);
    require_positive("placement_stiffness", placement_stiffness, "N/m");
    require_range("min_bonds", min_bonds, 0, 12);
    require_range("rigidity_max_gap", rigidity_max_gap, 0.0, 10.0);
    require_range("placement_damping_rate", placement_damping_rate, 0.0, 1e9, true, true, "1/s");
  }

  /// Mean particle radius (m) that gives `particles` particles in a stone on average.
  [[nodiscard]] double radius_min_for_target() const {
    const double ev = mean_stone_volume(stone);
    const double v = rock.solid_fraction_guess * ev / double(particles);  // mean particle volume
    const double q = radius_ratio;
    // E[r^3] for r uniform in [rmin, q rmin] = rmin^3 (q^4 - 1) / (4 (q - 1)), or rmin^3 for q = 1
    const double m3 = q > 1 ? (q * q * q * q - 1) / (4 * (q - 1)) : 1.0;
    return std::cbrt(v / (4.0 / 3.0 * std::numbers::pi * m3));
  }
};

/// A bonded stone, ready to be crushed.
struct CrushStone {
  BondedBody<double> body;         ///< particles (world frame), bonds, clusters
  StoneShape shape;                ///< the half-spaces in the packing frame (before the rotation)
  StoneDescriptors descriptors;    ///< of the stone cut from the packing
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< random rotation applied after the cut
  std::size_t pruned = 0;          ///< particles inside the shape dropped as mechanisms (< min_bonds bonds) or outside the largest bonded part
  RigidityReport rigidity;         ///< floppy modes before / after and the bonds added (rigidify; zeros when off)
  std::vector<Index> packing_index; ///< the kept particles' indices in the packing they were cut from
  std::size_t packing_particles = 0;  ///< particles of that packing
  std::size_t packing_stones = 1;  ///< stones cut from that packing (make_crush_stone_batch)
  double packing_solid_fraction = 0;
  PackingStats packing_stats;      ///< of that packing, at its end (make_box_packing)
  double packing_wall_seconds = 0;  ///< making that packing (shared by its stones), s
  PackingStop packing_stop = PackingStop::max_steps;
  double radius_min = 0, radius_max = 0;  ///< m
  // placement
  bool placed_at_rest = false;     ///< the rigid fall ended at rest
  bool stable_face = false;        ///< the centre of mass projects inside the contact polygon at rest
  std::size_t placement_steps = 0;
  double placement_time = 0;       ///< simulated s
  std::size_t placement_contacts = 0;  ///< particles within 1e-3 r of the platen after placement
};

/// The rock parameters of the packing stones are cut from (step 1 of the header): radii from
/// the target count (radius_min_for_target, radius_ratio), particles = 0 (from the box), the
/// time-like packing rates scaled by reference_radius / r_mean.
inline RockParams stone_packing_rock(const StoneCrushParams& p) {
  p.validate();
  RockParams rp = p.rock;
  rp.radius_min = p.radius_min_for_target();
  rp.radius_max = rp.radius_min * p.radius_ratio;
  rp.particles = 0;
  const double rmean = 0.5 * (rp.radius_min + rp.radius_max);
  const double rate_scale = p.reference_radius / rmean;
  rp.growth_rate *= rate_scale;
  rp.packing_damping_rate *= rate_scale;
  return rp;
}

/// Steps 2 (the cut), 3, 4 and 5 of the header for one stone whose half-spaces `shape` are given
/// in the frame of `packing` (particles of the packing, radii and positions as packed): cut,
/// prune, describe, bond (bond_body with `rng`), rigidify (if p.rigidify), rotate by a uniformly
/// random rotation (drawn from `rng`) about the centroid and shift so that the lowest particle
/// touches z = 0. `rp` are the rock parameters the packing was made with (stone_packing_rock).
/// The packing_* fields of the result are left for the caller; packing_index holds the indices
/// of the kept particles in `packing`.
inline CrushStone cut_crush_stone(const StoneCrushParams& p, const RockParams& rp, const System<double>& packing,
                                  const StoneShape& shape, std::mt19937_64& rng) {
  CrushStone cs;
  cs.shape = shape;
  cs.radius_min = rp.radius_min;
  cs.radius_max = rp.radius_max;
  const std::vector<Index> members = cut_stone(packing, cs.shape, p.cut);
  if (members.size() < 10)
    throw InvalidParameter("the stone holds " + std::to_string(members.size()) +
                           " particles (fewer than 10): raise 'particles' or the stone size");
  // Mechanisms out: a particle held by fewer than three central bonds can swing without
  // resistance (a corner particle pushed by a platen would just slide away), so particles with
  // fewer than min_bonds bonding partners inside the stone are dropped, repeatedly, and then
  // everything outside the largest bonded component.
  std::vector<Index> kept_idx = members;
  {
    System<double> probe;
    for (Index i : members) probe.add(packing.x[i], packing.radius[i] * (1 + rp.bond_gap), rp.density);
    const auto pairs = overlapping_pairs(probe);
    const std::size_t n = members.size();
    std::vector<std::vector<Index>> nb(n);
    for (const auto& [a, b] : pairs) {
      nb[a].push_back(b);
      nb[b].push_back(a);
    }
    std::vector<char> gone(n, 0);
    std::vector<int> deg(n);
    for (std::size_t i = 0; i < n; ++i) deg[i] = int(nb[i].size());
    std::vector<Index> queue;
    for (std::size_t i = 0; i < n; ++i)
      if (deg[i] < p.min_bonds) {
        gone[i] = 1;
        queue.push_back(Index(i));
      }
    while (!queue.empty()) {
      const Index i = queue.back();
      queue.pop_back();
      for (Index j : nb[i])
        if (!gone[j] && --deg[j] < p.min_bonds) {
          gone[j] = 1;
          queue.push_back(j);
        }
    }
    std::vector<std::uint32_t> bi, bj;
    std::vector<std::uint8_t> alive;
    for (const auto& [a, b] : pairs)
      if (!gone[a] && !gone[b]) {
        bi.push_back(a);
        bj.push_back(b);
        alive.push_back(1);
      }
    const Fragments fr = fragments_of(n, bi, bj, alive);
    kept_idx.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (!gone[i] && fr.label[i] == 0) kept_idx.push_back(members[i]);
    cs.pruned = n - kept_idx.size();
  }
  if (kept_idx.size() < 10)
    throw InvalidParameter("the stone holds " + std::to_string(kept_idx.size()) +
                           " rigidly bonded particles (fewer than 10): raise 'particles' or the stone size");
  cs.descriptors = describe_stone(packing, kept_idx, cs.shape);
  System<double> kept;
  kept.reserve(kept_idx.size());
  for (Index i : kept_idx) kept.add(packing.x[i], packing.radius[i], rp.density);
  cs.packing_index = std::move(kept_idx);
  cs.body = bond_body(rp, std::move(kept), rng, 0);
  if (p.rigidify) {
    cs.rigidity = add_rigidity_bonds(cs.body.system, cs.body.bonds,
                                     RigidityBondLaw{rp.bond_modulus, rp.damping_ratio, rp.tensile_strength, rp.compressive_strength},
                                     p.rigidity_max_gap, 0);
    cs.body.bond_coordination = 2.0 * double(cs.body.bonds.size()) / double(cs.body.system.size());
  }

  // uniformly random rotation about the centroid (Shoemake)
  const double u1 = double(rng() >> 11) * 0x1.0p-53, u2 = double(rng() >> 11) * 0x1.0p-53, u3 = double(rng() >> 11) * 0x1.0p-53;
  const double tau = 2.0 * std::numbers::pi;
  const Eigen::Quaterniond q(std::sqrt(1 - u1) * std::sin(tau * u2), std::sqrt(1 - u1) * std::cos(tau * u2),
                             std::sqrt(u1) * std::sin(tau * u3), std::sqrt(u1) * std::cos(tau * u3));
  cs.rotation = q.normalized().toRotationMatrix();
  auto& X = cs.body.system;
  const Eigen::Vector3d c = cs.descriptors.centroid;
  double zmin = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < X.size(); ++i) {
    X.x[i] = cs.rotation * (X.x[i] - c);
    zmin = std::min(zmin, X.x[i].z() - X.radius[i]);
  }
  for (auto& x : X.x) x.z() -= zmin;
  return cs;
}

/// Where the stones of one packing go (make_crush_stone_batch), all axis aligned as drawn. They
/// are dropped one after the other, in order, into a heap on a square footprint of side
/// W = max(cbrt(sum of polytope volumes / 0.5), the largest x and y extents): for each of 5 x 5
/// positions of its bounding box across the footprint, the lowest height at which it is
/// disjoint from the stones already placed (exact test: no vertex of the intersection of the
/// two polytopes, detail::polytopes_intersect; bisection between the floor and the top of the
/// heap, every accepted position tested) is found, and the lowest of these is taken. Then
/// `sweeps` times each stone in order is moved along -z, -x and -y in turn as far as it stays
/// disjoint from all others (bisection again). The packing box is the stones' bounding box plus
/// `margin` on every side (the floor of the heap is at `margin`). Every pair of stone regions is
/// disjoint (checked at the end; an Error otherwise), so no particle of the packing can be in
/// two stones. One stone: box = its bounding box + 2 margin, as make_crush_stone always did.
struct StoneHeapLayout {
  double footprint = 0;                            ///< W, m
  Eigen::Vector3d box = Eigen::Vector3d::Zero();   ///< packing box [0, box], m
  std::vector<Eigen::Vector3d> shift;              ///< translation of each stone's shape into the box, m
};

namespace detail {

/// Whether the convex polytopes {x : n.x <= d + n.s} of the half-spaces a (shifted by sa) and b
/// (shifted by sb) have a common point, within tol (m): the intersection of the two is a bounded
/// polytope, non-empty iff one of its vertices exists, i.e. a point where three of the planes
/// meet (independent normals) that satisfies all of them (n.x - d <= tol).
inline bool polytopes_intersect(const std::vector<HalfSpace>& a, const Eigen::Vector3d& sa, const std::vector<HalfSpace>& b,
                                const Eigen::Vector3d& sb, double tol) {
  std::vector<Eigen::Vector3d> n;
  std::vector<double> d;
  n.reserve(a.size() + b.size());
  d.reserve(a.size() + b.size());
  for (const auto& h : a) {
    n.push_back(h.normal);
    d.push_back(h.offset + h.normal.dot(sa));
  }
  for (const auto& h : b) {
    n.push_back(h.normal);
    d.push_back(h.offset + h.normal.dot(sb));
  }
  const std::size_t m = n.size();
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) {
      const Eigen::Vector3d nij = n[i].cross(n[j]);
      if (nij.squaredNorm() < 1e-20) continue;
      for (std::size_t k = j + 1; k < m; ++k) {
        const double det = nij.dot(n[k]);
        if (std::abs(det) < 1e-10) continue;
        // Cramer: x = (d_i (n_j x n_k) + d_j (n_k x n_i) + d_k (n_i x n_j)) / det
        const Eigen::Vector3d x = (d[i] * n[j].cross(n[k]) + d[j] * n[k].cross(n[i]) + d[k] * nij) / det;
        bool in = true;
        for (std::size_t q = 0; q < m && in; ++q) in = n[q].dot(x) - d[q] <= tol;
        if (in) return true;
      }
    }
  return false;
}

}  // namespace detail

/// The layout of StoneHeapLayout for `shapes` (any frame), margin in m, `sweeps` >= 0.
inline StoneHeapLayout stone_heap_layout(const std::vector<StoneShape>& shapes, double margin, int positions = 5, int sweeps = 2) {
  if (positions < 2 || positions > 1000) throw_invalid("layout positions", positions, "in [2, 1000]");
  if (sweeps < 0 || sweeps > 1000) throw_invalid("layout sweeps", sweeps, "in [0, 1000]");
  if (shapes.empty()) throw InvalidParameter("stone_heap_layout: no stones");
  if (!(margin >= 0) || !std::isfinite(margin)) throw_invalid("packing margin", margin, ">= 0 and finite", "m");
  StoneHeapLayout g;
  const std::size_t m = shapes.size();
  std::vector<Eigen::Vector3d> lo, ext;
  double size = 0, volume = 0, wmin = 0;
  for (const auto& s : shapes) {
    const StonePolytope P = stone_polytope(s);
    lo.push_back(P.lo);
    ext.push_back(P.hi - P.lo);
    size = std::max(size, (P.hi - P.lo).maxCoeff());
    wmin = std::max({wmin, P.hi.x() - P.lo.x(), P.hi.y() - P.lo.y()});
    volume += P.volume;
  }
  g.footprint = std::max(std::cbrt(volume / 0.5), wmin);
  g.shift.resize(m);
  if (m == 1) {
    g.box = ext[0].array() + 2 * margin;
    g.shift[0] = Eigen::Vector3d::Constant(margin) - lo[0];
    return g;
  }
  std::vector<Eigen::Vector3d> at(m);  // low corner of each bounding box
  const double tol = 1e-6 * size;      // a touching pair counts as intersecting
  auto fits = [&](std::size_t k, const Eigen::Vector3d& corner, std::size_t others) {
    for (std::size_t o = 0; o < others; ++o) {
      if (o == k) continue;
      bool apart = false;  // bounding boxes apart: disjoint
      for (int d = 0; d < 3 && !apart; ++d)
        apart = corner[d] > at[o][d] + ext[o][d] + tol || at[o][d] > corner[d] + ext[k][d] + tol;
      if (apart) continue;
      if (detail::polytopes_intersect(shapes[k].planes, corner - lo[k], shapes[o].planes, at[o] - lo[o], tol)) return false;
    }
    return true;
  };
  // lowest fitting move (0 ... room) of stone k from `c` along -axis d, by bisection
  auto slide = [&](std::size_t k, Eigen::Vector3d c, int d, double room, std::size_t others) {
    Eigen::Vector3d t = c;
    t[d] -= room;
    if (fits(k, t, others)) return room;
    double ok = 0, bad = room;  // moves known to fit / not to fit
    for (int it = 0; it < 30 && bad - ok > tol; ++it) {
      const double h = 0.5 * (ok + bad);
      t = c;
      t[d] -= h;
      (fits(k, t, others) ? ok : bad) = h;
    }
    return ok;
  };
  const int G = positions;
  double top = margin;  // top of the heap
  for (std::size_t k = 0; k < m; ++k) {
    double best = std::numeric_limits<double>::max();
    for (int a = 0; a < G; ++a)
      for (int b = 0; b < G; ++b) {
        const Eigen::Vector3d c(margin + (g.footprint - ext[k].x()) * a / (G - 1), margin + (g.footprint - ext[k].y()) * b / (G - 1),
                                top + tol);
        const double z = c.z() - slide(k, c, 2, c.z() - margin, k);
        if (z < best) {
          best = z;
          at[k] = Eigen::Vector3d(c.x(), c.y(), z);
        }
      }
    top = std::max(top, at[k].z() + ext[k].z());
  }
  for (int sweep = 0; sweep < sweeps; ++sweep)
    for (std::size_t k = 0; k < m; ++k)
      for (int d : {2, 0, 1}) {
        const double room = at[k][d] - margin;
        if (room > tol) at[k][d] -= slide(k, at[k], d, room, m);
      }
  for (std::size_t k = 0; k < m; ++k)
    if (!fits(k, at[k], m)) throw Error("stone_heap_layout: stone " + std::to_string(k) + " overlaps another (internal error)");
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < m; ++k) hi = hi.cwiseMax(at[k] + ext[k]);
  g.box = hi.array() + margin;
  for (std::size_t k = 0; k < m; ++k) g.shift[k] = at[k] - lo[k];
  return g;
}

/// Stones cut from one packing, and the packing.
struct CrushStoneBatch {
  RockPacking<double> packing;     ///< the shared packing (particles as packed)
  StoneHeapLayout layout;
  std::vector<CrushStone> stones;  ///< their packing_index refer to packing.system
};

/// `count` stones from one packing (the seed, section 3: "extracted from a large sphere packing
/// by removal of the unnecessary particles"): the shapes are drawn (axis aligned, in order),
/// laid out disjoint in a heap (stone_heap_layout, margin packing_margin x r_max), one packing
/// of the whole box is made (make_box_packing with stone_packing_rock), and each stone is cut
/// from it in order (cut_crush_stone: prune, bond, rigidify, random rotation). Every draw comes
/// from `rng` in that order, so the batch is reproducible. No particle of the packing is in two
/// stones. With count = 1 this is make_crush_stone.
inline CrushStoneBatch make_crush_stone_batch(const StoneCrushParams& p, std::size_t count, std::mt19937_64& rng) {
  p.validate();
  if (count < 1 || count > 100'000) throw_invalid("stones per packing", double(count), "in [1, 100000]");
  StoneParams sp = p.stone;
  sp.random_orientation = false;
  std::vector<StoneShape> shapes;
  shapes.reserve(count);
  for (std::size_t k = 0; k < count; ++k) shapes.push_back(make_stone(sp, rng));
  const RockParams rp = stone_packing_rock(p);
  CrushStoneBatch b;
  b.layout = stone_heap_layout(shapes, p.packing_margin * rp.radius_max);
  b.packing = make_box_packing<double>(rp, b.layout.box, rng);
  b.stones.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    shapes[k].translate(b.layout.shift[k]);
    CrushStone cs = cut_crush_stone(p, rp, b.packing.system, shapes[k], rng);
    cs.packing_particles = b.packing.system.size();
    cs.packing_solid_fraction = b.packing.stats.solid_fraction;
    cs.packing_stats = b.packing.stats;
    cs.packing_wall_seconds = b.packing.wall_seconds;
    cs.packing_stop = b.packing.stop;
    cs.packing_stones = count;
    b.stones.push_back(std::move(cs));
  }
  return b;
}

/// Draws the shape, packs, cuts and bonds a stone (see the header comment): one stone from its
/// own packing (make_crush_stone_batch with count 1). The particles are returned rotated about
/// their centroid, with the lowest particle touching z = 0 (place_stone then puts it on the
/// platen).
inline CrushStone make_crush_stone(const StoneCrushParams& p, std::mt19937_64& rng) {
  return std::move(make_crush_stone_batch(p, 1, rng).stones.front());
}

/// One sample of the loading phase.
struct CrushSample {
  double time = 0;          ///< since the start of loading, s
  double travel = 0;        ///< platen approach d0 - d, m
  double distance = 0;      ///< platen distance d, m
  double force = 0;         ///< mean of the two platen forces, N
  double force_top = 0;     ///< N
  double force_bottom = 0;  ///< N
  std::size_t broken = 0;   ///< bonds broken since the start of loading
  std::size_t compressive = 0;
  double kinetic_energy = 0;  ///< J
  std::size_t step = 0;
};

/// Result of one crushing test.
struct CrushResult {
  bool failed = false;               ///< a drop with a split was seen
  double failure_force = 0;          ///< peak force before the failure drop (the largest force if none), N
  double platen_distance_at_failure = 0;  ///< d at the peak, m
  double platen_distance_at_contact = 0;  ///< d0, m
  double sigma_char = 0;             ///< F / d^2, Pa
  ContactArea upper, lower;          ///< at the peak
  double area_max = 0, area_min = 0; ///< m^2
  double p_min = 0;                  ///< F / A_max, Pa
  double p_avg = 0;                  ///< 2 F / (A_min + A_max), Pa
  double breakage_strain = 0;        ///< (d0 - d_failure) / d0
  std::size_t broken_at_failure = 0;     ///< bonds broken during loading up to the peak
  std::size_t compressive_at_failure = 0;
  double compressive_failure_fraction = 0;
  std::size_t broken_total = 0;      ///< during loading, to the end of the run
  std::size_t compressive_total = 0;
  std::string failure_mode = "none"; ///< "split", "no_recovery" or "none"
  std::size_t drops = 0;             ///< drops below drop_fraction x the running peak with bonds broken since it (chips and the failure; not bounces)
  double largest_fragment_fraction = 1;  ///< at the end
  std::size_t fragments_over_10 = 0;     ///< fragments of >= 10 particles at the end
  double kinetic_to_elastic_at_peak = 0;
  std::size_t particles = 0, bonds = 0;
  std::size_t relax_steps = 0, loading_steps = 0;
  double time_step = 0, critical_time_step = 0;  ///< time step at the set-up and the guard's step then, s
  std::string time_step_method = "guard";  ///< RockParams::time_step_method of the rock parameters
  double stable_time_step = 0;       ///< the step dt_fraction applied to at the set-up (guard or spectral with allowance), s
  double spectral_time_step = 0;     ///< spectral method: the spectral step without allowance at the set-up, s (0: guard)
  double final_time_step = 0;        ///< time step at the end (the spectral method recomputes it), s
  double wall_seconds = 0;
  std::string stopped_by;
  std::vector<CrushSample> samples;
};

using StoneCrushSim = Simulator<StoneCrushConfig<double>>;

/// Optional hooks: on_sample after every sample; on_step after every step.
struct CrushCallbacks {
  std::function<void(const CrushSample&)> on_sample;
  std::function<void(const StoneCrushSim&, bool loading)> on_step;
  std::function<void(const StoneCrushSim&)> on_end;  ///< once, after the last step
};

/// Places the stone on the lower platen z = 0 (see the header comment).
inline void place_stone(const StoneCrushParams& p, CrushStone& st) {
  p.validate();
  auto& X = st.body.system;
  st.placed_at_rest = false;
  st.stable_face = false;
  st.placement_steps = 0;
  st.placement_time = 0;
  st.placement_contacts = 0;
  if (p.placement == StonePlacement::flat) {
    // shortest principal axis vertical (about the centre of mass), then the fall below
    const auto [axis, c] = shortest_principal_axis(X);
    const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (auto& x : X.x) x = turn * (x - c) + c;
  }
  if (p.placement == StonePlacement::gravity || p.placement == StonePlacement::flat) {
    if (!(p.gravity > 0))
      throw_invalid("gravity", p.gravity, std::string("> 0 for placement = ") + to_string(p.placement) + " (use as_cut without gravity)",
                    "m/s^2");
    PlaneSettleParams sp;
    sp.plane_z = 0;
    sp.gravity = p.gravity;
    sp.stiffness = p.placement_stiffness;
    sp.restitution = restitution_from_damping_ratio(p.rock.damping_ratio);
    sp.damping_rate = p.placement_damping_rate;
    const PlaneSettleResult r = settle_on_plane(X, sp);
    apply_placement(X, active_particles(X), r);
    st.placed_at_rest = r.at_rest;
    st.stable_face = r.stable_face;
    st.placement_steps = std::size_t(r.steps);
    st.placement_time = r.time;
  }
  // the lowest particle exactly touching the platen (the rigid placement leaves an overlap of
  // about M g / (n k_placement), which would otherwise load the platen contacts at once)
  double zmin = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < X.size(); ++i) zmin = std::min(zmin, X.x[i].z() - X.radius[i]);
  for (auto& x : X.x) x.z() -= zmin;
  // particles within 1e-3 r of the platen: the resting contacts
  for (std::size_t i = 0; i < X.size(); ++i) st.placement_contacts += X.x[i].z() - X.radius[i] <= 1e-3 * X.radius[i];
}

/// Where a crushing test stands between two steps: everything besides the Simulator that the
/// relaxation and loading loops need (phase, step counters, the loading constants, the peak,
/// drops and failure tracking, the contact areas at the peak, the samples so far). A
/// checkpoint saves it (write / read) next to the Simulator; see StoneCrushRun.
struct StoneCrushState {
  enum class Phase : std::uint8_t { relaxing = 0, loading = 1, finished = 2 };
  Phase phase = Phase::relaxing;
  std::size_t bottom = 0, top = 1;  ///< platen indices in the walls
  std::size_t relax_done = 0;       ///< relaxation steps done
  std::size_t step = 0;             ///< loading steps done
  double d0 = 0, t_load = 0;        ///< platen distance and time when loading starts
  std::size_t log0 = 0, log_seen = 0, compressive = 0;
  std::size_t peak = 0;             ///< index of the peak sample
  double elastic_at_peak = 0, ke_at_peak = 0;
  double fail_travel = -1;          ///< travel at the failure peak (-1: not failed)
  bool dropped = false;             ///< a drop below drop_fraction x peak since the last peak
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero();  ///< horizontal centre of mass when loading starts, m
  double wall_before = 0;           ///< s of wall-clock time spent before the current process
  CrushResult res;                  ///< what is known so far: set-up values, samples, areas at the peak, drops, failure

  template <class W>
  static void put_area(W& w, const ContactArea& a) {
    w.put(a.hull_area); w.put(a.circle_area); w.put(a.particles); w.put(a.hull_vertices); w.put(a.hull);
  }
  template <class R>
  static void get_area(R& r, ContactArea& a) {
    r.get(a.hull_area); r.get(a.circle_area); r.get(a.particles); r.get(a.hull_vertices); r.get(a.hull);
  }
  template <class W>
  void write(W& w) const {
    w.put(phase); w.put(bottom); w.put(top); w.put(relax_done); w.put(step); w.put(d0); w.put(t_load); w.put(log0);
    w.put(log_seen); w.put(compressive); w.put(peak); w.put(elastic_at_peak); w.put(ke_at_peak); w.put(fail_travel);
    w.put(wall_before); w.put(dropped); w.put(c0);
    // the result fields set before the evaluation (see StoneCrushRun::finish)
    w.put(res.failed); w.put(res.platen_distance_at_contact); put_area(w, res.upper); put_area(w, res.lower);
    w.put(res.failure_mode); w.put(res.drops); w.put(res.particles); w.put(res.bonds); w.put(res.relax_steps);
    w.put(res.loading_steps); w.put(res.time_step); w.put(res.critical_time_step); w.put(res.stopped_by);
    w.put(static_cast<std::uint64_t>(res.samples.size()));
    for (const CrushSample& s : res.samples) {
      w.put(s.time); w.put(s.travel); w.put(s.distance); w.put(s.force); w.put(s.force_top); w.put(s.force_bottom);
      w.put(s.broken); w.put(s.compressive); w.put(s.kinetic_energy); w.put(s.step);
    }
    // appended with the spectral time step (a checkpoint written before has none: read below)
    w.put(res.time_step_method); w.put(res.stable_time_step); w.put(res.spectral_time_step);
  }
  template <class R>
  void read(R& r) {
    r.get(phase); r.get(bottom); r.get(top); r.get(relax_done); r.get(step); r.get(d0); r.get(t_load); r.get(log0);
    r.get(log_seen); r.get(compressive); r.get(peak); r.get(elastic_at_peak); r.get(ke_at_peak); r.get(fail_travel);
    r.get(wall_before); r.get(dropped); r.get(c0);
    res = CrushResult{};
    r.get(res.failed); r.get(res.platen_distance_at_contact); get_area(r, res.upper); get_area(r, res.lower);
    r.get(res.failure_mode); r.get(res.drops); r.get(res.particles); r.get(res.bonds); r.get(res.relax_steps);
    r.get(res.loading_steps); r.get(res.time_step); r.get(res.critical_time_step); r.get(res.stopped_by);
    res.samples.resize(static_cast<std::size_t>(r.template get<std::uint64_t>()));
    for (CrushSample& s : res.samples) {
      r.get(s.time); r.get(s.travel); r.get(s.distance); r.get(s.force); r.get(s.force_top); r.get(s.force_bottom);
      r.get(s.broken); r.get(s.compressive); r.get(s.kinetic_energy); r.get(s.step);
    }
    if (r.remaining() > 0) {
      r.get(res.time_step_method); r.get(res.stable_time_step); r.get(res.spectral_time_step);
    } else {  // a checkpoint of a build without the spectral method: the guard's step
      res.time_step_method = "guard";
      res.stable_time_step = res.critical_time_step;
    }
    r.expect_end();
  }
};

/// One crushing test that can be advanced step by step, saved between two steps and continued:
///
///   StoneCrushRun run(p, stone);                   // platens and Simulator
///   while (!run.finished()) run.advance(cb);       // one step each (relaxation, then loading)
///   CrushResult r = run.finish(cb);                // evaluation, then cb.on_end
///
/// run_stone_crushing is exactly this loop. To checkpoint, save run.sim() and
/// run.state_for_checkpoint() (StoneCrushState::write); StoneCrushRun(p, restored_sim,
/// restored_state) continues it. The stone is not needed again: its particles and bonds are
/// part of the Simulator.
class StoneCrushRun {
 public:
  /// Sets up the test on (a copy of) the placed stone. Throws InvalidParameter for bad
  /// parameters or a stone inside the lower platen.
  StoneCrushRun(const StoneCrushParams& p, CrushStone st)
      : p_(p), t_start_(std::chrono::steady_clock::now()), sim_(setup(std::move(st))) {}

  /// Continues a test from a Simulator and a state saved between two steps (same parameters).
  StoneCrushRun(const StoneCrushParams& p, StoneCrushSim sim, StoneCrushState state)
      : p_(p), st_(std::move(state)), t_start_(std::chrono::steady_clock::now()), sim_(std::move(sim)) {
    p_.validate();
  }

  [[nodiscard]] bool finished() const { return st_.phase == StoneCrushState::Phase::finished; }
  [[nodiscard]] const StoneCrushSim& sim() const { return sim_; }
  [[nodiscard]] const StoneCrushState& state() const { return st_; }
  [[nodiscard]] const StoneCrushParams& params() const { return p_; }
  /// Steps done so far, relaxation and loading.
  [[nodiscard]] std::size_t steps_done() const { return st_.relax_done + st_.step; }
  /// The state with wall_before including the time spent in this process (what a checkpoint saves).
  [[nodiscard]] StoneCrushState state_for_checkpoint() const {
    StoneCrushState s = st_;
    s.wall_before = wall_seconds();
    return s;
  }

  /// One step: a relaxation step, or (the first time after the relaxation: the start of the
  /// loading with the upper platen put on the stone) a loading step with its sample and the
  /// failure tests. Does nothing once finished.
  void advance(const CrushCallbacks& cb = {}) {
    using Phase = StoneCrushState::Phase;
    if (st_.phase == Phase::finished) return;
    if (st_.phase == Phase::relaxing && st_.relax_done >= p_.relax_steps) begin_loading(cb);
    if (st_.phase == Phase::relaxing) {
      const std::size_t k = st_.relax_done;
      step_and_recheck();
      ++st_.relax_done;
      if (cb.on_step) cb.on_step(sim_, false);
      if (k % 1000 == 999) check_finite("relaxing");
      return;
    }
    load_step(cb);
  }

  /// The evaluation of a finished test (see the header comment), then cb.on_end.
  CrushResult finish(const CrushCallbacks& cb = {}) const {
    if (!finished()) throw Error("StoneCrushRun::finish: the test has not finished");
    CrushResult res = st_.res;
    const double d0 = st_.d0;
    const CrushSample& pk = res.samples[st_.peak];
    res.failure_force = pk.force;
    res.platen_distance_at_failure = pk.distance;
    res.sigma_char = pk.distance > 0 ? pk.force / (pk.distance * pk.distance) : 0.0;
    res.area_max = std::max(res.upper.hull_area, res.lower.hull_area);
    res.area_min = std::min(res.upper.hull_area, res.lower.hull_area);
    res.p_min = res.area_max > 0 ? pk.force / res.area_max : 0.0;
    res.p_avg = res.area_max + res.area_min > 0 ? 2 * pk.force / (res.area_min + res.area_max) : 0.0;
    res.breakage_strain = d0 > 0 ? (d0 - pk.distance) / d0 : 0.0;
    res.broken_at_failure = pk.broken;
    res.compressive_at_failure = pk.compressive;
    res.compressive_failure_fraction = pk.broken ? double(pk.compressive) / double(pk.broken) : 0.0;
    res.broken_total = res.samples.back().broken;
    res.compressive_total = res.samples.back().compressive;
    res.kinetic_to_elastic_at_peak = st_.elastic_at_peak > 0 ? st_.ke_at_peak / st_.elastic_at_peak : 0.0;
    {
      const Fragments fr = fragments_of(sim_.system().size(), sim_.bonds());
      res.largest_fragment_fraction = fr.largest_fraction();
      res.fragments_over_10 = fr.count_at_least(10);
    }
    if (cb.on_end) cb.on_end(sim_);
    res.wall_seconds = wall_seconds();
    res.final_time_step = double(sim_.time_step());
    return res;
  }

 private:
  using S = double;
  using V = Vec3<S>;

  [[nodiscard]] double wall_seconds() const {
    return st_.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  /// One Simulator step; with the spectral method, a new spectral step when the step broke
  /// another spectral_recheck_fraction of the bonds (detail::spectral_recheck_due).
  void step_and_recheck() {
    const std::size_t before = sim_.break_log().size();
    sim_.step();
    if (p_.rock.time_step_method != TimeStepMethod::spectral) return;
    const std::size_t period = detail::spectral_recheck_period(sim_.bonds().size(), p_.rock.spectral_recheck_fraction);
    if (detail::spectral_recheck_due(before, sim_.break_log().size(), period)) respectral();
  }
  /// The spectral step now (the relaxation's damping cap 0.1 / eta while it is on).
  void respectral() {
    const double eta = double(sim_.integrator().eta);
    (void)set_spectral_time_step(sim_, p_.rock.dt_fraction, eta > 0 ? 0.1 / eta : std::numeric_limits<double>::infinity());
  }

  double check_finite(const char* phase) const {
    const double ke = sim_.kinetic_energy();
    if (!std::isfinite(ke))
      throw Error(std::string("stone_crushing: the kinetic energy became non-finite while ") + phase + " at step " +
                  std::to_string(sim_.steps()) + " (time step too large?)");
    return ke;
  }

  /// Platens and Simulator (called once, from the first constructor).
  StoneCrushSim setup(CrushStone st) {
    const StoneCrushParams& p = p_;
    p.validate();
    const RockParams& rp = p.rock;
    CrushResult& res = st_.res;
    res.particles = st.body.system.size();
    res.bonds = st.body.bonds.size();

    const double kb = st.body.mean_bond_stiffness;
    const double kc = rp.contact_stiffness > 0 ? rp.contact_stiffness : kb;
    const double kw = rp.platen_stiffness > 0 ? rp.platen_stiffness : rp.platen_stiffness_factor * kb;
    const double e = restitution_from_damping_ratio(rp.damping_ratio);

    auto& X = st.body.system;
    double zmin = std::numeric_limits<double>::max(), zmax = -zmin;
    for (std::size_t i = 0; i < X.size(); ++i) {
      zmin = std::min(zmin, X.x[i].z() - X.radius[i]);
      zmax = std::max(zmax, X.x[i].z() + X.radius[i]);
    }
    if (!(zmin > -1e-3 * st.body.mean_radius))
      throw InvalidParameter("the stone starts inside the lower platen: lowest particle surface at z = " + std::to_string(zmin) +
                             " m, must be >= 0 (the platen is the plane z = 0)");
    const double H = zmax - zmin;

    PlaneWalls<S> walls;
    st_.bottom = walls.add_plane("bottom", V(0, 0, 0), V(0, 0, 1), kw, e);
    st_.top = walls.add_plane("top", V(0, 0, zmax + 10 * H), V(0, 0, -1), kw, e);
    if (p.platen_friction > 0) walls.set_friction_all(S(p.platen_friction));

    const double eta = std::numbers::pi * std::sqrt(rp.bond_modulus / rp.density) / H;
    typename StoneCrushConfig<S>::integrator integ{};
    integ.eta = S(eta);
    Gravity<S> grav;
    grav.g = V(0, 0, -p.gravity);
    StoneCrushSim sim(std::move(X), {.neighbor = typename StoneCrushConfig<S>::neighbor(S(rp.skin_fraction * st.body.mean_radius)),
                                     .contact = {S(kc), S(e)},
                                     .walls = std::move(walls),
                                     .body_force = grav,
                                     .integrator = integ,
                                     .bonds = std::move(st.body.bonds),
                                     .failure = ProgressiveFailure<S>(S(rp.alpha), S(rp.b))});
    sim.set_max_contacts(rp.max_contacts);
    res.critical_time_step = double(sim.critical_time_step());
    res.time_step_method = to_string(rp.time_step_method);
    if (rp.time_step_method == TimeStepMethod::spectral) {
      // the upper platen is out of reach now; its contacts are in the allowance (up to three
      // walls per particle), and the step is recomputed when loading starts
      const SpectralTimeStep sts = set_spectral_time_step(sim, rp.dt_fraction, 0.1 / eta);
      res.stable_time_step = sts.time_step_with_allowance;
      res.spectral_time_step = sts.time_step;
      res.time_step = double(sim.time_step());
    } else {
      res.stable_time_step = res.critical_time_step;
      double dt = std::min(rp.dt_fraction * res.critical_time_step, 0.1 / eta);
      sim.set_time_step(S(dt));
      res.time_step = dt;
    }
    return sim;
  }

  /// End of the relaxation: damping off, the upper platen put on the stone and set moving,
  /// the sample at travel 0 and its contact areas.
  void begin_loading(const CrushCallbacks& cb) {
    const StoneCrushParams& p = p_;
    CrushResult& res = st_.res;
    res.relax_steps = p.relax_steps;
    sim_.integrator().eta = S(0);
    check_finite("relaxing");
    auto& W = sim_.walls();
    const std::size_t top = st_.top, bottom = st_.bottom;
    {
      double ztop = -std::numeric_limits<double>::max();
      const auto& Y = sim_.system();
      for (std::size_t i = 0; i < Y.size(); ++i) ztop = std::max(ztop, Y.x[i].z() + Y.radius[i]);
      W[top].point = V(0, 0, ztop);
    }
    W[top].velocity = V(0, 0, -p.platen_speed);
    // spectral method: the step of the loading configuration (upper platen on the stone, no damping)
    if (p.rock.time_step_method == TimeStepMethod::spectral) respectral();
    st_.d0 = double(W[top].point.z() - W[bottom].point.z());
    res.platen_distance_at_contact = st_.d0;
    st_.t_load = sim_.time();
    st_.log0 = sim_.break_log().size();
    st_.log_seen = st_.log0;
    st_.compressive = 0;
    st_.peak = 0;
    st_.elastic_at_peak = 0;
    st_.ke_at_peak = 0;
    res.samples.push_back(sample_now(0));
    if (cb.on_sample) cb.on_sample(res.samples.back());
    areas_now(res.upper, res.lower);
    st_.step = 0;
    st_.fail_travel = -1;
    st_.dropped = false;
    st_.c0 = centre_xy();
    res.stopped_by = "max_steps";
    st_.phase = StoneCrushState::Phase::loading;
  }

  CrushSample sample_now(std::size_t step) {
    const auto& W = sim_.walls();
    const std::size_t top = st_.top, bottom = st_.bottom;
    CrushSample s;
    s.step = step;
    s.time = sim_.time() - st_.t_load;
    s.distance = double(W[top].point.z() - W[bottom].point.z());
    s.travel = st_.d0 - s.distance;
    s.force_top = double(W[top].normal_force());
    s.force_bottom = double(W[bottom].normal_force());
    s.force = 0.5 * (s.force_top + s.force_bottom);
    const auto& log = sim_.break_log();
    for (; st_.log_seen < log.size(); ++st_.log_seen)
      if (log[st_.log_seen].mode == BreakMode::compression) ++st_.compressive;
    s.broken = log.size() - st_.log0;
    s.compressive = st_.compressive;
    s.kinetic_energy = check_finite("loading");
    return s;
  }

  void areas_now(ContactArea& up, ContactArea& lo) const {
    const auto& W = sim_.walls();
    up = contact_area(sim_.system(), W[st_.top].point, W[st_.top].normal, p_.points_per_circle);
    lo = contact_area(sim_.system(), W[st_.bottom].point, W[st_.bottom].normal, p_.points_per_circle);
  }

  /// Mass-weighted horizontal centre of the particles, m.
  [[nodiscard]] Eigen::Vector2d centre_xy() const {
    const auto& Y = sim_.system();
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double m = 0;
    for (std::size_t i = 0; i < Y.size(); ++i) {
      c += Y.mass[i] * Y.x[i].template head<2>();
      m += Y.mass[i];
    }
    return Eigen::Vector2d(c / m);
  }

  void load_step(const CrushCallbacks& cb) {
    const StoneCrushParams& p = p_;
    CrushResult& res = st_.res;
    step_and_recheck();
    const std::size_t step = ++st_.step;
    if (cb.on_step) cb.on_step(sim_, true);
    bool stop = false;
    if (step % p.sample_every == 0) {
      const CrushSample s = sample_now(step);
      res.samples.push_back(s);
      if (cb.on_sample) cb.on_sample(s);
      const std::size_t k = res.samples.size() - 1;
      std::size_t& peak = st_.peak;
      const double d0 = st_.d0;
      if (!res.failed) {
        const bool was_dropped = st_.dropped;
        const CrushSample& pk = res.samples[peak];
        if (s.force > pk.force) {
          peak = k;
          st_.dropped = false;
          areas_now(res.upper, res.lower);
          const Energies en = sim_.energies();
          st_.elastic_at_peak = en.bond + en.contact + en.wall;
          st_.ke_at_peak = en.kinetic;
        } else if (s.force < p.drop_fraction * pk.force) {
          st_.dropped = true;
          const Fragments fr = fragments_of(sim_.system().size(), sim_.bonds());
          if (fr.largest_fraction() < p.split_fraction) {
            res.failed = true;
            res.failure_mode = "split";
          }
        }
        // a drop without broken bonds is a rearrangement (the stone tips or slides on the
        // frictionless platens), not a fracture
        const CrushSample& pk2 = res.samples[peak];
        const double min_breaks = std::max(1.0, p.min_failure_breaks * double(res.bonds));
        const bool fractured = double(s.broken - pk2.broken) >= min_breaks;
        // a drop counts once it comes with broken bonds (a bounce at first contact or a
        // rearrangement does not); both conditions only grow between two peaks, so the previous
        // sample tells whether this drop was counted already
        if (st_.dropped && fractured) {
          const bool counted = was_dropped && k > peak + 1 && double(res.samples[k - 1].broken - pk2.broken) >= min_breaks;
          if (!counted) ++res.drops;
        }
        if (!res.failed && st_.dropped && fractured &&
            s.travel >= pk2.travel + std::max(p.recovery_travel_ratio * pk2.travel, p.recovery_min_strain * d0)) {
          res.failed = true;
          res.failure_mode = "no_recovery";
        }
        if (res.failed) st_.fail_travel = res.samples[peak].travel;
      }
      if (res.failed && s.travel >= st_.fail_travel * (1 + p.post_failure_travel_ratio)) {
        res.stopped_by = "failure";
        stop = true;
      } else if (s.travel >= p.max_travel_fraction * d0) {
        res.stopped_by = "max_travel";
        stop = true;
      } else if (!res.failed && step % (p.sample_every * 50) == 0 && (centre_xy() - st_.c0).norm() > 0.5 * d0) {
        // frictionless platens can squeeze a stone out sideways (a contact on an inclined
        // face); it is then no longer loaded
        res.stopped_by = "ejected";
        stop = true;
      }
    }
    if (stop || step >= p.max_steps) {
      res.loading_steps = step;
      st_.phase = StoneCrushState::Phase::finished;
    }
  }

  StoneCrushParams p_;
  StoneCrushState st_;
  std::chrono::steady_clock::time_point t_start_;
  StoneCrushSim sim_;
};

/// Crushes (a copy of) the stone. Throws InvalidParameter for bad parameters, Error if the run
/// blows up. The loop of StoneCrushRun, which see for a test that can be checkpointed.
inline CrushResult run_stone_crushing(const StoneCrushParams& p, CrushStone st, const CrushCallbacks& cb = {}) {
  StoneCrushRun run(p, std::move(st));
  while (!run.finished()) run.advance(cb);
  return run.finish(cb);
}

/// Writes the description of a stone (everything but its particles and bonds, which are in
/// the Simulator of the test, and its half-spaces) for a checkpoint; read_stone_info reads it.
template <class W>
void write_stone_info(W& w, const CrushStone& s) {
  const auto& d = s.descriptors;
  w.put(s.body.cluster); w.put(s.body.clusters); w.put(s.body.mean_radius); w.put(s.body.bond_coordination);
  w.put(s.body.mean_bond_stiffness); w.put(s.body.mean_bond_overlap);
  w.put(d.particles); w.put(d.particle_volume); w.put(d.polytope_volume); w.put(d.equivalent_diameter);
  w.put(d.solid_fraction); w.put(d.centroid); w.put(d.axis_lengths); w.put(d.principal_axes); w.put(d.elongation);
  w.put(d.flatness); w.put(d.polytope_faces); w.put(d.surviving_faces); w.put(d.face_particles);
  w.put(s.rotation); w.put(s.pruned); w.put(s.packing_particles); w.put(s.packing_solid_fraction);
  w.put(s.packing_wall_seconds); w.put(s.packing_stop); w.put(s.radius_min); w.put(s.radius_max);
  w.put(s.placed_at_rest); w.put(s.stable_face); w.put(s.placement_steps); w.put(s.placement_time);
  w.put(s.placement_contacts);
  w.put(s.rigidity.analysed); w.put(s.rigidity.floppy_before); w.put(s.rigidity.floppy_after); w.put(s.rigidity.added); w.put(s.rigidity.candidates);
  w.put(s.rigidity.max_added_gap);
}
/// Reads what write_stone_info wrote (the stone's system, bonds and shape stay as they are).
template <class R>
void read_stone_info(R& r, CrushStone& s) {
  auto& d = s.descriptors;
  r.get(s.body.cluster); r.get(s.body.clusters); r.get(s.body.mean_radius); r.get(s.body.bond_coordination);
  r.get(s.body.mean_bond_stiffness); r.get(s.body.mean_bond_overlap);
  r.get(d.particles); r.get(d.particle_volume); r.get(d.polytope_volume); r.get(d.equivalent_diameter);
  r.get(d.solid_fraction); r.get(d.centroid); r.get(d.axis_lengths); r.get(d.principal_axes); r.get(d.elongation);
  r.get(d.flatness); r.get(d.polytope_faces); r.get(d.surviving_faces); r.get(d.face_particles);
  r.get(s.rotation); r.get(s.pruned); r.get(s.packing_particles); r.get(s.packing_solid_fraction);
  r.get(s.packing_wall_seconds); r.get(s.packing_stop); r.get(s.radius_min); r.get(s.radius_max);
  r.get(s.placed_at_rest); r.get(s.stable_face); r.get(s.placement_steps); r.get(s.placement_time);
  r.get(s.placement_contacts);
  r.get(s.rigidity.analysed); r.get(s.rigidity.floppy_before); r.get(s.rigidity.floppy_after); r.get(s.rigidity.added); r.get(s.rigidity.candidates);
  r.get(s.rigidity.max_added_gap);
  r.expect_end();
}

/// Adds the headline and diagnostic keys of one crushing test to a flat JSON summary.
inline void add_crush_to_summary(io::JsonSummary& js, const CrushResult& r, const std::string& prefix = "") {
  js.set(prefix + "failed", r.failed);
  js.set(prefix + "failure_force_n", r.failure_force);
  js.set(prefix + "platen_distance_at_failure_m", r.platen_distance_at_failure);
  js.set(prefix + "platen_distance_at_contact_m", r.platen_distance_at_contact);
  js.set(prefix + "sigma_char_pa", r.sigma_char);
  js.set(prefix + "area_upper_m2", r.upper.hull_area);
  js.set(prefix + "area_lower_m2", r.lower.hull_area);
  js.set(prefix + "contact_particles_upper", static_cast<long long>(r.upper.particles));
  js.set(prefix + "contact_particles_lower", static_cast<long long>(r.lower.particles));
  js.set(prefix + "hull_to_circle_area_upper", r.upper.ratio());
  js.set(prefix + "hull_to_circle_area_lower", r.lower.ratio());
  js.set(prefix + "p_min_pa", r.p_min);
  js.set(prefix + "p_avg_pa", r.p_avg);
  js.set(prefix + "breakage_strain", r.breakage_strain);
  js.set(prefix + "broken_bonds_at_failure", static_cast<long long>(r.broken_at_failure));
  js.set(prefix + "compressive_breaks_at_failure", static_cast<long long>(r.compressive_at_failure));
  js.set(prefix + "compressive_failure_fraction", r.compressive_failure_fraction);
  js.set(prefix + "broken_bonds", static_cast<long long>(r.broken_total));
  js.set(prefix + "compressive_breaks", static_cast<long long>(r.compressive_total));
  js.set(prefix + "compressive_failure_fraction_test", r.broken_total ? double(r.compressive_total) / double(r.broken_total) : 0.0);
  js.set(prefix + "failure_mode", r.failure_mode);
  js.set(prefix + "drops", static_cast<long long>(r.drops));
  js.set(prefix + "largest_fragment_fraction", r.largest_fragment_fraction);
  js.set(prefix + "fragments_of_10_or_more", static_cast<long long>(r.fragments_over_10));
  js.set(prefix + "kinetic_to_elastic_at_peak", r.kinetic_to_elastic_at_peak);
  js.set(prefix + "particles", static_cast<long long>(r.particles));
  js.set(prefix + "bonds", static_cast<long long>(r.bonds));
  js.set(prefix + "relax_steps", static_cast<long long>(r.relax_steps));
  js.set(prefix + "loading_steps", static_cast<long long>(r.loading_steps));
  js.set(prefix + "time_step_s", r.time_step);
  js.set(prefix + "critical_time_step_s", r.critical_time_step);
  js.set(prefix + "time_step_method", r.time_step_method);
  js.set(prefix + "stable_time_step_s", r.stable_time_step);
  js.set(prefix + "spectral_time_step_s", r.spectral_time_step);
  js.set(prefix + "final_time_step_s", r.final_time_step);
  js.set(prefix + "stopped_by", r.stopped_by);
  js.set(prefix + "wall_seconds", r.wall_seconds);
}

/// Adds the stone's description to a flat JSON summary.
inline void add_stone_to_summary(io::JsonSummary& js, const CrushStone& s, const std::string& prefix = "") {
  const auto& d = s.descriptors;
  js.set(prefix + "stone_volume_m3", d.polytope_volume);
  js.set(prefix + "stone_equivalent_diameter_m", d.equivalent_diameter);
  js.set(prefix + "stone_solid_fraction", d.solid_fraction);
  js.set(prefix + "stone_elongation", d.elongation);
  js.set(prefix + "stone_flatness", d.flatness);
  js.set(prefix + "stone_axis_l_m", d.axis_lengths[0]);
  js.set(prefix + "stone_axis_i_m", d.axis_lengths[1]);
  js.set(prefix + "stone_axis_s_m", d.axis_lengths[2]);
  js.set(prefix + "stone_polytope_faces", static_cast<long long>(d.polytope_faces));
  js.set(prefix + "stone_surviving_faces", static_cast<long long>(d.surviving_faces));
  js.set(prefix + "pruned_particles", static_cast<long long>(s.pruned));
  if (s.rigidity.analysed) {  // only with rigidify (the analysis costs a dense eigen decomposition)
    js.set(prefix + "floppy_modes", static_cast<long long>(s.rigidity.floppy_before));
    js.set(prefix + "floppy_modes_after_rigidity_bonds", static_cast<long long>(s.rigidity.floppy_after));
    js.set(prefix + "rigidity_bonds_added", static_cast<long long>(s.rigidity.added));
    js.set(prefix + "rigidity_max_added_gap", s.rigidity.max_added_gap);
  }
  js.set(prefix + "mean_radius_m", s.body.mean_radius);
  js.set(prefix + "radius_min_m", s.radius_min);
  js.set(prefix + "radius_max_m", s.radius_max);
  js.set(prefix + "bond_coordination", s.body.bond_coordination);
  js.set(prefix + "mean_bond_stiffness_n_per_m", s.body.mean_bond_stiffness);
  js.set(prefix + "clusters", static_cast<long long>(s.body.clusters));
  js.set(prefix + "packing_particles", static_cast<long long>(s.packing_particles));
  js.set(prefix + "packing_solid_fraction", s.packing_solid_fraction);
  js.set(prefix + "packing_stopped_by", bdem::to_string(s.packing_stop));
  js.set(prefix + "packing_wall_seconds", s.packing_wall_seconds);
  js.set(prefix + "placed_at_rest", s.placed_at_rest);
  js.set(prefix + "placed_on_stable_face", s.stable_face);
  js.set(prefix + "placement_steps", static_cast<long long>(s.placement_steps));
  js.set(prefix + "placement_time_s", s.placement_time);
  js.set(prefix + "placement_contacts", static_cast<long long>(s.placement_contacts));
}

}  // namespace bdem::scenes
