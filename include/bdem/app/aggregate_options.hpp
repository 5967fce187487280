#pragma once
// Command-line options of the aggregate generation shared by the oedometer and sleeper programs:
// the method (sedimentation or inflation, scenes/oedometer.hpp "Generation") and the inflation's
// parameters, SI units; the summary keys of the rigid-stone phases and of the inflation; and the
// checkpoint record of the generation's results (AggregateGeneration).
//
//   std::string method = bdem::scenes::to_string(p.generation);
//   bdem::app::add_inflation_options(cli, p, method);
//   cli.parse(argc, argv);
//   p.generation = bdem::app::aggregate_method_from_string(method);

#include "bdem/app/cli.hpp"
#include "bdem/io/checkpoint.hpp"
#include "bdem/io/json.hpp"
#include "bdem/scenes/oedometer.hpp"

#include <cstdint>
#include <string>
#include <utility>

namespace bdem::app {

inline scenes::AggregateMethod aggregate_method_from_string(const std::string& s) {
  if (s == "inflation") return scenes::AggregateMethod::inflation;
  if (s == "sedimentation") return scenes::AggregateMethod::sedimentation;
  throw InvalidParameter("invalid parameter 'generation': '" + s + "', must be sedimentation or inflation");
}

/// --generation and the --inflation-* options, bound to p (method: the text of --generation).
inline void add_inflation_options(Cli& cli, scenes::OedometerParams& p, std::string& method) {
  cli.choice("--generation", method, {"sedimentation", "inflation"},
             "how the rigid stones are packed before the compaction: sedimentation (fall under gravity from a loose grid, the seed's "
             "oedometer) or inflation (grow without gravity from a dilute cubic grid until the wall stress rises, the seed's "
             "sleeper bed); the box width is then the one the stones jam in (--box-width must be 0)");
  cli.option("--inflation-rate", p.inflation_rate, "1/s", "growth rate of the stones relative to the box", std::pair{1e-6, 1e4});
  cli.option("--inflation-speed", p.inflation_speed, "m/s",
             "largest start speed of a stone (speeds uniform up to it, random directions; the seed: 0.1 sqrt(3))", std::pair{0.0, 1e3});
  cli.option("--inflation-stress", p.inflation_stress, "Pa", "the growth stops when the mean stress on the six walls reaches this",
             std::pair{1e-6, 1e9});
  cli.option("--inflation-damping-rate", p.inflation_damping_rate, "1/s", "absolute damping of the inflation", std::pair{0.0, 1e6});
  cli.option("--inflation-height-ratio", p.inflation_height_ratio, "", "height / width of the start grid and of the inflated box",
             std::pair{0.1, 100.0});
  cli.option("--inflation-max-time", p.inflation_max_time, "s", "longest growth", std::pair{1e-9, 1e4});
  cli.option("--inflation-hold-time", p.inflation_hold_time, "s", "longest hold of the box after the stress rose (ends earlier at rest)",
             std::pair{0.0, 1e4});
  cli.option("--inflation-probe-fraction", p.inflation_probe_fraction, "",
             "the growth goes on if, while the box is held, the wall stress falls below this x --inflation-stress", std::pair{1e-9, 1.0});
}

/// The summary keys of a rigid-stone phase (sedimentation, inflation, compaction stages), each
/// prefixed by `pre` (e.g. "sediment_").
inline void add_rigid_phase_summary(io::JsonSummary& js, const std::string& pre, const scenes::RigidPhaseResult& r) {
  js.set(pre + "at_rest", r.at_rest);
  js.set(pre + "steps", static_cast<long long>(r.steps));
  js.set(pre + "time_s", r.time);
  js.set(pre + "time_step_s", r.time_step);
  js.set(pre + "rigid_time_step_bound_s", r.rigid_bound);
  js.set(pre + "contact_stiffness_n_per_m", r.contact_stiffness);
  js.set(pre + "wall_stiffness_n_per_m", r.wall_stiffness);
  js.set(pre + "kinetic_energy_j", r.kinetic_energy);
  js.set(pre + "floor_force_n", r.floor_force);
  js.set(pre + "assumed_particle_contacts_per_stone", static_cast<long long>(r.assumed_contacts));
  js.set(pre + "assumed_wall_contacts_per_stone", static_cast<long long>(r.assumed_wall_contacts));
  js.set(pre + "max_particle_contacts_per_stone", static_cast<long long>(r.contacts.max_particle_contacts));
  js.set(pre + "max_wall_contacts_per_stone", static_cast<long long>(r.contacts.max_wall_contacts));
  js.set(pre + "height_m", r.packing.height);
  js.set(pre + "solid_fraction", r.packing.solid_fraction);
  js.set(pre + "sphere_solid_fraction", r.packing.sphere_solid_fraction);
  js.set(pre + "stones_per_side", r.packing.stones_per_side);
  js.set(pre + "coordination", r.packing.coordination);
  js.set(pre + "stones_on_walls", static_cast<long long>(r.packing.stones_on_walls));
  js.set(pre + "max_overlap_over_radius", r.packing.max_overlap);
  js.set(pre + "all_inside_box", r.packing.inside);
  js.set(pre + "lid_stress_pa", r.lid_stress);
  js.set(pre + "lid_velocity_m_per_s", r.lid_velocity);
  js.set(pre + "piston_mass_kg", r.piston_mass);
  js.set(pre + "max_stone_speed_m_per_s", r.max_body_speed);
  js.set(pre + "wall_seconds", r.wall_seconds);
}

/// The summary keys of the inflation (inflation_*; zeros when the aggregate was sedimented).
inline void add_inflation_summary(io::JsonSummary& js, const scenes::InflationResult& in) {
  add_rigid_phase_summary(js, "inflation_", in.phase);
  js.set("inflation_jammed", in.jammed);
  js.set("inflation_growth_time_s", in.growth_time);
  js.set("inflation_growth_steps", static_cast<long long>(in.growth_steps));
  js.set("inflation_growth_factor", in.growth_factor);
  js.set("inflation_start_solid_fraction", in.start_solid_fraction);
  js.set("inflation_stop_wall_stress_pa", in.stop_wall_stress);
  js.set("inflation_wall_stress_pa", in.wall_stress);
  js.set("inflation_wall_stress_min_pa", in.wall_stress_min);
  js.set("inflation_wall_stress_max_pa", in.wall_stress_max);
  js.set("inflation_floor_stress_pa", in.floor_stress);
  js.set("inflation_start_speed_mean_m_per_s", in.start_speed_mean);
  js.set("inflation_probes", static_cast<long long>(in.probes));
}

/// The results of the generation phases for the summary, as the oedometer and sleeper programs save
/// them in their checkpoints (sections "oedometer/generation", "sleeper/generation").
struct AggregateGeneration {
  std::uint64_t floppy_modes = 0;  ///< of the stones before the sedimentation (stone_floppy_modes)
  scenes::RigidPhaseResult sed;
  scenes::InflationResult infl;  ///< generation = inflation (sed is then not run)
  scenes::CompactionResult comps;

