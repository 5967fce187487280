// collision: a normal impact of two equal spheres with the linear spring-dashpot law, measured
// against the exact coefficient of restitution and contact duration of that law
// (contact/restitution.hpp). The cheapest scene of docs/speed-vs-error.md.
//
//   build/examples/collision --dt-fraction 0.5 --out out/collision
//
// Two spheres of radius R approach each other along x at the relative speed --speed, without
// gravity or walls. The time step is --dt-fraction x Simulator::critical_time_step() with
// max_contacts = 1: for one pair the Gershgorin bound of the simulator is then the exact
// stability limit 2/omega0 (sqrt(1 + zeta^2) - zeta) of the pair's oscillator (omega0^2 = k /
// m_eff, m_eff = m/2). A single collision depends on where, within a step, the contact starts;
// the program therefore runs --phases collisions whose initial gaps put the first touch at
// evenly spaced points of one step, and reports the mean and the largest error over them.
//
// Measured per collision, from the discrete trajectory of the integrator:
//   restitution e = -(relative normal velocity after the contact) / (before), taken once the
//     pair is in free flight again (exact: nothing acts between contacts);
//   contact time = t_end - t_start: t_start where the overlap delta crosses zero (linear
//     interpolation between the two steps around it, exact in free flight), t_end where the
//     force expression k delta + c d(delta)/dt crosses zero (linear interpolation of its
//     values at full steps; this read-out adds an O(dt^2) part to the measured error).
// References: e is the input restitution (the damping ratio is set from it with the exact
// relation of the repulsive-only law), the duration is contact_duration(k, m_eff, zeta).
//
// --scalar float runs the same collisions with float as the Simulator's scalar.
// --repeat N repeats the whole set N times for a measurable time; reported per collision: the
// wall time of everything and the CPU time of the stepping loops only (the set-up of the two
// Simulators of a collision excluded), which is what a contact costs inside a scene.
// Writes OUT/summary.json (flat, SI units) and OUT/collisions.csv (one row per phase).
#include <bdem/app/cli.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/io/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

