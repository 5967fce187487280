// settle: polydisperse spheres poured into a closed box under gravity and settled to a dense
// packing. The first scene program of bdem and the throughput reference of docs/performance.md.
//
//   build/examples/settle --particles 20000 --out out/settle
//
// Writes OUT/summary.json, OUT/settle.csv (time series), OUT/vtk/settle.pvd when --vtk-every is
// set, and OUT/packing.txt (or --save-packing FILE) with the final packing.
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

namespace {

using S = double;
struct SettleConfig : bdem::DefaultConfig<S> {  // spring-dashpot, box of planes, gravity
  using neighbor = bdem::HalfVerletList<S>;     // each pair once
  using integrator = bdem::AbsoluteDamping<bdem::VelocityVerlet<S>>;  // optional damping of absolute motion
};
using Sim = bdem::Simulator<SettleConfig>;

int run(int argc, char** argv) {
  bdem::scenes::SettleParams p;
  bdem::app::CommonOptions common;
  common.out = "out/settle";
  double dt_fraction = 0.5;
  long long steps = 0;
  double max_time = 1.0;
  double damping = 0.0;
  double rest_tolerance = 1e-3;
  double skin_fraction = 0.1;
  double time_step = 0;
  std::string save_packing;
  std::string from_packing;
  long long csv_every = 1000;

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
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  p.validate();

  const std::filesystem::path out = common.out;
  bdem::io::ensure_output_directory(out);
  bdem::set_threads(common.threads);
  std::mt19937_64 rng(common.seed);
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
  const S skin = S(skin_fraction * 2 * p.radius_max);
  Sim sim(std::move(setup.system), {.neighbor = bdem::HalfVerletList<S>(skin), .contact = {S(p.stiffness), S(p.restitution)},
                                    .walls = setup.walls, .body_force = {{0, 0, S(-p.gravity)}},
                                    .integrator = {.eta = S(damping)}});
  const S dt_crit = sim.critical_time_step();
  sim.set_time_step(time_step > 0 ? S(time_step) : S(dt_fraction) * dt_crit);
  const S dt = sim.time_step();

  const std::size_t n = sim.system().size();
  double m_mean = 0;
  for (S m : sim.system().mass) m_mean += m;
  m_mean /= double(n);
  const double ke_rest = rest_tolerance * double(n) * m_mean * p.gravity * (p.radius_min + p.radius_max);
  const double fall_time = std::sqrt(2 * double(setup.box_hi.z() - setup.box_lo.z()) / std::max(p.gravity, 1e-12));
  const long long max_steps = steps > 0 ? steps : static_cast<long long>(std::ceil(max_time / dt));
  const long long min_steps = steps > 0 ? steps : std::min(max_steps, static_cast<long long>(std::ceil(fall_time / dt)));

  if (!common.quiet)
    std::cerr << "settle: " << n << " particles, box " << setup.box_hi.transpose() << " m, dt " << dt << " s ("
              << dt / dt_crit << " of critical " << dt_crit << " s), " << bdem::max_threads() << " threads\n";

  bdem::io::CsvWriter csv(out / "settle.csv", {"time_s", "kinetic_energy_j", "floor_force_n", "mean_coordination", "neighbor_rebuilds"});
  std::optional<bdem::io::VtkSeries> vtk;
  if (common.vtk_every > 0) {
    bdem::io::ensure_output_directory(out / "vtk");
    vtk.emplace(out / "vtk", "settle");
    vtk->write(sim.time(), bdem::io::snapshot(sim.system()));
  }
  const std::size_t floor = sim.walls().find("zmin");
  const auto t0 = std::chrono::steady_clock::now();
  long long done = 0;
  bool at_rest = false;
  double ke = 0;
  bdem::app::Progress progress(max_steps, common.quiet);
  while (done < max_steps) {
    sim.step();
    ++done;
    progress.update(done, sim.time());
    if (vtk && done % common.vtk_every == 0) vtk->write(sim.time(), bdem::io::snapshot(sim.system()));
    if (done % csv_every == 0 || done == max_steps) {
      ke = sim.kinetic_energy();
      if (!std::isfinite(ke)) throw bdem::Error("kinetic energy is not finite at step " + std::to_string(done));
      csv.row(sim.time(), ke, sim.walls()[floor].normal_force(), sim.mean_coordination(), double(sim.neighbor().rebuilds()));
      if (steps == 0 && done >= min_steps && ke < ke_rest) {
        at_rest = true;
        break;
      }
    }
  }
  progress.finish();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ke = sim.kinetic_energy();
  at_rest = at_rest || ke < ke_rest;
  csv.close();

  // Final packing and summary.
  bdem::io::Packing pk;
  pk.box_lo = setup.box_lo.cast<double>();
  pk.box_hi = setup.box_hi.cast<double>();
  double max_overlap_ratio = 0;
  for (std::size_t i = 0; i < n; ++i) {
    pk.x.push_back(sim.system().x[i].cast<double>());
    pk.r.push_back(sim.system().radius[i]);
    sim.for_each_contact(bdem::Index(i), [&](bdem::Index j, S delta, const auto&) {
      max_overlap_ratio = std::max(max_overlap_ratio, double(delta) / double(std::min(sim.system().radius[i], sim.system().radius[j])));
    });
  }
  bdem::io::write_packing(save_packing.empty() ? out / "packing.txt" : std::filesystem::path(save_packing), pk);
  if (vtk) vtk->write(sim.time(), bdem::io::snapshot(sim.system()));

  const double z = sim.mean_coordination();
  const double phi = bdem::scenes::interior_solid_fraction(sim.system(), setup.box_lo, setup.box_hi);
  bdem::io::JsonSummary js;
  js.set("scene", "settle");
  js.set("version", bdem::version_string);
  js.set("particles", static_cast<long long>(n));
  js.set("bonds", 0LL);
  js.set("steps", done);
  js.set("time_step_s", double(dt));
  js.set("critical_time_step_s", double(dt_crit));
  js.set("simulated_time_s", sim.time());
  js.set("wall_seconds", wall_s);
  js.set("threads", bdem::max_threads());
  js.set("seed", static_cast<long long>(common.seed));
  js.set("particle_steps_per_second", double(n) * double(done) / wall_s);
  js.set("mean_coordination", z);
  js.set("solid_fraction", phi);
  js.set("kinetic_energy_j", ke);
  js.set("at_rest", at_rest);
  js.set("max_overlap_over_radius", max_overlap_ratio);
  js.set("damping_per_s", damping);
  js.set("floor_force_n", double(sim.walls()[floor].normal_force()));
  js.set("total_weight_n", m_mean * double(n) * p.gravity);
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

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("settle", [&] { return run(argc, argv); });
}
