#pragma once
// Scene: oedometric compression of a small aggregate of breakable ballast stones (seed section
// 5.1, Figs. 7-8; model.md §8.3). docs/oedometer.md describes the method and what was measured.
//
// Stones (make_oedometer_stones): `stones` stones (default 90), cut stones_per_packing at a time
// from one dense packing (make_crush_stone_batch, scenes/stone_crushing.hpp: the seed's "single
// ballast stones are extracted from a large sphere packing"; disjoint regions of it, so
// no particle is in two stones), pruned, bonded with the bond parameters of the rock (the
// calibrated granite of rock_test, strengths multiplied by strength_scale) and turned by a
// uniformly random rotation. Packing j holds stones j M ... j M + M - 1 (M = stones_per_packing,
// the last one the rest) and uses the random stream seed_seq{seed, j}, so the stones depend on
// seed, stones_per_packing and j only, not on the threads (the packings are made in parallel).
// With M = 1 every stone has its own packing (stone k: seed_seq{seed, k}, make_crush_stone).
// The bonds of a stone are made once, here; the aggregate keeps them with the particle indices
// remapped into the aggregate system and group id = stone id.
//
// Assembly (assemble_oedometer): a box [0, W] x [0, W] x [0, H_box] of rigid frictionless
// planes (PlaneWalls::add_box). With box_length_ratio = L / W != 1 (the sleeper box of
// scenes/sleeper.hpp) the box is [0, L] x [0, W] x [0, H_box], a layer has floor(L / D_l)
// stones along x and floor(W / D_l) along y, and every W^2 below stands for the area L W. W = box_width, or by default W = cbrt(stones x mean stone volume
// / fill_solid_fraction) (a cubic cell filled to that stone-volume fraction; the seed: 4.5
// stones per side). The stones (centred on their centres of mass) sit in a loose square grid of
// layers stacked upwards from the floor, the stones in their order, each stone moved by a random
// offset within its cell's slack; the layers are D = (1 + grid_gap) x the largest stone diameter
// (2 x the largest distance of a member surface from its stone's centre of mass) apart and the box
// is (layers + 1) D high. A layer takes the next stones while they fit: n_l^2 of them, n_l =
// floor(W / D_l) per row with D_l = (1 + grid_gap) x the largest diameter of the layer's stones
// including the next one, and its cells have the pitch D_l, or D where n_l = floor(W / D) (then
// the layer is that of the common grid of pitch D, cell for cell). Without grid_layer_pitch (the
// layout of the runs before 2026-12-22, fifth session) every layer has n = floor(W / D) per row:
// a single stone larger than W / (2 (1 + grid_gap)) then leaves one stone per layer (seed 4 of
// the default case: 90 layers instead of 24 and a 4x taller box; docs/oedometer.md, "The start
// grid"). Aggregates whose layers all have n_l = n (seeds 2 and 3 of the default case) are the
// same either way.
//
// Generation, with every stone a rigid body (integrator/rigid_clusters.hpp, absolute damping of
// body velocity and angular momentum, contact dashpots with the sphere masses):
//   1. Sedimentation (sediment_oedometer) under gravity with a soft sphere stiffness k_s = M g /
//      (sediment_overlap x r_mean) (M the mass of all stones: even the whole weight on one
//      contact overlaps it by at most sediment_overlap x r_mean), walls 2 k_s, damping rate
//      sediment_damping_rate, until at rest: for rest_checks consecutive checks rest_check_every
//      steps apart the exact kinetic energy of the bodies < rest_kinetic_ratio x M g W and the
//      floor force equals the weight within 1e-3, or at its time limit (sediment_time_limit: by
//      default max(5 s, sediment_time_factor x eta H_box / g), eta H_box / g the time a stone takes
//      to fall the box height at its damped terminal speed g / eta).
//   1'. Or inflation (generation = inflation; inflate_oedometer), the seed's method for the
//      sleeper bed: assemble_oedometer puts the stones into a dilute cubic grid (n x n_x x n_z
//      cells of the pitch D, n_x = floor(box_length_ratio n), n_z = floor(inflation_height_ratio
//      n), n the smallest that holds the stones; cells drawn at random, a random offset within
//      each cell), every stone gets a start velocity (speed uniform in [0, inflation_speed], the
//      seed's 0.1 sqrt(3) m/s, direction uniform) and all grow at the same rate inflation_rate
//      relative to the box, without gravity, with absolute damping inflation_damping_rate and the
//      soft compaction stiffness k_1 (below). Computed in the stones' frame: the stones keep
//      their size, and the box and the stone centres contract about the origin at that rate
//      (RigidClusters::set_affine_contraction), which is the geometry of stones growing in a fixed
//      box scaled by the box size, so the stones and their bonds need no rescaling. The growth
//      pauses when the mean stress on the six walls, averaged over inflation_window steps,
//      reaches inflation_stress ("until the pressure on the surrounding walls starts to rise")
//      and the box is held: the stones are jammed when they come to rest (rest_checks checks
//      with the kinetic energy below compaction_kinetic_ratio x inflation_stress x the box volume
//      and every stone slower than rest_speed) or inflation_hold_time passes; if the averaged
//      stress falls below inflation_probe_fraction x inflation_stress before (the stress of
//      impacts, or of a packing that gave way) the growth goes on. The growth ends at
//      inflation_max_time in any case (jammed = false). The box W x L x H the stones jammed in is the aggregate's box from
//      then on (box_width must be 0). The compaction follows as after the sedimentation
//      (gravity from then on).
//   2. Compaction (compact_oedometer): the lid is put on the highest particle; it is a piston
//      (Piston, below). A soft stage (k_1 = sigma_c d^2 / (compaction_overlap r_mean), walls 2 k_1,
//      damping compaction_damping_rate) ramps the lid stress from 0 to compaction_stress (0.25
//      MPa) in compaction_ramp_time and holds it; an unloading stage (same stiffness) ramps it down
//      to unload_stress() = unload_fraction x sigma_c; then stages holding unload_stress() raise
//      the stiffness by compaction_stiffness_step each up to the stiffness of the bonded solid
//      (k_c = the mean breakable bond stiffness, walls 2 k_c, the seed's choice), damped with
//      stiffening_damping_rate. The unloading keeps the contact forces at the conversion small:
//      the energy they release when the stones become elastic scales with their square. A stage
//      ends at rest (rest_checks consecutive checks rest_check_every steps apart with the kinetic
//      energy of the bodies and the piston < compaction_kinetic_ratio x sigma_c W^3, the lid stress
//      within compaction_tolerance of the stage's target, and every stone and the lid slower than
//      rest_speed: with heavy damping a stone hanging in the air falls at g / eta with a tiny
//      kinetic energy; except the rattlers, touching stones whose contact spring forces sum to
//      less than rattler_load_fraction x the stage's target x d_mean^2 (their share of the lid
//      load): gravity alone moves them, the lid does not rest on them, and they need only be
//      slower than g / eta, the speed a stone moved by gravity alone never exceeds) or at its
//      time limit: compaction_max_time for the soft stage and the unloading, by default (0)
//      max(50 ms, compaction_ramp_time + compaction_time_factor x t_c) with t_c = eta M H_0 /
//      (sigma_c W^2) (compaction_time_scale: the damping limits the collapse under the lid;
//      measured time to rest 4-7 t_c), stiff_compaction_max_time per stiffening stage. Time step:
//      as in the sedimentation, the per-body bound (rigid_body_bound_compaction), recomputed at
//      every check and never raised within a stage.
//   Reported after compaction: solid fraction = sum of stone polytope volumes / (W^2 h), h the lid
//   height; the same with the sphere volumes; stones per box side = cbrt(stones x W / h) (stones
//   in a cube of side W); stone-stone coordination = 2 x (pairs of stones with at least one
//   sphere contact) / stones; stones touching a wall.
//
// Conversion and loading (load_oedometer), the bonded granular solid (StoneCrushConfig: bonds,
// ProgressiveFailure as in rock_test and stone_crushing, gravity): the stones' own bonds are
// switched on; unbonded pairs (between stones, and broken bonds) are repulsive contacts of the
// linear law with k_c; walls 2 x k_c (the seed: twice the bond stiffness), frictionless. Time step
// dt_fraction (stone.rock.dt_fraction) x the stable step of stone.rock.time_step_method: guard =
// Simulator::critical_time_step(); spectral = spectral_time_step(...).time_step_with_allowance of
// the converted aggregate, taken once for the whole bonded phase.
//   3. Relaxation: the piston reloads from unload_stress() to sigma_c in compaction_ramp_time and
//      holds it until at rest (rest_checks checks with the lid slower than rest_speed and its
//      stress within compaction_tolerance of sigma_c; relax_at_rest) or relax_time, damping
//      relax_damping_rate.
//   4. Loading: damping loading_damping_rate (default 0: only the bond and contact dashpots), the
//      lid stress target follows sigma*(t) = sigma_c + stress_rate (t - t0) up to max_stress, then
//      is held for hold_time_ratio x the ramp duration. Stop also at max_strain.
//      Stress sigma = lid normal force / W^2 (compressive positive); strain = (h0 - h) / h0, h the
//      lid height above the floor, h0 at the start of loading (after the relaxation at sigma_c).
//   Piston (every phase but the sedimentation; wall/stress_piston.hpp): the lid has a mass M_p and
//   moves under M_p dv/dt = sigma*(t) W^2 - F_c - c v. M_p = piston_mass_ratio x N_layer x m_mean,
//   N_layer = W^2 / (2 sqrt(3) r_mean^2) (a hexagonal monolayer of mean particles: at most that
//   many touch the lid), raised to N_layer k_w (dt / piston_max_omega_dt)^2 if larger, so that the
//   lid on its contact springs is resolved by the time step (omega_p^2 <= 2 k_w / m; the bonded
//   phase). The compaction stages (compaction_piston_implicit, the default) keep the physical M_p
//   at any step and take the lid's contact springs and dashpots implicitly instead
//   (StressPistonParams::implicit_contact: backward Euler on them, stable for every omega_p dt;
//   measured omega_p dt <= 0.1 in the soft stages of 8-27 stones, so the implicit terms change
//   the lid's motion by <= 1 % per step there, while the mass raise made the lid up to 20x
//   heavier at the per-body step, which changed the compaction); c =
//   piston_damping_ratio x 2 sqrt(max(N_t, 1) k_w M_p), critical on the springs of the N_t
//   touching particles (the stiffest path into the sample): no overshoot on any softer
//   aggregate, a lag c r / K_a on a ramp at rate r (K_a the aggregate's stiffness), and no lasting
//   loss of contact under a positive target (the lid accelerates towards the sample). During the
//   loading ramp the damper acts on the lid velocity minus its running mean over
//   piston_filter_time (default 1 ms; StressPiston's velocity filter), which removes the lag
//   c r / K_a and keeps the damping of the lid's own oscillations. Optional
//   speed limits compaction_max_speed, max_wall_speed (0 = none). Each CSV row records target and
//   measured stress and the piston's dynamic stress (c v + M_p a) / W^2 (= target - stress up to
//   the discretisation).
//
// Definitions of the results (OedometerResult):
//   * yield_stress: the curve is resampled at stress levels sigma_k = sigma_c + k Delta, Delta =
//     (max_stress - sigma_c) / yield_bins, with eps_k the strain when the filtered lid stress
//     (stress_filtered, the load cell's reading, stress_filter_time) first reaches sigma_k,
//     interpolated linearly between the two samples around the crossing. (Before 2026-12-24,
//     sixteenth session: the instantaneous lid stress at the first sample past the level; its
//     particle impacts made the result depend on sample_every, e.g. 3.37 against 2.98 MPa at 50
//     and 500 steps on one run; YieldSignal::instantaneous_at_sample still computes it, with the
//     window's majority alone.) Compliance C_k = (eps_{k+1} - eps_k) / Delta. The mean compliance over the
//     linear range [linear_from, linear_to] (default [2 sigma_c, 0.3 max_stress]; the seed: linear
//     between 0.5 and 5 MPa) is C_lin = (eps(linear_to) - eps(linear_from)) / (linear_to -
//     linear_from); yield_stress = the first sigma_k >= linear_from with C_k > yield_factor (3) x
//     C_lin such that a strict majority of the yield_window (5) intervals C_k ... C_{k+w-1} exceed
//     that threshold as well, or whose secant compliance over those w intervals, (eps_{k+w} -
//     eps_k) / (w Delta), exceeds it (intervals past the end of the curve count as stiff, except
//     after a runaway, below; so a yield within the last levels is not found). A slip of the
//     aggregate (the stress drops, the lid lands and the curve goes on stiff) makes one or two
//     intervals soft and is not the yield; the collapse makes all of them soft, or, when the lid
//     overshoots after it and crosses the next levels at almost no strain, one interval so soft
//     that the window's secant is (the secant part since 2026-12-24, sixteenth session). yield_window = 1 is the
//     level alone. A level reached but the next one never (the run stopped at max_strain) counts
//     as C_k = infinity, and so does every level above it (the runaway). yielded = false
//     (yield_stress 0) when no level qualifies.
//     With linear_auto (the default) the linear range is not fixed but found on the curve: of the
//     windows [sigma_k, sigma_k + w] with w = linear_to - linear_from, sigma_k >= linear_from and
//     sigma_k + w <= max_stress, the one of the smallest secant compliance (the stiffest part of
//     the curve; an aggregate that first compacts and later collapses has its linear range in
//     between, wherever the compaction ends). Ties: the lowest window.
//     constrained_modulus = 1 / C_lin.
//   * strain_at_max_stress: strain at the sample of the largest measured stress. After a
//     collapse that sample is usually the falling lid landing on the aggregate (2.5x the target
//     in one run of docs/oedometer.md); max_filtered_stress and strain_at_max_filtered_stress are
//     the same for the filtered lid stress (stress_filtered, the load cell's reading), which
//     averages short impacts out (largest_stress).
//   * collapse onset: the first sample during the ramp where the broken-bond rate over the last
//     servo_window of time, (broken bonds / breakable bonds) / (Delta sigma* in MPa), exceeds
//     collapse_break_rate (default 0.02, i.e. 2 % of the bonds per MPa). on_collapse is called
//     there (the example writes the VTK snapshot). On a collapse in two stages (a precursor
//     burst of breaks, then the runaway; friction between the stones, docs/oedometer.md "The
//     full case with friction") the first stage can already pass this rate.
//   * runaway: the first sample at which the bonds broken since the start of loading reach
//     runaway_broken_fraction (default 0.025) of the breakable bonds (first_broken_share): its
//     target stress, filtered lid stress and strain; a measure of the collapse that a precursor
//     burst does not reach (1,000 of 40,000 bonds).
//   * broken_bonds_total: bonds broken from the conversion on (relaxation + loading).
//   * stones_intact_fraction: share of stones none of whose bonds broke (bond group ids).
//   * fragments: connected components of intact bonds at the end (analysis/fragments.hpp).
#include <bdem/analysis/fragments.hpp>
#include <bdem/bond/bond_store.hpp>
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/force/body_force.hpp>
#include <bdem/integrator/rigid_clusters.hpp>
#include <bdem/io/checkpoint.hpp>
#include <bdem/scenes/stone_crushing.hpp>
#include <bdem/simulator/simulator.hpp>
#include <bdem/simulator/spectral_time_step.hpp>
#include <bdem/wall/plane_walls.hpp>
#include <bdem/wall/stress_piston.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace bdem::scenes {

/// Rigid stones of spheres (generation phases): gravity, plane walls, half Verlet lists.
template <class S = double>
struct OedometerRigidConfig : DefaultConfig<S> {
  using integrator = RigidClusters<S>;
  using neighbor = BodyVerletList<S>;  // no pairs inside one stone
};
using OedometerRigidSim = Simulator<OedometerRigidConfig<double>>;
/// The bonded aggregate (conversion and loading): the crushing test's configuration.
using OedometerSim = Simulator<StoneCrushConfig<double>>;
/// The bonded phase with friction (OedometerParams::bonded_friction > 0): OedometerSim's
/// configuration with CoulombSpringDashpot between unbonded pairs, on spheres that do not spin.
template <class S = double>
struct BondedFrictionConfig : StoneCrushConfig<S> {
  static constexpr bool locked_spin = true;
  using contact = CoulombSpringDashpot<S>;
};
using BondedFrictionSim = Simulator<BondedFrictionConfig<double>>;

/// How the rigid stones are packed before the compaction (header comment, "Generation").
enum class AggregateMethod {
  sedimentation,  ///< fall under gravity into the box from the loose grid (the seed's oedometer)
  inflation,      ///< grow from a dilute cubic grid until the wall stress rises (the seed's sleeper bed)
};

inline const char* to_string(AggregateMethod m) { return m == AggregateMethod::inflation ? "inflation" : "sedimentation"; }

