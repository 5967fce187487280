// Test support: oedometer stones cut from a face-centred cubic lattice instead of a radius-
// expansion packing. The scene tests of the start grid, the inflation and the sleeper checkpoint
// need stones of the right size and shape, bonded and rigid, but not the packing's disorder; the
// packing per stone was nearly all of their time (3 s per stone in Release, about 2 minutes under
// the sanitizers of CI). The stones go through the same cut as make_oedometer_stones
// (cut_crush_stone: cut by the stone's half-spaces, pruned, bonded with the stone's rock, rigidified,
// randomly rotated), so only the particle positions differ: an FCC lattice of one radius, chosen
// so that the mean stone volume holds the target particle count, whose nearest neighbours overlap
// by `overlap` x r (every one of them bonded). The bonds take the stone's rock parameters.
#pragma once

#include <bdem/scenes/oedometer.hpp>

#include <cmath>
#include <random>
#include <vector>

namespace bdem_test {

/// p.stones stones (p's stone parameters and strength scale), reproducible from `seed`.
inline std::vector<bdem::scenes::CrushStone> lattice_oedometer_stones(const bdem::scenes::OedometerParams& p, unsigned long long seed,
                                                                      double overlap = 0.002) {
  p.validate();
  const bdem::scenes::StoneCrushParams sp = p.scaled_stone();
  const bdem::scenes::RockParams rp = bdem::scenes::stone_packing_rock(sp);
  // the radius at which the lattice holds sp.particles particles in the mean stone volume V:
  // 4 particles per cubic cell of side a = 2 r (1 - overlap) sqrt(2)
  const double V = bdem::mean_stone_volume(sp.stone);
  const double r = std::cbrt(4.0 * V / double(sp.particles)) / (2 * (1 - overlap) * std::sqrt(2.0));
  const double d = 2 * r * (1 - overlap);  // nearest-neighbour distance
  const double a = d * std::sqrt(2.0);     // cubic cell of the FCC lattice
  const Eigen::Vector3d basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::mt19937_64 rng(seed);
  bdem::StoneParams shape_params = sp.stone;
  shape_params.random_orientation = false;
  std::vector<bdem::scenes::CrushStone> out;
  for (std::size_t k = 0; k < p.stones; ++k) {
    const bdem::StoneShape shape = bdem::make_stone(shape_params, rng);
    const bdem::StonePolytope P = bdem::stone_polytope(shape);
    bdem::System<double> lattice;
    const Eigen::Vector3d lo = P.lo.array() - a, hi = P.hi.array() + a;
    const Eigen::Vector3i n = ((hi - lo) / a).array().ceil().cast<int>();
    for (int i = 0; i <= n.x(); ++i)
      for (int j = 0; j <= n.y(); ++j)
        for (int l = 0; l <= n.z(); ++l)
          for (const auto& b : basis) lattice.add(lo + a * (Eigen::Vector3d(i, j, l) + b), r, rp.density);
    bdem::scenes::CrushStone cs = bdem::scenes::cut_crush_stone(sp, rp, lattice, shape, rng);
    cs.radius_min = cs.radius_max = r;  // the lattice's, not the packing's radii of rp
    cs.packing_particles = lattice.size();
    cs.packing_stones = 1;
    out.push_back(std::move(cs));
  }
  return out;
}

}  // namespace bdem_test
