#pragma once
// VTK snapshot of a bonded aggregate of stones (the oedometer's and the sleeper's): the System's
// fields (io/system_vtk.hpp) plus, per particle, the bonds it lost (lost_bonds), whether it lost
// at least two (the seed's Fig. 7, right), its stone id and its cluster id (-1: none).
#include <bdem/io/system_vtk.hpp>
#include <bdem/scenes/oedometer.hpp>

#include <vector>

namespace bdem::scenes {

template <class Sim>
io::VtkPointData aggregate_vtk(const Sim& sim, const OedometerAssembly& a) {
  auto d = io::snapshot(sim.system());
  const std::vector<double> lost = lost_bonds(sim);
  std::vector<double> two(lost.size()), stone(lost.size()), cluster(lost.size());
  for (std::size_t i = 0; i < lost.size(); ++i) {
    two[i] = lost[i] >= 2 ? 1.0 : 0.0;
    stone[i] = a.stone_of[i];
    cluster[i] = a.cluster[i];
  }
  d.add_scalar("lost_bonds", lost);
  d.add_scalar("lost_two_or_more", two);
  d.add_scalar("stone", stone);
  d.add_scalar("cluster", cluster);
  return d;
}

}  // namespace bdem::scenes