/// Parameters of the oedometer test, SI units (see the header comment).
struct OedometerParams {
  StoneCrushParams stone = [] {
    StoneCrushParams s;
    s.particles = 175;  // the seed: about 175 particles per stone
    // the bonded phase at 0.9 x the spectral step (RockParams' default method): 2.5x fewer steps
    // than guard x 0.5 (the default before 2026-12-13); on the 8-stone aggregate of seed 1 every
    // step from guard x 0.25 to spectral x 0.9 puts the collapse onset within 1.1 % of guard x 0.1,
    // on seed 2 none does (guard x 0.5 not either: the onset of so small an aggregate jumps with
    // any change of the setting; docs/speed-vs-error.md, "Oedometer")
    s.rock.dt_fraction = 0.9;
    // stress-free bonds until every stone is rigid (stone_crushing.hpp step 5): without them the
    // stones flatten under the lid along their zero-stiffness modes (docs/oedometer.md)
    s.rigidify = true;
    return s;
  }();
  std::size_t stones = 90;            ///< the seed: 90
  std::size_t stones_per_packing = 1; ///< stones cut from disjoint regions of one packing, [1, 1000]; 1 = a packing per stone
                                      ///< (the default: more per packing did not make the stones faster, docs/oedometer.md)
  double box_width = 0;               ///< W, m (y extent); 0 = cbrt(stones x mean stone volume / (fill_solid_fraction x box_length_ratio))
  /// L / W, the box's x extent over its y extent (1: the oedometer's square cell; the sleeper
  /// box of the seed's section 5.2: 0.495 / 0.33 = 1.5)
  double box_length_ratio = 1;
  double fill_solid_fraction = 0.55;  ///< stone-volume fraction assumed to size the default box
  double strength_scale = 1.0;        ///< multiplies the bond tensile and compressive strengths (1 = calibrated granite)
  /// Beyond the seed: Coulomb friction between the unbonded (and broken) pairs of the bonded
  /// phase (the oedometer's loading, the sleeper's indentation), [0, 10]; 0 = frictionless (the
  /// seed). With bonded_friction > 0 that phase runs BondedFrictionSim: CoulombSpringDashpot on
  /// spheres that do not spin (Config::locked_spin: the tangential force acts on the sphere's
  /// centre and the stone's central bonds carry it; only its moment r x F_t about the centre is
  /// left out, docs/friction.md). The walls: wall_friction; the rigid phases (sedimentation,
  /// inflation, compaction) are frictionless whatever this is.
  double bonded_friction = 0;
  double bonded_tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k_c of those frictional contacts, (0, 1]
  /// Beyond the seed (whose walls are frictionless): Coulomb coefficient at every wall of the
  /// bonded phase (the oedometer's box and lid; the sleeper's box, floor and sleeper), [0, 10];
  /// 0 = frictionless. PlaneWalls::set_friction with bonded_tangential_stiffness_ratio; the
  /// spheres of the bonded phase do not spin, so the wall's tangential force acts on their
  /// centres. The rigid phases' walls stay frictionless.
  double wall_friction = 0;
  double gravity = 9.81;              ///< m/s^2, along -z
  /// how the stones are packed before the compaction (header comment, "Generation")
  AggregateMethod generation = AggregateMethod::sedimentation;
  // ---- inflation (rigid stones; generation = inflation) ----
  /// growth rate of the stones relative to the box, 1/s (header comment, step 1'): the box and
  /// the stone centres contract at this rate
  double inflation_rate = 1;
  /// largest start speed of a stone, m/s: speeds uniform in [0, this], directions uniform
  /// (the seed: 0.1 sqrt(3) m/s)
  double inflation_speed = 0.1 * 1.7320508075688772;
  /// the growth stops when the mean stress on the six walls, averaged over the last
  /// inflation_window steps, reaches this, Pa
  double inflation_stress = 25e3;
  /// steps of that average: a stone's impact on a wall lasts a step or two and must not stop the
  /// growth of a packing that is not yet jammed, a jammed packing's stress lasts
  std::size_t inflation_window = 20;
  /// then the growth pauses and the box is held (at most inflation_hold_time): the stones are
  /// jammed when they come to rest with the stress kept; if the inflation_window average falls
  /// below this x inflation_stress (the stress of impacts, or of a packing that gave way) the
  /// growth goes on
  double inflation_probe_fraction = 0.5;
  double inflation_damping_rate = 10;  ///< absolute damping of the growth and the hold, 1/s (the sedimentation's 10/s)
  double inflation_height_ratio = 1;   ///< H / W of the start grid and so of the inflated box (1: the seed's 0.33 x 0.33 cross-section)
  double inflation_max_time = 30;      ///< s, longest growth
  double inflation_hold_time = 0.5;    ///< s, longest hold at a fixed box after the growth stopped (ends earlier at rest)
  // ---- sedimentation (rigid stones) ----
  double grid_gap = 0.1;              ///< grid pitch = (1 + this) x the largest stone diameter (of the layer, or of all stones)
  bool grid_layer_pitch = true;       ///< a pitch per layer from its own stones (false: one pitch from the largest stone)
  double sediment_overlap = 0.01;     ///< k_s = M g / (this x r_mean)
  double sediment_damping_rate = 10;  ///< 1/s
  /// s; 0 = auto (sediment_time_limit): max(5 s, sediment_time_factor x eta H_box / g)
  double sediment_max_time = 0;
  double sediment_time_factor = 3;    ///< auto sediment_max_time in units of eta H_box / g (seed 3 of the default case came to rest at 1.4)
  double rest_kinetic_ratio = 1e-8;   ///< at rest: body kinetic energy < this x M g W
  int rest_checks = 10;               ///< consecutive checks that must find rest
  std::size_t rest_check_every = 100; ///< steps between checks
  int rigid_max_contacts = 30;        ///< sphere contacts per body assumed by the rigid time-step bound
  int rigid_max_wall_contacts = 15;   ///< wall contacts per body assumed by the rigid time-step bound
  double rigid_dt_fraction = 0.5;     ///< rigid time step / rigid bound
  bool rigid_skip_internal_pairs = true;  ///< rigid phases: no sphere pairs inside one stone in the neighbor lists (their forces cancel in the wrench); false: the plain half lists
  bool rigid_body_bound = true;       ///< sedimentation: rigid bound = RigidClusters::body_time_step (per body, its contacts within reach); false: critical_time_step with the contact counts above
  /// the same for the compaction stages (default since the lid piston is implicit,
  /// compaction_piston_implicit: its mass no longer grows with the step; before, the heavier lid
  /// of the larger step compacted 27 stones x ~100 to 0.452 against 0.503, docs/oedometer.md)
  bool rigid_body_bound_compaction = true;
  /// compaction stages: the lid piston takes its contact force implicitly (StressPistonParams::
  /// implicit_contact) and keeps its physical mass M_p = piston_mass_ratio x N_layer m_mean for
  /// any time step; false: M_p raised to N_layer k_w (dt / piston_max_omega_dt)^2 (the bonded
  /// phase always does that)
  bool compaction_piston_implicit = true;
  // ---- compaction (rigid stones) ----
  double compaction_stress = 0.25e6;  ///< sigma_c, Pa (the seed: 0.25 MPa)
  double compaction_ramp_time = 2e-3; ///< s
  double compaction_damping_rate = 200;  ///< 1/s
  /// s, longest soft stage (and unloading); 0 = auto: max(0.05 s, compaction_ramp_time +
  /// compaction_time_factor x t_c), t_c = eta M H_0 / (sigma_c W^2) (compaction_time_scale)
  double compaction_max_time = 0;
  double compaction_time_factor = 10; ///< auto compaction_max_time in units of t_c (measured time to rest of the soft stage: 4-7 t_c, docs/oedometer.md)
  double stiff_compaction_max_time = 0.005;  ///< s, per stiffening stage
  double compaction_stiffness_step = 4;  ///< stiffness factor between compaction stages, > 1
  double compaction_overlap = 0.01;   ///< soft stage stiffness: a stone's share of the load overlaps one contact by this x r_mean
  double stiffening_damping_rate = 5000;  ///< 1/s, stiffening stages (overdamped: the released contact energy must not launch stones)
  double compaction_max_speed = 0;    ///< piston speed limit during compaction, m/s; 0 = none
  double compaction_tolerance = 0.01; ///< |sigma - sigma_c| < this x sigma_c at rest
  double compaction_kinetic_ratio = 1e-6;  ///< at rest: body kinetic energy < this x sigma_c W^3
  double rest_speed = 1e-3;           ///< at rest (compaction): every stone and the lid slower than this, m/s
  /// at rest (compaction): a touching stone whose contact forces sum to less than this x the
  /// stage's target stress x d_mean^2 (its share of the lid load) is a rattler, carried by
  /// gravity alone, and need only be slower than its damped fall speed g / eta; 0: no exemption
  double rattler_load_fraction = 0.02;
  double unload_fraction = 0.02;      ///< the rigid aggregate is unloaded to this x sigma_c before stiffening and conversion
  // ---- conversion and loading (bonded) ----
  double relax_time = 0.15;           ///< s, longest reload + hold at sigma_c after the conversion (ends earlier at rest)
  double relax_damping_rate = 500;    ///< 1/s (2000 until 2026-12-22: the hold at sigma_c then needed 1.7x the steps, docs/oedometer.md "Damping of the hold")
  double max_stress = 10e6;           ///< Pa (the seed: 10 MPa)
  /// Pa/s. 100 MPa/s since 2026-12-22 (200 before): on the full 90-stone aggregate 200 MPa/s put
  /// the collapse onset 13-18 % above the 50 and 100 MPa/s runs, which agree within 5 %, at no
  /// saving of wall time (docs/oedometer.md, "Seed 3 on 2 idle cores").
  double stress_rate = 100e6;
  double hold_time_ratio = 0.05;      ///< hold at max_stress for this x the ramp duration
  double max_strain = 0.3;            ///< stop at this strain
  double loading_damping_rate = 0;    ///< 1/s
  double servo_window = 0.02;         ///< analysis window (collapse onset), x (max_stress / stress_rate) of time
  double max_wall_speed = 0;          ///< piston speed limit during loading, m/s; 0 = none
  /// loading: the target's clock stops while the lid stress is below (1 - this) x the target, so
  /// the ramp waits for a sample that gave way (a slip, the collapse) instead of running ahead of
  /// a lid that cannot follow (with max_wall_speed > 0); 0 = never (the ramp runs on its clock).
  /// The ramp and the hold are then counted on the target's clock (summary target_wait_s). Not
  /// the default: it changes what the collapse onset measures (bonds keep breaking while the
  /// target stands still, so the breaks per MPa of target jump at the first slip) and on the
  /// 8-stone aggregates it avoided the collapse instead of bounding the overshoot
  /// (docs/oedometer.md, Known problems 5).
  double wait_lag_fraction = 0;
  /// loading: the lid's overshoot bound f (StressPistonParams::overshoot_fraction, wall/
  /// stress_piston.hpp "Overshoot bound"): the lid speed is limited so that its landing on the
  /// contact springs it has rested on exceeds the target by at most f; 0 = none (the default:
  /// docs/oedometer.md, Known problems 5, for what it changes).
  double lid_overshoot_fraction = 0;
  /// the filtered lid stress (a load cell's reading): first-order low-pass of the lid stress with
  /// this time constant, s (CSV stress_filtered_pa, summary max_overshoot_fraction_filtered); 0 =
  /// the instantaneous stress. Impacts of single particles on the lid last about pi sqrt(m / k_w)
  /// (about 20 microseconds for the default stones), so the default 0.1 ms averages over them.
  double stress_filter_time = 1e-4;
  // ---- the lid piston (StressPiston, wall/stress_piston.hpp; header comment "Piston") ----
  double piston_mass_ratio = 1;       ///< M_p = this x the mass of a hexagonal monolayer of mean particles over W^2
  double piston_damping_ratio = 0.3;  ///< damper / critical on the piston's contact springs (touching x wall stiffness)
  double piston_max_omega_dt = 0.3;   ///< M_p raised so that sqrt(N_layer k_w / M_p) dt <= this
  double piston_filter_time = 1e-3;   ///< loading ramp: the damper acts on the lid velocity minus its running mean over this, s; 0 = on the velocity
  double lag_check_from = 0;          ///< Pa; lag statistics for targets above this; 0 = 4 x compaction_stress
  std::size_t sample_every = 50;      ///< steps between samples (CSV rows)
  std::size_t max_steps = 200'000'000;///< hard limit of bonded steps
  // ---- analysis ----
  double linear_from = 0;             ///< Pa; 0 = 2 x compaction_stress
  double linear_to_fraction = 0.3;    ///< linear range ends at this x max_stress
  bool linear_auto = true;            ///< the linear range is the window of the same width with the smallest compliance (header comment)
  double yield_factor = 3;            ///< yield: compliance > this x the mean compliance of the linear range
  int yield_bins = 50;                ///< stress levels of the resampled curve
  /// yield: of the yield_window intervals from the yield level on, a strict majority (or their
  /// secant compliance) must exceed the threshold too (header comment), so a slip (one soft interval, then the stiff curve
  /// again) is not the yield; 1 = the level alone (the criterion before 2026-12-23, ninth session)
  int yield_window = 5;
  double collapse_break_rate = 0.02;  ///< collapse onset: broken share of the bonds per MPa of target stress
  double runaway_broken_fraction = 0.025;  ///< runaway: share of the breakable bonds broken since the start of loading

  [[nodiscard]] double linear_low() const { return linear_from > 0 ? linear_from : 2 * compaction_stress; }
  [[nodiscard]] double linear_high() const { return linear_to_fraction * max_stress; }
  [[nodiscard]] double unload_stress() const { return unload_fraction * compaction_stress; }
  [[nodiscard]] double lag_from() const { return lag_check_from > 0 ? lag_check_from : 4 * compaction_stress; }

