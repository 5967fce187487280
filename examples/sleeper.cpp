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
// particles touching the sleeper, largest sleeper overlap, kinetic energy of the stones'
// rigid-body motion), vtk/settled.vtu (the bed with the
// sleeper in place: lost bonds per particle, lost_two_or_more, stone id), vtk/final.vtu, with
// the box walls and the sleeper as polygons in vtk/walls_settled.vtu and walls_final.vtu
// (io/wall_vtk.hpp: force and velocity per wall; not written for --rigid-stones)
// (--vtk-every N adds vtk/sleeper.pvd and vtk/walls.pvd, a snapshot every N steps of the bonded phase);
// --assembly-out PREFIX writes the compacted bed to PREFIX-compacted.bin, which --assembly-in
// reads (the same bed loaded at another rate or sleeper size). --generation inflation
// --compact-bed=false is the seed's own procedure: the inflated bed is converted at once in the
// box it jammed in, with the inflation's preload, without the lid compaction and unloading
// (--assembly-out then writes PREFIX-inflated.bin, which --assembly-in reads with
// --compact-bed=false). Definitions:
// include/bdem/scenes/sleeper.hpp; method and measurements: docs/sleeper.md.
//
// Checkpoints of the bonded phase (settling and indentation; docs/checkpoint.md):
// --checkpoint-every N writes OUT/checkpoint-STEP.bin every N of its steps, and SIGINT / SIGTERM
// write one at the end of the current step and stop the program (exit status 128 + signal);
//   build/examples/sleeper --restart out/sleeper/checkpoint-200000.bin
// continues the run to the end of its original command, in the checkpoint's folder unless --out
// is given; loading.csv, vtk/final.vtu and the summary (but for wall times and threads) equal
// those of the uninterrupted run. While the bed is made a signal stops the program at once;
// --assembly-out saves the bed before the bonded phase.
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
#include <bdem/scenes/rigid_sleeper.hpp>
#include <bdem/scenes/sleeper.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <random>

