#pragma once
// Placing a stone on a horizontal plane in a stable resting pose, the stone simulated as one
// rigid body of its spheres (rigid/rigid_body.hpp) falling under gravity.
//
// Why rigid: a scene that crushes a stone between platens needs the stone lying on the lower
// platen on a stable face, at rest. Settling the bonded stone itself would cost as much as a
// part of the crushing run; as a rigid body the settling costs one rigid-body step plus a
// contact test of the few spheres near the plane per time step. Measured (20 random 50 mm
// stones of 640-920 spheres of radius 2.6 mm, defaults, k = 1e9 N/m, one core): 0.01-1.1 s of
// simulated time, 0.07 s of CPU time on average and 0.16 s at most; 0.008 s at k = 1e7 N/m.
//
// Model (SI units):
//   * plane z = plane_z, upward normal e_z; gravity g along -z.
//   * every member sphere k (radius r_k, centre p_k) has a frictionless contact with the plane,
//     overlap delta_k = plane_z + r_k - p_k.z; normal force f_k = max(k delta_k + c_k d(delta_k)/dt,
//     0) along +z (linear spring-dashpot, repulsive only, like bdem's particle contacts). Its
//     torque about the centre of mass x is (p_k - x) x f_k e_z (the contact point and the centre
//     differ by a vertical vector, which gives no torque with a vertical force).
//   * c_k = 2 zeta sqrt(k m_eff,k), zeta = damping_ratio_from_restitution(restitution) (exact for
//     the repulsive-only law, contact/restitution.hpp), and m_eff,k the effective mass of the
//     rigid body at that contact in its current pose:
//       1/m_eff,k = 1/M + a_k . I_world^-1 a_k,   a_k = (p_k - x) x e_z,
//     so an isolated impact of the body on sphere k rebounds with the given restitution.
//   * optional absolute damping of v and omega at rate damping_rate (1/s), integrated exactly
//     (RigidBody::kick), so it never limits the time step. It removes the energy of the
//     gravity-driven rocking and tipping (the contact dashpots remove the rest).
//   * friction is not modelled: with vertical forces only, the centre of mass moves vertically
//     (it starts at rest) and the stone slides on the plane while it tips. The resting face is
//     then the one reached by tipping about edges without slipping resistance; this is enough
//     to find a stable face, which is all the placement needs.
// The stiffness here only serves the placement: a softer placement stiffness (e.g. 1e7 N/m)
// takes a sqrt(100) = 10 times larger time step and leaves a larger (still tiny) overlap; the
// resting face is usually the same (19 of 20 random 50 mm stones at 1e7 and at 1e8 N/m against
// 1e9 N/m; the tipping path of a stone balanced near an edge is sensitive to small changes).
// The returned pose is then used with the scene's own contact law.
//
// Procedure: the stone is first translated vertically so that its lowest sphere is
// initial_gap x size above the plane (size = diameter of the smallest sphere about the centre of
// mass enclosing every member, 2 max_k(|p_k - x| + r_k)), then released at rest, and stepped
// (RigidBody::step, second-order splitting) until it is at rest: for rest_steps consecutive
// steps, kinetic energy below rest_energy x M g size, at least min_contacts spheres touching the
// plane, and the plane force within rest_force x M g of the weight (the last condition rejects
// a stone that is momentarily slow but still vibrating on stiff contacts: a vibration energy of
// 1e-15 J at k = 1e9 N/m already means 1e-3 of M g); or until max_time / max_steps
// (at_rest = false).
//
// Time step. The contacts couple the vertical translation and the two horizontal rotations;
// with contacts c the stiffness and damping matrices in the generalised coordinates (x, theta)
// are K = k sum_c J_c J_c^T and C = sum_c c_c J_c J_c^T, J_c = (e_z, a_c), and
//   omega^2 = lambda_max(M^-1/2 K M^-1/2) <= trace = k sum_c J_c^T M^-1 J_c = k s1,
//   gamma   = lambda_max(M^-1/2 C M^-1/2) <= 2 zeta sqrt(k) sum_c sqrt(1/m_eff,c) = 2 zeta sqrt(k) s2,
// s1 = sum_c 1/m_eff,c, s2 = sum_c 1/sqrt(m_eff,c). The damping ratio of that mode is at most
// zeta_eff = gamma / (2 omega) = zeta s2 / sqrt(s1) (<= zeta sqrt(n) for n contacts: n dashpots
// in parallel on one mode, each set for the restitution of a single contact, damp it sqrt(n)
// times more), and the stable limit of the kick-drift-kick step for a damped oscillator is
//   dt_max = (2 / omega) (sqrt(1 + zeta_eff^2) - zeta_eff)
// (the rule of Simulator::critical_time_step). A priori, every contact has at most
//   1/m_eff <= 1/M + max_k max_|n|=1 (b_k x n) . diag(1/I) (b_k x n)   (<= 1/M + R_max^2 / I_1),
// the inner maximum being the largest eigenvalue of [b_k]x^T diag(1/I) [b_k]x for the body
// position b_k of each member (the "outermost" sphere in the inertia metric; R_max is the
// largest distance of a member from the centre of mass and I_1 the smallest principal moment).
// With n = max_contacts such contacts this gives time_step_bound; the automatic step is
// time_step_fraction x time_step_bound and a user time_step above time_step_bound throws
// InvalidParameter('time_step'). At run time the limit is re-evaluated every step from s1 and
// s2 of the contacts actually present: when more spheres touch than max_contacts allows (a flat
// face of many coplanar spheres), the automatic step is reduced to time_step_fraction x that
// limit and grows back (by 0.1 % per step, never above the base step) once they have left; a user
// step above the limit throws InvalidParameter('time_step') naming the number of contacts.
//
// Cost. Only spheres whose lowest point lies within one largest radius of the plane are tested
// (a candidate list rebuilt when the accumulated vertical displacement bound of the members,
// |dx_z| + |d(row 3 of R)| R_max per step, exceeds that margin), so a step costs O(candidates)
// and the stone's size matters little.
//
// Stable face (reported): the touching spheres' contact points, projected on the plane, have a
// 2D convex hull (geometry/convex_hull.hpp); the pose is stable if the centre of mass projects
// strictly inside it. stability_margin is the distance from that projection to the nearest hull
// edge (> 0 inside, < 0 outside or for fewer than 3 non-collinear contacts).
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>
#include <bdem/geometry/convex_hull.hpp>
#include <bdem/rigid/rigid_body.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace bdem {

