#pragma once
// Time integrators. Both are symplectic for conservative forces.
//
// VelocityVerlet (bdem's default): kick-drift-kick,
//   v += (dt/2) f/m;  x += dt v;  [forces at the new x, with the half-step v];  v += (dt/2) f/m
// Second order in dt, time reversible, and positions and velocities refer to the same instant at
// the end of every step, so output and energy need no correction. Velocity-dependent forces
// (dashpots, damping) see the half-step velocity, which keeps one force evaluation per step.
//
// SymplecticEuler: v += dt f/m; x += dt v (forces at the old x). First order; kept as a cheaper
// and simpler reference and to show the order test can tell the two apart.
#include <bdem/core/parallel.hpp>
#include <bdem/core/types.hpp>

#include <cstddef>
#include <type_traits>

namespace bdem {

namespace detail {
/// Half kick of a sphere's own spin, omega += h tau / I (systems with rotation only; fixed
/// particles keep theirs). Spheres are isotropic, so no orientation is needed: the torques come
/// from tangential contact forces (contact/coulomb_spring_dashpot.hpp).
template <class Sys, class S>
inline void kick_spin(Sys& s, std::ptrdiff_t i, S h) {
  if constexpr (Sys::has_rotation)
    if (s.inv_mass[i] > S(0)) s.rot.omega[i] += (h * s.rot.inv_inertia[i]) * s.rot.torque[i];
}
}  // namespace detail

template <class S>
struct VelocityVerlet {
  using scalar = S;
  static constexpr int order = 2;

  template <class Sys>
  void pre_force(Sys& s, S dt) const {
    const S h = S(0.5) * dt;
    const auto n = static_cast<std::ptrdiff_t>(s.size());
    bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
      s.v[i] += (h * s.inv_mass[i]) * s.f[i];
      s.x[i] += dt * s.v[i];
      detail::kick_spin(s, i, h);
    });
  }

  template <class Sys>
  void post_force(Sys& s, S dt) const {
    const S h = S(0.5) * dt;
    const auto n = static_cast<std::ptrdiff_t>(s.size());
    bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
      s.v[i] += (h * s.inv_mass[i]) * s.f[i];
      detail::kick_spin(s, i, h);
    });
  }
};

template <class S>
struct SymplecticEuler {
  using scalar = S;
  static constexpr int order = 1;

  template <class Sys>
  void pre_force(Sys&, S) const {}

  template <class Sys>
  void post_force(Sys& s, S dt) const {
    const auto n = static_cast<std::ptrdiff_t>(s.size());
    bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
      s.v[i] += (dt * s.inv_mass[i]) * s.f[i];
      s.x[i] += dt * s.v[i];
    });
  }
};

/// Decorator: damps the absolute velocity of every particle with a force -eta m v, eta in 1/s
/// (and, in systems with rotation, its spin with a torque -eta I omega).
/// A mode of angular frequency omega gets a damping ratio eta / (2 omega), so the damping acts
/// mostly on slow collective motion; the seed uses it during sedimentation and stone inflation
/// and switches it off for the tests. Around VelocityVerlet the final half kick treats the
/// damping implicitly, v = (v_half + dt/2 f/m) / (1 + eta dt/2), which keeps second order; the
/// damping force -eta m v at the end of the step is then part of s.f. Around other integrators
/// the force -eta m v is added before their final update (first order).
template <class Inner>
struct AbsoluteDamping {
  using scalar = typename Inner::scalar;
  static constexpr int order = Inner::order;
  using S = scalar;

  S eta = 0;  ///< damping rate, 1/s (>= 0)
  Inner inner{};

  /// Checkpoint hooks (core/state_hooks.hpp): eta, then the inner integrator's state if any.
  template <class W>
  void write_state(W& w) const {
    w.put(eta);
    if constexpr (requires { inner.write_state(w); }) inner.write_state(w);
    else static_assert(std::is_empty_v<Inner>, "AbsoluteDamping: the inner integrator has state but no write_state");
  }
  template <class R>
  void read_state(R& r) {
    r.get(eta);
    if constexpr (requires { inner.read_state(r); }) inner.read_state(r);
  }

  template <class Sys>
  void pre_force(Sys& s, S dt) const { inner.pre_force(s, dt); }

  template <class Sys>
  void post_force(Sys& s, S dt) const {
    const auto n = static_cast<std::ptrdiff_t>(s.size());
    if constexpr (std::is_same_v<Inner, VelocityVerlet<S>>) {
      inner.post_force(s, dt);
      if (eta > S(0)) {
        const S shrink = S(1) / (S(1) + S(0.5) * eta * dt);
        bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
          if (!(s.inv_mass[i] > S(0))) return;
          s.v[i] *= shrink;
          s.f[i] -= (eta * s.mass[i]) * s.v[i];
          if constexpr (Sys::has_rotation) {  // the spin alike, -eta I omega
            s.rot.omega[i] *= shrink;
            s.rot.torque[i] -= (eta / s.rot.inv_inertia[i]) * s.rot.omega[i];
          }
        });
      }
    } else {
      if (eta > S(0)) {
        bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
          s.f[i] -= (eta * s.mass[i]) * s.v[i];
          if constexpr (Sys::has_rotation)
            if (s.inv_mass[i] > S(0)) s.rot.torque[i] -= (eta / s.rot.inv_inertia[i]) * s.rot.omega[i];
        });
      }
      inner.post_force(s, dt);
    }
  }
};

}  // namespace bdem