namespace {

using bdem::scenes::OedometerSim;
using bdem::scenes::SleeperFrictionSim;
using bdem::scenes::SleeperParams;


/// Every flag of the program.
struct Options {
  SleeperParams p;
  bdem::app::CommonOptions common;
  std::string assembly_in, assembly_out;
  std::string time_step_method = bdem::scenes::to_string(SleeperParams{}.bed.stone.rock.time_step_method);  ///< of the bonded phase
  std::string generation = bdem::scenes::to_string(SleeperParams{}.bed.generation);                       ///< --generation
  bool compact_bed = true;
  bool rigid_stones = false;                 ///< --rigid-stones
  bdem::scenes::RigidSleeperParams rigid;    ///< --friction, --tangential-stiffness-ratio
  bdem::app::CheckpointOptions ck;
};

const char* const description =
    "A sleeper pressed into a bed of breakable ballast stones at a constant speed (Ergenzinger et al. 2012, "
    "section 5.2): the oedometer's rigid-stone sedimentation and compaction in a box of length L = ratio x W, "
    "conversion to the bonded granite, the lid taken away, strain-controlled indentation. All values in SI units.";

void define_options(bdem::app::Cli& cli, Options& o) {
  bdem::app::add_common_options(cli, o.common);
  cli.option("--stones", o.p.bed.stones, "", "stones in the bed (135: the oedometer's 4.5 stones per side of W in a 1.5 W x W box)",
             std::pair<std::size_t, std::size_t>{1, 100000});
  cli.option("--particles", o.p.bed.stone.particles, "", "target particles per stone", std::pair<std::size_t, std::size_t>{10, 10000000});
  cli.option("--stone-size", o.p.bed.stone.stone.size, "m", "equivalent diameter of the base ellipsoid of a stone", std::pair{1e-4, 10.0});
  cli.option("--box-width", o.p.bed.box_width, "m", "width W of the box (y); 0 = from the stones' volume and --fill-solid-fraction",
             std::pair{0.0, 1e3});
  cli.option("--box-length-ratio", o.p.bed.box_length_ratio, "", "box length L (x) / W (the seed: 0.495 / 0.33 = 1.5)", std::pair{0.1, 100.0});
  cli.option("--fill-solid-fraction", o.p.bed.fill_solid_fraction, "", "stone-volume fraction assumed to size the default box",
             std::pair{0.05, 0.9});
  bdem::app::add_inflation_options(cli, o.p.bed, o.generation);
  cli.option("--grid-gap", o.p.bed.grid_gap, "", "grid pitch of the dilute start = (1 + this) x largest stone diameter", std::pair{0.0, 10.0});
  cli.option("--strength-scale", o.p.bed.strength_scale, "", "factor on the bond tensile and compressive strengths (1 = calibrated granite)",
             std::pair{1e-6, 1e6});
  cli.option("--compaction-stress", o.p.bed.compaction_stress, "Pa", "vertical stress of the rigid-stone compaction (0.25 MPa)",
             std::pair{1e-3, 1e10});
  cli.option("--compact-bed", o.compact_bed,
             "compact the rigid bed under a lid at --compaction-stress and unload it before the conversion; false (with --generation "
             "inflation only): the seed's procedure, the inflated bed converted at once in the box it jammed in, with the inflation's "
             "preload");
  cli.option("--unload-fraction", o.p.bed.unload_fraction, "", "the rigid bed is unloaded to this x the compaction stress before the "
             "conversion (the lid is taken away after it)", std::pair{1e-9, 1.0});
  cli.option("--compaction-max-time", o.p.bed.compaction_max_time, "s", "longest soft compaction and unloading; 0 = auto",
             std::pair{0.0, 1e3});
  cli.option("--sleeper-length-ratio", o.p.sleeper_length_ratio, "", "sleeper length (x) / L (the seed: 0.2 / 0.495)", std::pair{1e-6, 0.999999});
  cli.option("--sleeper-thickness-ratio", o.p.sleeper_thickness_ratio, "", "sleeper height / bed height h0", std::pair{1e-3, 10.0});
  cli.option("--wall-stiffness-factor", o.p.wall_stiffness_factor, "", "walls and sleeper: contact stiffness / mean bond stiffness "
             "(the seed's sleeper test: 0.01)", std::pair{1e-6, 1e6});
  cli.option("--strain-rate", o.p.strain_rate, "1/s", "sleeper speed / h0", std::pair{1e-9, 1e4});
  cli.option("--max-strain", o.p.max_strain, "", "stop at this strain = sleeper displacement / h0 (the seed: 0.15)", std::pair{1e-6, 0.9});
  cli.option("--settle-time", o.p.settle_time, "s", "longest settling of the converted bed with a free top", std::pair{0.0, 1e3});
  cli.option("--settle-damping-rate", o.p.settle_damping_rate, "1/s", "absolute damping of the settling", std::pair{0.0, 1e9});
  cli.option("--loading-damping-rate", o.p.loading_damping_rate, "1/s", "absolute damping during the indentation", std::pair{0.0, 1e9});
  cli.option("--dt-fraction", o.p.bed.stone.rock.dt_fraction, "", "time step of the bonded phase / the stable step of --time-step-method",
             std::pair{1e-6, 1.0});
  cli.choice("--time-step-method", o.time_step_method, {"guard", "spectral"}, "stable step of the bonded phase");
  cli.option("--sample-every", o.p.sample_every, "steps", "steps between samples (CSV rows)", std::pair<std::size_t, std::size_t>{1, 1000000000});
  cli.option("--assembly-out", o.assembly_out, "", "write the compacted bed to PREFIX-compacted.bin (with --compact-bed=false the inflated "
             "bed to PREFIX-inflated.bin)");
  cli.option("--assembly-in", o.assembly_in, "", "start from a compacted bed written by --assembly-out (sleeper or oedometer; the stone and "
             "box parameters are those of the file; --strength-scale, if given, rescales its bond strengths); with --compact-bed=false an "
             "inflated bed (PREFIX-inflated.bin)");
  cli.option("--rigid-stones", o.rigid_stones,
             "beyond the seed: the stones stay rigid and unbreakable in the indentation (no conversion to the bonded granite; "
             "docs/sleeper.md, \"Rigid stones, with and without friction\")");
  cli.option("--friction", o.rigid.friction, "",
             "beyond the seed: Coulomb coefficient between stones (for the walls and the sleeper: --wall-friction); 0 = none. With "
             "--rigid-stones between rigid stones; without, between the unbonded and broken pairs of the bonded stones, whose "
             "spheres then do not spin (docs/friction.md, \"Bonded stones with friction\")", std::pair{0.0, 10.0});
  cli.option("--tangential-stiffness-ratio", o.rigid.tangential_stiffness_ratio, "",
             "with --friction > 0: tangential / normal contact stiffness (also of --wall-friction)", std::pair{1e-6, 1.0});
  cli.option("--wall-friction", o.p.bed.wall_friction, "",
             "beyond the seed: Coulomb coefficient at the box walls, the floor and the sleeper's faces (those alone: "
             "--sleeper-friction; the seed's are frictionless; "
             "with --rigid-stones the rigid stones' spheres, without it the bonded stones' spheres do not spin at the walls: the "
             "tangential force acts on their centres; docs/friction.md, \"Friction at the walls\"); 0 = none", std::pair{0.0, 10.0});
  cli.option("--sleeper-friction", o.p.sleeper_friction, "",
             "beyond the seed: Coulomb coefficient at the sleeper's faces alone, in [0, 10]; -1 = as --wall-friction (the "
             "default)", std::pair{-1.0, 10.0});
  cli.option("--locked-spin", o.rigid.locked_spin,
             "with --rigid-stones --friction > 0: the tangential force on the sphere centres without its torque, the approximation of "
             "the bonded stones' friction (to measure it)");
  bdem::app::add_checkpoint_options(cli, o.ck);
}

/// Layout version of the program's own checkpoint sections (raise it when one changes).
constexpr std::uint32_t sleeper_sections_version = 1;

/// Everything else a restart needs (section "sleeper/run"): the original command line (the
/// parameters are parsed from it again) and the values of the options it did not give, the
/// checkpoint interval in force, the wall time so far and that of the bed.
struct RunState {
  std::string version = bdem::version_string;  ///< of the build that wrote the checkpoint
  std::uint32_t sections_version = sleeper_sections_version;
  std::vector<std::string> args;      ///< argv[1..] of the original command
  std::vector<std::string> resolved;  ///< "--flag=value" of every option the original command left at its default
  long long checkpoint_every = 0;
  double wall_before = 0;             ///< s of wall-clock time spent before this process (the bed included)
  double bed_wall_seconds = 0;        ///< s, making the bed (or reading it)