  void validate() const {
    stone.validate();
    if (stones < 1 || stones > 1'000'000) throw_invalid("stones", double(stones), "in [1, 1e6]");
    if (stones_per_packing < 1 || stones_per_packing > 1000)
      throw_invalid("stones_per_packing", double(stones_per_packing), "in [1, 1000]");
    require_range("box_width", box_width, 0.0, 1e3, true, true, "m");
    require_range("box_length_ratio", box_length_ratio, 0.1, 100.0);
    require_range("fill_solid_fraction", fill_solid_fraction, 0.05, 0.9);
    require_range("strength_scale", strength_scale, 1e-6, 1e6, true, true);
    require_range("bonded_friction", bonded_friction, 0.0, 10.0);
    require_range("bonded_tangential_stiffness_ratio", bonded_tangential_stiffness_ratio, 0.0, 1.0, false, true);
    require_range("wall_friction", wall_friction, 0.0, 10.0);
    require_range("gravity", gravity, 0.0, 1e4, false, true, "m/s^2");
    require_range("grid_gap", grid_gap, 0.0, 10.0);
    if (generation == AggregateMethod::inflation) {
      if (box_width > 0)
        throw_invalid("box_width", box_width, "0 with generation = inflation (the box is the one the stones jam in)", "m");
      require_range("inflation_rate", inflation_rate, 0.0, 1e4, false, true, "1/s");
      require_range("inflation_speed", inflation_speed, 0.0, 1e3, true, true, "m/s");
      require_range("inflation_stress", inflation_stress, 0.0, 1e9, false, true, "Pa");
      require_range("inflation_probe_fraction", inflation_probe_fraction, 0.0, 1.0, false, true);
      if (inflation_window < 1 || inflation_window > 100000) throw_invalid("inflation_window", double(inflation_window), "in [1, 100000]", "steps");
      require_range("inflation_damping_rate", inflation_damping_rate, 0.0, 1e6, true, true, "1/s");
      require_range("inflation_height_ratio", inflation_height_ratio, 0.1, 100.0);
      require_range("inflation_max_time", inflation_max_time, 0.0, 1e4, false, true, "s");
      require_range("inflation_hold_time", inflation_hold_time, 0.0, 1e4, true, true, "s");
    }
    require_range("sediment_overlap", sediment_overlap, 1e-6, 0.5);
    require_range("sediment_damping_rate", sediment_damping_rate, 0.0, 1e6, false, true, "1/s");
    require_range("sediment_max_time", sediment_max_time, 0.0, 1e3, true, true, "s");
    require_range("sediment_time_factor", sediment_time_factor, 0.0, 1e3, false, true);
    require_positive("rest_kinetic_ratio", rest_kinetic_ratio);
    require_range("rest_checks", rest_checks, 1, 1000000);
    if (rest_check_every < 1) throw_invalid("rest_check_every", 0.0, ">= 1", "steps");
    require_range("rigid_max_contacts", rigid_max_contacts, 1, 100000);
    require_range("rigid_max_wall_contacts", rigid_max_wall_contacts, 1, 100000);
    require_range("rigid_dt_fraction", rigid_dt_fraction, 0.0, 1.0, false, true);
    require_positive("compaction_stress", compaction_stress, "Pa");
    require_range("compaction_ramp_time", compaction_ramp_time, 0.0, 1e3, false, true, "s");
    require_range("compaction_damping_rate", compaction_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_range("compaction_max_time", compaction_max_time, 0.0, 1e3, true, true, "s");
    require_range("compaction_time_factor", compaction_time_factor, 0.0, 1e3, false, true);
    require_positive("stiff_compaction_max_time", stiff_compaction_max_time, "s");
    require_range("compaction_stiffness_step", compaction_stiffness_step, 1.0, 1e6, false, true);
    require_range("stiffening_damping_rate", stiffening_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_range("compaction_overlap", compaction_overlap, 1e-6, 0.5);
    require_range("compaction_max_speed", compaction_max_speed, 0.0, 1e4, true, true, "m/s");
    require_range("compaction_tolerance", compaction_tolerance, 0.0, 1.0, false, true);
    require_positive("compaction_kinetic_ratio", compaction_kinetic_ratio);
    require_positive("rest_speed", rest_speed, "m/s");
    require_range("rattler_load_fraction", rattler_load_fraction, 0.0, 1.0, true, true);
    require_range("unload_fraction", unload_fraction, 0.0, 1.0, false, true);
    require_range("relax_time", relax_time, 0.0, 1e3, true, true, "s");
    require_range("relax_damping_rate", relax_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_positive("max_stress", max_stress, "Pa");
    if (!(max_stress > compaction_stress))
      throw_invalid("max_stress", max_stress, "> compaction_stress (" + std::to_string(compaction_stress) + " Pa)", "Pa");
    require_positive("stress_rate", stress_rate, "Pa/s");
    require_range("hold_time_ratio", hold_time_ratio, 0.0, 100.0);
    require_range("max_strain", max_strain, 0.0, 0.9, false, true);
    require_range("loading_damping_rate", loading_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_range("servo_window", servo_window, 1e-6, 1.0);
    require_range("piston_mass_ratio", piston_mass_ratio, 1e-6, 1e6);
    require_range("piston_damping_ratio", piston_damping_ratio, 0.0, 1e3, true, true);
    require_range("piston_filter_time", piston_filter_time, 0.0, 1e3, true, true, "s");
    require_range("piston_max_omega_dt", piston_max_omega_dt, 0.0, 1.0, false, true);
    require_range("lag_check_from", lag_check_from, 0.0, 1e12, true, true, "Pa");
    require_range("max_wall_speed", max_wall_speed, 0.0, 1e4, true, true, "m/s");
    require_range("wait_lag_fraction", wait_lag_fraction, 0.0, 1.0, true, false);
    require_range("lid_overshoot_fraction", lid_overshoot_fraction, 0.0, 1e3, true, true);
    require_range("stress_filter_time", stress_filter_time, 0.0, 1e3, true, true, "s");
    if (sample_every < 1) throw_invalid("sample_every", 0.0, ">= 1", "steps");
    if (max_steps < 1) throw_invalid("max_steps", 0.0, ">= 1", "steps");
    require_range("linear_from", linear_from, 0.0, 1e12, true, true, "Pa");
    require_range("linear_to_fraction", linear_to_fraction, 0.0, 1.0, false, true);
    if (!(linear_high() > linear_low()))
      throw_invalid("linear_to_fraction", linear_to_fraction,
                    "such that linear_to_fraction x max_stress > the start of the linear range (" + std::to_string(linear_low()) +
                        " Pa)");
    require_range("yield_factor", yield_factor, 1.0, 1e6, false, true);
    require_range("yield_bins", yield_bins, 4, 100000);
    require_range("yield_window", yield_window, 1, yield_bins);
    require_positive("collapse_break_rate", collapse_break_rate);
    require_range("runaway_broken_fraction", runaway_broken_fraction, 0.0, 1.0, false, true);
  }

  /// The stone parameters with the strengths scaled by strength_scale.
  [[nodiscard]] StoneCrushParams scaled_stone() const {
    StoneCrushParams s = stone;
    s.rock.tensile_strength *= strength_scale;
    s.rock.compressive_strength *= strength_scale;
    return s;
  }

  /// Box width W (m, the y extent): box_width, or the default cell of the header comment (a
  /// cube for box_length_ratio 1).
  [[nodiscard]] double width() const {
    if (box_width > 0) return box_width;
    return std::cbrt(double(stones) * mean_stone_volume(stone.stone) / (fill_solid_fraction * box_length_ratio));
  }
  /// Box length L = box_length_ratio x W (m, the x extent).
  [[nodiscard]] double length() const { return box_length_ratio * width(); }
};

/// Makes the stones (see the header comment); `threads` workers (0 = all cores), one packing
/// at a time each (with fewer packings than threads, each worker's packing gets the spare
/// OpenMP threads). The result does not depend on `threads`.
inline std::vector<CrushStone> make_oedometer_stones(const OedometerParams& p, unsigned long long seed, int threads = 1) {
  p.validate();
  const StoneCrushParams sp = p.scaled_stone();
  const std::size_t M = p.stones_per_packing;
  const std::size_t packings = (p.stones + M - 1) / M;
  std::vector<CrushStone> out(p.stones);
  std::vector<std::string> errors(packings);
  std::atomic<std::size_t> next{0};
  int workers = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const int total_threads = workers;
  workers = int(std::min<std::size_t>(std::size_t(workers), packings));
  auto work = [&](bool own_thread) {
    if (own_thread) set_threads(std::max(1, total_threads / workers));
    for (std::size_t j; (j = next.fetch_add(1)) < packings;) {
      try {
        std::seed_seq sq{std::uint64_t(seed) & 0xffffffffu, std::uint64_t(seed) >> 32, std::uint64_t(j) & 0xffffffffu,
                         std::uint64_t(j) >> 32};
        std::mt19937_64 rng(sq);
        const std::size_t first = j * M, count = std::min(M, p.stones - first);
        CrushStoneBatch b = make_crush_stone_batch(sp, count, rng);
        for (std::size_t i = 0; i < count; ++i) out[first + i] = std::move(b.stones[i]);
      } catch (const std::exception& e) {
        errors[j] = e.what();
      }
    }
  };
  if (workers <= 1) {
    work(false);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < workers; ++t) pool.emplace_back(work, true);
    for (auto& t : pool) t.join();
  }
  for (std::size_t j = 0; j < packings; ++j)
    if (!errors[j].empty()) {
      const std::size_t first = j * M, last = std::min(p.stones, first + M) - 1;
      throw InvalidParameter(M == 1 ? "stone " + std::to_string(first) + ": " + errors[j]
                                    : "stones " + std::to_string(first) + "-" + std::to_string(last) + " (packing " +
                                          std::to_string(j) + "): " + errors[j]);
    }
  return out;
}

/// The parameters the stones of an aggregate were made with, as far as a saved aggregate cannot
/// change them afterwards (its particles and bonds are in the file). Recorded by
/// assemble_oedometer and saved with the aggregate, so that a program loading it reports what the
/// stones are rather than what its own command line says (apply_oedometer_recipe).
struct OedometerStoneRecipe {
  std::size_t particles = 0;            ///< target particles per stone (StoneCrushParams::particles)
  std::size_t stones_per_packing = 0;   ///< OedometerParams::stones_per_packing
  double stone_size = 0;                ///< equivalent diameter of the base ellipsoid, m
  double aspect_ba = 0, aspect_cb = 0;  ///< ellipsoid b / a and c / b
  double bond_modulus = 0;              ///< E_b, Pa
  double tensile_strength = 0;          ///< bond tensile strength before strength_scale, Pa (stress over pi r_b^2)
  double compressive_strength = 0;      ///< bond compressive strength before strength_scale, Pa
  double bond_gap = 0;                  ///< RockParams::bond_gap
  double cluster_fraction = 0;          ///< RockParams::cluster_fraction
  double bond_damping_ratio = 0;        ///< RockParams::damping_ratio the bonds' dashpots were made with
  double density = 0;                   ///< kg/m^3
  bool rigidify = false;                ///< StoneCrushParams::rigidify
  double rigidity_max_gap = 0;          ///< StoneCrushParams::rigidity_max_gap

  static OedometerStoneRecipe of(const OedometerParams& p) {
    OedometerStoneRecipe r;
    r.particles = p.stone.particles;
    r.stones_per_packing = p.stones_per_packing;
    r.stone_size = p.stone.stone.size;
    r.aspect_ba = p.stone.stone.aspect_ba;
    r.aspect_cb = p.stone.stone.aspect_cb;
    r.bond_modulus = p.stone.rock.bond_modulus;
    r.tensile_strength = p.stone.rock.tensile_strength;
    r.compressive_strength = p.stone.rock.compressive_strength;
    r.bond_gap = p.stone.rock.bond_gap;
    r.cluster_fraction = p.stone.rock.cluster_fraction;
    r.bond_damping_ratio = p.stone.rock.damping_ratio;
    r.density = p.stone.rock.density;
    r.rigidify = p.stone.rigidify;
    r.rigidity_max_gap = p.stone.rigidity_max_gap;
    return r;
  }
};

/// The aggregate: every stone's particles and bonds in one system (stone id = bond group).
struct OedometerAssembly {
  System<double> system;
  BondStore<double> bonds;                 ///< all stones' bonds, group = stone id
  std::vector<std::int32_t> stone_of;      ///< stone id per particle
  std::vector<std::int32_t> cluster;       ///< cluster id per particle (unique over the aggregate), -1 if none
  std::vector<double> stone_volume;        ///< polytope volume per stone, m^3
  std::vector<std::size_t> stone_particles;///< particles per stone
  double width = 0;                        ///< W, m (y extent)
  double length = 0;                       ///< L, m (x extent); 0 = W (aggregates saved before 2026-12-23: square cells)
  double box_height = 0;                   ///< H_box of the sedimentation box, m
  double lid = 0;                          ///< current height of the lid plane, m
  double mean_radius = 0;                  ///< m
  double mean_bond_stiffness = 0;          ///< mean breakable bond stiffness over all stones, N/m
  double max_stone_diameter = 0;           ///< 2 x the largest member reach from a stone's centre of mass, m
  double grid_pitch = 0;                   ///< largest layer pitch, m
  std::size_t grid_per_row = 0, grid_layers = 0;  ///< largest stones per row of a layer; layers
  std::size_t stone_particles_min = 0, stone_particles_max = 0;
  double stone_particles_mean = 0;
  double mean_stone_diameter = 0;          ///< mean equivalent diameter of the polytopes, m
  double stones_volume = 0;                ///< sum of polytope volumes, m^3
  double spheres_volume = 0;               ///< sum of sphere volumes, m^3
  double total_mass = 0;                   ///< kg
  double stone_wall_seconds = 0;           ///< making the stones
  double converted_at_stress = 0;          ///< lid stress the rigid aggregate was left at (unload_stress()), Pa; 0 = compaction_stress
  double strength_scale = 1;               ///< OedometerParams::strength_scale its bond strengths were made with (rescale_oedometer_strengths)
  AggregateMethod generation = AggregateMethod::sedimentation;  ///< the start grid it was assembled in (OedometerParams::generation)
  bool has_recipe = false;                 ///< recipe is known (false for aggregates saved before 2026-12-13)
  OedometerStoneRecipe recipe;             ///< what the stones were made with

  [[nodiscard]] double box_length() const { return length > 0 ? length : width; }
  [[nodiscard]] double area() const { return box_length() * width; }  ///< L W, the floor and lid area, m^2
};

namespace detail {

/// Puts stone k's particles into a.system with its centre of mass at centre[k] and merges the
/// stones' bonds (group id = stone id), clusters and totals (assemble_oedometer).
inline void merge_stones(const std::vector<CrushStone>& stones, const std::vector<Eigen::Vector3d>& com,
                         const std::vector<Eigen::Vector3d>& centre, OedometerAssembly& a) {
  std::size_t total = 0;
  for (const auto& s : stones) total += s.body.system.size();
  a.system.reserve(total);
  a.stone_of.reserve(total);
  const bool rest = !stones.front().body.bonds.rest_length.empty();
  std::int32_t cluster_offset = 0;
  double ksum = 0, rsum = 0, dsum = 0;
  std::size_t kn = 0;
  a.stone_particles_min = std::numeric_limits<std::size_t>::max();
  for (std::size_t k = 0; k < stones.size(); ++k) {
    const auto& body = stones[k].body;
    const auto& X = body.system;
    const Eigen::Vector3d& c = centre[k];
    const auto offset = Index(a.system.size());
    for (std::size_t i = 0; i < X.size(); ++i) {
      a.system.add(c + (X.x[i] - com[k]), X.radius[i], X.mass[i] / sphere_volume(X.radius[i]));
      a.stone_of.push_back(std::int32_t(k));
      a.cluster.push_back(body.cluster.empty() || body.cluster[i] < 0 ? -1 : body.cluster[i] + cluster_offset);
      rsum += X.radius[i];
      a.spheres_volume += sphere_volume(X.radius[i]);
      a.total_mass += X.mass[i];
    }
    std::int32_t cmax = -1;
    for (auto cl : body.cluster) cmax = std::max(cmax, cl);
    cluster_offset += cmax + 1;
    const auto& B = body.bonds;
    if (rest != !B.rest_length.empty() || (rest && B.rest_length.size() != B.size()))
      throw Error("assemble_oedometer: stones with and without bond rest lengths");
    for (std::size_t b = 0; b < B.size(); ++b) {
      a.bonds.add(B.i[b] + offset, B.j[b] + offset, B.stiffness[b], B.damping[b], B.tensile_strength[b], B.compressive_strength[b],
                  B.breakable[b] != 0, std::int32_t(k));
      if (rest) a.bonds.rest_length.push_back(B.rest_length[b]);
      if (B.breakable[b]) {
        ksum += B.stiffness[b];
        ++kn;
      }
    }
    a.stone_volume.push_back(stones[k].descriptors.polytope_volume);
    a.stones_volume += stones[k].descriptors.polytope_volume;
    dsum += stones[k].descriptors.equivalent_diameter;
    a.stone_particles.push_back(X.size());
    a.stone_particles_min = std::min(a.stone_particles_min, X.size());
    a.stone_particles_max = std::max(a.stone_particles_max, X.size());
  }
  a.stone_particles_mean = double(total) / double(stones.size());
  a.mean_radius = rsum / double(total);
  a.mean_bond_stiffness = kn ? ksum / double(kn) : stones.front().body.mean_bond_stiffness;
  a.mean_stone_diameter = dsum / double(stones.size());
}

/// The start of the inflation (header comment, step 1'): the dilute cubic grid. n = the
/// smallest count per row along y such that n x n_x x n_z cells hold the stones, n_x =
/// floor(box_length_ratio n), n_z = floor(inflation_height_ratio n) (both at least 1); the box
/// is W_0 = n D, L_0 = box_length_ratio W_0, H_0 = inflation_height_ratio W_0 (D the grid
/// pitch), cells of L_0 / n_x x D x H_0 / n_z. The stones go to cells drawn at random (the
/// empty cells spread over the box, not left at its top) and each is moved within its cell's
/// slack by a uniform random offset on each axis.
inline OedometerAssembly assemble_inflation(const OedometerParams& p, const std::vector<CrushStone>& stones,
                                            const std::vector<Eigen::Vector3d>& com, const std::vector<double>& pitch, double D,
                                            std::mt19937_64& rng, OedometerAssembly a) {
  const std::size_t m = stones.size();
  const auto nx_of = [&](std::size_t n) { return std::max<std::size_t>(1, std::size_t(std::floor(p.box_length_ratio * double(n) + 1e-9))); };
  const auto nz_of = [&](std::size_t n) { return std::max<std::size_t>(1, std::size_t(std::floor(p.inflation_height_ratio * double(n) + 1e-9))); };
  std::size_t n = 1;
  while (n * nx_of(n) * nz_of(n) < m) ++n;
  const std::size_t nx = nx_of(n), nz = nz_of(n);
  a.width = double(n) * D;
  a.length = p.box_length_ratio * a.width;
  a.box_height = p.inflation_height_ratio * a.width;
  a.lid = a.box_height;
  a.grid_pitch = D;
  a.grid_per_row = n;
  a.grid_layers = nz;
  const double cx = a.length / double(nx), cy = D, cz = a.box_height / double(nz);
  std::vector<std::size_t> cells(n * nx * nz);
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = c;
  std::shuffle(cells.begin(), cells.end(), rng);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  std::vector<Eigen::Vector3d> centre(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t c = cells[k], ix = c % nx, iy = (c / nx) % n, iz = c / (nx * n);
    const double jx = jitter(rng), jy = jitter(rng), jz = jitter(rng);
    centre[k] = Eigen::Vector3d((double(ix) + 0.5) * cx + 0.5 * (cx - pitch[k]) * jx, (double(iy) + 0.5) * cy + 0.5 * (cy - pitch[k]) * jy,
                                (double(iz) + 0.5) * cz + 0.5 * (cz - pitch[k]) * jz);
  }
  merge_stones(stones, com, centre, a);
  return a;
}

}  // namespace detail

/// Places the stones in the loose grid of the header comment and merges their bonds.
inline OedometerAssembly assemble_oedometer(const OedometerParams& p, const std::vector<CrushStone>& stones, std::mt19937_64& rng) {
  p.validate();
  if (stones.empty()) throw InvalidParameter("invalid parameter 'stones': no stones to assemble");
  OedometerAssembly a;
  a.width = p.width();
  a.length = p.length();
  a.strength_scale = p.strength_scale;  // the stones are those of make_oedometer_stones(p, ...)
  a.has_recipe = true;
  a.recipe = OedometerStoneRecipe::of(p);
  a.generation = p.generation;
  const double W = a.width, L = a.box_length();
  // centres of mass and reach
  std::vector<Eigen::Vector3d> com(stones.size());
  std::vector<double> pitch(stones.size());  // (1 + grid_gap) x the stone's diameter
  double reach = 0;
  for (std::size_t k = 0; k < stones.size(); ++k) {
    const auto& X = stones[k].body.system;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double m = 0;
    for (std::size_t i = 0; i < X.size(); ++i) {
      c += X.mass[i] * X.x[i];
      m += X.mass[i];
    }
    com[k] = c / m;
    double rk = 0;
    for (std::size_t i = 0; i < X.size(); ++i) rk = std::max(rk, (X.x[i] - com[k]).norm() + X.radius[i]);
    pitch[k] = (1 + p.grid_gap) * 2 * rk;
    reach = std::max(reach, rk);
  }
  a.max_stone_diameter = 2 * reach;
  const double D = (1 + p.grid_gap) * 2 * reach;
  if (p.generation == AggregateMethod::inflation) return detail::assemble_inflation(p, stones, com, pitch, D, rng, std::move(a));
  if (std::floor(std::min(W, L) / D) < 1)
    throw_invalid(L < W ? "box_length_ratio x box_width" : "box_width", std::min(W, L),
                  "at least the grid pitch (1 + grid_gap) x the largest stone diameter = " + std::to_string(D) + " m", "m");
  // the layers: first stone, stones, per row along y (n) and along x (nx), pitch, height of the centres
  struct GridLayer {
    std::size_t first = 0, count = 0, n = 0, nx = 0;
    double pitch = 0, z = 0;
  };
  std::vector<GridLayer> layers;
  const auto per_row = [W](double d) { return std::size_t(std::floor(W / d)); };
  const auto per_row_x = [L](double d) { return std::size_t(std::floor(L / d)); };
  // without grid_layer_pitch every stone counts as the largest: n_all per row in every layer
  if (!p.grid_layer_pitch) std::fill(pitch.begin(), pitch.end(), D);
  {
    const std::size_t n_all = per_row(D), nx_all = per_row_x(D);
    for (std::size_t k = 0; k < stones.size();) {
      GridLayer g{k, 1, 0, 0, pitch[k], 0};
      while (k + g.count < stones.size()) {
        const double d = std::max(g.pitch, pitch[k + g.count]);
        const std::size_t n = per_row(d), nx = per_row_x(d);
        if (nx * n < g.count + 1) break;
        g.pitch = d;
        ++g.count;
      }
      g.n = per_row(g.pitch);
      g.nx = per_row_x(g.pitch);
      if (g.n == n_all && g.nx == nx_all) g.pitch = D;  // no more per row than the common grid: that grid, cell for cell
      g.z = (double(layers.size()) + 0.5) * D;
      k += g.count;
      layers.push_back(g);
    }
    a.box_height = (double(layers.size()) + 1.0) * D;
  }
  a.grid_pitch = D;
  a.grid_per_row = 0;
  for (const auto& g : layers) a.grid_per_row = std::max(a.grid_per_row, g.n);
  a.grid_layers = layers.size();
  a.lid = a.box_height;
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);

  std::vector<Eigen::Vector3d> centre(stones.size());
  {
    std::size_t layer = 0;
    for (std::size_t k = 0; k < stones.size(); ++k) {
      while (layer + 1 < layers.size() && k >= layers[layer + 1].first) ++layer;
      const GridLayer& g = layers[layer];
      const std::size_t ix = (k - g.first) % g.nx, iy = (k - g.first) / g.nx;
      const double cell = W / double(g.n), slack = 0.5 * (cell - g.pitch);
      const double cell_x = L / double(g.nx), slack_x = 0.5 * (cell_x - g.pitch);  // = cell, slack in a square cell
      const Eigen::Vector3d c((double(ix) + 0.5) * cell_x + slack_x * jitter(rng), (double(iy) + 0.5) * cell + slack * jitter(rng), g.z);
      centre[k] = c;
    }
  }
  detail::merge_stones(stones, com, centre, a);
  return a;
}


/// Floppy modes of the stones of an aggregate (generate/rigidity.hpp): each stone's particles
/// and its intact bonds (group id = stone) at their current positions, summed over the stones.
inline std::size_t stone_floppy_modes(const OedometerAssembly& a) {
  const std::size_t ns = a.stone_particles.size();
  std::vector<std::vector<Index>> members(ns);
  std::vector<Index> local(a.system.size(), 0);
  for (std::size_t i = 0; i < a.system.size(); ++i) {
    const auto k = std::size_t(a.stone_of[i]);
    if (k >= ns) throw Error("stone_floppy_modes: a particle of no stone");
    local[i] = Index(members[k].size());
    members[k].push_back(Index(i));
  }
  std::vector<BondStore<double>> bonds(ns);
  for (std::size_t b = 0; b < a.bonds.size(); ++b) {
    const auto g = a.bonds.group[b];
    if (g < 0 || std::size_t(g) >= ns || !a.bonds.alive[b]) continue;
    const Index i = a.bonds.i[b], j = a.bonds.j[b];
    if (a.stone_of[i] != g || a.stone_of[j] != g) continue;
    bonds[std::size_t(g)].add(local[i], local[j], 1.0, 0.0, 1.0, 1.0);
  }
  std::size_t total = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    System<double> X;
    for (Index i : members[k]) X.add(a.system.x[i], a.system.radius[i], 1.0);
    total += floppy_modes(X, bonds[k]);
  }
  return total;
}

/// Sets the bond strengths of an aggregate to those of strength_scale `scale` (> 0): every bond's
/// tensile and compressive strength is multiplied by scale / a.strength_scale, which is what
/// making the stones with that scale gives (the strengths enter nothing else of the stones'
/// making: same particles, same bonds; tests/unit/test_oedometer.cpp). Used by the oedometer
/// program for --strength-scale with --assembly-in, so that a saved aggregate can be loaded with
/// other strengths without making its stones again.
inline void rescale_oedometer_strengths(OedometerAssembly& a, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) throw_invalid("strength_scale", scale, "> 0 and finite");
  if (!(a.strength_scale > 0) || !std::isfinite(a.strength_scale))
    throw InvalidParameter("invalid aggregate: its strength_scale " + std::to_string(a.strength_scale) + " is not > 0");
  if (scale == a.strength_scale) return;
  const double f = scale / a.strength_scale;
  for (std::size_t b = 0; b < a.bonds.size(); ++b) {
    a.bonds.tensile_strength[b] *= f;
    a.bonds.compressive_strength[b] *= f;
  }
  a.strength_scale = scale;
}

