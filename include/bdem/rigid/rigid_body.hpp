#pragma once
// Rigid bodies made of spheres: mass properties and a symplectic integrator.
//
// Mass properties (rigid_body_properties): every member sphere k (centre p_k, radius r_k, mass
// m_k) counts as a solid homogeneous sphere. Overlaps between members are not subtracted: the
// body's mass is the sum of the member masses, which is what a bonded packing of the same
// spheres carries.
//   M = sum m_k,  c = sum m_k p_k / M,
//   I = sum [ (2/5) m_k r_k^2 1 + m_k (|d_k|^2 1 - d_k d_k^T) ],  d_k = p_k - c   (about c).
// Principal moments I_1 <= I_2 <= I_3 and axes from Eigen's SelfAdjointEigenSolver; the axes
// (columns) are made a proper rotation (det = +1) by flipping the third one if needed. I is
// positive definite for any non-empty set (each sphere contributes (2/5) m r^2 > 0 to every
// axis).
//
// RigidBody state (all SI):
//   x  position of the centre of mass (world), m
//   q  orientation, a unit quaternion mapping body to world: p_world = x + R(q) b for a body
//      point b. The body frame is the principal frame, so the body inertia is
//      diag(I_1, I_2, I_3) with I_1 <= I_2 <= I_3 (kg m^2).
//   v  velocity of the centre of mass (world), m/s
//   L  angular momentum about the centre of mass (world), kg m^2/s. L rather than the angular
//      velocity is the state because the splitting below moves q at constant L (a torque-free
//      body keeps L exactly); the angular velocity is omega = R diag(1/I) R^T L.
//
// Integrator (RigidBody::step), for a force F and a torque T about the centre of mass (world):
//   kick(h/2):  v <- v + (h/2) F/M,   L <- L + (h/2) T
//   drift(h):   x <- x + h v,  q <- free rotor flow of length h (below)
//   F, T <- forces at the new state
//   kick(h/2)
// The free rotor H = sum_i Lb_i^2 / (2 I_i) (Lb = R^T L, body frame) is split into its three
// terms H_i. The flow of H_i alone is an exact rotation of the body about its principal axis i
// by the angle t Lb_i / I_i (Lb_i is constant along that flow; L in the world does not change,
// Lb rotates the opposite way). The rotor step is the symmetric (Strang) composition
//   R_1(h/2) R_2(h/2) R_3(h) R_2(h/2) R_1(h/2)
// of these exact flows. Each sub-flow is the exact flow of a Hamiltonian, so the composition is
// symplectic (a Poisson map preserving |L| and the Casimirs); it is symmetric, hence time
// reversible and of even order: second order. Combined with the kicks (exact flows of the
// potential part for piecewise-constant forces) in the same symmetric pattern, the whole step is
// the rigid-body analogue of velocity Verlet: second order, symplectic and time reversible for
// conservative forces, one force evaluation per step, energy error bounded (no drift) over long
// runs, and |L| of a torque-free body exact up to roundoff. It needs no solver for implicit
// equations (unlike implicit midpoint on the rotation) and keeps q on the rotation group (each
// sub-flow is a rotation; q is renormalised once per step against roundoff). This is the splitting
// of Dullweber, Leimkuhler and McLachlan (1997), also used in molecular dynamics for rigid
// molecules. Measured (tests/unit/test_rigid_body.cpp; moments 1, 2, 3 kg m^2, |omega| dt ~
// 0.01): relative energy error <= 5.5e-7 over 1e5 steps with the same maximum in the first and
// the last tenth, world L bit-exact, orientation error of order 2.00 against an RK4 reference.
// The sine and cosine of the small sub-step angles come from Taylor polynomials accurate to
// rounding (RigidBody::sin_cos), which halves the cost of a step.
//
// Damping (optional, rate eta >= 0, 1/s): dv/dt = F/M - eta v and dL/dt = T - eta L (the latter
// is an absolute damping of the angular velocity: torque -eta I_world omega = -eta L). Each
// kick integrates these exactly for the constant F, T of the half step:
//   v <- e^{-eta h/2} v + (1 - e^{-eta h/2}) F / (M eta)     (and the same for L with T),
// so the damping is unconditionally stable (the factor lies in (0, 1] for any h) and the
// undamped kick is the limit eta -> 0.
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace bdem {

/// Mass properties of a set of solid spheres, world frame, SI units.
struct RigidBodyProperties {
  double mass = 0;                                               ///< total mass M, kg
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();      ///< c, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();             ///< inertia tensor about c (world axes), kg m^2
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();   ///< I_1 <= I_2 <= I_3, kg m^2
  Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity();  ///< columns: world directions of the axes of I_1, I_2, I_3; det = +1
  std::vector<double> masses;                                    ///< per member sphere, kg
  std::vector<double> radii;                                     ///< per member sphere, m
};

namespace detail {

template <class S>
void rigid_check_spheres(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii) {
  if (positions.empty()) throw InvalidParameter("invalid parameter 'positions': a rigid body needs at least one sphere");
  if (radii.size() != positions.size())
    throw InvalidParameter("invalid parameter 'radii': " + std::to_string(radii.size()) + " radii for " +
                           std::to_string(positions.size()) + " positions");
  for (std::size_t k = 0; k < positions.size(); ++k) {
    if (!positions[k].allFinite())
      throw InvalidParameter("invalid parameter 'positions[" + std::to_string(k) + "]': must be finite");
    require_positive("radii[" + std::to_string(k) + "]", radii[k], "m");
  }
}

}  // namespace detail

/// Mass properties of spheres with centres `positions` (m), radii `radii` (m) and masses
/// `masses` (kg), each a solid sphere; see the file comment. Throws InvalidParameter (naming
/// the parameter and index) for an empty set, mismatched sizes, non-finite positions, or a
/// radius or mass that is not finite and > 0.
template <class S>
RigidBodyProperties rigid_body_properties(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii,
                                          const std::vector<S>& masses) {
  detail::rigid_check_spheres(positions, radii);
  if (masses.size() != positions.size())
    throw InvalidParameter("invalid parameter 'masses': " + std::to_string(masses.size()) + " masses for " +
                           std::to_string(positions.size()) + " positions");
  const std::size_t n = positions.size();
  RigidBodyProperties P;
  P.masses.resize(n);
  P.radii.resize(n);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    P.masses[k] = double(require_positive("masses[" + std::to_string(k) + "]", masses[k], "kg"));
    P.radii[k] = double(radii[k]);
    P.mass += P.masses[k];
    sum += P.masses[k] * positions[k].template cast<double>();
  }
  P.centre_of_mass = sum / P.mass;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = positions[k].template cast<double>() - P.centre_of_mass;
    const double m = P.masses[k], r = P.radii[k];
    I += m * ((0.4 * r * r + d.squaredNorm()) * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  P.inertia = 0.5 * (I + I.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(P.inertia);
  if (es.info() != Eigen::Success) throw Error("rigid_body_properties: eigen decomposition of the inertia tensor failed");
  P.principal_moments = es.eigenvalues();  // ascending
  P.principal_axes = es.eigenvectors();
  if (P.principal_axes.determinant() < 0) P.principal_axes.col(2) = -P.principal_axes.col(2);
  return P;
}

/// Mass properties of spheres of uniform density `density` (kg/m^3): m_k = 4/3 pi r_k^3 density.
template <class S>
RigidBodyProperties rigid_body_properties(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii,
                                          S density) {
  detail::rigid_check_spheres(positions, radii);
  require_positive("density", density, "kg/m^3");
  std::vector<S> m(radii.size());
  for (std::size_t k = 0; k < radii.size(); ++k) m[k] = sphere_mass(radii[k], density);
  return rigid_body_properties(positions, radii, m);
}

/// Force (N) and torque about the centre of mass (N m) on a rigid body, world frame.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

/// A rigid body of spheres: state, accessors and the splitting integrator of the file comment.
class RigidBody {
 public:
  using Vec = Eigen::Vector3d;
  using Quat = Eigen::Quaterniond;

  RigidBody() = default;

  /// The body of the spheres with mass properties `props` and world centres `positions` (m)
  /// (the positions `props` was computed from), at rest. Its orientation is the principal frame
  /// of `props`, so member k sits at body point R0^T (p_k - c) with R0 = props.principal_axes.
  template <class S>
  RigidBody(const RigidBodyProperties& props, const std::vector<Vec3<S>>& positions) {
    init(props, positions);
  }

  /// The body of spheres with centres `positions` (m), radii (m) and masses (kg), at rest.
  template <class S>
  RigidBody(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii, const std::vector<S>& masses) {
    init(rigid_body_properties(positions, radii, masses), positions);
  }

  /// The body of spheres with centres `positions` (m), radii (m) and uniform density (kg/m^3).
  template <class S>
  RigidBody(const std::vector<Vec3<S>>& positions, const std::vector<S>& radii, S density) {
    init(rigid_body_properties(positions, radii, density), positions);
  }

  // ---- state ---------------------------------------------------------------------------------

  [[nodiscard]] double mass() const { return mass_; }                            ///< kg
  [[nodiscard]] const Vec& principal_moments() const { return moments_; }        ///< body frame, kg m^2
  [[nodiscard]] const Vec& position() const { return x_; }                       ///< centre of mass, m
  [[nodiscard]] const Quat& orientation() const { return q_; }                   ///< body -> world, unit
  [[nodiscard]] Eigen::Matrix3d rotation() const { return q_.toRotationMatrix(); }  ///< R(q)
  [[nodiscard]] const Vec& velocity() const { return v_; }                       ///< centre of mass, m/s
  [[nodiscard]] const Vec& angular_momentum() const { return L_; }               ///< about c, world, kg m^2/s
  [[nodiscard]] double damping_rate() const { return eta_; }                     ///< 1/s

  void set_position(const Vec& x) { require_finite_vec("position", x); x_ = x; }
  /// Sets the orientation (normalised here; must be finite and non-zero).
  void set_orientation(const Quat& q) {
    if (!q.coeffs().allFinite() || !(q.norm() > 0)) throw InvalidParameter("invalid parameter 'orientation': must be a finite non-zero quaternion");
    q_ = q.normalized();
  }
  void set_velocity(const Vec& v) { require_finite_vec("velocity", v); v_ = v; }
  void set_angular_momentum(const Vec& L) { require_finite_vec("angular_momentum", L); L_ = L; }
  /// Sets L from a world angular velocity omega (rad/s): L = I_world omega.
  void set_angular_velocity(const Vec& omega) {
    require_finite_vec("angular_velocity", omega);
    L_ = q_ * moments_.cwiseProduct(q_.conjugate() * omega);
  }
  /// Absolute damping rate eta (1/s, >= 0) of v and omega; see the file comment.
  void set_damping_rate(double eta) {
    if (!(eta >= 0) || !std::isfinite(eta)) throw_invalid("damping_rate", eta, ">= 0 and finite", "1/s");
    eta_ = eta;
  }

  // ---- members -------------------------------------------------------------------------------

  [[nodiscard]] std::size_t size() const { return body_.size(); }                    ///< member spheres
  [[nodiscard]] const std::vector<Vec>& body_positions() const { return body_; }     ///< body frame, m
  [[nodiscard]] const std::vector<double>& radii() const { return radii_; }          ///< m
  [[nodiscard]] const std::vector<double>& masses() const { return masses_; }        ///< kg
  /// Largest distance of a member centre from the centre of mass, m.
  [[nodiscard]] double max_member_distance() const { return max_dist_; }
  /// World position of member k, m.
  [[nodiscard]] Vec member_position(std::size_t k) const { return x_ + q_ * body_[k]; }
  /// World positions of all members, m.
  [[nodiscard]] std::vector<Vec> member_positions() const {
    const Eigen::Matrix3d R = rotation();
    std::vector<Vec> p(body_.size());
    for (std::size_t k = 0; k < body_.size(); ++k) p[k] = x_ + R * body_[k];
    return p;
  }

  // ---- derived quantities --------------------------------------------------------------------

  /// Angular momentum in the body frame, kg m^2/s.
  [[nodiscard]] Vec body_angular_momentum() const { return q_.conjugate() * L_; }
  /// Angular velocity in the body frame, rad/s.
  [[nodiscard]] Vec body_angular_velocity() const { return body_angular_momentum().cwiseQuotient(moments_); }
  /// Angular velocity in the world frame, rad/s.
  [[nodiscard]] Vec angular_velocity() const { return q_ * body_angular_velocity(); }
  /// Velocity (m/s) of the body point that is at world position p (m): v + omega x (p - x).
  [[nodiscard]] Vec point_velocity(const Vec& p) const { return v_ + angular_velocity().cross(p - x_); }
  /// Inertia tensor about the centre of mass in world axes, kg m^2.
  [[nodiscard]] Eigen::Matrix3d inertia_world() const {
    const Eigen::Matrix3d R = rotation();
    return R * moments_.asDiagonal() * R.transpose();
  }
  /// Inverse of inertia_world(), 1/(kg m^2).
  [[nodiscard]] Eigen::Matrix3d inverse_inertia_world() const {
    const Eigen::Matrix3d R = rotation();
    return R * moments_.cwiseInverse().asDiagonal() * R.transpose();
  }
  /// Translational kinetic energy M v^2 / 2, J.
  [[nodiscard]] double translational_energy() const { return 0.5 * mass_ * v_.squaredNorm(); }
  /// Rotational kinetic energy sum_i Lb_i^2 / (2 I_i), J.
  [[nodiscard]] double rotational_energy() const {
    const Vec Lb = body_angular_momentum();
    return 0.5 * Lb.cwiseAbs2().cwiseQuotient(moments_).sum();
  }
  /// Kinetic energy (translational + rotational), J.
  [[nodiscard]] double kinetic_energy() const { return translational_energy() + rotational_energy(); }

  // ---- integration ---------------------------------------------------------------------------

  /// Kick of length h (s): v and L advance under the constant wrench w (and the damping,
  /// integrated exactly; see the file comment).
  void kick(const Wrench& w, double h) {
    if (eta_ > 0) {
      if (h != kick_h_ || eta_ != kick_eta_) {  // the factors of the last (eta, h), reused
        kick_h_ = h;
        kick_eta_ = eta_;
        kick_a_ = std::exp(-eta_ * h);
        kick_b_ = -std::expm1(-eta_ * h) / eta_;  // (1 - e^{-eta h}) / eta, -> h as eta -> 0
      }
      const double a = kick_a_, b = kick_b_;
      v_ = a * v_ + (b / mass_) * w.force;
      L_ = a * L_ + b * w.torque;
    } else {
      v_ += (h / mass_) * w.force;
      L_ += h * w.torque;
    }
  }

  /// Free flight of length h (s): x moves with v, the orientation follows the free rotor
  /// splitting R_1(h/2) R_2(h/2) R_3(h) R_2(h/2) R_1(h/2); L (world) does not change.
  void drift(double h) {
    x_ += h * v_;
    Vec Lb = q_.conjugate() * L_;
    rotate_about(0, 0.5 * h, Lb);
    rotate_about(1, 0.5 * h, Lb);
    rotate_about(2, h, Lb);
    rotate_about(1, 0.5 * h, Lb);
    rotate_about(0, 0.5 * h, Lb);
    q_.normalize();
  }

  /// One step of length dt (s), velocity Verlet style: kick(dt/2) with `w` (the wrench at the
  /// current state), drift(dt), w = wrench_at(*this), kick(dt/2) with the new w. On return `w`
  /// holds the wrench at the new state, ready for the next step. `wrench_at` is called once, with
  /// the body at the new position and orientation and the half-step velocities.
  template <class WrenchFn>
  void step(double dt, Wrench& w, WrenchFn&& wrench_at) {
    kick(w, 0.5 * dt);
    drift(dt);
    w = wrench_at(static_cast<const RigidBody&>(*this));
    kick(w, 0.5 * dt);
  }

 private:
  template <class S>
  void init(const RigidBodyProperties& props, const std::vector<Vec3<S>>& positions) {
    if (positions.size() != props.masses.size() || positions.size() != props.radii.size())
      throw InvalidParameter("invalid parameter 'positions': " + std::to_string(positions.size()) +
                             " positions for mass properties of " + std::to_string(props.masses.size()) + " spheres");
    if (positions.empty()) throw InvalidParameter("invalid parameter 'positions': a rigid body needs at least one sphere");
    require_positive("mass", props.mass, "kg");
    for (int i = 0; i < 3; ++i) require_positive("principal_moments", props.principal_moments[i], "kg m^2");
    mass_ = props.mass;
    moments_ = props.principal_moments;
    inv_moments_ = moments_.cwiseInverse();
    x_ = props.centre_of_mass;
    q_ = Quat(props.principal_axes).normalized();
    v_.setZero();
    L_.setZero();
    radii_ = props.radii;
    masses_ = props.masses;
    body_.resize(positions.size());
    max_dist_ = 0;
    const Eigen::Matrix3d Rt = props.principal_axes.transpose();
    for (std::size_t k = 0; k < positions.size(); ++k) {
      if (!positions[k].allFinite())
        throw InvalidParameter("invalid parameter 'positions[" + std::to_string(k) + "]': must be finite");
      body_[k] = Rt * (positions[k].template cast<double>() - x_);
      max_dist_ = std::max(max_dist_, body_[k].norm());
    }
  }

  static void require_finite_vec(const char* name, const Vec& v) {
    if (!v.allFinite()) throw InvalidParameter(std::string("invalid parameter '") + name + "': must be finite");
  }

  /// sin and cos of x. For |x| <= 2^-7 (the usual case: a sub-step turns the body by far less
  /// than a degree) by their Taylor polynomials to x^9 and x^10, whose truncation error
  /// (< x^11/11! < 1.3e-31) is far below the rounding of the result; libm otherwise.
  static void sin_cos(double x, double& s, double& c) {
    if (std::abs(x) <= 0x1p-7) {
      const double x2 = x * x;
      constexpr double s3 = 1.0 / 6, s5 = 1.0 / 20, s7 = 1.0 / 42, s9 = 1.0 / 72;
      constexpr double c4 = 1.0 / 12, c6 = 1.0 / 30, c8 = 1.0 / 56, c10 = 1.0 / 90;
      s = x * (1 - x2 * s3 * (1 - x2 * s5 * (1 - x2 * s7 * (1 - x2 * s9))));
      c = 1 - x2 * 0.5 * (1 - x2 * c4 * (1 - x2 * c6 * (1 - x2 * c8 * (1 - x2 * c10))));
    } else {
      s = std::sin(x);
      c = std::cos(x);
    }
  }

  /// Exact flow of H_i = Lb_i^2 / (2 I_i) for time t: the body turns about its axis i by
  /// theta = t Lb_i / I_i; Lb (body frame) turns by -theta.
  void rotate_about(int i, double t, Vec& Lb) {
    const double half = 0.5 * t * Lb[i] * inv_moments_[i];
    double c, s;
    sin_cos(half, s, c);
    Quat dq(c, 0, 0, 0);
    dq.vec()[i] = s;
    q_ = q_ * dq;
    const int j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;
    const double ct = c * c - s * s, st = 2 * c * s;  // cos, sin of theta = 2 half
    const double lj = Lb[j], lk = Lb[k];
    Lb[j] = ct * lj + st * lk;
    Lb[k] = -st * lj + ct * lk;
  }

  double mass_ = 0;
  Vec moments_ = Vec::Ones();
  Vec inv_moments_ = Vec::Ones();
  Vec x_ = Vec::Zero();
  Quat q_ = Quat::Identity();
  Vec v_ = Vec::Zero();
  Vec L_ = Vec::Zero();
  double eta_ = 0;
  double kick_h_ = 0, kick_eta_ = 0, kick_a_ = 1, kick_b_ = 0;
  std::vector<Vec> body_;
  std::vector<double> radii_;
  std::vector<double> masses_;
  double max_dist_ = 0;
};

}  // namespace bdem