  void write(bdem::io::StateWriter& w) const {
    w.put(version); w.put(sections_version); w.put(args); w.put(resolved); w.put(checkpoint_every); w.put(wall_before);
    w.put(bed_wall_seconds);
  }
  void read(bdem::io::StateReader& r) {
    r.get(version); r.get(sections_version);
    if (version != bdem::version_string || sections_version != sleeper_sections_version)
      throw bdem::io::CheckpointError("written by sleeper of bdem " + version + " (sections version " + std::to_string(sections_version) +
                                      "); this is bdem " + bdem::version_string + " (sections version " +
                                      std::to_string(sleeper_sections_version) + "): a checkpoint is only read by the build that wrote it");
    r.get(args); r.get(resolved); r.get(checkpoint_every); r.get(wall_before); r.get(bed_wall_seconds);
    r.expect_end();
  }
};

/// The program's own output state (section "sleeper/output"): the on_step calls so far (the VTK
/// series and the progress line count them) and the VTK snapshot times. The rows of loading.csv
/// are the run's samples.
struct OutputState {
  long long calls = 0, loading_calls = 0;
  std::vector<double> vtk_times;  ///< s

  void write(bdem::io::StateWriter& w) const { w.put(calls); w.put(loading_calls); w.put(vtk_times); }
  void read(bdem::io::StateReader& r) {
    r.get(calls); r.get(loading_calls); r.get(vtk_times);
    r.expect_end();
  }
};

/// A run read back from a checkpoint of the bonded phase.
struct Resumed {
  std::optional<OedometerSim> sim;         ///< frictionless (the seed)
  std::optional<SleeperFrictionSim> fsim;  ///< with --friction between the bonded stones
  bdem::scenes::SleeperState state;
  bdem::scenes::OedometerAssembly bed;  ///< the bed the bonded phase started from
  std::string stage;                    ///< of the bed: compacted or inflated
  bdem::app::AggregateGeneration generation;
  OutputState output;
  /// Steps of the bonded phase's Simulator.
  [[nodiscard]] std::size_t steps() const { return sim ? sim->steps() : fsim ? fsim->steps() : 0; }
};

/// Parses a saved command line into `o` (as the original run did) and checks it.
void parse_saved(const std::vector<std::string>& args, const std::vector<std::string>& resolved, Options& o) {
  bdem::app::Cli cli("sleeper", description);
  define_options(cli, o);
  bdem::app::parse_saved_command(cli, args, resolved);
  o.p.validate();
}

/// Reads a checkpoint of this program; throws bdem::Error (CheckpointError) with the reason.
Resumed read_checkpoint(const std::string& file, RunState& rs) {
  Resumed rd;
  bdem::io::CheckpointSections extra;
  // frictionless (OedometerSim) or with --friction (SleeperFrictionSim), told apart by the Simulator's fingerprint
  std::optional<std::string> fingerprint;
  try {
    fingerprint = bdem::io::read_checkpoint_file(file, 0, "").fingerprint;
  } catch (const bdem::Error&) {
  }
  const bool frictional = fingerprint && *fingerprint == bdem::io::checkpoint_fingerprint<SleeperFrictionSim>();
  try {
    if (frictional) {
      rd.fsim.emplace(bdem::System<double>{}, SleeperFrictionSim::Parts{.neighbor = bdem::HalfVerletList<double>(1.0),
                                                                        .contact = {1.0, 1.0, 0.0}});
      extra = bdem::io::load_checkpoint(file, *rd.fsim);
    } else {
      rd.sim.emplace(bdem::System<double>{}, OedometerSim::Parts{.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}});
      extra = bdem::io::load_checkpoint(file, *rd.sim);
    }
  } catch (const bdem::io::CheckpointError&) {
    // a bed of --assembly-out, or a generation checkpoint of the oedometer, are the likely mistakes: say so
    if (fingerprint && *fingerprint == "bdem/oedometer_assembly")
      throw bdem::io::CheckpointError("'" + file + "' is a bed written by --assembly-out, not a checkpoint; start a new run from it with "
                                      "--assembly-in " + file);
    if (fingerprint && *fingerprint != bdem::io::checkpoint_fingerprint<OedometerSim>() && !frictional)
      throw bdem::io::CheckpointError("checkpoint '" + file + "' is not a checkpoint of sleeper: it holds " +
                                      (*fingerprint == "bdem/oedometer_generation" ? std::string("an aggregate of oedometer's generation")
                                                                                    : "a simulation of another configuration (file: '" +
                                                                                          *fingerprint + "')"));
    throw;
  }
  if (!extra.has("sleeper/run")) {
    // the oedometer and stone_crushing have the same Simulator: name the program that wrote it
    std::string other;
    for (const auto& [name, bytes] : extra.all())
      if (name.size() > 4 && name.substr(name.size() - 4) == "/run") other = name.substr(0, name.size() - 4);
    throw bdem::io::CheckpointError("checkpoint '" + file + "' is not a checkpoint of sleeper" +
                                    (other.empty() ? std::string(" (it has no section 'sleeper/run')") : " but of " + other));
  }
  auto r = extra.reader("sleeper/run");
  rs.read(r);
  auto ra = extra.reader("sleeper/assembly");
  bdem::scenes::read_oedometer_assembly(ra, rd.bed, rd.stage, "checkpoint '" + file + "'");
  if (rd.stage != "compacted" && rd.stage != "inflated")
    throw bdem::io::CheckpointError("checkpoint '" + file + "' holds a bed of stage '" + rd.stage + "' (compacted or inflated expected)");
  auto rg = extra.reader("sleeper/generation");
  rd.generation.read(rg);
  auto rt = extra.reader("sleeper/test");
  rd.state.read(rt);
  auto ro = extra.reader("sleeper/output");
  rd.output.read(ro);
  const std::size_t sim_particles = rd.sim ? rd.sim->system().size() : rd.fsim->system().size();
  if (sim_particles != rd.bed.system.size() || rd.state.phase == bdem::scenes::SleeperState::Phase::finished)
    throw bdem::io::CheckpointError("checkpoint '" + file + "' is inconsistent (particle counts or phase)");
  return rd;
}