/// Sets the stone parameters of p to those the aggregate's stones were made with (its recipe) and
/// returns one line per parameter whose value in p differed, naming the parameter, the
/// aggregate's value and the value of p that is not used. An aggregate without a recipe (saved
/// before 2026-12-13) leaves p as it is and returns nothing. The strength scale is not part of
/// this: rescale_oedometer_strengths changes it on purpose.
inline std::vector<std::string> apply_oedometer_recipe(const OedometerAssembly& a, OedometerParams& p) {
  std::vector<std::string> diff;
  if (!a.has_recipe) return diff;
  const OedometerStoneRecipe& c = a.recipe;
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  auto take = [&](const char* name, auto& mine, auto theirs) {
    if (mine != theirs)
      diff.push_back(std::string(name) + " = " + num(double(theirs)) + " (the aggregate's; " + num(double(mine)) + " not used)");
    mine = theirs;
  };
  take("particles", p.stone.particles, c.particles);
  take("stones_per_packing", p.stones_per_packing, c.stones_per_packing);
  take("stone_size", p.stone.stone.size, c.stone_size);
  take("aspect_ba", p.stone.stone.aspect_ba, c.aspect_ba);
  take("aspect_cb", p.stone.stone.aspect_cb, c.aspect_cb);
  take("bond_modulus", p.stone.rock.bond_modulus, c.bond_modulus);
  take("tensile_strength", p.stone.rock.tensile_strength, c.tensile_strength);
  take("compressive_strength", p.stone.rock.compressive_strength, c.compressive_strength);
  take("bond_gap", p.stone.rock.bond_gap, c.bond_gap);
  take("cluster_fraction", p.stone.rock.cluster_fraction, c.cluster_fraction);
  take("density", p.stone.rock.density, c.density);
  take("rigidify", p.stone.rigidify, c.rigidify);
  take("rigidity_max_gap", p.stone.rigidity_max_gap, c.rigidity_max_gap);
  // the bonds' dashpots are in the file; p's damping ratio stays that of the contacts and walls
  if (p.stone.rock.damping_ratio != c.bond_damping_ratio)
    diff.push_back("damping_ratio: the aggregate's bonds have " + num(c.bond_damping_ratio) + ", contacts and walls use " +
                   num(p.stone.rock.damping_ratio));
  return diff;
}

/// Writes the aggregate and its stage name to one checkpoint section (the layout of
/// save_oedometer_assembly; also used by the oedometer program's checkpoints).
inline void write_oedometer_assembly(io::StateWriter& w, const OedometerAssembly& a, const std::string& stage) {
  w.put(stage);
  a.system.write_state(w);
  a.bonds.write_state(w);
  w.put(a.stone_of); w.put(a.cluster); w.put(a.stone_volume);
  std::vector<std::uint64_t> sp(a.stone_particles.begin(), a.stone_particles.end());
  w.put(sp);
  for (double v : {a.width, a.box_height, a.lid, a.mean_radius, a.mean_bond_stiffness, a.max_stone_diameter, a.grid_pitch,
                   a.stone_particles_mean, a.mean_stone_diameter, a.stones_volume, a.spheres_volume, a.total_mass,
                   a.stone_wall_seconds})
    w.put(v);
  for (std::size_t v : {a.grid_per_row, a.grid_layers, a.stone_particles_min, a.stone_particles_max}) w.put(std::uint64_t(v));
  w.put(a.converted_at_stress);
  w.put(a.strength_scale);
  if (a.has_recipe) {  // appended 2026-12-13; read only when present
    const OedometerStoneRecipe& c = a.recipe;
    w.put(std::uint64_t(c.particles));
    w.put(std::uint64_t(c.stones_per_packing));
    for (double v : {c.stone_size, c.aspect_ba, c.aspect_cb, c.bond_modulus, c.tensile_strength, c.compressive_strength, c.bond_gap,
                     c.cluster_fraction, c.bond_damping_ratio, c.density, c.rigidity_max_gap})
      w.put(v);
    w.put(std::uint64_t(c.rigidify ? 1 : 0));
    w.put(a.length);  // appended 2026-12-23 (box length; written with the recipe, read only when present)
    w.put(std::uint64_t(a.generation == AggregateMethod::inflation ? 1 : 0));  // appended 2026-12-23 (seventh session), likewise
  }
}

/// Reads what write_oedometer_assembly wrote; `what` names the source in errors.
inline void read_oedometer_assembly(io::StateReader& r, OedometerAssembly& a, std::string& stage, const std::string& what) {
  a = OedometerAssembly{};
  r.get(stage);
  a.system.read_state(r);
  a.bonds.read_state(r);
  r.get(a.stone_of); r.get(a.cluster); r.get(a.stone_volume);
  std::vector<std::uint64_t> sp;
  r.get(sp);
  a.stone_particles.assign(sp.begin(), sp.end());
  for (double* v : {&a.width, &a.box_height, &a.lid, &a.mean_radius, &a.mean_bond_stiffness, &a.max_stone_diameter, &a.grid_pitch,
                    &a.stone_particles_mean, &a.mean_stone_diameter, &a.stones_volume, &a.spheres_volume, &a.total_mass,
                    &a.stone_wall_seconds})
    r.get(*v);
  for (std::size_t* v : {&a.grid_per_row, &a.grid_layers, &a.stone_particles_min, &a.stone_particles_max})
    *v = std::size_t(r.get<std::uint64_t>());
  if (r.remaining() >= sizeof(double)) r.get(a.converted_at_stress);  // absent in the first files
  if (r.remaining() >= sizeof(double)) r.get(a.strength_scale);       // absent before 2026-12-13: made at 1, the default
  if (r.remaining() > 0) {                                             // the recipe, absent before 2026-12-13
    OedometerStoneRecipe& c = a.recipe;
    c.particles = std::size_t(r.get<std::uint64_t>());
    c.stones_per_packing = std::size_t(r.get<std::uint64_t>());
    for (double* v : {&c.stone_size, &c.aspect_ba, &c.aspect_cb, &c.bond_modulus, &c.tensile_strength, &c.compressive_strength,
                      &c.bond_gap, &c.cluster_fraction, &c.bond_damping_ratio, &c.density, &c.rigidity_max_gap})
      r.get(*v);
    c.rigidify = r.get<std::uint64_t>() != 0;
    a.has_recipe = true;
    if (r.remaining() > 0) r.get(a.length);  // absent before 2026-12-23: a square cell, length = width
    if (r.remaining() > 0) a.generation = r.get<std::uint64_t>() == 1 ? AggregateMethod::inflation : AggregateMethod::sedimentation;
  }
  r.expect_end();
  if (a.stone_of.size() != a.system.size() || a.cluster.size() != a.system.size())
    throw io::CheckpointError(what + ": inconsistent particle arrays");
}

/// Saves the aggregate (after any generation phase; `stage` names it, e.g. "sedimented") to a
/// checkpoint-format file (io/checkpoint.hpp, fingerprint "bdem/oedometer_assembly"), so that
/// later phases can be rerun without making and sedimenting the stones again.
inline void save_oedometer_assembly(const std::filesystem::path& path, const OedometerAssembly& a, const std::string& stage) {
  io::CheckpointSections sec;
  {
    auto w = sec.add("oedometer/assembly");
    write_oedometer_assembly(w, a, stage);
  }
  io::detail::write_checkpoint_bytes(path, sizeof(double), "bdem/oedometer_assembly", {&sec});
}

/// Reads an aggregate written by save_oedometer_assembly; returns it and its stage name.
/// Throws CheckpointError naming the file if it is missing, corrupted or of another kind.
inline std::pair<OedometerAssembly, std::string> load_oedometer_assembly(const std::filesystem::path& path) {
  io::CheckpointFile f = io::read_checkpoint_file(path, sizeof(double), "bdem/oedometer_assembly");
  auto r = f.sections.reader("oedometer/assembly");
  OedometerAssembly a;
  std::string stage;
  read_oedometer_assembly(r, a, stage, "oedometer assembly '" + path.string() + "'");
  return {std::move(a), stage};
}

/// Geometry of the packed aggregate in a rigid-stone simulation.
struct PackingState {
  double height = 0;              ///< lid height (compaction) or top of the highest particle (sedimentation), m
  double solid_fraction = 0;      ///< stone polytope volumes / (W^2 height)
  double sphere_solid_fraction = 0;
  double stones_per_side = 0;     ///< cbrt(stones x W / height)
  double coordination = 0;        ///< 2 x stone pairs in contact / stones
  std::size_t stone_contacts = 0; ///< stone pairs with at least one sphere contact
  std::size_t stones_on_walls = 0;
  double max_overlap = 0;         ///< largest sphere-sphere (between stones) or sphere-wall overlap / radius
  double top = 0;                 ///< top of the highest particle, m
  bool inside = true;             ///< every particle centre inside the box
};

/// Result of a rigid phase (sedimentation or compaction).
struct RigidPhaseResult {
  bool at_rest = false;
  std::size_t steps = 0;
  double time = 0;                ///< simulated, s
  double time_step = 0;           ///< s
  double rigid_bound = 0;         ///< RigidClusters::critical_time_step, s
  double contact_stiffness = 0, wall_stiffness = 0;  ///< N/m
  double kinetic_energy = 0;      ///< of the bodies at the end, J
  double floor_force = 0;         ///< N
  double lid_stress = 0;          ///< Pa (compaction)
  double lid_velocity = 0;        ///< piston velocity into the sample, m/s (compaction)
  double max_body_speed = 0;      ///< largest stone speed at the last check, m/s (compaction)
  std::size_t rattlers = 0;       ///< rattlers at the last check (compaction; rattler_load_fraction)
  double max_rattler_speed = 0;   ///< largest rattler speed at the last check, m/s (compaction)
  double max_loaded_speed = 0;    ///< largest speed of the other stones at the last check, m/s (compaction)
  double piston_mass = 0;         ///< kg (compaction)
  double piston_omega_dt = 0;     ///< largest sqrt(k_w N_t / M_p) dt over the steps (compaction; N_t particles touching the lid): the explicit piston update is stable below 2
  BodyContactCounts contacts;     ///< largest seen at the checks
  int assumed_contacts = 0, assumed_wall_contacts = 0;  ///< Z, Z_w of the Gershgorin time-step bound (raised to 1.5 x the counts seen); with rigid_body_bound the largest contact counts of one stone the per-body bound counted
  PackingState packing;
  double wall_seconds = 0;
};

namespace detail {

template <class Sim>
PackingState measure_rigid_packing(Sim& sim, const OedometerAssembly& a, double height) {
  const auto& rc = sim.integrator();
  const auto& s = sim.system();
  PackingState ps;
  std::set<std::pair<int, int>> pairs;
  for (std::size_t b = 0; b < rc.body_count(); ++b) {
    bool on_wall = false;
    for (Index i : rc.members(b)) {
      sim.for_each_contact(i, [&](Index j, double d, const auto&) {
        const int bj = rc.body_index(j);
        if (bj != int(b)) {
          pairs.insert({std::min(int(b), bj), std::max(int(b), bj)});
          ps.max_overlap = std::max(ps.max_overlap, d / double(s.radius[i]));
        }
      });
      for (std::size_t w = 0; w < sim.walls().size(); ++w) {
        const auto& pl = sim.walls()[w];
        const double ov = double(s.radius[i]) - double(pl.normal.dot(s.x[i] - pl.point));
        if (ov > 0) {
          on_wall = true;
          ps.max_overlap = std::max(ps.max_overlap, ov / double(s.radius[i]));
        }
      }
      ps.top = std::max(ps.top, double(s.x[i].z() + s.radius[i]));
      ps.inside = ps.inside && s.x[i].x() > 0 && s.x[i].x() < a.box_length() && s.x[i].y() > 0 && s.x[i].y() < a.width &&
                  s.x[i].z() > 0 && s.x[i].z() < a.lid;
    }
    ps.stones_on_walls += on_wall;
  }
  ps.height = height > 0 ? height : ps.top;
  const double nb = double(rc.body_count());
  ps.stone_contacts = pairs.size();
  ps.coordination = nb > 0 ? 2.0 * double(pairs.size()) / nb : 0.0;
  const double V = a.area() * ps.height;
  ps.solid_fraction = a.stones_volume / V;
  ps.sphere_solid_fraction = a.spheres_volume / V;
  ps.stones_per_side = std::cbrt(nb * a.width / ps.height * (a.width / a.box_length()));  // stones in a cube of side W
  return ps;
}

inline void max_counts(BodyContactCounts& acc, const BodyContactCounts& c) {
  acc.max_particle_contacts = std::max(acc.max_particle_contacts, c.max_particle_contacts);
  acc.max_wall_contacts = std::max(acc.max_wall_contacts, c.max_wall_contacts);
}

/// The lid piston (header comment, "Piston"): M_p = piston_mass_ratio x N_layer x m_mean,
/// N_layer = W^2 / (2 sqrt(3) r_mean^2) (a hexagonal monolayer of mean particles over the lid),
/// raised to N_layer k_w (dt / piston_max_omega_dt)^2 if that is larger; damper
/// piston_damping_ratio x critical on the touching contact springs. implicit (the compaction
/// stages with compaction_piston_implicit): M_p is not raised, the piston takes its contact
/// force implicitly instead (StressPistonParams::implicit_contact), so its mass and dynamics do
/// not depend on the time step.
inline StressPistonParams lid_piston(const OedometerParams& p, const OedometerAssembly& a, double k_wall, double dt, double vmax,
                                     bool implicit = false) {
  const double A = a.area();
  const double n_layer = A / (2 * std::sqrt(3.0) * a.mean_radius * a.mean_radius);
  const double m_mean = a.total_mass / double(std::max<std::size_t>(a.system.size(), 1));
  double M = p.piston_mass_ratio * n_layer * m_mean;
  if (!implicit) M = std::max(M, n_layer * k_wall * (dt / p.piston_max_omega_dt) * (dt / p.piston_max_omega_dt));
  return {.area = A, .mass = M, .damping = 0, .damping_ratio = p.piston_damping_ratio, .max_velocity = vmax, .implicit_contact = implicit};
}

inline PlaneWalls<double> oedometer_box(const OedometerAssembly& a, double k_wall, double e) {
  PlaneWalls<double> w;
  w.add_box(Vec3<double>::Zero(), Vec3<double>(a.box_length(), a.width, a.lid), k_wall, e);
  return w;
}

/// The walls of a bonded phase with p.wall_friction (a no-op at 0, the seed's frictionless walls).
inline PlaneWalls<double> with_wall_friction(PlaneWalls<double> w, const OedometerParams& p) {
  if (p.wall_friction > 0) w.set_friction_all(p.wall_friction, p.bonded_tangential_stiffness_ratio);
  return w;
}

}  // namespace detail

