#pragma once
// Bond failure models. A failure model decides from a bond's spring force whether it breaks.
//
// Strengths are forces (N) stored per bond; `bond/bonding.hpp` sets them from a strength given
// as a stress (Pa) over the bond's area pi r_b^2, r_b = (r_i + r_j) / 2, so a bond's force
// strength scales with the square of the particle size (like the bond stiffness scales with
// r). The force compared against the strength is the spring part k delta of the bond force
// (delta > 0 compression, delta < 0 tension): it does not depend on the loading rate.
//
// Contract: `static constexpr bool can_fail` (false compiles the whole break machinery away);
// when it can fail, `strength_factor(nci, ncj, nci0, ncj0)` scales both strengths of a bond
// between particles with current / initial bond counts nci, ncj / nci0, ncj0.
#include <bdem/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bdem {

/// Bonds never break.
template <class S>
struct NeverFails {
  using scalar = S;
  static constexpr bool can_fail = false;
};

/// Breaks when the spring force exceeds the bond's tensile or compressive strength.
template <class S>
struct ThresholdFailure {
  using scalar = S;
  static constexpr bool can_fail = true;
  [[nodiscard]] S strength_factor(int, int, int, int) const { return S(1); }
};

/// The seed's progressive failure (Eqs. 2-3): the strength of a bond between particles i and j
/// is scaled by (n_ci n_cj / (n_ci0 n_cj0))^a with a = min(alpha (n_bi + n_bj), b), where n_c is
/// a particle's number of intact bonds (0: at bonding) and n_b = n_c0 - n_c its broken bonds.
/// Every bond of a particle counts, cluster bonds included (they never break, so they only keep
/// the ratio from reaching zero).
template <class S>
struct ProgressiveFailure {
  using scalar = S;
  static constexpr bool can_fail = true;
  S alpha = 1;     ///< weight of a broken bond in the exponent, >= 0
  S b_max = 3;     ///< largest exponent b, >= 0

  ProgressiveFailure() = default;
  ProgressiveFailure(S alpha_, S b_) : alpha(alpha_), b_max(b_) {
    if (!(alpha >= 0) || !std::isfinite(double(alpha))) throw_invalid("alpha", double(alpha), ">= 0 and finite");
    if (!(b_max >= 0) || !std::isfinite(double(b_max))) throw_invalid("b", double(b_max), ">= 0 and finite");
  }

  [[nodiscard]] S exponent(int nci, int ncj, int nci0, int ncj0) const {
    const int nb = (nci0 - nci) + (ncj0 - ncj);
    return std::min(alpha * S(nb), b_max);
  }

  /// Checkpoint hooks (core/state_hooks.hpp).
  template <class W>
  void write_state(W& w) const {
    w.put(alpha);
    w.put(b_max);
  }
  template <class R>
  void read_state(R& r) {
    r.get(alpha);
    r.get(b_max);
  }

  [[nodiscard]] S strength_factor(int nci, int ncj, int nci0, int ncj0) const {
    const S a = exponent(nci, ncj, nci0, ncj0);
    if (a == S(0)) return S(1);
    const S ratio = S(nci) * S(ncj) / (S(nci0) * S(ncj0));
    return std::pow(ratio, a);
  }
};

}  // namespace bdem
