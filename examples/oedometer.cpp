// oedometer: oedometric compression of a small aggregate of breakable ballast stones (seed
// section 5.1, Figs. 7-8). Stones of the bonded granite are sedimented as rigid bodies into a box
// of frictionless planes (or, with --generation inflation, grown from a dilute cubic grid until
// they jam), compacted at 0.25 MPa, turned into the bonded solid again and loaded by
// a stress-controlled lid up to 10 MPa.
//
//   build/examples/oedometer                                   the seed's size: 90 stones x ~175 particles
//   build/examples/oedometer --stones 8 --particles 40 --max-stress 2e6 --stress-rate 2e9 --out out/oedo_small
//
// Output in OUT: summary.json (flat, SI units), loading.csv (one row per sample: time, target and
// measured stress, strain, broken bonds, ...), fragments.csv (fragments at the end, by size),
// stones.csv (bonds and broken bonds per stone), vtk/aggregate_converted.vtu (after the
// conversion), vtk/collapse_onset.vtu (at the collapse onset, if detected: lost bonds per
// particle, lost_two_or_more, stone id), vtk/final.vtu, each with the box and lid as polygons in
// vtk/walls_converted.vtu, walls_collapse_onset.vtu, walls_final.vtu (io/wall_vtk.hpp: force
// and velocity per wall); --vtk-every N adds vtk/oedometer.pvd and vtk/walls.pvd.
// Definitions: include/bdem/scenes/oedometer.hpp; method and measurements: docs/oedometer.md.
//
// Checkpoints (docs/checkpoint.md). Bonded phase (conversion, reload and hold at the compaction
// stress, loading): --checkpoint-every N writes OUT/checkpoint-STEP.bin every N steps of that
// phase (STEP counts its steps), SIGINT or SIGTERM writes one and stops (exit status 128 +
// signal). Rigid phases (sedimentation, compaction): a signal stops the program at the next
// rest check with OUT/checkpoint-STAGE.bin, the aggregate as the phase found it (STAGE =
// assembled, sedimented or inflated; the phase is done again on restart); with --checkpoint-every these
// are also written when each phase starts (and checkpoint-compacted.bin when the bonded phase
// starts). While the stones are made a signal stops the program at once, without a checkpoint.
//   build/examples/oedometer --restart out/oedometer/checkpoint-20000.bin
// continues the run to the end of its original command, in the checkpoint's folder unless --out
// is given; its loading.csv, fragments.csv, stones.csv, VTK output and summary (timings aside)
// equal those of the uninterrupted run.
//   build/examples/oedometer --restart out/oedometer/checkpoint-900000.bin --out half --stress-rate 1e8
// branches a run before its loading starts (a checkpoint of a generation phase or of the
// relaxation at the compaction stress) into one with other loading parameters (--stress-rate,
// --max-stress, --hold-time-ratio): the same aggregate and relaxation, another loading; the
// branch's saved command line carries the new values. Refused for a checkpoint taken during
// the loading.
#include <bdem/app/aggregate_options.hpp>
#include <bdem/app/checkpointing.hpp>
#include <bdem/app/cli.hpp>
#include <bdem/app/progress.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/io/system_vtk.hpp>
#include <bdem/io/wall_vtk.hpp>
#include <bdem/scenes/aggregate_vtk.hpp>
#include <bdem/scenes/oedometer.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace {

using bdem::scenes::OedometerParams;
using bdem::scenes::OedometerSim;
using bdem::scenes::BondedFrictionSim;



/// Every flag of the program.
struct Options {
  OedometerParams p;
  bdem::app::CommonOptions common;
  std::string assembly_in, assembly_out;
  std::string time_step_method = bdem::scenes::to_string(OedometerParams{}.stone.rock.time_step_method);  ///< of the bonded phase
  std::string generation = bdem::scenes::to_string(OedometerParams{}.generation);  ///< --generation
  bdem::app::CheckpointOptions ck;
  bool strength_scale_given = false;  ///< --strength-scale was on the command line (with --assembly-in: rescale the file's bonds)
};

const char* const description =
    "Oedometric compression of an aggregate of breakable ballast stones (Ergenzinger et al. 2012, section 5.1): "
    "rigid-stone sedimentation and compaction at a constant vertical stress, conversion to the bonded granite, "
    "stress-controlled loading. All values in SI units.";

