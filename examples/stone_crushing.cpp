// stone_crushing: angular ballast stones cut from the bonded granite and crushed between two
// parallel platens (seed sections 3 and 4, Table 2, Fig. 6).
//
//   build/examples/stone_crushing                          one stone of ~700 particles
//   build/examples/stone_crushing --stones 20 --particles 700 --out out/series700
//
// One stone: OUT/summary.json (flat, SI units), OUT/force_displacement.csv, OUT/breaks.csv,
// OUT/vtk/stone_initial.vtu (after placement, with the distance from the stone centre, cf.
// Fig. 4) and OUT/vtk/stone_final.vtu (broken bonds and fragment per particle), with the platens
// as polygons in OUT/vtk/platens_initial.vtu and platens_final.vtu (io/wall_vtk.hpp: their force
// and velocity per cell); --vtk-every N adds the series OUT/vtk/stone_crushing.pvd and
// OUT/vtk/platens.pvd.
// A series (--stones M > 1): every stone in OUT/stone_KK/ as above (without VTK series), and
// OUT/summary.json with the Weibull analysis (seed Eq. 5) of sigma_char, p_min and p_avg,
// OUT/series.csv (one row per stone) and OUT/weibull.csv (the points of the Weibull plot).
// scripts/plot_stone_crushing.py draws the force-displacement curve or the Weibull plot as PNG.
// Stone k of a series uses the random seed `--seed` + k; stones run in parallel, one thread each.
// See include/bdem/scenes/stone_crushing.hpp for the definition of every reported quantity.
//
// Checkpoints (docs/checkpoint.md), single stones only: --checkpoint-every N writes
// OUT/checkpoint-STEP.bin every N steps of the test (relaxation and loading), SIGINT or SIGTERM
// writes one and stops (exit status 128 + signal), and
//   build/examples/stone_crushing --restart out/stone_crushing/checkpoint-20000.bin
// continues that test to the end of its original command (the stone is not cut and placed
// again), in the checkpoint's folder unless --out is given; its summary (timings aside), CSV
// files and VTK output equal those of the uninterrupted run. A series (--stones M > 1) refuses
// --checkpoint-every; an interrupted series continues with the same command plus
// --resume-series, which keeps every stone whose stone_KK/summary.json exists.
#include <bdem/analysis/fragments.hpp>
#include <bdem/analysis/weibull.hpp>
#include <bdem/app/checkpointing.hpp>
#include <bdem/app/cli.hpp>
#include <bdem/app/progress.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/io/system_vtk.hpp>
#include <bdem/io/wall_vtk.hpp>
#include <bdem/scenes/stone_crushing.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace {

using bdem::scenes::CrushResult;
using bdem::scenes::CrushStone;
using bdem::scenes::StoneCrushParams;
using bdem::scenes::StoneCrushRun;

struct Output {
  std::filesystem::path dir;
  long long vtk_every = 0;
  bool quiet = true;
  bool progress = false;
  bool vtk_snapshots = true;
};

struct StoneRun {
  CrushStone stone;
  CrushResult result;
};

/// Distance of every particle from the stone's centroid, m.
std::vector<double> distance_from_centre(const bdem::System<double>& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double w = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    c += s.mass[i] * s.x[i];
    w += s.mass[i];
  }
  c /= w;
  std::vector<double> d(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) d[i] = (s.x[i] - c).norm();
  return d;
}

/// The program's own state of a stone's output files, saved in checkpoints (section
/// "stone_crushing/output"): the step counter of the VTK series and progress line, the VTK
/// snapshot times so far and the rows of breaks.csv so far (its rows are the Simulator's break
/// log in order, the first breaks_relax of them written while relaxing; the rows of
/// force_displacement.csv are the test's samples).
struct StoneOutput {
  long long step = 0;                ///< on_step calls so far
  std::vector<double> vtk_times;     ///< s
  std::uint64_t breaks_written = 0;  ///< rows of breaks.csv
  std::uint64_t breaks_relax = 0;    ///< of which written while relaxing (column loading = 0)

  void write(bdem::io::StateWriter& w) const {
    w.put(step); w.put(vtk_times); w.put(breaks_written); w.put(breaks_relax);
  }
  void read(bdem::io::StateReader& r) {
    r.get(step); r.get(vtk_times); r.get(breaks_written); r.get(breaks_relax);
    r.expect_end();
  }
};

/// A test read back from a checkpoint.
struct Resumed {
  bdem::scenes::StoneCrushSim sim;
  bdem::scenes::StoneCrushState state;
  CrushStone stone;  ///< its description only (read_stone_info)
  StoneOutput output;
};

/// Called after every step of a single-stone run with the test, the stone and the output
/// state; returning false stops the run there (run_stone then returns nothing).
using AfterStep = std::function<bool(const StoneCrushRun&, const CrushStone&, const StoneOutput&)>;

