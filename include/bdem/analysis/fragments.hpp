#pragma once
// Fragments of a bonded body: the connected components of the graph whose vertices are the
// particles and whose edges are the intact bonds. A particle that lost all its bonds is a
// fragment of size 1. Union-find with path halving and union by size: O(bonds α(n)).
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

namespace bdem {

/// Connected components of intact bonds.
struct Fragments {
  std::vector<std::uint32_t> label;   ///< per particle: its fragment, 0 = the largest, then by size (ties: lowest particle index)
  std::vector<std::size_t> sizes;     ///< particles per fragment, descending
  /// Share of the particles in the largest fragment (0 for no particles).
  [[nodiscard]] double largest_fraction() const {
    std::size_t n = 0;
    for (std::size_t s : sizes) n += s;
    return n && !sizes.empty() ? double(sizes.front()) / double(n) : 0.0;
  }
  /// Fragments of at least `min_size` particles.
  [[nodiscard]] std::size_t count_at_least(std::size_t min_size) const {
    return std::size_t(std::count_if(sizes.begin(), sizes.end(), [&](std::size_t s) { return s >= min_size; }));
  }
};

/// Fragments of n particles joined by the bonds (i[b], j[b]) with alive[b] != 0.
template <class IndexVec, class AliveVec>
Fragments fragments_of(std::size_t n, const IndexVec& bi, const IndexVec& bj, const AliveVec& alive) {
  if (bi.size() != bj.size() || bi.size() != alive.size())
    throw InvalidParameter("fragments_of: bond arrays of different lengths (" + std::to_string(bi.size()) + ", " +
                           std::to_string(bj.size()) + ", " + std::to_string(alive.size()) + ")");
  std::vector<std::size_t> parent(n), size(n, 1);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  };
  for (std::size_t b = 0; b < bi.size(); ++b) {
    if (!alive[b]) continue;
    const std::size_t i = std::size_t(bi[b]), j = std::size_t(bj[b]);
    if (i >= n || j >= n) throw InvalidParameter("fragments_of: bond " + std::to_string(b) + " joins a particle beyond " + std::to_string(n));
    std::size_t ri = find(i), rj = find(j);
    if (ri == rj) continue;
    if (size[ri] < size[rj] || (size[ri] == size[rj] && rj < ri)) std::swap(ri, rj);
    parent[rj] = ri;
    size[ri] += size[rj];
  }
  // roots ordered by size (descending), then by their smallest particle index
  std::vector<std::size_t> first(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = find(i);
    if (first[r] == n) first[r] = i;
  }
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < n; ++i)
    if (find(i) == i) roots.push_back(i);
  std::sort(roots.begin(), roots.end(), [&](std::size_t a, std::size_t b) {
    return size[a] != size[b] ? size[a] > size[b] : first[a] < first[b];
  });
  std::vector<std::uint32_t> rank(n, 0);
  Fragments f;
  f.sizes.reserve(roots.size());
  for (std::size_t k = 0; k < roots.size(); ++k) {
    rank[roots[k]] = std::uint32_t(k);
    f.sizes.push_back(size[roots[k]]);
  }
  f.label.resize(n);
  for (std::size_t i = 0; i < n; ++i) f.label[i] = rank[find(i)];
  return f;
}

/// Fragments of a BondStore-like object (members i, j, alive) over n particles.
template <class Bonds>
Fragments fragments_of(std::size_t n, const Bonds& bonds) {
  return fragments_of(n, bonds.i, bonds.j, bonds.alive);
}

}  // namespace bdem
