#pragma once
// Verlet neighbor lists with a skin.
//
// A pair (i, j) is listed when |x_i - x_j| < r_i + r_j + skin at build time. The list stays
// complete as long as no pair can have closed the skin: with d_i the displacement of particle i
// since the build and g_i its radius growth, a rebuild happens when max_i d_i + max_i g_i
// exceeds skin / 2. Lists are full (each pair appears under both particles): every particle then sums
// its own force in a fixed order, which makes results independent of the thread count without
// atomics (see core/parallel.hpp). Pairs joined by an intact bond are left out of the lists
// (the bond acts instead). When bonds break, the Simulator hands their pairs to pairs_unbonded(),
// which appends them to the lists without a rebuild (a crushing specimen breaks bonds in most
// steps; a rebuild per break dominated the step). Bonds killed any other way change the
// exclusion's version() unannounced, and the lists are rebuilt at the next update.
//
// Half = true (alias HalfVerletList) lists each pair once, under its smaller index, plus for
// every particle the pairs in which it is the larger index (in increasing pair order). The
// Simulator then evaluates each pair force once into a per-pair array and gathers the sums per
// particle in that fixed order: half the pair arithmetic of full lists, still independent of
// the thread count. for_each_candidate keeps the full-list meaning for either layout.
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/bond/bond_store.hpp>
#include <bdem/data/system.hpp>
#include <bdem/neighbor/cell_grid.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace bdem {

template <class S, bool Half = false>
class VerletList {
 public:
  using scalar = S;
  /// True when each pair is stored once (see above).
  static constexpr bool half = Half;
  /// Leaves bonded pairs out of the lists.
  static constexpr bool handles_exclusion = true;

  /// @param skin extra distance beyond contact kept in the lists, m (> 0)
  explicit VerletList(S skin) : skin_(require_positive("skin", skin, "m")) {}

  template <class Sys, class Excl = NoBonds>
  bool update(const Sys& s, const Excl& excl = {}) {
    if (excl.version() == excl_version_ && !needs_rebuild(s)) return false;
    rebuild(s, excl);
    excl_version_ = excl.version();
    return true;
  }

  /// Appends the pairs of bonds that just broke, instead of a rebuild at the next update.
  /// `pairs` must hold every pair whose bond was killed since the lists were last made current
  /// (its size equal to the growth of excl.version()); otherwise nothing is done and the next
  /// update() rebuilds. A pair is listed when it would have been listed at the last rebuild
  /// (reference positions and radii, so the guarantee of the header comment holds for it) and no
  /// other intact bond still joins it. The new partners follow the existing ones of their
  /// particle, in increasing index: the lists stay a function of the particle data and of the
  /// break order, never of the thread count. Returns whether the lists are current.
  template <class Sys, class Excl>
  bool pairs_unbonded(const Sys& s, const Excl& excl, const std::vector<std::pair<Index, Index>>& pairs) {
    if (!valid_ || s.size() != x0_.size() || excl_version_ + pairs.size() != excl.version()) return false;
    std::vector<std::pair<Index, Index>> add;  // (particle, new partner)
    add.reserve(Half ? pairs.size() : 2 * pairs.size());
    for (auto [a, b] : pairs) {
      const Index p = std::min(a, b), q = std::max(a, b);
      if (p == q || q >= s.size() || (s.flags[p] & flag::removed) || (s.flags[q] & flag::removed) || excl.excluded(p, q)) continue;
      const S cut = r0_[p] + r0_[q] + skin_;
      if (!((x0_[p] - x0_[q]).squaredNorm() < cut * cut)) continue;
      add.emplace_back(p, q);
      if constexpr (!Half) add.emplace_back(q, p);
    }
    std::sort(add.begin(), add.end());
    add.erase(std::unique(add.begin(), add.end()), add.end());
    if (!add.empty()) {
      const std::size_t n = s.size();
      std::vector<Index> offset(n + 1, 0), list(list_.size() + add.size());
      std::size_t a = 0;
      Index k = 0;
      for (std::size_t i = 0; i < n; ++i) {
        for (Index m = offset_[i]; m < offset_[i + 1]; ++m) list[k++] = list_[m];
        for (; a < add.size() && add[a].first == i; ++a) list[k++] = add[a].second;
        offset[i + 1] = k;
      }
      offset_ = std::move(offset);
      list_ = std::move(list);
      if constexpr (Half) build_reverse();
      ++insertions_;
    }
    excl_version_ = excl.version();
    return true;
  }