/// Cuts, places and crushes one stone (or, with `resumed`, continues its test), writing its
/// files under out.dir.
std::optional<StoneRun> run_stone(const StoneCrushParams& p, unsigned long long seed, const Output& out,
                                  std::optional<Resumed> resumed = std::nullopt, const AfterStep& after_step = {}) {
  bdem::io::ensure_output_directory(out.dir);
  StoneRun run;
  StoneOutput so;
  std::optional<StoneCrushRun> crush;
  if (resumed) {
    run.stone = std::move(resumed->stone);
    so = std::move(resumed->output);
    crush.emplace(p, std::move(resumed->sim), std::move(resumed->state));
  } else {
    std::mt19937_64 rng(seed);
    run.stone = bdem::scenes::make_crush_stone(p, rng);
    bdem::scenes::place_stone(p, run.stone);
  }
  const auto& body = run.stone.body;
  std::vector<double> cluster(body.cluster.begin(), body.cluster.end());
  if (!resumed) {
    if (out.vtk_snapshots) {
      auto d = bdem::io::snapshot(body.system);
      d.add_scalar("distance_from_centre_m", distance_from_centre(body.system));
      d.add_scalar("cluster", cluster);
      bdem::io::ensure_output_directory(out.dir / "vtk");
      bdem::io::write_vtu(out.dir / "vtk" / "stone_initial.vtu", d);
    }
    if (!out.quiet)
      std::fprintf(stderr,
                   "stone_crushing: stone of %zu particles (target %zu), %zu bonds, equivalent diameter %.4g mm, mean radius %.3g mm, "
                   "%zu faces; cut from a packing of %zu particles (%.1f s); placed %s in %zu steps on %zu particles\n",
                   body.system.size(), p.particles, body.bonds.size(), 1e3 * run.stone.descriptors.equivalent_diameter,
                   1e3 * body.mean_radius, run.stone.descriptors.surviving_faces, run.stone.packing_particles,
                   run.stone.packing_wall_seconds, run.stone.placed_at_rest ? "at rest" : "(not at rest)",
                   run.stone.placement_steps, run.stone.placement_contacts);
    crush.emplace(p, run.stone);
    if (out.vtk_snapshots)
      bdem::io::write_vtu(out.dir / "vtk" / "platens_initial.vtu", bdem::io::walls_vtk(crush->sim().walls(), body.system, 0.25));
  }

  bdem::io::CsvWriter csv(out.dir / "force_displacement.csv",
                          {"time_s", "travel_m", "platen_distance_m", "force_n", "force_top_n", "force_bottom_n", "broken_bonds",
                           "compressive_breaks", "kinetic_energy_j"});
  bdem::io::CsvWriter breaks(out.dir / "breaks.csv",
                             {"time_s", "loading", "x_m", "y_m", "z_m", "compression", "force_n", "strength_n", "i", "j"});
  const auto sample_row = [&](const bdem::scenes::CrushSample& s) {
    csv.row(s.time, s.travel, s.distance, s.force, s.force_top, s.force_bottom, double(s.broken), double(s.compressive),
            s.kinetic_energy);
  };
  const auto break_row = [&](const bdem::BreakEvent& ev, bool loading) {
    breaks.row(ev.time, loading ? 1 : 0, ev.position.x(), ev.position.y(), ev.position.z(),
               ev.mode == bdem::BreakMode::compression ? 1 : 0, ev.force, ev.strength, double(ev.i), double(ev.j));
  };
  std::optional<bdem::io::VtkSeries> vtk, vtk_platens;
  if (out.vtk_every > 0) {
    vtk.emplace(out.dir / "vtk", "stone_crushing");
    vtk_platens.emplace(out.dir / "vtk", "platens");
  }
  if (resumed) {
    // the rows and snapshots written before the checkpoint
    for (const auto& s : crush->state().res.samples) sample_row(s);
    const auto& log = crush->sim().break_log();
    for (std::uint64_t k = 0; k < so.breaks_written && k < log.size(); ++k) break_row(log[k], k >= so.breaks_relax);
    if (vtk) {
      vtk->resume(so.vtk_times);
      vtk_platens->resume(so.vtk_times);
    }
  }
  // progress estimate: failure at ~4 % strain, a little more travel after it
  const double expected_travel = 0.05 * (run.stone.descriptors.axis_lengths[2] > 0 ? run.stone.descriptors.axis_lengths[2] : 0.05);
  std::optional<bdem::app::Progress> progress;
  bdem::scenes::CrushCallbacks cb;
  cb.on_sample = sample_row;
  cb.on_step = [&](const bdem::scenes::StoneCrushSim& sim, bool loading) {
    const auto& log = sim.break_log();
    for (; so.breaks_written < log.size(); ++so.breaks_written) break_row(log[so.breaks_written], loading);
    if (!loading) so.breaks_relax = so.breaks_written;
    if (loading && out.progress) {
      if (!progress)
        progress.emplace(static_cast<long long>(expected_travel / (p.platen_speed * double(sim.time_step()))) + 1, out.quiet);
      progress->update(so.step, sim.time());
    }
    if (vtk && so.step % out.vtk_every == 0) {
      auto d = bdem::io::snapshot(sim.system());
      const auto& B = sim.bonds();
      std::vector<double> nb(sim.system().size());
      for (std::size_t i = 0; i < nb.size(); ++i) nb[i] = B.initial_count(bdem::Index(i)) - B.count(bdem::Index(i));
      d.add_scalar("broken_bonds", nb);
      vtk->write(sim.time(), d);
      vtk_platens->write(sim.time(), bdem::io::walls_vtk(sim.walls(), sim.system(), 0.25));
      so.vtk_times.push_back(sim.time());
    }
    ++so.step;
  };
  std::optional<bdem::System<double>> final_state;
  std::optional<bdem::BondStore<double>> final_bonds;
  cb.on_end = [&](const bdem::scenes::StoneCrushSim& sim) {
    final_state = sim.system();
    final_bonds = sim.bonds();
    if (out.vtk_snapshots) {
      bdem::io::ensure_output_directory(out.dir / "vtk");
      bdem::io::write_vtu(out.dir / "vtk" / "platens_final.vtu", bdem::io::walls_vtk(sim.walls(), sim.system(), 0.25));
    }
  };
  while (!crush->finished()) {
    crush->advance(cb);
    if (after_step && !after_step(*crush, run.stone, so)) {
      if (progress) progress->finish();
      csv.close();
      breaks.close();
      return std::nullopt;
    }
  }
  run.result = crush->finish(cb);
  if (progress) progress->finish();
  csv.close();
  breaks.close();
  if (out.vtk_snapshots && final_state) {
    auto d = bdem::io::snapshot(*final_state);
    std::vector<double> nb(final_state->size()), frag(final_state->size());
    const auto fr = bdem::fragments_of(final_state->size(), *final_bonds);
    for (std::size_t i = 0; i < nb.size(); ++i) {
      nb[i] = final_bonds->initial_count(bdem::Index(i)) - final_bonds->count(bdem::Index(i));
      frag[i] = fr.label[i];
    }
    d.add_scalar("broken_bonds", nb);
    d.add_scalar("fragment", frag);
    d.add_scalar("cluster", cluster);
    bdem::io::ensure_output_directory(out.dir / "vtk");
    bdem::io::write_vtu(out.dir / "vtk" / "stone_final.vtu", d);
  }
  return run;
}

