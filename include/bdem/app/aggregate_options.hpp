#pragma once
// Command-line options of the aggregate generation shared by the oedometer and sleeper programs:
// the method (sedimentation or inflation, scenes/oedometer.hpp "Generation") and the inflation's
// parameters. SI units.
//
//   std::string method = bdem::scenes::to_string(p.generation);
//   bdem::app::add_inflation_options(cli, p, method);
//   cli.parse(argc, argv);
//   p.generation = bdem::app::aggregate_method_from_string(method);

#include "bdem/app/cli.hpp"
#include "bdem/scenes/oedometer.hpp"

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

}  // namespace bdem::app