/// Progress hook of the rigid phases: called after every rest check.
using RigidCheckCallback = std::function<void(const OedometerRigidSim&, const RigidPhaseResult&)>;

namespace detail {

/// Sets the rigid time step (called at the start and at every rest check). rigid_body_bound:
/// rigid_dt_fraction x RigidClusters::body_time_step with the contacts closer to touching than
/// the reach m = skin + 2 (v_max T + g T^2 / 2), T = rest_check_every steps of the new step and
/// v_max the fastest sphere (every contact that can form before the next check is counted), never
/// raised within a phase (with the explicit lid the piston's mass was sized with the first step;
/// the implicit lid of the compaction does not depend on the step). Otherwise the
/// Gershgorin bound with at least the assumed contact counts, raised to 1.5 x the counts seen
/// when these exceed them (z, zw updated). extra_speed (m/s) is added to v_max (the inflation:
/// the approach speed of neighbours under the affine contraction).
inline void set_rigid_step(OedometerRigidSim& sim, const OedometerParams& p, RigidPhaseResult& r, int& z, int& zw, bool body_bound,
                           double extra_speed = 0) {
  const BodyContactCounts c = max_contacts_per_body(sim);
  max_counts(r.contacts, c);
  if (body_bound) {
    const auto& rc = sim.integrator();
    const double skin = double(sim.neighbor().skin()), v = rc.max_point_speed(sim.system()) + extra_speed;
    auto reach = [&](double dt) {
      const double T = double(p.rest_check_every) * dt;
      return skin + 2 * (v * T + 0.5 * p.gravity * T * T);
    };
    // the step with the contacts within the skin, then again with the reach of that step (a
    // larger reach than that of the final, smaller step: conservative)
    // (after the first call: one evaluation, with the reach of the current step, which is
    // never smaller than the new one)
    double bound = r.time_step > 0 ? r.time_step / p.rigid_dt_fraction : rc.body_time_step(sim, skin);
    BodyContactCounts counted;
    bound = std::min(bound, rc.body_time_step(sim, reach(p.rigid_dt_fraction * bound), &counted));
    // the contacts the bound counted (within the reach: at least the touching ones)
    r.assumed_contacts = std::max(r.assumed_contacts, int(counted.max_particle_contacts));
    r.assumed_wall_contacts = std::max(r.assumed_wall_contacts, int(counted.max_wall_contacts));
    const double dt = p.rigid_dt_fraction * bound;
    if (r.time_step > 0 && !(dt < r.time_step)) return;
    r.rigid_bound = bound;
    r.time_step = dt;
    sim.set_time_step(r.time_step, TimeStepCheck::allow_unstable);
    return;
  }
  bool changed = r.time_step == 0;
  if (int(c.max_particle_contacts) > z) {
    z = int(1.5 * double(c.max_particle_contacts)) + 1;
    changed = true;
  }
  if (int(c.max_wall_contacts) > zw) {
    zw = int(1.5 * double(c.max_wall_contacts)) + 1;
    changed = true;
  }
  if (!changed) return;
  r.rigid_bound = sim.integrator().critical_time_step(sim, z, zw);
  r.time_step = p.rigid_dt_fraction * r.rigid_bound;
  r.assumed_contacts = z;
  r.assumed_wall_contacts = zw;
  sim.set_time_step(r.time_step, TimeStepCheck::allow_unstable);
}

}  // namespace detail

/// The time limit of the sedimentation, s: sediment_max_time, or if 0 max(5 s,
/// sediment_time_factor x eta H_box / g), eta = sediment_damping_rate: with the absolute damping
/// a falling stone's speed stays below g / eta, so the top layer needs at least eta H_box / g to
/// reach the floor (seed 3 of the default case came to rest after 1.4 of that; the 5 s floor is
/// the fixed limit used before 2026-12-22, kept for small boxes).
inline double sediment_time_limit(const OedometerParams& p, const OedometerAssembly& a) {
  if (p.sediment_max_time > 0) return p.sediment_max_time;
  return std::max(5.0, p.sediment_time_factor * p.sediment_damping_rate * a.box_height / p.gravity);
}

/// Sedimentation of the rigid stones under gravity (header comment, step 1). Updates
/// a.system (positions; inverse masses restored) and leaves the lid where it was.
inline RigidPhaseResult sediment_oedometer(const OedometerParams& p, OedometerAssembly& a, const RigidCheckCallback& cb = {}) {
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  RigidPhaseResult r;
  const double e = restitution_from_damping_ratio(p.stone.rock.damping_ratio);
  const double weight = a.total_mass * p.gravity;
  const double ks = weight / (p.sediment_overlap * a.mean_radius);
  r.contact_stiffness = ks;
  r.wall_stiffness = 2 * ks;
  RigidClusters<double> rc(a.system, a.stone_of, {.damping_rate = p.sediment_damping_rate, .contact_mass = ContactMass::particle});
  Gravity<double> g;
  g.g = Vec3<double>(0, 0, -p.gravity);
  OedometerRigidSim sim(a.system, {.neighbor = BodyVerletList<double>(0.4 * a.mean_radius, a.stone_of, p.rigid_skip_internal_pairs),
                                   .contact = {ks, e},
                                   .walls = detail::oedometer_box(a, 2 * ks, e),
                                   .body_force = g,
                                   .integrator = std::move(rc)});
  int z = p.rigid_max_contacts, zw = p.rigid_max_wall_contacts;
  detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound);
  const std::size_t floor = sim.walls().find("zmin");
  int quiet = 0;
  const double time_limit = sediment_time_limit(p, a);
  while (sim.time() < time_limit && quiet < p.rest_checks) {
    sim.run(p.rest_check_every);
    r.kinetic_energy = sim.integrator().kinetic_energy(sim.system());
    if (!std::isfinite(r.kinetic_energy))
      throw Error("oedometer sedimentation: the kinetic energy became non-finite at step " + std::to_string(sim.steps()));
    r.floor_force = sim.walls()[floor].normal_force();
    const bool still = r.kinetic_energy < p.rest_kinetic_ratio * weight * a.width && std::abs(r.floor_force / weight - 1) < 1e-3;
    quiet = still ? quiet + 1 : 0;
    detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound);
    r.steps = sim.steps();
    r.time = sim.time();
    if (cb) cb(sim, r);
  }
  r.at_rest = quiet >= p.rest_checks;
  r.steps = sim.steps();
  r.time = sim.time();
  r.packing = detail::measure_rigid_packing(sim, a, 0.0);
  a.system = to_system_bodies(sim.system(), sim.integrator()).system;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

/// Result of the inflation (header comment, step 1').
struct InflationResult {
  RigidPhaseResult phase;          ///< growth and holds together (steps, time, wall_seconds); at_rest: the last hold ended at rest; packing at the end (height = the box's)
  bool jammed = false;             ///< the wall stress reached inflation_stress within inflation_max_time
  double growth_time = 0;          ///< s, from the start to the stop of the growth
  std::size_t growth_steps = 0;
  double growth_factor = 0;        ///< W_0 / W, the stones' growth relative to the box
  double start_solid_fraction = 0; ///< stone polytope volumes / the start box's volume
  double stop_wall_stress = 0;     ///< mean stress on the six walls (inflation_window average) when the growth stopped the last time, Pa
  double wall_stress = 0;          ///< mean stress on the six walls at the end of the hold, Pa
  double wall_stress_min = 0, wall_stress_max = 0;  ///< the least and the most loaded wall at the end, Pa
  double floor_stress = 0;         ///< zmin wall at the end, Pa
  double start_speed_mean = 0;     ///< mean start speed of the stones, m/s
  std::size_t probes = 0;          ///< pauses of the growth (the stress reached inflation_stress); all but the last ended with the stress gone
};

namespace detail {

/// Stresses on the six walls of the rigid box (xmin, xmax, ymin, ymax, zmin, zmax: the first six
/// walls, in the order of PlaneWalls::add_box; checked by name): normal force / face area, Pa.
inline std::array<double, 6> box_wall_stresses(const OedometerRigidSim& sim) {
  const auto& w = sim.walls();
  static constexpr const char* names[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  if (w.size() < 6) throw Error("box_wall_stresses: the rigid box has " + std::to_string(w.size()) + " walls, expected 6 first");
  for (std::size_t k = 0; k < 6; ++k)
    if (w[k].name != names[k])
      throw Error("box_wall_stresses: wall " + std::to_string(k) + " is '" + w[k].name + "', expected '" + names[k] +
                  "' (the walls of PlaneWalls::add_box first)");
  const double L = double(w[1].point.x() - w[0].point.x()), W = double(w[3].point.y() - w[2].point.y()),
               H = double(w[5].point.z() - w[4].point.z());
  const double area[6] = {W * H, W * H, L * H, L * H, L * W, L * W};
  std::array<double, 6> out{};
  for (std::size_t k = 0; k < 6; ++k) out[k] = double(w[k].normal_force()) / area[k];
  return out;
}

}  // namespace detail

/// Inflation of the rigid stones (header comment, step 1'): the stones of an aggregate made with
/// generation = inflation (the dilute cubic grid of assemble_oedometer) get start velocities
/// (speeds uniform in [0, inflation_speed], directions uniform, drawn from seed_seq{seed, 7} in
/// stone order) and grow relative to the box at inflation_rate, without gravity, with absolute
/// damping inflation_damping_rate, until the mean stress on the six walls reaches
/// inflation_stress (or inflation_max_time); then the box is held until at rest (rest_checks
/// consecutive checks with the kinetic energy of the bodies < compaction_kinetic_ratio x
/// inflation_stress x the box volume and every stone slower than rest_speed) or
/// inflation_hold_time, the growth going on if the stress falls below inflation_probe_fraction x
/// inflation_stress in the meantime (header comment). Contacts: the soft compaction stage's k_1 (walls 2 k_1), so that the
/// compaction goes on with the same stiffness. The growth is computed in the stones' frame:
/// stones of a fixed size, the box [0, L] x [0, W] x [0, H] and the stone centres contracted
/// about the origin at the rate inflation_rate (RigidClusters::set_affine_contraction; the
/// walls at x = L, y = W, z = H moved with it before every step, their velocity left 0 for the
/// dashpots, as the walls of a box the stones grow in do not move), which is the geometry of
/// stones growing in a fixed box, scaled by the box size. Updates a.system (positions; inverse
/// masses restored), a.length, a.width, a.box_height and a.lid (the box the stones jammed in).
inline InflationResult inflate_oedometer(const OedometerParams& p, OedometerAssembly& a, unsigned long long seed,
                                         const RigidCheckCallback& cb = {}) {
  p.validate();
  if (a.generation != AggregateMethod::inflation)
    throw InvalidParameter("invalid parameter 'generation': inflate_oedometer needs an aggregate assembled with generation = inflation "
                           "(the dilute cubic grid)");
  const auto t0 = std::chrono::steady_clock::now();
  InflationResult out;
  RigidPhaseResult& r = out.phase;
  const double e = restitution_from_damping_ratio(p.stone.rock.damping_ratio);
  const double d = a.mean_stone_diameter, kc = a.mean_bond_stiffness;
  const double k = std::min(kc, p.compaction_stress * d * d / (p.compaction_overlap * a.mean_radius));
  r.contact_stiffness = k;
  r.wall_stiffness = 2 * k;
  const double L0 = a.box_length(), W0 = a.width, H0 = a.lid;
  out.start_solid_fraction = a.stones_volume / (L0 * W0 * H0);
  RigidClusters<double> rc(a.system, a.stone_of, {.damping_rate = p.inflation_damping_rate, .contact_mass = ContactMass::particle});
  {
    std::seed_seq sq{seed, 7ULL};
    std::mt19937_64 rng(sq);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    double sum = 0;
    for (std::size_t b = 0; b < rc.body_count(); ++b) {
      const double speed = p.inflation_speed * u01(rng);
      Eigen::Vector3d dir;
      do {
        dir = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      } while (!(dir.norm() > 1e-12));
      rc.mutable_body(b).set_velocity(speed * dir.normalized());
      sum += speed;
    }
    out.start_speed_mean = rc.body_count() ? sum / double(rc.body_count()) : 0.0;
    rc.sync(a.system);
  }
  Gravity<double> g;
  g.g = Vec3<double>::Zero();
  OedometerRigidSim sim(a.system, {.neighbor = BodyVerletList<double>(0.4 * a.mean_radius, a.stone_of, p.rigid_skip_internal_pairs),
                                   .contact = {k, e},
                                   .walls = detail::oedometer_box(a, 2 * k, e),
                                   .body_force = g,
                                   .integrator = std::move(rc)});
  const std::size_t far[3] = {sim.walls().find("xmax"), sim.walls().find("ymax"), sim.walls().find("zmax")};
  const std::size_t floor = sim.walls().find("zmin");
  int z = p.rigid_max_contacts, zw = p.rigid_max_wall_contacts;
  // neighbours approach at up to the rate x their distance (< 2 x the largest stone diameter)
  const double approach = p.inflation_rate * 2 * a.max_stone_diameter;
  detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound, approach);
  sim.integrator().set_affine_contraction(p.inflation_rate, Eigen::Vector3d::Zero());
  // growing: the box contracts; holding: paused after the stress rose, until at rest with the
  // stress kept (jammed: the end) or the stress gone (impacts, or a packing that gave way: the
  // growth goes on)
  bool growing = true;
  int quiet = 0;
  double hold_start = 0;
  std::size_t hold_steps = 0;
  auto mean_stress = [&] {
    const auto st = detail::box_wall_stresses(sim);
    double m = 0;
    for (double x : st) m += x;
    return m / 6;
  };
  std::vector<double> window(p.inflation_window, 0.0);  // the last mean wall stresses, a ring
  std::size_t wi = 0;
  double window_sum = 0;
  bool done = false;
  while (!done) {
    for (std::size_t n = 0; n < p.rest_check_every; ++n) {
      if (growing) {
        const double f = 1 - p.inflation_rate * double(sim.time_step());  // the factor the integrator applies to the bodies
        for (std::size_t w : far) sim.walls()[w].point *= f;
      }
      sim.step();
      const double m = mean_stress();
      window_sum += m - window[wi];
      window[wi] = m;
      wi = (wi + 1) % window.size();
      const double avg = window_sum / double(window.size());
      if (growing && (avg >= p.inflation_stress || sim.time() >= p.inflation_max_time)) {
        growing = false;
        ++out.probes;
        sim.integrator().set_affine_contraction(0, Eigen::Vector3d::Zero());
        out.growth_time = hold_start = sim.time();
        out.growth_steps = sim.steps();
        out.stop_wall_stress = avg;
        out.jammed = avg >= p.inflation_stress;
        hold_steps = 0;
        quiet = 0;
      } else if (!growing && out.jammed && ++hold_steps >= window.size() && avg < p.inflation_probe_fraction * p.inflation_stress &&
                 sim.time() < p.inflation_max_time) {
        growing = true;  // the stress did not last: grow on
        sim.integrator().set_affine_contraction(p.inflation_rate, Eigen::Vector3d::Zero());
      }
    }
    r.kinetic_energy = sim.integrator().kinetic_energy(sim.system());
    if (!std::isfinite(r.kinetic_energy))
      throw Error("oedometer inflation: the kinetic energy became non-finite at step " + std::to_string(sim.steps()));
    r.floor_force = sim.walls()[floor].normal_force();
    if (!growing) {
      const double V = double(sim.walls()[far[0]].point.x() * sim.walls()[far[1]].point.y() * sim.walls()[far[2]].point.z());
      double vmax = 0;
      for (std::size_t b = 0; b < sim.integrator().body_count(); ++b)
        vmax = std::max(vmax, double(sim.integrator().body(b).velocity().norm()));
      r.max_body_speed = vmax;
      const bool still = r.kinetic_energy < p.compaction_kinetic_ratio * p.inflation_stress * V && vmax < p.rest_speed;
      quiet = still ? quiet + 1 : 0;
      done = quiet >= p.rest_checks || sim.time() - hold_start >= p.inflation_hold_time;
    }
    detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound, growing ? approach : 0.0);
    r.steps = sim.steps();
    r.time = sim.time();
    if (cb) cb(sim, r);
  }
  r.at_rest = quiet >= p.rest_checks;
  r.steps = sim.steps();
  r.time = sim.time();
  const auto st = detail::box_wall_stresses(sim);
  out.wall_stress = mean_stress();
  out.wall_stress_min = *std::min_element(st.begin(), st.end());
  out.wall_stress_max = *std::max_element(st.begin(), st.end());
  out.floor_stress = st[4];
  a.length = double(sim.walls()[far[0]].point.x());
  a.width = double(sim.walls()[far[1]].point.y());
  a.box_height = a.lid = double(sim.walls()[far[2]].point.z());
  out.growth_factor = W0 / a.width;
  r.lid_stress = st[5];
  r.packing = detail::measure_rigid_packing(sim, a, a.lid);
  a.system = to_system_bodies(sim.system(), sim.integrator()).system;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace detail {

struct StoneLoad {
  std::size_t contacts = 0;  ///< sphere contacts with other stones and with the walls
  double force = 0;          ///< sum of their spring force magnitudes, N
};

/// Per stone: its contacts and the sum of their spring forces (k x overlap with other stones,
/// the wall's stiffness x overlap with the walls).
inline std::vector<StoneLoad> stone_contact_loads(OedometerRigidSim& sim, double k) {
  const auto& rc = sim.integrator();
  const auto& s = sim.system();
  std::vector<StoneLoad> out(rc.body_count());
  for (std::size_t b = 0; b < rc.body_count(); ++b)
    for (Index i : rc.members(b)) {
      // half lists: each pair once, counted for both stones
      sim.for_each_contact(i, [&](Index j, double d, const auto&) {
        const int bj = rc.body_index(j);
        if (bj == int(b)) return;
        out[b].contacts += 1;
        out[b].force += k * d;
        if (bj >= 0) {
          out[std::size_t(bj)].contacts += 1;
          out[std::size_t(bj)].force += k * d;
        }
      });
      for (std::size_t w = 0; w < sim.walls().size(); ++w) {
        const auto& pl = sim.walls()[w];
        const double ov = double(s.radius[i]) - double(pl.normal.dot(s.x[i] - pl.point));
        if (ov > 0) {
          out[b].contacts += 1;
          out[b].force += double(pl.law.stiffness()) * ov;
        }
      }
    }
  return out;
}

}  // namespace detail

