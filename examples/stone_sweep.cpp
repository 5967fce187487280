// stone_sweep: the single-stone crushing test of stone_crushing on the same stones at several
// time steps and platen speeds, for docs/speed-vs-error.md (bench/speed_vs_error.sh).
//
//   build/examples/stone_sweep --particles 300 --stones 2 --settings 0.1:0.2,0.5:0.2,0.5:0.4 --out out/sweep
//
// Each stone (seeds --seed, --seed + 1, ...) is cut, bonded and placed once, exactly as
// stone_crushing does it (make_crush_stone, place_stone), and then crushed once per setting
// DT:SPEED[:METHOD] (time step as a fraction of the stable step of METHOD, guard = the
// critical step (the default) or spectral, RockParams::time_step_method; platen speed in m/s) with
// run_stone_crushing, the loop of stone_crushing. The packing, which costs several times the
// crushing of a 300-particle stone, is thus paid once per stone instead of once per setting;
// with the same seed and setting the result is that of
//   stone_crushing --particles N --seed S --dt-fraction DT --platen-speed SPEED --time-step-method METHOD --threads 1
// The other parameters are stone_crushing's defaults. One thread.
//
// Writes OUT/sweep.csv: one row per stone and setting with the headline numbers, the
// crushing wall and CPU time (the packing excluded; given once per stone in packing_* columns).
// A setting whose run throws (a non-finite state: an unstable time step) gets failed = -1 and
// zeros, and the sweep goes on.
#include <bdem/app/cli.hpp>
#include <bdem/bdem.hpp>
#include <bdem/io/csv.hpp>
#include <bdem/scenes/stone_crushing.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Setting {
  double dt_fraction = 0.5, platen_speed = 0.2;
  bdem::scenes::TimeStepMethod method = bdem::scenes::TimeStepMethod::guard;
};

std::vector<Setting> parse_settings(const std::string& text) {
  std::vector<Setting> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto colon = item.find(':');
    const auto bad = [&] {
      throw bdem::app::CliError("--settings: '" + item +
                                "' is not DT:SPEED[:METHOD] (time step fraction in (0, 1], platen speed in m/s > 0, method guard "
                                "or spectral), e.g. 0.5:0.2 or 0.9:0.2:spectral");
    };
    if (colon == std::string::npos) bad();
    const auto colon2 = item.find(':', colon + 1);
    const std::string speed = item.substr(colon + 1, colon2 == std::string::npos ? std::string::npos : colon2 - colon - 1);
    const std::string method = colon2 == std::string::npos ? "guard" : item.substr(colon2 + 1);
    const auto dt = bdem::app::detail::parse_double(item.substr(0, colon));
    const auto v = bdem::app::detail::parse_double(speed);
    if (!dt || !v || !(*dt > 0 && *dt <= 1) || !(*v > 0 && *v <= 1e3) || (method != "guard" && method != "spectral")) bad();
    out.push_back({*dt, *v, bdem::scenes::time_step_method_from_string(method)});
  }
  if (out.empty()) throw bdem::app::CliError("--settings: give at least one DT:SPEED pair");
  return out;
}