/// What a series needs of a stone whose stone_KK/summary.json exists (--resume-series).
StoneRun stone_from_summary(const std::filesystem::path& file, const StoneCrushParams& p, unsigned long long seed) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw bdem::Error("--resume-series: cannot read '" + file.string() + "'");
  const auto m = bdem::io::parse_flat_json(text.str());
  const auto num = [&](const char* key) {
    const auto it = m.find(key);
    if (it == m.end()) throw bdem::Error("--resume-series: '" + file.string() + "' has no key '" + key + "'");
    return bdem::io::json_number(it->second);
  };
  const auto flag = [&](const char* key) {
    const auto it = m.find(key);
    if (it == m.end() || !std::holds_alternative<bool>(it->second))
      throw bdem::Error("--resume-series: '" + file.string() + "' has no boolean '" + key + "'");
    return std::get<bool>(it->second);
  };
  if (num("seed") != double(seed) || num("target_particles") != double(p.particles))
    throw bdem::Error("--resume-series: '" + file.string() + "' belongs to another run (seed " + std::to_string(num("seed")) +
                      ", target particles " + std::to_string(num("target_particles")) + "; this stone: seed " +
                      std::to_string(seed) + ", " + std::to_string(p.particles) + "); remove it or run without --resume-series");
  StoneRun r;
  auto& c = r.result;
  c.particles = std::size_t(num("particles"));
  c.bonds = std::size_t(num("bonds"));
  c.failed = flag("failed");
  c.failure_force = num("failure_force_n");
  c.platen_distance_at_failure = num("platen_distance_at_failure_m");
  c.sigma_char = num("sigma_char_pa");
  c.upper.hull_area = num("area_upper_m2");
  c.lower.hull_area = num("area_lower_m2");
  c.p_min = num("p_min_pa");
  c.p_avg = num("p_avg_pa");
  c.breakage_strain = num("breakage_strain");
  c.compressive_failure_fraction = num("compressive_failure_fraction");
  // the bond counts the series pools (pooled_compressive_failure_fraction and _test)
  c.broken_at_failure = std::size_t(num("broken_bonds_at_failure"));
  c.compressive_at_failure = m.count("compressive_breaks_at_failure")
                                 ? std::size_t(num("compressive_breaks_at_failure"))
                                 : std::size_t(std::llround(c.compressive_failure_fraction * double(c.broken_at_failure)));
  c.broken_total = std::size_t(num("broken_bonds"));
  c.compressive_total = std::size_t(num("compressive_breaks"));
  c.wall_seconds = num("wall_seconds");
  const auto it = m.find("stopped_by");
  if (it != m.end() && std::holds_alternative<std::string>(it->second)) c.stopped_by = std::get<std::string>(it->second);
  r.stone.descriptors.equivalent_diameter = num("stone_equivalent_diameter_m");
  return r;
}

