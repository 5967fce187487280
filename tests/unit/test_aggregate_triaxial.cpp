// bdem-test-group: scenes
// The aggregate triaxial test (scenes/aggregate_triaxial.hpp) against a known answer: a face-
// centred cubic array of equal frictionless spheres, cube axes along the box, loaded along z.
// With contact forces F_h on the 4 in-plane (xy) contacts and F_v on the 8 inclined ones (xz, yz,
// at theta = 45 deg from z) the mean stress of the array is sigma_zz ~ 8 F_v cos^2(theta) and
// sigma_xx ~ 4 F_h / 2 + 4 F_v sin^2(theta), so sigma_1 / sigma_3 = 2 at most (F_h = 0 with
// frictionless contacts: phi = asin(1/3) = 19.47 deg). Past that the array is a mechanism of its
// inclined contacts (the layers slide into each other's hollows, the sides move out): the ratio
// is 2 cot^2(theta) with cos(theta) = cos(45 deg) (h - 2 r) / (h_0 - 2 r), h the box height (the
// lattice spans h - 2 r between the centres of its first and last layers); the test counts the
// contacts of the finite array instead of the infinite one (1.826 instead of 2 at the peak for
// 4 x 4 x 6 half cells, 1.904 for 6 x 6 x 8). Both hold up to the overlaps (sigma_3 r^2 / k ~ 1e-4 r here) and the
// inertia of a finite strain rate.
#include <bdem/scenes/aggregate_triaxial.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

namespace {

using bdem::scenes::OedometerAssembly;
using bdem::scenes::TriaxialParams;

constexpr double kR = 0.01, kRho = 2650;

/// FCC sites (i, j, k) sqrt(2) r, i + j + k even, in a box touching the outer layers.
OedometerAssembly fcc_specimen(int nx, int ny, int nz) {
  OedometerAssembly a;
  const double half = std::sqrt(2.0) * kR;  // half the cube edge: the layer spacing along an axis
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k <= nz; ++k)
        if ((i + j + k) % 2 == 0) a.system.add(bdem::Vec3<double>(kR + i * half, kR + j * half, kR + k * half), kR, kRho);
  a.stone_of.assign(a.system.size(), -1);
  a.length = 2 * kR + nx * half;
  a.width = 2 * kR + ny * half;
  a.lid = 2 * kR + nz * half;
  a.box_height = a.lid;
  a.mean_radius = kR;
  for (std::size_t i = 0; i < a.system.size(); ++i) {
    a.total_mass += double(a.system.mass[i]);
    a.spheres_volume += 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  }
  return a;
}

TriaxialParams fcc_params() {
  TriaxialParams p;
  p.confinement = 1e4;        // Pa: ~3 N per contact
  p.contact_stiffness = 1e6;  // N/m: overlaps ~3e-6 m = 3e-4 r
  p.strain_rate = 0.01;       // 1/s: at 0.05 1/s the peak overshoots the quasi-static corner by 1.5 % (inertia), here by < 0.1 %
  p.max_strain = 0.05;
  p.sample_every = 40;
  p.rest_check_every = 200;
  p.peak_window_strain = 0;   // the cusp of the peak is the answer: no running mean
  p.consolidation_ramp_time = 0.01;
  return p;
}

double ratio_of(const bdem::scenes::TriaxialSample& s) { return s.sigma_1 / (0.5 * (s.sigma_x + s.sigma_y)); }

}  // namespace

