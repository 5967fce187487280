#pragma once
// Scene: the sleeper test of scenes/sleeper.hpp on a bed of rigid, unbreakable stones, with or
// without friction between them (beyond the seed, whose stones are bonded, breakable and
// frictionless). docs/sleeper.md, "Rigid stones, with and without friction".
//
// Why: in the bonded test the bed's stones slide aside under the sleeper and no bond breaks
// (docs/sleeper.md, "The full run"); the triaxial test of the same bed with friction between its
// stones (docs/aggregate-triaxial.md) puts its bearing capacity near the seed's 4.7 MPa. Rigid
// stones take friction with its full moments; the bonded stones take it only on spheres that do
// not spin (central-force bonds give a sphere no resistance to its own spin; run_sleeper_friction),
// and locked_spin = true runs the rigid stones with that same approximation, to measure it.
//
// The same bed (an OedometerAssembly), walls, sleeper, settling, loading, samples and evaluation
// as run_sleeper (SleeperParams), with these differences:
//   - every stone moves as one rigid body (RigidClusters; the particles only detect contacts, as
//     in the oedometer's rigid phases and the aggregate triaxial test); the stones' bonds are not
//     evaluated, so nothing breaks. Particles with stone id -1 are free spheres.
//   - contacts between particles of different stones: the linear spring-dashpot with the bonded
//     test's stiffness k_c (the mean breakable bond stiffness) and restitution, the dashpot with
//     the stones' masses (ContactMass::body); friction = mu > 0 adds the tangential spring
//     tangential_stiffness_ratio x k_c capped at mu F_n (CoulombSpringDashpot) and its torques;
//     with locked_spin the tangential force acts on the sphere's centre (no sphere torque), which
//     moves its moment about the stone's centre by r_i n x F_t (the bonded stones' friction).
//     The walls and the sleeper stay frictionless (wall_stiffness_factor x k_c, as run_sleeper).
//   - time step: bed.rigid_dt_fraction x RigidClusters::body_time_step with the contacts within
//     reach before the next update (skin + 2 (v T + g T^2 / 2), v the fastest sphere plus the
//     sleeper's speed, T = bed.rest_check_every steps), at most 0.1 / damping rate, taken again
//     every bed.rest_check_every steps (the rigid phases' rule).
//   - an extra measure per sample: the largest contact force on one particle (the norm of the
//     sum of its contact and wall forces, gravity removed), against which the mean bond strengths
//     of the stones (reported) say whether bonded stones would have broken.
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/scenes/aggregate_triaxial.hpp>
#include <bdem/scenes/sleeper.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace bdem::scenes {

/// What the rigid-stone sleeper test adds to SleeperParams (header comment).
struct RigidSleeperParams {
  double friction = 0;                            ///< Coulomb mu between particles of different stones, [0, 10]; 0 = frictionless
  double tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k_c, (0, 1] (used when friction > 0)
  bool locked_spin = false;  ///< friction > 0: the tangential force on the sphere centres, without its torque (the bonded stones' approximation)

  void validate() const {
    require_range("friction", friction, 0.0, 10.0);
    require_range("tangential_stiffness_ratio", tangential_stiffness_ratio, 0.0, 1.0, false, true);
  }
};

/// Result of the rigid-stone test: the fields of run_sleeper that apply (no bonds are evaluated:
/// the break counts are 0) and the particle forces.
struct RigidSleeperResult {
  SleeperResult sleeper;                      ///< samples, stresses, peaks, kinetic ratios, time steps (the smallest and largest: time_step_min / _max)
  std::vector<double> max_particle_force;     ///< N, per sample: the largest contact force on one particle
  double max_particle_force_overall = 0;      ///< N, the largest of them
  double strain_at_max_particle_force = 0;
  double mean_bond_tensile_strength = 0;      ///< N, undamaged, over the breakable bonds of the stones
  double mean_bond_compressive_strength = 0;  ///< N
  double time_step_min = 0, time_step_max = 0;
  double friction = 0;
};

