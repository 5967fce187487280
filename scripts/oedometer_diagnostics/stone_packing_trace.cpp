// Trace of the radius-expansion packing of one oedometer stone (the packing make_crush_stone
// makes, same parameters and random stream seed_seq{1, k}): every 1000 steps step, time, dt,
// Rdot dt, solid fraction, coordination, mean and max overlap, kinetic energy, wall seconds;
// then the packing's final statistics. Arguments: particles (175) k (0). Source of the step
// counts in docs/oedometer.md ("Stone making: where the time goes").
#include <bdem/scenes/oedometer.hpp>
#include <chrono>
#include <cstdio>
using namespace bdem; using namespace bdem::scenes;
int main(int argc, char** argv) {
  bdem::set_threads(1);
  OedometerParams op;
  if (argc > 1) op.stone.particles = std::size_t(std::atoi(argv[1]));
  int k = argc > 2 ? std::atoi(argv[2]) : 0;
  const auto p = op.scaled_stone();
  std::seed_seq sq{1u, 0u, unsigned(k), 0u};
  std::mt19937_64 rng(sq);
  StoneParams sp = p.stone; sp.random_orientation = false;
  auto shape = make_stone(sp, rng);
  auto P = stone_polytope(shape);
  RockParams rp = p.rock;
  rp.radius_min = p.radius_min_for_target(); rp.radius_max = rp.radius_min * p.radius_ratio; rp.particles = 0;
  const double rmean = 0.5 * (rp.radius_min + rp.radius_max);
  const double rate_scale = p.reference_radius / rmean;
  rp.growth_rate *= rate_scale; rp.packing_damping_rate *= rate_scale;
  const double margin = p.packing_margin * rp.radius_max;
  const Vec3<double> L = (P.hi - P.lo).array() + 2 * margin;
  const Vec3<double> bb = P.hi - P.lo;
  std::printf("polytope V %.4g bbox %.4g x %.4g x %.4g (V/bbox %.3f), box %.4g^3 eq, rate_scale %.3g Rdot %.4g eta %.4g\n", P.volume, bb.x(), bb.y(), bb.z(),
    P.volume/(bb.x()*bb.y()*bb.z()), std::cbrt(L.x()*L.y()*L.z()), rate_scale, rp.growth_rate, rp.packing_damping_rate);
  auto t0 = std::chrono::steady_clock::now();
  RadiusExpansionObserver<double> obs = [&](const RadiusExpansionProgress& pr, const System<double>& s) {
    double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s step %6zu t %.4g dt %.4g Rdot*dt %.3g sf %.4f coord %.3f ov %.5f maxov %.4f KE %.3g wall %.2f n %zu\n", pr.growing ? "grow" : "relx", pr.step, pr.time, pr.time_step,
      rp.growth_rate * pr.time_step, pr.solid_fraction, pr.mean_coordination, pr.mean_overlap, pr.max_overlap, pr.kinetic_energy, w, s.size());
  };
  auto pk = make_box_packing<double>(rp, L, rng, obs);
  double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("packing: %zu particles, steps %zu, deflation rounds %d, stop %s, sf %.4f net %.4f interior %.4f coord %.3f int coord %.3f ov %.5f maxov %.4f rattlers %.3f wall %.2f s\n",
     pk.system.size(), pk.steps, pk.deflation_rounds, to_string(pk.stop), pk.stats.solid_fraction, pk.stats.solid_fraction_net, pk.stats.interior_solid_fraction, pk.stats.mean_coordination,
     pk.stats.interior_mean_coordination, pk.stats.mean_overlap, pk.stats.max_overlap, pk.stats.rattler_fraction, w);
}