TEST_CASE("aggregate triaxial: a frictionless FCC array peaks where its in-plane contacts unload and then follows its mechanism",
          "[triaxial]") {
  const int nx = 4, ny = 4, nz = 6;  // half cells, 88 spheres (6 x 6 x 8, 172 spheres, agreed as well: peak 1.9029 / 1.9037)
  const auto a = fcc_specimen(nx, ny, nz);
  const TriaxialParams p = fcc_params();
  const auto r = bdem::scenes::run_aggregate_triaxial(p, a);
  REQUIRE(r.consolidated);
  REQUIRE(r.reached_max_strain);
  CHECK(r.stones == 0);
  CHECK(r.particles == a.system.size());
  // isotropic state: every wall at sigma_3
  const auto& s0 = r.samples.front();
  CHECK(s0.sigma_x == Approx(p.confinement).epsilon(0.01));
  CHECK(s0.sigma_y == Approx(p.confinement).epsilon(0.01));
  CHECK(s0.sigma_1 == Approx(p.confinement).epsilon(0.01));
  // the mechanism, counted on the finite array: all inclined contacts carry one force F at
  // theta from z (cos(theta) = (h - 2 r) / (2 r n_z)); a horizontal cut crosses
  // n_x (n_y + 1) + n_y (n_x + 1) of them, a cut normal to x n_z (n_y + 1), so
  // sigma_1 / sigma_x = cot(theta) [n_x (n_y + 1) + n_y (n_x + 1)] h / (n_z (n_y + 1) L_x), which is
  // 2 cot^2(theta) for an infinite array; L_x = 2 r + 2 r n_x sin(theta)
  const double h0 = r.height0, L0 = r.length0;
  auto mechanism = [&](double h, double& lx) {
    const double theta = std::acos((h - 2 * kR) / (2 * kR * nz));
    lx = 2 * kR + 2 * kR * nx * std::sin(theta);
    return double(nx * (ny + 1) + ny * (nx + 1)) * h / (std::tan(theta) * nz * (ny + 1) * lx);
  };
  double lx_peak = 0;
  const double ratio_peak = mechanism(h0, lx_peak);  // theta = 45 deg up to the overlaps
  INFO("peak ratio " << r.peak_stress_ratio << " at axial strain " << r.axial_strain_at_peak << "; array at 45 deg: " << ratio_peak);
  CHECK(ratio_peak == Approx(1.826).epsilon(1e-3));
  CHECK(r.peak_stress_ratio == Approx(ratio_peak).epsilon(0.005));
  CHECK(r.axial_strain_at_peak < 0.005);
  int checked = 0;
  for (const auto& s : r.samples) {
    if (s.axial_strain < 0.01) continue;
    const double h = h0 * (1 - s.axial_strain);
    double lx_expected = 0;
    const double expected = mechanism(h, lx_expected);
    INFO("axial strain " << s.axial_strain << ": ratio " << ratio_of(s) << ", expected " << expected);
    CHECK(ratio_of(s) == Approx(expected).epsilon(0.005));
    CHECK(L0 * (1 - s.lateral_strain_x) == Approx(lx_expected).epsilon(1e-3));
    CHECK(s.sigma_x == Approx(p.confinement).epsilon(0.005));
    CHECK(s.sigma_y == Approx(p.confinement).epsilon(0.005));
    ++checked;
  }
  CHECK(checked > 20);
  // the band (3 % to the end): the angle of the samples' mean stresses
  double b1 = 0, b3 = 0;
  std::size_t nb = 0;
  for (const auto& s : r.samples)
    if (s.axial_strain >= p.band_from && s.axial_strain <= p.max_strain) {
      b1 += s.sigma_1;
      b3 += 0.5 * (s.sigma_x + s.sigma_y);
      ++nb;
    }
  CHECK(r.band_samples == nb);
  CHECK(r.band_stress_ratio == Approx(b1 / b3).epsilon(1e-12));
  CHECK(r.band_friction_angle_deg == Approx(std::asin((b1 - b3) / (b1 + b3)) * 180 / std::numbers::pi).epsilon(1e-12));
  double lx = 0;
  CHECK(r.band_stress_ratio < mechanism(h0 * (1 - p.band_from), lx));  // the mechanism softens through the band
  CHECK(r.band_stress_ratio > mechanism(h0 * (1 - p.max_strain), lx));
  // dilatant: the mechanism opens the array
  CHECK(r.final_volumetric_strain < -0.005);
  CHECK(r.max_kinetic_ratio < 0.01);
}