  static void put_packing(io::StateWriter& w, const scenes::PackingState& s) {
    w.put(s.height); w.put(s.solid_fraction); w.put(s.sphere_solid_fraction); w.put(s.stones_per_side); w.put(s.coordination);
    w.put(s.stone_contacts); w.put(s.stones_on_walls); w.put(s.max_overlap); w.put(s.top); w.put(s.inside);
  }
  static void get_packing(io::StateReader& r, scenes::PackingState& s) {
    r.get(s.height); r.get(s.solid_fraction); r.get(s.sphere_solid_fraction); r.get(s.stones_per_side); r.get(s.coordination);
    r.get(s.stone_contacts); r.get(s.stones_on_walls); r.get(s.max_overlap); r.get(s.top); r.get(s.inside);
  }
  static void put_rigid(io::StateWriter& w, const scenes::RigidPhaseResult& r) {
    w.put(r.at_rest); w.put(r.steps); w.put(r.time); w.put(r.time_step); w.put(r.rigid_bound); w.put(r.contact_stiffness);
    w.put(r.wall_stiffness); w.put(r.kinetic_energy); w.put(r.floor_force); w.put(r.lid_stress); w.put(r.lid_velocity);
    w.put(r.max_body_speed); w.put(r.piston_mass); w.put(r.contacts.max_particle_contacts); w.put(r.contacts.max_wall_contacts);
    w.put(r.assumed_contacts); w.put(r.assumed_wall_contacts); put_packing(w, r.packing); w.put(r.wall_seconds);
  }
  static void get_rigid(io::StateReader& r, scenes::RigidPhaseResult& x) {
    r.get(x.at_rest); r.get(x.steps); r.get(x.time); r.get(x.time_step); r.get(x.rigid_bound); r.get(x.contact_stiffness);
    r.get(x.wall_stiffness); r.get(x.kinetic_energy); r.get(x.floor_force); r.get(x.lid_stress); r.get(x.lid_velocity);
    r.get(x.max_body_speed); r.get(x.piston_mass); r.get(x.contacts.max_particle_contacts); r.get(x.contacts.max_wall_contacts);
    r.get(x.assumed_contacts); r.get(x.assumed_wall_contacts); get_packing(r, x.packing); r.get(x.wall_seconds);
  }
  void write(io::StateWriter& w) const {
    w.put(floppy_modes);
    put_rigid(w, sed); put_rigid(w, comps.soft); put_rigid(w, comps.unload); put_rigid(w, comps.stiff);
    w.put(comps.soft_height); put_packing(w, comps.soft_packing); w.put(comps.stiff_stages);
    // appended 2026-12-23 (the inflation); read only when present
    put_rigid(w, infl.phase); w.put(infl.jammed); w.put(infl.growth_time); w.put(std::uint64_t(infl.growth_steps));
    w.put(infl.growth_factor); w.put(infl.start_solid_fraction); w.put(infl.stop_wall_stress); w.put(infl.wall_stress);
    w.put(infl.wall_stress_min); w.put(infl.wall_stress_max); w.put(infl.floor_stress); w.put(infl.start_speed_mean);
    w.put(std::uint64_t(infl.probes));
  }
  void read(io::StateReader& r) {
    r.get(floppy_modes);
    get_rigid(r, sed); get_rigid(r, comps.soft); get_rigid(r, comps.unload); get_rigid(r, comps.stiff);
    r.get(comps.soft_height); get_packing(r, comps.soft_packing); r.get(comps.stiff_stages);
    if (r.remaining() > 0) {
      get_rigid(r, infl.phase); r.get(infl.jammed); r.get(infl.growth_time); infl.growth_steps = std::size_t(r.get<std::uint64_t>());
      r.get(infl.growth_factor); r.get(infl.start_solid_fraction); r.get(infl.stop_wall_stress); r.get(infl.wall_stress);
      r.get(infl.wall_stress_min); r.get(infl.wall_stress_max); r.get(infl.floor_stress); r.get(infl.start_speed_mean);
      infl.probes = std::size_t(r.get<std::uint64_t>());
    }
    r.expect_end();
  }
};

}  // namespace bdem::app