void define_options(bdem::app::Cli& cli, Options& o) {
  bdem::app::add_common_options(cli, o.common);
  cli.option("--stones", o.p.stones, "", "stones in the aggregate (the seed: 90)", std::pair<std::size_t, std::size_t>{1, 100000});
  cli.option("--particles", o.p.stone.particles, "", "target particles per stone (the seed: about 175)",
             std::pair<std::size_t, std::size_t>{10, 10000000});
  cli.option("--stones-per-packing", o.p.stones_per_packing, "",
             "stones cut from disjoint regions of one radius-expansion packing (the seed: stones extracted from a large packing); "
             "1 = a packing per stone; the stones depend on it and the seed, not on --threads",
             std::pair<std::size_t, std::size_t>{1, 1000});
  cli.option("--stone-size", o.p.stone.stone.size, "m", "equivalent diameter of the base ellipsoid of a stone", std::pair{1e-4, 10.0});
  cli.option("--box-width", o.p.box_width, "m", "width W of the square box; 0 = cbrt(stones x mean stone volume / fill fraction)",
             std::pair{0.0, 1e3});
  cli.option("--fill-solid-fraction", o.p.fill_solid_fraction, "", "stone-volume fraction assumed to size the default box",
             std::pair{0.05, 0.9});
  bdem::app::add_inflation_options(cli, o.p, o.generation);
  cli.option("--bond-gap", o.p.stone.rock.bond_gap, "", "stones: also bond pairs with centre distance < (1 + this) (r_i + r_j)",
             std::pair{0.0, 1.0});
  cli.option("--rigidify", o.p.stone.rigidify, "stones: add stress-free bonds across the smallest gaps until no stone has a zero-stiffness "
             "deformation mode (generate/rigidity.hpp)");
  cli.option("--rigidity-max-gap", o.p.stone.rigidity_max_gap, "", "stones: largest gap of an added bond, x (r_i + r_j)", std::pair{0.0, 10.0});
  cli.option("--strength-scale", o.p.strength_scale, "", "factor on the bond tensile and compressive strengths (1 = calibrated granite)",
             std::pair{1e-6, 1e6});
  cli.option("--friction", o.p.bonded_friction, "",
             "beyond the seed: Coulomb coefficient between the unbonded and broken pairs of the bonded phase, whose spheres then do not "
             "spin (docs/friction.md, \"Bonded stones with friction\"); the walls: --wall-friction; the rigid phases stay frictionless; 0 = none", std::pair{0.0, 10.0});
  cli.option("--tangential-stiffness-ratio", o.p.bonded_tangential_stiffness_ratio, "",
             "with --friction > 0: tangential / normal contact stiffness (also of --wall-friction)", std::pair{1e-6, 1.0});
  cli.option("--wall-friction", o.p.wall_friction, "",
             "beyond the seed: Coulomb coefficient at the six walls in the bonded phase (the seed's are frictionless), on spheres that "
             "do not spin (docs/friction.md, \"Friction at the walls\"); the rigid phases' walls stay frictionless; 0 = none",
             std::pair{0.0, 10.0});
  cli.option("--compaction-stress", o.p.compaction_stress, "Pa", "vertical stress of the rigid-stone compaction (the seed: 0.25 MPa)",
             std::pair{1e-3, 1e10});
  cli.option("--max-stress", o.p.max_stress, "Pa", "largest target stress of the loading (the seed: 10 MPa)", std::pair{1e-3, 1e11});
  cli.option("--stress-rate", o.p.stress_rate, "Pa/s", "rate of the target stress during loading", std::pair{1e-3, 1e15});
  cli.option("--hold-time-ratio", o.p.hold_time_ratio, "", "hold at the largest stress for this x the ramp duration", std::pair{0.0, 100.0});
  cli.option("--max-strain", o.p.max_strain, "", "stop at this vertical strain", std::pair{1e-6, 0.9});
  cli.option("--dt-fraction", o.p.stone.rock.dt_fraction, "", "time step of the bonded phase / the stable step of --time-step-method",
             std::pair{1e-6, 1.0});
  cli.choice("--time-step-method", o.time_step_method, {"guard", "spectral"},
             "stable step of the bonded phase: guard (Simulator::critical_time_step) or spectral (Lanczos estimate "
             "with an allowance for later contacts, docs/speed-vs-error.md)");
  cli.option("--rigid-dt-fraction", o.p.rigid_dt_fraction, "", "time step / rigid-body bound during generation", std::pair{1e-6, 1.0});
  cli.option("--rigid-body-bound", o.p.rigid_body_bound, "sedimentation: time step from the per-body bound over the contacts within reach "
             "(RigidClusters::body_time_step); false: the Gershgorin bound with at least 30 sphere and 15 wall contacts per stone");
  cli.option("--rigid-body-bound-compaction", o.p.rigid_body_bound_compaction, "the same for the compaction stages");
  cli.option("--compaction-piston-implicit", o.p.compaction_piston_implicit, "compaction stages: the lid piston takes its contact force "
             "implicitly and keeps its physical mass; false: its mass is raised with the time step (as in the bonded phase)");
  cli.option("--rigid-skip-internal-pairs", o.p.rigid_skip_internal_pairs, "rigid phases: leave the sphere pairs inside one stone out of the "
             "neighbor lists (their forces cancel); false: plain half lists");
  cli.option("--grid-gap", o.p.grid_gap, "", "grid pitch of the dilute start = (1 + this) x largest stone diameter", std::pair{0.0, 10.0});
  cli.option("--grid-layer-pitch", o.p.grid_layer_pitch, "dilute start: each layer's pitch from the largest of its own stones "
             "(false: one pitch from the largest stone of all, the layout of the runs before 2026-12-22, fifth session)");
  cli.option("--sediment-damping-rate", o.p.sediment_damping_rate, "1/s", "absolute damping of the sedimentation", std::pair{1e-6, 1e6});
  cli.option("--sediment-overlap", o.p.sediment_overlap, "", "sedimentation contact stiffness k_s = M g / (this x r_mean), M the mass of all stones",
             std::pair{1e-6, 0.5});
  cli.option("--sediment-max-time", o.p.sediment_max_time, "s",
             "longest sedimentation; 0 = auto, max(5 s, sediment-time-factor x sediment-damping-rate x H_box / g), the box height "
             "H_box fallen at the damped terminal speed",
             std::pair{0.0, 1e3});
  cli.option("--sediment-time-factor", o.p.sediment_time_factor, "", "auto sediment-max-time in units of sediment-damping-rate x H_box / g",
             std::pair{1e-6, 1e3});
  cli.option("--compaction-damping-rate", o.p.compaction_damping_rate, "1/s", "absolute damping of the compaction", std::pair{0.0, 1e9});
  cli.option("--compaction-max-time", o.p.compaction_max_time, "s", "longest soft compaction and unloading; 0 = auto, "
             "max(0.05 s, ramp + compaction-time-factor x eta M H_0 / (sigma_c W^2))", std::pair{0.0, 1e3});
  cli.option("--compaction-time-factor", o.p.compaction_time_factor, "", "auto compaction-max-time in units of eta M H_0 / (sigma_c W^2)",
             std::pair{1e-6, 1e3});
  cli.option("--rattler-load-fraction", o.p.rattler_load_fraction, "", "compaction rest test: a touching stone whose contact forces sum to "
             "less than this x the stage's stress x d_mean^2 is a rattler and need only be slower than g / eta; 0 = none", std::pair{0.0, 1.0});
  cli.option("--relax-time", o.p.relax_time, "s", "damped relaxation at the compaction stress after the conversion", std::pair{0.0, 1e3});
  cli.option("--relax-damping-rate", o.p.relax_damping_rate, "1/s", "absolute damping of that relaxation", std::pair{0.0, 1e9});
  cli.option("--loading-damping-rate", o.p.loading_damping_rate, "1/s", "absolute damping during loading", std::pair{0.0, 1e9});
  cli.option("--collapse-break-rate", o.p.collapse_break_rate, "1/MPa",
             "collapse onset: share of the bonds broken per MPa of target stress above this", std::pair{1e-9, 1e6});
  cli.option("--runaway-broken-fraction", o.p.runaway_broken_fraction, "",
             "runaway of the collapse: the first sample with this share of the breakable bonds broken since the start of loading",
             std::pair{1e-9, 1.0});
  cli.option("--yield-factor", o.p.yield_factor, "", "yield: compliance above this x the mean of the linear range", std::pair{1.000001, 1e6});
  cli.option("--yield-window", o.p.yield_window, "levels",
             "yield: a strict majority of this many resampled intervals from the yield level on, or their secant compliance, "
             "must exceed the threshold too (a slip is not the yield); 1 = the level alone",
             std::pair{1, 100000});
  cli.option("--linear-auto", o.p.linear_auto, "yield: the linear range is the stiffest window of the curve of the width of "
             "[2 x compaction stress, linear-to-fraction x max stress] (false: that fixed range)");
  cli.option("--linear-to-fraction", o.p.linear_to_fraction, "", "the linear range ends at this x max stress", std::pair{1e-6, 1.0});
  cli.option("--piston-mass-ratio", o.p.piston_mass_ratio, "", "lid piston mass / mass of a monolayer of mean particles over the lid",
             std::pair{1e-6, 1e6});
  cli.option("--piston-filter-time", o.p.piston_filter_time, "s",
             "loading: the lid damper acts on the lid velocity minus its running mean over this time; 0 = on the velocity",
             std::pair{0.0, 1e3});
  cli.option("--max-wall-speed", o.p.max_wall_speed, "m/s", "loading: lid speed limit; 0 = none", std::pair{0.0, 1e4});
  cli.option("--wait-lag-fraction", o.p.wait_lag_fraction, "",
             "loading: the target ramp waits while the lid stress is below (1 - this) x the target; 0 = never",
             std::pair{0.0, 0.999999});
  cli.option("--lid-overshoot-fraction", o.p.lid_overshoot_fraction, "",
             "loading: lid speed limited so that its landing on the contacts it rested on exceeds the target by at most this "
             "fraction (StressPiston's overshoot bound); 0 = none",
             std::pair{0.0, 1e3});
  cli.option("--stress-filter-time", o.p.stress_filter_time, "s",
             "time constant of the filtered lid stress (a load cell's low-pass; CSV stress_filtered_pa); 0 = instantaneous",
             std::pair{0.0, 1e3});
  cli.option("--piston-damping-ratio", o.p.piston_damping_ratio, "", "lid piston damper / critical on its contact springs",
             std::pair{0.0, 1e3});
  cli.option("--stiff-compaction-max-time", o.p.stiff_compaction_max_time, "s", "longest stiffening stage of the compaction",
             std::pair{1e-9, 1e3});
  cli.option("--stiffening-damping-rate", o.p.stiffening_damping_rate, "1/s", "absolute damping of the stiffening stages",
             std::pair{0.0, 1e9});
  cli.option("--sample-every", o.p.sample_every, "steps", "steps between samples (CSV rows)",
             std::pair<std::size_t, std::size_t>{1, 1000000000});
  cli.option("--assembly-out", o.assembly_out, "", "write the aggregate after sedimentation (or inflation) and after compaction to "
             "PREFIX-sedimented.bin (PREFIX-inflated.bin) and PREFIX-compacted.bin");
  cli.option("--assembly-in", o.assembly_in, "", "start from an aggregate written by --assembly-out (skips the phases it has done; "
             "the stone and box parameters are those of the file; --strength-scale, if given, rescales its bond strengths)");
  bdem::app::add_checkpoint_options(cli, o.ck);
}