  template <class F>
  void for_each_candidate(Index i, F&& f) const {
    if constexpr (Half)
      for (Index k = rev_offset_[i]; k < rev_offset_[i + 1]; ++k) f(first_[rev_[k]]);
    const Index e = offset_[i + 1];
    for (Index k = offset_[i]; k < e; ++k) f(list_[k]);
  }

  // Half layout only: pairs k in [pair_begin(i), pair_end(i)) are (i, partner(k)) with
  // partner(k) > i; reverse(i, f) calls f(k) for the pairs (q, i), q < i, in increasing k.
  [[nodiscard]] Index pair_begin(Index i) const { return offset_[i]; }
  [[nodiscard]] Index pair_end(Index i) const { return offset_[i + 1]; }
  [[nodiscard]] Index partner(Index k) const { return list_[k]; }
  [[nodiscard]] std::size_t pair_count() const { return list_.size(); }
  template <class F>
  void for_each_reverse(Index i, F&& f) const {
    for (Index k = rev_offset_[i]; k < rev_offset_[i + 1]; ++k) f(rev_[k]);
  }

  /// Forces a rebuild at the next update (e.g. after particles were added or moved by hand).
  void invalidate() { valid_ = false; }

  [[nodiscard]] S skin() const { return skin_; }
  /// Positions and radii at the last rebuild: until the next one, every particle stays within
  /// skin / 2 of them (displacement plus radius growth, see the header comment).
  [[nodiscard]] const std::vector<Vec3<S>>& reference_positions() const { return x0_; }
  [[nodiscard]] const std::vector<S>& reference_radii() const { return r0_; }
  [[nodiscard]] std::size_t rebuilds() const { return rebuilds_; }
  /// Calls of pairs_unbonded() that added pairs (not saved in checkpoints).
  [[nodiscard]] std::size_t insertions() const { return insertions_; }
  /// Mean number of partners listed per particle (full-list meaning for both layouts).
  [[nodiscard]] double mean_list_length() const {
    return offset_.size() > 1 ? double(Half ? 2 : 1) * static_cast<double>(list_.size()) / static_cast<double>(offset_.size() - 1) : 0.0;
  }

  // ---- checkpoint hooks (core/state_hooks.hpp). The lists are saved as they are, not rebuilt on
  // restart: the order of the partners (cell order of the last rebuild) fixes the order of the
  // force sums, and the reference positions fix the step of the next rebuild, so both are
  // needed for a restarted run to continue bit for bit. The cell grid is only scratch of
  // rebuild(). ----
  template <class W>
  void write_state(W& w) const {
    w.put(skin_); w.put(valid_);
    w.put(static_cast<std::uint64_t>(excl_version_));
    w.put(static_cast<std::uint64_t>(rebuilds_));
    w.put(x0_); w.put(r0_); w.put(offset_); w.put(list_);
    w.put(first_); w.put(rev_offset_); w.put(rev_);
  }
  template <class R>
  void read_state(R& r) {
    r.get(skin_); r.get(valid_);
    excl_version_ = static_cast<std::size_t>(r.template get<std::uint64_t>());
    rebuilds_ = static_cast<std::size_t>(r.template get<std::uint64_t>());
    r.get(x0_); r.get(r0_); r.get(offset_); r.get(list_);
    r.get(first_); r.get(rev_offset_); r.get(rev_);
    const std::size_t n = x0_.size();
    bool ok = r0_.size() == n && !offset_.empty() && offset_.back() == list_.size();
    if (valid_) {
      ok = ok && offset_.size() == n + 1;
      if constexpr (Half) ok = ok && first_.size() == list_.size() && rev_offset_.size() == n + 1 && rev_.size() == list_.size();
      for (std::size_t k = 0; ok && k + 1 < offset_.size(); ++k) ok = offset_[k] <= offset_[k + 1];
      for (Index p : list_) ok = ok && p < n;
      for (Index p : first_) ok = ok && p < n;
      for (Index k : rev_) ok = ok && k < list_.size();
    }
    if (!(skin_ > S(0)) || !ok) throw Error("checkpoint: inconsistent Verlet list (corrupted neighbor section)");
  }