void add_run_summary(bdem::io::JsonSummary& js, const StoneCrushParams& p, const StoneRun& r, unsigned long long seed) {
  js.set("scene", "stone_crushing");
  js.set("version", bdem::version_string);
  js.set("seed", static_cast<long long>(seed));
  bdem::scenes::add_crush_to_summary(js, r.result);
  bdem::scenes::add_stone_to_summary(js, r.stone);
  js.set("target_particles", static_cast<long long>(p.particles));
  js.set("placement", bdem::scenes::to_string(p.placement));
  js.set("param_platen_speed_m_per_s", p.platen_speed);
  js.set("platen_friction", p.platen_friction);
  js.set("param_drop_fraction", p.drop_fraction);
  js.set("param_split_fraction", p.split_fraction);
  js.set("param_bond_modulus_pa", p.rock.bond_modulus);
  js.set("param_tensile_strength_pa", p.rock.tensile_strength);
  js.set("param_compressive_strength_pa", p.rock.compressive_strength);
  js.set("param_alpha", p.rock.alpha);
  js.set("param_b", p.rock.b);
  js.set("param_cluster_fraction", p.rock.cluster_fraction);
  js.set("param_cluster_stiffness_factor", p.rock.cluster_stiffness_factor);
  js.set("param_cluster_shells", static_cast<long long>(p.rock.cluster_shells));
  js.set("param_max_cluster_size", static_cast<long long>(p.rock.max_cluster_size));
  js.set("param_bond_gap", p.rock.bond_gap);
  js.set("param_rigidify", p.rigidify);
  js.set("param_rigidity_max_gap", p.rigidity_max_gap);
  js.set("param_dt_fraction", p.rock.dt_fraction);
  js.set("param_time_step_method", bdem::scenes::to_string(p.rock.time_step_method));
  js.set("param_spectral_recheck_fraction", p.rock.spectral_recheck_fraction);
  js.set("param_stone_size_m", p.stone.size);
  js.set("param_stone_aspect_ba", p.stone.aspect_ba);
  js.set("param_stone_aspect_cb", p.stone.aspect_cb);
  js.set("param_stone_angle_perturbation_rad", p.stone.angle_perturbation);
  js.set("param_stone_normal_perturbation", p.stone.normal_perturbation);
}

/// Every flag of the program.
struct Options {
  StoneCrushParams p;
  bdem::app::CommonOptions common;
  std::size_t stones = 1;
  std::string cut = "centre", placement = "gravity";
  std::string time_step_method = bdem::scenes::to_string(bdem::scenes::StoneCrushParams{}.rock.time_step_method);
  bool resume_series = false;
  bdem::app::CheckpointOptions ck;
};

const char* const description =
    "Single ballast stones of the bonded granite of Ergenzinger et al. (2012), cut from a dense packing by 12 "
                     "tangent planes of a perturbed ellipsoid and crushed between parallel platens; with --stones M, a series "
                     "and its Weibull statistics (Table 2). All values in SI units.";

