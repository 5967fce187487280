#pragma once
// The seed's contact law with the bonds' own stiffness for every pair: a linear spring and
// dashpot in the normal direction, repulsive only, whose stiffness is that of a bond of modulus
// E_c between the two spheres (generate/bonding.hpp):
//
//   r_b  = (r_i + r_j) / 2,   k_ij = E_c pi r_b^2 / (r_i + r_j) = E_c pi (r_i + r_j) / 4   (N/m)
//   F_n  = max(k_ij delta + c_ij delta_dot, 0),   c_ij = 2 zeta sqrt(k_ij m_eff)
//
// With E_c equal to the bond modulus a pair whose bond broke repels with exactly the stiffness
// the bond had (before any cluster factor), as the seed's "same linear law" for unbonded pairs
// says; LinearSpringDashpot instead gives every pair one stiffness. zeta follows from the
// coefficient of restitution (contact/restitution.hpp), so every pair restitutes with e whatever
// its size. stiffness() is the largest pair stiffness, for spheres of radius max_radius: the
// time-step guard needs an upper bound. Cost over LinearSpringDashpot: one square root a contact.
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>

#include <cmath>
#include <numbers>

namespace bdem {

template <class S>
class BondLikeSpringDashpot {
 public:
  using scalar = S;

  /// @param modulus     E_c, Pa (> 0): k_ij = E_c pi (r_i + r_j) / 4
  /// @param restitution coefficient of restitution e, in (0, 1]
  /// @param max_radius  largest particle radius of the run, m (> 0); bounds stiffness()
  BondLikeSpringDashpot(S modulus, S restitution, S max_radius)
      : E_(require_positive("contact_modulus", modulus, "Pa")),
        e_(require_range<S>("restitution", restitution, S(0), S(1), false, true)),
        rmax_(require_positive("max_radius", max_radius, "m")),
        zeta_(static_cast<S>(damping_ratio_from_restitution(static_cast<double>(restitution)))),
        k_per_length_(E_ * static_cast<S>(std::numbers::pi / 4)) {}

  /// Stiffness of the pair (N/m) for radii r_i, r_j (m).
  [[nodiscard]] S pair_stiffness(S ri, S rj) const { return k_per_length_ * (ri + rj); }

  /// Normal force magnitude (N, >= 0) for overlap delta (m, > 0), approach rate delta_dot (m/s),
  /// inv_mass_sum = 1/m_i + 1/m_j (1/kg) and the radii r_i, r_j (m).
  [[nodiscard]] S force(S delta, S delta_dot, S inv_mass_sum, S ri, S rj) const {
    const S k = pair_stiffness(ri, rj);
    const S fn = k * delta + S(2) * zeta_ * std::sqrt(k / inv_mass_sum) * delta_dot;
    return fn > S(0) ? fn : S(0);
  }

  /// Largest pair stiffness (N/m): two spheres of max_radius.
  [[nodiscard]] S stiffness() const { return pair_stiffness(rmax_, rmax_); }
  [[nodiscard]] S modulus() const { return E_; }
  [[nodiscard]] S max_radius() const { return rmax_; }
  [[nodiscard]] S restitution() const { return e_; }
  [[nodiscard]] S damping_ratio() const { return zeta_; }

  // checkpoint hooks (core/state_hooks.hpp); the derived constants are recomputed by the
  // constructor, which gives the same bits.
  template <class W>
  void write_state(W& w) const {
    w.put(E_);
    w.put(e_);
    w.put(rmax_);
  }
  template <class R>
  void read_state(R& r) {
    S E = 0, e = 0, rm = 0;
    r.get(E);
    r.get(e);
    r.get(rm);
    *this = BondLikeSpringDashpot(E, e, rm);
  }

 private:
  S E_, e_, rmax_, zeta_, k_per_length_;
};

}  // namespace bdem
