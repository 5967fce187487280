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
  /// Its members are rebuilt from the System at every update: nothing to checkpoint.
  static constexpr bool checkpoint_stateless = true;

  /// Called once per step after the positions moved. Returns true (the "list" is always fresh).
  template <class Sys, class Excl = NoBonds>
  bool update(const Sys& s, const Excl& = {}) {
    n_ = static_cast<Index>(s.size());
    removed_.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) removed_[i] = s.flags[i] & flag::removed;
    return true;
  }

  /// Calls f(j) for every candidate partner j != i, in increasing j.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    for (Index j = 0; j < n_; ++j)
      if (j != i && !removed_[j]) f(j);
  }

 private:
  Index n_ = 0;
  std::vector<std::uint8_t> removed_;  // a copy: the search never points into the System
};

}  // namespace bdem