/// One compaction stage of the rigid stones at contact stiffness k (walls 2 k): the lid servo-
/// controlled along `path` until at rest or max_time. Updates a.system and a.lid.
inline RigidPhaseResult compact_stage(const OedometerParams& p, OedometerAssembly& a, double k, StressPath path, double max_time,
                                      double eta, const RigidCheckCallback& cb, double hold) {
  const auto t0 = std::chrono::steady_clock::now();
  RigidPhaseResult r;
  const double e = restitution_from_damping_ratio(p.stone.rock.damping_ratio);
  r.contact_stiffness = k;
  r.wall_stiffness = 2 * k;
  RigidClusters<double> rc(a.system, a.stone_of, {.damping_rate = eta, .contact_mass = ContactMass::particle});
  Gravity<double> g;
  g.g = Vec3<double>(0, 0, -p.gravity);
  OedometerRigidSim sim(a.system, {.neighbor = BodyVerletList<double>(0.4 * a.mean_radius, a.stone_of, p.rigid_skip_internal_pairs),
                                   .contact = {k, e},
                                   .walls = detail::oedometer_box(a, 2 * k, e),
                                   .body_force = g,
                                   .integrator = std::move(rc)});
  int z = p.rigid_max_contacts, zw = p.rigid_max_wall_contacts;
  detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound_compaction);
  const double A = a.area();
  const std::size_t lid = sim.walls().find("zmax"), floor = sim.walls().find("zmin");
  const StressPistonParams pp =
      detail::lid_piston(p, a, 2 * k, double(sim.time_step()), p.compaction_max_speed, p.compaction_piston_implicit);
  r.piston_mass = pp.mass;
  StressPiston piston(lid, path, pp);
  piston.update(sim);
  const double e_ref = p.compaction_stress * A * a.width;
  const double t_ramped = path.start_time + (path.rate > 0 ? (path.limit - path.initial) / path.rate : 0.0);
  int quiet = 0;
  while (sim.time() < max_time && quiet < p.rest_checks) {
    const double kw_over_m = 2 * k / pp.mass, dt = double(sim.time_step());
    std::size_t touching = 0;
    for (std::size_t n = 0; n < p.rest_check_every; ++n) {
      sim.step();
      piston.update(sim);
      touching = std::max(touching, piston.touching());
    }
    r.piston_omega_dt = std::max(r.piston_omega_dt, std::sqrt(kw_over_m * double(touching)) * dt);
    r.lid_velocity = piston.velocity();
    r.kinetic_energy = sim.integrator().kinetic_energy(sim.system()) + 0.5 * pp.mass * r.lid_velocity * r.lid_velocity;
    if (!std::isfinite(r.kinetic_energy))
      throw Error("oedometer compaction: the kinetic energy became non-finite at step " + std::to_string(sim.steps()));
    r.floor_force = sim.walls()[floor].normal_force();
    r.lid_stress = sim.walls()[lid].normal_force() / A;
    // speeds: of every stone, of the rattlers (touching, contact forces below their share of
    // the lid load: gravity alone carries them), of the others
    const auto loads = detail::stone_contact_loads(sim, k);
    const double rattler_load = p.rattler_load_fraction * hold * a.mean_stone_diameter * a.mean_stone_diameter;
    r.max_body_speed = r.max_rattler_speed = r.max_loaded_speed = 0;
    r.rattlers = 0;
    for (std::size_t b = 0; b < sim.integrator().body_count(); ++b) {
      const double v = double(sim.integrator().body(b).velocity().norm());
      r.max_body_speed = std::max(r.max_body_speed, v);
      if (loads[b].contacts > 0 && loads[b].force < rattler_load) {
        ++r.rattlers;
        r.max_rattler_speed = std::max(r.max_rattler_speed, v);
      } else {
        r.max_loaded_speed = std::max(r.max_loaded_speed, v);
      }
    }
    // at rest: kinetic energy (bodies + piston) small, lid stress on target, the lid and every
    // stone slower than rest_speed (a floating stone, without contacts, falling at its damped
    // terminal speed included), except the rattlers, which need only be slower than g / eta (not
    // launched: a stone that gravity alone moves never exceeds it; the lid does not rest on them,
    // so the stage does not wait for them to land)
    const double rattler_speed = eta > 0 ? std::max(p.rest_speed, p.gravity / eta) : p.rest_speed;
    const bool still = sim.time() >= t_ramped && r.kinetic_energy < p.compaction_kinetic_ratio * e_ref &&
                       std::abs(r.lid_stress / hold - 1) < p.compaction_tolerance && r.max_loaded_speed < p.rest_speed &&
                       r.max_rattler_speed < rattler_speed && std::abs(r.lid_velocity) < p.rest_speed;
    quiet = still ? quiet + 1 : 0;
    detail::set_rigid_step(sim, p, r, z, zw, p.rigid_body_bound_compaction);
    r.steps = sim.steps();
    r.time = sim.time();
    if (cb) cb(sim, r);
  }
  r.at_rest = quiet >= p.rest_checks;
  r.steps = sim.steps();
  r.time = sim.time();
  a.lid = double(sim.walls()[lid].point.z());
  r.packing = detail::measure_rigid_packing(sim, a, a.lid);
  a.system = to_system_bodies(sim.system(), sim.integrator()).system;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

/// Compaction of the rigid stones at compaction_stress (header comment, step 2): a soft stage
/// (k_1 = compaction_stress x mean stone diameter^2 / (compaction_overlap x r_mean): a stone's
/// share of the load on one contact overlaps it by compaction_overlap x r_mean) with the ramp,
/// then stages holding compaction_stress with the stiffness raised by compaction_stiffness_step
/// each up to the stiffness of the bonded solid (each stiffening multiplies the contact forces
/// of the current overlaps by at most that factor; the servo lets the lid back off).
struct CompactionResult {
  RigidPhaseResult soft;   ///< the soft stage with the ramp to compaction_stress (its packing: the compacted aggregate at sigma_c)
  RigidPhaseResult unload; ///< the soft stage unloading to unload_stress()
  double soft_height = 0;  ///< lid height at the end of the soft stage (at sigma_c), m
  PackingState soft_packing;
  RigidPhaseResult stiff;  ///< the last stage (at the bonded stiffness); steps, time and wall_seconds summed over the stiffening stages
  int stiff_stages = 0;
  double time_scale = 0;   ///< t_c of compaction_time_scale, s
  double max_time = 0;     ///< time limit of the soft stage and the unloading, s (compaction_time_limit)
};

/// Time scale of the soft compaction, s: t_c = eta M H_0 / (sigma_c W^2) (eta =
/// compaction_damping_rate, M the mass of the stones, H_0 the lid's start height), the time the lid
/// takes to travel H_0 if it pushed the whole aggregate at its damped terminal speed sigma_c W^2 /
/// (eta M). The absolute damping limits the speed of the collapse under the lid: the measured time
/// to rest was 4-7 t_c from 8 to 27 stones (docs/oedometer.md), and t_c grows like H_0^2 (like
/// stones^(2/3) in the default box).
inline double compaction_time_scale(const OedometerParams& p, const OedometerAssembly& a, double h0) {
  return p.compaction_damping_rate * a.total_mass * h0 / (p.compaction_stress * a.box_length() * a.width);
}

/// The time limit of the soft stage and the unloading: compaction_max_time, or if 0 max(0.05 s,
/// compaction_ramp_time + compaction_time_factor x t_c).
inline double compaction_time_limit(const OedometerParams& p, const OedometerAssembly& a, double h0) {
  if (p.compaction_max_time > 0) return p.compaction_max_time;
  return std::max(0.05, p.compaction_ramp_time + p.compaction_time_factor * compaction_time_scale(p, a, h0));
}

inline CompactionResult compact_oedometer(const OedometerParams& p, OedometerAssembly& a, const RigidCheckCallback& cb = {}) {
  p.validate();
  double top = 0;
  for (std::size_t i = 0; i < a.system.size(); ++i) top = std::max(top, double(a.system.x[i].z() + a.system.radius[i]));
  a.lid = top;
  CompactionResult out;
  out.time_scale = compaction_time_scale(p, a, top);
  out.max_time = compaction_time_limit(p, a, top);
  const double d = a.mean_stone_diameter, kc = a.mean_bond_stiffness;
  double k = std::min(kc, p.compaction_stress * d * d / (p.compaction_overlap * a.mean_radius));
  out.soft = compact_stage(p, a, k, StressPath::ramp(0.0, p.compaction_stress / p.compaction_ramp_time, p.compaction_stress, 0.0),
                           out.max_time, p.compaction_damping_rate, cb, p.compaction_stress);
  out.soft_height = a.lid;
  out.soft_packing = out.soft.packing;
  // unload to sigma_u before stiffening: the contact forces at the conversion (and the energy
  // they release when the stones become elastic) scale with sigma_u
  const double su = p.unload_stress();
  out.unload = compact_stage(p, a, k, StressPath::ramp(p.compaction_stress, -(p.compaction_stress - su) / p.compaction_ramp_time, su, 0.0),
                             out.max_time, p.compaction_damping_rate, cb, su);
  out.stiff = out.unload;
  out.stiff_stages = 0;
  while (k < kc) {
    k = std::min(kc, k * p.compaction_stiffness_step);
    RigidPhaseResult r = compact_stage(p, a, k, StressPath::constant(su), p.stiff_compaction_max_time,
                                      p.stiffening_damping_rate, cb, su);
    r.wall_seconds += out.stiff_stages ? out.stiff.wall_seconds : 0.0;
    const std::size_t steps = r.steps + (out.stiff_stages ? out.stiff.steps : 0);
    const double time = r.time + (out.stiff_stages ? out.stiff.time : 0.0);
    out.stiff = r;
    out.stiff.steps = steps;
    out.stiff.time = time;
    ++out.stiff_stages;
  }
  a.converted_at_stress = su;
  return out;
}

/// One sample of the loading phase.
struct OedometerSample {
  double time = 0;            ///< since the start of loading, s
  double target = 0;          ///< sigma*, Pa
  double stress = 0;          ///< lid normal force / W^2, Pa
  double stress_bottom = 0;   ///< floor normal force / W^2, Pa (includes the weight)
  double strain = 0;          ///< (h0 - h) / h0
  double height = 0;          ///< h, m
  std::size_t broken = 0;     ///< bonds broken since the start of loading
  std::size_t broken_total = 0;  ///< since the conversion
  double kinetic_energy = 0;  ///< J
  double piston_damping = 0;  ///< damper of the lid piston, N s/m
  double wall_velocity = 0;   ///< lid velocity into the sample, m/s
  double dynamic_stress = 0;  ///< (c v + M a) / A of the piston, Pa: the lag its equation of motion implies
  double stress_filtered = 0; ///< the lid stress through a first-order low-pass of time constant stress_filter_time, Pa
  std::size_t touching = 0;   ///< particles touching the lid
  std::size_t step = 0;       ///< loading steps
};

/// One fragment at the end.
struct FragmentRow {
  std::size_t particles = 0;
  double mass = 0;            ///< kg
  std::int32_t stone = -1;    ///< stone of its lowest-index particle
};

/// Result of the conversion and loading.
struct OedometerResult {
  // conversion and relaxation
  std::size_t relax_steps = 0;
  bool relax_at_rest = false;           ///< the reload and hold at sigma_c ended at rest (not at relax_time)
  std::size_t broken_in_relaxation = 0;
  double stress_after_relaxation = 0;   ///< Pa
  double max_bond_strain_at_conversion = 0;  ///< largest |rest length - distance| / (r_i + r_j) of the bonds at the conversion
  double lid_gap_after_relaxation = 0;  ///< lid height - top of the highest particle, m (< 0: touching)
  double height_at_loading = 0;         ///< h0, m
  // loading
  double max_measured_stress = 0;       ///< Pa
  double strain_at_max_stress = 0;
  double max_filtered_stress = 0;       ///< the largest filtered lid stress (stress_filtered) of the samples, Pa
  double strain_at_max_filtered_stress = 0;
  double final_strain = 0;
  bool yielded = false;
  double yield_stress = 0;              ///< Pa (0 when not yielded)
  double strain_at_yield = 0;
  double linear_compliance = 0;         ///< C_lin, 1/Pa
  double linear_from = 0, linear_to = 0;  ///< the linear range used (found on the curve with linear_auto), Pa
  double constrained_modulus = 0;       ///< 1 / C_lin, Pa
  bool collapse_detected = false;
  double collapse_stress = 0;           ///< measured stress at the collapse onset, Pa
  double collapse_target = 0;           ///< target stress there, Pa
  double collapse_strain = 0;
  bool runaway_detected = false;        ///< runaway_broken_fraction of the breakable bonds broken during loading
  double runaway_target = 0;            ///< target stress there, Pa
  double runaway_stress = 0;            ///< filtered lid stress there, Pa
  double runaway_strain = 0;
  std::size_t broken_loading = 0;       ///< bonds broken during loading
  std::size_t broken_total = 0;         ///< since the conversion
  std::size_t compressive_total = 0;    ///< of which in compression
  std::size_t breakable_bonds = 0;
  double stones_intact_fraction = 0;
  std::size_t stones_intact = 0;
  double largest_fragment_fraction = 0;
  std::size_t fragments = 0, fragments_over_10 = 0;
  std::vector<FragmentRow> fragment_rows;  ///< by size, descending
  double max_servo_lag = 0;             ///< largest (target - stress) during the ramp, Pa
  double max_lag_fraction = 0;          ///< largest |target - stress| / target during the ramp at targets >= lag_from()
  double max_lag_fraction_before_collapse = 0;  ///< the same before the collapse onset
  double final_lag_fraction = 0;        ///< |target - stress| / target at the last sample
  double max_overshoot_fraction = 0;    ///< largest (stress - target) / target at targets >= lag_from() (finish(), from the samples)
  double max_overshoot_fraction_filtered = 0;  ///< the same with the filtered lid stress (stress_filter_time)
  double target_wait = 0;               ///< s the target's clock stood still (wait_lag_fraction; finish())
  std::size_t zero_stress_samples = 0;  ///< ramp samples with zero lid stress after the first with contact
  double piston_mass = 0;               ///< kg
  double lid_velocity_after_relaxation = 0;  ///< m/s
  double kinetic_to_work_max = 0;       ///< largest kinetic energy / (stress W^2 (h0 - h)) before the yield (or the end), after 1 % strain
  std::size_t loading_steps = 0;
  double time_step = 0, critical_time_step = 0;
  std::string time_step_method = "guard";  ///< RockParams::time_step_method of the stones' rock parameters
  double stable_time_step = 0;          ///< the step dt_fraction applied to (the guard's, or the spectral step with its allowance), s
  double spectral_time_step = 0;        ///< spectral method: the spectral step without allowance at the set-up, s (0: guard)
  double max_wall_speed = 0;            ///< largest lid speed during loading, m/s
  std::string stopped_by;
  std::vector<OedometerSample> samples;
  double wall_seconds = 0;              ///< wall-clock s of the bonded phase: conversion, reload, hold and loading (across restarts)
  /// wall-clock s of the conversion, reload and hold (up to the first loading step; across
  /// restarts); wall_seconds - relax_wall_seconds is the loading's. -1 = not known (a run
  /// restarted from a checkpoint of the loading written before this field existed).
  double relax_wall_seconds = -1;
};

/// Hooks of the bonded phase (Sim: OedometerSim, or BondedFrictionSim with friction).
template <class Sim>
struct BasicOedometerCallbacks {
  std::function<void(const OedometerSample&)> on_sample;
  std::function<void(const Sim&)> on_converted;  ///< after the relaxation, before loading
  std::function<void(const Sim&, const OedometerSample&)> on_collapse;  ///< once, at the collapse onset
  std::function<void(const Sim&)> on_end;
  std::function<void(const Sim&, bool loading)> on_step;
};
using OedometerCallbacks = BasicOedometerCallbacks<OedometerSim>;
using OedometerFrictionCallbacks = BasicOedometerCallbacks<BondedFrictionSim>;

/// The sample of the largest lid stress (the first of equal ones): the instantaneous one
/// (OedometerSample::stress) or the filtered one (stress_filtered); {0, 0} without samples.
struct StressPeak {
  double stress = 0;  ///< Pa
  double strain = 0;
};
inline StressPeak largest_stress(const std::vector<OedometerSample>& samples, bool filtered) {
  StressPeak out;
  bool any = false;
  for (const OedometerSample& s : samples) {
    const double v = filtered ? s.stress_filtered : s.stress;
    if (!any || v > out.stress) out = {v, s.strain};
    any = true;
  }
  return out;
}

/// The first sample whose bonds broken since the start of loading (OedometerSample::broken)
/// reach `fraction` x `breakable` (the runaway, header comment); nullptr if none does or there
/// are no breakable bonds.
inline const OedometerSample* first_broken_share(const std::vector<OedometerSample>& samples, std::size_t breakable,
                                                 double fraction) {
  if (breakable == 0) return nullptr;
  for (const OedometerSample& s : samples)
    if (double(s.broken) >= fraction * double(breakable)) return &s;
  return nullptr;
}

/// Yield analysis of a loading curve (header comment). Returns {yielded, yield stress, strain
/// at yield, C_lin}.
struct YieldAnalysis {
  bool yielded = false;
  double stress = 0, strain = 0, linear_compliance = 0;
  double linear_from = 0, linear_to = 0;  ///< the linear range used, Pa
};

/// Which stress the yield analysis follows (header comment, yield_stress).
enum class YieldSignal {
  filtered_interpolated,   ///< OedometerSample::stress_filtered, the crossing interpolated between samples (the definition)
  /// the analysis before 2026-12-24 (sixteenth session): OedometerSample::stress at the first
  /// sample past the level (depends on sample_every) and the window's majority alone (no secant)
  instantaneous_at_sample
};

