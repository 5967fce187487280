#pragma once
// Neighbor search by linked cells, rebuilt every step. Cell edge = the largest diameter, so
// every touching pair lies in adjacent cells. Cheap to keep up to date, but each step visits the
// 27 surrounding cells; VerletList amortises that over many steps.
#include <bdem/bond/bond_store.hpp>
#include <bdem/data/system.hpp>
#include <bdem/neighbor/cell_grid.hpp>

namespace bdem {

template <class S>
class LinkedCells {
 public:
  using scalar = S;
  /// Bonded pairs are not filtered here; the Simulator skips them.
  static constexpr bool handles_exclusion = false;
  /// Its members are rebuilt from the System at every update: nothing to checkpoint.
  static constexpr bool checkpoint_stateless = true;

  template <class Sys, class Excl = NoBonds>
  bool update(const Sys& s, const Excl& = {}) {
    grid_.build(s.x, std::max(S(2) * s.max_radius(), std::numeric_limits<S>::min()));
    removed_.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) removed_[i] = s.flags[i] & flag::removed;
    return true;
  }

  /// Calls f(j) for every particle j != i in the cells around i, in cell order then index.
  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    grid_.for_each_near(i, [&](Index j) {
      if (j != i && !removed_[j]) f(j);
    });
  }

 private:
  detail::CellGrid<S> grid_;
  std::vector<std::uint8_t> removed_;  // a copy: the search never points into the System
};

}  // namespace bdem
