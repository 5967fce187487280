// rock_test: laboratory tests on the seed's bonded granular solid (seed section 2.3):
// unconfined compression, Brazilian disc, triaxial compression, direct tension (--test tension:
// the ends of the prism or cylinder gripped and pulled apart), and the Mohr-Coulomb friction
// angles from an unconfined and two confined tests on the same specimen.
//
//   build/examples/rock_test --test uniaxial --out out/ucs --threads 1
//   build/examples/rock_test --test brazilian --out out/bts
//   build/examples/rock_test --test triaxial --confinement 10e6 --out out/tri10
//   build/examples/rock_test --test tension --out out/tension
//   build/examples/rock_test --test friction --out out/friction
//
// Writes OUT/summary.json (one flat object, SI units), OUT/stress_strain.csv (friction: also
// OUT/stress_strain_triaxial_1mpa.csv and OUT/stress_strain_triaxial_10mpa.csv) and, with
// --vtk-every N, OUT/vtk/rock_test.pvd (particles with their broken-bond counts) and
// OUT/vtk/rock_test_walls.pvd (the platens and lateral walls as polygons, io/wall_vtk.hpp).
// See include/bdem/scenes/rock_test.hpp for the definitions of every reported quantity.
//
// Checkpoints (docs/checkpoint.md): --checkpoint-every N writes OUT/checkpoint-STEP.bin every N
// steps of the test (relaxation and loading), SIGINT or SIGTERM writes one and stops (exit
// status 128 + signal), and
//   build/examples/rock_test --restart out/ucs/checkpoint-20000.bin
// continues that test to the end of its original command (the specimen is not built again),
// in the checkpoint's folder unless --out is given; its summary (timings aside), CSV files and
// VTK series equal those of the uninterrupted run, also with shear bonds or friction (the
// checkpoint holds their elongations and contact histories). Not with --test friction (three tests on one
// specimen): it refuses --checkpoint-every.
#include <bdem/app/checkpointing.hpp>
#include <bdem/app/cli.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/io/packing.hpp>
#include <bdem/io/system_vtk.hpp>
#include <bdem/io/wall_vtk.hpp>
#include <bdem/scenes/rock_test.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace {

using bdem::scenes::RockParams;
using bdem::scenes::RockResult;
using bdem::scenes::RockTestKind;
using bdem::scenes::RockTestRun;

struct Output {
  std::filesystem::path dir;
  long long vtk_every = 0;
  bool quiet = false;
};

/// Every flag of the program.
struct Options {
  RockParams p;
  bdem::app::CommonOptions common;
  std::string test = "uniaxial", shape = "prism", save_packing, load_packing;
  std::string time_step_method = bdem::scenes::to_string(bdem::scenes::RockParams{}.time_step_method);
  bdem::app::CheckpointOptions ck;
};

const char* const description =
    "Laboratory tests on the bonded granular solid of Ergenzinger et al. (2012): unconfined (uniaxial) and "
                     "triaxial compression of a prism or cylinder between platens, Brazilian disc test, direct tension between "
                     "grips, and Mohr-Coulomb "
                     "friction angles (uniaxial + triaxial at 1 and 10 MPa on the same specimen). All values in SI units.";