inline YieldAnalysis analyse_yield(const OedometerParams& p, const std::vector<OedometerSample>& samples, bool stopped_by_strain,
                                   YieldSignal signal = YieldSignal::filtered_interpolated) {
  YieldAnalysis y;
  const int nb = p.yield_bins;
  const double s0 = p.compaction_stress, delta = (p.max_stress - s0) / nb;
  const bool filtered = signal == YieldSignal::filtered_interpolated;
  auto strain_at = [&](double level) {  // strain when the stress first reaches `level`; NaN if never
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double si = filtered ? samples[i].stress_filtered : samples[i].stress;
      if (!(si >= level)) continue;
      if (!filtered || i == 0) return samples[i].strain;
      const OedometerSample& a = samples[i - 1];  // a.stress_filtered < level <= si
      const double t = (level - a.stress_filtered) / (si - a.stress_filtered);
      return a.strain + t * (samples[i].strain - a.strain);
    }
    return std::numeric_limits<double>::quiet_NaN();
  };
  double lo = p.linear_low(), hi = p.linear_high();
  std::vector<double> eps(std::size_t(nb) + 1);
  for (int k = 0; k <= nb; ++k) eps[std::size_t(k)] = strain_at(s0 + k * delta);
  if (p.linear_auto) {
    // slide the window over the resampled curve (window ends on levels; the width is rounded to
    // whole levels, at least one)
    const double w = hi - lo;
    const int kw = std::max(1, int(std::lround(w / delta)));
    const int k0 = std::max(0, int(std::ceil((lo - s0) / delta - 1e-9)));
    double best = std::numeric_limits<double>::infinity();
    for (int k = k0; k + kw <= nb; ++k) {
      const double a = eps[std::size_t(k)], b = eps[std::size_t(k + kw)];
      if (!std::isfinite(a) || !std::isfinite(b)) break;
      const double C = (b - a) / (kw * delta);
      if (C < best) {
        best = C;
        lo = s0 + k * delta;
        hi = s0 + (k + kw) * delta;
      }
    }
    if (!std::isfinite(best)) return y;
  }
  y.linear_from = lo;
  y.linear_to = hi;
  const double elo = strain_at(lo), ehi = strain_at(hi);
  if (!std::isfinite(elo) || !std::isfinite(ehi)) return y;
  y.linear_compliance = (ehi - elo) / (hi - lo);
  // interval compliances C_k of the levels the curve has (infinite from the runaway on)
  std::vector<double> C;
  C.reserve(std::size_t(nb));
  for (int k = 0; k < nb; ++k) {
    const double a = eps[std::size_t(k)], b = eps[std::size_t(k) + 1];
    if (!std::isfinite(a)) break;
    if (!std::isfinite(b)) {
      if (stopped_by_strain) C.resize(std::size_t(nb), std::numeric_limits<double>::infinity());
      break;
    }
    C.push_back((b - a) / delta);
  }
  const double threshold = p.yield_factor * y.linear_compliance;
  const std::size_t w = std::size_t(std::max(1, p.yield_window));
  for (std::size_t k = 0; k < C.size(); ++k) {
    if (!std::isfinite(eps[k])) break;  // the yield level itself must have been reached
    const double sk = s0 + double(k) * delta;
    if (sk < lo - 1e-9 * delta || !(C[k] > threshold)) continue;
    const std::size_t end = std::min(C.size(), k + w);
    std::size_t soft = 0;
    double sum = 0;  // of the window's compliances (intervals past the end add nothing)
    for (std::size_t j = k; j < end; ++j) {
      soft += C[j] > threshold ? 1 : 0;
      sum += C[j];
    }
    if (2 * soft > w || (filtered && sum / double(w) > threshold)) {
      y.yielded = true;
      y.stress = sk;
      y.strain = eps[k];
      break;
    }
  }
  return y;
}

/// Where the conversion and loading (OedometerLoadRun) stand between two steps: everything
/// besides the Simulator that the relaxation and loading loops need (phase, step counters, the
/// rest counter of the relaxation, the loading constants, the lid piston, the collapse and lag
/// tracking, the samples so far). A checkpoint saves it (write / read) next to the Simulator.
/// A field added to the loops must be added to write and read (and checkpoint_format_version
/// of the program's section raised, see examples/oedometer.cpp).
struct OedometerLoadState {
  enum class Phase : std::uint8_t { relaxing = 0, loading = 1, finished = 2 };
  Phase phase = Phase::relaxing;
  std::size_t lid = 0, floor = 0;   ///< plane indices in the walls
  // relaxation
  std::size_t relax_done = 0;       ///< relaxation steps done
  std::size_t max_relax = 0;        ///< longest relaxation, steps
  int quiet = 0;                    ///< consecutive rest checks passed
  double t_reloaded = 0;            ///< s, end of the reload ramp
  // loading
  double t0 = 0, h0 = 0;            ///< time and lid height when loading starts
  double ramp_time = 0, t_end = 0, window = 0;  ///< s
  std::size_t log0 = 0;             ///< break log size when loading starts
  std::size_t step = 0;             ///< loading steps done
  std::size_t back = 0;             ///< index of the sample one window ago
  bool contact = false;             ///< the lid has carried load during the ramp
  double stress_filtered = 0;       ///< the filtered lid stress, Pa (stress_filter_time)
  std::optional<StressPiston> piston;  ///< the lid: the reload-and-hold piston, then the loading piston
  double wall_before = 0;           ///< s of wall-clock time spent before the current process
  OedometerResult res;              ///< what is known so far: set-up values, relaxation results, samples, running statistics

  template <class W>
  static void put_sample(W& w, const OedometerSample& s) {
    w.put(s.time); w.put(s.target); w.put(s.stress); w.put(s.stress_bottom); w.put(s.strain); w.put(s.height); w.put(s.broken);
    w.put(s.broken_total); w.put(s.kinetic_energy); w.put(s.piston_damping); w.put(s.wall_velocity); w.put(s.dynamic_stress);
    w.put(s.touching); w.put(s.step);
  }
  template <class R>
  static void get_sample(R& r, OedometerSample& s) {
    r.get(s.time); r.get(s.target); r.get(s.stress); r.get(s.stress_bottom); r.get(s.strain); r.get(s.height); r.get(s.broken);
    r.get(s.broken_total); r.get(s.kinetic_energy); r.get(s.piston_damping); r.get(s.wall_velocity); r.get(s.dynamic_stress);
    r.get(s.touching); r.get(s.step);
  }
  template <class W>
  void write(W& w) const {
    w.put(phase); w.put(lid); w.put(floor); w.put(relax_done); w.put(max_relax); w.put(quiet); w.put(t_reloaded); w.put(t0);
    w.put(h0); w.put(ramp_time); w.put(t_end); w.put(window); w.put(log0); w.put(step); w.put(back); w.put(contact);
    w.put(wall_before);
    w.put(piston.has_value());
    if (piston) piston->write_state(w);
    // the result fields set before the evaluation (see OedometerLoadRun::finish)
    w.put(res.relax_steps); w.put(res.relax_at_rest); w.put(res.broken_in_relaxation); w.put(res.stress_after_relaxation);
    w.put(res.max_bond_strain_at_conversion); w.put(res.lid_gap_after_relaxation); w.put(res.height_at_loading);
    w.put(res.collapse_detected); w.put(res.collapse_stress); w.put(res.collapse_target); w.put(res.collapse_strain);
    w.put(res.breakable_bonds); w.put(res.max_servo_lag); w.put(res.max_lag_fraction); w.put(res.max_lag_fraction_before_collapse);
    w.put(res.final_lag_fraction); w.put(res.zero_stress_samples); w.put(res.piston_mass); w.put(res.lid_velocity_after_relaxation);
    w.put(res.loading_steps); w.put(res.time_step); w.put(res.critical_time_step); w.put(res.max_wall_speed); w.put(res.stopped_by);
    w.put(static_cast<std::uint64_t>(res.samples.size()));
    for (const OedometerSample& s : res.samples) put_sample(w, s);
    // appended with the spectral time step (a checkpoint written before has none: read below)
    w.put(res.time_step_method); w.put(res.stable_time_step); w.put(res.spectral_time_step);
    // appended with the lid's overshoot bound and the filtered stress (read only if present)
    w.put(stress_filtered);
    if (piston) piston->write_overshoot_state(w);
    for (const OedometerSample& s : res.samples) w.put(s.stress_filtered);
    // appended with the wall time of the hold (read only if present)
    w.put(res.relax_wall_seconds);
  }
  template <class R>
  void read(R& r) {
    r.get(phase); r.get(lid); r.get(floor); r.get(relax_done); r.get(max_relax); r.get(quiet); r.get(t_reloaded); r.get(t0);
    r.get(h0); r.get(ramp_time); r.get(t_end); r.get(window); r.get(log0); r.get(step); r.get(back); r.get(contact);
    r.get(wall_before);
    piston.reset();
    if (r.template get<bool>()) {
      // constructed with any valid parameters: read_state overwrites every field (path, parameters, velocities)
      piston.emplace(0, StressPath::constant(0), StressPistonParams{.area = 1, .mass = 1});
      piston->read_state(r);
    }
    res = OedometerResult{};
    r.get(res.relax_steps); r.get(res.relax_at_rest); r.get(res.broken_in_relaxation); r.get(res.stress_after_relaxation);
    r.get(res.max_bond_strain_at_conversion); r.get(res.lid_gap_after_relaxation); r.get(res.height_at_loading);
    r.get(res.collapse_detected); r.get(res.collapse_stress); r.get(res.collapse_target); r.get(res.collapse_strain);
    r.get(res.breakable_bonds); r.get(res.max_servo_lag); r.get(res.max_lag_fraction); r.get(res.max_lag_fraction_before_collapse);
    r.get(res.final_lag_fraction); r.get(res.zero_stress_samples); r.get(res.piston_mass); r.get(res.lid_velocity_after_relaxation);
    r.get(res.loading_steps); r.get(res.time_step); r.get(res.critical_time_step); r.get(res.max_wall_speed); r.get(res.stopped_by);
    res.samples.resize(static_cast<std::size_t>(r.template get<std::uint64_t>()));
    for (OedometerSample& s : res.samples) get_sample(r, s);
    if (r.remaining() > 0) {
      r.get(res.time_step_method); r.get(res.stable_time_step); r.get(res.spectral_time_step);
    } else {  // a checkpoint of a build without the spectral method: the guard's step
      res.time_step_method = "guard";
      res.stable_time_step = res.critical_time_step;
    }
    if (r.remaining() > 0) {  // the overshoot bound and the filtered stress (absent from older checkpoints: off, and the instantaneous stress)
      r.get(stress_filtered);
      if (piston) piston->read_overshoot_state(r);
      for (OedometerSample& s : res.samples) r.get(s.stress_filtered);
    } else {
      stress_filtered = res.samples.empty() ? 0.0 : res.samples.back().stress;
      for (OedometerSample& s : res.samples) s.stress_filtered = s.stress;
    }
    // the wall time of the hold (absent from older checkpoints: unknown, unless the run is still
    // relaxing and measures it at the first loading step)
    if (r.remaining() > 0) r.get(res.relax_wall_seconds);
    r.expect_end();
    if (phase != Phase::relaxing && phase != Phase::loading && phase != Phase::finished)
      throw io::CheckpointError("oedometer state: unknown phase " + std::to_string(int(phase)));
    if (!piston && phase != Phase::finished) throw io::CheckpointError("oedometer state: no lid piston saved");
  }
};

namespace detail {

/// The time step of a bonded phase on the converted aggregate (the oedometer's and the
/// sleeper's): rp.dt_fraction x the stable step of rp.time_step_method, at most `cap` (s), set on
/// `sim`. With the spectral method one step for the whole phase, taken on the converted
/// aggregate at rest: its allowance covers the contacts that form later (up to max_contacts per
/// particle and three walls), and broken bonds only soften the network (spectral_time_step.hpp).
struct BondedTimeStep {
  double critical = 0;  ///< Simulator::critical_time_step(), s
  double stable = 0;    ///< the step dt_fraction applies to (the guard's, or the spectral step with its allowance), s
  double spectral = 0;  ///< spectral: the step without allowance, s (0: guard)
  double dt = 0;        ///< the step set, s
};
/// The bonded Simulator of a converted aggregate (the oedometer's and the sleeper's): the
/// stones' bonds with ProgressiveFailure, unbonded pairs repulsive with stiffness kc (N/m) and
/// restitution e, half Verlet lists of skin 0.4 r_mean, the given walls, gravity and integrator.
/// bonded_aggregate_sim_with: the same for another Simulator of that shape (Sim, e.g. with
/// friction) and its contact law.
template <class Sim, class Integrator>
Sim bonded_aggregate_sim_with(System<double> sys, const OedometerAssembly& a, const RockParams& rp, const typename Sim::contact_type& law,
                              PlaneWalls<double> walls, const Gravity<double>& g, const Integrator& integ) {
  Sim sim(std::move(sys), {.neighbor = HalfVerletList<double>(0.4 * a.mean_radius),
                           .contact = law,
                           .walls = std::move(walls),
                           .body_force = g,
                           .integrator = integ,
                           .bonds = a.bonds,
                           .failure = ProgressiveFailure<double>(rp.alpha, rp.b)});
  sim.set_max_contacts(rp.max_contacts);
  return sim;
}
/// Refuses a bonded-phase Simulator type that does not match p.bonded_friction (`run` names the scene).
template <class Sim>
void check_bonded_friction(const OedometerParams& p, const char* run) {
  if (Sim::tangential_contacts && !(p.bonded_friction > 0))
    throw InvalidParameter(std::string(run) + ": the frictional bonded phase needs bonded_friction > 0 (the frictionless one is the seed's)");
  if (!Sim::tangential_contacts && p.bonded_friction > 0)
    throw InvalidParameter(std::string(run) + ": bonded_friction > 0 needs the frictional bonded phase (BondedFrictionSim)");
}
/// The contact law of the bonded phase: LinearSpringDashpot(kc, e), or with friction (Sim =
/// BondedFrictionSim) CoulombSpringDashpot(kc, e, p.bonded_friction, p.bonded_tangential_stiffness_ratio).
template <class Sim>
typename Sim::contact_type bonded_contact_law(const OedometerParams& p, double kc, double e, const char* run) {
  check_bonded_friction<Sim>(p, run);
  if constexpr (Sim::tangential_contacts)
    return CoulombSpringDashpot<double>(kc, e, p.bonded_friction, p.bonded_tangential_stiffness_ratio);
  else
    return LinearSpringDashpot<double>(kc, e);
}
template <class Integrator>
OedometerSim bonded_aggregate_sim(System<double> sys, const OedometerAssembly& a, const RockParams& rp, double kc, double e,
                                  PlaneWalls<double> walls, const Gravity<double>& g, const Integrator& integ) {
  return bonded_aggregate_sim_with<OedometerSim>(std::move(sys), a, rp, LinearSpringDashpot<double>(kc, e), std::move(walls), g, integ);
}

template <class Sim>
BondedTimeStep set_bonded_time_step(Sim& sim, const RockParams& rp, double cap) {
  BondedTimeStep t;
  t.critical = double(sim.critical_time_step());
  if (rp.time_step_method == TimeStepMethod::spectral) {
    const SpectralTimeStep sts = set_spectral_time_step(sim, rp.dt_fraction, cap);
    t.stable = sts.time_step_with_allowance;
    t.spectral = sts.time_step;
    t.dt = double(sim.time_step());
  } else {
    t.stable = t.critical;
    t.dt = std::min(rp.dt_fraction * t.critical, cap);
    sim.set_time_step(typename Sim::scalar(t.dt));
  }
  return t;
}

}  // namespace detail

/// The conversion to the bonded solid, the relaxation and the stress-controlled loading
/// (header comment, steps 3-4), advanced one step at a time, saved between two steps and
/// continued:
///
///   OedometerLoadRun run(p, a);                    // the bonded Simulator and the lid piston
///   while (!run.finished()) run.advance(cb);       // one step each (relaxation, then loading)
///   OedometerResult r = run.finish(cb);            // evaluation, then cb.on_end
///
/// load_oedometer is exactly this loop. To checkpoint, save run.sim() and
/// run.state_for_checkpoint() (OedometerLoadState::write); OedometerLoadRun(p, a, restored_sim,
/// restored_state) continues it. The aggregate `a` (the compacted one the run started from) must
/// outlive the run: the evaluation needs its stone ids. OedometerLoadRun is the frictionless
/// bonded phase (the seed), OedometerFrictionLoadRun the one with p.bonded_friction > 0.
template <class Sim>
class BasicOedometerLoadRun {
 public:
  using sim_type = Sim;
  using callbacks = BasicOedometerCallbacks<Sim>;
  /// Whether this run's contacts have friction (BondedFrictionSim).
  static constexpr bool frictional = Sim::tangential_contacts;

  /// Converts the compacted aggregate `a` (lid at a.lid) and sets up the reload to sigma_c.
  BasicOedometerLoadRun(const OedometerParams& p, const OedometerAssembly& a)
      : p_(p), a_(&a), t_start_(std::chrono::steady_clock::now()), sim_(setup()) {}

  /// Continues a run from a Simulator and a state saved between two steps (same parameters and aggregate).
  BasicOedometerLoadRun(const OedometerParams& p, const OedometerAssembly& a, Sim sim, OedometerLoadState state)
      : p_(p), a_(&a), st_(std::move(state)), t_start_(std::chrono::steady_clock::now()), sim_(std::move(sim)) {
    p_.validate();
    detail::check_bonded_friction<Sim>(p_, "oedometer");
  }

  [[nodiscard]] bool finished() const { return st_.phase == OedometerLoadState::Phase::finished; }
  [[nodiscard]] const Sim& sim() const { return sim_; }
  [[nodiscard]] const OedometerLoadState& state() const { return st_; }
  [[nodiscard]] const OedometerParams& params() const { return p_; }
  /// The state with wall_before including the time spent in this process (what a checkpoint saves).
  [[nodiscard]] OedometerLoadState state_for_checkpoint() const {
    OedometerLoadState s = st_;
    s.wall_before = wall_seconds();
    return s;
  }