int run(int argc, char** argv) {
  bdem::scenes::StoneCrushParams p;
  p.particles = 300;
  bdem::app::CommonOptions common;
  common.out = "out/stone_sweep";
  std::size_t stones = 2;
  std::string settings = "0.9:0.1";
  bdem::app::Cli cli("stone_sweep",
                     "The single-stone crushing test of stone_crushing on the same stones at several time steps and platen "
                     "speeds (speed against error). All values in SI units.");
  bdem::app::add_common_options(cli, common);
  cli.option("--particles", p.particles, "", "target particles per stone", std::pair<std::size_t, std::size_t>{10, 10000000});
  cli.option("--stones", stones, "", "stones (seeds --seed, --seed + 1, ...)", std::pair<std::size_t, std::size_t>{1, 1000});
  cli.option("--settings", settings, "list",
             "comma-separated DT:SPEED[:METHOD] (time step / stable step of METHOD = guard (default) or spectral, platen speed in m/s)");
  cli.option("--relax-steps", p.relax_steps, "steps", "damped steps on the lower platen before loading",
             std::pair<std::size_t, std::size_t>{0, 100000000});
  if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
  if (cli.was_set("--threads") && common.threads != 1)
    throw bdem::app::CliError("--threads: stone_sweep runs on one thread; omit it or pass 1");
  if (cli.was_set("--vtk-every")) throw bdem::app::CliError("--vtk-every is not supported by stone_sweep (use stone_crushing)");
  const std::vector<Setting> list = parse_settings(settings);
  p.validate();
  bdem::set_threads(1);
  const std::filesystem::path out = common.out;
  bdem::io::ensure_output_directory(out);
  bdem::io::CsvWriter csv(out / "sweep.csv",
                          {"seed", "particles", "dt_fraction", "platen_speed_m_per_s", "failed", "failure_force_n", "sigma_char_pa",
                           "breakage_strain", "failure_mode_split", "time_step_s", "loading_steps", "crushing_wall_s",
                           "crushing_cpu_s", "packing_wall_s", "packing_cpu_s", "spectral", "critical_time_step_s",
                           "final_time_step_s", "relax_steps", "stable_time_step_s"});
  for (std::size_t k = 0; k < stones; ++k) {
    const unsigned long long seed = common.seed + k;
    const std::clock_t c0 = std::clock();
    std::mt19937_64 rng(seed);
    bdem::scenes::CrushStone stone = bdem::scenes::make_crush_stone(p, rng);
    bdem::scenes::place_stone(p, stone);
    const double pack_cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    for (const Setting& s : list) {
      bdem::scenes::StoneCrushParams q = p;
      q.rock.dt_fraction = s.dt_fraction;
      q.platen_speed = s.platen_speed;
      q.rock.time_step_method = s.method;
      q.validate();
      const double spectral = s.method == bdem::scenes::TimeStepMethod::spectral ? 1.0 : 0.0;
      const std::clock_t c1 = std::clock();
      const auto t1 = std::chrono::steady_clock::now();
      bdem::scenes::CrushResult r;
      try {
        r = bdem::scenes::run_stone_crushing(q, stone);
      } catch (const bdem::Error& e) {
        // e.g. a time step that turns out unstable: a row with failed = -1, and on to the next setting
        std::fprintf(stderr, "stone_sweep: seed %llu, dt %.3g of critical, %.3g m/s: error: %s\n", seed, s.dt_fraction,
                     s.platen_speed, e.what());
        csv.row(double(seed), double(stone.body.system.size()), s.dt_fraction, s.platen_speed, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                0.0, 0.0, stone.packing_wall_seconds, pack_cpu, spectral, 0.0, 0.0, 0.0, 0.0);
        continue;
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
      const double cpu = double(std::clock() - c1) / CLOCKS_PER_SEC;
      csv.row(double(seed), double(r.particles), s.dt_fraction, s.platen_speed, r.failed ? 1.0 : 0.0, r.failure_force, r.sigma_char,
              r.breakage_strain, r.failure_mode == "split" ? 1.0 : 0.0, r.time_step, double(r.loading_steps), wall, cpu,
              stone.packing_wall_seconds, pack_cpu, spectral, r.critical_time_step, r.final_time_step, double(r.relax_steps),
              r.stable_time_step);
      if (!common.quiet)
        std::fprintf(stderr, "stone_sweep: seed %llu (%zu particles), dt %.3g of critical, %.3g m/s: %s, F %.6g N, sigma_char %.5g MPa, "
                     "%.1f s\n", seed, r.particles, s.dt_fraction, s.platen_speed, r.failed ? r.failure_mode.c_str() : "not failed",
                     r.failure_force, r.sigma_char / 1e6, wall);
    }
  }
  csv.close();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bdem::app::run_main("stone_sweep", [&] { return run(argc, argv); });
}
