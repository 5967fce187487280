// settle: polydisperse spheres poured into a closed box under gravity and settled to a dense
// packing. The first scene program of bdem and the throughput reference of docs/performance.md.
//
//   build/examples/settle --particles 20000 --out out/settle
//
// Writes OUT/summary.json, OUT/settle.csv (time series), OUT/vtk/settle.pvd when --vtk-every is
// set, and OUT/packing.txt (or --save-packing FILE) with the final packing.
//
// Checkpoints (docs/checkpoint.md): --checkpoint-every N writes OUT/checkpoint-STEP.bin every N
// steps, SIGINT or SIGTERM writes one and stops (exit status 128 + signal), and
//   build/examples/settle --restart out/settle/checkpoint-20000.bin
// continues that run to the end of its original command, in the checkpoint's folder unless
// --out is given; its outputs equal those of the uninterrupted run (timings aside).
#include <bdem/app/checkpointing.hpp>
#include <bdem/app/cli.hpp>
#include <bdem/app/progress.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>
#include <bdem/io/packing.hpp>
#include <bdem/io/system_vtk.hpp>
#include <bdem/scenes/settle.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <random>
#include <span>

namespace {

// The scalar is double unless --scalar float is given (or a float checkpoint is restarted).
template <class S>
struct SettleConfig : bdem::DefaultConfig<S> {  // spring-dashpot, box of planes, gravity
  using neighbor = bdem::HalfVerletList<S>;     // each pair once
  using integrator = bdem::AbsoluteDamping<bdem::VelocityVerlet<S>>;  // optional damping of absolute motion
};

/// Everything besides the Simulator that the loop and the summary need; saved in every
/// checkpoint (section "settle/run") so that a restarted run ends where the original would.
struct RunState {
  std::string out;                  ///< output folder
  std::string save_packing;         ///< --save-packing, "" = OUT/packing.txt
  long long steps = 0;              ///< --steps (0 = until at rest)
  long long max_steps = 0, min_steps = 0;
  long long csv_every = 1000, vtk_every = 0, checkpoint_every = 0;
  unsigned long long seed = 1;
  double ke_rest = 0;               ///< J, at-rest threshold
  double m_mean = 0;                ///< kg
  double gravity = 9.81;            ///< m/s^2
  double damping = 0;               ///< 1/s
  double dt_crit = 0;               ///< s
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();  ///< m
  long long done = 0;               ///< steps done
  double wall_before = 0;           ///< s of wall-clock time spent before this restart
  std::vector<double> csv;          ///< rows of settle.csv so far, 5 values each
  std::vector<double> vtk_times;    ///< s, times of the VTK snapshots so far