  /// One step: a relaxation step, or (the first time after the relaxation: its results, the
  /// damping of the loading, cb.on_converted and the sample at the start of loading) a loading
  /// step with its sample, the lag and collapse tracking and the stop tests. Does nothing once
  /// finished.
  void advance(const callbacks& cb = {}) {
    using Phase = OedometerLoadState::Phase;
    if (st_.phase == Phase::finished) return;
    if (st_.phase == Phase::relaxing) {
      if (st_.relax_done < st_.max_relax && st_.quiet < p_.rest_checks) {
        relax_step(cb);
        return;
      }
      begin_loading(cb);
    }
    load_step(cb);
  }

  /// The evaluation of a finished run (header comment, "Definitions of the results"), then cb.on_end.
  OedometerResult finish(const callbacks& cb = {}) const {
    if (!finished()) throw Error("OedometerLoadRun::finish: the run has not finished");
    OedometerResult res = st_.res;
    const OedometerAssembly& a = *a_;
    const double A = a.area(), h0 = st_.h0;
    const StressPeak peak = largest_stress(res.samples, false), peak_filtered = largest_stress(res.samples, true);
    res.max_measured_stress = peak.stress;
    res.strain_at_max_stress = peak.strain;
    res.max_filtered_stress = peak_filtered.stress;
    res.strain_at_max_filtered_stress = peak_filtered.strain;
    res.final_strain = res.samples.back().strain;
    for (const auto& s : res.samples)
      if (s.target >= p_.lag_from() && s.target > 0)
        res.max_overshoot_fraction = std::max(res.max_overshoot_fraction, (s.stress - s.target) / s.target);
    for (const auto& s : res.samples)
      if (s.target >= p_.lag_from() && s.target > 0)
        res.max_overshoot_fraction_filtered = std::max(res.max_overshoot_fraction_filtered, (s.stress_filtered - s.target) / s.target);
    if (st_.piston) res.target_wait = st_.piston->path().start_time - st_.t0;
    const YieldAnalysis y = analyse_yield(p_, res.samples, res.stopped_by == "max_strain");
    res.yielded = y.yielded;
    res.yield_stress = y.stress;
    res.strain_at_yield = y.strain;
    res.linear_compliance = y.linear_compliance;
    res.linear_from = y.linear_from;
    res.linear_to = y.linear_to;
    res.constrained_modulus = y.linear_compliance > 0 ? 1.0 / y.linear_compliance : 0.0;
    if (const OedometerSample* r = first_broken_share(res.samples, res.breakable_bonds, p_.runaway_broken_fraction)) {
      res.runaway_detected = true;
      res.runaway_target = r->target;
      res.runaway_stress = r->stress_filtered;
      res.runaway_strain = r->strain;
    }
    for (const auto& s : res.samples) {
      if (y.yielded && s.stress >= y.stress) break;
      const double work = s.stress * A * (h0 - s.height);
      if (s.strain > 0.01 && work > 0) res.kinetic_to_work_max = std::max(res.kinetic_to_work_max, s.kinetic_energy / work);
    }
    const auto& log = sim_.break_log();
    res.broken_total = log.size();
    res.broken_loading = log.size() - st_.log0;
    std::vector<char> damaged(a.stone_volume.size(), 0);
    for (const auto& ev : log) {
      if (ev.mode == BreakMode::compression) ++res.compressive_total;
      if (ev.group >= 0 && std::size_t(ev.group) < damaged.size()) damaged[std::size_t(ev.group)] = 1;
    }
    for (char d : damaged) res.stones_intact += d == 0;
    res.stones_intact_fraction = damaged.empty() ? 0.0 : double(res.stones_intact) / double(damaged.size());
    {
      const auto& X = sim_.system();
      const Fragments fr = fragments_of(X.size(), sim_.bonds());
      res.largest_fragment_fraction = fr.largest_fraction();
      res.fragments = fr.sizes.size();
      res.fragments_over_10 = fr.count_at_least(10);
      res.fragment_rows.resize(fr.sizes.size());
      for (std::size_t f = 0; f < fr.sizes.size(); ++f) res.fragment_rows[f].particles = fr.sizes[f];
      for (std::size_t i = 0; i < X.size(); ++i) {
        auto& row = res.fragment_rows[fr.label[i]];
        row.mass += double(X.mass[i]);
        if (row.stone < 0) row.stone = a.stone_of[i];
      }
    }
    if (cb.on_end) cb.on_end(sim_);
    res.wall_seconds = wall_seconds();
    return res;
  }

 private:
  using S = double;

  [[nodiscard]] double wall_seconds() const {
    return st_.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  double check(const char* phase) const {
    const double ke = sim_.kinetic_energy();
    if (!std::isfinite(ke))
      throw Error(std::string("oedometer: the kinetic energy became non-finite while ") + phase + " at step " +
                  std::to_string(sim_.steps()) + " (time step too large?)");
    return ke;
  }

  /// The bonded Simulator and the reload-and-hold piston (called once, from the first constructor).
  Sim setup() {
    const OedometerParams& p = p_;
    const OedometerAssembly& a = *a_;
    p.validate();
    const RockParams& rp = p.stone.rock;
    OedometerResult& res = st_.res;
    const double e = restitution_from_damping_ratio(rp.damping_ratio);
    const double kc = a.mean_bond_stiffness, kw = rp.platen_stiffness_factor * kc;
    for (auto br : a.bonds.breakable) res.breakable_bonds += br != 0;

    {
      const auto& B = a.bonds;
      const auto& X = a.system;
      for (std::size_t b = 0; b < B.size(); ++b) {
        const Index i = B.i[b], j = B.j[b];
        const double rs = double(X.radius[i] + X.radius[j]);
        const double d = double((X.x[i] - X.x[j]).norm());
        res.max_bond_strain_at_conversion = std::max(res.max_bond_strain_at_conversion, std::abs(double(B.reference(b, S(rs))) - d) / rs);
      }
    }
    typename StoneCrushConfig<S>::integrator integ{};
    integ.eta = S(p.relax_damping_rate);
    Gravity<S> g;
    g.g = Vec3<S>(0, 0, -p.gravity);
    System<S> sys = a.system;
    for (auto& v : sys.v) v.setZero();
    Sim sim = detail::bonded_aggregate_sim_with<Sim>(std::move(sys), a, rp, detail::bonded_contact_law<Sim>(p, kc, e, "oedometer"),
                                                     detail::with_wall_friction(detail::oedometer_box(a, kw, e), p), g, integ);
    double cap = std::numeric_limits<double>::infinity();
    if (p.relax_damping_rate > 0) cap = std::min(cap, 0.1 / p.relax_damping_rate);
    if (p.loading_damping_rate > 0) cap = std::min(cap, 0.1 / p.loading_damping_rate);
    res.time_step_method = to_string(rp.time_step_method);
    const detail::BondedTimeStep ts = detail::set_bonded_time_step(sim, rp, cap);
    res.critical_time_step = ts.critical;
    res.stable_time_step = ts.stable;
    res.spectral_time_step = ts.spectral;
    const double dt = ts.dt;
    res.time_step = dt;
    auto& W = sim.walls();
    st_.lid = W.find("zmax");
    st_.floor = W.find("zmin");

    // ---- relaxation at sigma_c ----
    const StressPistonParams pp = detail::lid_piston(p, a, kw, dt, p.compaction_max_speed);
    res.piston_mass = pp.mass;
    // reload from the unload stress sigma_u (the state of the conversion) to sigma_c, then hold
    // until at rest (rest_checks consecutive checks rest_check_every steps apart with the lid
    // slower than rest_speed and its stress within compaction_tolerance of sigma_c) or relax_time
    const double su = a.converted_at_stress > 0 ? a.converted_at_stress : p.compaction_stress;
    const StressPath reload = StressPath::ramp(su, (p.compaction_stress - su) / p.compaction_ramp_time, p.compaction_stress, sim.time());
    st_.t_reloaded = sim.time() + (su < p.compaction_stress ? p.compaction_ramp_time : 0.0);
    st_.piston.emplace(st_.lid, reload, pp);
    st_.piston->update(sim);
    st_.max_relax = std::size_t(std::ceil(p.relax_time / dt));
    st_.quiet = 0;
    st_.relax_done = 0;
    st_.phase = OedometerLoadState::Phase::relaxing;
    return sim;
  }

  void relax_step(const callbacks& cb) {
    const OedometerParams& p = p_;
    StressPiston& hold = *st_.piston;
    const std::size_t k = st_.relax_done;
    sim_.step();
    hold.update(sim_);
    ++st_.relax_done;
    if (cb.on_step) cb.on_step(sim_, false);
    if (k % p.rest_check_every == p.rest_check_every - 1) {
      check("relaxing");
      const double A = a_->area();
      const double sig = double(sim_.walls()[st_.lid].normal_force()) / A;
      const bool still = sim_.time() >= st_.t_reloaded && std::abs(hold.velocity()) < p.rest_speed &&
                         std::abs(sig / p.compaction_stress - 1) < p.compaction_tolerance;
      st_.quiet = still ? st_.quiet + 1 : 0;
    }
  }

  /// End of the relaxation: its results, the damping of the loading, cb.on_converted, the
  /// loading piston (with the velocity the lid had) and the sample at the start of loading.
  void begin_loading(const callbacks& cb) {
    const OedometerParams& p = p_;
    OedometerResult& res = st_.res;
    auto& W = sim_.walls();
    const std::size_t lid = st_.lid, floor = st_.floor;
    const double A = a_->area();
    res.relax_steps = st_.relax_done;
    res.relax_at_rest = st_.quiet >= p.rest_checks;
    check("relaxing");
    res.broken_in_relaxation = sim_.break_log().size();
    res.lid_gap_after_relaxation = 0;
    {
      double top = 0;
      for (std::size_t i = 0; i < sim_.system().size(); ++i)
        top = std::max(top, double(sim_.system().x[i].z() + sim_.system().radius[i]));
      res.lid_gap_after_relaxation = double(W[lid].point.z()) - top;
    }
    res.stress_after_relaxation = double(W[lid].normal_force()) / A;
    res.lid_velocity_after_relaxation = st_.piston->velocity();
    res.relax_wall_seconds = wall_seconds();
    sim_.integrator().eta = S(p.loading_damping_rate);
    if (cb.on_converted) cb.on_converted(sim_);

    // ---- loading ----
    st_.t0 = sim_.time();
    st_.h0 = double(W[lid].point.z() - W[floor].point.z());
    res.height_at_loading = st_.h0;
    st_.ramp_time = (p.max_stress - p.compaction_stress) / p.stress_rate;
    st_.t_end = st_.ramp_time * (1 + p.hold_time_ratio);
    st_.window = p.servo_window * p.max_stress / p.stress_rate;  // s
    const StressPath path = StressPath::ramp(p.compaction_stress, p.stress_rate, p.max_stress, st_.t0);
    StressPistonParams ppl = st_.piston->params();
    ppl.max_velocity = p.max_wall_speed;
    ppl.velocity_filter_time = p.piston_filter_time;
    ppl.overshoot_fraction = p.lid_overshoot_fraction;
    // the piston goes on with the velocity it had at the end of the relaxation
    st_.piston.emplace(lid, path, ppl, res.lid_velocity_after_relaxation);
    st_.piston->update(sim_);
    st_.stress_filtered = double(W[lid].normal_force()) / A;
    st_.log0 = sim_.break_log().size();
    res.samples.push_back(sample_now(0));
    if (cb.on_sample) cb.on_sample(res.samples.back());
    st_.step = 0;
    st_.back = 0;
    st_.contact = false;
    res.stopped_by = "max_steps";
    st_.phase = OedometerLoadState::Phase::loading;
  }

  OedometerSample sample_now(std::size_t step) const {
    const auto& W = sim_.walls();
    const StressPiston& piston = *st_.piston;
    const double A = a_->area(), h0 = st_.h0;
    OedometerSample s;
    s.step = step;
    s.time = sim_.time() - st_.t0;  // (the ramp's clock: target_clock())
    s.target = piston.path().at(sim_.time());
    s.stress = double(W[st_.lid].normal_force()) / A;
    s.stress_bottom = double(W[st_.floor].normal_force()) / A;
    s.height = double(W[st_.lid].point.z() - W[st_.floor].point.z());
    s.strain = (h0 - s.height) / h0;
    s.broken_total = sim_.break_log().size();
    s.broken = s.broken_total - st_.log0;
    s.kinetic_energy = check("loading");
    s.piston_damping = piston.damping();
    s.wall_velocity = piston.velocity();
    s.dynamic_stress = piston.dynamic_stress();
    s.touching = piston.touching();
    s.stress_filtered = st_.stress_filtered;
    return s;
  }

  void load_step(const callbacks& cb) {
    const OedometerParams& p = p_;
    OedometerResult& res = st_.res;
    StressPiston& piston = *st_.piston;
    sim_.step();
    if (p.wait_lag_fraction > 0) {
      // hold the target's clock for this step while the lid stress lags by more than the fraction
      const double target = piston.path().at(sim_.time());
      const double stress = double(sim_.walls()[st_.lid].normal_force()) / a_->area();
      if (target > 0 && stress < (1 - p.wait_lag_fraction) * target) {
        StressPath path = piston.path();
        path.start_time += double(sim_.time_step());
        piston.set_path(path);
      }
    }
    piston.update(sim_);
    {
      const double stress = double(sim_.walls()[st_.lid].normal_force()) / a_->area();
      st_.stress_filtered = p.stress_filter_time > 0
                                ? st_.stress_filtered - std::expm1(-double(sim_.time_step()) / p.stress_filter_time) * (stress - st_.stress_filtered)
                                : stress;
    }
    const std::size_t step = ++st_.step;
    res.max_wall_speed = std::max(res.max_wall_speed, std::abs(piston.velocity()));
    if (cb.on_step) cb.on_step(sim_, true);
    bool stop = false;
    if (step % p.sample_every == 0) {
      const OedometerSample s = sample_now(step);
      res.samples.push_back(s);
      if (cb.on_sample) cb.on_sample(s);
      std::size_t& back = st_.back;
      while (back + 1 < res.samples.size() && res.samples[back + 1].time <= s.time - st_.window) ++back;
      const OedometerSample& o = res.samples[back];
      const double tau = target_clock();  // = s.time unless the target waited
      const bool ramping = tau <= st_.ramp_time;
      if (ramping) {
        res.max_servo_lag = std::max(res.max_servo_lag, s.target - s.stress);
        st_.contact = st_.contact || s.stress > 0;
        if (st_.contact && !(s.stress > 0)) ++res.zero_stress_samples;
        if (s.target >= p.lag_from()) {
          const double lag = std::abs(s.target - s.stress) / s.target;
          res.max_lag_fraction = std::max(res.max_lag_fraction, lag);
          if (!res.collapse_detected) res.max_lag_fraction_before_collapse = std::max(res.max_lag_fraction_before_collapse, lag);
        }
      }
      if (s.time - o.time >= 0.5 * st_.window) {
        // collapse onset
        const double dtarget = (s.target - o.target) / 1e6;
        if (!res.collapse_detected && ramping && dtarget > 0 && res.breakable_bonds > 0) {
          const double rate = double(s.broken - o.broken) / double(res.breakable_bonds) / dtarget;
          if (rate > p.collapse_break_rate) {
            res.collapse_detected = true;
            res.collapse_stress = s.stress;
            res.collapse_target = s.target;
            res.collapse_strain = s.strain;
            if (cb.on_collapse) cb.on_collapse(sim_, s);
          }
        }
      }
      if (s.strain >= p.max_strain) {
        res.stopped_by = "max_strain";
        stop = true;
      } else if (tau >= st_.t_end) {
        res.stopped_by = "max_stress_held";
        stop = true;
      }
    }
    if (stop || step >= p.max_steps) {
      const auto& last = res.samples.back();
      res.final_lag_fraction = std::abs(last.target - last.stress) / last.target;
      res.loading_steps = step;
      st_.phase = OedometerLoadState::Phase::finished;
    }
  }

  /// Time on the loading ramp's clock, s: since the start of loading less the time the target
  /// waited (wait_lag_fraction; the path's start moves on while it waits).
  [[nodiscard]] double target_clock() const { return sim_.time() - st_.piston->path().start_time; }

  OedometerParams p_;
  const OedometerAssembly* a_;
  OedometerLoadState st_;
  std::chrono::steady_clock::time_point t_start_;
  Sim sim_;
};
using OedometerLoadRun = BasicOedometerLoadRun<OedometerSim>;
using OedometerFrictionLoadRun = BasicOedometerLoadRun<BondedFrictionSim>;

/// Conversion to the bonded solid, relaxation and stress-controlled loading (header comment,
/// steps 3-4). `a` is the compacted aggregate (lid at a.lid). The loop of OedometerLoadRun,
/// which see for a run that can be checkpointed.
inline OedometerResult load_oedometer(const OedometerParams& p, const OedometerAssembly& a, const OedometerCallbacks& cb = {}) {
  OedometerLoadRun run(p, a);
  while (!run.finished()) run.advance(cb);
  return run.finish(cb);
}

/// The same with friction in the bonded phase (p.bonded_friction > 0): the loop of OedometerFrictionLoadRun.
inline OedometerResult load_oedometer_friction(const OedometerParams& p, const OedometerAssembly& a,
                                               const OedometerFrictionCallbacks& cb = {}) {
  OedometerFrictionLoadRun run(p, a);
  while (!run.finished()) run.advance(cb);
  return run.finish(cb);
}

/// Number of bonds each particle lost (initial - intact).
template <class Sim>
std::vector<double> lost_bonds(const Sim& sim) {
  const auto& B = sim.bonds();
  std::vector<double> nb(sim.system().size());
  for (std::size_t i = 0; i < nb.size(); ++i) nb[i] = B.initial_count(Index(i)) - B.count(Index(i));
  return nb;
}

}  // namespace bdem::scenes
