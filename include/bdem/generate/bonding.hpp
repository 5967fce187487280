#pragma once
// Bonding a packing: every pair that overlaps at the bonding instant gets a bond (the seed,
// section 2.2), and unbreakable clusters with stiffer bonds add heterogeneity (section 2.2).
//
// Bond properties from material parameters (SI units):
//   r_b = (r_i + r_j) / 2                       bond radius, m
//   k   = E_b pi r_b^2 / (r_i + r_j)            stiffness of a bar of modulus E_b, N/m  (k ~ r)
//   c   = 2 zeta sqrt(k m_eff)                  dashpot, N s/m
//   F_t = sigma_t pi r_b^2,  F_c = sigma_c pi r_b^2   strengths, N  (F ~ r^2)
// So the bond strength is given as a stress over the bond's cross-section and scales with the
// square of the particle size; the stiffness scales with the size, which keeps the macroscopic
// modulus independent of the resolution.
//
// Clusters: random seed particles each take their bonded neighbours that are in no cluster yet
// (with cluster_shells = s > 1: the neighbours up to s bonds away, shell by shell, in the order
// of the bond list), until `cluster_fraction` of the particles belong to a cluster. Bonds inside a cluster are
// `cluster_stiffness_factor` (the seed: 5) times stiffer and never break.
#include <bdem/bond/bond_store.hpp>
#include <bdem/core/error.hpp>
#include <bdem/data/system.hpp>
#include <bdem/neighbor/cell_grid.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace bdem {

struct BondParams {
  double modulus = 100e9;            ///< E_b, Pa
  double damping_ratio = 0.2;        ///< zeta of a bonded pair, >= 0
  double tensile_strength = 50e6;    ///< sigma_t, Pa
  double compressive_strength = 400e6;  ///< sigma_c, Pa
  double cluster_fraction = 0.0;     ///< share of particles in unbreakable clusters, [0, 1]
  double cluster_stiffness_factor = 5.0;  ///< intracluster / ordinary bond stiffness, >= 1
  int max_cluster_size = 0;          ///< particles per cluster incl. its seed; 0 = no limit but the shells
  int cluster_shells = 1;            ///< a cluster takes the free particles up to this many bonds from its seed, >= 1

  void validate() const {
    require_positive("bond_modulus", modulus, "Pa");
    require_range("bond_damping_ratio", damping_ratio, 0.0, 1e3);
    require_positive("bond_tensile_strength", tensile_strength, "Pa");
    require_positive("bond_compressive_strength", compressive_strength, "Pa");
    require_range("cluster_fraction", cluster_fraction, 0.0, 1.0);
    require_range("cluster_stiffness_factor", cluster_stiffness_factor, 1.0, 1e6);
    require_range("max_cluster_size", max_cluster_size, 0, 1000000);
    require_range("cluster_shells", cluster_shells, 1, 1000);
  }
};

/// Result of bonding: the bonds and each particle's cluster id (-1 if none).
template <class S>
struct Bonding {
  BondStore<S> bonds;
  std::vector<std::int32_t> cluster;
  std::size_t clusters = 0;
};

/// All pairs (i < j) of the system that overlap, in increasing (i, j).
template <class S, bool R>
std::vector<std::pair<Index, Index>> overlapping_pairs(const System<S, R>& s) {
  detail::CellGrid<S> grid;
  grid.build(s.x, std::max(S(2) * s.max_radius(), std::numeric_limits<S>::min()));
  std::vector<std::pair<Index, Index>> pairs;
  for (Index i = 0; i < Index(s.size()); ++i) {
    std::vector<Index> mine;
    grid.for_each_near(i, [&](Index j) {
      if (j <= i) return;
      const S rs = s.radius[i] + s.radius[j];
      if ((s.x[i] - s.x[j]).squaredNorm() < rs * rs) mine.push_back(j);
    });
    std::sort(mine.begin(), mine.end());
    for (Index j : mine) pairs.emplace_back(i, j);
  }
  return pairs;
}

/// Bonds every overlapping pair of `s` with the properties of `p`; clusters are drawn with rng.
template <class S, bool R>
Bonding<S> bond_overlaps(const System<S, R>& s, const BondParams& p, std::mt19937_64& rng, std::int32_t group = -1) {
  p.validate();
  const auto pairs = overlapping_pairs(s);
  const std::size_t n = s.size();
  Bonding<S> out;
  out.cluster.assign(n, -1);

  if (p.cluster_fraction > 0) {
    std::vector<std::vector<Index>> nb(n);
    for (const auto& [a, b] : pairs) {
      nb[a].push_back(b);
      nb[b].push_back(a);
    }
    std::vector<Index> order(n);
    std::iota(order.begin(), order.end(), Index(0));
    std::shuffle(order.begin(), order.end(), rng);
    const auto target = static_cast<std::size_t>(std::llround(p.cluster_fraction * double(n)));
    std::size_t in = 0;
    std::vector<std::int32_t> taken(n, -1);  // cluster id a particle was taken into while growing it
    for (Index seed : order) {
      if (in >= target) break;
      if (out.cluster[seed] >= 0) continue;
      const auto id = static_cast<std::int32_t>(out.clusters);
      std::vector<Index> members{seed};
      taken[seed] = id;
      std::size_t shell_begin = 0;
      bool full = false;
      for (int shell = 0; shell < p.cluster_shells && !full; ++shell) {
        const std::size_t shell_end = members.size();
        for (std::size_t k = shell_begin; k < shell_end && !full; ++k)
          for (Index q : nb[members[k]]) {
            if (p.max_cluster_size > 0 && int(members.size()) >= p.max_cluster_size) {
              full = true;
              break;
            }
            if (out.cluster[q] < 0 && taken[q] != id) {
              taken[q] = id;
              members.push_back(q);
            }
          }
        shell_begin = shell_end;
      }
      if (members.size() < 2) continue;  // a lone particle is no cluster
      for (Index q : members) out.cluster[q] = id;
      in += members.size();
      ++out.clusters;
    }
  }

  for (const auto& [a, b] : pairs) {
    const double ra = s.radius[a], rb = s.radius[b];
    const double rbond = 0.5 * (ra + rb);
    const double area = std::numbers::pi * rbond * rbond;
    const bool intra = out.cluster[a] >= 0 && out.cluster[a] == out.cluster[b];
    const double k = p.modulus * area / (ra + rb) * (intra ? p.cluster_stiffness_factor : 1.0);
    const double ma = s.mass[a], mb = s.mass[b];
    const double meff = ma * mb / (ma + mb);
    const double c = 2 * p.damping_ratio * std::sqrt(k * meff);
    out.bonds.add(a, b, S(k), S(c), S(p.tensile_strength * area), S(p.compressive_strength * area), !intra, group);
  }
  return out;
}

}  // namespace bdem
