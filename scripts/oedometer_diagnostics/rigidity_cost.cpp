// Cost of the rigidity analysis (generate/rigidity.hpp): makes one stone per target particle
// count with make_crush_stone (rigidify off, seed 3) and times add_rigidity_bonds on it (one
// thread). Arguments: target particle counts (default 175 700). Prints particles, floppy modes
// before and after, bonds added, seconds. Source of the timings in docs/oedometer.md ("Rigid
// stones").
#include <bdem/scenes/stone_crushing.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  bdem::set_threads(1);
  std::vector<int> targets;
  for (int k = 1; k < argc; ++k) targets.push_back(std::atoi(argv[k]));
  if (targets.empty()) targets = {175, 700};
  for (int N : targets) {
    bdem::scenes::StoneCrushParams p;
    p.particles = std::size_t(N);
    std::mt19937_64 rng(3);
    auto st = bdem::scenes::make_crush_stone(p, rng);
    auto B = st.body.bonds;
    const auto& r = p.rock;
    const auto t0 = std::chrono::steady_clock::now();
    const auto rep = bdem::add_rigidity_bonds(st.body.system, B,
                                              bdem::RigidityBondLaw{r.bond_modulus, r.damping_ratio, r.tensile_strength, r.compressive_strength},
                                              p.rigidity_max_gap, 0);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("target %d: %zu particles, floppy modes %zu -> %zu, %zu bonds added, %.3f s\n", N, st.body.system.size(),
                rep.floppy_before, rep.floppy_after, rep.added, s);
  }
}
