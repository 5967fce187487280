#pragma once
// Triaxial compression of an aggregate of rigid stones: the shear strength (Mohr-Coulomb
// friction angle) of a ballast bed, the property that sets what a sleeper can press into it.
//
// Specimen. An OedometerAssembly (the oedometer's or the sleeper's compacted aggregate, saved with
// --assembly-out) in its box x in [0, L], y in [0, W], z in [0, h]: six frictionless plane walls
// (names xmin ... zmax). Every stone moves as one rigid body (RigidClusters; the particles only
// detect contacts, frictionless linear spring-dashpots between stones, as in the oedometer's
// rigid phases); the stones' bonds are not evaluated, so the test measures interlocking of
// unbreakable stones: valid while the contact forces stay far below those that break a stone (in
// the oedometer the first bonds break from about 1.5 MPa of vertical stress; the sleeper runs at
// <= 0.25 MPa broke none). Particles with stone id -1 are free spheres (the tests' lattices).
//
// Friction (beyond the seed, whose contacts are frictionless): friction = mu > 0 gives the contacts
// between stones a tangential spring (k_t = tangential_stiffness_ratio x k) capped at mu F_n
// (CoulombSpringDashpot, contact/coulomb_spring_dashpot.hpp; its torques turn the stones); the
// walls stay frictionless (lubricated platens), and the rigid time-step bound counts the
// tangential springs. mu = 0 runs the frictionless configuration, bit for bit as before.
//
// Contact stiffness: contact_stiffness (N/m) if > 0, else k = sigma_3 d^2 / (contact_overlap
// r_mean) (d the mean stone diameter): a stone's share of sigma_3 on one contact overlaps it by
// contact_overlap x r_mean, the oedometer's compaction rule. Walls: 2 k. Dashpots: damping_ratio
// (restitution from it), with the stones' masses (ContactMass::body).
//
// Stages (SI units):
//  1. Isotropic consolidation. xmax, ymax and zmax are StressPistons (mass piston_mass_ratio x a
//     hexagonal monolayer of mean particles over the wall, raised if needed so that the explicit
//     update is stable at 0.3 / omega_p of the first time step, which is never raised; damper
//     piston_damping_ratio x critical on its contact springs, velocity filter piston_filter_time);
//     xmin, ymin, zmin are fixed. The three targets ramp from the stress each wall measures at the
//     start to sigma_3 in consolidation_ramp_time; the stones' absolute motion is damped at
//     consolidation_damping_rate. At rest when, at rest_checks consecutive checks
//     rest_check_every steps apart, the kinetic energy is below rest_kinetic_ratio x sigma_3 V and
//     every wall stress is within stress_tolerance of sigma_3; or consolidation_max_time passes
//     (result: consolidated = false, the shear is still run and the flag is reported).
//  2. Drained shear. The lid (zmax) moves into the specimen at v = strain_rate x h_0 (h_0 the
//     height at the end of stage 1); xmax and ymax keep holding sigma_3 on their current areas
//     (h W and h L: StressPiston::set_area every step); the stones' absolute damping is
//     shear_damping_rate (default 0: absolute damping would resist the deformation itself; only
//     the contact dashpots dissipate). Until the axial strain reaches max_strain.
//
// Measured, every sample_every steps of the shear (compression positive):
//   sigma_1 = F_zmax / (L W),  sigma_x = (F_xmin + F_xmax) / (2 W h),  sigma_y = (F_ymin + F_ymax) / (2 L h),
//   sigma_3 = (sigma_x + sigma_y) / 2,  q = sigma_1 - sigma_3,  p = (sigma_1 + sigma_x + sigma_y) / 3,
//   mobilised friction angle phi = asin((sigma_1 - sigma_3) / (sigma_1 + sigma_3)),
//   axial strain eps_a = (h_0 - h) / h_0, lateral eps_x = (L_0 - L) / L_0 (likewise y),
//   volumetric eps_v = 1 - L W h / (L_0 W_0 h_0) (dilation negative).
// With gravity (default 0) sigma_1 is the lid's and the floor carries the weight in addition.
// Peak: the largest phi of the running mean of the samples over peak_window_strain of axial
// strain (0: the samples themselves); residual: the mean phi over the last quarter of the strain
// range (the critical-state estimate, if the test reached max_strain); band: the angle of the
// mean stresses over the samples with band_from <= eps_a <= band_to (band_to 0: max_strain),
// asin((<sigma_1> - <sigma_3>) / (<sigma_1> + <sigma_3>)), the least noisy of the three for a
// frictionless aggregate (docs/aggregate-triaxial.md). Quasi-static measures:
// the inertial number I = strain_rate d sqrt(rho / sigma_3) (rho the stones' density) and the
// largest kinetic energy over sigma_3 V during the shear.
//
// Known answer (tests/unit/test_aggregate_triaxial.cpp): a face-centred cubic array of equal
// frictionless spheres loaded along a cube axis holds sigma_1 / sigma_3 <= 2 (the in-plane
// contacts unload; phi = asin(1/3) = 19.47 deg) and then deforms as a mechanism of the inclined
// contacts, sigma_1 / sigma_3 = 2 cot^2(theta) with cos(theta) = cos(45 deg) (1 - eps_a).
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/scenes/oedometer.hpp>
#include <bdem/wall/stress_piston.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <functional>
#include <numbers>
#include <set>
#include <string>
#include <vector>

