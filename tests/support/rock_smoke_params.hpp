#pragma once
// The smoke-sized uniaxial rock test shared by the unit tests (test_rock_test, test_bonds) and the
// diagnostic scripts/time_step_diagnostics/rock_smoke_transient.cpp: an 8 x 8 x 16 mm prism of
// about 270 particles, loaded at 40 1/s after 1000 relaxation steps. SI units.
#include <bdem/scenes/rock_test.hpp>

namespace bdem_test {

inline bdem::scenes::RockParams smoke_params() {
  bdem::scenes::RockParams p;
  // Smoke-sized and valid for any engine: bonds at overlaps only, touching-distance rest length
  // (the seed's prestress); a strongly compressed packing so that the bond network is rigid enough.
  p.width = 0.008;            // m: 8 x 8 x 16 mm prism, about 270 particles
  p.radius_min = 0.6e-3;      // m
  p.radius_max = 1.0e-3;      // m
  p.growth_rate = 1000;       // 1/s
  p.c_hat = 7;
  p.expansion_overlap = 0.02;
  p.packing_overlap = 0.02;
  p.bond_gap = 0;
  p.prestress_fraction = 1;
  p.bond_modulus = 100e9;     // Pa
  p.tensile_strength = 1e9;   // Pa
  p.compressive_strength = 4e9;  // Pa
  p.preload = 0;              // Pa: the top platen backs off the packing's prestress before loading
  p.servo_max_velocity = 20;  // m/s
  p.strain_rate = 40;         // 1/s
  p.relax_steps = 1000;
  p.sample_every = 10;
  p.packing_rate_radius = 0;  // the packing rates as given (the packing these tests were written with)
  return p;
}

}  // namespace bdem_test
