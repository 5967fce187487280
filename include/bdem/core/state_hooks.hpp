#pragma once
// Checkpoint hooks of the policy classes (the file format is in io/checkpoint.hpp).
//
// A policy (neighbor search, contact law, walls, integrator, ...) whose objects carry state or
// parameters saves and restores them with two member templates:
//
//   template <class W> void write_state(W& w) const;   // w.put(value), w.put(std::vector<T>), ...
//   template <class R> void read_state(R& r);          // r.get(value), r.get(std::vector<T>&), ...
//
// W and R are bdem::io::StateWriter / StateReader; the templates keep the policy headers free
// of any I/O dependency. read_state must restore the object exactly (bit for bit) as it was
// written, so that a restarted run continues identically. A policy without state needs
// nothing if it is an empty class; a non-empty policy whose members are only caches rebuilt
// from the System at every use says so with `static constexpr bool checkpoint_stateless =
// true;`. Anything else is refused at compile time, so state can never be forgotten silently.
#include <type_traits>

namespace bdem::detail {

template <class T>
inline constexpr bool checkpoint_stateless_v = [] {
  if constexpr (requires { T::checkpoint_stateless; }) return bool(T::checkpoint_stateless);
  else return std::is_empty_v<T>;
}();

/// Writes the state of policy object p (nothing for a stateless policy).
template <class W, class P>
void write_policy_state(W& w, const P& p) {
  if constexpr (requires { p.write_state(w); }) {
    p.write_state(w);
  } else {
    static_assert(checkpoint_stateless_v<P>,
                  "bdem checkpoint: this policy has data members but no write_state/read_state hooks "
                  "(see core/state_hooks.hpp); add them, or declare `static constexpr bool "
                  "checkpoint_stateless = true;` if its members are caches rebuilt at every use");
  }
}

/// Restores the state of policy object p written by write_policy_state.
template <class R, class P>
void read_policy_state(R& r, P& p) {
  if constexpr (requires { p.read_state(r); }) {
    p.read_state(r);
  } else {
    static_assert(checkpoint_stateless_v<P>,
                  "bdem checkpoint: this policy has data members but no write_state/read_state hooks "
                  "(see core/state_hooks.hpp)");
  }
}

}  // namespace bdem::detail