 private:
  template <class Sys>
  bool needs_rebuild(const Sys& s) const {
    if (!valid_ || s.size() != x0_.size()) return true;
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
    // max is exact and order independent, so a parallel max is deterministic. The largest
    // displacement and the largest growth may belong to different particles: adding them is
    // conservative and spares a square root per particle.
    S disp2 = 0, grow = 0;
    if (bdem::parallel_worth(n, bdem::parallel_min_light)) {
#pragma omp parallel for schedule(static) reduction(max : disp2, grow)
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        disp2 = std::max(disp2, (s.x[i] - x0_[i]).squaredNorm());
        grow = std::max(grow, s.radius[i] - r0_[i]);
      }
    } else {
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        disp2 = std::max(disp2, (s.x[i] - x0_[i]).squaredNorm());
        grow = std::max(grow, s.radius[i] - r0_[i]);
      }
    }
    return !(std::sqrt(disp2) + grow <= S(0.5) * skin_);  // a NaN position also forces a rebuild
  }

  template <class Sys, class Excl>
  void rebuild(const Sys& s, const Excl& excl) {
    const std::size_t n = s.size();
    x0_ = s.x;
    r0_ = s.radius;
    const S rmax = s.max_radius();
    grid_.build(s.x, S(2) * rmax + skin_);
    offset_.assign(n + 1, 0);
    const auto ni = static_cast<std::ptrdiff_t>(n);
    auto visit = [&](Index i, auto&& emit) {
      if (s.flags[i] & flag::removed) return;
      const Vec3<S> xi = s.x[i];
      const S ri = s.radius[i] + skin_;
      grid_.for_each_near(i, [&](Index j) {
        if (j == i || (Half && j < i) || (s.flags[j] & flag::removed)) return;
        const S cut = ri + s.radius[j];
        if ((xi - s.x[j]).squaredNorm() < cut * cut && !excl.excluded(i, j)) emit(j);
      });
    };
    bdem::parallel_for(ni, bdem::parallel_min_heavy, [&](std::ptrdiff_t i) {
      Index c = 0;
      visit(static_cast<Index>(i), [&](Index) { ++c; });
      offset_[static_cast<std::size_t>(i) + 1] = c;
    });
    for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
    list_.resize(offset_[n]);
    bdem::parallel_for(ni, bdem::parallel_min_heavy, [&](std::ptrdiff_t i) {
      Index k = offset_[static_cast<std::size_t>(i)];
      visit(static_cast<Index>(i), [&](Index j) { list_[k++] = j; });
    });
    if constexpr (Half) build_reverse();
    valid_ = true;
    ++rebuilds_;
  }

  // Half layout: the owner of each pair, and per particle the pairs where it is the larger index.
  void build_reverse() {
    const std::size_t n = offset_.size() - 1;
    first_.resize(list_.size());
    rev_offset_.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (Index k = offset_[i]; k < offset_[i + 1]; ++k) {
        first_[k] = static_cast<Index>(i);
        ++rev_offset_[list_[k] + 1];
      }
    for (std::size_t i = 0; i < n; ++i) rev_offset_[i + 1] += rev_offset_[i];
    rev_.resize(list_.size());
    std::vector<Index> fill(rev_offset_.begin(), rev_offset_.end() - 1);
    for (Index k = 0; k < Index(list_.size()); ++k) rev_[fill[list_[k]]++] = k;
  }


  S skin_;
  bool valid_ = false;
  std::size_t excl_version_ = 0;
  std::size_t rebuilds_ = 0;
  std::size_t insertions_ = 0;
  std::vector<Vec3<S>> x0_;
  std::vector<S> r0_;
  std::vector<Index> offset_{0}, list_;
  std::vector<Index> first_, rev_offset_{0}, rev_;  // half layout only
  detail::CellGrid<S> grid_;
};

/// Verlet lists storing each pair once; see VerletList.
template <class S>
using HalfVerletList = VerletList<S, true>;

}  // namespace bdem