TEST_CASE("aggregate triaxial: bad input is refused with the parameter's name", "[triaxial]") {
  auto a = fcc_specimen(2, 2, 2);
  TriaxialParams p = fcc_params();
  p.confinement = -1;
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, a), Catch::Contains("confinement"));
  p = fcc_params();
  p.max_strain = 0.9;
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, a), Catch::Contains("max_strain"));
  p = fcc_params();
  p.band_from = 0.06;  // beyond max_strain 0.05
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, a), Catch::Contains("band_from"));
  p = fcc_params();
  a.system.x[0].z() = a.lid + 0.01;  // a particle above the lid
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, a), Catch::Contains("outside its box"));
  OedometerAssembly empty;
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, empty), Catch::Contains("no particles"));
}

TEST_CASE("aggregate triaxial: with friction mu the FCC mechanism carries more than without, at most its sliding answer cot(theta - atan mu) / cot(theta)",
          "[triaxial][friction]") {
  // The same array with CoulombSpringDashpot contacts (friction mu). If no sphere turned, every
  // inclined contact would slide along the mechanism (its tangential spring saturates within
  // ~1e-4 of axial strain here) with its force leaning by phi_mu = atan(mu) towards the axis:
  // horizontal / vertical component tan(theta - phi_mu) instead of tan(theta), the ratio of the
  // frictionless count times cot(theta - phi_mu) / cot(theta) (1.5 at 45 deg for mu = 0.2). In
  // the interior the friction torques on a sphere cancel pair by pair; the spheres on the edges
  // where the floor or the lid meets a side wall have contacts on one side only, turn, and let
  // part of their contacts roll: the array carries less than the sliding answer (measured: 2.500
  // against 2.615 at 1 % axial strain, 4.4 % less) but far more than without friction (1.747).
  const int nx = 4, ny = 4, nz = 6;
  const auto a = fcc_specimen(nx, ny, nz);
  TriaxialParams p = fcc_params();
  p.max_strain = 0.02;
  p.strain_rate = 0.02;  // twice the frictionless case's: the frictional time step is 1.8x shorter
  p.band_from = 0.01;
  const double mu = 0.2, phi_mu = std::atan(mu);
  p.friction = mu;
  const auto r = bdem::scenes::run_aggregate_triaxial(p, a);
  REQUIRE(r.consolidated);
  REQUIRE(r.reached_max_strain);
  const double h0 = r.height0;
  auto mechanism = [&](double h, double phi) {
    const double theta = std::acos((h - 2 * kR) / (2 * kR * nz));
    const double lx = 2 * kR + 2 * kR * nx * std::sin(theta);
    return double(nx * (ny + 1) + ny * (nx + 1)) * h / (std::tan(theta - phi) * nz * (ny + 1) * lx);
  };
  int checked = 0;
  for (const auto& s : r.samples) {
    if (s.axial_strain < 0.01) continue;
    const double h = h0 * (1 - s.axial_strain);
    const double sliding = mechanism(h, phi_mu), frictionless = mechanism(h, 0);
    INFO("axial strain " << s.axial_strain << ": ratio " << ratio_of(s) << ", sliding answer " << sliding << ", frictionless " << frictionless);
    CHECK(ratio_of(s) < sliding * 1.005);
    CHECK(ratio_of(s) > frictionless + 0.85 * (sliding - frictionless));
    CHECK(s.sigma_x == Approx(p.confinement).epsilon(0.01));
    ++checked;
  }
  CHECK(checked > 5);
  // a bad friction coefficient is refused by name
  p.friction = -0.1;
  CHECK_THROWS_WITH(bdem::scenes::run_aggregate_triaxial(p, a), Catch::Contains("friction"));
}