void define_options(bdem::app::Cli& cli, Options& o) {
  RockParams& p = o.p;
  bdem::app::CommonOptions& common = o.common;
  std::string& test = o.test;
  std::string& shape = o.shape;
  std::string& save_packing = o.save_packing;
  std::string& load_packing = o.load_packing;
  bdem::app::add_common_options(cli, common);
  const double inf = std::numeric_limits<double>::infinity();
  cli.choice("--test", test, {"uniaxial", "brazilian", "triaxial", "tension", "friction"}, "which test");
  cli.choice("--shape", shape, {"prism", "cylinder"}, "uniaxial specimen shape (triaxial and friction need a prism)");
  cli.option("--width", p.width, "m", "prism side or cylinder diameter", std::pair{1e-6, 10.0});
  cli.option("--aspect", p.aspect, "", "specimen height / width", std::pair{0.1, 20.0});
  cli.option("--disc-diameter", p.disc_diameter, "m", "Brazilian disc diameter D", std::pair{1e-6, 10.0});
  cli.option("--disc-thickness", p.disc_thickness, "m", "Brazilian disc thickness t", std::pair{1e-6, 10.0});
  cli.option("--grip-length", p.grip_length, "m",
             "tension: particles with centres within this of the lowest / highest centre are gripped, 0 = 2 x radius-max", std::pair{0.0, 10.0});
  cli.option("--radius-min", p.radius_min, "m", "smallest particle radius aimed at", std::pair{1e-9, 1.0});
  cli.option("--radius-max", p.radius_max, "m", "largest particle radius aimed at", std::pair{1e-9, 1.0});
  cli.option("--particles", p.particles, "", "particles in the packing box, 0 = from the radii (radii are scaled to fit otherwise)",
             std::pair<std::size_t, std::size_t>{0, 100000000});
  cli.option("--density", p.density, "kg/m^3", "particle density", std::pair{1e-3, 1e6});
  cli.option("--c-hat", p.c_hat, "", "desired coordination number of the radius expansion (seed Eq. 1)", std::pair{0.1, 100.0});
  cli.option("--count-wall-contacts", p.count_wall_contacts, "count wall contacts in c_n of the radius expansion");
  cli.option("--growth-rate", p.growth_rate, "1/s", "maximal normalized growth rate of the radius expansion, for particles of mean "
             "radius --packing-rate-radius", std::pair{1e-6, 1e9});
  cli.option("--packing-damping-rate", p.packing_damping_rate, "1/s", "absolute damping of the radius expansion and deflation, for "
             "particles of mean radius --packing-rate-radius", std::pair{0.0, 1e12});
  cli.option("--packing-rate-radius", p.packing_rate_radius, "m", "mean radius at which --growth-rate and --packing-damping-rate "
             "are given; both are scaled by this / the mean radius, so the packing is the same process at any particle size; "
             "0 = used as given", std::pair{0.0, 1.0});
  cli.option("--expansion-overlap", p.expansion_overlap, "", "mean overlap / radius that ends the radius expansion",
             std::pair{1e-9, 0.5});
  cli.option("--packing-overlap", p.packing_overlap, "", "mean overlap / radius after deflation (sets the prestress)",
             std::pair{1e-9, 0.5});
  cli.option("--deflation-rounds", p.deflation_rounds, "", "at most this many deflation rounds, 0 = no deflation",
             std::pair{0, 1000});
  cli.option("--packing-relax-steps", p.packing_relax_steps, "steps", "damped steps after the expansion and per deflation round",
             std::pair<std::size_t, std::size_t>{0, 100000000});
  cli.option("--bond-modulus", p.bond_modulus, "Pa", "bond modulus E_b: k = E_b pi r_b^2 / (r_i + r_j)", std::pair{1.0, 1e15});
  cli.option("--tensile-strength", p.tensile_strength, "Pa", "bond tensile strength (stress over pi r_b^2)", std::pair{1e-3, 1e13});
  cli.option("--compressive-strength", p.compressive_strength, "Pa", "bond compressive strength (stress over pi r_b^2)",
             std::pair{1e-3, 1e13});
  cli.option("--alpha", p.alpha, "", "progressive failure weight alpha (seed Eq. 3)", std::pair{0.0, 1e3});
  cli.option("--b", p.b, "", "progressive failure maximal exponent b (seed Eq. 3)", std::pair{0.0, 1e3});
  cli.option("--cluster-fraction", p.cluster_fraction, "", "share of particles in unbreakable clusters", std::pair{0.0, 1.0});
  cli.option("--cluster-stiffness-factor", p.cluster_stiffness_factor, "", "intracluster / ordinary bond stiffness",
             std::pair{1.0, 1e3});
  cli.option("--max-cluster-size", p.max_cluster_size, "", "particles per cluster, 0 = no limit but --cluster-shells",
             std::pair{0, 1000000});
  cli.option("--cluster-shells", p.cluster_shells, "", "a cluster takes the free particles up to this many bonds from its seed",
             std::pair{1, 1000});
  cli.option("--damping-ratio", p.damping_ratio, "", "damping ratio of bonds, contacts and platens", std::pair{0.0, 0.99});
  cli.option("--bond-gap", p.bond_gap, "", "also bond pairs with centre distance < (1 + this) (r_i + r_j)", std::pair{0.0, 1.0});
  cli.option("--prestress-fraction", p.prestress_fraction, "",
             "bond rest length = d0 + f (r_i + r_j - d0); 1 = touching distance (seed), 0 = stress free (needs BondStore::rest_length)",
             std::pair{0.0, 1.0});
  cli.option("--bond-shear-stiffness-ratio", p.bond_shear_stiffness_ratio, "",
             "beyond the seed: k_t / k of a tangential spring at each bond's contact point (shear bonds, spinning spheres), "
             "0 = central bonds (the seed); needs --time-step-method guard", std::pair{0.0, 10.0});
  cli.option("--bond-cohesion-ratio", p.bond_cohesion_ratio, "",
             "shear bonds: shear strength at zero normal force / the bond's tensile strength", std::pair{1e-9, 1e6});
  cli.option("--bond-friction", p.bond_friction, "",
             "shear bonds: mu_b of the Mohr-Coulomb shear criterion (strength C + mu_b F_n in compression)", std::pair{0.0, 100.0});
  cli.option("--friction", p.friction, "",
             "beyond the seed: Coulomb friction coefficient of unbonded and broken pairs, 0 = frictionless (the seed); "
             "needs --time-step-method guard", std::pair{0.0, 10.0});
  cli.option("--contact-tangential-stiffness-ratio", p.contact_tangential_stiffness_ratio, "",
             "frictional contacts: k_t / k", std::pair{1e-9, 1.0});
  cli.option("--jaw-angle", p.jaw_angle_deg, "deg",
             "Brazilian: 0 = flat platens; > 0 = conforming rigid jaws over this half angle of the disc's surface at each end",
             std::pair{0.0, 45.0});
  cli.option("--touching-planes", p.touching_planes,
             "start the platens and face planes at the outermost particle surfaces (no initial overlap), not at the packing box");
  cli.option("--spatial-order", p.spatial_order,
             "put the specimen's particles in Morton order when it is built (changes the order of the sums, not the specimen)");
  cli.option("--contact-stiffness", p.contact_stiffness, "N/m",
             "stiffness of unbonded (broken) pairs, 0 = mean breakable bond stiffness", std::pair{0.0, 1e15});
  cli.option("--platen-stiffness", p.platen_stiffness, "N/m", "platen contact stiffness, 0 = factor x mean bond stiffness",
             std::pair{0.0, 1e15});
  cli.option("--platen-stiffness-factor", p.platen_stiffness_factor, "", "platen / mean bond stiffness when --platen-stiffness is 0",
             std::pair{1e-6, 1e6});
  cli.option("--strain-rate", p.strain_rate, "1/s", "axial strain rate (platen velocity = rate x height)", std::pair{1e-9, 1e4});
  cli.option("--confinement", p.confinement, "Pa", "lateral confining stress of --test triaxial", std::pair{0.0, 1e10});
  cli.option("--preload", p.preload, "Pa", "uniaxial/Brazilian: top platen servo target while relaxing, < 0 = platen fixed",
             std::pair{-1.0, 1e10});
  cli.option("--dt-fraction", p.dt_fraction, "", "time step / stable step of --time-step-method", std::pair{1e-6, 1.0});
  cli.choice("--time-step-method", o.time_step_method, {"guard", "spectral"},
             "stable step that --dt-fraction applies to: guard = Gershgorin bound (critical_time_step), spectral = Lanczos bound "
             "with the allowance for contacts that may form, recomputed when loading starts and as bonds break");
  cli.option("--spectral-recheck-fraction", p.spectral_recheck_fraction, "",
             "spectral: recompute the step each time this fraction of the bonds more has broken", std::pair{1e-6, 1.0});
  cli.option("--skin", p.skin_fraction, "", "Verlet skin of the test / mean particle radius", std::pair{1e-4, 100.0});
  cli.option("--max-contacts", p.max_contacts, "", "unbonded contacts per particle assumed by the time-step bound",
             std::pair{1, 1000});
  cli.option("--relax-steps", p.relax_steps, "steps", "damped steps before loading", std::pair<std::size_t, std::size_t>{0, 100000000});
  cli.option("--relax-damping-rate", p.relax_damping_rate, "1/s", "absolute damping while relaxing, 0 = pi sqrt(E_b/rho) / H",
             std::pair{0.0, 1e12});
  cli.option("--servo-gain", p.servo_gain, "", "relaxation factor of the lateral stress servo", std::pair{1e-9, 1.0});
  cli.option("--servo-max-velocity", p.servo_max_velocity, "m/s", "speed limit of servo-controlled planes", std::pair{1e-12, 1e3});
  cli.option("--drop-fraction", p.drop_fraction, "", "failed once the stress falls below this x peak", std::pair{1e-6, 0.999999});
  cli.option("--class-ii-strain-ratio", p.class_ii_strain_ratio, "", "class II if the drop happens within this x strain at peak",
             std::pair{1e-9, 100.0});
  cli.option("--post-failure-strain-ratio", p.post_failure_strain_ratio, "", "strain loaded after the drop, x strain at peak",
             std::pair{0.0, 100.0});
  cli.option("--max-post-peak-ratio", p.max_post_peak_ratio, "", "stop at strain > strain at peak x (1 + this) without a drop",
             std::pair{1e-9, 1000.0});
  cli.option("--min-peak-strain", p.min_peak_strain, "", "a peak counts for failure and stop only beyond this strain ...",
             std::pair{0.0, 1.0});
  cli.option("--early-peak-break-fraction", p.early_peak_break_fraction, "",
             "... or before it once this share of the bonds broke since the peak", std::pair{1e-9, 1.0});
  cli.option("--max-strain", p.max_strain, "", "hard strain limit", std::pair{1e-9, 0.9});
  cli.option("--max-steps", p.max_steps, "steps", "hard limit of loading steps", std::pair<std::size_t, std::size_t>{1, 1000000000000});
  cli.option("--sample-every", p.sample_every, "steps", "steps between samples (CSV rows)",
             std::pair<std::size_t, std::size_t>{1, 1000000000});
  cli.option("--save-packing", save_packing, "file", "write the packing (before carving) to this file");
  cli.option("--load-packing", load_packing, "file",
             "use this packing (bdem packing v1, box [0, L] of the test) instead of a new radius expansion");
  (void)inf;
  bdem::app::add_checkpoint_options(cli, o.ck);
}