/// Parameters of settle_on_plane (SI units).
struct PlaneSettleParams {
  double plane_z = 0;               ///< height of the plane, m (finite)
  double gravity = 9.81;            ///< gravitational acceleration along -z, m/s^2, > 0
  double stiffness = 1e9;           ///< sphere-plane contact stiffness k, N/m, > 0 (placement only)
  double restitution = 0.5;         ///< sphere-plane restitution e, (0, 1]
  double damping_rate = 5.0;        ///< absolute damping rate eta of v and omega, 1/s, >= 0
  double time_step = 0;             ///< s; 0: automatic (time_step_fraction x bound), else <= bound
  double time_step_fraction = 0.5;  ///< automatic step as a fraction of the bound, (0, 1]
  int max_contacts = 4;             ///< contacts n assumed in the time-step bound, >= 1 (automatic step: raised on the fly)
  double initial_gap = 1e-4;        ///< gap below the lowest sphere at release, fraction of size, [0, 1]
  double rest_energy = 1e-9;        ///< rest when kinetic energy < rest_energy x M g size, > 0
  double rest_force = 1e-4;         ///< ... and |plane force - M g| < rest_force x M g, (0, 1)
  long rest_steps = 2000;           ///< ... for this many consecutive steps, >= 1
  int min_contacts = 3;             ///< ... with at least this many spheres touching (at most all of them), >= 1
  double max_time = 10.0;           ///< simulated time limit, s, > 0
  long max_steps = 100'000'000;     ///< step limit, >= 1