/// Layout version of the program's own checkpoint sections (raise it when one changes).
constexpr std::uint32_t oedometer_sections_version = 1;

/// Everything else a restart needs (section "oedometer/run"): the original command line (the
/// parameters are parsed from it again), the checkpoint interval in force, the wall time.
struct RunState {
  std::string version = bdem::version_string;  ///< of the build that wrote the checkpoint
  std::uint32_t sections_version = oedometer_sections_version;
  std::vector<std::string> args;   ///< argv[1..] of the original command
  /// "--flag=value" of every option the original command left at its default (Cli::unset_values),
  /// so a build with other defaults restarts the same run; empty in older checkpoints
  std::vector<std::string> resolved;
  long long checkpoint_every = 0;
  double wall_before = 0;          ///< s of wall-clock time spent before this process (generation included)

  void write(bdem::io::StateWriter& w) const {
    w.put(version); w.put(sections_version); w.put(args); w.put(checkpoint_every); w.put(wall_before); w.put(resolved);
  }
  void read(bdem::io::StateReader& r) {
    r.get(version); r.get(sections_version);
    if (version != bdem::version_string || sections_version != oedometer_sections_version)
      throw bdem::io::CheckpointError("written by oedometer of bdem " + version + " (sections version " +
                                      std::to_string(sections_version) + "); this is bdem " + bdem::version_string +
                                      " (sections version " + std::to_string(oedometer_sections_version) +
                                      "): a checkpoint is only read by the build that wrote it");
    r.get(args); r.get(checkpoint_every); r.get(wall_before);
    resolved.clear();
    if (r.remaining() > 0) r.get(resolved);  // absent in checkpoints written before 2026-12-22
    r.expect_end();
  }
};

/// The results of the generation phases (section "oedometer/generation"), for the summary.
using Generation = bdem::app::AggregateGeneration;

/// The program's own output state (section "oedometer/output"): the step counter of the VTK
/// series and progress line, the VTK snapshot times so far, whether the collapse snapshot was
/// written. The rows of loading.csv are the run's samples.
struct OutputState {
  long long step = 0;             ///< on_step calls so far
  std::vector<double> vtk_times;  ///< s
  bool collapse_written = false;

  void write(bdem::io::StateWriter& w) const {
    w.put(step); w.put(vtk_times); w.put(collapse_written);
  }
  void read(bdem::io::StateReader& r) {
    r.get(step); r.get(vtk_times); r.get(collapse_written);
    r.expect_end();
  }
};

/// Fingerprint of the checkpoints written between two generation phases (no Simulator).
constexpr const char* generation_fingerprint = "bdem/oedometer_generation";

/// A run read back from a checkpoint: of the bonded phase (a Simulator and the run's state), or
/// written between two generation phases (`stage`: the aggregate is "assembled", "sedimented", "inflated"
/// or "compacted"; the next phase starts from its beginning).
struct Resumed {
  bool bonded = true;
  std::string stage;                         ///< of the aggregate
  std::optional<OedometerSim> sim;           ///< bonded, frictionless (the seed)
  std::optional<BondedFrictionSim> fsim;     ///< bonded, with --friction
  bdem::scenes::OedometerLoadState state;
  bdem::scenes::OedometerAssembly assembly;  ///< bonded: the compacted aggregate the bonded phase started from
  Generation generation;
  OutputState output;
  /// Steps of the bonded phase's Simulator.
  [[nodiscard]] std::size_t steps() const { return sim ? sim->steps() : fsim ? fsim->steps() : 0; }
};

/// Options that a restart may change while the loading has not started (used only when the
/// ramp begins, see OedometerLoadRun).
const std::vector<std::string> loading_options{"--stress-rate", "--max-stress", "--hold-time-ratio"};

/// The text of option `flag` as last given on the command line ("--flag=value" or "--flag value").
std::optional<std::string> raw_option(int argc, char** argv, const std::string& flag) {
  std::optional<std::string> v;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == flag && k + 1 < argc) v = argv[++k];
    else if (a.rfind(flag + "=", 0) == 0) v = a.substr(flag.size() + 1);
  }
  return v;
}

/// `args` with every occurrence of option `flag` (and its value) replaced by "--flag=value" at the end.
void replace_option(std::vector<std::string>& args, const std::string& flag, const std::string& value) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < args.size(); ++k) {
    if (args[k] == flag) {
      ++k;  // its value
      continue;
    }
    if (args[k].rfind(flag + "=", 0) == 0) continue;
    out.push_back(args[k]);
  }
  out.push_back(flag + "=" + value);
  args = std::move(out);
}

/// Parses a saved command line into `o` (as the original run did) and checks it.
void parse_saved(const std::vector<std::string>& args, const std::vector<std::string>& resolved, Options& o) {
  bdem::app::Cli cli("oedometer", description);
  define_options(cli, o);
  bdem::app::parse_saved_command(cli, args, resolved);
  o.strength_scale_given = cli.was_set("--strength-scale");
  o.p.validate();
}