/// The checks of a parsed command line beyond the ranges of the single flags.
void check_options(const bdem::app::Cli& cli, Options& o) {
  RockParams& p = o.p;
  const std::string& test = o.test;
  p.shape = o.shape == "cylinder" ? bdem::scenes::SpecimenShape::cylinder : bdem::scenes::SpecimenShape::prism;
  p.time_step_method = bdem::scenes::time_step_method_from_string(o.time_step_method);
  if ((test == "triaxial" || test == "friction") && o.shape != "prism")
    throw bdem::app::CliError("--test " + test + " needs --shape prism (the confining planes are flat)");
  if (test == "triaxial" && !(p.confinement > 0)) throw bdem::app::CliError("--test triaxial needs --confinement > 0 (Pa)");
  if (test != "triaxial" && cli.was_set("--confinement"))
    throw bdem::app::CliError("--confinement applies to --test triaxial only (friction uses 1 and 10 MPa)");
  if (test != "brazilian" && p.jaw_angle_deg > 0)
    throw bdem::app::CliError("--jaw-angle applies to --test brazilian only (the jaws load a disc)");
  if (p.beyond_seed_contacts()) {
    if (p.time_step_method != bdem::scenes::TimeStepMethod::guard)
      throw bdem::app::CliError("--bond-shear-stiffness-ratio > 0 or --friction > 0 need --time-step-method guard (the spectral "
                                "step models central springs only)");
  }
  if (test == "friction" && o.ck.every > 0)
    throw bdem::app::CliError("--checkpoint-every is not supported with --test friction (three tests in a row on one specimen); "
                              "run --test uniaxial and --test triaxial --confinement 1e6 / 10e6 one by one to checkpoint them");
  p.validate();
}

