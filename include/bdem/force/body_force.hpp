#pragma once
// Body forces: a uniform gravitational acceleration, or none.
#include <bdem/core/types.hpp>

namespace bdem {

/// No body force: the phase compiles to nothing.
template <class S>
struct NoBodyForce {
  using scalar = S;
  static constexpr bool enabled = false;
  [[nodiscard]] Vec3<S> acceleration() const { return Vec3<S>::Zero(); }
};

/// Uniform gravity g (m/s^2), e.g. {0, 0, -9.81}.
template <class S>
struct Gravity {
  using scalar = S;
  static constexpr bool enabled = true;
  Vec3<S> g = Vec3<S>(0, 0, S(-9.81));
  [[nodiscard]] Vec3<S> acceleration() const { return g; }
  template <class W>
  void write_state(W& w) const { w.put(g); }  ///< checkpoint hooks (core/state_hooks.hpp)
  template <class R>
  void read_state(R& r) { r.get(g); }
};

}  // namespace bdem
