// One batch of M oedometer stones from one packing (make_crush_stone_batch with the
// oedometer's stone parameters, rng seeded with SEED): packing particles, steps, deflation
// rounds, stop, wall time of the packing and of the batch, CPU time, particle-steps per CPU
// second. Arguments: M SEED. Source of the throughput numbers in docs/oedometer.md ("Stone
// making: where the time goes").
#include <ctime>
#include <bdem/scenes/oedometer.hpp>
#include <chrono>
#include <cstdio>
using namespace bdem; using namespace bdem::scenes;
int main(int argc, char** argv) {
  bdem::set_threads(1);
  OedometerParams op;
  auto p = op.scaled_stone();
  std::size_t M = std::atoi(argv[1]);
  std::mt19937_64 rng(std::atoi(argv[2]));
  auto t0 = std::chrono::steady_clock::now(); std::clock_t c0 = std::clock();
  auto b = make_crush_stone_batch(p, M, rng);
  double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); double c = double(std::clock() - c0) / CLOCKS_PER_SEC;
  const auto& pk = b.packing;
  std::printf("M %zu: packing %zu particles, steps %zu, deflation rounds %d, stop %s, packing wall %.2f s, total wall %.2f s cpu %.2f s, particle-steps/cpu-s %.3g\n", M, pk.system.size(), pk.steps, pk.deflation_rounds, to_string(pk.stop), pk.wall_seconds, w, c, double(pk.system.size())*pk.steps/c);
}