  void write(bdem::io::StateWriter& w) const {
    w.put(out); w.put(save_packing); w.put(steps); w.put(max_steps); w.put(min_steps); w.put(csv_every);
    w.put(vtk_every); w.put(checkpoint_every); w.put(seed); w.put(ke_rest); w.put(m_mean); w.put(gravity);
    w.put(damping); w.put(dt_crit); w.put(box_lo); w.put(box_hi); w.put(done); w.put(wall_before); w.put(csv);
    w.put(vtk_times);
  }
  void read(bdem::io::StateReader& r) {
    r.get(out); r.get(save_packing); r.get(steps); r.get(max_steps); r.get(min_steps); r.get(csv_every);
    r.get(vtk_every); r.get(checkpoint_every); r.get(seed); r.get(ke_rest); r.get(m_mean); r.get(gravity);
    r.get(damping); r.get(dt_crit); r.get(box_lo); r.get(box_hi); r.get(done); r.get(wall_before); r.get(csv);
    r.get(vtk_times);
    r.expect_end();
  }
};

template <class S>
int run(int argc, char** argv) {
  using Sim = bdem::Simulator<SettleConfig<S>>;
  bdem::scenes::SettleParams p;
  bdem::app::CommonOptions common;
  common.out = "out/settle";
  double dt_fraction = 0.9;  // docs/speed-vs-error.md
  long long steps = 0;
  double max_time = 1.0;
  double damping = 0.0;
  double rest_tolerance = 1e-3;
  double skin_fraction = 0.1;
  double time_step = 0;
  std::string save_packing;
  std::string from_packing;
  long long csv_every = 1000;

  bdem::app::CheckpointOptions ck;
  bdem::app::Cli cli("settle", "Pours polydisperse spheres into a closed box under gravity and lets them settle.");
  bdem::app::add_common_options(cli, common);
  cli.option("--particles", p.particles, "", "number of spheres", std::pair<std::size_t, std::size_t>{1, 100000000});
  cli.option("--steps", steps, "steps", "number of steps; 0 = run until at rest (or --max-time)", std::pair{0LL, 1000000000000LL});
  cli.option("--max-time", max_time, "s", "simulated time limit when --steps is 0", std::pair{1e-9, 1e6});
  cli.option("--rest-tolerance", rest_tolerance, "", "at rest when kinetic energy < this x N m g d (means)", std::pair{1e-12, 1.0});
  cli.option("--radius-min", p.radius_min, "m", "smallest radius (radii uniform in [min, max])", std::pair{1e-9, 10.0});
  cli.option("--radius-max", p.radius_max, "m", "largest radius", std::pair{1e-9, 10.0});
  cli.option("--density", p.density, "kg/m^3", "particle density", std::pair{1e-6, 1e6});
  cli.option("--stiffness", p.stiffness, "N/m", "normal spring stiffness between particles", std::pair{1e-6, 1e15});
  cli.option("--restitution", p.restitution, "", "coefficient of restitution between particles, in (0, 1]", std::pair{1e-6, 1.0});
  cli.option("--wall-stiffness", p.wall_stiffness, "N/m", "normal spring stiffness against walls, 0 = as particles", std::pair{0.0, 1e15});
  cli.option("--wall-restitution", p.wall_restitution, "", "restitution against walls, 0 = as particles", std::pair{0.0, 1.0});
  cli.option("--lattice-spacing", p.lattice_spacing, "", "initial centre spacing / largest diameter", std::pair{1.0, 100.0});
  cli.option("--initial-speed", p.initial_speed, "m/s", "random initial speed, uniform up to this", std::pair{0.0, 1e3});
  cli.option("--damping", damping, "1/s", "damping of the absolute velocity (force -eta m v) that speeds up settling; 0 = off", std::pair{0.0, 1e6});
  cli.option("--dt-fraction", dt_fraction, "", "time step as a fraction of the critical step", std::pair{1e-6, 1.0});
  cli.option("--time-step", time_step, "s", "time step; overrides --dt-fraction when > 0 (refused above the stable limit)", std::pair{0.0, 1.0});
  cli.option("--skin", skin_fraction, "", "Verlet skin as a fraction of the largest diameter", std::pair{1e-4, 10.0});
  cli.option("--csv-every", csv_every, "steps", "steps between rows of settle.csv", std::pair{1LL, 1000000000LL});
  cli.option("--save-packing", save_packing, "file", "where to write the final packing (default OUT/packing.txt)");
  cli.option("--packing", from_packing, "file", "start from this packing file (bdem packing v1: box and x y z r in m) instead of the lattice; its box becomes the walls");
  std::string scalar = std::is_same_v<S, float> ? "float" : "double";
  cli.choice("--scalar", scalar, {"double", "float"}, "scalar type of the simulation (a restart uses the checkpoint's)");
  bdem::app::add_checkpoint_options(cli, ck);
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;

  RunState st;
  std::optional<Sim> sim_slot;
  std::mt19937_64 rng(common.seed);
  if (ck.restarting()) {
    // Everything comes from the checkpoint; nothing is written before it was read successfully.
    bdem::app::refuse_with_restart(cli, {"--out", "--threads", "--quiet", "--checkpoint-every"});
    sim_slot.emplace(bdem::System<S>{}, typename Sim::Parts{.neighbor = bdem::HalfVerletList<S>(S(1)), .contact = {S(1), S(1)}});
    try {
      const auto extra = bdem::io::load_checkpoint(ck.restart, *sim_slot);
      auto r = extra.reader("settle/run");
      st.read(r);
      auto rr = extra.reader("settle/rng");
      bdem::io::get_rng(rr, rng);
    } catch (const bdem::Error& e) {
      throw bdem::app::CliError(std::string("--restart: ") + e.what());
    }
    // the output folder: --out, else the folder holding the checkpoint (the original OUT)
    st.out = cli.was_set("--out") ? common.out : std::filesystem::path(ck.restart).parent_path().string();
    if (st.out.empty()) st.out = ".";
    if (cli.was_set("--checkpoint-every")) st.checkpoint_every = ck.every;
  } else {
    p.validate();
    bdem::io::ensure_output_directory(common.out);
    st.out = common.out;
    st.save_packing = save_packing;
    st.steps = steps;
    st.csv_every = csv_every;
    st.vtk_every = common.vtk_every;
    st.checkpoint_every = ck.every;
    st.seed = common.seed;
    st.gravity = p.gravity;
    st.damping = damping;
    auto setup = from_packing.empty() ? bdem::scenes::make_settle<S>(p, rng) : bdem::scenes::SettleSetup<S>{};
    if (!from_packing.empty()) {
      const auto pk = bdem::io::read_packing(from_packing);
      setup.box_lo = pk.box_lo.cast<S>();
      setup.box_hi = pk.box_hi.cast<S>();
      for (std::size_t i = 0; i < pk.x.size(); ++i) setup.system.add(pk.x[i].cast<S>(), S(pk.r[i]), S(p.density));
      setup.walls.add_box(setup.box_lo, setup.box_hi, S(p.wall_stiffness > 0 ? p.wall_stiffness : p.stiffness),
                          S(p.wall_restitution > 0 ? p.wall_restitution : p.restitution));
      p.particles = pk.x.size();
      p.radius_min = setup.system.min_radius();
      p.radius_max = setup.system.max_radius();
    }
    st.box_lo = setup.box_lo.template cast<double>();
    st.box_hi = setup.box_hi.template cast<double>();
    const S skin = S(skin_fraction * 2 * p.radius_max);
    sim_slot.emplace(std::move(setup.system), typename Sim::Parts{.neighbor = bdem::HalfVerletList<S>(skin), .contact = {S(p.stiffness), S(p.restitution)},
                                                         .walls = setup.walls, .body_force = {{0, 0, S(-p.gravity)}},
                                                         .integrator = {.eta = S(damping)}});
    Sim& s0 = *sim_slot;
    st.dt_crit = double(s0.critical_time_step());
    s0.set_time_step(time_step > 0 ? S(time_step) : S(dt_fraction) * S(st.dt_crit));
    const double dt0 = s0.time_step();
    const std::size_t n0 = s0.system().size();
    for (S m : s0.system().mass) st.m_mean += m;
    st.m_mean /= double(n0);
    st.ke_rest = rest_tolerance * double(n0) * st.m_mean * p.gravity * (p.radius_min + p.radius_max);
    const double fall_time = std::sqrt(2 * (st.box_hi.z() - st.box_lo.z()) / std::max(p.gravity, 1e-12));
    st.max_steps = steps > 0 ? steps : static_cast<long long>(std::ceil(max_time / dt0));
    st.min_steps = steps > 0 ? steps : std::min(st.max_steps, static_cast<long long>(std::ceil(fall_time / dt0)));
  }
  Sim& sim = *sim_slot;
  const S dt = sim.time_step();
  const double dt_crit = st.dt_crit;
  const std::size_t n = sim.system().size();
  const std::filesystem::path out = st.out;
  bdem::io::ensure_output_directory(out);
  bdem::set_threads(common.threads);

  if (!common.quiet) {
    if (ck.restarting())
      std::cerr << "settle: restarting from " << ck.restart << " at step " << st.done << " of " << st.max_steps << ", output in "
                << out.string() << ", " << bdem::max_threads() << " threads\n";
    else
      std::cerr << "settle: " << n << " particles, box " << st.box_hi.transpose() << " m, dt " << dt << " s (" << dt / dt_crit
                << " of critical " << dt_crit << " s), " << bdem::max_threads() << " threads\n";
  }

  bdem::io::CsvWriter csv(out / "settle.csv", {"time_s", "kinetic_energy_j", "floor_force_n", "mean_coordination", "neighbor_rebuilds"});
  for (std::size_t k = 0; k + 5 <= st.csv.size(); k += 5) csv.row(std::span<const double>(st.csv.data() + k, 5));
  std::optional<bdem::io::VtkSeries> vtk;
  if (st.vtk_every > 0) {
    bdem::io::ensure_output_directory(out / "vtk");
    vtk.emplace(out / "vtk", "settle");
    if (ck.restarting()) {
      vtk->resume(st.vtk_times);
    } else {
      vtk->write(sim.time(), bdem::io::snapshot(sim.system()));
      st.vtk_times.push_back(sim.time());
    }
  }
  const std::size_t floor = sim.walls().find("zmin");
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall_total = [&] { return st.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const auto checkpoint = [&] {
    bdem::io::CheckpointSections extra;
    RunState now = st;
    now.wall_before = wall_total();
    auto w = extra.add("settle/run");
    now.write(w);
    auto wr = extra.add("settle/rng");
    bdem::io::put_rng(wr, rng);
    return bdem::app::write_checkpoint(out, st.done, sim, extra);
  };
  long long& done = st.done;
  const long long max_steps = st.max_steps;
  bool at_rest = false;
  double ke = 0;
  bdem::app::Progress progress(max_steps, common.quiet);
  bdem::app::install_interrupt_handlers();
  while (done < max_steps) {
    sim.step();
    ++done;
    progress.update(done, sim.time());
    if (vtk && done % st.vtk_every == 0) {
      vtk->write(sim.time(), bdem::io::snapshot(sim.system()));
      st.vtk_times.push_back(sim.time());
    }
    if (done % st.csv_every == 0 || done == max_steps) {
      ke = sim.kinetic_energy();
      if (!std::isfinite(ke)) throw bdem::Error("kinetic energy is not finite at step " + std::to_string(done));
      const double row[5] = {sim.time(), ke, double(sim.walls()[floor].normal_force()), sim.mean_coordination(),
                             double(sim.neighbor().rebuilds())};
      csv.row(std::span<const double>(row, 5));
      st.csv.insert(st.csv.end(), row, row + 5);
      if (st.steps == 0 && done >= st.min_steps && ke < st.ke_rest) {
        at_rest = true;
        break;
      }
    }
    if (const auto file = bdem::app::checkpoint_after_step(static_cast<long long>(done), st.checkpoint_every, checkpoint)) {
      progress.finish();
      csv.close();
      std::cerr << bdem::app::interrupt_message("settle", done, *file);
      return bdem::app::interrupted_exit_code();
    }
  }
  progress.finish();
  const double wall_s = wall_total();
  ke = sim.kinetic_energy();
  at_rest = at_rest || ke < st.ke_rest;
  csv.close();

  // Final packing and summary.
  bdem::io::Packing pk;
  pk.box_lo = st.box_lo;
  pk.box_hi = st.box_hi;
  double max_overlap_ratio = 0;
  for (std::size_t i = 0; i < n; ++i) {
    pk.x.push_back(sim.system().x[i].template cast<double>());
    pk.r.push_back(sim.system().radius[i]);
    sim.for_each_contact(bdem::Index(i), [&](bdem::Index j, S delta, const auto&) {
      max_overlap_ratio = std::max(max_overlap_ratio, double(delta) / double(std::min(sim.system().radius[i], sim.system().radius[j])));
    });
  }
  bdem::io::write_packing(st.save_packing.empty() ? out / "packing.txt" : std::filesystem::path(st.save_packing), pk);
  if (vtk) vtk->write(sim.time(), bdem::io::snapshot(sim.system()));

  const double z = sim.mean_coordination();
  const double phi = bdem::scenes::interior_solid_fraction(sim.system(), st.box_lo, st.box_hi);
  bdem::io::JsonSummary js;
  js.set("scene", "settle");
  js.set("version", bdem::version_string);
  js.set("scalar", std::is_same_v<S, float> ? "float" : "double");
  js.set("particles", static_cast<long long>(n));
  js.set("bonds", 0LL);
  js.set("steps", done);
  js.set("time_step_s", double(dt));
  js.set("critical_time_step_s", double(dt_crit));
  js.set("simulated_time_s", sim.time());
  js.set("wall_seconds", wall_s);
  js.set("threads", bdem::max_threads());
  js.set("seed", static_cast<long long>(st.seed));
  js.set("particle_steps_per_second", double(n) * double(done) / wall_s);
  js.set("mean_coordination", z);
  js.set("solid_fraction", phi);
  js.set("kinetic_energy_j", ke);
  js.set("at_rest", at_rest);
  js.set("max_overlap_over_radius", max_overlap_ratio);
  js.set("damping_per_s", st.damping);
  js.set("floor_force_n", double(sim.walls()[floor].normal_force()));
  js.set("total_weight_n", st.m_mean * double(n) * st.gravity);
  js.set("neighbor_rebuilds", static_cast<long long>(sim.neighbor().rebuilds()));
  js.write(out / "summary.json");

  if (!common.quiet) {
    std::printf("settled %zu particles in %lld steps (%.3f s simulated, %.1f s wall, %.3g particle-steps/s)\n", n, done,
                sim.time(), wall_s, double(n) * double(done) / wall_s);
    std::printf("mean coordination %.3f, solid fraction %.4f, kinetic energy %.3g J%s\n", z, phi, ke,
                at_rest ? "" : " (NOT at rest: raise --max-time or --steps)");
    std::printf("output: %s/summary.json, %s/settle.csv%s\n", out.c_str(), out.c_str(), vtk ? ", vtk/settle.pvd" : "");
  }
  return 0;
}

/// True when the command line asks for float: --scalar float, or --restart of a checkpoint
/// written in float (an unreadable checkpoint is left to the double path, which reports it).
bool wants_float(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--scalar=float" || (a == "--scalar" && k + 1 < argc && std::string(argv[k + 1]) == "float")) return true;
    std::string file;
    if (a.rfind("--restart=", 0) == 0) file = a.substr(10);
    else if (a == "--restart" && k + 1 < argc) file = argv[k + 1];
    if (!file.empty()) {
      try {
        return bdem::io::read_checkpoint_file(file).scalar_size == sizeof(float);
      } catch (const std::exception&) {
        return false;
      }
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("settle", [&] { return wants_float(argc, argv) ? run<float>(argc, argv) : run<double>(argc, argv); });
}