int run(int argc, char** argv) {
  Options o;
  o.common.out = "out/sleeper";
  bdem::app::Cli cli("sleeper", description);
  define_options(cli, o);
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;

  RunState rs;
  std::optional<Resumed> resumed;
  if (o.ck.restarting()) {
    // Everything comes from the checkpoint; nothing is written before it was read successfully.
    bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet", "--checkpoint-every"});
    Options saved;
    saved.common.out = "out/sleeper";
    try {
      resumed.emplace(read_checkpoint(o.ck.restart, rs));
      parse_saved(rs.args, rs.resolved, saved);
    } catch (const bdem::Error& e) {
      throw bdem::app::CliError(std::string("--restart: ") + e.what());
    }
    bdem::app::keep_restart_settings(cli, o, saved, rs.checkpoint_every);
    o = saved;
  } else {
    rs.args.assign(argv + 1, argv + argc);
    rs.resolved = cli.unset_values();
    rs.checkpoint_every = o.ck.every;
  }
  SleeperParams& p = o.p;
  const auto& common = o.common;
  const std::string& assembly_in = o.assembly_in;
  const std::string& assembly_out = o.assembly_out;
  const bool compact_bed = o.compact_bed;
  p.bed.stone.rock.time_step_method = bdem::scenes::time_step_method_from_string(o.time_step_method);
  p.bed.generation = bdem::app::aggregate_method_from_string(o.generation);
  p.validate();
  o.rigid.validate();
  if (o.rigid_stones && (o.ck.every > 0 || resumed))
    throw bdem::InvalidParameter("invalid parameter '--rigid-stones': checkpoints are of the bonded indentation only (drop "
                                 "--checkpoint-every)");
  if (o.rigid.locked_spin && !(o.rigid_stones && o.rigid.friction > 0))
    throw bdem::InvalidParameter("invalid parameter '--locked-spin': needs --rigid-stones and --friction > 0 (the bonded stones' friction "
                                 "always acts on spheres without spin)");
  if (resumed) {
    // the saved command line and the saved Simulator agree (a mismatch means a damaged or foreign file)
    const bool consistent = o.rigid.friction > 0 ? resumed->fsim && resumed->fsim->contact().friction() == o.rigid.friction &&
                                                       resumed->fsim->contact().stiffness_ratio() == o.rigid.tangential_stiffness_ratio
                                                 : bool(resumed->sim);
    auto walls_friction = [&](const auto& sim) {  // of the box's first wall and of the sleeper
      return std::pair{double(sim.walls()[0].friction()), double(sim.walls()[sim.walls().find("sleeper")].friction())};
    };
    const std::pair<double, double> saved = resumed->fsim ? walls_friction(*resumed->fsim) : resumed->sim ? walls_friction(*resumed->sim)
                                                                                                   : std::pair{0.0, 0.0};
    if (!consistent || saved.first != p.bed.wall_friction || saved.second != p.sleeper_face_friction())
      throw bdem::app::CliError("--restart: the checkpoint's Simulator does not match its command line (--friction, "
                                "--tangential-stiffness-ratio, --wall-friction, --sleeper-friction)");
  }
  if (!o.rigid_stones) {
    p.bed.bonded_friction = o.rigid.friction;
    p.bed.bonded_tangential_stiffness_ratio = o.rigid.tangential_stiffness_ratio;
  }
  if (!compact_bed && p.bed.generation != bdem::scenes::AggregateMethod::inflation && assembly_in.empty())
    throw bdem::InvalidParameter("invalid parameter '--compact-bed': false needs --generation inflation (a sedimented bed has no top "
                                 "wall that held it; it is compacted under the lid)");
  if (!resumed && !assembly_in.empty() && !std::filesystem::is_regular_file(assembly_in))
    throw bdem::InvalidParameter("invalid parameter '--assembly-in': no file '" + assembly_in + "' (write one with --assembly-out PREFIX)");

  const std::filesystem::path dir = common.out;
  bdem::io::ensure_output_directory(dir);
  bdem::io::ensure_output_directory(dir / "vtk");
  bdem::set_threads(common.threads);
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return rs.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto say = [&](const char* fmt, auto... args) {
    if (!common.quiet) std::fprintf(stderr, fmt, args...);
  };

  // ---- the bed ----
  bdem::scenes::OedometerAssembly a;
  bdem::app::AggregateGeneration gen;  // the results of the bed's generation phases, for the summary
  auto& sed = gen.sed;
  auto& infl = gen.infl;
  auto& comps = gen.comps;
  if (resumed) {
    a = std::move(resumed->bed);
    gen = resumed->generation;
    if (!assembly_in.empty()) p.bed.stones = a.stone_volume.size();
    (void)bdem::scenes::apply_oedometer_recipe(a, p.bed);
    say("sleeper: restarting from %s at step %lld of the bonded phase, output in %s, %d threads\n", o.ck.restart.c_str(),
        static_cast<long long>(resumed->steps()), dir.string().c_str(), bdem::max_threads());
  } else if (!assembly_in.empty()) {
    auto loaded = bdem::scenes::load_oedometer_assembly(assembly_in);
    const char* expected = compact_bed ? "compacted" : "inflated";
    if (loaded.second != expected)
      throw bdem::InvalidParameter("invalid parameter '--assembly-in': stage '" + loaded.second + "' (expected " + expected +
                                   (compact_bed ? "; an inflated bed needs --compact-bed=false)" : " with --compact-bed=false)"));
    a = std::move(loaded.first);
    p.bed.stones = a.stone_volume.size();
    for (const std::string& d : bdem::scenes::apply_oedometer_recipe(a, p.bed)) say("sleeper: stones of the bed: %s\n", d.c_str());
    if (cli.was_set("--strength-scale") && a.strength_scale != p.bed.strength_scale) {
      say("sleeper: bond strengths rescaled from the bed's strength scale %g to --strength-scale %g\n", a.strength_scale,
          p.bed.strength_scale);
      bdem::scenes::rescale_oedometer_strengths(a, p.bed.strength_scale);
    }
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
  if (!resumed) rs.bed_wall_seconds = since();
  const double t_bed = rs.bed_wall_seconds;

  // summary keys of the bed (both indentations)
  auto bed_summary = [&](bdem::io::JsonSummary& js) {
    js.set("scene", "sleeper");
    js.set("version", bdem::version_string);
    js.set("seed", static_cast<long long>(common.seed));
    js.set("assembly_in", assembly_in);
    js.set("stones", static_cast<long long>(p.bed.stones));
    js.set("target_particles_per_stone", static_cast<long long>(p.bed.stone.particles));
    js.set("stone_particles_mean", a.stone_particles_mean);
    js.set("mean_stone_equivalent_diameter_m", a.mean_stone_diameter);
    js.set("particles", static_cast<long long>(a.system.size()));
    js.set("box_length_m", a.box_length());
    js.set("box_width_m", a.width);
    js.set("mean_radius_m", a.mean_radius);
    js.set("generation_method", std::string(bdem::scenes::to_string(a.generation)));
    if (assembly_in.empty()) {
      bdem::app::add_rigid_phase_summary(js, "sediment_", sed);
      bdem::app::add_inflation_summary(js, infl);  // zeros when the bed was sedimented
      js.set("compaction_at_rest", comps.stiff.at_rest);
      // the packing the indentation starts from: at the compaction stress, or as inflated
      const auto& packing = compact_bed ? comps.soft_packing : infl.phase.packing;
      js.set("solid_fraction", packing.solid_fraction);
      js.set("stones_per_side", packing.stones_per_side);
      js.set("coordination", packing.coordination);
    }
    js.set("bed_compacted", compact_bed);
    js.set("bed_wall_seconds", t_bed);
    js.set("param_box_length_ratio", p.bed.box_length_ratio);
    js.set("param_strength_scale", a.strength_scale);
    js.set("param_compaction_stress_pa", p.bed.compaction_stress);
    js.set("param_unload_fraction", p.bed.unload_fraction);
    js.set("compaction_lid_stress_pa", comps.stiff.lid_stress);
  };
  // summary keys of the indentation (both)
  auto loading_summary = [&](bdem::io::JsonSummary& js, const bdem::scenes::SleeperResult& res) {
    js.set("rigid_stones", o.rigid_stones);
    js.set("bed_height_m", res.h0);
    js.set("top_after_settling_m", res.top_after_settling);
    js.set("sleeper_length_m", res.sleeper_length);
    js.set("sleeper_width_m", res.sleeper_width);
    js.set("sleeper_start_m", res.sleeper_start);
    js.set("sleeper_speed_m_per_s", res.sleeper_speed);
    js.set("contact_stiffness_n_per_m", res.contact_stiffness);
    js.set("wall_stiffness_n_per_m", res.wall_stiffness);
    js.set("settle_steps", static_cast<long long>(res.settle_steps));
    js.set("settled_at_rest", res.settled);
    js.set("max_stress_pa", res.max_stress);
    js.set("strain_at_max_stress", res.strain_at_max_stress);
    js.set("first_peak_found", res.first_peak_found);
    js.set("first_peak_stress_pa", res.first_peak_stress);
    js.set("first_peak_strain", res.first_peak_strain);
    js.set("final_stress_pa", res.final_stress);
    js.set("final_strain", res.samples.back().strain);
    js.set("kinetic_to_work_max", res.kinetic_to_work_max);
    js.set("max_sleeper_overlap_over_radius", res.max_sleeper_overlap);
    js.set("loading_steps", static_cast<long long>(res.loading_steps));
    js.set("stopped_by", res.stopped_by);
    js.set("time_step_s", res.time_step);
    js.set("stable_time_step_s", res.stable_time_step);
    js.set("time_step_method", res.time_step_method);
    js.set("settle_wall_seconds", res.settle_wall_seconds);
    js.set("param_sleeper_length_ratio", p.sleeper_length_ratio);
    js.set("param_sleeper_thickness_ratio", p.sleeper_thickness_ratio);
    js.set("param_wall_stiffness_factor", p.wall_stiffness_factor);
    js.set("param_strain_rate_per_s", p.strain_rate);
    js.set("param_max_strain", p.max_strain);
    js.set("param_peak_drop_fraction", p.peak_drop_fraction);
    js.set("param_peak_smooth_strain", p.peak_smooth_strain);
    js.set("param_peak_min_fraction", p.peak_min_fraction);
    js.set("threads", bdem::max_threads());
    js.set("wall_seconds", since());
  };
  const std::vector<std::string> csv_columns{"time_s", "displacement_m", "strain", "stress_pa", "floor_stress_pa", "broken_bonds",
                                             "broken_bonds_total", "kinetic_energy_j", "sleeper_work_j", "sleeper_touching",
                                             "max_sleeper_overlap_over_radius", "stone_rigid_kinetic_energy_j"};
  auto csv_row = [](bdem::io::CsvWriter& csv, const bdem::scenes::SleeperSample& s, auto... more) {
    csv.row(s.time, s.displacement, s.strain, s.stress, s.floor_stress, double(s.broken), double(s.broken_total), s.kinetic_energy, s.work,
            double(s.touching), s.max_overlap, s.rigid_kinetic_energy, more...);
  };

  // ---- or: the indentation of the rigid stones (beyond the seed) ----
  if (o.rigid_stones) {
    std::vector<std::string> columns = csv_columns;
    columns.push_back("max_particle_force_n");
    bdem::io::CsvWriter csv(dir / "loading.csv", columns);
    std::optional<bdem::app::Progress> progress;
    bdem::scenes::RigidSleeperCallbacks cb;
    cb.on_sample = [&](const bdem::scenes::SleeperSample& s, double f) { csv_row(csv, s, f); };
    const std::vector<double> stone_ids(a.stone_of.begin(), a.stone_of.end());
    auto vtk = [&](const bdem::System<double>& X) {
      auto d = bdem::io::snapshot(X);
      d.add_scalar("stone", stone_ids);
      return d;
    };
    cb.on_settled = [&](const bdem::System<double>& X) {
      bdem::io::write_vtu(dir / "vtk" / "settled.vtu", vtk(X));
      say("settled (rigid stones, friction %.3g): sleeper pressed in at %.4g m/s to %.3g %% strain\n", o.rigid.friction,
          p.strain_rate * a.lid, 100 * p.max_strain);
    };
    cb.on_progress = [&](double strain, double time) {  // per mille of the strain to go (the rigid time step varies)
      if (common.quiet) return;
      if (!progress) progress.emplace(1000, common.quiet);
      progress->update(static_cast<long long>(1000 * std::min(1.0, strain / p.max_strain)), time);
    };
    cb.on_end = [&](const bdem::System<double>& X) { bdem::io::write_vtu(dir / "vtk" / "final.vtu", vtk(X)); };
    const bdem::scenes::RigidSleeperResult rr = bdem::scenes::run_rigid_sleeper(p, o.rigid, a, cb);
    if (progress) progress->finish();
    csv.close();
    const auto& res = rr.sleeper;
    bdem::io::JsonSummary js;
    bed_summary(js);
    js.set("friction", rr.friction);
    js.set("wall_friction", p.bed.wall_friction);
    js.set("sleeper_friction", p.sleeper_face_friction());
    js.set("param_tangential_stiffness_ratio", o.rigid.tangential_stiffness_ratio);
    js.set("locked_spin", o.rigid.locked_spin);
    js.set("max_particle_force_n", rr.max_particle_force_overall);
    js.set("strain_at_max_particle_force", rr.strain_at_max_particle_force);
    js.set("mean_bond_tensile_strength_n", rr.mean_bond_tensile_strength);
    js.set("mean_bond_compressive_strength_n", rr.mean_bond_compressive_strength);
    js.set("time_step_min_s", rr.time_step_min);
    js.set("time_step_max_s", rr.time_step_max);
    js.set("rigid_wall_seconds", res.wall_seconds);
    loading_summary(js, res);
    js.write(dir / "summary.json");
    if (!common.quiet)
      std::printf("sleeper (rigid stones, friction %.3g): %zu stones, bed %.4g x %.4g x %.4g m; max stress %.4g MPa at %.3g %% strain; "
                  "first peak %s; %.4g MPa at the end (%.3g %%); largest particle force %.4g N (mean bond strengths %.4g / %.4g N); %.1f s\n",
                  rr.friction, p.bed.stones, a.box_length(), a.width, res.h0, res.max_stress / 1e6, 100 * res.strain_at_max_stress,
                  res.first_peak_found ? (std::to_string(res.first_peak_stress / 1e6) + " MPa at " + std::to_string(100 * res.first_peak_strain) +
                                          " %").c_str()
                                       : "none",
                  res.final_stress / 1e6, 100 * res.samples.back().strain, rr.max_particle_force_overall, rr.mean_bond_tensile_strength,
                  rr.mean_bond_compressive_strength, since());
    return 0;
  }

  // ---- the bonded phase (frictionless, the seed; or with friction between the stones) ----
  auto bonded_phase = [&]<class Run>() -> int {
    using Sim = typename Run::sim_type;
    std::optional<Run> run;
    OutputState so;
    if (resumed) {
      so = resumed->output;
      if constexpr (Run::frictional) run.emplace(p, a, std::move(*resumed->fsim), std::move(resumed->state));
      else run.emplace(p, a, std::move(*resumed->sim), std::move(resumed->state));
    } else {
      run.emplace(p, a);
    }
    bdem::io::CsvWriter csv(dir / "loading.csv", csv_columns);
    std::optional<bdem::app::Progress> progress;
    std::optional<bdem::io::VtkSeries> vtk, vtk_walls;
    if (common.vtk_every > 0) {
      vtk.emplace(dir / "vtk", "sleeper");
      vtk_walls.emplace(dir / "vtk", "walls");
    }
    if (vtk && resumed) {
      vtk->resume(so.vtk_times);
      vtk_walls->resume(so.vtk_times);
    }
    const auto write_walls = [](const std::filesystem::path& file, const Sim& sim) {
      bdem::io::write_vtu(file, bdem::io::walls_vtk(sim.walls(), sim.system(), 0.02));
    };
    typename Run::callbacks cb;
    cb.on_sample = [&](const bdem::scenes::SleeperSample& s) { csv_row(csv, s); };
    if (resumed)
      for (const auto& s : run->state().res.samples) cb.on_sample(s);  // the rows written before the checkpoint
    cb.on_settled = [&](const Sim& sim) {
      bdem::io::write_vtu(dir / "vtk" / "settled.vtu", bdem::scenes::aggregate_vtk(sim, a));
      write_walls(dir / "vtk" / "walls_settled.vtu", sim);
      say("settled: %zu bonds broken, dt %.3g s; sleeper at %.4g m, pressed in at %.4g m/s to %.3g %% strain\n", sim.break_log().size(),
          double(sim.time_step()), double(sim.walls()[sim.walls().find("sleeper")].point.z()) - 0.5 * p.sleeper_thickness_ratio * a.lid,
          p.strain_rate * a.lid, 100 * p.max_strain);
    };
    cb.on_step = [&](const Sim& sim, bool loading) {
      if (vtk && so.calls % common.vtk_every == 0) {
        vtk->write(sim.time(), bdem::scenes::aggregate_vtk(sim, a));
        vtk_walls->write(sim.time(), bdem::io::walls_vtk(sim.walls(), sim.system(), 0.02));
        so.vtk_times.push_back(sim.time());
      }
      ++so.calls;
      if (!loading) return;
      if (!common.quiet) {
        if (!progress) progress.emplace(static_cast<long long>(p.max_strain / p.strain_rate / double(sim.time_step())) + 1, common.quiet);
        progress->update(so.loading_calls, sim.time());
      }
      ++so.loading_calls;
    };
    cb.on_end = [&](const Sim& sim) {
      bdem::io::write_vtu(dir / "vtk" / "final.vtu", bdem::scenes::aggregate_vtk(sim, a));
      write_walls(dir / "vtk" / "walls_final.vtu", sim);
    };
    // checkpoints of the bonded phase: every rs.checkpoint_every of its steps, and on SIGINT / SIGTERM
    const auto checkpoint = [&] {
      bdem::io::CheckpointSections extra;
      RunState now = rs;
      now.wall_before = since();
      auto w = extra.add("sleeper/run");
      now.write(w);
      auto wa = extra.add("sleeper/assembly");
      bdem::scenes::write_oedometer_assembly(wa, a, compact_bed ? "compacted" : "inflated");
      auto wg = extra.add("sleeper/generation");
      gen.write(wg);
      auto wt = extra.add("sleeper/test");
      run->state_for_checkpoint().write(wt);
      auto wo = extra.add("sleeper/output");
      so.write(wo);
      return bdem::app::write_checkpoint(dir, static_cast<long long>(run->sim().steps()), run->sim(), extra);
    };
    bdem::app::install_interrupt_handlers();
    while (!run->finished()) {
      run->advance(cb);
      if (run->finished()) break;
      const auto step = static_cast<long long>(run->sim().steps());
      if (const auto file = bdem::app::checkpoint_after_step(step, rs.checkpoint_every, checkpoint)) {
        if (progress) progress->finish();
        csv.close();
        std::cerr << bdem::app::interrupt_message("sleeper", step, *file);
        return bdem::app::interrupted_exit_code();
      }
    }
    const bdem::scenes::SleeperResult res = run->finish(cb);
    if (progress) progress->finish();
    csv.close();

    bdem::io::JsonSummary js;
    bed_summary(js);
    js.set("bonds", static_cast<long long>(a.bonds.size()));
    js.set("breakable_bonds", static_cast<long long>(res.breakable_bonds));
    js.set("broken_in_settling", static_cast<long long>(res.broken_in_settling));
    js.set("broken_bonds_loading", static_cast<long long>(res.broken_loading));
    js.set("broken_bonds_total", static_cast<long long>(res.broken_total));
    js.set("compressive_failure_fraction", res.broken_total ? double(res.compressive_total) / double(res.broken_total) : 0.0);
    js.set("breaks_under_sleeper_fraction", res.breaks_under_sleeper_fraction);
    js.set("sleeper_footprint_fraction", res.footprint_fraction);
    js.set("stones_intact_fraction", res.stones_intact_fraction);
    js.set("fragments", static_cast<long long>(res.fragments));
    js.set("fragments_over_10_particles", static_cast<long long>(res.fragments_over_10));
    js.set("largest_fragment_fraction", res.largest_fragment_fraction);
    js.set("stone_rigid_kinetic_to_work_max", res.rigid_kinetic_to_work_max);
    js.set("steps", static_cast<long long>(res.settle_steps + res.loading_steps));  // of the bonded phase
    js.set("critical_time_step_s", res.critical_time_step);
    js.set("bonded_wall_seconds", res.wall_seconds);
    js.set("param_dt_fraction", p.bed.stone.rock.dt_fraction);
    js.set("friction", p.bed.bonded_friction);  // between the stones' unbonded and broken pairs, spheres without spin
    js.set("wall_friction", p.bed.wall_friction);  // at the box walls and the floor (and the sleeper, unless --sleeper-friction)
    js.set("sleeper_friction", p.sleeper_face_friction());  // at the sleeper's faces
    js.set("param_tangential_stiffness_ratio", p.bed.bonded_tangential_stiffness_ratio);
    loading_summary(js, res);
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
  };
  if (p.bed.bonded_friction > 0) return bonded_phase.template operator()<bdem::scenes::SleeperFrictionRun>();
  return bonded_phase.template operator()<bdem::scenes::SleeperRun>();
}
}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("sleeper", [&] { return run(argc, argv); });
}
