// Cost of the rigid generation phases (sedimentation + compaction) of the oedometer, for
// docs/oedometer.md "Cost of the rigid phases".
//   sediment_cost make PREFIX STONES PARTICLES SEED      -> PREFIX-assembled.bin (stones in the loose grid)
//   sediment_cost run ASSEMBLED [key value ...]          -> sedimentation + compaction, one line per phase
// keys: overlap (sediment_overlap), damping (sediment_damping_rate), rest_ratio (rest_kinetic_ratio),
//       dt_fraction (rigid_dt_fraction), z (rigid_max_contacts), zw (rigid_max_wall_contacts),
//       max_time (sediment_max_time), body_bound 0|1 (rigid_body_bound), body_bound_compaction 0|1, trace N (print every N rest checks), compact 0|1 (default 1), out PREFIX (save PREFIX-sedimented.bin, PREFIX-compacted.bin)
#include <bdem/bdem.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
using namespace bdem;
using namespace bdem::scenes;

static double cpu_now() { return double(std::clock()) / CLOCKS_PER_SEC; }

// steps/s from the CPU time of the phase (one thread: the machine is shared, wall time is not)
static void line(const char* name, const RigidPhaseResult& r, std::size_t n, double cpu) {
  const double sps = double(r.steps) / std::max(cpu, 1e-9);
  std::printf("%-10s at_rest %d steps %zu t %.4f s dt %.4g s bound %.4g s Z %d/%d seen %zu/%zu wall %.2f s cpu %.2f s %.0f steps/s %.3g particle-steps/s"
              " | phi %.4f per_side %.3f coord %.3f max_overlap %.3g\n",
              name, int(r.at_rest), r.steps, r.time, r.time_step, r.rigid_bound, r.assumed_contacts, r.assumed_wall_contacts,
              r.contacts.max_particle_contacts, r.contacts.max_wall_contacts, r.wall_seconds, cpu, sps, sps * double(n),
              r.packing.solid_fraction, r.packing.stones_per_side, r.packing.coordination, r.packing.max_overlap);
}

int main(int argc, char** argv) {
  if (argc < 3) return 2;
  OedometerParams p;
  if (!std::strcmp(argv[1], "make")) {
    p.stones = std::stoul(argv[3]);
    p.stone.particles = std::stoul(argv[4]);
    const unsigned long long seed = std::stoull(argv[5]);
    const auto stones = make_oedometer_stones(p, seed, 1);
    std::mt19937_64 rng(seed);
    OedometerAssembly a = assemble_oedometer(p, stones, rng);
    save_oedometer_assembly(std::string(argv[2]) + "-assembled.bin", a, "assembled");
    std::printf("%zu stones, %zu particles, width %.4g m\n", p.stones, a.system.size(), a.width);
    return 0;
  }
  auto [a, stage] = load_oedometer_assembly(argv[2]);
  p.stones = a.stone_volume.size();
  bool compact = true;
  int trace = 0;  // print t, kinetic energy / (M g W), floor force / weight every `trace` rest checks
  std::string out;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "overlap") p.sediment_overlap = v;
    else if (k == "damping") p.sediment_damping_rate = v;
    else if (k == "rest_ratio") p.rest_kinetic_ratio = v;
    else if (k == "dt_fraction") p.rigid_dt_fraction = v;
    else if (k == "z") p.rigid_max_contacts = int(v);
    else if (k == "zw") p.rigid_max_wall_contacts = int(v);
    else if (k == "max_time") p.sediment_max_time = v;
    else if (k == "compact") compact = v != 0;
    else if (k == "out") out = argv[i + 1];
    else if (k == "trace") trace = int(v);
    else if (k == "body_bound") p.rigid_body_bound = v != 0;
    else if (k == "body_bound_compaction") p.rigid_body_bound_compaction = v != 0;
    else { std::fprintf(stderr, "unknown key %s\n", k.c_str()); return 2; }
  }
  const std::size_t n = a.system.size();
  std::printf("%zu stones, %zu particles, stage %s\n", p.stones, n, stage.c_str());
  if (stage == "assembled") {
    const double c0 = cpu_now();
    const double ref = a.total_mass * p.gravity * a.width;
    int nc = 0;
    const auto r = sediment_oedometer(p, a, [&](const OedometerRigidSim&, const RigidPhaseResult& q) {
      if (trace > 0 && ++nc % trace == 0)
        std::printf("  t %.3f KE/(MgW) %.3e floor/weight %.5f dt %.3g\n", q.time, q.kinetic_energy / ref, q.floor_force / (a.total_mass * p.gravity), q.time_step);
    });
    line("sediment", r, n, cpu_now() - c0);
    if (!out.empty()) save_oedometer_assembly(out + "-sedimented.bin", a, "sedimented");
  }
  if (!compact) return 0;
  const double c0 = cpu_now();
  const auto c = compact_oedometer(p, a);
  const double cpu = cpu_now() - c0, wall = c.soft.wall_seconds + c.unload.wall_seconds + c.stiff.wall_seconds;
  // CPU time split over the stages by their wall times
  line("soft", c.soft, n, cpu * c.soft.wall_seconds / wall);
  line("unload", c.unload, n, cpu * c.unload.wall_seconds / wall);
  line("stiff", c.stiff, n, cpu * c.stiff.wall_seconds / wall);
  std::printf("compaction stiff stages %d, cpu %.2f s\n", c.stiff_stages, cpu);
  if (!out.empty()) save_oedometer_assembly(out + "-compacted.bin", a, "compacted");
  return 0;
}
