// Branches a run of the oedometer's bonded phase with other bond strengths: reads a checkpoint of
// `build/examples/oedometer` (OUT/checkpoint-STEP.bin), multiplies every bond's tensile and
// compressive strength by FACTOR and writes the result as a checkpoint of the same program, which
// `oedometer --restart OUT2/checkpoint-STEP.bin --out OUT2` continues. Before any bond has broken
// (it prints the break count; refuses otherwise unless FORCE is given) this is the run with
// `--strength-scale` x FACTOR from the start, bit for bit: the strengths enter nothing but the break
// test. The restarted run's summary still reports the original command's param_strength_scale
// (its saved command line); the factor is this program's. Used for docs/oedometer.md, "Bond
// strength of the stones" (the full 90-stone case at twice the strength, branched from the relaxation
// at 0.25 MPa of the default run).
//   g++ -std=c++20 -O2 -fopenmp -Iinclude -I/usr/include/eigen3 scripts/oedometer_diagnostics/rescale_checkpoint_strengths.cpp -o /tmp/rescale
//   /tmp/rescale IN.bin OUT.bin FACTOR [FORCE]
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/oedometer.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s IN.bin OUT.bin FACTOR [FORCE]\n", argv[0]);
    return 2;
  }
  const double factor = std::strtod(argv[3], nullptr);
  if (!(factor > 0)) {
    std::fprintf(stderr, "FACTOR must be > 0\n");
    return 2;
  }
  using bdem::scenes::OedometerSim;
  // any simulator of the config: load_checkpoint restores everything (as the program's restart does)
  OedometerSim sim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
  auto extra = bdem::io::load_checkpoint(argv[1], sim);
  const std::size_t broken = sim.break_log().size();
  std::printf("%s: step %llu, t = %.9g s, %zu particles, %zu bonds, %zu broken so far\n", argv[1],
              static_cast<unsigned long long>(sim.steps()), double(sim.time()), sim.system().size(), sim.bonds().size(), broken);
  if (broken > 0 && argc < 5) {
    std::fprintf(stderr, "bonds have broken before this step: the branch would not equal a run at the new strength from the start "
                         "(give FORCE to write it anyway)\n");
    return 1;
  }
  // the simulator's bond store is a non-const member; bonds() only hands out a const view
  auto& B = const_cast<typename OedometerSim::bonds_type&>(sim.bonds());
  for (std::size_t b = 0; b < B.size(); ++b) {
    B.tensile_strength[b] *= factor;
    B.compressive_strength[b] *= factor;
  }
  bdem::io::save_checkpoint(argv[2], sim, extra);
  std::printf("wrote %s with the bond strengths x %g\n", argv[2], factor);
  return 0;
}