/// Hooks of the rigid-stone test.
struct RigidSleeperCallbacks {
  std::function<void(const SleeperSample&, double max_particle_force)> on_sample;
  std::function<void(const System<double>&)> on_settled;  ///< the sleeper in place
  std::function<void(const System<double>&)> on_end;
  std::function<void(double strain, double time)> on_progress;  ///< every bed.rest_check_every loading steps
};

namespace detail {

template <class Sim>
RigidSleeperResult run_rigid_sleeper_with(const SleeperParams& p, const RigidSleeperParams& q, const OedometerAssembly& a,
                                          const RigidSleeperCallbacks& cb);

}  // namespace detail

/// The rigid-stone frictionless configuration (friction = 0), the frictional one, and the
/// frictional one on spheres without spin (locked_spin).
using RigidSleeperSim = OedometerRigidSim;
using RigidSleeperFrictionSim = TriaxialFrictionSim;
template <class S = double>
struct RigidLockedSpinFrictionConfig : OedometerRigidConfig<S> {
  static constexpr bool locked_spin = true;
  using contact = CoulombSpringDashpot<S>;
};
using RigidSleeperLockedSpinSim = Simulator<RigidLockedSpinFrictionConfig<double>>;

/// The sleeper test on the bed `a` with its stones rigid (header comment).
inline RigidSleeperResult run_rigid_sleeper(const SleeperParams& p, const RigidSleeperParams& q, const OedometerAssembly& a,
                                            const RigidSleeperCallbacks& cb = {}) {
  p.validate();
  q.validate();
  if (q.friction > 0 && q.locked_spin) return detail::run_rigid_sleeper_with<RigidSleeperLockedSpinSim>(p, q, a, cb);
  if (q.friction > 0) return detail::run_rigid_sleeper_with<RigidSleeperFrictionSim>(p, q, a, cb);
  return detail::run_rigid_sleeper_with<RigidSleeperSim>(p, q, a, cb);
}