  /// Throws InvalidParameter naming the first parameter outside its range.
  void validate() const {
    if (!std::isfinite(plane_z)) throw_invalid("plane_z", plane_z, "finite", "m");
    require_positive("gravity", gravity, "m/s^2");
    require_positive("stiffness", stiffness, "N/m");
    require_range("restitution", restitution, 0.0, 1.0, false, true);
    if (!(damping_rate >= 0) || !std::isfinite(damping_rate)) throw_invalid("damping_rate", damping_rate, ">= 0 and finite", "1/s");
    if (!(time_step >= 0) || !std::isfinite(time_step)) throw_invalid("time_step", time_step, ">= 0 (0: automatic) and finite", "s");
    require_range("time_step_fraction", time_step_fraction, 0.0, 1.0, false, true);
    require_range("max_contacts", max_contacts, 1, 1 << 30);
    require_range("initial_gap", initial_gap, 0.0, 1.0);
    require_positive("rest_energy", rest_energy);
    require_range("rest_force", rest_force, 0.0, 1.0, false, false);
    require_range("rest_steps", rest_steps, 1L, 1L << 40);
    require_range("min_contacts", min_contacts, 1, 1 << 30);
    require_positive("max_time", max_time, "s");
    require_range("max_steps", max_steps, 1L, 1L << 50);
  }
};

/// Result of settle_on_plane. World frame, SI units. The placement maps an initial member
/// position p to rotation * p + translation.
struct PlaneSettleResult {
  std::vector<Eigen::Vector3d> positions;  ///< member centres at the end, in input order, m
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< rotation applied to the stone
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< translation applied after the rotation, m
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();///< at the end, m
  double mass = 0;                  ///< M, kg
  double size = 0;                  ///< 2 max_k(|p_k - x| + r_k), m
  long steps = 0;                   ///< steps taken
  double time = 0;                  ///< simulated time, s
  double time_step = 0;             ///< base time step (automatic: time_step_fraction x time_step_bound), s
  double min_time_step = 0;         ///< smallest step taken (the automatic step shrinks while many spheres touch), s
  double time_step_bound = 0;       ///< stability bound for max_contacts worst-case contacts, s
  long time_step_reductions = 0;    ///< steps at which the automatic step was reduced
  bool at_rest = false;             ///< rest criterion met (else the time or step limit was hit)
  std::size_t touching = 0;         ///< spheres with positive overlap at the end
  std::size_t max_touching = 0;     ///< largest number of spheres touching at once during the run
  double max_overlap_ratio = 0;     ///< max over touching spheres of overlap / radius at the end
  double kinetic_energy = 0;        ///< at the end, J
  double plane_force = 0;           ///< sum of the plane forces at the end, N
  double weight = 0;                ///< M g, N
  bool force_balanced = false;      ///< |plane_force - weight| <= 1e-3 weight
  bool stable_face = false;         ///< centre of mass projects strictly inside the contact hull
  double stability_margin = 0;      ///< distance of that projection to the hull boundary (> 0 inside), m
};

namespace detail {

/// Signed distance (m) of point c to the boundary of the convex polygon `hull` (counter-clockwise):
/// > 0 inside. For fewer than 3 corners: minus the distance to the point or segment.
inline double convex_polygon_margin(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& c) {
  const std::size_t n = hull.size();
  if (n == 0) return -std::numeric_limits<double>::infinity();
  auto seg_dist = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    const Eigen::Vector2d ab = b - a;
    const double L2 = ab.squaredNorm();
    const double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
  };
  if (n == 1) return -(hull[0] - c).norm();
  if (n == 2) return -seg_dist(hull[0], hull[1], c);
  double inside = std::numeric_limits<double>::infinity();
  double outside = std::numeric_limits<double>::infinity();
  bool is_inside = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % n];
    const double len = (b - a).norm();
    const double s = cross2(a, b, c) / len;  // > 0: c left of a -> b (inside for CCW)
    if (s <= 0) is_inside = false;
    inside = std::min(inside, s);
    outside = std::min(outside, seg_dist(a, b, c));
  }
  return is_inside ? inside : -outside;
}

}  // namespace detail

