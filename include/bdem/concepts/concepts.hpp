#pragma once
// The policy concepts a Simulator config is checked against.
//
// Contracts in words:
// - NeighborSearch<N, Sys>: `n.update(sys)` is called once per step after the positions moved
//   and returns whether the search structure was rebuilt; `n.for_each_candidate(i, f)` calls
//   f(j) for a superset of the particles j != i that touch particle i, in an order that
//   depends only on the particle data (never on the thread count).
// - ContactLaw<L>: `l.force(delta, delta_dot, inv_mass_sum)` returns the normal force
//   magnitude (N, >= 0: repulsive only) for overlap delta (m), approach rate (m/s) and
//   1/m_i + 1/m_j (1/kg); `stiffness()` (N/m, an upper bound over all pairs) and
//   `damping_ratio()` feed the time-step guard. A law whose stiffness depends on the pair
//   (SizeDependentContactLaw) has `force(delta, delta_dot, inv_mass_sum, r_i, r_j)` and
//   `pair_stiffness(r_i, r_j)` instead of the three-argument force.
// - Integrator<I, Sys>: `pre_force(sys, dt)` before and `post_force(sys, dt)` after the force
//   evaluation; `order` is the convergence order in dt.
// - WallSet<W>: `enabled` (false compiles the wall phase away); when enabled: `size()`,
//   `advance(dt)`, `touches(w, x, r)`, `force_on(w, x, r, v, inv_mass)`, `operator[](w).force`, `max_stiffness()`,
//   `max_damping_ratio()`.
// - BodyForce<B>: `enabled` and `acceleration()` (m/s^2).
#include <bdem/core/types.hpp>

#include <concepts>
#include <cstddef>

namespace bdem {

namespace detail {
struct CandidateSink {
  void operator()(Index) const {}
};
}  // namespace detail

template <class N, class Sys>
concept NeighborSearch = requires(N n, const N cn, const Sys& s, Index i) {
  { n.update(s) } -> std::convertible_to<bool>;
  cn.for_each_candidate(i, detail::CandidateSink{});
};

template <class L>
concept SizeDependentContactLaw = requires(const L l, typename L::scalar x) {
  typename L::scalar;
  { l.force(x, x, x, x, x) } -> std::convertible_to<typename L::scalar>;
  { l.pair_stiffness(x, x) } -> std::convertible_to<typename L::scalar>;
};

template <class L>
concept ContactLaw = requires(const L l, typename L::scalar x) {
  typename L::scalar;
  { l.stiffness() } -> std::convertible_to<typename L::scalar>;
  { l.damping_ratio() } -> std::convertible_to<typename L::scalar>;
} && (SizeDependentContactLaw<L> || requires(const L l, typename L::scalar x) {
  { l.force(x, x, x) } -> std::convertible_to<typename L::scalar>;
});

/// The normal force of law `l` on a pair of radii r_i, r_j (N), whichever form the law has.
template <ContactLaw L, class S>
[[nodiscard]] inline S contact_force(const L& l, S delta, S delta_dot, S inv_mass_sum, S ri, S rj) {
  if constexpr (SizeDependentContactLaw<L>) return l.force(delta, delta_dot, inv_mass_sum, ri, rj);
  else return l.force(delta, delta_dot, inv_mass_sum);
}

/// The spring stiffness of law `l` on a pair of radii r_i, r_j (N/m).
template <ContactLaw L, class S>
[[nodiscard]] inline S contact_stiffness(const L& l, S ri, S rj) {
  if constexpr (SizeDependentContactLaw<L>) return l.pair_stiffness(ri, rj);
  else return l.stiffness();
}

template <class I, class Sys>
concept Integrator = requires(const I in, Sys& s, typename I::scalar dt) {
  typename I::scalar;
  { I::order } -> std::convertible_to<int>;
  in.pre_force(s, dt);
  in.post_force(s, dt);
};

template <class W>
concept WallSet = requires { { W::enabled } -> std::convertible_to<bool>; } &&
    (!W::enabled || requires(W w, const W cw, typename W::scalar s, Vec3<typename W::scalar> v) {
      { cw.size() } -> std::convertible_to<std::size_t>;
      w.advance(s);
      { cw.touches(std::size_t{}, v, s) } -> std::convertible_to<bool>;
      { cw.force_on(std::size_t{}, v, s, v, s) } -> std::convertible_to<Vec3<typename W::scalar>>;
      w[std::size_t{}].force;
      { cw.max_stiffness() } -> std::convertible_to<typename W::scalar>;
      { cw.max_damping_ratio() } -> std::convertible_to<typename W::scalar>;
    });

template <class B>
concept BodyForce = requires(const B b) {
  { B::enabled } -> std::convertible_to<bool>;
  { b.acceleration() } -> std::convertible_to<Vec3<typename B::scalar>>;
};

/// Checks a config with one readable message per slot. Call as check_config<Config>().
template <class C>
consteval bool check_config() {
  static_assert(requires { typename C::scalar; }, "bdem config: missing `using scalar = double;` (or float)");
  static_assert(std::floating_point<typename C::scalar>, "bdem config: `scalar` must be a floating-point type");
  static_assert(requires { typename C::neighbor; }, "bdem config: missing slot `using neighbor = ...;` (BruteForce, LinkedCells, VerletList)");
  static_assert(requires { typename C::contact; }, "bdem config: missing slot `using contact = ...;` (e.g. LinearSpringDashpot<S>)");
  static_assert(requires { typename C::integrator; }, "bdem config: missing slot `using integrator = ...;` (VelocityVerlet, SymplecticEuler)");
  static_assert(requires { typename C::walls; }, "bdem config: missing slot `using walls = ...;` (NoWalls<S> or PlaneWalls<S>)");
  static_assert(requires { typename C::body_force; }, "bdem config: missing slot `using body_force = ...;` (NoBodyForce<S> or Gravity<S>)");
  static_assert(requires { typename C::bonds; }, "bdem config: missing slot `using bonds = ...;` (NoBonds or BondStore<S>)");
  static_assert(requires { typename C::failure; }, "bdem config: missing slot `using failure = ...;` (NeverFails<S>, ThresholdFailure<S>, ProgressiveFailure<S>)");
  static_assert(requires { { C::failure::can_fail } -> std::convertible_to<bool>; }, "bdem config: `failure` must declare `static constexpr bool can_fail`");
  static_assert(requires { { C::rotation } -> std::convertible_to<bool>; }, "bdem config: missing `static constexpr bool rotation`");
  static_assert(ContactLaw<typename C::contact>,
                "bdem config: `contact` must model bdem::ContactLaw: force(delta, delta_dot, inv_mass_sum) (or force(delta, delta_dot, inv_mass_sum, r_i, r_j) with pair_stiffness(r_i, r_j)), stiffness(), damping_ratio()");
  static_assert(WallSet<typename C::walls>,
                "bdem config: `walls` must model bdem::WallSet: `enabled`, and when enabled size(), advance(dt), touches(...), force_on(...), max_stiffness(), max_damping_ratio()");
  static_assert(BodyForce<typename C::body_force>, "bdem config: `body_force` must model bdem::BodyForce: `enabled` and acceleration()");
  return true;
}

}  // namespace bdem