/// The program's own state of one test's output files, saved in checkpoints (section
/// "rock_test/output"): the VTK snapshots so far and the rows of the breaks CSV so far (its
/// rows are the Simulator's break log in order, the first breaks_relax of them written while
/// relaxing; the stress-strain rows are the test's samples).
struct TestOutput {
  long long vtk_step = 0;            ///< on_step calls so far (the VTK counter)
  std::vector<double> vtk_times;     ///< s, times of the VTK snapshots so far
  std::uint64_t breaks_written = 0;  ///< rows of the breaks CSV
  std::uint64_t breaks_relax = 0;    ///< of which written while relaxing (column loading = 0)

  void write(bdem::io::StateWriter& w) const {
    w.put(vtk_step); w.put(vtk_times); w.put(breaks_written); w.put(breaks_relax);
  }
  void read(bdem::io::StateReader& r) {
    r.get(vtk_step); r.get(vtk_times); r.get(breaks_written); r.get(breaks_relax);
    r.expect_end();
  }
};

/// Everything else a restart needs (section "rock_test/run"): the original command line (the
/// parameters are parsed from it again), the checkpoint interval in force and the wall time.
struct RunState {
  std::vector<std::string> args;   ///< argv[1..] of the original command
  /// "--flag=value" of every option the original command left at its default (Cli::unset_values),
  /// so a build with other defaults restarts the same run; empty in older checkpoints
  std::vector<std::string> resolved;
  long long checkpoint_every = 0;
  double wall_before = 0;          ///< s of wall-clock time spent before this process (packing included)

  void write(bdem::io::StateWriter& w) const {
    w.put(args); w.put(checkpoint_every); w.put(wall_before); w.put(resolved);
  }
  void read(bdem::io::StateReader& r) {
    r.get(args); r.get(checkpoint_every); r.get(wall_before);
    resolved.clear();
    if (r.remaining() > 0) r.get(resolved);  // absent in checkpoints written before 2026-12-22
    r.expect_end();
  }
};