/// Drops the stone of spheres (centres `positions` m, radii m, masses kg) on the plane and
/// returns its resting pose; see the file comment. Throws InvalidParameter naming the parameter
/// for bad spheres (rigid_body_properties) or bad parameters, or for a time_step above the
/// stability bound.
template <class S>
PlaneSettleResult settle_on_plane(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii,
                                  const std::vector<S>& masses, const PlaneSettleParams& p = {}) {
  p.validate();
  using V = Eigen::Vector3d;
  RigidBody body(positions, radii, masses);
  body.set_damping_rate(p.damping_rate);
  const std::size_t n = body.size();
  const auto& b = body.body_positions();
  const auto& r = body.radii();
  const double M = body.mass();
  const double k = p.stiffness;
  const double g = p.gravity;
  const V x_initial = body.position();
  const Eigen::Matrix3d R_initial = body.rotation();

  double size = 0, r_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    size = std::max(size, 2 * (b[i].norm() + r[i]));
    r_max = std::max(r_max, r[i]);
  }
  const double R_max = body.max_member_distance();

  // Lift or lower so that the lowest sphere is initial_gap x size above the plane.
  {
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) lowest = std::min(lowest, body.member_position(i).z() - r[i]);
    body.set_position(body.position() + V(0, 0, p.plane_z + p.initial_gap * size - lowest));
  }

  // Time-step bound (file comment).
  const double zeta = damping_ratio_from_restitution(p.restitution);
  double inv_meff_max = 0;  // max over members and orientations of a.I^-1 a, then + 1/M
  {
    const Eigen::Vector3d Dinv = body.principal_moments().cwiseInverse();
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Matrix3d X;  // [b]x, so that b x n = X n
      X << 0, -b[i].z(), b[i].y(), b[i].z(), 0, -b[i].x(), -b[i].y(), b[i].x(), 0;
      const Eigen::Matrix3d C = X.transpose() * Dinv.asDiagonal() * X;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C, Eigen::EigenvaluesOnly);
      inv_meff_max = std::max(inv_meff_max, std::max(es.eigenvalues()[2], 0.0));
    }
    // Never below the simple bound's 1/M nor above R_max^2 / I_1 (guards the eigen solver).
    inv_meff_max = 1.0 / M + std::min(inv_meff_max * (1 + 1e-12), R_max * R_max * Dinv[0]);
  }
  // Step limit of the damped oscillator with omega^2 = k s1 and damping rate 2 zeta sqrt(k) s2
  // (s1 = sum 1/m_eff, s2 = sum 1/sqrt(m_eff) over the contacts; file comment).
  auto limit = [&](double s1, double s2) {
    if (!(s1 > 0)) return std::numeric_limits<double>::infinity();
    const double z = zeta * s2 / std::sqrt(s1);
    return 2.0 / std::sqrt(k * s1) * (std::sqrt(1 + z * z) - z);
  };
  // The same for `contacts` worst-case contacts.
  auto bound = [&](double contacts) { return limit(contacts * inv_meff_max, contacts * std::sqrt(inv_meff_max)); };
  const int n_max = int(std::min<std::size_t>(std::size_t(p.max_contacts), n));
  const double base_bound = bound(n_max);
  const bool automatic = p.time_step == 0;
  double dt;
  if (automatic) {
    dt = p.time_step_fraction * bound(n_max);
  } else {
    dt = p.time_step;
    const double dc = bound(n_max);
    if (dt > dc) {
      std::ostringstream os;
      os.precision(6);
      os << "<= " << dc << " s, the stability bound (2 / omega_max)(sqrt(1 + zeta_eff^2) - zeta_eff) for max_contacts = "
         << n_max << " contacts of stiffness " << k << " N/m and restitution " << p.restitution
         << " on a body with min effective mass " << 1.0 / inv_meff_max << " kg";
      throw_invalid("time_step", dt, os.str(), "s");
    }
  }
  double dt_min = dt;

  // Candidate list of spheres near the plane.
  const double margin = r_max;
  std::vector<std::size_t> cand;
  cand.reserve(n);
  double disp = std::numeric_limits<double>::infinity();  // forces a build at the first evaluation
  double xz_prev = 0;
  V r3_prev = V::Zero();

  struct Eval {
    std::size_t touching = 0;
    double sum_inv_meff = 0;       // over touching spheres, 1/kg
    double sum_sqrt_inv_meff = 0;  // 1/sqrt(kg)
    double plane_force = 0;   // N
    double max_overlap_ratio = 0;
  } ev;

  auto evaluate = [&](const RigidBody& rb) {
    const Eigen::Matrix3d R = rb.rotation();
    const V x = rb.position();
    const V r3 = R.row(2).transpose();
    if (std::isfinite(disp)) disp += std::abs(x.z() - xz_prev) + (r3 - r3_prev).norm() * R_max;
    xz_prev = x.z();
    r3_prev = r3;
    if (!(disp <= margin)) {
      cand.clear();
      for (std::size_t i = 0; i < n; ++i)
        if (x.z() + r3.dot(b[i]) - r[i] - p.plane_z < margin) cand.push_back(i);
      disp = 0;
    }
    const Eigen::Matrix3d Iinv = R * rb.principal_moments().cwiseInverse().asDiagonal() * R.transpose();
    const V v = rb.velocity();
    const V w = Iinv * rb.angular_momentum();
    ev = Eval{};
    Wrench out;
    double Fz = 0;
    for (std::size_t i : cand) {
      const V arm = R * b[i];
      const double delta = p.plane_z + r[i] - (x.z() + arm.z());
      if (!(delta > 0)) continue;
      const V a(arm.y(), -arm.x(), 0.0);  // arm x e_z
      const double inv_meff = 1.0 / M + a.dot(Iinv * a);
      const double vn = v.z() + w.x() * arm.y() - w.y() * arm.x();  // (v + w x arm).z
      const double c = 2.0 * zeta * std::sqrt(k / inv_meff);  // 2 zeta sqrt(k m_eff)
      const double f = std::max(k * delta - c * vn, 0.0);
      ++ev.touching;
      ev.sum_inv_meff += inv_meff;
      ev.sum_sqrt_inv_meff += std::sqrt(inv_meff);
      ev.max_overlap_ratio = std::max(ev.max_overlap_ratio, delta / r[i]);
      Fz += f;
      out.torque += f * a;
    }
    ev.plane_force = Fz;
    out.force = V(0, 0, Fz - M * g);
    return out;
  };

  PlaneSettleResult res;
  res.mass = M;
  res.size = size;
  res.weight = M * g;
  const double ke_tol = p.rest_energy * M * g * size;
  const std::size_t min_contacts = std::min(std::size_t(p.min_contacts), n);  // a body of 1 or 2 spheres

  // Run-time check of the bound against the contacts present (file comment).
  auto check_step = [&](double t) {
    const double now = limit(ev.sum_inv_meff, ev.sum_sqrt_inv_meff);
    if (automatic) {
      const double target = p.time_step_fraction * std::min(base_bound, now);
      if (dt > target) {
        dt = target;
        ++res.time_step_reductions;
      } else if (dt < target) {
        dt = std::min(target, dt * 1.001);  // back towards the base step once contacts have left
      }
      dt_min = std::min(dt_min, dt);
    } else if (dt > now) {
      std::ostringstream os;
      os.precision(6);
      os << "<= " << now << " s: at t = " << t << " s " << ev.touching
         << " spheres touched the plane at once, more than max_contacts = " << n_max
         << " allows for this step (raise max_contacts, or leave time_step = 0 for the automatic step)";
      throw_invalid("time_step", dt, os.str(), "s");
    }
  };

  Wrench wr = evaluate(body);
  check_step(0.0);
  long quiet = 0;
  double t = 0;
  long steps = 0;
  while (steps < p.max_steps && t < p.max_time) {
    body.step(dt, wr, evaluate);
    ++steps;
    t += dt;
    res.max_touching = std::max(res.max_touching, ev.touching);
    check_step(t);
    const double ke = body.kinetic_energy();
    if (!std::isfinite(ke)) throw Error("settle_on_plane: the rigid body's state became non-finite");
    if (ke < ke_tol && ev.touching >= min_contacts &&
        std::abs(ev.plane_force - M * g) <= p.rest_force * M * g) {
      if (++quiet >= p.rest_steps) {
        res.at_rest = true;
        break;
      }
    } else {
      quiet = 0;
    }
  }

  res.steps = steps;
  res.time = t;
  res.time_step = automatic ? p.time_step_fraction * base_bound : p.time_step;
  res.min_time_step = dt_min;
  res.time_step_bound = base_bound;
  res.positions = body.member_positions();
  res.centre_of_mass = body.position();
  res.rotation = body.rotation() * R_initial.transpose();
  res.translation = body.position() - res.rotation * x_initial;
  res.touching = ev.touching;
  res.max_overlap_ratio = ev.max_overlap_ratio;
  res.kinetic_energy = body.kinetic_energy();
  res.plane_force = ev.plane_force;
  res.force_balanced = std::abs(res.plane_force - res.weight) <= 1e-3 * res.weight;

  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const V& q = res.positions[i];
    if (p.plane_z + r[i] - q.z() > 0) pts.emplace_back(q.x(), q.y());
  }
  const auto hull = convex_hull(std::move(pts));
  res.stability_margin =
      detail::convex_polygon_margin(hull, Eigen::Vector2d(res.centre_of_mass.x(), res.centre_of_mass.y()));
  res.stable_face = hull.size() >= 3 && res.stability_margin > 0;
  return res;
}

