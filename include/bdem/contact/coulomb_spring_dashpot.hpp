#pragma once
// A frictional contact law: the seed's normal spring and dashpot (LinearSpringDashpot) plus a
// tangential spring and dashpot capped by Coulomb's limit. The seed's contacts are frictionless;
// this law goes beyond it for aggregates of rigid stones, whose frictionless beds have a friction
// angle near 21 deg where ballast has 40-45 deg (docs/aggregate-triaxial.md, docs/friction.md).
//
//   normal:      F_n = max(k delta + c delta_dot, 0),          c = 2 zeta sqrt(k m_eff)
//   tangential:  xi <- xi projected on the tangent plane (its length kept), xi += v_t dt
//                F_t = -k_t xi - c_t v_t,  k_t = kappa k,       c_t = 2 zeta sqrt(k_t m_eff)
//                if |F_t| > mu F_n:  F_t = mu F_n F_t / |F_t|,  xi = -(F_t + c_t v_t) / k_t
//
// delta (m) the overlap, v_t (m/s) the tangential part of the velocity of particle i's contact
// point relative to particle j's (rotation included), xi (m) the tangential spring's elongation,
// kept per contact across neighbor-list rebuilds by the Simulator (its contact history), reset
// when the pair separates. The force acts at the contact point, so it puts a torque on both
// particles: a law with `tangential = true` needs a System with rotation (Config::rotation) and
// a half neighbor list (HalfVerletList, BodyVerletList); the Simulator checks both at compile
// time.
//
// Stiffness ratio kappa = k_t / k in (0, 1]. The default 2/7 gives a free sphere the same
// tangential as normal frequency: a tangential spring on a sphere acts on the translation and,
// through the arm r, on the rotation (I = 2/5 m r^2), an effective inverse mass 1/m + r^2/I =
// 3.5/m. stiffness() returns max(1, 3.5 kappa) k, the upper bound the time-step guard needs.
#include <bdem/contact/linear_spring_dashpot.hpp>
#include <bdem/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bdem {

/// A tangential elongation (contact history, shear bonds, frictional walls) one step on: xt
/// turned into the plane normal to the unit vector nrm with its length kept, then advanced by
/// dt vt (vt m/s, dt s, xt m).
template <class V, class S>
[[nodiscard]] V advance_elongation(V xt, const V& nrm, const V& vt, S dt) {
  const S old2 = xt.squaredNorm();
  if (old2 > S(0)) {
    xt -= xt.dot(nrm) * nrm;
    const S p2 = xt.squaredNorm();
    xt = p2 > S(0) ? V(xt * std::sqrt(old2 / p2)) : V(V::Zero());
  }
  return xt + dt * vt;
}

template <class S>
class CoulombSpringDashpot {
 public:
  using scalar = S;
  /// The Simulator keeps a tangential history per contact and adds the torques.
  static constexpr bool tangential = true;

  /// @param stiffness       normal spring k, N/m (> 0)
  /// @param restitution     coefficient of restitution e (normal), in (0, 1]
  /// @param friction        Coulomb coefficient mu, [0, 10] (0: the tangential force vanishes)
  /// @param stiffness_ratio kappa = k_t / k, in (0, 1]
  CoulombSpringDashpot(S stiffness, S restitution, S friction, S stiffness_ratio = S(2) / S(7))
      : normal_(stiffness, restitution),
        mu_(require_range<S>("friction", friction, S(0), S(10))),
        kappa_(require_range<S>("stiffness_ratio", stiffness_ratio, S(0), S(1), false, true)),
        kt_(kappa_ * stiffness),
        two_zeta_sqrt_kt_(S(2) * normal_.damping_ratio() * std::sqrt(kt_)) {}

  /// Normal force magnitude (N, >= 0): LinearSpringDashpot::force.
  [[nodiscard]] S force(S delta, S delta_dot, S inv_mass_sum) const { return normal_.force(delta, delta_dot, inv_mass_sum); }

  /// Tangential force on particle i (N) for the normal force fn (N, >= 0), unit normal n (from j
  /// to i), tangential contact-point velocity vt (m/s, i relative to j, perpendicular to n) and
  /// inv_mass_sum (1/kg). xi (m) is the contact's history: on entry the elongation of the last
  /// step, already turned into the tangent plane, plus vt dt; on exit the elongation that goes
  /// with the returned force (shortened when the contact slides).
  template <class V>
  [[nodiscard]] V tangential_force(S fn, const V& vt, S inv_mass_sum, V& xi) const {
    const V damp = (two_zeta_sqrt_kt_ / std::sqrt(inv_mass_sum)) * vt;
    V ft = -kt_ * xi - damp;
    const S cap = mu_ * fn;
    const S f2 = ft.squaredNorm();
    if (f2 > cap * cap) {
      ft *= cap / std::sqrt(f2);
      xi = -(ft + damp) / kt_;
    }
    return ft;
  }

  /// Upper bound on the stiffness of one contact for the time-step guard, N/m (see the header).
  [[nodiscard]] S stiffness() const { return stiffness_bound(normal_.stiffness(), kappa_); }
  /// The same bound for a normal spring k (N/m) and a stiffness ratio kappa.
  [[nodiscard]] static S stiffness_bound(S k, S kappa) { return std::max(S(1), S(3.5) * kappa) * k; }
  /// The normal spring k, N/m.
  [[nodiscard]] S normal_stiffness() const { return normal_.stiffness(); }
  /// The tangential spring k_t = kappa k, N/m.
  [[nodiscard]] S tangential_stiffness() const { return kt_; }
  [[nodiscard]] S restitution() const { return normal_.restitution(); }
  [[nodiscard]] S damping_ratio() const { return normal_.damping_ratio(); }
  [[nodiscard]] S friction() const { return mu_; }
  [[nodiscard]] S stiffness_ratio() const { return kappa_; }

  // checkpoint hooks (core/state_hooks.hpp): k, e, mu, kappa; the rest is recomputed.
  template <class W>
  void write_state(W& w) const {
    normal_.write_state(w);
    w.put(mu_);
    w.put(kappa_);
  }
  template <class R>
  void read_state(R& r) {
    S k = 0, e = 0, mu = 0, kappa = 0;
    r.get(k);
    r.get(e);
    r.get(mu);
    r.get(kappa);
    *this = CoulombSpringDashpot(k, e, mu, kappa);
  }

 private:
  LinearSpringDashpot<S> normal_;
  S mu_, kappa_, kt_, two_zeta_sqrt_kt_;
};

}  // namespace bdem