/// Runs (or, with `resumed`, continues) one test, writing its CSV files (and VTK series)
/// under out.dir. after_step, if set, is called after every step; when it returns false the
/// test stops there and run_one returns nothing (the CSV files then hold the rows so far).
template <class Run>
std::optional<RockResult> run_one(Run& run, const std::vector<std::int32_t>& cluster_ids, const Output& out,
                                  const std::string& csv_name, const std::string& vtk_name, TestOutput& to, bool resumed,
                                  const std::function<bool()>& after_step = {}) {
  bdem::io::CsvWriter csv(out.dir / csv_name, {"time_s", "strain", "stress_pa", "broken_bonds", "compressive_breaks",
                                               "kinetic_energy_j", "stress_top_pa", "stress_bottom_pa", "lateral_stress_pa"});
  std::string base = csv_name.substr(0, csv_name.size() - 4);
  bdem::io::CsvWriter breaks(out.dir / ("breaks" + base.substr(std::string("stress_strain").size()) + ".csv"),
                             {"time_s", "loading", "x_m", "y_m", "z_m", "compression", "force_n", "strength_n", "i", "j", "shear"});
  const auto sample_row = [&](const bdem::scenes::RockSample& s) {
    csv.row(s.time, s.strain, s.stress, double(s.broken), double(s.compressive), s.kinetic_energy, s.stress_top,
            s.stress_bottom, s.lateral_stress);
  };
  const auto break_row = [&](const bdem::BreakEvent& ev, bool loading) {
    breaks.row(ev.time, loading ? 1 : 0, ev.position.x(), ev.position.y(), ev.position.z(),
               ev.mode == bdem::BreakMode::compression ? 1 : 0, ev.force, ev.strength, double(ev.i), double(ev.j),
               ev.mode == bdem::BreakMode::shear ? 1 : 0);
  };
  std::optional<bdem::io::VtkSeries> vtk, vtk_walls;
  if (out.vtk_every > 0) {
    vtk.emplace(out.dir / "vtk", vtk_name);
    vtk_walls.emplace(out.dir / "vtk", vtk_name + "_walls");
  }
  if (resumed) {
    // the rows and snapshots written before the checkpoint
    for (const auto& s : run.state().res.samples) sample_row(s);
    const auto& log = run.sim().break_log();
    for (std::uint64_t k = 0; k < to.breaks_written && k < log.size(); ++k) break_row(log[k], k >= to.breaks_relax);
    if (vtk) {
      vtk->resume(to.vtk_times);
      vtk_walls->resume(to.vtk_times);
    }
  }
  std::vector<double> cluster(cluster_ids.begin(), cluster_ids.end());
  bdem::scenes::BasicRockCallbacks<typename Run::RockSim> cb;
  cb.on_sample = sample_row;
  cb.on_step = [&](const typename Run::RockSim& sim, bool loading) {
    const auto& log = sim.break_log();
    for (; to.breaks_written < log.size(); ++to.breaks_written) break_row(log[to.breaks_written], loading);
    if (!loading) to.breaks_relax = to.breaks_written;
    if (vtk) {
      if (to.vtk_step++ % out.vtk_every != 0) return;
      auto d = bdem::io::snapshot(sim.system());
      const auto& B = sim.bonds();
      std::vector<double> nb(sim.system().size());
      for (std::size_t i = 0; i < nb.size(); ++i) nb[i] = B.initial_count(bdem::Index(i)) - B.count(bdem::Index(i));
      d.add_scalar("broken_bonds", nb);
      d.add_scalar("cluster", cluster);
      vtk->write(sim.time(), d);
      vtk_walls->write(sim.time(), bdem::io::walls_vtk(sim.walls(), sim.system(), 0.25));
      to.vtk_times.push_back(sim.time());
    }
  };
  const RockTestKind kind = run.state().kind;
  const RockParams& p = run.params();
  if (!out.quiet && !resumed)
    std::cerr << "rock_test: " << bdem::scenes::to_string(kind)
              << (kind == RockTestKind::triaxial ? " at " + std::to_string(p.confinement / 1e6) + " MPa" : std::string())
              << ", " << run.sim().system().size() << " particles, " << run.sim().bonds().size() << " bonds\n";
  while (!run.finished()) {
    run.advance(cb);
    if (after_step && !after_step()) {
      csv.close();
      breaks.close();
      return std::nullopt;
    }
  }
  const RockResult r = run.finish();
  csv.close();
  breaks.close();
  if (!out.quiet)
    std::fprintf(stderr, "  relaxation: %zu breaks (%zu compressive); bond stress percentiles 1/50/99 %%: %.4g / %.4g / %.4g MPa\n",
                 r.broken_before_loading, r.compressive_before_loading, r.bond_stress_p01 / 1e6, r.bond_stress_p50 / 1e6,
                 r.bond_stress_p99 / 1e6);
  if (!out.quiet)
    std::fprintf(stderr, "  peak %.4g MPa at strain %.4g, E %.4g GPa, sigma0 %.4g MPa, %zu breaks (%.0f %% compressive, %.0f %% shear), "
                         "%s, %zu + %zu steps, %.1f s\n",
                 r.peak_stress / 1e6, r.strain_at_peak, r.youngs_modulus / 1e9, r.initial_stress / 1e6, r.broken_bonds,
                 100 * r.compressive_failure_fraction, 100 * r.shear_failure_fraction, r.stopped_by.c_str(), r.relax_steps,
                 r.loading_steps, r.wall_seconds);
  return r;
}

