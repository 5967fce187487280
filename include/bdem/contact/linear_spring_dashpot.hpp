#pragma once
// The seed's contact law: linear spring and dashpot in the normal direction, repulsive only.
//
//   F_n = max(k * delta + c * delta_dot, 0),   c = 2 zeta sqrt(k m_eff)
//
// delta > 0 is the overlap (m), delta_dot its rate (m/s, > 0 while approaching), m_eff the
// effective mass of the pair (kg; the particle's own mass against a wall). zeta is set from
// the coefficient of restitution with the exact relation of the repulsive-only law
// (contact/restitution.hpp). No tangential force: the seed has no friction anywhere.
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>

#include <cmath>

namespace bdem {

template <class S>
class LinearSpringDashpot {
 public:
  using scalar = S;

  /// @param stiffness normal spring k, N/m (> 0)
  /// @param restitution coefficient of restitution e, in (0, 1]
  LinearSpringDashpot(S stiffness, S restitution)
      : k_(require_positive("stiffness", stiffness, "N/m")),
        e_(require_range<S>("restitution", restitution, S(0), S(1), false, true)),
        zeta_(static_cast<S>(damping_ratio_from_restitution(static_cast<double>(restitution)))),
        two_zeta_sqrt_k_(S(2) * zeta_ * std::sqrt(k_)) {}

  /// Normal force magnitude (N, >= 0) for overlap delta (m, > 0), approach rate delta_dot (m/s)
  /// and inv_mass_sum = 1/m_i + 1/m_j (1/kg; 1/m_i against a wall).
  [[nodiscard]] S force(S delta, S delta_dot, S inv_mass_sum) const {
    const S fn = k_ * delta + two_zeta_sqrt_k_ * delta_dot / std::sqrt(inv_mass_sum);
    return fn > S(0) ? fn : S(0);
  }

  [[nodiscard]] S stiffness() const { return k_; }
  [[nodiscard]] S restitution() const { return e_; }
  [[nodiscard]] S damping_ratio() const { return zeta_; }

  // checkpoint hooks (core/state_hooks.hpp): k and e; the damping constants are recomputed by
  // the constructor, which gives the same bits.
  template <class W>
  void write_state(W& w) const {
    w.put(k_);
    w.put(e_);
  }
  template <class R>
  void read_state(R& r) {
    S k = 0, e = 0;
    r.get(k);
    r.get(e);
    *this = LinearSpringDashpot(k, e);
  }

 private:
  S k_, e_, zeta_, two_zeta_sqrt_k_;
};

}  // namespace bdem