namespace {

struct Params {
  double radius = 1e-3;        ///< m
  double density = 2650;       ///< kg/m^3
  double stiffness = 1e5;      ///< N/m
  double restitution = 0.5;    ///< in (0, 1]
  double speed = 0.1;          ///< relative approach speed, m/s
  double dt_fraction = 0.1;    ///< time step / critical time step (docs/speed-vs-error.md)
  int phases = 16;             ///< collisions with evenly spaced contact-start phases
  long long repeat = 1;        ///< repetitions of the whole set (timing only)
};

struct Collision {
  double restitution = 0, contact_time = 0, max_overlap = 0;
  long long contact_steps = 0, steps = 0;
  double cpu_seconds = 0;  ///< CPU time of the stepping loop (set-up excluded)
};

/// CPU time of the calling thread, s (POSIX; finer than std::clock).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

template <class S>
struct CollisionConfig : bdem::DefaultConfig<S> {
  using neighbor = bdem::BruteForce<S>;
  using walls = bdem::NoWalls<S>;
  using body_force = bdem::NoBodyForce<S>;
};

/// One collision; the first touch happens `phase` (in [0, 1)) of a step after a step boundary.
template <class S>
Collision collide(const Params& p, double phase, double& dt_out, double& dtc_out) {
  using Sim = bdem::Simulator<CollisionConfig<S>>;
  using V = bdem::Vec3<S>;
  // the time step does not depend on the positions: find it on a first simulator
  auto make = [&](double gap) {
    bdem::System<S> sys;
    sys.add(V(S(-(p.radius + 0.5 * gap)), 0, 0), S(p.radius), S(p.density), V(S(0.5 * p.speed), 0, 0));
    sys.add(V(S(p.radius + 0.5 * gap), 0, 0), S(p.radius), S(p.density), V(S(-0.5 * p.speed), 0, 0));
    Sim sim(std::move(sys), {.neighbor = bdem::BruteForce<S>(), .contact = {S(p.stiffness), S(p.restitution)}});
    sim.set_max_contacts(1);
    return sim;
  };
  double dt = 0, dtc = 0;
  {
    Sim probe = make(p.radius);
    dtc = double(probe.critical_time_step());
    dt = p.dt_fraction * dtc;
  }
  // gap: 3 steps of free flight plus the phase, so the first touch is at t = (3 + phase) dt
  const double gap = (3.0 + phase) * dt * p.speed;
  Sim sim = make(gap);
  sim.set_time_step(S(dt));
  const auto& X = sim.system();
  const double m_eff = 0.5 * double(X.mass[0]);
  const double c = bdem::dashpot_coefficient(double(sim.contact().damping_ratio()), p.stiffness, m_eff);
  const auto overlap = [&] { return 2 * p.radius - double(X.x[1].x() - X.x[0].x()); };
  const auto rate = [&] { return double(X.v[0].x() - X.v[1].x()); };  // d(overlap)/dt
  const double v_before = rate();
  Collision out;
  double t_prev = sim.time(), d_prev = overlap(), g_prev = p.stiffness * d_prev + c * rate();
  double t_start = -1, t_end = -1;
  const long long limit = 100000000;
  const double cpu0 = thread_cpu_seconds();
  for (long long k = 0; k < limit; ++k) {
    sim.step();
    ++out.steps;
    const double t = sim.time(), d = overlap(), g = p.stiffness * d + c * rate();
    if (t_start < 0 && d >= 0) t_start = t_prev + (t - t_prev) * (-d_prev) / (d - d_prev);
    if (t_start >= 0 && t_end < 0) {
      if (d > 0) ++out.contact_steps;
      out.max_overlap = std::max(out.max_overlap, d);
      if (g_prev > 0 && g <= 0) t_end = t_prev + (t - t_prev) * g_prev / (g_prev - g);
    }
    // free flight again: apart and no force at the last evaluation
    if (t_end >= 0 && d < 0) break;
    t_prev = t;
    d_prev = d;
    g_prev = g;
  }
  out.cpu_seconds = thread_cpu_seconds() - cpu0;
  if (t_start < 0 || t_end < 0) throw bdem::Error("collision: the contact did not end within the step limit");
  out.restitution = -rate() / v_before;
  out.contact_time = t_end - t_start;
  dt_out = dt;
  dtc_out = dtc;
  return out;
}

template <class S>
int run_scalar(const Params& p, const bdem::app::CommonOptions& common, const std::string& scalar) {
  const std::filesystem::path out = common.out;
  bdem::io::ensure_output_directory(out);
  const double m = bdem::sphere_mass(p.radius, p.density);
  const double m_eff = 0.5 * m;
  const double zeta = bdem::damping_ratio_from_restitution(p.restitution);
  const double t_ref = bdem::contact_duration(p.stiffness, m_eff, zeta);
  std::vector<Collision> cs(static_cast<std::size_t>(p.phases));
  double dt = 0, dtc = 0, loop_cpu = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long long r = 0; r < p.repeat; ++r)
    for (int k = 0; k < p.phases; ++k) {
      cs[std::size_t(k)] = collide<S>(p, (k + 0.5) / p.phases, dt, dtc);
      loop_cpu += cs[std::size_t(k)].cpu_seconds;
    }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  bdem::io::CsvWriter csv(out / "collisions.csv", {"phase", "restitution", "contact_time_s", "max_overlap_m", "contact_steps"});
  double e_mean = 0, t_mean = 0, e_err_max = 0, t_err_max = 0, steps = 0, contact_steps = 0, dmax = 0;
  for (int k = 0; k < p.phases; ++k) {
    const Collision& c = cs[std::size_t(k)];
    csv.row((k + 0.5) / p.phases, c.restitution, c.contact_time, c.max_overlap, double(c.contact_steps));
    e_mean += c.restitution / p.phases;
    t_mean += c.contact_time / p.phases;
    e_err_max = std::max(e_err_max, std::abs(c.restitution / p.restitution - 1));
    t_err_max = std::max(t_err_max, std::abs(c.contact_time / t_ref - 1));
    steps += double(c.steps) / p.phases;
    contact_steps += double(c.contact_steps) / p.phases;
    dmax = std::max(dmax, c.max_overlap);
  }
  csv.close();
  bdem::io::JsonSummary js;
  js.set("scene", "collision");
  js.set("version", bdem::version_string);
  js.set("scalar", scalar);
  js.set("particles", 2LL);
  js.set("radius_m", p.radius);
  js.set("density_kg_per_m3", p.density);
  js.set("stiffness_n_per_m", p.stiffness);
  js.set("relative_speed_m_per_s", p.speed);
  js.set("damping_ratio", zeta);
  js.set("dt_fraction", p.dt_fraction);
  js.set("time_step_s", dt);
  js.set("critical_time_step_s", dtc);
  js.set("phases", static_cast<long long>(p.phases));
  js.set("restitution_reference", p.restitution);
  js.set("restitution_mean", e_mean);
  js.set("restitution_error_mean", e_mean / p.restitution - 1);
  js.set("restitution_error_max_abs", e_err_max);
  js.set("contact_time_reference_s", t_ref);
  js.set("contact_time_mean_s", t_mean);
  js.set("contact_time_error_mean", t_mean / t_ref - 1);
  js.set("contact_time_error_max_abs", t_err_max);
  js.set("max_overlap_m", dmax);
  js.set("mean_steps_in_contact", contact_steps);
  js.set("mean_steps_per_collision", steps);
  js.set("repeat", p.repeat);
  js.set("wall_seconds", wall);
  js.set("wall_seconds_per_collision", wall / double(p.repeat * p.phases));
  js.set("cpu_seconds_per_collision", loop_cpu / double(p.repeat * p.phases));
  js.set("threads", 1LL);
  js.write(out / "summary.json");
  if (!common.quiet)
    std::printf("%s, dt %.4g s (%.3g of critical %.4g s), %.1f steps in contact: restitution %.6f (ref %.6f, %+.3f %%), "
                "contact time %.6g s (ref %.6g s, %+.3f %%)\n",
                scalar.c_str(), dt, p.dt_fraction, dtc, contact_steps, e_mean, p.restitution, 100 * (e_mean / p.restitution - 1),
                t_mean, t_ref, 100 * (t_mean / t_ref - 1));
  return 0;
}

