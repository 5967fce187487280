#pragma once
// A spatial order of the particles of a body, applied once when the body is built.
//
// The bond and contact loops read the positions and velocities of both ends of each bond or
// pair. In the order a packing generator leaves them (random insertion), the two ends of a bond
// are far apart in memory and almost every read of the second end misses the cache. Sorting
// the particles along a Morton (Z-order) curve of their cell index keeps spatial neighbours
// close in memory, so those reads mostly hit cache lines the loop has just loaded.
//
//   morton_order(system)             the permutation: perm[k] = old index of the particle put at k
//   permute_particles(system, perm)  every per-particle field (ids travel with their particles)
//   BondStore::remap_particles(new_of_old)  endpoints renamed, bonds re-sorted by (i, j)
//
// The order changes no physics, but it changes the order of floating-point sums (per-particle
// force sums, neighbor lists), so a reordered body's results are not bitwise those of the same
// body unordered.
#include <bdem/core/error.hpp>
#include <bdem/data/system.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace bdem {

namespace detail {
/// Spreads the low 21 bits of v to every third bit (bit k goes to bit 3k).
inline std::uint64_t spread_bits_3(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace detail

/// Morton code of the cell (cx, cy, cz), each in [0, 2^21).
inline std::uint64_t morton_code(std::uint64_t cx, std::uint64_t cy, std::uint64_t cz) {
  return detail::spread_bits_3(cx) | detail::spread_bits_3(cy) << 1 | detail::spread_bits_3(cz) << 2;
}

/// The particles of s in Morton order of their cells (cubes of side `cell`, m; 0 = the largest
/// diameter), from the lower corner of the bounding box of the centres; particles in the same
/// cell keep their relative order. perm[k] is the old index of the particle placed at k. A
/// system whose extent exceeds 2^21 cells on an axis uses proportionally larger cells.
template <class S, bool R>
std::vector<Index> morton_order(const System<S, R>& s, double cell = 0) {
  const std::size_t n = s.size();
  std::vector<Index> perm(n);
  std::iota(perm.begin(), perm.end(), Index(0));
  if (n < 2) return perm;
  if (!(cell >= 0) || !std::isfinite(cell)) throw_invalid("morton_order cell", cell, ">= 0 and finite", "m");
  Vec3<double> lo = Vec3<double>::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& x : s.x) {
    if (!x.allFinite()) throw InvalidParameter("morton_order: particle positions must be finite");
    lo = lo.cwiseMin(x.template cast<double>());
    hi = hi.cwiseMax(x.template cast<double>());
  }
  if (cell == 0) cell = 2 * double(s.max_radius());
  const double cells = double((1u << 21) - 1);
  for (int d = 0; d < 3; ++d) cell = std::max(cell, (hi[d] - lo[d]) / cells);
  if (!(cell > 0)) return perm;  // all centres coincide
  std::vector<std::uint64_t> code(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = std::min<std::uint64_t>(std::uint64_t((double(s.x[i][d]) - lo[d]) / cell), (1u << 21) - 1);
    code[i] = morton_code(c[0], c[1], c[2]);
  }
  std::stable_sort(perm.begin(), perm.end(), [&](Index a, Index b) { return code[a] < code[b]; });
  return perm;
}

/// new_of_old[perm[k]] = k: the new index of every old particle.
inline std::vector<Index> inverse_permutation(const std::vector<Index>& perm) {
  std::vector<Index> inv(perm.size(), Index(-1));
  for (std::size_t k = 0; k < perm.size(); ++k) {
    if (perm[k] >= perm.size() || inv[perm[k]] != Index(-1))
      throw InvalidParameter("inverse_permutation: not a permutation of 0.." + std::to_string(perm.size() - 1));
    inv[perm[k]] = Index(k);
  }
  return inv;
}

namespace detail {
template <class T>
void permute_vector(std::vector<T>& v, const std::vector<Index>& perm) {
  std::vector<T> out;
  out.reserve(v.size());
  for (Index p : perm) out.push_back(v[p]);
  v = std::move(out);
}
}  // namespace detail

/// Reorders every per-particle field of s: the particle at new index k is the old perm[k]
/// (ids, flags, masses and named fields travel with it). perm must be a permutation of
/// 0..size()-1.
template <class S, bool R>
void permute_particles(System<S, R>& s, const std::vector<Index>& perm) {
  if (perm.size() != s.size()) throw InvalidParameter("permute_particles: the permutation has " + std::to_string(perm.size()) +
                                                      " entries for " + std::to_string(s.size()) + " particles");
  (void)inverse_permutation(perm);  // checks that perm is a permutation
  using detail::permute_vector;
  permute_vector(s.x, perm); permute_vector(s.v, perm); permute_vector(s.f, perm);
  permute_vector(s.radius, perm); permute_vector(s.mass, perm); permute_vector(s.inv_mass, perm);
  permute_vector(s.material, perm); permute_vector(s.flags, perm); permute_vector(s.id, perm);
  if constexpr (R) {
    permute_vector(s.rot.omega, perm); permute_vector(s.rot.torque, perm); permute_vector(s.rot.inv_inertia, perm);
  }
  for (auto& fld : s.fields) permute_vector(fld.values, perm);
}

}  // namespace bdem