namespace bdem::scenes {

/// Parameters of the aggregate triaxial test, SI units (header comment).
struct TriaxialParams {
  double confinement = 100e3;              ///< sigma_3, Pa
  double strain_rate = 0.25;               ///< axial, 1/s (lid speed strain_rate x h_0)
  double max_strain = 0.15;                ///< axial strain at the end of the shear
  double contact_stiffness = 0;            ///< N/m; 0: from contact_overlap
  double contact_overlap = 1e-3;           ///< k = sigma_3 d^2 / (contact_overlap r_mean)
  double damping_ratio = 0.2;              ///< contact and wall dashpots / critical
  double consolidation_damping_rate = 50;  ///< 1/s, stage 1
  double shear_damping_rate = 0;           ///< 1/s, stage 2
  double consolidation_ramp_time = 0.02;   ///< s
  double consolidation_max_time = 2;       ///< s
  double rest_kinetic_ratio = 1e-5;        ///< at rest: kinetic energy < this x sigma_3 V
  double stress_tolerance = 0.01;          ///< at rest: |sigma_wall / sigma_3 - 1| below this on every piston
  int rest_checks = 5;
  std::size_t rest_check_every = 200;      ///< steps between rest checks and time-step updates
  double piston_mass_ratio = 1;            ///< piston mass / a hexagonal monolayer of mean particles over its wall
  double piston_damping_ratio = 0.3;
  double piston_filter_time = 1e-3;        ///< s
  double gravity = 0;                      ///< m/s^2, along -z
  double dt_fraction = 0.5;                ///< time step / the rigid bodies' bound (RigidClusters::body_time_step)
  std::size_t sample_every = 100;          ///< steps between samples of the shear
  double peak_window_strain = 0.005;       ///< running mean of phi over this much axial strain for the peak; 0 = none
  double band_from = 0.03;                 ///< axial strain where the band of band_friction_angle_deg starts
  double band_to = 0;                      ///< where it ends; 0 = max_strain
  bool skip_internal_pairs = true;         ///< no sphere pairs inside one stone in the neighbor lists
  double friction = 0;                     ///< Coulomb mu between particles of different stones, [0, 10]; 0 = frictionless (the seed)
  double tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k, (0, 1] (used when friction > 0)

