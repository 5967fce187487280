#pragma once
// A uniform grid of cubic cells over the particles' bounding box, filled by a stable counting
// sort: particles of a cell are listed in increasing index, so every traversal order is fixed.
// Used by LinkedCells (rebuilt every step) and VerletList (rebuilt when the skin is used up).
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace bdem::detail {

template <class S>
class CellGrid {
 public:
  /// Bins positions x[0..n) into cells of edge at least `cell` (m). The number of cells is
  /// capped near 4 n (by enlarging cells), so one particle far away cannot blow up memory.
  template <class Vec>
  void build(const std::vector<Vec>& x, S cell) {
    const std::size_t n = x.size();
    Vec3<S> lo = Vec3<S>::Constant(std::numeric_limits<S>::max());
    Vec3<S> hi = Vec3<S>::Constant(std::numeric_limits<S>::lowest());
    for (std::size_t i = 0; i < n; ++i) {
      lo = lo.cwiseMin(x[i]);
      hi = hi.cwiseMax(x[i]);
    }
    if (n == 0) lo = hi = Vec3<S>::Zero();
    // A non-finite position would make the cell doubling below loop for ever.
    if (!lo.allFinite() || !hi.allFinite())
      throw Error("neighbor grid: a particle position is not finite (NaN or Inf): the run has diverged "
                  "(time step too large?) or a position was set to a non-finite value");
    lo_ = lo;
    const std::size_t cap = std::max<std::size_t>(64, 4 * n);
    h_ = cell;
    for (;;) {
      std::size_t total = 1;
      for (int d = 0; d < 3; ++d) {
        const double cells = std::floor(static_cast<double>((hi[d] - lo[d]) / h_)) + 1.0;
        dims_[d] = cells > 1e6 ? 1000000 : static_cast<std::int64_t>(cells);
        total *= static_cast<std::size_t>(dims_[d]);
        if (total > cap) break;
      }
      if (total <= cap) break;
      h_ *= S(2);
    }
    inv_h_ = S(1) / h_;
    const std::size_t nc = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
    start_.assign(nc + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto c = cell_index(coords(x[i]));
      cell_of_[i] = static_cast<Index>(c);
      ++start_[c + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) start_[c + 1] += start_[c];
    items_.resize(n);
    fill_ = std::vector<Index>(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items_[fill_[cell_of_[i]]++] = static_cast<Index>(i);
  }

  /// Calls f(j) for every particle j in the 27 cells around particle i's cell (i included).
  template <class F>
  void for_each_near(Index i, F&& f) const {
    const std::int64_t c = cell_of_[i];
    const std::int64_t cx = c % dims_[0], cy = (c / dims_[0]) % dims_[1], cz = c / (dims_[0] * dims_[1]);
    const std::int64_t x0 = std::max<std::int64_t>(cx - 1, 0), x1 = std::min(cx + 1, dims_[0] - 1);
    const std::int64_t y0 = std::max<std::int64_t>(cy - 1, 0), y1 = std::min(cy + 1, dims_[1] - 1);
    const std::int64_t z0 = std::max<std::int64_t>(cz - 1, 0), z1 = std::min(cz + 1, dims_[2] - 1);
    for (std::int64_t z = z0; z <= z1; ++z)
      for (std::int64_t y = y0; y <= y1; ++y) {
        const std::int64_t row = (z * dims_[1] + y) * dims_[0];
        // Cells x0..x1 of one row are contiguous in items_.
        const Index b = start_[static_cast<std::size_t>(row + x0)];
        const Index e = start_[static_cast<std::size_t>(row + x1 + 1)];
        for (Index k = b; k < e; ++k) f(items_[k]);
      }
  }

  [[nodiscard]] S cell_size() const { return h_; }

 private:
  template <class Vec>
  std::array<std::int64_t, 3> coords(const Vec& p) const {
    std::array<std::int64_t, 3> c{};
    for (int d = 0; d < 3; ++d) {
      auto q = static_cast<std::int64_t>((p[d] - lo_[d]) * inv_h_);
      c[static_cast<std::size_t>(d)] = std::clamp<std::int64_t>(q, 0, dims_[d] - 1);
    }
    return c;
  }
  [[nodiscard]] std::size_t cell_index(const std::array<std::int64_t, 3>& c) const {
    return static_cast<std::size_t>((c[2] * dims_[1] + c[1]) * dims_[0] + c[0]);
  }

  Vec3<S> lo_ = Vec3<S>::Zero();
  S h_ = 1, inv_h_ = 1;
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  std::vector<Index> start_, items_, cell_of_, fill_;
};

}  // namespace bdem::detail
