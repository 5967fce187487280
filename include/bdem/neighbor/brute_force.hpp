#pragma once
// Neighbor search by testing every pair: O(N^2), the reference the other searches are tested
// against.
#include <bdem/bond/bond_store.hpp>
#include <bdem/data/system.hpp>

namespace bdem {

template <class S>
class BruteForce {
 public:
  using scalar = S;
  /// Bonded pairs are not filtered here; the Simulator skips them.
  static constexpr bool handles_exclusion = false;

  /// Called once per step after the positions moved. Returns true (the "list" is always fresh).
  template <class Sys, class Excl = NoBonds>
  bool update(const Sys& s, const Excl& = {}) {
    n_ = static_cast<Index>(s.size());
    flags_ = &s.flags;
    return true;
  }

  /// Calls f(j) for every candidate partner j != i, in increasing j.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    for (Index j = 0; j < n_; ++j)
      if (j != i && !((*flags_)[j] & flag::removed)) f(j);
  }

 private:
  Index n_ = 0;
  const std::vector<std::uint8_t>* flags_ = nullptr;
};

}  // namespace bdem
