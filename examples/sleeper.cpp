// sleeper: a sleeper pressed into a bed of breakable ballast stones at a constant speed (seed
// section 5.2, Figs. 9-10). The bed is made as the oedometer's (rigid stones sedimented into a
// box of frictionless planes, L = 1.5 W by default like the seed's 0.495 x 0.33 m box, compacted
// at 0.25 MPa under a lid), turned into the bonded granite, the lid taken away, and a rigid
// sleeper spanning the box's width is pressed in to 15 % strain.
//
//   build/examples/sleeper                                    135 stones x ~175 particles (about 25 min on 2 cores)
//   build/examples/sleeper --stones 6 --particles 30 --max-strain 0.05 --out out/sleeper_small
//   build/examples/sleeper --assembly-in out/sleeper/bed-compacted.bin --strain-rate 0.25 --out out/sleeper_slow
//
// Output in OUT: summary.json (flat, SI units), loading.csv (one row per sample: time, sleeper
// displacement, strain, stress, floor stress, broken bonds, kinetic energy, sleeper work,
// particles touching the sleeper, largest sleeper overlap), vtk/settled.vtu (the bed with the
// sleeper in place: lost bonds per particle, lost_two_or_more, stone id), vtk/final.vtu
// (--vtk-every N adds vtk/sleeper.pvd, a snapshot every N steps of the bonded phase);
// --assembly-out PREFIX writes the compacted bed to PREFIX-compacted.bin, which --assembly-in
// reads (the same bed loaded at another rate or sleeper size). --generation inflation
// --compact-bed=false is the seed's own procedure: the inflated bed is converted at once in the
// box it jammed in, with the inflation's preload, without the lid compaction and unloading
// (--assembly-out then writes PREFIX-inflated.bin, which --assembly-in reads with
// --compact-bed=false). Definitions:
// include/bdem/scenes/sleeper.hpp; method and measurements: docs/sleeper.md. No checkpoints yet
// (the oedometer has them): an interrupted run starts again.
#include <bdem/app/aggregate_options.hpp>
#include <bdem/app/cli.hpp>
#include <bdem/app/progress.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/io/system_vtk.hpp>
#include <bdem/scenes/aggregate_vtk.hpp>
#include <bdem/scenes/sleeper.hpp>

#include <chrono>
#include <cstdio>
#include <optional>
#include <random>