void define_options(bdem::app::Cli& cli, Options& o) {
  StoneCrushParams& p = o.p;
  bdem::app::CommonOptions& common = o.common;
  std::size_t& stones = o.stones;
  std::string& cut = o.cut;
  std::string& placement = o.placement;
  bdem::app::add_common_options(cli, common);
  cli.option("--stones", stones, "", "stones in the series (seeds --seed, --seed + 1, ...)",
             std::pair<std::size_t, std::size_t>{1, 100000});
  cli.option("--particles", p.particles, "", "target particles per stone (the seed: 300, 500, 700, 1000)",
             std::pair<std::size_t, std::size_t>{10, 10000000});
  cli.option("--stone-size", p.stone.size, "m", "equivalent diameter of the base ellipsoid", std::pair{1e-4, 10.0});
  cli.option("--aspect-ba", p.stone.aspect_ba, "", "ellipsoid b / a", std::pair{0.05, 1.0});
  cli.option("--aspect-cb", p.stone.aspect_cb, "", "ellipsoid c / b", std::pair{0.05, 1.0});
  cli.option("--angle-perturbation", p.stone.angle_perturbation, "rad", "angle by which each base point moves on the ellipsoid",
             std::pair{0.0, 0.6});
  cli.option("--normal-perturbation", p.stone.normal_perturbation, "", "max normal shift of a plane / its distance",
             std::pair{0.0, 0.9});
  cli.choice("--cut", cut, {"centre", "sphere"}, "a particle belongs to the stone if its centre (or whole sphere) is inside");
  cli.option("--radius-ratio", p.radius_ratio, "", "largest / smallest particle radius", std::pair{1.0, 10.0});
  cli.option("--rigidify", p.rigidify, "add stress-free bonds across the smallest gaps until the stone has no zero-stiffness "
             "deformation mode (generate/rigidity.hpp; off by default: the committed Table 2 results are without)");
  cli.option("--rigidity-max-gap", p.rigidity_max_gap, "", "largest gap of an added bond, x (r_i + r_j)", std::pair{0.0, 10.0});
  cli.choice("--placement", placement, {"gravity", "as_cut", "flat"},
             "gravity: rigid fall onto the lower platen to a stable face; flat: the same fall with the stone's shortest principal "
             "axis turned vertical first (laid on its flattest side); as_cut: moved straight down");
  cli.option("--platen-speed", p.platen_speed, "m/s", "speed of the upper platen", std::pair{1e-9, 1e3});
  cli.option("--platen-friction", p.platen_friction, "",
             "beyond the seed (frictionless platens): Coulomb coefficient at both platens, on spheres that do not spin "
             "(docs/friction.md, \"Friction at the walls\"); 0 = none", std::pair{0.0, 10.0});
  cli.option("--drop-fraction", p.drop_fraction, "", "a drop: force below this x peak", std::pair{1e-6, 0.999999});
  cli.option("--split-fraction", p.split_fraction, "", "failure needs the largest fragment below this share of the particles",
             std::pair{1e-6, 1.0});
  cli.option("--recovery-travel-ratio", p.recovery_travel_ratio, "",
             "a drop not followed by a new peak within this x the travel at the peak is the failure", std::pair{1e-6, 100.0});
  cli.option("--recovery-min-strain", p.recovery_min_strain, "", "... or within this x the initial platen distance, if larger",
             std::pair{0.0, 0.9});
  cli.option("--min-failure-breaks", p.min_failure_breaks, "", "... and at least this share of the bonds broke since the peak",
             std::pair{0.0, 1.0});
  cli.option("--max-travel-fraction", p.max_travel_fraction, "", "stop after this x initial platen distance of travel",
             std::pair{1e-6, 0.9});
  cli.option("--relax-steps", p.relax_steps, "steps", "damped steps on the lower platen before loading",
             std::pair<std::size_t, std::size_t>{0, 100000000});
  cli.option("--sample-every", p.sample_every, "steps", "steps between samples (CSV rows)",
             std::pair<std::size_t, std::size_t>{1, 1000000000});
  cli.option("--density", p.rock.density, "kg/m^3", "particle density", std::pair{1e-3, 1e6});
  cli.option("--gravity", p.gravity, "m/s^2", "gravitational acceleration (along -z)", std::pair{0.0, 1e4});
  cli.option("--bond-modulus", p.rock.bond_modulus, "Pa", "bond modulus E_b: k = E_b pi r_b^2 / (r_i + r_j)", std::pair{1.0, 1e15});
  cli.option("--tensile-strength", p.rock.tensile_strength, "Pa", "bond tensile strength (stress over pi r_b^2)",
             std::pair{1e-3, 1e13});
  cli.option("--compressive-strength", p.rock.compressive_strength, "Pa", "bond compressive strength (stress over pi r_b^2)",
             std::pair{1e-3, 1e13});
  cli.option("--alpha", p.rock.alpha, "", "progressive failure weight alpha (seed Eq. 3)", std::pair{0.0, 1e3});
  cli.option("--b", p.rock.b, "", "progressive failure maximal exponent b (seed Eq. 3)", std::pair{0.0, 1e3});
  cli.option("--cluster-fraction", p.rock.cluster_fraction, "", "share of particles in unbreakable clusters", std::pair{0.0, 1.0});
  cli.option("--cluster-stiffness-factor", p.rock.cluster_stiffness_factor, "", "intracluster / ordinary bond stiffness",
             std::pair{1.0, 1e3});
  cli.option("--max-cluster-size", p.rock.max_cluster_size, "", "particles per cluster, 0 = no limit but --cluster-shells",
             std::pair{0, 1000000});
  cli.option("--cluster-shells", p.rock.cluster_shells, "", "a cluster takes the free particles up to this many bonds from its seed",
             std::pair{1, 1000});
  cli.option("--damping-ratio", p.rock.damping_ratio, "", "damping ratio of bonds, contacts and platens", std::pair{0.0, 0.99});
  cli.option("--bond-gap", p.rock.bond_gap, "", "also bond pairs with centre distance < (1 + this) (r_i + r_j)", std::pair{0.0, 1.0});
  cli.option("--prestress-fraction", p.rock.prestress_fraction, "",
             "bond rest length = d0 + f max(r_i + r_j - d0, 0): overlapping pairs keep this fraction of their overlap as prestress "
             "(1 = the seed's touching distance; 0 = stress free, the default)", std::pair{0.0, 1.0});
  cli.option("--platen-stiffness-factor", p.rock.platen_stiffness_factor, "", "platen / mean bond stiffness",
             std::pair{1e-6, 1e6});
  cli.option("--dt-fraction", p.rock.dt_fraction, "", "time step / stable step of --time-step-method", std::pair{1e-6, 1.0});
  cli.choice("--time-step-method", o.time_step_method, {"guard", "spectral"},
             "stable step that --dt-fraction applies to: guard = Gershgorin bound (critical_time_step), spectral = Lanczos bound "
             "with the allowance for contacts that may form, recomputed when loading starts and as bonds break");
  cli.option("--spectral-recheck-fraction", p.rock.spectral_recheck_fraction, "",
             "spectral: recompute the step each time this fraction of the bonds more has broken", std::pair{1e-6, 1.0});
  cli.option("--resume-series", o.resume_series,
             "a series: keep every stone whose OUT/stone_KK/summary.json exists and run only the others (same command otherwise)");
  bdem::app::add_checkpoint_options(cli, o.ck);
}

