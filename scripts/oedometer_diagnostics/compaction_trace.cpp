// The rigid compaction stages of the oedometer (compact_oedometer) from a sedimented aggregate,
// with a trace of the rest criterion's quantities, for docs/oedometer.md "Cost of the rigid
// phases" and "Why the soft stage did not reach rest".
//   compaction_trace SEDIMENTED.bin [key value ...]
// keys: body_bound_compaction 0|1, implicit 0|1 (compaction_piston_implicit), rattler (rattler_load_fraction), max_time (compaction_max_time, s; 0 = auto), trace N (print every N rest
//       checks; 0: only the stage summaries), soft_only 0|1, out PREFIX (PREFIX-compacted.bin)
// Trace columns: stage k (N/m), t (s), dt (s), kinetic energy / (sigma_c W^3), lid stress (Pa), lid velocity (m/s), fastest stone: speed (m/s), vertical velocity (m/s), sphere contacts
// with other stones, wall contacts, sum of its contact spring forces / its weight, height of its
// centre of mass / lid height; stones without any contact.
#include <bdem/bdem.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
using namespace bdem;
using namespace bdem::scenes;

static double cpu_now() { return double(std::clock()) / CLOCKS_PER_SEC; }

static void line(const char* name, const RigidPhaseResult& r, std::size_t n, double cpu) {
  std::printf("%-7s at_rest %d steps %zu t %.4f s dt %.4g s piston %.4g kg omega_p dt %.3g wall %.2f s cpu %.2f s %.3g particle-steps/s | lid %.1f Pa v_lid %.3g m/s"
              " v_stone %.3g m/s rattlers %zu v_rattler %.3g m/s v_loaded %.3g m/s | phi %.4f per_side %.3f coord %.3f max_overlap %.3g\n",
              name, int(r.at_rest), r.steps, r.time, r.time_step, r.piston_mass, r.piston_omega_dt, r.wall_seconds, cpu,
              double(r.steps) * double(n) / std::max(cpu, 1e-9), r.lid_stress, r.lid_velocity, r.max_body_speed, r.rattlers, r.max_rattler_speed, r.max_loaded_speed,
              r.packing.solid_fraction, r.packing.stones_per_side, r.packing.coordination, r.packing.max_overlap);
}

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  OedometerParams p;
  auto [a, stage] = load_oedometer_assembly(argv[1]);
  if (stage != "sedimented") { std::fprintf(stderr, "need a sedimented aggregate, got %s\n", stage.c_str()); return 2; }
  p.stones = a.stone_volume.size();
  int trace = 0;
  bool soft_only = false;
  std::string out;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "body_bound_compaction") p.rigid_body_bound_compaction = v != 0;
    else if (k == "implicit") p.compaction_piston_implicit = v != 0;
    else if (k == "max_time") p.compaction_max_time = v;
    else if (k == "rattler") p.rattler_load_fraction = v;
    else if (k == "trace") trace = int(v);
    else if (k == "soft_only") soft_only = v != 0;
    else if (k == "out") out = argv[i + 1];
    else { std::fprintf(stderr, "unknown key %s\n", k.c_str()); return 2; }
  }
  const std::size_t n = a.system.size();
  std::printf("%zu stones, %zu particles, width %.4g m, body_bound_compaction %d, implicit %d, rattler_load_fraction %g, max_time %g s\n",
              p.stones, n, a.width, int(p.rigid_body_bound_compaction), int(p.compaction_piston_implicit), p.rattler_load_fraction,
              p.compaction_max_time);
  const double e_ref = p.compaction_stress * a.width * a.width * a.width;
  int nc = 0;
  auto cb = [&](const OedometerRigidSim& csim, const RigidPhaseResult& r) {
    if (trace <= 0 || ++nc % trace) return;
    auto& sim = const_cast<OedometerRigidSim&>(csim);  // the accessors used are non-const; reads only
    const auto& rc = sim.integrator();
    std::size_t fast = 0, free_stones = 0;
    double vmax = -1;
    for (std::size_t b = 0; b < rc.body_count(); ++b) {
      const double v = rc.body(b).velocity().norm();
      if (v > vmax) { vmax = v; fast = b; }
    }
    const auto loads = bdem::scenes::detail::stone_contact_loads(sim, r.contact_stiffness);
    for (std::size_t b = 0; b < rc.body_count(); ++b) free_stones += loads[b].contacts == 0;
    const double lid = double(sim.walls()[sim.walls().find("zmax")].point.z());
    double mass = 0;
    for (Index i : rc.members(fast)) mass += double(sim.system().mass[i]);
    std::printf("  k %.3g t %.4f dt %.3g KE %.3e lid %.1f Pa v_lid %.3g | fastest %zu v %.3g vz %.3g contacts %zu F/mg %.3g z/h %.3f | free %zu"
                " rattlers %zu v_rattler %.3g v_loaded %.3g\n",
                r.contact_stiffness, r.time, r.time_step, r.kinetic_energy / e_ref, r.lid_stress, r.lid_velocity, fast, vmax,
                double(rc.body(fast).velocity().z()), loads[fast].contacts, loads[fast].force / (mass * p.gravity),
                double(rc.body(fast).position().z()) / lid, free_stones, r.rattlers, r.max_rattler_speed, r.max_loaded_speed);
  };
  const double c0 = cpu_now();
  if (soft_only) {
    double top = 0;
    for (std::size_t i = 0; i < a.system.size(); ++i) top = std::max(top, double(a.system.x[i].z() + a.system.radius[i]));
    a.lid = top;
    const double d = a.mean_stone_diameter, kc = a.mean_bond_stiffness;
    const double k = std::min(kc, p.compaction_stress * d * d / (p.compaction_overlap * a.mean_radius));
    std::printf("t_c %.4g s, time limit %.4g s\n", compaction_time_scale(p, a, top), compaction_time_limit(p, a, top));
    const auto r = compact_stage(p, a, k, StressPath::ramp(0.0, p.compaction_stress / p.compaction_ramp_time, p.compaction_stress, 0.0),
                                 compaction_time_limit(p, a, top), p.compaction_damping_rate, cb, p.compaction_stress);
    line("soft", r, n, cpu_now() - c0);
    return 0;
  }
  const auto c = compact_oedometer(p, a, cb);
  const double cpu = cpu_now() - c0, wall = c.soft.wall_seconds + c.unload.wall_seconds + c.stiff.wall_seconds;
  line("soft", c.soft, n, cpu * c.soft.wall_seconds / wall);
  line("unload", c.unload, n, cpu * c.unload.wall_seconds / wall);
  line("stiff", c.stiff, n, cpu * c.stiff.wall_seconds / wall);
  std::printf("compaction stiff stages %d, t_c %.4g s, time limit %.4g s, cpu %.2f s, wall %.2f s\n", c.stiff_stages, c.time_scale,
              c.max_time, cpu, wall);
  if (!out.empty()) save_oedometer_assembly(out + "-compacted.bin", a, "compacted");
  return 0;
}