/// Reads a checkpoint of this program; throws bdem::Error (CheckpointError) with the reason.
Resumed read_checkpoint(const std::string& file, RunState& rs) {
  Resumed rd;
  bdem::io::CheckpointSections extra;
  {
    // a checkpoint between two generation phases (OUT/checkpoint-STAGE.bin)
    std::optional<bdem::io::CheckpointFile> f;
    try {
      f = bdem::io::read_checkpoint_file(file, sizeof(double), generation_fingerprint);
    } catch (const bdem::Error&) {
    }
    if (f) {
      auto r = f->sections.reader("oedometer/run");
      rs.read(r);
      auto ra = f->sections.reader("oedometer/assembly");
      bdem::scenes::read_oedometer_assembly(ra, rd.assembly, rd.stage, "checkpoint '" + file + "'");
      auto rg = f->sections.reader("oedometer/generation");
      rd.generation.read(rg);
      if (rd.stage != "assembled" && rd.stage != "sedimented" && rd.stage != "inflated" && rd.stage != "compacted")
        throw bdem::io::CheckpointError("checkpoint '" + file + "' holds an aggregate of unknown stage '" + rd.stage + "'");
      rd.bonded = false;
      return rd;
    }
  }
  // the bonded phase: frictionless (OedometerSim) or with --friction (BondedFrictionSim), told
  // apart by the Simulator's fingerprint
  std::optional<std::string> fingerprint;
  try {
    fingerprint = bdem::io::read_checkpoint_file(file, 0, "").fingerprint;
  } catch (const bdem::Error&) {
  }
  const bool frictional = fingerprint && *fingerprint == bdem::io::checkpoint_fingerprint<BondedFrictionSim>();
  try {
    if (frictional) {
      rd.fsim.emplace(bdem::System<double>{}, BondedFrictionSim::Parts{.neighbor = bdem::HalfVerletList<double>(1.0),
                                                                            .contact = {1.0, 1.0, 0.0}});
      extra = bdem::io::load_checkpoint(file, *rd.fsim);
    } else {
      rd.sim.emplace(bdem::System<double>{}, OedometerSim::Parts{.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
      extra = bdem::io::load_checkpoint(file, *rd.sim);
    }
  } catch (const bdem::io::CheckpointError&) {
    // a file of --assembly-out is the likely mistake: say so
    if (fingerprint && *fingerprint == "bdem/oedometer_assembly")
      throw bdem::io::CheckpointError("'" + file + "' is an aggregate written by --assembly-out, not a checkpoint; start a new "
                                      "run from it with --assembly-in " + file);
    if (fingerprint && *fingerprint != bdem::io::checkpoint_fingerprint<OedometerSim>() && !frictional)
      throw bdem::io::CheckpointError("checkpoint '" + file + "' is not a checkpoint of oedometer: it holds a simulation of another "
                                      "configuration (file: '" + *fingerprint + "'; oedometer: '" +
                                      bdem::io::checkpoint_fingerprint<OedometerSim>() + "' or, with --friction, '" +
                                      bdem::io::checkpoint_fingerprint<BondedFrictionSim>() + "')");
    throw;
  }
  if (!extra.has("oedometer/run")) {
    // the bonded oedometer has the Simulator of stone_crushing: name the program that wrote it
    std::string other;
    for (const auto& [name, bytes] : extra.all())
      if (name.size() > 4 && name.substr(name.size() - 4) == "/run") other = name.substr(0, name.size() - 4);
    throw bdem::io::CheckpointError("checkpoint '" + file + "' is not a checkpoint of oedometer" +
                                    (other.empty() ? std::string(" (it has no section 'oedometer/run')")
                                                   : " but of " + other));
  }
  auto r = extra.reader("oedometer/run");
  rs.read(r);
  auto ra = extra.reader("oedometer/assembly");
  bdem::scenes::read_oedometer_assembly(ra, rd.assembly, rd.stage, "checkpoint '" + file + "'");
  auto rg = extra.reader("oedometer/generation");
  rd.generation.read(rg);
  auto rt = extra.reader("oedometer/test");
  rd.state.read(rt);
  auto ro = extra.reader("oedometer/output");
  rd.output.read(ro);
  const std::size_t sim_particles = rd.sim ? rd.sim->system().size() : rd.fsim->system().size();
  if (sim_particles != rd.assembly.system.size() || rd.state.phase == bdem::scenes::OedometerLoadState::Phase::finished)
    throw bdem::io::CheckpointError("checkpoint '" + file + "' is inconsistent (particle counts or phase)");
  return rd;
}

/// A signal during the generation phases (not checkpointed).
struct GenerationInterrupted {
  const char* phase;
};

int run(int argc, char** argv) {
  Options o;
  o.common.out = "out/oedometer";
  bdem::app::Cli cli("oedometer", description);
  define_options(cli, o);
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  o.strength_scale_given = cli.was_set("--strength-scale");

  RunState rs;
  std::optional<Resumed> resumed;
  const bool restarting = o.ck.restarting();
  if (restarting) {
    // Everything comes from the checkpoint; nothing is written before it was read successfully.
    bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet", "--checkpoint-every", "--stress-rate", "--max-stress",
                                         "--hold-time-ratio"});
    Options saved;
    saved.common.out = "out/oedometer";
    try {
      resumed.emplace(read_checkpoint(o.ck.restart, rs));
    } catch (const bdem::Error& e) {
      throw bdem::app::CliError(std::string("--restart: ") + e.what());
    }
    std::string changed;
    for (const std::string& flag : loading_options) {
      if (!cli.was_set(flag)) continue;
      changed += (changed.empty() ? "" : ", ") + flag;
      if (const auto v = raw_option(argc, argv, flag)) replace_option(rs.args, flag, *v);
    }
    if (!changed.empty() && resumed->bonded && resumed->state.phase != bdem::scenes::OedometerLoadState::Phase::relaxing)
      throw bdem::app::CliError(changed + " with --restart: " + o.ck.restart +
                                " was written during the loading (step " + std::to_string(resumed->steps()) +
                                " of the bonded phase); the loading parameters can change only in a checkpoint taken before the "
                                "loading starts (generation phases or the relaxation at the compaction stress)");
    try {
      parse_saved(rs.args, rs.resolved, saved);
    } catch (const bdem::Error& e) {
      throw bdem::app::CliError(std::string("--restart: ") + e.what());
    }
    if (!changed.empty() && !o.common.quiet)
      std::fprintf(stderr, "oedometer: branching %s with %s changed; the loading starts after this checkpoint\n", o.ck.restart.c_str(),
                   changed.c_str());
    bdem::app::keep_restart_settings(cli, o, saved, rs.checkpoint_every);
    o = saved;
  } else {
    o.p.generation = bdem::app::aggregate_method_from_string(o.generation);
    o.p.validate();
    rs.args.assign(argv + 1, argv + argc);
    rs.resolved = cli.unset_values();
    rs.checkpoint_every = o.ck.every;
  }
  OedometerParams& p = o.p;
  p.stone.rock.time_step_method = bdem::scenes::time_step_method_from_string(o.time_step_method);
  p.generation = bdem::app::aggregate_method_from_string(o.generation);
  const auto& common = o.common;
  const std::string& assembly_in = o.assembly_in;
  const std::string& assembly_out = o.assembly_out;
  if (!resumed && !assembly_in.empty() && !std::filesystem::is_regular_file(assembly_in))
    throw bdem::InvalidParameter("invalid parameter '--assembly-in': no file '" + assembly_in + "' (write one with --assembly-out PREFIX)");

  if (resumed && resumed->bonded) {
    // the saved command line and the saved Simulator agree (a mismatch means a damaged or foreign file)
    const bool consistent = p.bonded_friction > 0 ? resumed->fsim && resumed->fsim->contact().friction() == p.bonded_friction &&
                                                        resumed->fsim->contact().stiffness_ratio() == p.bonded_tangential_stiffness_ratio
                                                  : bool(resumed->sim);
    const double saved_wall_friction = resumed->fsim ? resumed->fsim->walls()[0].friction() : resumed->sim ? resumed->sim->walls()[0].friction() : 0.0;
    if (!consistent || saved_wall_friction != p.wall_friction)
      throw bdem::app::CliError("--restart: the checkpoint's Simulator does not match its command line (--friction, "
                                "--tangential-stiffness-ratio, --wall-friction)");
  }
  const std::filesystem::path dir = common.out;
  bdem::io::ensure_output_directory(dir);
  bdem::io::ensure_output_directory(dir / "vtk");
  bdem::set_threads(common.threads);
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return rs.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto say = [&](const char* fmt, auto... args) {
    if (!common.quiet) std::fprintf(stderr, fmt, args...);
  };

  bdem::scenes::OedometerAssembly a;
  Generation gen;
  // checkpoints between the generation phases (OUT/checkpoint-STAGE.bin, no Simulator): the
  // aggregate at the end of the last phase done and the results so far
  const auto generation_checkpoint = [&](const bdem::scenes::OedometerAssembly& at, const std::string& stage) {
    bdem::io::CheckpointSections sec;
    RunState now = rs;
    now.wall_before = since();
    auto w = sec.add("oedometer/run");
    now.write(w);
    auto wa = sec.add("oedometer/assembly");
    bdem::scenes::write_oedometer_assembly(wa, at, stage);
    auto wg = sec.add("oedometer/generation");
    gen.write(wg);
    const auto file = dir / ("checkpoint-" + stage + ".bin");
    bdem::io::detail::write_checkpoint_bytes(file, sizeof(double), generation_fingerprint, {&sec});
    return file;
  };
  if (resumed) {
    a = std::move(resumed->assembly);
    gen = resumed->generation;
    if (!assembly_in.empty()) p.stones = a.stone_volume.size();
    (void)bdem::scenes::apply_oedometer_recipe(a, p);  // a restart of an --assembly-in run: report the file's stone parameters again
    if (resumed->bonded)
      say("oedometer: restarting from %s at step %lld of the bonded phase, output in %s, %d threads\n", o.ck.restart.c_str(),
          static_cast<long long>(resumed->steps()), dir.string().c_str(), bdem::max_threads());
    else
      say("oedometer: restarting from %s with the %s aggregate, output in %s, %d threads\n", o.ck.restart.c_str(),
          resumed->stage.c_str(), dir.string().c_str(), bdem::max_threads());
  }
  if (!resumed || !resumed->bonded) {
    // ---- stones (or an aggregate from --assembly-in) ----
    std::string stage = "assembled";
    if (resumed) {
      stage = resumed->stage;
    } else if (!assembly_in.empty()) {
      auto loaded = bdem::scenes::load_oedometer_assembly(assembly_in);
      a = std::move(loaded.first);
      stage = loaded.second;
      if (stage != "sedimented" && stage != "inflated" && stage != "compacted")
        throw bdem::InvalidParameter("invalid parameter '--assembly-in': stage '" + stage + "' (expected sedimented, inflated or compacted)");
      p.stones = a.stone_volume.size();
      say("oedometer: %s aggregate from %s: %zu stones, %zu particles, %zu bonds, box width %.4g m\n", stage.c_str(),
          assembly_in.c_str(), p.stones, a.system.size(), a.bonds.size(), a.width);
      if (!a.has_recipe)
        say("oedometer: %s predates the record of its stones' parameters: the summary's stone parameters (param_bond_gap, "
            "param_rigidify, ...) are this command's, not necessarily the aggregate's\n", assembly_in.c_str());
      for (const std::string& d : bdem::scenes::apply_oedometer_recipe(a, p)) say("oedometer: stones of the aggregate: %s\n", d.c_str());
      if (o.strength_scale_given && a.strength_scale != p.strength_scale) {
        say("oedometer: bond strengths rescaled from the file's strength scale %g to --strength-scale %g\n", a.strength_scale,
            p.strength_scale);
        bdem::scenes::rescale_oedometer_strengths(a, p.strength_scale);
      }
    } else {
      const auto stones = bdem::scenes::make_oedometer_stones(p, common.seed, common.threads);
      const double t_stones = since();
      std::mt19937_64 rng(common.seed);
      a = bdem::scenes::assemble_oedometer(p, stones, rng);
      a.stone_wall_seconds = t_stones;
      say("oedometer: %zu stones of %zu-%zu particles (mean %.1f, target %zu), %zu particles, %zu bonds, box width %.4g m, %.1f s\n",
          p.stones, a.stone_particles_min, a.stone_particles_max, a.stone_particles_mean, p.stone.particles, a.system.size(),
          a.bonds.size(), a.width, t_stones);
    }

    // zero-stiffness deformation modes of the stones' bond networks (generate/rigidity.hpp)
    if (!resumed) {
      gen.floppy_modes = bdem::scenes::stone_floppy_modes(a);
      say("oedometer: the stones have %zu floppy modes in all%s\n", std::size_t(gen.floppy_modes), p.stone.rigidify ? " (rigidified)" : "");
    }

    // ---- generation ----
    // From here on SIGINT / SIGTERM stop the program at the next rest check of a rigid phase with
    // a checkpoint of the aggregate as the phase found it (the phase is done again on restart);
    // before, while the stones are made, they stop it at once. With --checkpoint-every, that
    // checkpoint is also written at the start of every phase.
    bdem::app::install_interrupt_handlers();
    const char* phase = "";
    std::string boundary_stage;
    bdem::scenes::OedometerAssembly boundary;  // the aggregate at the start of the current phase
    const auto begin_phase = [&](const char* name) {
      phase = name;
      boundary_stage = stage;
      boundary = a;
      if (rs.checkpoint_every > 0) generation_checkpoint(boundary, boundary_stage);
    };
    auto stop_if_interrupted = [&] {
      if (bdem::app::interrupt_requested()) throw GenerationInterrupted{phase};
    };
    try {
      // the aggregate says how its start grid was made (a restart from an assembled checkpoint)
      if (stage == "assembled" && a.generation == bdem::scenes::AggregateMethod::inflation) {
        begin_phase("inflation");
        gen.infl = bdem::scenes::inflate_oedometer(p, a, common.seed, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
          stop_if_interrupted();
          if (r.steps % (50 * p.rest_check_every) == 0) say("  inflation: t %.4g s, KE %.3g J\n", r.time, r.kinetic_energy);
        });
        const auto& in = gen.infl;
        say("inflation: %s after %zu steps (t = %.4g s, growth x %.4g, %zu pause(s)), held %s (t = %.4g s, dt %.3g s), box %.4g x %.4g x "
            "%.4g m, solid fraction %.4f -> %.4f, wall stress %.4g kPa [%.4g, %.4g], %.1f s\n",
            in.jammed ? "jammed" : "NOT jammed", in.growth_steps, in.growth_time, in.growth_factor, in.probes,
            in.phase.at_rest ? "to rest" : "NOT to rest", in.phase.time, in.phase.time_step, a.box_length(), a.width, a.lid,
            in.start_solid_fraction, in.phase.packing.solid_fraction, in.wall_stress / 1e3, in.wall_stress_min / 1e3,
            in.wall_stress_max / 1e3, in.phase.wall_seconds);
        stage = "inflated";
        if (!assembly_out.empty()) bdem::scenes::save_oedometer_assembly(assembly_out + "-inflated.bin", a, stage);
      }
      if (stage == "assembled") {
        begin_phase("sedimentation");
        gen.sed = bdem::scenes::sediment_oedometer(p, a, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
          stop_if_interrupted();
          if (r.steps % (50 * p.rest_check_every) == 0) say("  sedimentation: t %.4g s, KE %.3g J\n", r.time, r.kinetic_energy);
        });
        const auto& sed = gen.sed;
        say("sedimentation: %s after %zu steps (t = %.4g s, dt %.3g s), height %.4g m, %.1f s\n", sed.at_rest ? "at rest" : "NOT at rest",
            sed.steps, sed.time, sed.time_step, sed.packing.height, sed.wall_seconds);
        stage = "sedimented";
        if (!assembly_out.empty()) bdem::scenes::save_oedometer_assembly(assembly_out + "-sedimented.bin", a, stage);
      }
      if (stage == "sedimented" || stage == "inflated") {
        begin_phase("compaction");
        gen.comps = bdem::scenes::compact_oedometer(p, a, [&](const bdem::scenes::OedometerRigidSim&, const auto& r) {
          stop_if_interrupted();
          if (r.steps % (50 * p.rest_check_every) == 0)
            say("  compaction: t %.4g s, lid stress %.4g MPa, lid velocity %.3g m/s, KE %.3g J\n", r.time, r.lid_stress / 1e6,
                r.lid_velocity, r.kinetic_energy);
        });
        const auto& comps = gen.comps;
        say("soft compaction: %s after %zu steps (t = %.4g s, dt %.3g s, k %.3g N/m), height %.4g m, solid fraction %.4f, %.1f s\n",
            comps.soft.at_rest ? "at rest" : "NOT at rest", comps.soft.steps, comps.soft.time, comps.soft.time_step,
            comps.soft.contact_stiffness, comps.soft.packing.height, comps.soft.packing.solid_fraction, comps.soft.wall_seconds);
        stage = "compacted";
        if (!assembly_out.empty()) bdem::scenes::save_oedometer_assembly(assembly_out + "-compacted.bin", a, stage);
      }
      if (rs.checkpoint_every > 0) generation_checkpoint(a, stage);  // the start of the bonded phase
    } catch (const GenerationInterrupted& gi) {
      const auto file = generation_checkpoint(boundary, boundary_stage);
      std::cerr << "oedometer: interrupted by " << bdem::app::signal_name(bdem::app::interrupt_signal()) << " during the "
                << gi.phase << "; checkpoint of the " << boundary_stage << " aggregate written to '" << file.string()
                << "' (the " << gi.phase << " starts again from its beginning); continue with: oedometer --restart "
                << file.string() << "\n";
      return bdem::app::interrupted_exit_code();
    }
  }
  p.strength_scale = a.strength_scale;  // what the aggregate's bonds are (the summary's param_strength_scale)
  const auto& sed = gen.sed;
  const auto& comps = gen.comps;
  const auto& comp = comps.stiff;
  const std::size_t floppy_modes = gen.floppy_modes;
  if ((!resumed || !resumed->bonded) && comp.steps == 0)
    say("compaction: not run here (the aggregate was loaded compacted: its compaction values in the summary are 0)\n");
  else if (!resumed || !resumed->bonded)
    say("compaction: %s after %zu steps (t = %.4g s, dt %.3g s), height %.4g m, solid fraction %.4f, %.2f stones per side, "
        "coordination %.2f, %.1f s\n",
        comp.at_rest ? "at rest" : "NOT at rest", comp.steps, comp.time, comp.time_step, comp.packing.height, comp.packing.solid_fraction,
        comp.packing.stones_per_side, comp.packing.coordination, comp.wall_seconds);

  // ---- conversion and loading (frictionless, the seed; or with friction, beyond it) ----
  std::vector<double> stone_broken(a.stone_volume.size(), 0.0), stone_bonds(a.stone_volume.size(), 0.0);
  std::optional<bdem::scenes::OedometerResult> result;
  bool collapse_written = false;
  auto bonded_phase = [&]<class Run>() -> int {
    using Sim = typename Run::sim_type;
    std::optional<Run> load;
    OutputState so;
    const bool bonded_restart = resumed && resumed->bonded;
    if (bonded_restart) {
      so = resumed->output;
      if constexpr (Run::frictional) load.emplace(p, a, std::move(*resumed->fsim), std::move(resumed->state));
      else load.emplace(p, a, std::move(*resumed->sim), std::move(resumed->state));
    } else {
      load.emplace(p, a);
    }
    bdem::io::CsvWriter csv(dir / "loading.csv", {"time_s", "target_stress_pa", "stress_pa", "stress_bottom_pa", "strain", "height_m",
                                                  "broken_bonds", "broken_bonds_total", "kinetic_energy_j", "piston_damping_n_s_per_m",
                                                  "wall_velocity_m_per_s", "piston_dynamic_stress_pa", "lid_touching", "stress_filtered_pa"});
    std::optional<bdem::io::VtkSeries> vtk, vtk_walls;
    if (common.vtk_every > 0) {
      vtk.emplace(dir / "vtk", "oedometer");
      vtk_walls.emplace(dir / "vtk", "walls");
    }
    if (vtk && bonded_restart) {
      vtk->resume(so.vtk_times);
      vtk_walls->resume(so.vtk_times);
    }
    const auto write_walls = [](const std::filesystem::path& file, const Sim& sim) {
      bdem::io::write_vtu(file, bdem::io::walls_vtk(sim.walls(), sim.system(), 0.02));
    };
    std::optional<bdem::app::Progress> progress;
    typename Run::callbacks cb;
    cb.on_sample = [&](const bdem::scenes::OedometerSample& s) {
      csv.row(s.time, s.target, s.stress, s.stress_bottom, s.strain, s.height, double(s.broken), double(s.broken_total),
              s.kinetic_energy, s.piston_damping, s.wall_velocity, s.dynamic_stress, double(s.touching), s.stress_filtered);
    };
    if (bonded_restart)
      for (const auto& s : load->state().res.samples) cb.on_sample(s);  // the rows written before the checkpoint
    cb.on_converted = [&](const Sim& sim) {
      bdem::io::write_vtu(dir / "vtk" / "aggregate_converted.vtu", bdem::scenes::aggregate_vtk(sim, a));
      write_walls(dir / "vtk" / "walls_converted.vtu", sim);
      say("converted: %zu particles, %zu bonds (%zu broken while relaxing), dt %.3g s; loading to %.4g MPa at %.4g MPa/s\n",
          sim.system().size(), sim.bonds().size(), sim.break_log().size(), double(sim.time_step()), p.max_stress / 1e6,
          p.stress_rate / 1e6);
    };
    cb.on_collapse = [&](const Sim& sim, const bdem::scenes::OedometerSample& s) {
      bdem::io::write_vtu(dir / "vtk" / "collapse_onset.vtu", bdem::scenes::aggregate_vtk(sim, a));
      write_walls(dir / "vtk" / "walls_collapse_onset.vtu", sim);
      so.collapse_written = true;
      say("collapse onset at %.4g MPa (target %.4g MPa), strain %.4g %%\n", s.stress / 1e6, s.target / 1e6, 100 * s.strain);
    };
    cb.on_step = [&](const Sim& sim, bool loading) {
      if (loading && !common.quiet) {
        if (!progress)
          progress.emplace(static_cast<long long>((p.max_stress - p.compaction_stress) / p.stress_rate * (1 + p.hold_time_ratio) /
                                                  double(sim.time_step())) + 1,
                           common.quiet);
        progress->update(so.step, sim.time());
      }
      if (vtk && so.step % common.vtk_every == 0) {
        vtk->write(sim.time(), bdem::scenes::aggregate_vtk(sim, a));
        vtk_walls->write(sim.time(), bdem::io::walls_vtk(sim.walls(), sim.system(), 0.02));
        so.vtk_times.push_back(sim.time());
      }
      ++so.step;
    };
    cb.on_end = [&](const Sim& sim) {
      bdem::io::write_vtu(dir / "vtk" / "final.vtu", bdem::scenes::aggregate_vtk(sim, a));
      write_walls(dir / "vtk" / "walls_final.vtu", sim);
      const auto& B = sim.bonds();
      for (std::size_t b = 0; b < B.size(); ++b) {
        if (!B.breakable[b] || B.group[b] < 0) continue;
        stone_bonds[std::size_t(B.group[b])] += 1;
        if (!B.alive[b]) stone_broken[std::size_t(B.group[b])] += 1;
      }
    };
    // checkpoints of the bonded phase: every rs.checkpoint_every of its steps, and on SIGINT / SIGTERM
    const auto checkpoint = [&] {
      bdem::io::CheckpointSections extra;
      RunState now = rs;
      now.wall_before = since();
      auto w = extra.add("oedometer/run");
      now.write(w);
      auto wa = extra.add("oedometer/assembly");
      bdem::scenes::write_oedometer_assembly(wa, a, "compacted");
      auto wg = extra.add("oedometer/generation");
      gen.write(wg);
      auto wt = extra.add("oedometer/test");
      load->state_for_checkpoint().write(wt);
      auto wo = extra.add("oedometer/output");
      so.write(wo);
      return bdem::app::write_checkpoint(dir, static_cast<long long>(load->sim().steps()), load->sim(), extra);
    };
    bdem::app::install_interrupt_handlers();
    while (!load->finished()) {
      load->advance(cb);
      if (load->finished()) break;
      const auto step = static_cast<long long>(load->sim().steps());
      if (const auto file = bdem::app::checkpoint_after_step(step, rs.checkpoint_every, checkpoint)) {
        if (progress) progress->finish();
        csv.close();
        std::cerr << bdem::app::interrupt_message("oedometer", step, *file);
        return bdem::app::interrupted_exit_code();
      }
    }
    result = load->finish(cb);
    collapse_written = so.collapse_written;
    if (progress) progress->finish();
    csv.close();
    return -1;  // finished
  };
  if (const int rc = p.bonded_friction > 0 ? bonded_phase.template operator()<bdem::scenes::OedometerFrictionLoadRun>()
                                           : bonded_phase.template operator()<bdem::scenes::OedometerLoadRun>();
      rc >= 0)
    return rc;
  const bdem::scenes::OedometerResult& res = *result;
  {
    bdem::io::CsvWriter f(dir / "fragments.csv", {"rank", "particles", "mass_kg", "mass_fraction_cumulative", "stone"});
    double total = 0, cum = 0;
    for (const auto& r : res.fragment_rows) total += r.mass;
    for (std::size_t k = 0; k < res.fragment_rows.size(); ++k) {
      const auto& r = res.fragment_rows[k];
      cum += r.mass;
      f.row(double(k), double(r.particles), r.mass, total > 0 ? cum / total : 0.0, double(r.stone));
    }
    f.close();
    bdem::io::CsvWriter st(dir / "stones.csv", {"stone", "particles", "polytope_volume_m3", "breakable_bonds", "broken_bonds"});
    for (std::size_t k = 0; k < a.stone_volume.size(); ++k)
      st.row(double(k), double(a.stone_particles[k]), a.stone_volume[k], stone_bonds[k], stone_broken[k]);
    st.close();
  }

  bdem::io::JsonSummary js;
  js.set("scene", "oedometer");
  js.set("version", bdem::version_string);
  js.set("seed", static_cast<long long>(common.seed));
  js.set("assembly_in", assembly_in);
  js.set("stone_params_from", assembly_in.empty() ? "command" : a.has_recipe ? "aggregate" : "command (the aggregate predates the record)");
  js.set("stones", static_cast<long long>(p.stones));
  js.set("target_particles_per_stone", static_cast<long long>(p.stone.particles));
  js.set("stones_per_packing", static_cast<long long>(p.stones_per_packing));
  js.set("stone_particles_min", static_cast<long long>(a.stone_particles_min));
  js.set("stone_particles_max", static_cast<long long>(a.stone_particles_max));
  js.set("stone_particles_mean", a.stone_particles_mean);
  js.set("mean_stone_equivalent_diameter_m", a.mean_stone_diameter);
  js.set("max_stone_diameter_m", a.max_stone_diameter);
  js.set("box_width_m", a.width);
  js.set("box_length_m", a.box_length());
  js.set("grid_per_row", static_cast<long long>(a.grid_per_row));
  js.set("grid_layers", static_cast<long long>(a.grid_layers));
  js.set("grid_box_height_m", a.box_height);
  js.set("mean_radius_m", a.mean_radius);
  js.set("mean_bond_stiffness_n_per_m", a.mean_bond_stiffness);
  js.set("particles", static_cast<long long>(a.system.size()));
  js.set("bonds", static_cast<long long>(a.bonds.size()));
  js.set("breakable_bonds", static_cast<long long>(res.breakable_bonds));
  {
    // Maxwell count of the stones as central-force networks: sum over stones of max(0, 3 N - 6 - B),
    // a lower bound of their zero-stiffness (floppy) deformation modes
    std::vector<long long> nb(a.stone_particles.size(), 0);
    for (std::size_t b = 0; b < a.bonds.size(); ++b)
      if (a.bonds.group[b] >= 0 && std::size_t(a.bonds.group[b]) < nb.size()) ++nb[std::size_t(a.bonds.group[b])];
    long long floppy = 0;
    for (std::size_t k = 0; k < nb.size(); ++k) floppy += std::max(0LL, 3 * static_cast<long long>(a.stone_particles[k]) - 6 - nb[k]);
    js.set("stone_bond_coordination", a.system.size() ? 2.0 * double(a.bonds.size()) / double(a.system.size()) : 0.0);
    js.set("stone_maxwell_floppy_modes", floppy);
    js.set("stone_floppy_modes", static_cast<long long>(floppy_modes));
  }
  js.set("stones_wall_seconds", a.stone_wall_seconds);
  js.set("generation_method", std::string(bdem::scenes::to_string(a.generation)));
  bdem::app::add_rigid_phase_summary(js, "sediment_", sed);
  js.set("sediment_time_limit_s", bdem::scenes::sediment_time_limit(p, a));
  bdem::app::add_inflation_summary(js, gen.infl);  // zeros when the aggregate was sedimented
  bdem::app::add_rigid_phase_summary(js, "compaction_soft_", comps.soft);
  bdem::app::add_rigid_phase_summary(js, "compaction_unload_", comps.unload);
  js.set("compaction_soft_height_m", comps.soft_height);
  js.set("unload_stress_pa", a.converted_at_stress);
  js.set("relax_at_rest", res.relax_at_rest);
  bdem::app::add_rigid_phase_summary(js, "compaction_", comp);
  // the packing at the compaction stress (end of the soft stage, before the unloading)
  js.set("solid_fraction", comps.soft_packing.solid_fraction);
  js.set("sphere_solid_fraction", comps.soft_packing.sphere_solid_fraction);
  js.set("stones_per_side", comps.soft_packing.stones_per_side);
  js.set("coordination", comps.soft_packing.coordination);
  js.set("relax_steps", static_cast<long long>(res.relax_steps));
  js.set("broken_bonds_relaxation", static_cast<long long>(res.broken_in_relaxation));
  js.set("stress_after_relaxation_pa", res.stress_after_relaxation);
  js.set("height_at_loading_m", res.height_at_loading);
  js.set("lid_gap_after_relaxation_m", res.lid_gap_after_relaxation);
  js.set("max_bond_strain_at_conversion", res.max_bond_strain_at_conversion);
  js.set("max_measured_stress_pa", res.max_measured_stress);
  js.set("strain_at_max_stress", res.strain_at_max_stress);
  js.set("max_filtered_stress_pa", res.max_filtered_stress);  // the load cell's peak, without the lid's impacts
  js.set("strain_at_max_filtered_stress", res.strain_at_max_filtered_stress);
  js.set("final_strain", res.final_strain);
  js.set("yielded", res.yielded);
  js.set("yield_stress_pa", res.yield_stress);
  js.set("strain_at_yield", res.strain_at_yield);
  js.set("linear_compliance_per_pa", res.linear_compliance);
  js.set("linear_range_from_pa", res.linear_from);
  js.set("linear_range_to_pa", res.linear_to);
  js.set("constrained_modulus_pa", res.constrained_modulus);
  js.set("collapse_detected", res.collapse_detected);
  js.set("collapse_snapshot_written", collapse_written);
  js.set("collapse_stress_pa", res.collapse_stress);
  js.set("collapse_target_stress_pa", res.collapse_target);
  js.set("collapse_strain", res.collapse_strain);
  js.set("runaway_detected", res.runaway_detected);
  js.set("runaway_target_stress_pa", res.runaway_target);
  js.set("runaway_stress_pa", res.runaway_stress);
  js.set("runaway_strain", res.runaway_strain);
  js.set("broken_bonds_loading", static_cast<long long>(res.broken_loading));
  js.set("broken_bonds_total", static_cast<long long>(res.broken_total));
  js.set("compressive_breaks", static_cast<long long>(res.compressive_total));
  js.set("broken_bond_fraction", res.breakable_bonds ? double(res.broken_total) / double(res.breakable_bonds) : 0.0);
  js.set("stones_intact", static_cast<long long>(res.stones_intact));
  js.set("stones_intact_fraction", res.stones_intact_fraction);
  js.set("largest_fragment_fraction", res.largest_fragment_fraction);
  js.set("fragments", static_cast<long long>(res.fragments));
  js.set("fragments_of_10_or_more", static_cast<long long>(res.fragments_over_10));
  js.set("max_servo_lag_pa", res.max_servo_lag);
  js.set("max_lag_fraction", res.max_lag_fraction);
  js.set("max_lag_fraction_before_collapse", res.max_lag_fraction_before_collapse);
  js.set("final_lag_fraction", res.final_lag_fraction);
  js.set("max_overshoot_fraction", res.max_overshoot_fraction);
  js.set("max_overshoot_fraction_filtered", res.max_overshoot_fraction_filtered);
  js.set("target_wait_s", res.target_wait);
  js.set("lag_check_from_pa", p.lag_from());
  js.set("zero_stress_samples", static_cast<long long>(res.zero_stress_samples));
  js.set("piston_mass_kg", res.piston_mass);
  js.set("lid_velocity_after_relaxation_m_per_s", res.lid_velocity_after_relaxation);
  js.set("kinetic_to_work_max", res.kinetic_to_work_max);
  js.set("max_wall_speed_m_per_s", res.max_wall_speed);
  js.set("loading_steps", static_cast<long long>(res.loading_steps));
  js.set("steps", static_cast<long long>(sed.steps + comps.soft.steps + comp.steps + res.relax_steps + res.loading_steps));
  js.set("time_step_s", res.time_step);
  js.set("critical_time_step_s", res.critical_time_step);
  js.set("time_step_method", res.time_step_method);
  js.set("stable_time_step_s", res.stable_time_step);
  js.set("spectral_time_step_s", res.spectral_time_step);
  js.set("stopped_by", res.stopped_by);
  // wall time of the whole bonded phase (relaxation, hold and loading; across restarts), not of the
  // loading alone (this key was named loading_wall_seconds until 2026-12-22)
  js.set("bonded_wall_seconds", res.wall_seconds);
  // the same split at the first loading step: conversion, reload and hold / the loading ramp
  // (left out when a restart from an older checkpoint of the loading cannot know it)
  if (res.relax_wall_seconds >= 0) {
    js.set("relax_wall_seconds", res.relax_wall_seconds);
    js.set("loading_ramp_wall_seconds", res.wall_seconds - res.relax_wall_seconds);
  }
  js.set("param_strength_scale", p.strength_scale);
  js.set("friction", p.bonded_friction);  // between the unbonded and broken pairs of the bonded phase, spheres without spin
  js.set("wall_friction", p.wall_friction);  // at the six walls of the bonded phase
  js.set("param_tangential_stiffness_ratio", p.bonded_tangential_stiffness_ratio);
  js.set("param_bond_gap", p.stone.rock.bond_gap);
  js.set("param_rigidify", p.stone.rigidify);
  js.set("param_grid_layer_pitch", p.grid_layer_pitch);
  js.set("param_relax_damping_rate_per_s", p.relax_damping_rate);
  js.set("param_relax_time_s", p.relax_time);
  js.set("param_rigid_body_bound", p.rigid_body_bound);
  js.set("param_rigid_body_bound_compaction", p.rigid_body_bound_compaction);
  js.set("param_compaction_piston_implicit", p.compaction_piston_implicit);
  js.set("param_rattler_load_fraction", p.rattler_load_fraction);
  js.set("param_compaction_time_factor", p.compaction_time_factor);
  js.set("param_rigid_skip_internal_pairs", p.rigid_skip_internal_pairs);
  js.set("param_rigidity_max_gap", p.stone.rigidity_max_gap);
  js.set("param_piston_damping_ratio", p.piston_damping_ratio);
  js.set("param_max_wall_speed_m_per_s", p.max_wall_speed);
  js.set("param_wait_lag_fraction", p.wait_lag_fraction);
  js.set("param_lid_overshoot_fraction", p.lid_overshoot_fraction);
  js.set("param_stress_filter_time_s", p.stress_filter_time);
  js.set("param_piston_filter_time_s", p.piston_filter_time);
  js.set("param_compaction_stress_pa", p.compaction_stress);
  js.set("param_max_stress_pa", p.max_stress);
  js.set("param_stress_rate_pa_per_s", p.stress_rate);
  js.set("param_dt_fraction", p.stone.rock.dt_fraction);
  js.set("param_time_step_method", bdem::scenes::to_string(p.stone.rock.time_step_method));
  js.set("param_stone_size_m", p.stone.stone.size);
  js.set("param_tensile_strength_pa", p.stone.rock.tensile_strength * p.strength_scale);
  js.set("param_compressive_strength_pa", p.stone.rock.compressive_strength * p.strength_scale);
  js.set("param_yield_factor", p.yield_factor);
  js.set("param_yield_window", p.yield_window);
  js.set("param_yield_bins", p.yield_bins);
  js.set("yield_signal", "filtered_interpolated");  // the stress the yield follows (docs/oedometer.md, "The yield and the sample interval")
  js.set("param_linear_auto", p.linear_auto);
  js.set("param_linear_range_pa_from", p.linear_low());
  js.set("param_linear_range_pa_to", p.linear_high());
  js.set("param_collapse_break_rate_per_mpa", p.collapse_break_rate);
  js.set("param_runaway_broken_fraction", p.runaway_broken_fraction);
  js.set("threads", bdem::max_threads());
  js.set("wall_seconds", since());
  js.write(dir / "summary.json");
  if (!common.quiet) {
    std::printf("oedometer: %zu stones, %zu particles; solid fraction %.4f after compaction, %.2f stones per side, coordination %.2f\n",
                p.stones, a.system.size(), comps.soft_packing.solid_fraction, comps.soft_packing.stones_per_side,
                comps.soft_packing.coordination);
    std::printf("loading to %.4g MPa: max measured %.4g MPa at strain %.4g %% (filtered %.4g MPa at %.4g %%); %s; %zu bonds broken (%.3g %%), %.0f %% of the stones "
                "intact; stopped by %s; %zu loading steps, %.1f s in total\n",
                p.max_stress / 1e6, res.max_measured_stress / 1e6, 100 * res.strain_at_max_stress, res.max_filtered_stress / 1e6,
                100 * res.strain_at_max_filtered_stress,
                res.yielded ? ("yield at " + std::to_string(res.yield_stress / 1e6) + " MPa").c_str() : "no yield",
                res.broken_total, res.breakable_bonds ? 100.0 * double(res.broken_total) / double(res.breakable_bonds) : 0.0,
                100 * res.stones_intact_fraction, res.stopped_by.c_str(), res.loading_steps, since());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("oedometer", [&] { return run(argc, argv); });
}