/// The checks of a parsed command line beyond the ranges of the single flags.
void check_options(Options& o) {
  StoneCrushParams& p = o.p;
  p.cut = o.cut == "sphere" ? bdem::StoneCut::sphere_inside : bdem::StoneCut::centre_inside;
  p.rock.time_step_method = bdem::scenes::time_step_method_from_string(o.time_step_method);
  p.placement = o.placement == "as_cut" ? bdem::scenes::StonePlacement::as_cut
                : o.placement == "flat"  ? bdem::scenes::StonePlacement::flat
                                         : bdem::scenes::StonePlacement::gravity;
  if (o.stones > 1 && o.ck.every > 0)
    throw bdem::app::CliError("--checkpoint-every is for single stones only (a series of --stones " + std::to_string(o.stones) +
                              " runs its stones in parallel threads); an interrupted series continues with the same command "
                              "plus --resume-series (stones with a summary.json are kept)");
  if (o.stones == 1 && o.resume_series)
    throw bdem::app::CliError("--resume-series applies to a series (--stones > 1); a single stone continues from a checkpoint "
                              "with --restart");
  p.validate();
}

/// Everything else a restart needs (section "stone_crushing/run"): the original command line
/// (the parameters are parsed from it again), the checkpoint interval in force and the wall time.
struct RunState {
  std::vector<std::string> args;   ///< argv[1..] of the original command
  /// "--flag=value" of every option the original command left at its default (Cli::unset_values),
  /// so a build with other defaults restarts the same run; empty in older checkpoints
  std::vector<std::string> resolved;
  long long checkpoint_every = 0;
  double wall_before = 0;          ///< s of wall-clock time spent before this process (stone making included)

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

/// Parses a saved command line into `o` (as the original run did) and checks it.
void parse_saved(const std::vector<std::string>& args, const std::vector<std::string>& resolved, Options& o) {
  bdem::app::Cli cli("stone_crushing", description);
  define_options(cli, o);
  bdem::app::parse_saved_command(cli, args, resolved);
  check_options(o);
}

int run(int argc, char** argv) {
  Options o;
  o.common.out = "out/stone_crushing";
  bdem::app::Cli cli("stone_crushing", description);
  define_options(cli, o);
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;

  RunState rs;
  std::optional<Resumed> resumed;
  const bool restarting = o.ck.restarting();
  if (restarting) {
    // Everything comes from the checkpoint; nothing is written before it was read successfully.
    bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet", "--checkpoint-every"});
    Resumed rd{bdem::scenes::StoneCrushSim(bdem::System<double>{}, {.neighbor = bdem::HalfVerletList<double>(1.0), .contact = {1.0, 1.0}}),
               {}, {}, {}};
    Options saved;
    saved.common.out = "out/stone_crushing";
    try {
      const auto extra = bdem::io::load_checkpoint(o.ck.restart, rd.sim);
      auto r = extra.reader("stone_crushing/run");
      rs.read(r);
      auto rst = extra.reader("stone_crushing/stone");
      bdem::scenes::read_stone_info(rst, rd.stone);
      auto rt = extra.reader("stone_crushing/test");
      rd.state.read(rt);
      auto ro = extra.reader("stone_crushing/output");
      rd.output.read(ro);
      parse_saved(rs.args, rs.resolved, saved);
    } catch (const bdem::Error& e) {
      throw bdem::app::CliError(std::string("--restart: ") + e.what());
    }
    bdem::app::keep_restart_settings(cli, o, saved, rs.checkpoint_every);
    o = saved;
    resumed.emplace(std::move(rd));
  } else {
    check_options(o);
    rs.args.assign(argv + 1, argv + argc);
    rs.resolved = cli.unset_values();
    rs.checkpoint_every = o.ck.every;
  }
  const StoneCrushParams& p = o.p;
  const auto& common = o.common;
  const std::size_t stones = o.stones;

  const std::filesystem::path dir = common.out;
  bdem::io::ensure_output_directory(dir);
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall_total = [&] { return rs.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  if (stones == 1) {
    bdem::set_threads(common.threads);
    Output out{dir, common.vtk_every, common.quiet, !common.quiet, true};
    if (restarting && !common.quiet)
      std::cerr << "stone_crushing: restarting from " << o.ck.restart << " at step " << resumed->sim.steps() << ", output in "
                << dir.string() << ", " << bdem::max_threads() << " threads\n";
    // checkpoints: every rs.checkpoint_every steps of the test, and on SIGINT / SIGTERM
    const auto checkpoint = [&](const StoneCrushRun& crush, const CrushStone& stone, const StoneOutput& so) {
      bdem::io::CheckpointSections extra;
      RunState now = rs;
      now.wall_before = wall_total();
      auto w = extra.add("stone_crushing/run");
      now.write(w);
      auto wst = extra.add("stone_crushing/stone");
      bdem::scenes::write_stone_info(wst, stone);
      auto wt = extra.add("stone_crushing/test");
      crush.state_for_checkpoint().write(wt);
      auto wo = extra.add("stone_crushing/output");
      so.write(wo);
      return bdem::app::write_checkpoint(dir, static_cast<long long>(crush.sim().steps()), crush.sim(), extra);
    };
    std::optional<std::filesystem::path> stopped_at;
    long long stopped_step = 0;
    const AfterStep after_step = [&](const StoneCrushRun& crush, const CrushStone& stone, const StoneOutput& so) -> bool {
      if (crush.finished()) return true;
      const auto step = static_cast<long long>(crush.sim().steps());
      stopped_at = bdem::app::checkpoint_after_step(step, rs.checkpoint_every, [&] { return checkpoint(crush, stone, so); });
      stopped_step = step;
      return !stopped_at;
    };
    bdem::app::install_interrupt_handlers();
    const std::optional<StoneRun> res = run_stone(p, common.seed, out, std::move(resumed), after_step);
    if (!res) {
      std::cerr << bdem::app::interrupt_message("stone_crushing", stopped_step, *stopped_at);
      return bdem::app::interrupted_exit_code();
    }
    const StoneRun& r = *res;
    bdem::io::JsonSummary js;
    add_run_summary(js, p, r, common.seed);
    js.set("threads", bdem::max_threads());
    js.set("total_wall_seconds", wall_total());
    js.write(dir / "summary.json");
    const auto& c = r.result;
    if (!common.quiet) {
      std::printf("%s: failure force %.4g kN at platen distance %.4g mm, sigma_char %.4g MPa, breakage strain %.3g %%\n",
                  c.failed ? "failed" : "did not fail", c.failure_force / 1e3, 1e3 * c.platen_distance_at_failure,
                  c.sigma_char / 1e6, 100 * c.breakage_strain);
      std::printf("contact areas upper %.4g mm^2 (%zu particles), lower %.4g mm^2 (%zu particles); p_min %.4g MPa, p_avg %.4g MPa; "
                  "%zu bonds broken up to failure, %.0f %% in compression; %zu + %zu steps, %.1f s\n",
                  1e6 * c.upper.hull_area, c.upper.particles, 1e6 * c.lower.hull_area, c.lower.particles, c.p_min / 1e6,
                  c.p_avg / 1e6, c.broken_at_failure, 100 * c.compressive_failure_fraction, c.relax_steps, c.loading_steps,
                  c.wall_seconds);
      std::printf("output: %s/summary.json, %s/force_displacement.csv, %s/breaks.csv, %s/vtk/stone_initial.vtu and stone_final.vtu\n",
                  dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
    }
    return 0;
  }

  // ---- a series ----
  int workers = common.threads > 0 ? common.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  workers = int(std::min<std::size_t>(std::size_t(workers), stones));
  std::vector<std::optional<StoneRun>> runs(stones);
  std::vector<std::string> errors(stones);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  auto worker = [&] {
    bdem::set_threads(1);
    for (std::size_t k; (k = next.fetch_add(1)) < stones;) {
      char name[32];
      std::snprintf(name, sizeof name, "stone_%02zu", k);
      Output out{dir / name, 0, true, false, true};
      bool kept = false;
      try {
        if (o.resume_series && std::filesystem::exists(out.dir / "summary.json")) {
          runs[k] = stone_from_summary(out.dir / "summary.json", p, common.seed + k);
          kept = true;
        } else {
          runs[k] = run_stone(p, common.seed + k, out);
          bdem::io::JsonSummary js;
          add_run_summary(js, p, *runs[k], common.seed + k);
          js.write(out.dir / "summary.json");
        }
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
      const std::size_t n = ++done;
      if (!common.quiet) {
        std::lock_guard<std::mutex> lock(print);
        if (runs[k] && kept)
          std::fprintf(stderr, "stone %zu (%zu of %zu done): kept from %s/summary.json (--resume-series)\n", k, n, stones,
                       out.dir.c_str());
        else if (runs[k])
          std::fprintf(stderr, "stone %zu (%zu of %zu done): %zu particles, F %.4g kN, sigma_char %.4g MPa, breakage strain %.3g %%, %s, %.0f s\n",
                       k, n, stones, runs[k]->result.particles, runs[k]->result.failure_force / 1e3, runs[k]->result.sigma_char / 1e6,
                       100 * runs[k]->result.breakage_strain, runs[k]->result.stopped_by.c_str(), runs[k]->result.wall_seconds);
        else
          std::fprintf(stderr, "stone %zu (%zu of %zu done): error: %s\n", k, n, stones, errors[k].c_str());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < workers; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (std::size_t k = 0; k < stones; ++k)
    if (!runs[k]) throw bdem::Error("stone " + std::to_string(k) + " failed: " + errors[k]);

  std::vector<double> sig, pmin, pavg;
  double area = 0, strain = 0, comp = 0, parts = 0, lower_larger = 0, failed = 0;
  double peak_broken = 0, peak_comp = 0, test_broken = 0, test_comp = 0;  // pooled over the failed stones
  bdem::io::CsvWriter table(dir / "series.csv",
                            {"stone", "seed", "particles", "bonds", "failed", "failure_force_n", "platen_distance_at_failure_m",
                             "sigma_char_pa", "area_upper_m2", "area_lower_m2", "p_min_pa", "p_avg_pa", "breakage_strain",
                             "compressive_failure_fraction", "equivalent_diameter_m", "wall_seconds"});
  for (std::size_t k = 0; k < stones; ++k) {
    const auto& r = runs[k]->result;
    table.row(double(k), double(common.seed + k), double(r.particles), double(r.bonds), r.failed ? 1.0 : 0.0, r.failure_force,
              r.platen_distance_at_failure, r.sigma_char, r.upper.hull_area, r.lower.hull_area, r.p_min, r.p_avg, r.breakage_strain,
              r.compressive_failure_fraction, runs[k]->stone.descriptors.equivalent_diameter, r.wall_seconds);
    parts += double(r.particles);
    if (!r.failed) continue;  // never loaded to failure (e.g. squeezed out): not a strength sample
    sig.push_back(r.sigma_char);
    pmin.push_back(r.p_min);
    pavg.push_back(r.p_avg);
    area += 0.5 * (r.upper.hull_area + r.lower.hull_area);
    strain += r.breakage_strain;
    comp += r.compressive_failure_fraction;
    peak_broken += double(r.broken_at_failure);
    peak_comp += double(r.compressive_at_failure);
    test_broken += double(r.broken_total);
    test_comp += double(r.compressive_total);
    lower_larger += r.lower.hull_area > r.upper.hull_area ? 1 : 0;
    failed += 1;
  }
  if (sig.size() < 2)
    throw bdem::Error("only " + std::to_string(sig.size()) + " of " + std::to_string(stones) +
                      " stones failed: a Weibull fit needs at least 2 (see OUT/stone_KK/summary.json, stopped_by)");
  table.close();
  const double M = double(stones), Mf = failed;
  bdem::io::JsonSummary js;
  js.set("scene", "stone_crushing_series");
  js.set("version", bdem::version_string);
  js.set("stones", static_cast<long long>(stones));
  js.set("target_particles", static_cast<long long>(p.particles));
  js.set("mean_particles", parts / M);
  js.set("stones_failed", failed);
  // means and the Weibull analysis over the stones that failed
  js.set("weibull_stones", static_cast<long long>(sig.size()));
  js.set("mean_contact_area_m2", area / Mf);
  js.set("share_lower_area_larger", lower_larger / Mf);
  js.set("mean_breakage_strain", strain / Mf);
  js.set("mean_compressive_failure_fraction", comp / Mf);
  // the compressive share of all bonds of the failed stones broken up to their peaks, and in their whole tests
  js.set("pooled_compressive_failure_fraction", peak_broken > 0 ? peak_comp / peak_broken : 0.0);
  js.set("pooled_compressive_failure_fraction_test", test_broken > 0 ? test_comp / test_broken : 0.0);
  auto weibull = [&](const std::string& name, const std::vector<double>& v) {
    const bdem::WeibullFit f = bdem::weibull_fit(v);
    const bdem::WeibullMle m = bdem::weibull_mle(v);
    js.set(name + "_sigma0_pa", f.sigma0);
    js.set(name + "_weibull_modulus", f.modulus);
    js.set(name + "_r_squared", f.r_squared);
    js.set(name + "_mle_sigma0_pa", m.sigma0);
    js.set(name + "_mle_weibull_modulus", m.modulus);
    return f;
  };
  const auto fs = weibull("sigma_char", sig);
  const auto fm = weibull("p_min", pmin);
  const auto fa = weibull("p_avg", pavg);
  {
    // the points of the Weibull plot: rank k, P_s = 1 - k/(M+1), y = ln(ln(1/P_s)), and per
    // measure the k-th smallest stress; the fitted lines are y = m ln(stress) + c with m and
    // c = -m ln(sigma0) from the summary
    bdem::io::CsvWriter wcsv(dir / "weibull.csv", {"rank", "survival", "y_lnln", "sigma_char_pa", "p_min_pa", "p_avg_pa"});
    for (std::size_t k = 0; k < fs.samples(); ++k) wcsv.row(double(k + 1), fs.survival[k], fs.y[k], fs.sorted[k], fm.sorted[k], fa.sorted[k]);
    wcsv.close();
  }
  js.set("threads", workers);
  js.set("total_wall_seconds", wall_total());
  js.write(dir / "summary.json");
  if (!common.quiet) {
    std::printf("%zu stones of ~%.0f particles: sigma0 %.4g MPa (m %.3g, R^2 %.3g); p_min,0 %.4g MPa (m %.3g, R^2 %.3g); "
                "p_avg,0 %.4g MPa (m %.3g, R^2 %.3g)\n",
                stones, parts / M, fs.sigma0 / 1e6, fs.modulus, fs.r_squared, fm.sigma0 / 1e6, fm.modulus, fm.r_squared,
                fa.sigma0 / 1e6, fa.modulus, fa.r_squared);
    std::printf("mean contact area %.4g mm^2, mean breakage strain %.3g %%, %.0f %% compressive bond failures, %.0f of %zu failed\n",
                1e6 * area / Mf, 100 * strain / Mf, 100 * comp / Mf, failed, stones);
    std::printf("output: %s/summary.json, %s/series.csv, %s/weibull.csv (plot: python3 scripts/plot_stone_crushing.py %s)\n",
                dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("stone_crushing", [&] { return run(argc, argv); });
}
