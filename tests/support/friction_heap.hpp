#pragma once
// A frictional heap for the thread-count and checkpoint tests of the frictional contact law:
// 150 spheres (radii 4-6 mm, 2600 kg/m^3) at random non-overlapping places in the lower half of
// a 0.06 x 0.06 x 0.3 m box with small random horizontal velocities, dropped into it (walls
// 2 k); many contacts form, slide, break and re-form across neighbor rebuilds.
#include <bdem/simulator/simulator.hpp>
#include <bdem/wall/plane_walls.hpp>

#include <random>

namespace bdem_test {

/// The heap's Simulator for Config (a half list, CoulombSpringDashpot, PlaneWalls): normal
/// stiffness k (N/m), restitution 0.5, friction mu, skin 1 mm; positions drawn from `seed`.
template <class Config>
bdem::Simulator<Config> frictional_heap(unsigned seed, double k, double mu) {
  using Vec = bdem::Vec3<double>;
  typename bdem::Simulator<Config>::system_type s;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  while (s.size() < 150) {
    const double r = 0.004 + 0.002 * u(rng);
    const Vec p(0.006 + 0.048 * u(rng), 0.006 + 0.048 * u(rng), 0.006 + 0.15 * u(rng));
    bool ok = true;
    for (std::size_t j = 0; j < s.size() && ok; ++j) ok = (s.x[j] - p).norm() > s.radius[j] + r;
    if (ok) s.add(p, r, 2600.0, Vec(u(rng) - 0.5, u(rng) - 0.5, 0));
  }
  bdem::PlaneWalls<double> walls;
  walls.add_box(Vec::Zero(), Vec(0.06, 0.06, 0.3), 2 * k, 0.5);
  return bdem::Simulator<Config>(std::move(s), {.neighbor = bdem::HalfVerletList<double>(0.001), .contact = {k, 0.5, mu}, .walls = walls});
}

}  // namespace bdem_test