/// Parses a saved command line into `o` (as the original run did) and checks it.
void parse_saved(const std::vector<std::string>& args, const std::vector<std::string>& resolved, Options& o) {
  bdem::app::Cli cli("rock_test", description);
  define_options(cli, o);
  bdem::app::parse_saved_command(cli, args, resolved);
  check_options(cli, o);
}

int run(int argc, char** argv) {
  Options o;
  o.common.out = "out/rock_test";
  bdem::app::Cli cli("rock_test", description);
  define_options(cli, o);
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;

  RunState rs;
  std::optional<RockTestRun> single;  // the test of a single-test run (checkpointed)
  std::optional<bdem::scenes::RockShearTestRun> single_shear;  // the same with shear bonds or friction (checkpointed as well)
  bdem::scenes::Specimen<double> sp;
  TestOutput to;
  const bool restarting = o.ck.restarting();
  if (restarting) {
    // Everything comes from the checkpoint; nothing is written before it was read successfully.
    bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet", "--checkpoint-every"});
    // the configuration of the saved Simulator: the seed's central bonds, or shear bonds / friction
    bool shear = false;
    try {
      shear = bdem::io::read_checkpoint_file(o.ck.restart, 0, "").fingerprint ==
              bdem::io::checkpoint_fingerprint<bdem::scenes::RockShearSim>();
    } catch (const bdem::Error&) {
      // unreadable: load_checkpoint below says why
    }
    Options saved;
    saved.common.out = "out/rock_test";
    const auto restore = [&]<class Sim>(Sim sim, auto& target) {
      bdem::scenes::RockTestState st;
      try {
        const auto extra = bdem::io::load_checkpoint(o.ck.restart, sim);
        auto r = extra.reader("rock_test/run");
        rs.read(r);
        auto rsp = extra.reader("rock_test/specimen");
        bdem::scenes::read_specimen_info(rsp, sp);
        auto rt = extra.reader("rock_test/test");
        st.read(rt);
        auto ro = extra.reader("rock_test/output");
        to.read(ro);
        parse_saved(rs.args, rs.resolved, saved);
      } catch (const bdem::Error& e) {
        throw bdem::app::CliError(std::string("--restart: ") + e.what());
      }
      if (saved.p.beyond_seed_contacts() != shear)
        throw bdem::app::CliError("--restart: the checkpoint's Simulator does not match its command line (shear bonds or friction)");
      bdem::app::keep_restart_settings(cli, o, saved, rs.checkpoint_every);
      o = saved;
      target.emplace(o.p, std::move(sim), std::move(st));
    };
    if (shear)
      restore(bdem::scenes::RockShearSim(bdem::System<double, true>{},
                                         {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0, 0.0}}),
              single_shear);
    else
      restore(bdem::scenes::RockSim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}}),
              single);
  } else {
    check_options(cli, o);
    rs.args.assign(argv + 1, argv + argc);
    rs.resolved = cli.unset_values();
    rs.checkpoint_every = o.ck.every;
  }
  const RockParams& p = o.p;
  const std::string& test = o.test;
  const auto& common = o.common;

  Output out{common.out, common.vtk_every, common.quiet};
  bdem::io::ensure_output_directory(out.dir);
  bdem::set_threads(common.threads);
  std::mt19937_64 rng(common.seed);
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall_total = [&] { return rs.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  const RockTestKind kind = test == "brazilian" ? RockTestKind::brazilian
                            : test == "triaxial" ? RockTestKind::triaxial
                            : test == "tension"  ? RockTestKind::tension
                                                 : RockTestKind::uniaxial;
  if (!restarting) {
    bdem::scenes::RockPacking<double> pk;
    if (!o.load_packing.empty()) {
      const auto f = bdem::io::read_packing(o.load_packing);
      pk.box_lo = f.box_lo;
      pk.box_hi = f.box_hi;
      for (std::size_t i = 0; i < f.x.size(); ++i) pk.system.add(f.x[i], f.r[i], p.density);
    } else {
      pk = bdem::scenes::make_rock_packing<double>(p, kind, rng);
    }
    if (!o.save_packing.empty()) {
      bdem::io::Packing f;
      f.box_lo = pk.box_lo;
      f.box_hi = pk.box_hi;
      f.x = pk.system.x;
      f.r = pk.system.radius;
      bdem::io::write_packing(o.save_packing, f);
    }
    sp = bdem::scenes::make_specimen_from<double>(p, kind, pk, rng);
    if (!common.quiet)
      std::fprintf(stderr, "rock_test: packing of %zu particles (%s after %zu steps, %.1f s), specimen %zu particles, %zu bonds, "
                           "bond coordination %.3f (bulk %.3f; packing: interior %.3f, mean overlap %.3g, %d deflation rounds), %zu clusters, mean radius %.4g m\n",
                   sp.packing_particles, bdem::to_string(sp.packing_stop), sp.packing_steps, sp.packing_wall_seconds,
                   sp.system.size(), sp.bonds.size(), sp.bond_coordination, sp.interior_bond_coordination, sp.packing.interior_mean_coordination,
                   sp.packing.mean_overlap, sp.deflation_rounds, sp.clusters, sp.mean_radius);
    if (test != "friction") {
      if (p.beyond_seed_contacts()) single_shear.emplace(p, kind, sp);
      else single.emplace(p, kind, sp);
    }
  } else if (!common.quiet) {
    std::cerr << "rock_test: restarting " << test << " from " << o.ck.restart << " at step "
              << (single ? single->sim().steps() : single_shear->sim().steps()) << ", output in " << out.dir.string() << ", "
              << bdem::max_threads() << " threads\n";
  }

  bdem::io::JsonSummary js;
  js.set("scene", "rock_test");
  js.set("test", test);
  js.set("version", bdem::version_string);
  if (single) {
    js.set("particles", static_cast<long long>(single->state().res.particles));
    js.set("bonds", static_cast<long long>(single->state().res.bonds));
  } else if (single_shear) {
    js.set("particles", static_cast<long long>(single_shear->state().res.particles));
    js.set("bonds", static_cast<long long>(single_shear->state().res.bonds));
  } else {
    js.set("particles", static_cast<long long>(sp.system.size()));
    js.set("bonds", static_cast<long long>(sp.bonds.size()));
  }

  long long steps = 0;
  double dt = 0, dtc = 0;
  // the friction test (three tests on one specimen) with the Run type of the parameters
  const auto friction_test = [&]<class Run>() {
    RockParams pu = p;
    pu.confinement = 0;
    TestOutput tu, t1o, t10o;
    Run ru(pu, RockTestKind::uniaxial, sp);
    const RockResult u = *run_one(ru, sp.cluster, out, "stress_strain.csv", "rock_test_uniaxial", tu, false);
    RockParams p1 = p, p10 = p;
    p1.confinement = 1e6;
    p10.confinement = 10e6;
    Run r1(p1, RockTestKind::triaxial, sp);
    const RockResult t1 = *run_one(r1, sp.cluster, out, "stress_strain_triaxial_1mpa.csv", "rock_test_triaxial_1mpa", t1o, false);
    Run r10(p10, RockTestKind::triaxial, sp);
    const RockResult t10 = *run_one(r10, sp.cluster, out, "stress_strain_triaxial_10mpa.csv", "rock_test_triaxial_10mpa", t10o, false);
    steps = static_cast<long long>(u.relax_steps + u.loading_steps + t1.relax_steps + t1.loading_steps + t10.relax_steps + t10.loading_steps);
    dt = u.time_step;
    dtc = u.critical_time_step;
    const double c0 = u.peak_stress;
    const double phi1 = bdem::scenes::friction_angle_deg((t1.peak_stress - c0) / 1e6);
    const double phi10 = bdem::scenes::friction_angle_deg((t10.peak_stress - c0) / 10e6);
    const double phit = bdem::scenes::friction_angle_deg((t10.peak_stress - t1.peak_stress) / 9e6);
    js.set("ucs_pa", c0);
    js.set("youngs_modulus_pa", u.youngs_modulus);
    js.set("peak_axial_stress_pa_1mpa", t1.peak_stress);
    js.set("peak_axial_stress_pa_10mpa", t10.peak_stress);
    // a non-positive envelope slope has no friction angle: reported as -90 with a flag
    js.set("friction_angle_deg_1mpa", std::isfinite(phi1) ? phi1 : -90.0);
    js.set("friction_angle_deg_10mpa", std::isfinite(phi10) ? phi10 : -90.0);
    js.set("friction_angle_deg_tangent", std::isfinite(phit) ? phit : -90.0);
    js.set("friction_angles_defined", std::isfinite(phi1) && std::isfinite(phi10) && std::isfinite(phit));
    bdem::scenes::add_result_to_summary(js, u, "uniaxial_");
    bdem::scenes::add_result_to_summary(js, t1, "triaxial_1mpa_");
    bdem::scenes::add_result_to_summary(js, t10, "triaxial_10mpa_");
    js.set("triaxial_1mpa_lateral_stress_error", t1.lateral_stress_error);
    js.set("triaxial_10mpa_lateral_stress_error", t10.lateral_stress_error);
    if (!common.quiet)
      std::printf("UCS %.4g MPa; sigma1(1 MPa) %.4g MPa, sigma1(10 MPa) %.4g MPa; friction angles %.3g deg (1 MPa), %.3g deg (10 MPa), "
                  "%.3g deg (tangent)\n",
                  c0 / 1e6, t1.peak_stress / 1e6, t10.peak_stress / 1e6, phi1, phi10, phit);
  };
  // one test without checkpoints (shear bonds or friction), its summary and its line on stdout
  const auto report = [&](const RockResult& r) {
    steps = static_cast<long long>(r.relax_steps + r.loading_steps);
    dt = r.time_step;
    dtc = r.critical_time_step;
    bdem::scenes::add_headline_to_summary(js, kind, r, sp);
    bdem::scenes::add_result_to_summary(js, r, "");
    if (!common.quiet) {
      if (kind == RockTestKind::brazilian)
        std::printf("Brazilian tensile strength %.4g MPa (peak force %.4g N)\n", r.peak_stress / 1e6, r.peak_force);
      else if (kind == RockTestKind::tension)
        std::printf("direct tensile strength %.4g MPa (peak force %.4g N), E %.4g GPa, %.0f %% compressive breaks\n",
                    r.peak_stress / 1e6, r.peak_force, r.youngs_modulus / 1e9, 100 * r.compressive_failure_fraction);
      else
        std::printf("%s peak %.4g MPa at strain %.4g, E %.4g GPa, class II %s, residual %.4g MPa, %.0f %% compressive breaks\n",
                    test.c_str(), r.peak_stress / 1e6, r.strain_at_peak, r.youngs_modulus / 1e9, r.class_ii ? "yes" : "no",
                    r.residual_stress / 1e6, 100 * r.compressive_failure_fraction);
    }
  };
  if (test == "friction") {
    if (p.beyond_seed_contacts()) friction_test.template operator()<bdem::scenes::RockShearTestRun>();
    else friction_test.template operator()<RockTestRun>();
  } else {
    // one test (central bonds, or shear bonds / friction), checkpointed every rs.checkpoint_every
    // steps and on SIGINT / SIGTERM
    const auto run_checkpointed = [&](auto& single) -> bool {
      const auto checkpoint = [&] {
        bdem::io::CheckpointSections extra;
        RunState now = rs;
        now.wall_before = wall_total();
        auto w = extra.add("rock_test/run");
        now.write(w);
        auto wsp = extra.add("rock_test/specimen");
        bdem::scenes::write_specimen_info(wsp, sp);
        auto wt = extra.add("rock_test/test");
        single.state_for_checkpoint().write(wt);
        auto wo = extra.add("rock_test/output");
        to.write(wo);
        return bdem::app::write_checkpoint(out.dir, static_cast<long long>(single.sim().steps()), single.sim(), extra);
      };
      std::optional<std::filesystem::path> stopped_at;
      const auto after_step = [&]() -> bool {
        if (single.finished()) return true;
        stopped_at = bdem::app::checkpoint_after_step(static_cast<long long>(single.sim().steps()), rs.checkpoint_every, checkpoint);
        return !stopped_at;
      };
      bdem::app::install_interrupt_handlers();
      const auto res = run_one(single, sp.cluster, out, "stress_strain.csv", "rock_test", to, restarting, after_step);
      if (!res) {
        std::cerr << bdem::app::interrupt_message("rock_test", static_cast<long long>(single.sim().steps()), *stopped_at);
        return false;
      }
      report(*res);
      return true;
    };
    if (!(single ? run_checkpointed(*single) : run_checkpointed(*single_shear))) return bdem::app::interrupted_exit_code();
  }
  const double wall_s = wall_total();
  js.set("steps", steps);
  js.set("time_step_s", dt);
  js.set("critical_time_step_s", dtc);
  js.set("wall_seconds", wall_s);
  js.set("threads", bdem::max_threads());
  js.set("seed", static_cast<long long>(common.seed));
  bdem::scenes::add_specimen_to_summary(js, sp);
  js.set("packing_loaded_from", o.load_packing);
  bdem::scenes::add_params_to_summary(js, p, sp);
  js.write(out.dir / "summary.json");
  if (!common.quiet) std::printf("output: %s/summary.json\n", out.dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("rock_test", [&] { return run(argc, argv); });
}