namespace {

using bdem::scenes::OedometerSim;
using bdem::scenes::SleeperParams;


int run(int argc, char** argv) {
  SleeperParams p;
  bdem::app::CommonOptions common;
  common.out = "out/sleeper";
  std::string assembly_in, assembly_out, time_step_method = bdem::scenes::to_string(p.bed.stone.rock.time_step_method);
  std::string generation = bdem::scenes::to_string(p.bed.generation);
  bool compact_bed = true;
  bdem::app::Cli cli("sleeper",
                     "A sleeper pressed into a bed of breakable ballast stones at a constant speed (Ergenzinger et al. 2012, "
                     "section 5.2): the oedometer's rigid-stone sedimentation and compaction in a box of length L = ratio x W, "
                     "conversion to the bonded granite, the lid taken away, strain-controlled indentation. All values in SI units.");
  bdem::app::add_common_options(cli, common);
  cli.option("--stones", p.bed.stones, "", "stones in the bed (135: the oedometer's 4.5 stones per side of W in a 1.5 W x W box)",
             std::pair<std::size_t, std::size_t>{1, 100000});
  cli.option("--particles", p.bed.stone.particles, "", "target particles per stone", std::pair<std::size_t, std::size_t>{10, 10000000});
  cli.option("--stone-size", p.bed.stone.stone.size, "m", "equivalent diameter of the base ellipsoid of a stone", std::pair{1e-4, 10.0});
  cli.option("--box-width", p.bed.box_width, "m", "width W of the box (y); 0 = from the stones' volume and --fill-solid-fraction",
             std::pair{0.0, 1e3});
  cli.option("--box-length-ratio", p.bed.box_length_ratio, "", "box length L (x) / W (the seed: 0.495 / 0.33 = 1.5)", std::pair{0.1, 100.0});
  cli.option("--fill-solid-fraction", p.bed.fill_solid_fraction, "", "stone-volume fraction assumed to size the default box",
             std::pair{0.05, 0.9});
  bdem::app::add_inflation_options(cli, p.bed, generation);
  cli.option("--grid-gap", p.bed.grid_gap, "", "grid pitch of the dilute start = (1 + this) x largest stone diameter", std::pair{0.0, 10.0});
  cli.option("--strength-scale", p.bed.strength_scale, "", "factor on the bond tensile and compressive strengths (1 = calibrated granite)",
             std::pair{1e-6, 1e6});
  cli.option("--compaction-stress", p.bed.compaction_stress, "Pa", "vertical stress of the rigid-stone compaction (0.25 MPa)",
             std::pair{1e-3, 1e10});
  cli.option("--compact-bed", compact_bed,
             "compact the rigid bed under a lid at --compaction-stress and unload it before the conversion; false (with --generation "
             "inflation only): the seed's procedure, the inflated bed converted at once in the box it jammed in, with the inflation's "
             "preload");
  cli.option("--unload-fraction", p.bed.unload_fraction, "", "the rigid bed is unloaded to this x the compaction stress before the "
             "conversion (the lid is taken away after it)", std::pair{1e-9, 1.0});
  cli.option("--compaction-max-time", p.bed.compaction_max_time, "s", "longest soft compaction and unloading; 0 = auto",
             std::pair{0.0, 1e3});
  cli.option("--sleeper-length-ratio", p.sleeper_length_ratio, "", "sleeper length (x) / L (the seed: 0.2 / 0.495)", std::pair{1e-6, 0.999999});
  cli.option("--sleeper-thickness-ratio", p.sleeper_thickness_ratio, "", "sleeper height / bed height h0", std::pair{1e-3, 10.0});
  cli.option("--wall-stiffness-factor", p.wall_stiffness_factor, "", "walls and sleeper: contact stiffness / mean bond stiffness "
             "(the seed's sleeper test: 0.01)", std::pair{1e-6, 1e6});
  cli.option("--strain-rate", p.strain_rate, "1/s", "sleeper speed / h0", std::pair{1e-9, 1e4});
  cli.option("--max-strain", p.max_strain, "", "stop at this strain = sleeper displacement / h0 (the seed: 0.15)", std::pair{1e-6, 0.9});
  cli.option("--settle-time", p.settle_time, "s", "longest settling of the converted bed with a free top", std::pair{0.0, 1e3});
  cli.option("--settle-damping-rate", p.settle_damping_rate, "1/s", "absolute damping of the settling", std::pair{0.0, 1e9});
  cli.option("--loading-damping-rate", p.loading_damping_rate, "1/s", "absolute damping during the indentation", std::pair{0.0, 1e9});
  cli.option("--dt-fraction", p.bed.stone.rock.dt_fraction, "", "time step of the bonded phase / the stable step of --time-step-method",
             std::pair{1e-6, 1.0});
  cli.choice("--time-step-method", time_step_method, {"guard", "spectral"}, "stable step of the bonded phase");
  cli.option("--sample-every", p.sample_every, "steps", "steps between samples (CSV rows)", std::pair<std::size_t, std::size_t>{1, 1000000000});
  cli.option("--assembly-out", assembly_out, "", "write the compacted bed to PREFIX-compacted.bin (with --compact-bed=false the inflated "
             "bed to PREFIX-inflated.bin)");
  cli.option("--assembly-in", assembly_in, "", "start from a compacted bed written by --assembly-out (sleeper or oedometer; the stone and "
             "box parameters are those of the file); with --compact-bed=false an inflated bed (PREFIX-inflated.bin)");
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  p.bed.stone.rock.time_step_method = bdem::scenes::time_step_method_from_string(time_step_method);
  p.bed.generation = bdem::app::aggregate_method_from_string(generation);
  p.validate();
  if (!compact_bed && p.bed.generation != bdem::scenes::AggregateMethod::inflation && assembly_in.empty())
    throw bdem::InvalidParameter("invalid parameter '--compact-bed': false needs --generation inflation (a sedimented bed has no top "
                                 "wall that held it; it is compacted under the lid)");
  if (!assembly_in.empty() && !std::filesystem::is_regular_file(assembly_in))
    throw bdem::InvalidParameter("invalid parameter '--assembly-in': no file '" + assembly_in + "' (write one with --assembly-out PREFIX)");

  const std::filesystem::path dir = common.out;
  bdem::io::ensure_output_directory(dir);
  bdem::io::ensure_output_directory(dir / "vtk");
  bdem::set_threads(common.threads);
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto say = [&](const char* fmt, auto... args) {
    if (!common.quiet) std::fprintf(stderr, fmt, args...);
  };

  // ---- the bed ----
  bdem::scenes::OedometerAssembly a;
  bdem::scenes::RigidPhaseResult sed;
  bdem::scenes::InflationResult infl;
  bdem::scenes::CompactionResult comps;
  if (!assembly_in.empty()) {
    auto loaded = bdem::scenes::load_oedometer_assembly(assembly_in);
    const char* expected = compact_bed ? "compacted" : "inflated";
    if (loaded.second != expected)
      throw bdem::InvalidParameter("invalid parameter '--assembly-in': stage '" + loaded.second + "' (expected " + expected +
                                   (compact_bed ? "; an inflated bed needs --compact-bed=false)" : " with --compact-bed=false)"));
    a = std::move(loaded.first);
    p.bed.stones = a.stone_volume.size();
    for (const std::string& d : bdem::scenes::apply_oedometer_recipe(a, p.bed)) say("sleeper: stones of the bed: %s\n", d.c_str());
    say("sleeper: %s bed from %s: %zu stones, %zu particles, box %.4g x %.4g m, height %.4g m\n", expected, assembly_in.c_str(), p.bed.stones,
        a.system.size(), a.box_length(), a.width, a.lid);
  } else {
    const auto stones = bdem::scenes::make_oedometer_stones(p.bed, common.seed, common.threads);
    a.stone_wall_seconds = since();
    std::mt19937_64 rng(common.seed);
    const double t_stones = since();
    a = bdem::scenes::assemble_oedometer(p.bed, stones, rng);
    a.stone_wall_seconds = t_stones;
    say("sleeper: %zu stones of %zu-%zu particles (mean %.1f), %zu particles, %zu bonds, box %.4g x %.4g m, %.1f s\n", p.bed.stones,
        a.stone_particles_min, a.stone_particles_max, a.stone_particles_mean, a.system.size(), a.bonds.size(), a.box_length(), a.width,
        t_stones);
    if (p.bed.generation == bdem::scenes::AggregateMethod::inflation) {
      infl = bdem::scenes::inflate_oedometer(p.bed, a, common.seed, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
        if (r.steps % (50 * p.bed.rest_check_every) == 0) say("  inflation: t %.4g s, KE %.3g J\n", r.time, r.kinetic_energy);
      });
      say("inflation: %s after %zu steps (t = %.4g s, growth x %.4g), box %.4g x %.4g x %.4g m, solid fraction %.4f -> %.4f, wall "
          "stress %.4g kPa, %.1f s\n", infl.jammed ? "jammed" : "NOT jammed", infl.growth_steps, infl.growth_time, infl.growth_factor,
          a.box_length(), a.width, a.lid, infl.start_solid_fraction, infl.phase.packing.solid_fraction, infl.wall_stress / 1e3,
          infl.phase.wall_seconds);
    } else {
      sed = bdem::scenes::sediment_oedometer(p.bed, a, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
        if (r.steps % (50 * p.bed.rest_check_every) == 0) say("  sedimentation: t %.4g s, KE %.3g J\n", r.time, r.kinetic_energy);
      });
      say("sedimentation: %s after %zu steps (t = %.4g s), height %.4g m, %.1f s\n", sed.at_rest ? "at rest" : "NOT at rest", sed.steps,
          sed.time, sed.packing.height, sed.wall_seconds);
    }
    if (compact_bed) {
      comps = bdem::scenes::compact_oedometer(p.bed, a, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
        if (r.steps % (50 * p.bed.rest_check_every) == 0)
          say("  compaction: t %.4g s, lid stress %.4g MPa, KE %.3g J\n", r.time, r.lid_stress / 1e6, r.kinetic_energy);
      });
      say("compaction: %s, height %.4g m, solid fraction %.4f, %.2f stones per side, coordination %.2f, %.1f s\n",
          comps.stiff.at_rest ? "at rest" : "NOT at rest", comps.stiff.packing.height, comps.soft_packing.solid_fraction,
          comps.soft_packing.stones_per_side, comps.soft_packing.coordination, since());
      if (!assembly_out.empty()) bdem::scenes::save_oedometer_assembly(assembly_out + "-compacted.bin", a, "compacted");
    } else {
      // the seed's procedure: converted at once in the box the stones jammed in (a.lid = its top)
      say("the inflated bed is converted at once (no compaction), height %.4g m\n", a.lid);
      if (!assembly_out.empty()) bdem::scenes::save_oedometer_assembly(assembly_out + "-inflated.bin", a, "inflated");
    }
  }
  const double t_bed = since();

  // ---- the bonded phase ----
  bdem::io::CsvWriter csv(dir / "loading.csv", {"time_s", "displacement_m", "strain", "stress_pa", "floor_stress_pa", "broken_bonds",
                                                "broken_bonds_total", "kinetic_energy_j", "sleeper_work_j", "sleeper_touching",
                                                "max_sleeper_overlap_over_radius"});
  std::optional<bdem::app::Progress> progress;
  std::optional<bdem::io::VtkSeries> vtk;
  if (common.vtk_every > 0) vtk.emplace(dir / "vtk", "sleeper");
  long long loading_calls = 0, calls = 0;
  bdem::scenes::SleeperCallbacks cb;
  cb.on_sample = [&](const bdem::scenes::SleeperSample& s) {
    csv.row(s.time, s.displacement, s.strain, s.stress, s.floor_stress, double(s.broken), double(s.broken_total), s.kinetic_energy, s.work,
            double(s.touching), s.max_overlap);
  };
  cb.on_settled = [&](const OedometerSim& sim) {
    bdem::io::write_vtu(dir / "vtk" / "settled.vtu", bdem::scenes::aggregate_vtk(sim, a));
    say("settled: %zu bonds broken, dt %.3g s; sleeper at %.4g m, pressed in at %.4g m/s to %.3g %% strain\n", sim.break_log().size(),
        double(sim.time_step()), double(sim.walls()[sim.walls().find("sleeper")].point.z()) - 0.5 * p.sleeper_thickness_ratio * a.lid,
        p.strain_rate * a.lid, 100 * p.max_strain);
  };
  cb.on_step = [&](const OedometerSim& sim, bool loading) {
    if (vtk && calls % common.vtk_every == 0) vtk->write(sim.time(), bdem::scenes::aggregate_vtk(sim, a));
    ++calls;
    if (!loading || common.quiet) return;
    if (!progress) progress.emplace(static_cast<long long>(p.max_strain / p.strain_rate / double(sim.time_step())) + 1, common.quiet);
    progress->update(loading_calls++, sim.time());
  };
  cb.on_end = [&](const OedometerSim& sim) { bdem::io::write_vtu(dir / "vtk" / "final.vtu", bdem::scenes::aggregate_vtk(sim, a)); };
  const bdem::scenes::SleeperResult res = bdem::scenes::run_sleeper(p, a, cb);
  if (progress) progress->finish();
  csv.close();

  bdem::io::JsonSummary js;
  js.set("scene", "sleeper");
  js.set("version", bdem::version_string);
  js.set("seed", static_cast<long long>(common.seed));
  js.set("assembly_in", assembly_in);
  js.set("stones", static_cast<long long>(p.bed.stones));
  js.set("target_particles_per_stone", static_cast<long long>(p.bed.stone.particles));
  js.set("stone_particles_mean", a.stone_particles_mean);
  js.set("mean_stone_equivalent_diameter_m", a.mean_stone_diameter);
  js.set("particles", static_cast<long long>(a.system.size()));
  js.set("bonds", static_cast<long long>(a.bonds.size()));
  js.set("breakable_bonds", static_cast<long long>(res.breakable_bonds));
  js.set("box_length_m", a.box_length());
  js.set("box_width_m", a.width);
  js.set("mean_radius_m", a.mean_radius);
  js.set("generation_method", std::string(bdem::scenes::to_string(a.generation)));
  js.set("bed_height_m", res.h0);
  js.set("top_after_settling_m", res.top_after_settling);
  if (assembly_in.empty()) {
    bdem::app::add_rigid_phase_summary(js, "sediment_", sed);
    bdem::app::add_inflation_summary(js, infl);  // zeros when the bed was sedimented
    js.set("compaction_at_rest", comps.stiff.at_rest);
    // the packing the bonded phase starts from: at the compaction stress, or as inflated
    const auto& packing = compact_bed ? comps.soft_packing : infl.phase.packing;
    js.set("solid_fraction", packing.solid_fraction);
    js.set("stones_per_side", packing.stones_per_side);
    js.set("coordination", packing.coordination);
  }
  js.set("bed_compacted", compact_bed);
  js.set("bed_wall_seconds", t_bed);
  js.set("sleeper_length_m", res.sleeper_length);
  js.set("sleeper_width_m", res.sleeper_width);
  js.set("sleeper_start_m", res.sleeper_start);
  js.set("sleeper_speed_m_per_s", res.sleeper_speed);
  js.set("contact_stiffness_n_per_m", res.contact_stiffness);
  js.set("wall_stiffness_n_per_m", res.wall_stiffness);
  js.set("settle_steps", static_cast<long long>(res.settle_steps));
  js.set("settled_at_rest", res.settled);
  js.set("broken_in_settling", static_cast<long long>(res.broken_in_settling));
  js.set("max_stress_pa", res.max_stress);
  js.set("strain_at_max_stress", res.strain_at_max_stress);
  js.set("first_peak_found", res.first_peak_found);
  js.set("first_peak_stress_pa", res.first_peak_stress);
  js.set("first_peak_strain", res.first_peak_strain);
  js.set("final_stress_pa", res.final_stress);
  js.set("final_strain", res.samples.back().strain);
  js.set("broken_bonds_loading", static_cast<long long>(res.broken_loading));
  js.set("broken_bonds_total", static_cast<long long>(res.broken_total));
  js.set("compressive_failure_fraction", res.broken_total ? double(res.compressive_total) / double(res.broken_total) : 0.0);
  js.set("breaks_under_sleeper_fraction", res.breaks_under_sleeper_fraction);
  js.set("sleeper_footprint_fraction", res.footprint_fraction);
  js.set("stones_intact_fraction", res.stones_intact_fraction);
  js.set("fragments", static_cast<long long>(res.fragments));
  js.set("fragments_over_10_particles", static_cast<long long>(res.fragments_over_10));
  js.set("largest_fragment_fraction", res.largest_fragment_fraction);
  js.set("kinetic_to_work_max", res.kinetic_to_work_max);
  js.set("max_sleeper_overlap_over_radius", res.max_sleeper_overlap);
  js.set("loading_steps", static_cast<long long>(res.loading_steps));
  js.set("steps", static_cast<long long>(res.settle_steps + res.loading_steps));  // of the bonded phase
  js.set("stopped_by", res.stopped_by);
  js.set("time_step_s", res.time_step);
  js.set("critical_time_step_s", res.critical_time_step);
  js.set("stable_time_step_s", res.stable_time_step);
  js.set("time_step_method", res.time_step_method);
  js.set("settle_wall_seconds", res.settle_wall_seconds);
  js.set("bonded_wall_seconds", res.wall_seconds);
  js.set("param_sleeper_length_ratio", p.sleeper_length_ratio);
  js.set("param_sleeper_thickness_ratio", p.sleeper_thickness_ratio);
  js.set("param_wall_stiffness_factor", p.wall_stiffness_factor);
  js.set("param_strain_rate_per_s", p.strain_rate);
  js.set("param_max_strain", p.max_strain);
  js.set("param_box_length_ratio", p.bed.box_length_ratio);
  js.set("param_strength_scale", a.strength_scale);
  js.set("param_compaction_stress_pa", p.bed.compaction_stress);
  js.set("param_unload_fraction", p.bed.unload_fraction);
  js.set("compaction_lid_stress_pa", comps.stiff.lid_stress);
  js.set("param_dt_fraction", p.bed.stone.rock.dt_fraction);
  js.set("param_peak_drop_fraction", p.peak_drop_fraction);
  js.set("param_peak_smooth_strain", p.peak_smooth_strain);
  js.set("param_peak_min_fraction", p.peak_min_fraction);
  js.set("threads", bdem::max_threads());
  js.set("wall_seconds", since());
  js.write(dir / "summary.json");
  if (!common.quiet)
    std::printf("sleeper: %zu stones, %zu particles, bed %.4g x %.4g x %.4g m; max stress %.4g MPa at %.3g %% strain; first peak %s; "
                "%.4g MPa at the end (%.3g %%); %zu bonds broken (%.3g %% under the sleeper, footprint %.3g %%), %.0f %% of the stones "
                "intact; %.1f s\n",
                p.bed.stones, a.system.size(), a.box_length(), a.width, res.h0, res.max_stress / 1e6, 100 * res.strain_at_max_stress,
                res.first_peak_found ? (std::to_string(res.first_peak_stress / 1e6) + " MPa at " + std::to_string(100 * res.first_peak_strain) +
                                        " %").c_str()
                                     : "none",
                res.final_stress / 1e6, 100 * res.samples.back().strain, res.broken_total, 100 * res.breaks_under_sleeper_fraction,
                100 * res.footprint_fraction, 100 * res.stones_intact_fraction, since());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("sleeper", [&] { return run(argc, argv); });
}
