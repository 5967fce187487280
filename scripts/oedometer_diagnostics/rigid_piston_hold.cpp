#include <bdem/bdem.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <cstdio>
using namespace bdem;
using namespace bdem::scenes;
int main(int argc, char** argv) {
  auto [a, stage] = load_oedometer_assembly(argv[1]);
  OedometerParams p;
  p.rest_checks = 1000000;  // run to max_time
  const double eta = std::atof(argv[2]);
  const double kc = a.mean_bond_stiffness;
  const double su = a.converted_at_stress;
  int n = 0;
  const double smax = argc > 4 ? std::atof(argv[4]) : p.compaction_stress, rate = argc > 5 ? std::atof(argv[5]) : (p.compaction_stress - su) / 2e-3;
  double worst = 0;
  auto r = compact_stage(p, a, kc, StressPath::ramp(su, rate, smax, 0.0), std::atof(argv[3]), eta,
                         [&](const OedometerRigidSim& sim, const RigidPhaseResult& r) {
                           const double tg = std::min(smax, su + rate * r.time);
                           if (tg >= 1e6) worst = std::max(worst, std::abs(r.lid_stress - tg) / tg);
                           if (++n % 20 == 0) std::printf("t %.4e target %.0f lid %.0f Pa v %.3e floor %.0f N KE %.3e max stone speed %.3e lid z %.6f\n", r.time, tg, r.lid_stress, r.lid_velocity, r.floor_force, r.kinetic_energy, r.max_body_speed, sim.walls()[sim.walls().find("zmax")].point.z());
                         }, p.compaction_stress);
  std::printf("largest |lid - target| / target at targets >= 1 MPa (checks every 100 steps): %.4f\n", worst);
  std::printf("end: lid %.0f Pa v %.3e, coordination %.2f, stone contacts %zu\n", r.lid_stress, r.lid_velocity, r.packing.coordination, r.packing.stone_contacts);
}
