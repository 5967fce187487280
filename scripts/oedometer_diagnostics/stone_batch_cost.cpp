// Cost and descriptors of the oedometer's stones (make_oedometer_stones) for one or more values
// of stones_per_packing. Arguments: particles stones threads seed M1 [M2 ...] (defaults 175 10 1
// 1 1). Everything else is OedometerParams' default. Prints, per M: wall and CPU time (all threads), packings, particles
// of the packings per stone, mean stone particles (min-max), pruned per stone, bonds per particle
// before the rigidity bonds and after, floppy modes before rigidify (mean), polytope volume
// (mean), stone solid fraction (sphere volume / polytope volume), and the packings' mean box
// solid fraction, interior solid fraction, interior coordination, mean overlap and steps. Source
// of the stone timings and the old-versus-new comparison in docs/oedometer.md.
#include <bdem/scenes/oedometer.hpp>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <vector>

int main(int argc, char** argv) {
  using namespace bdem::scenes;
  OedometerParams op;
  op.stone.particles = argc > 1 ? std::size_t(std::atoi(argv[1])) : 175;
  op.stones = argc > 2 ? std::size_t(std::atoi(argv[2])) : 10;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
  const unsigned long long seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
  std::vector<std::size_t> ms;
  for (int k = 5; k < argc; ++k) ms.push_back(std::size_t(std::atoi(argv[k])));
  if (ms.empty()) ms = {1};
  bdem::set_threads(threads);
  for (std::size_t M : ms) {
    op.stones_per_packing = M;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const auto st = make_oedometer_stones(op, seed, threads);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;  // all threads of the process
    const double n = double(st.size());
    double part = 0, pruned = 0, b0 = 0, b1 = 0, floppy = 0, vol = 0, sf = 0, pk = 0, psf = 0, pisf = 0, pic = 0, pov = 0, psteps = 0;
    double part2 = 0, vol2 = 0;
    std::size_t pmin = SIZE_MAX, pmax = 0, packings = 0;
    for (std::size_t k = 0; k < st.size(); ++k) {
      const auto& s = st[k];
      const double N = double(s.body.system.size());
      part += N;
      part2 += N * N;
      pmin = std::min(pmin, s.body.system.size());
      pmax = std::max(pmax, s.body.system.size());
      pruned += double(s.pruned);
      b0 += 2.0 * double(s.body.bonds.size() - s.rigidity.added) / N;
      b1 += 2.0 * double(s.body.bonds.size()) / N;
      floppy += double(s.rigidity.floppy_before);
      vol += s.descriptors.polytope_volume;
      vol2 += s.descriptors.polytope_volume * s.descriptors.polytope_volume;
      sf += s.descriptors.solid_fraction;
      if (k % M == 0) {  // first stone of its packing
        ++packings;
        pk += double(s.packing_particles);
        psf += s.packing_stats.solid_fraction;
        pisf += s.packing_stats.interior_solid_fraction;
        pic += s.packing_stats.interior_mean_coordination;
        pov += s.packing_stats.mean_overlap;
      }
    }
    const double np = double(packings);
    std::printf("M %zu: %zu stones, %.1f s wall, %.1f s cpu, %zu packings, packing particles per stone %.1f | stone particles %.1f (sd %.1f, %zu-%zu), "
                "pruned %.1f, bonds/particle %.3f -> %.3f, floppy before %.2f, volume %.4g m^3 (sd %.3g), stone solid fraction %.4f | "
                "packings: box sf %.4f, interior sf %.4f, interior coordination %.3f, mean overlap %.5f\n",
                M, st.size(), wall, cpu, packings, pk / n, part / n, std::sqrt(std::max(0.0, part2 / n - part * part / (n * n))), pmin, pmax,
                pruned / n, b0 / n, b1 / n, floppy / n, vol / n, std::sqrt(std::max(0.0, vol2 / n - vol * vol / (n * n))), sf / n,
                psf / np, pisf / np, pic / np, pov / np);
    (void)psteps;
  }
}