int run(int argc, char** argv) {
  Params p;
  bdem::app::CommonOptions common;
  common.out = "out/collision";
  std::string scalar = "double";
  bdem::app::Cli cli("collision",
                     "Normal impact of two equal spheres (linear spring-dashpot) against the exact restitution and contact "
                     "duration of the law. All values in SI units.");
  bdem::app::add_common_options(cli, common);
  cli.option("--radius", p.radius, "m", "sphere radius", std::pair{1e-9, 10.0});
  cli.option("--density", p.density, "kg/m^3", "sphere density", std::pair{1e-6, 1e6});
  cli.option("--stiffness", p.stiffness, "N/m", "normal spring stiffness", std::pair{1e-6, 1e15});
  cli.option("--restitution", p.restitution, "", "coefficient of restitution, in (0, 1]", std::pair{1e-6, 1.0});
  cli.option("--speed", p.speed, "m/s", "relative approach speed", std::pair{1e-9, 1e3});
  cli.option("--dt-fraction", p.dt_fraction, "", "time step / critical time step of the pair", std::pair{1e-4, 1.0});
  cli.option("--phases", p.phases, "", "collisions with evenly spaced contact-start phases within a step", std::pair{1, 100000});
  cli.option("--repeat", p.repeat, "", "repetitions of the whole set, for the wall time only", std::pair{1LL, 1000000000LL});
  cli.choice("--scalar", scalar, {"double", "float"}, "scalar type of the Simulator");
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  if (cli.was_set("--threads") && common.threads != 1 && common.threads != 0)
    throw bdem::app::CliError("--threads: the collision runs on one thread (two particles); omit it or pass 1");
  if (cli.was_set("--vtk-every")) throw bdem::app::CliError("--vtk-every is not supported by collision (two particles; see collisions.csv)");
  bdem::set_threads(1);
  return scalar == "float" ? run_scalar<float>(p, common, scalar) : run_scalar<double>(p, common, scalar);
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("collision", [&] { return run(argc, argv); });
}
