#pragma once
// Walls made of infinite planes and of solid axis-aligned boxes.
//
// A plane is given by a point p (m) and a unit normal n pointing into the region where the
// particles live. Particle i touches it when its overlap delta = r_i - n . (x_i - p) > 0. The
// contact uses its own linear spring-dashpot (stiffness and restitution set per wall,
// independently of the particle law: the seed uses 2x and 0.01x the bond stiffness), with the
// particle's mass as effective mass. A plane may move at a constant velocity (a platen); every
// plane accumulates the reaction force the particles exert on it in the current step.
//
// A box wall (add_solid_box; the sleeper of the seed's section 5.2) is a rigid axis-aligned
// cuboid with centre c = point and half extents h (m) that the particles stay outside of. With
// d = x_i - c and q the point of the box nearest to x_i (d clamped to [-h, h] per axis), the
// contact normal is e = (d - q) / |d - q| and the overlap delta = r_i - |d - q|: a sphere
// against a face, an edge or a corner. A centre inside the box (|d - q| = 0) is pushed out
// through the nearest face, with delta = r_i + its depth below that face, so the force stays
// continuous and repulsive. `normal` of a box is only the direction normal_force() reports
// along (for a sleeper pressed down: -z, its bottom face). The neighbor-skin skipping of the
// Simulator uses clearance(), the exact distance to the box less the radius, so a box is left
// out of the force loop only when no particle can reach any of its faces.
// The wall controllers (StressServo, StressPiston) and the radius expansion's wall counts
// treat their walls as planes: give them plane walls only.
//
// Friction (set_friction; beyond the seed, whose walls are frictionless): a wall with Coulomb
// coefficient mu > 0 adds to its normal force F_n the tangential spring and dashpot of
// CoulombSpringDashpot (k_t = kappa k_wall, the same damping ratio, |F_t| <= mu F_n), with the
// relative velocity of the contact point: v_t the tangential part of v_i + omega_i x a - v_wall,
// a = -(r_i - delta) e the arm from the centre to the wall's surface (omega_i = 0 on spheres
// without rotation: the force acts on the centre, no torque; with rotation the torque a x F_t
// is added). Each (wall, particle) pair keeps its elongation xi (m) while it touches, turned
// into the current tangent plane every step (a box edge or corner turns the normal), reset to
// zero when the particle leaves the wall. A frictional wall's force includes the tangential part
// (`force`; normal_force() stays the normal push for a plane).
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/contact/linear_spring_dashpot.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace bdem {

template <class S>
struct PlaneWall {
  std::string name;          ///< label used in output (e.g. "upper_platen")
  Vec3<S> point;             ///< a point on the plane, m
  Vec3<S> normal;            ///< unit normal towards the particles
  Vec3<S> velocity;          ///< constant velocity of the plane, m/s
  LinearSpringDashpot<S> law;///< wall-particle contact law
  Vec3<S> force = Vec3<S>::Zero();  ///< force exerted by the particles on the wall in the last step, N
  Vec3<S> start_point;       ///< point at construction, to report the displacement
  bool solid_box = false;    ///< a solid axis-aligned box (add_solid_box) instead of a plane
  Vec3<S> half_extent = Vec3<S>::Zero();  ///< box: half side lengths, m (fixed once added)
  /// the tangential law (built by set_friction from `law`, mu and kappa; mu = 0: frictionless;
  /// rebuilt by PlaneWalls::prepare_history when `law` changed since)
  CoulombSpringDashpot<S> friction_law{S(1), S(1), S(0)};

  [[nodiscard]] S friction() const { return friction_law.friction(); }  ///< Coulomb coefficient mu at this wall
  /// Builds friction_law from `law` (its stiffness and restitution), mu and kappa = k_t / k.
  void build_friction_law(S mu, S kappa) { friction_law = CoulombSpringDashpot<S>(law.stiffness(), law.restitution(), mu, kappa); }
  /// Tangential spring k_t = kappa k of `law` (N/m; 0 when frictionless).
  [[nodiscard]] S tangential_stiffness() const { return friction() > S(0) ? friction_law.stiffness_ratio() * law.stiffness() : S(0); }

  [[nodiscard]] Vec3<S> displacement() const { return point - start_point; }
  [[nodiscard]] S normal_force() const { return -force.dot(normal); }  ///< compressive push, N (>= 0)
};

/// No walls at all: the wall phase compiles to nothing.
template <class S>
struct NoWalls {
  using scalar = S;
  static constexpr bool enabled = false;
  [[nodiscard]] std::size_t size() const { return 0; }
};

template <class S>
class PlaneWalls {
 public:
  using scalar = S;
  using wall_type = PlaneWall<S>;
  static constexpr bool enabled = true;

  /// Adds a plane through `point` (m) with normal `normal` (normalised here; must be non-zero)
  /// moving at `velocity` (m/s), contact stiffness (N/m) and restitution in (0, 1].
  std::size_t add_plane(std::string name, const Vec3<S>& point, const Vec3<S>& normal, S stiffness,
                        S restitution, const Vec3<S>& velocity = Vec3<S>::Zero()) {
    const S len = normal.norm();
    if (!(len > 0) || !normal.allFinite()) throw InvalidParameter("wall '" + name + "': normal must be a finite non-zero vector");
    if (!point.allFinite() || !velocity.allFinite()) throw InvalidParameter("wall '" + name + "': point and velocity must be finite");
    walls_.push_back({std::move(name), point, normal / len, velocity, LinearSpringDashpot<S>(stiffness, restitution),
                      Vec3<S>::Zero(), point});
    return walls_.size() - 1;
  }

  /// Adds a solid axis-aligned box with centre `centre` (m) and half side lengths `half_extent`
  /// (m, each > 0) that the particles stay outside of, moving at `velocity` (m/s); contact
  /// stiffness (N/m) and restitution in (0, 1]; normal_force() reports the push along
  /// `report_normal` (normalised; e.g. (0, 0, -1) for a sleeper whose bottom face presses down).
  std::size_t add_solid_box(std::string name, const Vec3<S>& centre, const Vec3<S>& half_extent, const Vec3<S>& report_normal,
                            S stiffness, S restitution, const Vec3<S>& velocity = Vec3<S>::Zero()) {
    for (int d = 0; d < 3; ++d)
      if (!(half_extent[d] > S(0)) || !std::isfinite(double(half_extent[d])))
        throw_invalid("wall '" + name + "': half extent", static_cast<double>(half_extent[d]), "> 0 and finite on every axis", "m");
    const std::size_t w = add_plane(std::move(name), centre, report_normal, stiffness, restitution, velocity);
    walls_[w].solid_box = true;
    walls_[w].half_extent = half_extent;
    return w;
  }

  /// Adds the six planes of the axis-aligned box [lo, hi] (m), normals pointing inside. Names:
  /// xmin, xmax, ymin, ymax, zmin, zmax.
  void add_box(const Vec3<S>& lo, const Vec3<S>& hi, S stiffness, S restitution) {
    for (int d = 0; d < 3; ++d)
      if (!(hi[d] > lo[d])) throw_invalid("box upper corner - lower corner", static_cast<double>(hi[d] - lo[d]), "> 0 on every axis", "m");
    const char* axes[] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d) {
      Vec3<S> n = Vec3<S>::Zero();
      n[d] = 1;
      add_plane(std::string(axes[d]) + "min", lo, n, stiffness, restitution);
      add_plane(std::string(axes[d]) + "max", hi, -n, stiffness, restitution);
    }
  }

  /// Coulomb friction at wall w (header comment): coefficient mu in [0, 10] (0 makes it
  /// frictionless again and drops its contact history) and tangential stiffness ratio
  /// kappa = k_t / k in (0, 1] (default 2/7). k_t and the damping ratio follow the wall's
  /// contact law `law`, also when it is changed later (prepare_history rebuilds the tangential law).
  void set_friction(std::size_t w, S mu, S kappa = S(2) / S(7)) {
    if (w >= walls_.size()) throw_invalid("wall index", static_cast<double>(w), "< the wall count " + std::to_string(walls_.size()));
    wall_type& p = walls_[w];
    p.build_friction_law(mu, kappa);
    if (history_.size() < walls_.size()) history_.resize(walls_.size());
    if (!(mu > S(0))) history_[w].clear();
  }
  /// The same friction at every wall.
  void set_friction_all(S mu, S kappa = S(2) / S(7)) {
    for (std::size_t w = 0; w < walls_.size(); ++w) set_friction(w, mu, kappa);
  }
  /// True when wall w has friction.
  [[nodiscard]] bool frictional(std::size_t w) const { return walls_[w].friction() > S(0); }
  /// True when any wall has friction.
  [[nodiscard]] bool any_frictional() const {
    for (const auto& p : walls_)
      if (p.friction() > S(0)) return true;
    return false;
  }
  /// Sizes the contact history of every frictional wall for n particles (the Simulator calls it
  /// before each force computation; a changed particle count starts a fresh history), and
  /// rebuilds the tangential law of a frictional wall whose contact law changed since set_friction.
  void prepare_history(std::size_t n) {
    if (history_.size() < walls_.size()) history_.resize(walls_.size());
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      wall_type& p = walls_[w];
      if (p.friction() > S(0)) {
        if (p.friction_law.normal_stiffness() != p.law.stiffness() || p.friction_law.restitution() != p.law.restitution())
          p.build_friction_law(p.friction(), p.friction_law.stiffness_ratio());
        if (history_[w].size() != n) history_[w].assign(n, Vec3<S>::Zero());
      } else if (!history_[w].empty()) {
        history_[w].clear();
      }
    }
  }
  /// Tangential elongation of particle i at frictional wall w, m (zero when apart).
  [[nodiscard]] Vec3<S> elongation(std::size_t w, std::size_t i) const {
    return w < history_.size() && i < history_[w].size() ? history_[w][i] : Vec3<S>::Zero();
  }
  /// Elastic energy of the tangential springs of the frictional walls, J.
  [[nodiscard]] double tangential_energy() const {
    double e = 0;
    for (std::size_t w = 0; w < history_.size() && w < walls_.size(); ++w) {
      const double kt = double(walls_[w].tangential_stiffness());
      for (const auto& xt : history_[w]) e += 0.5 * kt * double(xt.squaredNorm());
    }
    return e;
  }

  [[nodiscard]] std::size_t size() const { return walls_.size(); }
  wall_type& operator[](std::size_t w) { return walls_[w]; }
  const wall_type& operator[](std::size_t w) const { return walls_[w]; }
  auto begin() { return walls_.begin(); }
  auto end() { return walls_.end(); }
  auto begin() const { return walls_.begin(); }
  auto end() const { return walls_.end(); }

  /// Index of the wall called `name`; throws if there is none.
  [[nodiscard]] std::size_t find(std::string_view name) const {
    for (std::size_t w = 0; w < walls_.size(); ++w)
      if (walls_[w].name == name) return w;
    throw Error("no wall named '" + std::string(name) + "'");
  }

  /// Moves every plane by velocity * dt.
  void advance(S dt) {
    for (auto& w : walls_) w.point += w.velocity * dt;
  }

  /// Overlap (m, positive when touching) and unit contact normal (towards the particle) of a
  /// particle at x with radius r against a box wall (header comment).
  [[nodiscard]] static std::pair<S, Vec3<S>> box_contact(const wall_type& p, const Vec3<S>& x, S r) {
    const Vec3<S> d = x - p.point;
    const Vec3<S> q = d.cwiseMax(-p.half_extent).cwiseMin(p.half_extent);
    const Vec3<S> e = d - q;
    const S dist = e.norm();
    if (dist > S(0)) return {r - dist, e / dist};
    int k = 0;  // inside: out through the nearest face
    S depth = p.half_extent[0] - std::abs(d[0]);
    for (int a = 1; a < 3; ++a) {
      const S da = p.half_extent[a] - std::abs(d[a]);
      if (da < depth) {
        depth = da;
        k = a;
      }
    }
    Vec3<S> n = Vec3<S>::Zero();
    n[k] = d[k] < S(0) ? S(-1) : S(1);
    return {r + depth, n};
  }

  /// Overlap of a particle at x (m) with radius r (m) and wall w, m (positive when touching).
  [[nodiscard]] S overlap(std::size_t w, const Vec3<S>& x, S r) const {
    const wall_type& p = walls_[w];
    if (p.solid_box) [[unlikely]]
      return box_contact(p, x, r).first;
    return r - p.normal.dot(x - p.point);
  }

  /// Clearance of a particle at x with radius r from wall w, m: its distance from the plane, or
  /// from the nearest point of the box, less r (negative when touching; the Simulator's skin test).
  [[nodiscard]] S clearance(std::size_t w, const Vec3<S>& x, S r) const {
    const wall_type& p = walls_[w];
    if (p.solid_box) [[unlikely]]
      return -box_contact(p, x, r).first;
    return p.normal.dot(x - p.point) - r;
  }

  /// Unit normal of the contact of a particle at x with wall w, towards the particle.
  [[nodiscard]] Vec3<S> contact_normal(std::size_t w, const Vec3<S>& x) const {
    const wall_type& p = walls_[w];
    if (p.solid_box) [[unlikely]]
      return box_contact(p, x, S(0)).second;
    return p.normal;
  }

  /// True when a particle at x (m) with radius r (m) overlaps wall w.
  [[nodiscard]] bool touches(std::size_t w, const Vec3<S>& x, S r) const {
    const wall_type& p = walls_[w];
    if (p.solid_box) [[unlikely]]
      return box_contact(p, x, r).first > S(0);
    return r - p.normal.dot(x - p.point) > S(0);
  }

  /// Force of wall w on a particle at x with radius r, velocity v and inverse mass im (N);
  /// zero when not touching.
  [[nodiscard]] Vec3<S> force_on(std::size_t w, const Vec3<S>& x, S r, const Vec3<S>& v, S im) const {
    const wall_type& p = walls_[w];
    if (p.solid_box) [[unlikely]] {
      const auto [delta, n] = box_contact(p, x, r);
      if (!(delta > S(0))) return Vec3<S>::Zero();
      const S rate = -n.dot(v - p.velocity);
      return p.law.force(delta, rate, im) * n;
    }
    const S delta = r - p.normal.dot(x - p.point);
    if (!(delta > S(0))) return Vec3<S>::Zero();
    const S rate = -p.normal.dot(v - p.velocity);
    return p.law.force(delta, rate, im) * p.normal;
  }

  /// Force of frictional wall w on particle i at x with radius r, velocity v, spin omega (rad/s;
  /// zero without rotation) and inverse mass im (N), normal plus tangential (header comment);
  /// advances the pair's elongation by dt (s) and puts the torque about the centre in `torque`
  /// (N m). Zero force and a reset history when not touching. prepare_history(n) first; one
  /// writer per particle (threads may call it for different particles at once).
  Vec3<S> friction_force_on(std::size_t w, std::size_t i, const Vec3<S>& x, S r, const Vec3<S>& v, const Vec3<S>& omega, S im, S dt,
                            Vec3<S>& torque) {
    const wall_type& p = walls_[w];
    Vec3<S>& xi = history_[w][i];
    S delta;
    Vec3<S> e;
    if (p.solid_box) [[unlikely]] {
      std::tie(delta, e) = box_contact(p, x, r);
    } else {
      delta = r - p.normal.dot(x - p.point);
      e = p.normal;
    }
    if (!(delta > S(0))) {
      xi.setZero();
      torque.setZero();
      return Vec3<S>::Zero();
    }
    const Vec3<S> vr = v - p.velocity;
    const S fn = p.law.force(delta, -e.dot(vr), im);
    const Vec3<S> arm = -(r - delta) * e;
    const Vec3<S> vc = vr + omega.cross(arm);
    const Vec3<S> vt = vc - vc.dot(e) * e;
    Vec3<S> xt = advance_elongation(xi, e, vt, dt);
    const Vec3<S> ft = p.friction_law.tangential_force(fn, vt, im, xt);
    xi = xt;
    torque = arm.cross(ft);
    return fn * e + ft;
  }

  /// Largest contact stiffness of any wall, N/m (a frictional wall's bound includes its
  /// tangential spring acting on the spin: CoulombSpringDashpot::stiffness()).
  [[nodiscard]] S max_stiffness() const {
    S k = 0;
    for (const auto& w : walls_)
      k = std::max(k, w.friction() > S(0) ? CoulombSpringDashpot<S>::stiffness_bound(w.law.stiffness(), w.friction_law.stiffness_ratio())
                                          : w.law.stiffness());
    return k;
  }
  [[nodiscard]] S max_damping_ratio() const {
    S z = 0;
    for (const auto& w : walls_) z = std::max(z, w.law.damping_ratio());
    return z;
  }

  // ---- checkpoint hooks (core/state_hooks.hpp): every plane with its position, velocity,
  // contact law, start point and the reaction force of the last step. ----
  template <class W>
  void write_state(W& w) const {
    w.put(static_cast<std::uint64_t>(walls_.size()));
    for (const auto& p : walls_) {
      w.put(p.name); w.put(p.point); w.put(p.normal); w.put(p.velocity);
      p.law.write_state(w);
      w.put(p.force); w.put(p.start_point);
    }
    // appended with the box walls (a checkpoint written before has none: read only if present)
    for (const auto& p : walls_) {
      w.put(p.solid_box);
      w.put(p.half_extent);
    }
    // appended with the wall friction (likewise): mu, kappa and the elongations of each wall
    for (std::size_t k = 0; k < walls_.size(); ++k) {
      w.put(walls_[k].friction_law.friction());
      w.put(walls_[k].friction_law.stiffness_ratio());
      w.put(k < history_.size() ? history_[k] : std::vector<Vec3<S>>{});
    }
  }
  template <class R>
  void read_state(R& r) {
    const auto n = r.template get<std::uint64_t>();
    std::vector<wall_type> walls;
    for (std::uint64_t k = 0; k < n; ++k) {
      std::string name;
      Vec3<S> point, normal, velocity;
      r.get(name); r.get(point); r.get(normal); r.get(velocity);
      LinearSpringDashpot<S> law(S(1), S(1));
      law.read_state(r);
      wall_type p{std::move(name), point, normal, velocity, law, Vec3<S>::Zero(), point};
      r.get(p.force); r.get(p.start_point);
      walls.push_back(std::move(p));
    }
    if (r.remaining() > 0)
      for (auto& p : walls) {
        r.get(p.solid_box);
        r.get(p.half_extent);
      }
    std::vector<std::vector<Vec3<S>>> history(walls.size());
    if (r.remaining() > 0)
      for (std::size_t k = 0; k < walls.size(); ++k) {
        S mu = 0, kappa = 0;
        r.get(mu);
        r.get(kappa);
        r.get(history[k]);
        auto& p = walls[k];
        p.build_friction_law(mu, kappa);
        if (!(mu > S(0)) && !history[k].empty()) throw Error("checkpoint: contact history on a frictionless wall (corrupted walls section)");
      }
    walls_ = std::move(walls);
    history_ = std::move(history);
  }

 private:
  std::vector<wall_type> walls_;
  std::vector<std::vector<Vec3<S>>> history_;  ///< per wall, per particle: tangential elongation (frictional walls)
};

}  // namespace bdem