namespace detail {

template <class Sim>
RigidSleeperResult run_rigid_sleeper_with(const SleeperParams& p, const RigidSleeperParams& q, const OedometerAssembly& a,
                                          const RigidSleeperCallbacks& cb) {
  using S = double;
  constexpr bool frictional = Sim::tangential_contacts;
  const auto t_start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  const std::size_t n = a.system.size();
  if (n == 0) throw InvalidParameter("invalid parameter 'bed': it has no particles");
  if (a.stone_of.size() != n)
    throw InvalidParameter("invalid parameter 'bed': " + std::to_string(a.stone_of.size()) + " stone ids for " + std::to_string(n) +
                           " particles");
  const double L = a.box_length(), W = a.width, h0 = a.lid;
  if (!(h0 > 0) || !(L > 0) || !(W > 0))
    throw InvalidParameter("invalid parameter 'bed': box " + std::to_string(L) + " x " + std::to_string(W) + " m, height " +
                           std::to_string(h0) + " m; every one must be > 0 (not compacted?)");
  const double kc = a.mean_bond_stiffness;
  if (!(kc > 0)) throw InvalidParameter("invalid parameter 'bed': mean bond stiffness " + std::to_string(kc) + " N/m, must be > 0");

  RigidSleeperResult out;
  out.friction = q.friction;
  SleeperResult& res = out.sleeper;
  res.h0 = h0;
  const double e = restitution_from_damping_ratio(p.bed.stone.rock.damping_ratio);
  const double kw = p.wall_stiffness_factor * kc;
  res.contact_stiffness = kc;
  res.wall_stiffness = kw;
  {
    double st = 0, sc = 0;
    std::size_t nb = 0;
    for (std::size_t b = 0; b < a.bonds.size(); ++b)
      if (a.bonds.breakable[b]) {
        st += double(a.bonds.tensile_strength[b]);
        sc += double(a.bonds.compressive_strength[b]);
        ++nb;
      }
    out.mean_bond_tensile_strength = nb ? st / double(nb) : 0.0;
    out.mean_bond_compressive_strength = nb ? sc / double(nb) : 0.0;
  }
  double r_mean = 0, r_max = 0;
  for (auto r : a.system.radius) {
    r_mean += double(r);
    r_max = std::max(r_max, double(r));
  }
  r_mean /= double(n);

  // walls and the parked sleeper, as run_sleeper
  res.sleeper_length = p.sleeper_length_ratio * L;
  res.sleeper_width = W;
  const Vec3<S> half(0.5 * res.sleeper_length, 0.5 * W + 2 * r_max, 0.5 * p.sleeper_thickness_ratio * h0);
  SleeperWalls sw = sleeper_walls(L, W, h0, half, kw, e);
  const std::size_t floor = sw.floor, sleeper = sw.sleeper;
  PlaneWalls<S> walls = std::move(sw.walls);
  {
    const double kappa = q.friction > 0 ? q.tangential_stiffness_ratio : p.bed.bonded_tangential_stiffness_ratio;
    if (p.bed.wall_friction > 0) walls.set_friction_all(p.bed.wall_friction, kappa);
    if (p.sleeper_face_friction() != p.bed.wall_friction) walls.set_friction(sleeper, p.sleeper_face_friction(), kappa);
  }

  auto sys = with_rotation<Sim::config::rotation>(a.system);
  for (auto& v : sys.v) v.setZero();
  RigidClusters<S> rc(sys, a.stone_of, {.damping_rate = p.settle_damping_rate, .contact_mass = ContactMass::body});
  typename Sim::contact_type law = [&] {
    if constexpr (frictional) return typename Sim::contact_type(kc, e, q.friction, q.tangential_stiffness_ratio);
    else return typename Sim::contact_type(kc, e);
  }();
  Gravity<S> g;
  g.g = Vec3<S>(0, 0, -p.bed.gravity);
  Sim sim(std::move(sys), {.neighbor = BodyVerletList<S>(0.4 * r_mean, a.stone_of, true),
                           .contact = law,
                           .walls = std::move(walls),
                           .body_force = g,
                           .integrator = std::move(rc)});
  auto& SW = sim.walls();

  // the rigid time step (header comment), with the sleeper's speed once it moves
  double sleeper_speed = 0, damping = p.settle_damping_rate;
  auto set_step = [&] {
    auto& integ = sim.integrator();
    const double skin = double(sim.neighbor().skin()), v = integ.max_point_speed(sim.system()) + sleeper_speed;
    double bound = integ.body_time_step(sim, skin);
    const double T = double(p.bed.rest_check_every) * p.bed.rigid_dt_fraction * bound;
    bound = std::min(bound, integ.body_time_step(sim, skin + 2 * (v * T + 0.5 * p.bed.gravity * T * T)));
    double dt = p.bed.rigid_dt_fraction * bound;
    if (damping > 0) dt = std::min(dt, 0.1 / damping);
    if (!(dt > 0) || !std::isfinite(dt)) throw Error("rigid sleeper: the rigid time-step bound is " + std::to_string(bound) + " s");
    sim.set_time_step(dt, TimeStepCheck::allow_unstable);
    res.stable_time_step = bound;
    out.time_step_min = out.time_step_min > 0 ? std::min(out.time_step_min, dt) : dt;
    out.time_step_max = std::max(out.time_step_max, dt);
  };
  auto kinetic = [&](const char* phase) {
    const double ke = sim.integrator().kinetic_energy(sim.system());
    if (!std::isfinite(ke))
      throw Error(std::string("rigid sleeper: the kinetic energy became non-finite while ") + phase + " at step " +
                  std::to_string(sim.steps()));
    return ke;
  };

  // 1. settling with a free top surface
  set_step();
  const double ke_rest = p.settle_kinetic_ratio * a.total_mass * p.bed.gravity * h0;
  int quiet = 0;
  const double t_settle_end = sim.time() + p.settle_time;
  while (sim.time() < t_settle_end && quiet < p.bed.rest_checks) {
    for (std::size_t s = 0; s < p.bed.rest_check_every; ++s) sim.step();
    quiet = kinetic("settling") < ke_rest ? quiet + 1 : 0;
    set_step();
  }
  res.settle_steps = sim.steps();
  res.settled = quiet >= p.bed.rest_checks;
  res.settle_wall_seconds = seconds();

  // 2. the sleeper on the highest particle within one radius of its footprint
  {
    const SleeperStart start = sleeper_start(sim.system(), L, res.sleeper_length, a.mean_radius);
    res.top_after_settling = start.top;
    res.sleeper_start = start.bottom;
  }
  res.sleeper_speed = p.strain_rate * h0;
  SW[sleeper].point = Vec3<S>(0.5 * L, 0.5 * W, res.sleeper_start + half.z());
  SW[sleeper].start_point = SW[sleeper].point;
  SW[sleeper].velocity = Vec3<S>(0, 0, -res.sleeper_speed);
  sim.integrator().set_damping_rate(p.loading_damping_rate);
  damping = p.loading_damping_rate;
  sleeper_speed = res.sleeper_speed;
  set_step();
  // the hooks see positions and velocities (a copy without the spin fields of the frictional configuration)
  auto plain = [&] { return with_rotation<false>(sim.system()); };
  if (cb.on_settled) cb.on_settled(plain());

  // 3. loading
  const double t0 = sim.time(), area = res.sleeper_length * W, floor_area = L * W;
  const Vec3<S> gv = sim.body_force().acceleration();
  double work = 0;
  std::size_t step = 0;
  auto sample = [&] {
    const auto& X = sim.system();
    SleeperSample s;
    s.time = sim.time() - t0;
    s.displacement = -double(SW[sleeper].displacement().z());
    s.strain = s.displacement / h0;
    s.stress = double(SW[sleeper].normal_force()) / area;
    s.floor_stress = double(SW[floor].normal_force()) / floor_area;
    s.kinetic_energy = kinetic("loading");
    s.rigid_kinetic_energy = s.kinetic_energy;  // the stones are rigid: all of it
    s.work = work;
    double fmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // the sphere's own weight (sys.mass; inv_mass holds the body's with ContactMass::body)
      fmax = std::max(fmax, (X.f[i].template cast<double>() - double(X.mass[i]) * gv.template cast<double>()).norm());
      const double ov = double(SW.overlap(sleeper, X.x[i], X.radius[i]));
      if (ov > 0) {
        ++s.touching;
        s.max_overlap = std::max(s.max_overlap, ov / a.mean_radius);
      }
    }
    s.step = step;
    res.samples.push_back(s);
    out.max_particle_force.push_back(fmax);
    if (fmax > out.max_particle_force_overall) {
      out.max_particle_force_overall = fmax;
      out.strain_at_max_particle_force = s.strain;
    }
    if (cb.on_sample) cb.on_sample(s, fmax);
    return s.strain;
  };
  sample();
  res.stopped_by = "max_steps";
  bool done = false;
  while (!done && step < p.max_steps) {
    const double f_before = double(SW[sleeper].normal_force());
    sim.step();
    ++step;
    work += 0.5 * (f_before + double(SW[sleeper].normal_force())) * res.sleeper_speed * double(sim.time_step());
    const double strain = -double(SW[sleeper].displacement().z()) / h0;
    done = strain >= p.max_strain;
    if (step % p.sample_every == 0 || done) sample();
    if (step % p.bed.rest_check_every == 0 && !done) {
      set_step();
      if (cb.on_progress) cb.on_progress(strain, sim.time() - t0);
    }
  }
  if (done) res.stopped_by = "max_strain";
  res.loading_steps = step;
  res.time_step = double(sim.time_step());
  res.time_step_method = "rigid";
  evaluate_sleeper_samples(p, res);
  res.stones_intact = a.stone_volume.size();
  res.stones_intact_fraction = 1;
  res.footprint_fraction = p.sleeper_length_ratio;
  if (cb.on_end) cb.on_end(plain());
  res.wall_seconds = seconds();
  return out;
}

}  // namespace detail

}  // namespace bdem::scenes