  void validate() const {
    require_range("confinement", confinement, 1.0, 1e9, true, true, "Pa");
    require_range("strain_rate", strain_rate, 0.0, 1e3, false, true, "1/s");
    require_range("max_strain", max_strain, 0.0, 0.5, false, true);
    if (!(contact_stiffness >= 0) || !std::isfinite(contact_stiffness))
      throw_invalid("contact_stiffness", contact_stiffness, ">= 0 and finite (0: from contact_overlap)", "N/m");
    require_range("contact_overlap", contact_overlap, 0.0, 0.1, false, true);
    require_range("damping_ratio", damping_ratio, 0.0, 1.0, false, false);
    require_range("consolidation_damping_rate", consolidation_damping_rate, 0.0, 1e6, true, true, "1/s");
    require_range("shear_damping_rate", shear_damping_rate, 0.0, 1e6, true, true, "1/s");
    require_range("consolidation_ramp_time", consolidation_ramp_time, 0.0, 1e3, true, true, "s");
    require_range("consolidation_max_time", consolidation_max_time, 0.0, 1e4, false, true, "s");
    require_range("rest_kinetic_ratio", rest_kinetic_ratio, 0.0, 1.0, false, true);
    require_range("stress_tolerance", stress_tolerance, 0.0, 1.0, false, true);
    require_range("rest_checks", rest_checks, 1, 1000000);
    if (rest_check_every < 1) throw_invalid("rest_check_every", 0.0, ">= 1", "steps");
    require_range("piston_mass_ratio", piston_mass_ratio, 1e-6, 1e6);
    require_range("piston_damping_ratio", piston_damping_ratio, 0.0, 1e3, true, true);
    require_range("piston_filter_time", piston_filter_time, 0.0, 1e3, true, true, "s");
    require_range("gravity", gravity, 0.0, 1e3, true, true, "m/s^2");
    require_range("dt_fraction", dt_fraction, 0.0, 1.0, false, true);
    if (sample_every < 1) throw_invalid("sample_every", 0.0, ">= 1", "steps");
    require_range("peak_window_strain", peak_window_strain, 0.0, 0.5, true, true);
    require_range("band_from", band_from, 0.0, 0.5, true, true);
    require_range("band_to", band_to, 0.0, 0.5, true, true);
    require_range("friction", friction, 0.0, 10.0);
    require_range("tangential_stiffness_ratio", tangential_stiffness_ratio, 0.0, 1.0, false, true);
    const double to = band_to > 0 ? band_to : max_strain;
    if (!(band_from < to))
      throw InvalidParameter("invalid parameter 'band_from' = " + std::to_string(band_from) + ": must be below band_to (or max_strain) = " +
                             std::to_string(to));
  }
};

/// One sample of the shear.
struct TriaxialSample {
  double time = 0;               ///< since the start of the shear, s
  double axial_strain = 0;       ///< eps_a
  double lateral_strain_x = 0, lateral_strain_y = 0;
  double volumetric_strain = 0;  ///< eps_v, dilation negative
  double sigma_1 = 0, sigma_x = 0, sigma_y = 0;  ///< Pa
  double friction_angle_deg = 0; ///< mobilised phi
  double kinetic_energy = 0;     ///< J
  std::size_t step = 0;          ///< shear steps
};

struct TriaxialResult {
  // specimen
  std::size_t stones = 0, particles = 0;
  double contact_stiffness = 0, wall_stiffness = 0;  ///< N/m
  double inertial_number = 0;    ///< strain_rate d sqrt(rho / sigma_3)
  // consolidation
  bool consolidated = false;     ///< stage 1 ended at rest
  std::size_t consolidation_steps = 0;
  double consolidation_time = 0, consolidation_wall_seconds = 0;  ///< s
  double start_stress_x = 0, start_stress_y = 0, start_stress_z = 0;  ///< the walls' stresses before stage 1, Pa
  double height0 = 0, length0 = 0, width0 = 0;  ///< box at the end of stage 1, m
  double solid_fraction0 = 0;    ///< stones' (polytope) volume, or the spheres' if there are no stones, over the box, end of stage 1
  // shear
  std::size_t shear_steps = 0;
  double shear_time = 0, shear_wall_seconds = 0;  ///< s
  double time_step_min = 0, time_step_max = 0;    ///< s, over both stages
  double peak_friction_angle_deg = 0;
  double peak_stress_ratio = 0;  ///< sigma_1 / sigma_3 at the peak (of the running means)
  double axial_strain_at_peak = 0, volumetric_strain_at_peak = 0;
  double residual_friction_angle_deg = 0;  ///< mean over the last quarter of the strain range; 0 if max_strain was not reached
  double band_friction_angle_deg = 0;      ///< angle of the mean stresses over [band_from, band_to] (header comment)
  double band_stress_ratio = 0;            ///< <sigma_1> / <sigma_3> there
  std::size_t band_samples = 0;
  double final_volumetric_strain = 0;
  double max_kinetic_ratio = 0;  ///< largest kinetic energy / (sigma_3 V) during the shear
  double max_confinement_error = 0;  ///< largest |sigma_3 / target - 1| over the samples past 1 % axial strain
  bool reached_max_strain = false;
  std::vector<TriaxialSample> samples;
};

namespace detail {

inline double mobilised_friction_angle_deg(double s1, double s3) {
  if (!(s1 + s3 > 0)) return 0;
  return std::asin(std::clamp((s1 - s3) / (s1 + s3), -1.0, 1.0)) * 180 / std::numbers::pi;
}

/// Box walls in the order xmin, xmax, ymin, ymax, zmin, zmax (PlaneWalls::add_box).
struct TriaxialWalls {
  std::size_t xmin, xmax, ymin, ymax, zmin, zmax;
};

}  // namespace detail

/// The frictional configuration (friction > 0): the rigid phases' with rotation and CoulombSpringDashpot.
template <class S>
struct TriaxialFrictionConfig : OedometerRigidConfig<S> {
  static constexpr bool rotation = true;
  using contact = CoulombSpringDashpot<S>;
};
using TriaxialFrictionSim = Simulator<TriaxialFrictionConfig<double>>;

/// Where a run is, for the progress hook.
struct TriaxialProgress {
  double time = 0;         ///< simulated, s
  std::size_t steps = 0;
  double time_step = 0;    ///< s
};

/// Progress hook: called after every rest check of both stages (stage 1 or 2).
using TriaxialCallback = std::function<void(int stage, const TriaxialProgress&, const TriaxialResult&)>;

namespace detail {
template <class Sim>
TriaxialResult run_aggregate_triaxial_with(const TriaxialParams& p, const OedometerAssembly& a, const TriaxialCallback& cb);
}  // namespace detail

/// Runs stages 1 and 2 on a copy of the aggregate a (its stones, box and lid height).
inline TriaxialResult run_aggregate_triaxial(const TriaxialParams& p, const OedometerAssembly& a, const TriaxialCallback& cb = {}) {
  p.validate();
  if (p.friction > 0) return detail::run_aggregate_triaxial_with<TriaxialFrictionSim>(p, a, cb);
  return detail::run_aggregate_triaxial_with<OedometerRigidSim>(p, a, cb);
}

namespace detail {

template <class Sim>
TriaxialResult run_aggregate_triaxial_with(const TriaxialParams& p, const OedometerAssembly& a, const TriaxialCallback& cb) {
  constexpr bool frictional = Sim::config::rotation;
  const std::size_t n = a.system.size();
  if (n == 0) throw InvalidParameter("invalid parameter 'aggregate': it has no particles");
  if (a.stone_of.size() != n)
    throw InvalidParameter("invalid parameter 'aggregate': " + std::to_string(a.stone_of.size()) + " stone ids for " + std::to_string(n) +
                           " particles");
  const double L = a.box_length(), W = a.width, H = a.lid;
  if (!(L > 0) || !(W > 0) || !(H > 0))
    throw InvalidParameter("invalid parameter 'aggregate': box " + std::to_string(L) + " x " + std::to_string(W) + " x " +
                           std::to_string(H) + " m, every side must be > 0");
  double r_mean = 0, rho = 0, m_total = 0, v_spheres = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = double(a.system.radius[i]);
    const Vec3<double> x = a.system.x[i];
    if (!(r > 0) || !std::isfinite(r)) throw InvalidParameter("invalid parameter 'aggregate': particle " + std::to_string(i) + " has radius " +
                                                              std::to_string(r) + " m, must be > 0");
    if (!x.allFinite() || x.x() <= 0 || x.x() >= L || x.y() <= 0 || x.y() >= W || x.z() <= 0 || x.z() >= H)
      throw InvalidParameter("invalid parameter 'aggregate': particle " + std::to_string(i) + " at (" + std::to_string(x.x()) + ", " +
                             std::to_string(x.y()) + ", " + std::to_string(x.z()) + ") m is outside its box [0, " + std::to_string(L) +
                             "] x [0, " + std::to_string(W) + "] x [0, " + std::to_string(H) + "] m");
    r_mean += r;
    m_total += double(a.system.mass[i]);
    v_spheres += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  r_mean /= double(n);
  rho = m_total / v_spheres;
  const double s3 = p.confinement;
  TriaxialResult out;
  out.particles = n;

  // stones' mean size: the polytopes' equivalent diameter, or the spheres' for free particles
  std::set<std::int32_t> ids;
  for (auto id : a.stone_of)
    if (id >= 0) ids.insert(id);
  out.stones = ids.size();
  const double d = a.mean_stone_diameter > 0 ? a.mean_stone_diameter : 2 * r_mean;
  const double k = p.contact_stiffness > 0 ? p.contact_stiffness : s3 * d * d / (p.contact_overlap * r_mean);
  out.contact_stiffness = k;
  out.wall_stiffness = 2 * k;
  out.inertial_number = p.strain_rate * d * std::sqrt(rho / s3);
  const double solids = a.stones_volume > 0 ? a.stones_volume : v_spheres;

  const double e = restitution_from_damping_ratio(p.damping_ratio);
  auto sys = with_rotation<frictional>(a.system);  // RigidClusters writes the rigid poses into it
  RigidClusters<double> rc(sys, a.stone_of, {.damping_rate = p.consolidation_damping_rate, .contact_mass = ContactMass::body});
  typename Sim::contact_type law = [&] {
    if constexpr (frictional) return typename Sim::contact_type(k, e, p.friction, p.tangential_stiffness_ratio);
    else return typename Sim::contact_type(k, e);
  }();
  Gravity<double> g;
  g.g = Vec3<double>(0, 0, -p.gravity);
  PlaneWalls<double> box;
  box.add_box(Vec3<double>::Zero(), Vec3<double>(L, W, H), 2 * k, e);
  Sim sim(std::move(sys), {.neighbor = BodyVerletList<double>(0.4 * r_mean, a.stone_of, p.skip_internal_pairs),
                           .contact = law,
                           .walls = std::move(box),
                           .body_force = g,
                           .integrator = std::move(rc)});
  auto progress = [&] { return TriaxialProgress{sim.time(), sim.steps(), double(sim.time_step())}; };
  auto& walls = sim.walls();
  const detail::TriaxialWalls wi{walls.find("xmin"), walls.find("xmax"), walls.find("ymin"), walls.find("ymax"), walls.find("zmin"),
                                 walls.find("zmax")};
  const auto t_start = std::chrono::steady_clock::now();
  auto seconds_since = [](auto t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  // time step: dt_fraction x the bodies' bound with the contacts that can form before the next
  // update (skin + 2 (v_max T + g T^2 / 2), T = rest_check_every steps, v_max the fastest sphere's
  // speed plus, in the shear only, the lid's: the consolidation does not depend on the strain rate)
  double lid_speed = 0;
  auto set_step = [&] {
    auto& integ = sim.integrator();
    const double skin = double(sim.neighbor().skin()), v = integ.max_point_speed(sim.system()) + lid_speed;
    double bound = integ.body_time_step(sim, skin);
    const double T = double(p.rest_check_every) * p.dt_fraction * bound;
    bound = std::min(bound, integ.body_time_step(sim, skin + 2 * (v * T + 0.5 * p.gravity * T * T)));
    const double dt = std::min(p.dt_fraction * bound, out.time_step_max > 0 ? out.time_step_max : p.dt_fraction * bound);
    if (!(dt > 0) || !std::isfinite(dt)) throw Error("aggregate triaxial: the rigid time-step bound is " + std::to_string(bound) + " s");
    sim.set_time_step(dt, TimeStepCheck::allow_unstable);
    out.time_step_min = out.time_step_min > 0 ? std::min(out.time_step_min, dt) : dt;
    out.time_step_max = std::max(out.time_step_max, dt);
  };
  // the box's current extents and the walls' stresses
  auto extents = [&] {
    return std::array<double, 3>{double(walls[wi.xmax].point.x() - walls[wi.xmin].point.x()),
                                 double(walls[wi.ymax].point.y() - walls[wi.ymin].point.y()),
                                 double(walls[wi.zmax].point.z() - walls[wi.zmin].point.z())};
  };
  auto stresses = [&] {
    const auto [lx, ly, h] = extents();
    return std::array<double, 3>{(double(walls[wi.xmin].normal_force()) + double(walls[wi.xmax].normal_force())) / (2 * ly * h),
                                 (double(walls[wi.ymin].normal_force()) + double(walls[wi.ymax].normal_force())) / (2 * lx * h),
                                 double(walls[wi.zmax].normal_force()) / (lx * ly)};
  };
  // explicit pistons (an implicit contact would add the lag K_t dt v to a wall that the
  // dilating specimen pushes out), their mass raised so that sqrt(N_layer k_w / M) dt <= 0.3 at
  // the first (and largest: set_step never raises it) time step
  auto piston_params = [&](double area) {
    const double n_layer = area / (2 * std::sqrt(3.0) * r_mean * r_mean);
    const double dt = double(sim.time_step()), dt_ratio = dt / 0.3;
    const double M = std::max(p.piston_mass_ratio * n_layer * m_total / double(n), n_layer * 2 * k * dt_ratio * dt_ratio);
    return StressPistonParams{.area = area, .mass = M, .damping = 0, .damping_ratio = p.piston_damping_ratio, .max_velocity = 0,
                              .velocity_filter_time = p.piston_filter_time, .implicit_contact = false};
  };
  auto kinetic = [&] { return sim.integrator().kinetic_energy(sim.system()); };

  // ---- stage 1: isotropic consolidation ----
  set_step();
  sim.step();  // forces at the start: the stresses the ramps begin from (the walls do not move in this step)
  const auto st0 = stresses();
  out.start_stress_x = st0[0];
  out.start_stress_y = st0[1];
  out.start_stress_z = st0[2];
  auto ramp = [&](double from) {
    const double T = p.consolidation_ramp_time;
    return T > 0 ? StressPath::ramp(from, (s3 - from) / T, s3, sim.time()) : StressPath::constant(s3);
  };
  std::array<StressPiston, 3> pistons{StressPiston(wi.xmax, ramp(st0[0]), piston_params(W * H)),
                                      StressPiston(wi.ymax, ramp(st0[1]), piston_params(L * H)),
                                      StressPiston(wi.zmax, ramp(st0[2]), piston_params(L * W))};
  auto update_pistons = [&](std::size_t count) {
    const auto [lx, ly, h] = extents();
    pistons[0].set_area(ly * h);
    pistons[1].set_area(lx * h);
    pistons[2].set_area(lx * ly);
    for (std::size_t q = 0; q < count; ++q) pistons[q].update(sim);
  };
  update_pistons(3);
  const double t_ramped = sim.time() + p.consolidation_ramp_time;
  int quiet = 0;
  const double t1_limit = sim.time() + p.consolidation_max_time;
  while (sim.time() < t1_limit && quiet < p.rest_checks) {
    for (std::size_t s = 0; s < p.rest_check_every; ++s) {
      sim.step();
      update_pistons(3);
    }
    const double ke = kinetic();
    if (!std::isfinite(ke)) throw Error("aggregate triaxial: the kinetic energy became non-finite in the consolidation at step " +
                                        std::to_string(sim.steps()));
    const auto [lx, ly, h] = extents();
    const auto st = stresses();
    bool still = sim.time() >= t_ramped && ke < p.rest_kinetic_ratio * s3 * lx * ly * h;
    for (double s : st) still = still && std::abs(s / s3 - 1) < p.stress_tolerance;
    quiet = still ? quiet + 1 : 0;
    out.consolidation_steps = sim.steps();
    out.consolidation_time = sim.time();
    set_step();
    if (cb) cb(1, progress(), out);
  }
  out.consolidated = quiet >= p.rest_checks;
  out.consolidation_wall_seconds = seconds_since(t_start);
  const auto [L0, W0, h0] = extents();
  out.length0 = L0;
  out.width0 = W0;
  out.height0 = h0;
  out.solid_fraction0 = solids / (L0 * W0 * h0);

  // ---- stage 2: drained shear ----
  const auto t_shear = std::chrono::steady_clock::now();
  sim.integrator().set_damping_rate(p.shear_damping_rate);
  for (std::size_t q = 0; q < 2; ++q) pistons[q].set_path(StressPath::constant(s3));
  const double v_lid = p.strain_rate * h0;
  walls[wi.zmax].velocity = walls[wi.zmax].normal * v_lid;
  lid_speed = v_lid;
  set_step();
  const double t0 = sim.time();
  const std::size_t step0 = sim.steps();
  const double V0 = L0 * W0 * h0;
  auto take_sample = [&] {
    const auto [lx, ly, h] = extents();
    const auto st = stresses();
    TriaxialSample smp;
    smp.time = sim.time() - t0;
    smp.step = sim.steps() - step0;
    smp.axial_strain = (h0 - h) / h0;
    smp.lateral_strain_x = (L0 - lx) / L0;
    smp.lateral_strain_y = (W0 - ly) / W0;
    smp.volumetric_strain = 1 - lx * ly * h / V0;
    smp.sigma_x = st[0];
    smp.sigma_y = st[1];
    smp.sigma_1 = st[2];
    smp.friction_angle_deg = detail::mobilised_friction_angle_deg(st[2], 0.5 * (st[0] + st[1]));
    smp.kinetic_energy = kinetic();
    if (!std::isfinite(smp.kinetic_energy) || !std::isfinite(smp.sigma_1))
      throw Error("aggregate triaxial: the state became non-finite in the shear at step " + std::to_string(sim.steps()));
    out.max_kinetic_ratio = std::max(out.max_kinetic_ratio, smp.kinetic_energy / (s3 * lx * ly * h));
    if (smp.axial_strain > 0.01) out.max_confinement_error = std::max(out.max_confinement_error, std::abs(0.5 * (st[0] + st[1]) / s3 - 1));
    out.samples.push_back(smp);
    return smp.axial_strain;
  };
  take_sample();
  const std::size_t per_check = std::max<std::size_t>(1, p.rest_check_every / p.sample_every) * p.sample_every;
  bool done = false;
  while (!done) {
    for (std::size_t s = 0; s < per_check && !done; ++s) {
      sim.step();
      update_pistons(2);
      if ((sim.steps() - step0) % p.sample_every == 0) done = take_sample() >= p.max_strain;
    }
    out.shear_steps = sim.steps() - step0;
    out.shear_time = sim.time() - t0;
    if (!done) set_step();
    if (cb) cb(2, progress(), out);
  }
  out.reached_max_strain = true;
  out.shear_wall_seconds = seconds_since(t_shear);

  // ---- peak and residual ----
  const auto& S = out.samples;
  std::size_t lo = 0;
  double sum = 0, best = -1;
  for (std::size_t i = 0; i < S.size(); ++i) {
    sum += S[i].friction_angle_deg;
    while (S[i].axial_strain - S[lo].axial_strain > p.peak_window_strain) sum -= S[lo++].friction_angle_deg;
    const double mean = sum / double(i - lo + 1);
    if (mean > best) {
      best = mean;
      const std::size_t c = (lo + i) / 2;  // the window's middle sample
      out.axial_strain_at_peak = S[c].axial_strain;
      out.volumetric_strain_at_peak = S[c].volumetric_strain;
    }
  }
  out.peak_friction_angle_deg = best;
  const double sn = std::sin(best * std::numbers::pi / 180);
  out.peak_stress_ratio = (1 + sn) / (1 - sn);
  double rsum = 0;
  std::size_t rn = 0;
  for (const auto& s : S)
    if (s.axial_strain >= 0.75 * p.max_strain) {
      rsum += s.friction_angle_deg;
      ++rn;
    }
  out.residual_friction_angle_deg = rn ? rsum / double(rn) : 0.0;
  const double band_to = p.band_to > 0 ? p.band_to : p.max_strain;
  double b1 = 0, b3 = 0;
  for (const auto& s : S)
    if (s.axial_strain >= p.band_from && s.axial_strain <= band_to) {
      b1 += s.sigma_1;
      b3 += 0.5 * (s.sigma_x + s.sigma_y);
      ++out.band_samples;
    }
  if (out.band_samples > 0 && b3 > 0) {
    out.band_friction_angle_deg = detail::mobilised_friction_angle_deg(b1, b3);  // the means' ratio: the sums' ratio
    out.band_stress_ratio = b1 / b3;
  }
  out.final_volumetric_strain = S.back().volumetric_strain;
  return out;
}

}  // namespace detail

}  // namespace bdem::scenes