/// settle_on_plane for the particles `members` (indices) of a System: their centres, radii and
/// masses. Result positions are in the order of `members`.
template <class S, bool R>
PlaneSettleResult settle_on_plane(const System<S, R>& sys, const std::vector<Index>& members,
                                  const PlaneSettleParams& p = {}) {
  std::vector<Vec3<double>> x;
  std::vector<double> r, m;
  x.reserve(members.size());
  r.reserve(members.size());
  m.reserve(members.size());
  for (Index i : members) {
    if (i >= sys.size())
      throw InvalidParameter("invalid parameter 'members': index " + std::to_string(i) + " beyond the system of " +
                             std::to_string(sys.size()) + " particles");
    x.push_back(sys.x[i].template cast<double>());
    r.push_back(double(sys.radius[i]));
    m.push_back(double(sys.mass[i]));
  }
  return settle_on_plane(x, r, m, p);
}

/// Indices of the particles of `sys` that are not flagged removed, ascending.
template <class S, bool R>
std::vector<Index> active_particles(const System<S, R>& sys) {
  std::vector<Index> idx;
  idx.reserve(sys.size());
  for (std::size_t i = 0; i < sys.size(); ++i)
    if (!(sys.flags[i] & flag::removed)) idx.push_back(Index(i));
  return idx;
}

/// settle_on_plane for every particle of `sys` not flagged removed (result positions in the
/// order of active_particles(sys)).
template <class S, bool R>
PlaneSettleResult settle_on_plane(const System<S, R>& sys, const PlaneSettleParams& p = {}) {
  return settle_on_plane(sys, active_particles(sys), p);
}

/// Moves the particles `members` of `sys` to the settled positions of `res` (obtained with the
/// same members) and sets their velocities (and angular velocities) to zero.
template <class S, bool R>
void apply_placement(System<S, R>& sys, const std::vector<Index>& members, const PlaneSettleResult& res) {
  if (members.size() != res.positions.size())
    throw InvalidParameter("invalid parameter 'members': " + std::to_string(members.size()) +
                           " members for a placement of " + std::to_string(res.positions.size()) + " spheres");
  for (std::size_t k = 0; k < members.size(); ++k) {
    const Index i = members[k];
    if (i >= sys.size())
      throw InvalidParameter("invalid parameter 'members': index " + std::to_string(i) + " beyond the system");
    sys.x[i] = res.positions[k].template cast<S>();
    sys.v[i].setZero();
    if constexpr (R) sys.rot.omega[i].setZero();
  }
}

}  // namespace bdem
