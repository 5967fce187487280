// The smoke-sized uniaxial test of tests/unit/test_rock_test.cpp (its parameters,
// tests/support/rock_smoke_params.hpp: preload 0, 1000 relaxation steps, 40 1/s) run once with the guard's step and once with the
// spectral step (both x 0.9, one thread): time steps, peak, broken bonds, how the test stopped,
// and the first 40 stress samples (strain, MPa) after the relaxation. Source of the numbers on
// the unloading transient in docs/speed-vs-error.md ("Spectral time step", why the default was
// held back). Build: g++ -std=c++20 -O2 -fopenmp -Iinclude -Itests -isystem /usr/include/eigen3
//   scripts/time_step_diagnostics/rock_smoke_transient.cpp -o /tmp/rock_smoke_transient
#include <bdem/scenes/rock_test.hpp>
#include <support/rock_smoke_params.hpp>
#include <cstdio>
#include <random>
using bdem_test::smoke_params;
int main() {
  bdem::set_threads(1);
  for (int m = 0; m < 2; ++m) {
    auto p = smoke_params();
    p.time_step_method = m ? bdem::scenes::TimeStepMethod::spectral : bdem::scenes::TimeStepMethod::guard;
    std::mt19937_64 rng(1);
    const auto sp = bdem::scenes::make_specimen<double>(p, bdem::scenes::RockTestKind::uniaxial, rng);
    const auto r = bdem::scenes::run_rock_test(p, bdem::scenes::RockTestKind::uniaxial, sp);
    std::printf("%s: dt %g -> %g crit %g stable %g peak %g at %g broken %zu before %zu stopped %s initial %g final strain %g samples %zu\n",
      m ? "spectral" : "guard", r.time_step, r.final_time_step, r.critical_time_step, r.stable_time_step, r.peak_stress, r.strain_at_peak, (size_t)r.broken_bonds, (size_t)r.broken_before_loading, r.stopped_by.c_str(), r.initial_stress, r.final_strain, r.samples.size());
    for (std::size_t k = 0; k < 40 && k < r.samples.size(); ++k) std::printf("   %.3g %.3g\n", r.samples[k].strain, r.samples[k].stress / 1e6);
  }
}
