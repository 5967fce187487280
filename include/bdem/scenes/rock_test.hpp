#pragma once
// Scene: laboratory tests on the seed's bonded granular solid ("granite"): unconfined (uniaxial)
// compression, Brazilian (diametral) compression of a disc, triaxial compression with a
// lateral confining pressure, and direct (uniaxial) tension of the prism or cylinder. Seed section 2.3; calibration targets in model.md §8.1.
//
// Specimen (make_specimen):
//   1. A dense packing by radius expansion (seed Eq. 1, generate/radius_expansion.hpp) in a box
//      of frictionless planes: W x W x H for a prism, D x D x H for a cylinder, D x t x D for a
//      disc (cylinder axis along y).
//   2. Carving: the prism is the box itself (its faces are the box walls); the cylinder keeps
//      the particles whose centres lie within D/2 of the box axis (z); the disc those within
//      D/2 of the axis y = const through the box centre.
//   3. Bonding (generate/bonding.hpp): every overlapping pair gets a central bond,
//      k = E_b pi r_b^2 / (r_i + r_j), strengths sigma pi r_b^2; unbreakable clusters with
//      cluster_stiffness_factor (the seed: 5) times stiffer bonds. With the engine's
//      touching-distance reference the packing's overlaps become internal prestress (the seed:
//      sigma(eps = 0) != 0). Optionally (bond_gap > 0) pairs with a small gap are bonded too, and
//      (prestress_fraction < 1) bonds start with rest length d0 + f max(r_i + r_j - d0, 0); both
//      need per-bond rest lengths in BondStore (stress_free_bonds_supported). Why: a frictionless
//      packing at small overlap has about 6 contacts per particle or fewer (isostatic), so a
//      central-force network bonded at overlaps only is not rigid, and compressing it further
//      to gain contacts stores prestress far above any bond strength.
//   4. Spatial order (spatial_order, off by default): the carved, bonded particles are put in
//      Morton order and the bonds re-sorted by (i, j) (generate/spatial_order.hpp), so the bond
//      and contact loops read both ends of a bond or pair from nearby memory. The same
//      specimen (particles, bonds, clusters); only the indices and thus the order of the
//      floating-point sums differ.
//   The packing stage (make_rock_packing) and the carving/bonding stage (make_specimen_from) are
//   separate so that a packing can be saved and reused (io/packing.hpp).
//   Beyond the seed (RockShearConfig, used when bond_shear_stiffness_ratio > 0 or friction > 0):
//   the bonds also get a tangential spring at their contact point and break in shear by
//   Mohr-Coulomb (bond/shear_bond_store.hpp: k_t = bond_shear_stiffness_ratio k, cohesion
//   bond_cohesion_ratio x the tensile strength, bond_friction), unbonded and broken pairs get
//   Coulomb friction (friction, contact_tangential_stiffness_ratio), and the spheres spin. The
//   spectral time step models central springs only: these runs need time_step_method = guard.
//
// Test (run_rock_test; RockTestRun is the same test advanced step by step, whose state
// RockTestState a checkpoint saves so that a restarted test ends bit for bit like the
// uninterrupted one, docs/checkpoint.md):
//   * Platens are PlaneWalls planes normal to z: "bottom" fixed, "top" moving down at
//     v = strain_rate x H0 once loading starts. Faces of the specimen that were box walls
//     (prism: x and y faces; disc: its two flat faces) keep planes named xmin ... ymax.
//   * Relaxation (relax_steps, absolute damping eta on, platens fixed): the face planes are
//     servo-controlled to the target lateral stress (0 for uniaxial and Brazilian: they back
//     off until they carry nothing, and are then moved far away; the confining pressure for the
//     triaxial test, where the top platen is servo-controlled to the same pressure during this
//     phase so the specimen starts from an isotropic state).
//   * Loading: damping off (eta = 0), top platen at constant velocity, lateral servo on in
//     triaxial tests. Stress = mean of the two platen forces / A0 (A0: initial cross-section;
//     Brazilian: the reported stress is 2F / (pi D t)); strain = platen approach / H0 (H0: the
//     platen distance when loading starts; Brazilian: / D).
//   * Direct tension: the specimen relaxes free of end forces (platens parked far away); when
//     loading starts, the particles whose centres lie within grip_length of the lowest / highest
//     centre are gripped (fixed: not integrated); the top grip then moves up rigidly at
//     v = strain_rate x H0 and the bottom grip stays. Stress = mean of the two grip forces (sum of the forces on the grip's
//     particles) / A0, tensile positive; strain = grip displacement / H0 (H0: specimen height).
//     The platens are parked far away.
//   * Failure: the stress falls below drop_fraction x peak, at least min_failure_breaks bonds
//     broken since the peak, and the peak beyond min_peak_strain (the unloading transient after
//     the relaxation peaks earlier) or, before it, with early_peak_break_fraction of the bonds
//     broken since the peak (a brittle specimen: direct tension of granite peaks near 1e-4).
//   * Stop: after the stress first falls below drop_fraction x peak, loading continues for
//     post_failure_strain_ratio x strain_at_peak more strain (to see the residual recovery);
//     also when the strain exceeds the peak strain by max_post_peak_ratio x strain_at_peak and
//     min_post_peak_strain (a post-peak plateau, e.g. confined tests), at max_strain, or after
//     max_steps loading steps.
//
// Lateral confinement (ConfiningServo): each lateral plane w is moved along its normal with
//   v_w = -g_w (sigma_w - sigma_target) n_w,   g_w = servo_gain A_w / (N_w k_w dt),
// capped at servo_max_velocity. sigma_w = (wall normal force) / A_w with A_w the current face
// area (platen distance x width between the opposite pair of planes), N_w the number of
// particles touching the plane (at least 1) and k_w its contact stiffness: with servo_gain = 1
// the plane would cancel the stress error in one step if only its own contact springs resisted,
// so servo_gain < 1 gives an under-relaxed approach (default 0.3; a proportional controller: the
// plane lags a steadily dilating specimen by about 10 % of the target at 1 MPa, reported as
// lateral_stress_error). The planes are rigid
// and flat (not a membrane): they keep the faces plane.
//
// Measured results (RockResult): peak stress and strain at peak; initial stress (at strain 0);
// secant Young's modulus at 50 % of the peak, (sigma_50 - sigma_0) / eps_50, and a tangent
// modulus (least-squares slope of the pre-peak samples between 40 % and 60 % of the peak);
// residual stress = the largest stress reached after the stress first fell below
// drop_fraction x peak (the seed's "recovery of stress up to about 50 MPa"), and the minimum
// after that drop; class II = the stress fell below drop_fraction x peak within
// class_ii_strain_ratio x strain_at_peak of additional strain (a drop steeper than about
// (1 - drop_fraction) / class_ii_strain_ratio times the secant slope to the peak); bond breaks
// (all, compressive) during loading; quasi-static indicators at the peak: kinetic / elastic
// energy (elastic = bonds + contacts + walls), and the inertial number
// I = strain_rate x mean diameter x sqrt(density / peak stress).
//
// Contacts of unbonded (broken or never bonded) pairs use the global linear spring-dashpot law
// with ONE stiffness: the engine's contact law has no per-pair stiffness, so the default is the
// mean stiffness of the breakable bonds of the specimen (contact_stiffness = 0), with the bond
// damping ratio.
#include <bdem/bond/bond_store.hpp>
#include <bdem/bond/shear_bond_store.hpp>
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/contact/restitution.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/data/system.hpp>
#include <bdem/failure/failure_models.hpp>
#include <bdem/force/body_force.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/generate/radius_expansion.hpp>
#include <bdem/generate/spatial_order.hpp>
#include <bdem/integrator/velocity_verlet.hpp>
#include <bdem/io/json.hpp>
#include <bdem/neighbor/verlet_list.hpp>
#include <bdem/simulator/config.hpp>
#include <bdem/simulator/simulator.hpp>
#include <bdem/simulator/spectral_time_step.hpp>
#include <bdem/wall/plane_walls.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace bdem::scenes {

/// The Simulator configuration of the rock tests: Verlet lists, linear spring-dashpot contacts,
/// plane platens, bonds with the seed's progressive failure, no gravity, velocity Verlet with
/// absolute damping (used only while the specimen relaxes; zero during loading).
template <class S = double>
struct RockConfig : DefaultConfig<S> {
  using neighbor = HalfVerletList<S>;
  using bonds = BondStore<S>;
  using failure = ProgressiveFailure<S>;
  using body_force = NoBodyForce<S>;
  using integrator = AbsoluteDamping<VelocityVerlet<S>>;
};

enum class RockTestKind { uniaxial, brazilian, triaxial, tension };
enum class SpecimenShape { prism, cylinder, disc };
/// Which stable step RockParams::dt_fraction is a fraction of (see RockParams::time_step_method).
enum class TimeStepMethod { guard, spectral };

inline const char* to_string(TimeStepMethod m) { return m == TimeStepMethod::spectral ? "spectral" : "guard"; }
/// "guard" or "spectral"; throws InvalidParameter naming time_step_method otherwise.
inline TimeStepMethod time_step_method_from_string(const std::string& s) {
  if (s == "guard") return TimeStepMethod::guard;
  if (s == "spectral") return TimeStepMethod::spectral;
  throw InvalidParameter("time_step_method = '" + s + "' is out of range: must be guard or spectral");
}

inline const char* to_string(RockTestKind k) {
  switch (k) {
    case RockTestKind::uniaxial: return "uniaxial";
    case RockTestKind::brazilian: return "brazilian";
    case RockTestKind::triaxial: return "triaxial";
    case RockTestKind::tension: return "tension";
  }
  return "?";
}
inline const char* to_string(SpecimenShape s) {
  switch (s) {
    case SpecimenShape::prism: return "prism";
    case SpecimenShape::cylinder: return "cylinder";
    case SpecimenShape::disc: return "disc";
  }
  return "?";
}

/// True when the engine's BondStore has per-bond rest lengths (`rest_length`): only then can
/// bonds start stress free or be created across a gap (RockParams::bond_gap,
/// prestress_fraction). With the seed's touching-distance reference alone, a bonded frictionless
/// packing has a bond coordination below the isostatic 6 at any tolerable prestress and the
/// central-force specimen is not rigid (see the rock_test report); the calibrated defaults
/// assume rest lengths.
template <class B>
concept HasBondRestLength = requires(B b, const B cb) {
  b.rest_length;
  cb.reference(std::size_t{}, typename B::scalar{});
};
inline constexpr bool stress_free_bonds_supported = HasBondRestLength<BondStore<double>>;

namespace detail {
/// Rest length of bond b (m): the touching distance rsum unless the engine stores rest lengths.
template <class B>
double bond_rest_length(const B& bonds, std::size_t b, double rsum) {
  if constexpr (HasBondRestLength<B>) return double(bonds.reference(b, typename B::scalar(rsum)));
  else return rsum;
}
/// Sets rest length d0 + f max(r_i + r_j - d0, 0) on every bond (engines with rest lengths only).
template <class B, class Sys>
void set_bond_rest_lengths(B& bonds, const Sys& s, double f) {
  if constexpr (HasBondRestLength<B>) {
    bonds.rest_length.resize(bonds.size());
    for (std::size_t b = 0; b < bonds.size(); ++b) {
      const Index i = bonds.i[b], j = bonds.j[b];
      const double d0 = double((s.x[i] - s.x[j]).norm());
      bonds.rest_length[b] = typename B::scalar(d0 + f * std::max(0.0, double(s.radius[i] + s.radius[j]) - d0));
    }
  } else {
    (void)bonds, (void)s, (void)f;
  }
}

/// Bonds whose breaking triggers a new spectral step: ceil(fraction x bonds), at least 1.
inline std::size_t spectral_recheck_period(std::size_t bonds, double fraction) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(fraction * double(bonds))));
}
/// Whether the spectral step is due again after a step that took the break log from
/// `broken_before` to `broken_after` entries: the count crossed a multiple of `period`. It
/// depends on the break log alone (deterministic, the same for any thread count, and the same
/// for a run continued from a checkpoint, which keeps the log and the time step).
inline bool spectral_recheck_due(std::size_t broken_before, std::size_t broken_after, std::size_t period) {
  return broken_after / period != broken_before / period;
}
}  // namespace detail

/// All parameters of a rock test, SI units. The defaults are the first calibration pass
/// (UCS ~ 200 MPa, E ~ 65 GPa, class II; the Brazilian strength comes out ~ UCS / 3.3).
struct RockParams {
  // ---- specimen geometry ----
  SpecimenShape shape = SpecimenShape::prism;  ///< uniaxial/triaxial specimen (the Brazilian test always uses a disc)
  double width = 0.020;          ///< prism side or cylinder diameter, m
  double aspect = 2.0;           ///< height / width of the prism or cylinder
  double disc_diameter = 0.030;  ///< Brazilian disc diameter D, m
  double disc_thickness = 0.015; ///< Brazilian disc thickness t, m
  double jaw_angle_deg = 0;      ///< Brazilian test: 0 = flat platens; > 0 = conforming rigid jaws: the particles of the disc's
                                 ///< outer shell (surface within radius_max of the outermost) whose centres lie within this half
                                 ///< angle, deg, of the loaded diameter's ends are gripped when loading starts, the top ones
                                 ///< moved down rigidly (a curved jaw that fits the disc; the platens are parked)
  double grip_length = 0;        ///< tension test: particles whose centre lies within this of the lowest / highest centre are gripped
                                 ///< (moved rigidly), m; 0 = 2 x radius_max

  // ---- particles ----
  double radius_min = 0.75e-3;   ///< smallest radius aimed at, m (radii uniform in [min, max] at the start of
                                 ///< the expansion, scaled to reach these sizes; the final sizes are reported)
  double radius_max = 1.25e-3;   ///< largest radius aimed at, m
  std::size_t particles = 0;     ///< particles in the packing box; 0 = from the radii and solid_fraction_guess,
                                 ///< otherwise the radii are scaled (keeping their ratio) to fit this number
  double density = 2650;         ///< kg/m^3

  // ---- packing (radius expansion, seed Eq. 1) ----
  double c_hat = 10;             ///< desired coordination number
  bool count_wall_contacts = true;  ///< whether wall contacts count in c_n of Eq. 1 (so that particles at the box
                                 ///< walls stop growing too)
  double growth_rate = 500;      ///< maximal normalized growth rate Rdot, 1/s
  double expansion_overlap = 0.006; ///< the expansion stops at this mean overlap / min radius
  double packing_overlap = 0.003;///< if the relaxed packing's mean overlap exceeds 1.1 x this, it is deflated (all radii scaled down alike, damped
                                 ///< relaxation) to this mean overlap / min radius: it sets the prestress
  double solid_fraction_guess = 0.60;  ///< sum of sphere volumes / box volume assumed to size the particles
  double packing_damping_rate = 2e5;   ///< absolute damping during the expansion and deflation, 1/s
  double packing_modulus = 100e9;      ///< contact stiffness of the packing = packing_modulus pi r_mean / 2 (a bond of
                                       ///< that modulus; walls 2x): only the dynamics, not the geometry, depend on it
  double packing_rate_radius = 1e-3;   ///< mean radius at which growth_rate and packing_damping_rate are given, m:
                                       ///< make_rock_packing scales both by this / r_mean, so that the expansion is
                                       ///< the same process in units of the contact period (proportional to r) at
                                       ///< any particle size; 0 = the rates as given at every size (before 2026-12-13)
  std::size_t packing_relax_steps = 2000;  ///< damped steps per deflation round
  int deflation_rounds = 8;            ///< at most this many deflation rounds (stops within 10 % of packing_overlap)

  // ---- bonds ----
  double bond_modulus = 190e9;          ///< E_b, Pa: k = E_b pi r_b^2 / (r_i + r_j)
  double tensile_strength = 510e6;      ///< bond tensile strength as a stress over pi r_b^2, Pa
  double compressive_strength = 5100e6; ///< bond compressive strength as a stress over pi r_b^2, Pa
  double alpha = 1.0;                   ///< progressive failure weight alpha (seed Eq. 3)
  double b = 3.0;                       ///< progressive failure maximal exponent b (seed Eq. 3)
  double cluster_fraction = 0.5;        ///< share of particles in unbreakable clusters
  double cluster_stiffness_factor = 5.0;///< intracluster / ordinary bond stiffness (the seed: 5)
  int max_cluster_size = 0;             ///< particles per cluster incl. its seed, 0 = no limit but the shells
  int cluster_shells = 1;               ///< a cluster takes the free particles up to this many bonds from its seed (1: its
                                        ///< bonded neighbours)
  double damping_ratio = 0.2;           ///< damping ratio of bonds, contacts and platens
  // beyond the seed (any of the first or the fourth > 0: RockShearConfig, time_step_method guard)
  double bond_shear_stiffness_ratio = 0;///< k_t / k of the bonds' tangential spring, [0, 10]; 0 = central bonds (the seed)
  double bond_cohesion_ratio = 1.0;     ///< bond shear strength at zero normal force / its tensile strength, > 0
  double bond_friction = 0.0;           ///< mu_b of the bonds' Mohr-Coulomb shear criterion (the strength rises by mu_b F_n in compression), [0, 100]
  double friction = 0.0;                ///< Coulomb friction coefficient of unbonded (and broken) pairs, [0, 10]; 0 = frictionless (the seed)
  double contact_tangential_stiffness_ratio = 2.0 / 7.0;  ///< k_t / k of the frictional contacts, (0, 1]
  double bond_gap = stress_free_bonds_supported ? 0.08 : 0.0;  ///< also bond pairs with a gap: centre distance < (1 + bond_gap) (r_i + r_j)
                                        ///< (0 = overlapping pairs only, the seed)
  double prestress_fraction = stress_free_bonds_supported ? 0.0 : 1.0;  ///< rest length of a bond = d0 + f max(r_i + r_j - d0, 0), d0 its length at
                                        ///< bonding: overlapping pairs keep the fraction f of their overlap as prestress
                                        ///< (1 = the touching distance, the seed), pairs bonded across a gap start stress
                                        ///< free. Anything but (f = 1, bond_gap = 0) needs BondStore::rest_length.

  bool touching_planes = false;         ///< start every platen and face plane at the outermost particle surface along
                                        ///< its normal (no initial overlap); false: at the packing box, where the
                                        ///< packing's wall overlaps (up to about 1 % of r) press the stress-free
                                        ///< bonds at the first step (a transient that breaks weak bonds, docs/granite.md 4b)
  bool spatial_order = false;           ///< put the carved specimen's particles in Morton order (step 4 of the header);
                                        ///< off by default: no measured gain for specimens of a few thousand particles,
                                        ///< whose positions and velocities fit the core's cache (docs/performance.md)

  // ---- contacts and platens ----
  double contact_stiffness = 0;         ///< unbonded pairs, N/m; 0 = mean breakable bond stiffness
  double platen_stiffness = 0;          ///< platen (and lateral plane) contacts, N/m; 0 = platen_stiffness_factor x
                                        ///< mean breakable bond stiffness
  double platen_stiffness_factor = 2.0; ///< the seed's oedometer: 2

  // ---- loading ----
  double strain_rate = 20;              ///< axial strain rate, 1/s (platen velocity = strain_rate x H0)
  double confinement = 0;               ///< lateral confining stress of the triaxial test, Pa
  double preload = -1;                  ///< uniaxial/Brazilian: the top platen is servo-controlled to this stress (Pa)
                                        ///< while the specimen relaxes; < 0 = keep it fixed at the packing box (the
                                        ///< seed's sigma(eps = 0) != 0 then comes from the packing's prestress)
  double dt_fraction = 0.9;             ///< time step / stable step of time_step_method (docs/speed-vs-error.md)
  /// Default spectral (since 2026-12-13): within 2 % of the reference (guard x 0.1) on the UCS at
  /// both strain rates of docs/speed-vs-error.md in 1.26-1.34x fewer steps than guard x 0.9; the
  /// stones' sigma_char of guard x 0.9 within 0.06 % (median) in 1.24x fewer loading steps; the
  /// oedometer's collapse onset within 1.1 % in 2.5x fewer steps than guard x 0.5.
  TimeStepMethod time_step_method = TimeStepMethod::spectral;  ///< guard: dt = dt_fraction x Simulator::critical_time_step()
                                        ///< (Gershgorin), once at the set-up. spectral: dt = dt_fraction x
                                        ///< spectral_time_step(...).time_step_with_allowance (Lanczos; the contacts
                                        ///< that may form later included, never below the guard's), computed at the
                                        ///< set-up, again when loading starts and whenever another
                                        ///< spectral_recheck_fraction of the bonds has broken (see
                                        ///< detail::spectral_recheck_due); the Simulator certifies it
                                        ///< (certify_time_step: the guard is not switched off)
  double spectral_recheck_fraction = 0.02;  ///< spectral: recompute the step each time the count of broken bonds
                                        ///< crosses a multiple of this fraction of the bonds (1 = only at the
                                        ///< set-up and the start of loading)
  double skin_fraction = 0.4;           ///< Verlet skin of the test (and the crushing test) / mean particle radius
  int max_contacts = 6;                 ///< unbonded contacts per particle assumed by the time-step bound
                                        ///< (on top of its bonds, which are counted exactly)
  std::size_t relax_steps = 3000;       ///< damped steps before loading (face planes back off / confine)
  double relax_damping_rate = 0;        ///< absolute damping while relaxing, 1/s; 0 = pi c / H with c = sqrt(E_b / rho)
  double servo_gain = 0.3;              ///< lateral servo relaxation factor (see the header comment)
  double servo_max_velocity = 1.0;      ///< speed limit of servo-controlled planes, m/s

  // ---- failure detection and stop ----
  double drop_fraction = 0.3;           ///< "failed" once the stress falls below this x peak
  double class_ii_strain_ratio = 0.1;   ///< class II if that drop happens within this x strain_at_peak
  double post_failure_strain_ratio = 0.5;  ///< strain (x strain_at_peak) loaded after the drop
  double max_post_peak_ratio = 1.5;     ///< stop when strain > strain_at_peak x (1 + this) ...
  double min_post_peak_strain = 5e-4;   ///< ... and strain > strain_at_peak + this
  double min_peak_strain = 2e-4;        ///< a peak counts (for the drop and the stop) only beyond this strain ...
  double early_peak_break_fraction = 0.01;  ///< ... or, before it, once this fraction of the specimen's bonds has
                                        ///< broken since it (an elastic transient breaks none; a brittle peak
                                        ///< below min_peak_strain, e.g. direct tension, breaks several % of the
                                        ///< bonds on its way down; 1 = only beyond min_peak_strain)
  std::size_t min_failure_breaks = 1;   ///< ... and only once this many bonds have broken since it: a stress
                                        ///< drop (or plateau) with no bond broken is an elastic oscillation, e.g.
                                        ///< the unloading transient after the relaxation, not a failure (0 = off)
  double max_strain = 0.05;             ///< hard strain limit
  std::size_t max_steps = 20'000'000;   ///< hard limit of loading steps
  std::size_t sample_every = 20;        ///< steps between samples of the stress-strain curve

  [[nodiscard]] double mean_radius() const { return 0.5 * (radius_min + radius_max); }
  /// Whether the test needs RockShearConfig (shear bonds or contact friction).
  [[nodiscard]] bool beyond_seed_contacts() const { return bond_shear_stiffness_ratio > 0 || friction > 0; }

  void validate() const {
    require_positive("width", width, "m");
    require_range("aspect", aspect, 0.1, 20.0);
    require_positive("disc_diameter", disc_diameter, "m");
    require_positive("disc_thickness", disc_thickness, "m");
    require_range("jaw_angle_deg", jaw_angle_deg, 0.0, 45.0, true, true, "deg");
    require_range("grip_length", grip_length, 0.0, 10.0, true, true, "m");
    require_positive("radius_min", radius_min, "m");
    require_positive("radius_max", radius_max, "m");
    if (radius_max < radius_min) throw_invalid("radius_max", radius_max, ">= radius_min", "m");
    require_positive("density", density, "kg/m^3");
    require_positive("c_hat", c_hat);
    require_positive("growth_rate", growth_rate, "1/s");
    require_range("packing_overlap", packing_overlap, 0.0, 0.5, false, true);
    require_range("expansion_overlap", expansion_overlap, 0.0, 0.5, false, true);
    require_range("deflation_rounds", deflation_rounds, 0, 1000);
    require_range("solid_fraction_guess", solid_fraction_guess, 0.3, 0.74);
    require_range("packing_damping_rate", packing_damping_rate, 0.0, 1e12, true, true, "1/s");
    require_positive("packing_modulus", packing_modulus, "Pa");
    require_range("packing_rate_radius", packing_rate_radius, 0.0, 1.0, true, true, "m");
    require_positive("bond_modulus", bond_modulus, "Pa");
    require_positive("tensile_strength", tensile_strength, "Pa");
    require_positive("compressive_strength", compressive_strength, "Pa");
    require_range("alpha", alpha, 0.0, 1e3);
    require_range("b", b, 0.0, 1e3);
    require_range("cluster_fraction", cluster_fraction, 0.0, 1.0);
    require_range("cluster_stiffness_factor", cluster_stiffness_factor, 1.0, 1e3);
    require_range("max_cluster_size", max_cluster_size, 0, 1000000);
    require_range("cluster_shells", cluster_shells, 1, 1000);
    require_range("damping_ratio", damping_ratio, 0.0, 0.99);
    require_range("bond_shear_stiffness_ratio", bond_shear_stiffness_ratio, 0.0, 10.0);
    require_range("bond_cohesion_ratio", bond_cohesion_ratio, 0.0, 1e6, false, true);
    require_range("bond_friction", bond_friction, 0.0, 100.0);
    require_range("friction", friction, 0.0, 10.0);
    require_range("contact_tangential_stiffness_ratio", contact_tangential_stiffness_ratio, 0.0, 1.0, false, true);
    if (beyond_seed_contacts() && time_step_method == TimeStepMethod::spectral)
      throw InvalidParameter("time_step_method = spectral is out of range with bond_shear_stiffness_ratio > 0 or friction > 0: "
                             "the spectral step models central springs only; use time_step_method = guard");
    require_range("bond_gap", bond_gap, 0.0, 1.0);
    require_range("prestress_fraction", prestress_fraction, 0.0, 1.0);
    if constexpr (!stress_free_bonds_supported) {
      if (prestress_fraction != 1)
        throw_invalid("prestress_fraction", prestress_fraction,
                      "1 with this engine (bond rest lengths other than the touching distance need BondStore::rest_length)");
      if (bond_gap != 0)
        throw_invalid("bond_gap", bond_gap,
                      "0 with this engine (bonds across a gap would start in tension: stress-free rest lengths need "
                      "BondStore::rest_length)");
    }
    require_range("contact_stiffness", contact_stiffness, 0.0, 1e15, true, true, "N/m");
    require_range("platen_stiffness", platen_stiffness, 0.0, 1e15, true, true, "N/m");
    require_range("platen_stiffness_factor", platen_stiffness_factor, 1e-6, 1e6);
    require_range("strain_rate", strain_rate, 0.0, 1e4, false, true, "1/s");
    require_range("confinement", confinement, 0.0, 1e10, true, true, "Pa");
    require_range("preload", preload, -1e300, 1e10, true, true, "Pa");
    require_range("dt_fraction", dt_fraction, 0.0, 1.0, false, true);
    if (time_step_method != TimeStepMethod::guard && time_step_method != TimeStepMethod::spectral)
      throw InvalidParameter("time_step_method is out of range: must be guard or spectral");
    require_range("spectral_recheck_fraction", spectral_recheck_fraction, 0.0, 1.0, false, true);
    require_range("skin_fraction", skin_fraction, 0.0, 100.0, false, true);
    require_range("max_contacts", max_contacts, 1, 1000);
    require_range("relax_damping_rate", relax_damping_rate, 0.0, 1e12, true, true, "1/s");
    require_range("servo_gain", servo_gain, 0.0, 1.0, false, true);
    require_positive("servo_max_velocity", servo_max_velocity, "m/s");
    require_range("drop_fraction", drop_fraction, 0.0, 1.0, false, false);
    require_range("class_ii_strain_ratio", class_ii_strain_ratio, 0.0, 100.0, false, true);
    require_range("post_failure_strain_ratio", post_failure_strain_ratio, 0.0, 100.0);
    require_range("max_post_peak_ratio", max_post_peak_ratio, 0.0, 1000.0, false, true);
    require_range("min_post_peak_strain", min_post_peak_strain, 0.0, 1.0);
    require_range("min_peak_strain", min_peak_strain, 0.0, 1.0);
    require_range("early_peak_break_fraction", early_peak_break_fraction, 0.0, 1.0, false, true);
    require_range("max_strain", max_strain, 0.0, 0.9, false, true);
    if (max_steps < 1) throw_invalid("max_steps", 0.0, ">= 1", "steps");
    if (sample_every < 1) throw_invalid("sample_every", 0.0, ">= 1", "steps");
  }
};

/// A bonded specimen, ready to be tested.
template <class S = double>
struct Specimen {
  System<S> system;
  BondStore<S> bonds;
  std::vector<std::int32_t> cluster;   ///< cluster id per particle, -1 if none
  std::size_t clusters = 0;
  SpecimenShape shape = SpecimenShape::prism;
  Vec3<S> box_lo, box_hi;              ///< the packing box, m (its z planes become the platens of prism and cylinder)
  double height = 0;                   ///< prism/cylinder height H, or disc diameter D (platen distance), m
  double width = 0;                    ///< prism side, cylinder or disc diameter, m
  double thickness = 0;                ///< disc thickness t, m (0 otherwise)
  double area = 0;                     ///< loaded cross-section A0 (prism W^2, cylinder pi D^2 / 4, disc D t), m^2
  double mean_radius = 0;              ///< m
  double bond_coordination = 0;        ///< 2 bonds / particles
  double interior_bond_coordination = 0;  ///< bonds per particle of the particles whose centres lie at least
                                          ///< 4 mean radii inside the specimen's surface (the bulk, without the
                                          ///< surface layer whose particles have fewer partners)
  std::size_t interior_particles = 0;  ///< particles counted in interior_bond_coordination
  double mean_bond_stiffness = 0;      ///< mean over breakable bonds, N/m
  double mean_bond_overlap = 0;        ///< mean (r_i + r_j - d) / min(r_i, r_j) over bonds at bonding
  std::size_t packing_particles = 0;   ///< particles in the packing before carving
  PackingStop packing_stop = PackingStop::max_steps;
  std::size_t packing_steps = 0;        ///< expansion + relaxation + deflation steps
  int deflation_rounds = 0;
  PackingStats packing;                ///< of the whole packing box, at the end of the expansion
  double packing_wall_seconds = 0;
};

/// The packing a specimen is carved from: radius expansion plus deflation (or a loaded file).
template <class S = double>
struct RockPacking {
  System<S> system;                    ///< particles (velocities zero)
  Vec3<S> box_lo, box_hi;              ///< m
  PackingStop stop = PackingStop::max_steps;
  std::size_t steps = 0;               ///< expansion + relaxation + deflation steps
  int deflation_rounds = 0;
  PackingStats stats;                  ///< at the end (zero for a loaded packing)
  double wall_seconds = 0;
};

/// Specimen shape of a test.
inline SpecimenShape specimen_shape(const RockParams& p, RockTestKind kind) {
  const SpecimenShape shape = kind == RockTestKind::brazilian ? SpecimenShape::disc : p.shape;
  if (kind == RockTestKind::triaxial && shape != SpecimenShape::prism)
    throw InvalidParameter("invalid parameter 'shape' = " + std::string(to_string(shape)) +
                           ": the triaxial test needs a prism (the confining planes are flat; there is no cylindrical wall)");
  if (kind != RockTestKind::brazilian && shape == SpecimenShape::disc)
    throw InvalidParameter("invalid parameter 'shape' = disc: only the Brazilian test uses a disc");
  return shape;
}

/// The packing box [0, L] of a test, m.
inline Vec3<double> packing_box(const RockParams& p, RockTestKind kind) {
  if (specimen_shape(p, kind) == SpecimenShape::disc) return {p.disc_diameter, p.disc_thickness, p.disc_diameter};
  return {p.width, p.width, p.width * p.aspect};
}

/// Dense packing of the box [0, L] (m) by radius expansion (seed Eq. 1) and deflation, with the
/// packing parameters of p (radius_min/max, particles, growth and damping rates, overlaps).
/// `observer` (optional) follows the radius expansion (radius_expansion's observer).
template <class S = double>
RockPacking<S> make_box_packing(const RockParams& p, const Vec3<double>& L, std::mt19937_64& rng,
                                const RadiusExpansionObserver<S>& observer = {}) {
  p.validate();
  for (int d = 0; d < 3; ++d)
    if (!(L[d] > 0) || !std::isfinite(L[d])) throw_invalid("packing box side", L[d], "> 0 and finite", "m");
  RadiusExpansionParams rp;
  rp.box_x = L.x();
  rp.box_y = L.y();
  rp.box_z = L.z();
  const double box_volume = rp.box_x * rp.box_y * rp.box_z;
  // mean of r^3 for r uniform in [a, b]
  auto mean_r3 = [](double a, double b) { return b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a; };
  double rmin = p.radius_min, rmax = p.radius_max;
  std::size_t n = p.particles;
  if (n == 0) {
    n = static_cast<std::size_t>(std::llround(p.solid_fraction_guess * box_volume / (4.0 / 3.0 * std::numbers::pi * mean_r3(rmin, rmax))));
    n = std::max<std::size_t>(n, 2);
  } else {
    const double scale = std::cbrt(p.solid_fraction_guess * box_volume / (double(n) * 4.0 / 3.0 * std::numbers::pi * mean_r3(rmin, rmax)));
    rmin *= scale;
    rmax *= scale;
  }
  // Initial radii: the final ones shrunk so that random sequential addition fills 0.25 of the
  // volume open to centres.
  rp.particles = n;
  double shrink = std::cbrt(0.25 / p.solid_fraction_guess);
  for (int it = 0; it < 50; ++it) {
    rp.radius_min = rmin * shrink;
    rp.radius_max = rmax * shrink;
    if (rp.initial_insertion_fraction() <= 0.25) break;
    shrink *= 0.98;
  }
  rp.growth_rate = p.growth_rate;
  rp.c_hat = p.c_hat;
  rp.count_wall_contacts = p.count_wall_contacts;
  rp.density = p.density;
  const double rmean = 0.5 * (rmin + rmax);
  rp.stiffness = p.packing_modulus * std::numbers::pi * rmean / 2;  // a bond stiffness at the mean radius
  rp.wall_stiffness = 2 * rp.stiffness;
  rp.restitution = restitution_from_damping_ratio(p.damping_ratio);
  rp.damping_rate = p.packing_damping_rate;
  rp.target_solid_fraction = 0.9;  // not reached: the overlap ends the growth
  rp.max_mean_overlap = std::max(p.expansion_overlap, p.packing_overlap);
  rp.relax_steps = p.packing_relax_steps;
  const auto t0 = std::chrono::steady_clock::now();
  auto pk = radius_expansion<S>(rp, rng, observer);

  // Deflation: scale every radius by (1 - s) and relax with damping, s from the affine estimate
  // (a pair's overlap / min radius changes by about -2.4 s), until the relaxed mean overlap is
  // within 10 % of packing_overlap.
  std::size_t deflation_steps = 0;
  int rounds = 0;
  if (p.deflation_rounds > 0 && pk.at_end.mean_overlap > 1.1 * p.packing_overlap) {
    using PC = RadiusExpansionConfig<S>;
    typename PC::integrator integ{};
    integ.eta = S(p.packing_damping_rate);
    Simulator<PC> ds(std::move(pk.system), {.neighbor = typename PC::neighbor(S(0.4 * rmin)),
                                            .contact = {S(rp.stiffness), S(rp.restitution)},
                                            .walls = pk.walls,
                                            .integrator = integ});
    ds.set_max_contacts(14);
    S ddt = S(0.5) * ds.critical_time_step();
    if (p.packing_damping_rate > 0) ddt = std::min(ddt, S(0.1 / p.packing_damping_rate));
    ds.set_time_step(ddt);
    ds.compute_forces();
    double ov = pk.at_end.mean_overlap;
    for (; rounds < p.deflation_rounds && std::abs(ov - p.packing_overlap) > 0.1 * p.packing_overlap; ++rounds) {
      const double shrink = std::clamp((ov - p.packing_overlap) / 2.4, -0.01, 0.02);
      for (std::size_t i = 0; i < ds.system().size(); ++i)
        ds.set_radius(Index(i), S(double(ds.system().radius[i]) * (1 - shrink)));
      ds.mutable_system();
      ds.run(p.packing_relax_steps);
      deflation_steps += p.packing_relax_steps;
      ov = measure_packing(ds, pk.box_lo, pk.box_hi, 0.0).mean_overlap;
    }
    pk.at_end = measure_packing(ds, pk.box_lo, pk.box_hi, 4.0 * rmean);
    pk.system = std::move(ds).release_system();
  }

  RockPacking<S> out;
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.box_lo = pk.box_lo;
  out.box_hi = pk.box_hi;
  out.stop = pk.stopped_by;
  out.steps = pk.growth_steps + pk.relax_steps + deflation_steps;
  out.deflation_rounds = rounds;
  out.stats = pk.at_end;
  out.system = std::move(pk.system);
  for (auto& v : out.system.v) v.setZero();
  return out;
}

/// Mean particle radius of the packing of the box L that make_box_packing makes from p, m
/// (the radii's mean, after their scaling to p.particles if that is given).
inline double packing_mean_radius(const RockParams& p, const Vec3<double>& L) {
  double rmin = p.radius_min, rmax = p.radius_max;
  if (p.particles > 0) {
    auto mean_r3 = [](double a, double b) { return b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a; };
    const double box_volume = L.x() * L.y() * L.z();
    const double scale = std::cbrt(p.solid_fraction_guess * box_volume / (double(p.particles) * 4.0 / 3.0 * std::numbers::pi * mean_r3(rmin, rmax)));
    rmin *= scale;
    rmax *= scale;
  }
  return 0.5 * (rmin + rmax);
}

/// Dense packing for `kind` by radius expansion (seed Eq. 1) and deflation. With
/// p.packing_rate_radius > 0 the growth and damping rates are scaled by packing_rate_radius /
/// r_mean (RockParams); at r_mean = packing_rate_radius (the default radii) they are used as given.
template <class S = double>
RockPacking<S> make_rock_packing(const RockParams& p, RockTestKind kind, std::mt19937_64& rng) {
  p.validate();
  const Vec3<double> L = packing_box(p, kind);
  if (p.packing_rate_radius > 0) {
    const double scale = p.packing_rate_radius / packing_mean_radius(p, L);
    if (std::abs(scale - 1) > 1e-9) {
      RockParams q = p;
      q.growth_rate *= scale;
      q.packing_damping_rate *= scale;
      return make_box_packing<S>(q, L, rng);
    }
  }
  return make_box_packing<S>(p, L, rng);
}

/// A bonded body: particles, bonds, clusters and their statistics (the bonding stage shared by
/// rock specimens and stones).
template <class S = double>
struct BondedBody {
  System<S> system;
  BondStore<S> bonds;
  std::vector<std::int32_t> cluster;   ///< cluster id per particle, -1 if none
  std::size_t clusters = 0;
  double mean_radius = 0;              ///< m
  double bond_coordination = 0;        ///< 2 bonds / particles
  double mean_bond_stiffness = 0;      ///< mean over breakable bonds, N/m
  double mean_bond_overlap = 0;        ///< mean (r_i + r_j - d) / min(r_i, r_j) over bonds at bonding
};

/// Puts the particles of a bonded body in Morton order (generate/spatial_order.hpp: ids, radii,
/// masses and cluster ids travel with their particles) and its bonds in (i, j) order. Returns
/// the permutation: the particle now at k was perm[k].
template <class S>
std::vector<Index> spatially_order(BondedBody<S>& body) {
  const std::vector<Index> perm = morton_order(body.system);
  permute_particles(body.system, perm);
  body.bonds.remap_particles(inverse_permutation(perm));
  if (body.cluster.size() == perm.size()) bdem::detail::permute_vector(body.cluster, perm);
  return perm;
}

/// Bonds the particles `kept` with the bond parameters of p (see the header comment: overlaps,
/// or gaps up to bond_gap with rest lengths from prestress_fraction; unbreakable clusters drawn
/// from rng; bonds get group id `group`).
template <class S = double>
BondedBody<S> bond_body(const RockParams& p, System<S> kept, std::mt19937_64& rng, std::int32_t group = -1) {
  p.validate();
  if (kept.size() < 2) throw InvalidParameter("the body to bond holds fewer than 2 particles: use smaller particles or a larger body");
  BondParams bp;
  bp.modulus = p.bond_modulus;
  bp.damping_ratio = p.damping_ratio;
  bp.tensile_strength = p.tensile_strength;
  bp.compressive_strength = p.compressive_strength;
  bp.cluster_fraction = p.cluster_fraction;
  bp.cluster_stiffness_factor = p.cluster_stiffness_factor;
  bp.max_cluster_size = p.max_cluster_size;
  bp.cluster_shells = p.cluster_shells;
  Bonding<S> bonding;
  if (p.bond_gap > 0) {
    // bond every pair with d < (1 + gap)(r_i + r_j): the overlapping pairs of the inflated system,
    // then stiffness, damping and strengths from the true radii (as bond_overlaps computes them)
    System<S> inflated = kept;
    for (auto& r : inflated.radius) r *= S(1 + p.bond_gap);
    bonding = bond_overlaps(inflated, bp, rng, group);
    auto& B = bonding.bonds;
    for (std::size_t b = 0; b < B.size(); ++b) {
      const Index i = B.i[b], j = B.j[b];
      const double ri = kept.radius[i], rj = kept.radius[j], rb = 0.5 * (ri + rj), area = std::numbers::pi * rb * rb;
      const double k = p.bond_modulus * area / (ri + rj) * (B.breakable[b] ? 1.0 : p.cluster_stiffness_factor);
      const double mi = kept.mass[i], mj = kept.mass[j];
      B.stiffness[b] = S(k);
      B.damping[b] = S(2 * p.damping_ratio * std::sqrt(k * mi * mj / (mi + mj)));
      B.tensile_strength[b] = S(p.tensile_strength * area);
      B.compressive_strength[b] = S(p.compressive_strength * area);
    }
  } else {
    bonding = bond_overlaps(kept, bp, rng, group);
  }
  if (p.prestress_fraction != 1 || p.bond_gap > 0) detail::set_bond_rest_lengths(bonding.bonds, kept, p.prestress_fraction);

  BondedBody<S> out;
  double ksum = 0, ovsum = 0;
  std::size_t kn = 0;
  for (std::size_t b = 0; b < bonding.bonds.size(); ++b) {
    const Index i = bonding.bonds.i[b], j = bonding.bonds.j[b];
    const double ri = kept.radius[i], rj = kept.radius[j];
    ovsum += (ri + rj - double((kept.x[i] - kept.x[j]).norm())) / std::min(ri, rj);
    if (bonding.bonds.breakable[b]) {
      ksum += bonding.bonds.stiffness[b];
      ++kn;
    }
  }
  double rs = 0;
  for (S r : kept.radius) rs += double(r);
  out.mean_radius = rs / double(kept.size());
  out.mean_bond_stiffness = kn ? ksum / double(kn) : p.bond_modulus * std::numbers::pi * out.mean_radius / 2;
  out.mean_bond_overlap = bonding.bonds.size() ? ovsum / double(bonding.bonds.size()) : 0.0;
  out.bond_coordination = 2.0 * double(bonding.bonds.size()) / double(kept.size());
  out.clusters = bonding.clusters;
  out.cluster = std::move(bonding.cluster);
  out.bonds = std::move(bonding.bonds);
  out.system = std::move(kept);
  return out;
}

/// Carves the specimen of `kind` out of the packing and bonds it; rng draws the clusters.
template <class S = double>
Specimen<S> make_specimen_from(const RockParams& p, RockTestKind kind, const RockPacking<S>& pk, std::mt19937_64& rng) {
  p.validate();
  const SpecimenShape shape = specimen_shape(p, kind);
  const Vec3<double> L = packing_box(p, kind);
  for (int d = 0; d < 3; ++d)
    if (std::abs(double(pk.box_hi[d] - pk.box_lo[d]) - L[d]) > 1e-9 * L[d] || std::abs(double(pk.box_lo[d])) > 1e-9 * L[d])
      throw InvalidParameter("the packing box [" + std::to_string(double(pk.box_lo[d])) + ", " + std::to_string(double(pk.box_hi[d])) +
                             "] m does not match the specimen box [0, " + std::to_string(L[d]) + "] m of this test (axis " +
                             std::to_string(d) + ")");
  Specimen<S> out;
  out.packing_wall_seconds = pk.wall_seconds;
  out.shape = shape;
  out.box_lo = pk.box_lo;
  out.box_hi = pk.box_hi;
  out.packing_particles = pk.system.size();
  out.packing_stop = pk.stop;
  out.packing_steps = pk.steps;
  out.deflation_rounds = pk.deflation_rounds;
  out.packing = pk.stats;

  // Carving (centre inside the shape).
  const System<S>& all = pk.system;
  System<S> kept;
  kept.reserve(all.size());
  const double cx = 0.5 * L.x(), cy = 0.5 * L.y(), cz = 0.5 * L.z();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& x = all.x[i];
    bool in = true;
    if (shape == SpecimenShape::cylinder) {
      const double dx = double(x.x()) - cx, dy = double(x.y()) - cy;
      in = dx * dx + dy * dy <= 0.25 * p.width * p.width;
    } else if (shape == SpecimenShape::disc) {
      const double dx = double(x.x()) - cx, dz = double(x.z()) - cz;
      in = dx * dx + dz * dz <= 0.25 * p.disc_diameter * p.disc_diameter;
    }
    if (in) kept.add(x, all.radius[i], S(p.density));  // velocity zero
  }
  if (kept.size() < 2) throw InvalidParameter("the specimen holds fewer than 2 particles: use smaller particles or a larger specimen");
  BondedBody<S> body = bond_body(p, std::move(kept), rng);
  if (p.spatial_order) spatially_order(body);
  out.mean_radius = body.mean_radius;
  out.mean_bond_stiffness = body.mean_bond_stiffness;
  out.mean_bond_overlap = body.mean_bond_overlap;
  out.bond_coordination = body.bond_coordination;
  out.clusters = body.clusters;
  out.cluster = std::move(body.cluster);
  out.bonds = std::move(body.bonds);
  out.system = std::move(body.system);

  // Bond coordination of the bulk: particles whose centres are at least 4 mean radii from every
  // surface of the specimen (the box faces, and the curved surface of cylinder and disc).
  {
    const double m = 4.0 * out.mean_radius;
    std::vector<int> partners(out.system.size(), 0);
    for (std::size_t b = 0; b < out.bonds.size(); ++b) {
      ++partners[out.bonds.i[b]];
      ++partners[out.bonds.j[b]];
    }
    std::size_t n = 0, sum = 0;
    for (std::size_t i = 0; i < out.system.size(); ++i) {
      const auto& x = out.system.x[i];
      bool in = true;
      for (int d = 0; d < 3 && in; ++d) {
        if (shape == SpecimenShape::cylinder && d < 2) continue;
        if (shape == SpecimenShape::disc && d != 1) continue;
        in = double(x[d]) - double(pk.box_lo[d]) >= m && double(pk.box_hi[d]) - double(x[d]) >= m;
      }
      if (in && shape == SpecimenShape::cylinder) {
        const double dx = double(x.x()) - cx, dy = double(x.y()) - cy;
        in = std::sqrt(dx * dx + dy * dy) <= 0.5 * p.width - m;
      } else if (in && shape == SpecimenShape::disc) {
        const double dx = double(x.x()) - cx, dz = double(x.z()) - cz;
        in = std::sqrt(dx * dx + dz * dz) <= 0.5 * p.disc_diameter - m;
      }
      if (in) {
        ++n;
        sum += std::size_t(partners[i]);
      }
    }
    out.interior_particles = n;
    out.interior_bond_coordination = n ? double(sum) / double(n) : 0.0;
  }

  if (shape == SpecimenShape::disc) {
    out.width = p.disc_diameter;
    out.thickness = p.disc_thickness;
    out.height = p.disc_diameter;
    out.area = p.disc_diameter * p.disc_thickness;
  } else {
    out.width = p.width;
    out.height = L.z();
    out.area = shape == SpecimenShape::prism ? p.width * p.width : std::numbers::pi / 4 * p.width * p.width;
  }
  return out;
}

/// Packing, carving and bonding in one go (the disc for the Brazilian test, params.shape otherwise).
template <class S = double>
Specimen<S> make_specimen(const RockParams& p, RockTestKind kind, std::mt19937_64& rng) {
  const RockPacking<S> pk = make_rock_packing<S>(p, kind, rng);
  return make_specimen_from(p, kind, pk, rng);
}

/// One sample of a test's time series (loading phase).
struct RockSample {
  double time = 0;          ///< since the start of loading, s
  double strain = 0;        ///< platen approach / H0 (Brazilian: / D)
  double stress = 0;        ///< mean platen force / A0 (Brazilian: 2F / (pi D t)), Pa
  double stress_top = 0;    ///< top platen alone, Pa (same normalisation)
  double stress_bottom = 0; ///< bottom platen alone, Pa
  double lateral_stress = 0;///< mean stress on the lateral planes (triaxial), Pa
  std::size_t broken = 0;   ///< bonds broken since the start of loading
  std::size_t compressive = 0;  ///< of which in compression
  double kinetic_energy = 0;///< J
  std::size_t step = 0;     ///< loading step
};

/// What a rock test measured. Stresses in Pa, compressive positive.
struct RockResult {
  RockTestKind kind = RockTestKind::uniaxial;
  double confinement = 0;            ///< target lateral stress, Pa
  double peak_stress = 0;            ///< UCS, triaxial peak axial stress, or Brazilian tensile strength, Pa
  double peak_force = 0;             ///< mean platen force at the peak, N
  double strain_at_peak = 0;
  double initial_stress = 0;         ///< stress at strain 0, Pa
  double youngs_modulus = 0;         ///< secant (sigma_50 - sigma_0) / eps_50 at 50 % of the peak, Pa (0 if undefined)
  double tangent_modulus = 0;        ///< least-squares slope between 40 % and 60 % of the peak (pre-peak), Pa
  bool failed = false;               ///< the stress fell below drop_fraction x peak
  double drop_strain = -1;           ///< strain beyond the peak at which that happened (-1: never)
  bool class_ii = false;             ///< drop within class_ii_strain_ratio x strain_at_peak
  double residual_stress = 0;        ///< largest stress after the drop (0 if no drop), Pa
  double post_drop_min_stress = 0;   ///< smallest stress after the drop (0 if no drop), Pa
  double final_strain = 0;
  std::size_t broken_bonds = 0;      ///< during loading
  std::size_t compressive_breaks = 0;///< during loading
  std::size_t broken_before_loading = 0;  ///< while the specimen relaxed
  std::size_t compressive_before_loading = 0;  ///< of which in compression
  double bond_stress_p01 = 0, bond_stress_p50 = 0, bond_stress_p99 = 0;  ///< percentiles of the spring force /
                                     ///< (pi r_b^2) of intact breakable bonds when loading starts, Pa (> 0 compression)
  std::size_t broken_at_peak = 0;    ///< during loading, up to the peak
  double compressive_failure_fraction = 0;  ///< compressive_breaks / broken_bonds (0 if none)
  std::size_t shear_breaks = 0;      ///< during loading, by the shear criterion (shear bonds only)
  double shear_failure_fraction = 0; ///< shear_breaks / broken_bonds (0 if none)
  double kinetic_to_elastic_at_peak = 0;
  double inertial_number_at_peak = 0;
  double lateral_stress_error = 0;   ///< triaxial: mean |sigma_lateral - target| / target over the samples up to the peak
  double platen_velocity = 0;        ///< m/s
  double height0 = 0;                ///< H0 (Brazilian: D), m
  double area0 = 0;                  ///< A0, m^2 (Brazilian: D t)
  std::size_t particles = 0, bonds = 0;
  std::size_t relax_steps = 0, loading_steps = 0;
  double time_step = 0, critical_time_step = 0;  ///< time step at the set-up and the guard's step then, s
  std::string time_step_method = "guard";  ///< RockParams::time_step_method
  double stable_time_step = 0;       ///< the step dt_fraction applied to at the set-up (the guard's, or the spectral
                                     ///< step with allowance), s
  double spectral_time_step = 0;     ///< spectral method: the spectral step without allowance at the set-up, s (0: guard)
  double final_time_step = 0;        ///< time step at the end (the spectral method recomputes it), s
  double wall_seconds = 0;
  std::size_t neighbor_rebuilds = 0;  ///< Verlet list rebuilds, relaxation and loading
  std::string stopped_by;
  std::vector<RockSample> samples;
};

/// RockConfig beyond the seed: bonds with a tangential spring and a shear criterion, Coulomb
/// friction between unbonded and broken pairs, spinning spheres (see the header comment).
template <class S = double>
struct RockShearConfig : RockConfig<S> {
  static constexpr bool rotation = true;
  using bonds = ShearBondStore<S>;
  using contact = CoulombSpringDashpot<S>;
};

using RockSim = Simulator<RockConfig<double>>;
using RockShearSim = Simulator<RockShearConfig<double>>;

/// Optional hooks: on_sample after every sample; on_step after every step (relaxation and
/// loading; `loading` tells which).
template <class Sim>
struct BasicRockCallbacks {
  std::function<void(const RockSample&)> on_sample;
  std::function<void(const Sim&, bool loading)> on_step;
};
using RockCallbacks = BasicRockCallbacks<RockSim>;

/// Stress-controlled planes (see the header comment).
class ConfiningServo {
 public:
  struct Member {
    std::size_t wall;        ///< index in the PlaneWalls
    double target;           ///< Pa
    std::size_t a0, a1;      ///< the face area is dist(a0, a1) x dist(b0, b1) (plane indices) ...
    std::size_t b0, b1;
    double fixed_area = 0;   ///< ... or this, m^2, when > 0
  };
  double gain = 0.05;         ///< relaxation factor, (0, 1]
  double max_velocity = 1.0;  ///< m/s
  std::vector<Member> members;

  template <class Walls>
  [[nodiscard]] static double distance(const Walls& walls, std::size_t a, std::size_t b) {
    return std::abs(double(walls[a].normal.dot(walls[b].point - walls[a].point)));
  }
  /// Current face area of member m, m^2.
  template <class Walls>
  [[nodiscard]] static double area(const Walls& walls, const Member& m) {
    return m.fixed_area > 0 ? m.fixed_area : distance(walls, m.a0, m.a1) * distance(walls, m.b0, m.b1);
  }
  /// Stress on member m's plane, Pa (compressive positive).
  template <class Walls>
  [[nodiscard]] static double stress(const Walls& walls, const Member& m) {
    const double a = area(walls, m);
    return a > 0 ? double(walls[m.wall].normal_force()) / a : 0.0;
  }

  /// Sets the velocity of every member's plane from the forces of the last step.
  template <class Sim>
  void update(Sim& sim) const {
    auto& walls = sim.walls();
    const double dt = double(sim.time_step());
    const auto& sys = sim.system();
    for (const auto& m : members) {
      auto& pl = walls[m.wall];
      std::size_t touching = 0;
      for (std::size_t i = 0; i < sys.size(); ++i)
        if (sys.radius[i] - pl.normal.dot(sys.x[i] - pl.point) > 0) ++touching;
      const double a = area(walls, m);
      const double sig = a > 0 ? double(pl.normal_force()) / a : 0.0;
      const double g = gain * a / (double(std::max<std::size_t>(touching, 1)) * double(pl.law.stiffness()) * dt);
      const double v = std::clamp(-g * (sig - m.target), -max_velocity, max_velocity);  // along the inward normal
      pl.velocity = pl.normal * typename Sim::scalar(v);
    }
  }
};

namespace detail {

/// Least-squares slope of stress over strain of the samples in [lo, hi] of stress, pre-peak.
inline double tangent_slope(const std::vector<RockSample>& s, std::size_t peak, double lo, double hi) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k <= peak && k < s.size(); ++k) {
    if (s[k].stress < lo || s[k].stress > hi) continue;
    n += 1;
    sx += s[k].strain;
    sy += s[k].stress;
    sxx += s[k].strain * s[k].strain;
    sxy += s[k].strain * s[k].stress;
  }
  const double den = n * sxx - sx * sx;
  return n >= 3 && den > 0 ? (n * sxy - sx * sy) / den : 0.0;
}

}  // namespace detail

/// Where a rock test stands between two steps: everything besides the Simulator that the
/// relaxation and loading loops need (phase, step counters, servo, loading constants, the
/// peak and drop tracking, the samples so far). RockTestRun keeps one; a checkpoint saves it
/// (write / read) next to the Simulator, so that a run continued from it ends bit for bit
/// like the uninterrupted one.
struct RockTestState {
  enum class Phase : std::uint8_t { relaxing = 0, loading = 1, finished = 2 };
  Phase phase = Phase::relaxing;
  RockTestKind kind = RockTestKind::uniaxial;
  SpecimenShape shape = SpecimenShape::prism;
  double specimen_area = 0, specimen_width = 0, specimen_thickness = 0;  ///< of the Specimen, m^2 and m
  double rmean = 0;                ///< mean particle radius, m
  double H_box = 0;                ///< platen distance of the setup, m
  std::size_t bottom = 0, top = 1; ///< platen indices in the walls
  std::vector<std::size_t> faces;  ///< face plane indices
  ConfiningServo servo;
  bool top_servo = false;          ///< the top platen is servo-controlled while relaxing
  std::size_t relax_done = 0;      ///< relaxation steps done
  std::size_t step = 0;            ///< loading steps done
  // loading constants (set when loading starts)
  double H0 = 0, A0 = 0, stress_scale = 0, t_load = 0;
  std::size_t log0 = 0, log_seen = 0, compressive = 0;
  // peak and drop tracking
  std::size_t peak = 0;            ///< index of the peak sample
  std::size_t drop_index = 0;      ///< first sample below drop_fraction x peak (0: none)
  double elastic_at_peak = 0, ke_at_peak = 0;
  double wall_before = 0;          ///< s of wall-clock time spent before the current process
  double grip_mid = 0;             ///< tension: fixed (gripped) particles above this z (m) are the top grip, below it the bottom one
  RockResult res;                  ///< what is known so far: set-up values, relaxation results, samples

  template <class W>
  void write(W& w) const {
    w.put(phase); w.put(kind); w.put(shape); w.put(specimen_area); w.put(specimen_width); w.put(specimen_thickness);
    w.put(rmean); w.put(H_box); w.put(bottom); w.put(top); w.put(faces);
    w.put(servo.gain); w.put(servo.max_velocity); w.put(static_cast<std::uint64_t>(servo.members.size()));
    for (const auto& m : servo.members) {
      w.put(m.wall); w.put(m.target); w.put(m.a0); w.put(m.a1); w.put(m.b0); w.put(m.b1); w.put(m.fixed_area);
    }
    w.put(top_servo); w.put(relax_done); w.put(step); w.put(H0); w.put(A0); w.put(stress_scale); w.put(t_load);
    w.put(log0); w.put(log_seen); w.put(compressive); w.put(peak); w.put(drop_index); w.put(elastic_at_peak);
    w.put(ke_at_peak); w.put(wall_before); w.put(grip_mid);
    // the result fields set before the evaluation (see RockTestRun::finish)
    w.put(res.kind); w.put(res.confinement); w.put(res.particles); w.put(res.bonds); w.put(res.critical_time_step);
    w.put(res.time_step); w.put(res.relax_steps); w.put(res.broken_before_loading); w.put(res.compressive_before_loading);
    w.put(res.bond_stress_p01); w.put(res.bond_stress_p50); w.put(res.bond_stress_p99); w.put(res.platen_velocity);
    w.put(res.height0); w.put(res.area0); w.put(res.initial_stress); w.put(res.stopped_by); w.put(res.loading_steps);
    w.put(static_cast<std::uint64_t>(res.samples.size()));
    for (const RockSample& s : res.samples) {
      w.put(s.time); w.put(s.strain); w.put(s.stress); w.put(s.stress_top); w.put(s.stress_bottom); w.put(s.lateral_stress);
      w.put(s.broken); w.put(s.compressive); w.put(s.kinetic_energy); w.put(s.step);
    }
    // appended with the spectral time step (a checkpoint written before has none: read below)
    w.put(res.time_step_method); w.put(res.stable_time_step); w.put(res.spectral_time_step);
  }
  template <class R>
  void read(R& r) {
    r.get(phase); r.get(kind); r.get(shape); r.get(specimen_area); r.get(specimen_width); r.get(specimen_thickness);
    r.get(rmean); r.get(H_box); r.get(bottom); r.get(top); r.get(faces);
    r.get(servo.gain); r.get(servo.max_velocity);
    servo.members.resize(static_cast<std::size_t>(r.template get<std::uint64_t>()));
    for (auto& m : servo.members) {
      r.get(m.wall); r.get(m.target); r.get(m.a0); r.get(m.a1); r.get(m.b0); r.get(m.b1); r.get(m.fixed_area);
    }
    r.get(top_servo); r.get(relax_done); r.get(step); r.get(H0); r.get(A0); r.get(stress_scale); r.get(t_load);
    r.get(log0); r.get(log_seen); r.get(compressive); r.get(peak); r.get(drop_index); r.get(elastic_at_peak);
    r.get(ke_at_peak); r.get(wall_before); r.get(grip_mid);
    res = RockResult{};
    r.get(res.kind); r.get(res.confinement); r.get(res.particles); r.get(res.bonds); r.get(res.critical_time_step);
    r.get(res.time_step); r.get(res.relax_steps); r.get(res.broken_before_loading); r.get(res.compressive_before_loading);
    r.get(res.bond_stress_p01); r.get(res.bond_stress_p50); r.get(res.bond_stress_p99); r.get(res.platen_velocity);
    r.get(res.height0); r.get(res.area0); r.get(res.initial_stress); r.get(res.stopped_by); r.get(res.loading_steps);
    res.samples.resize(static_cast<std::size_t>(r.template get<std::uint64_t>()));
    for (RockSample& s : res.samples) {
      r.get(s.time); r.get(s.strain); r.get(s.stress); r.get(s.stress_top); r.get(s.stress_bottom); r.get(s.lateral_stress);
      r.get(s.broken); r.get(s.compressive); r.get(s.kinetic_energy); r.get(s.step);
    }
    if (r.remaining() > 0) {
      r.get(res.time_step_method); r.get(res.stable_time_step); r.get(res.spectral_time_step);
    } else {  // a checkpoint of a build without the spectral method: the guard's step
      res.time_step_method = "guard";
      res.stable_time_step = res.critical_time_step;
    }
    r.expect_end();
  }
};

/// One rock test that can be advanced step by step, saved between two steps and continued:
///
///   RockTestRun run(p, kind, specimen);            // platens, face planes, Simulator
///   while (!run.finished()) run.advance(cb);       // one step each (relaxation, then loading)
///   RockResult r = run.finish();
///
/// run_rock_test is exactly this loop. To checkpoint, save run.sim() with io::save_checkpoint
/// and run.state() (RockTestState::write, with state_for_checkpoint() for the wall time) in a
/// section of the scene; RockTestRun(p, restored_sim, restored_state) continues it. The
/// specimen is not needed again: its particles and bonds are part of the Simulator.
template <class Sim>
class BasicRockTestRun {
 public:
  using RockCallbacks = BasicRockCallbacks<Sim>;
  using RockSim = Sim;
  /// Sets up the test on (a copy of) the specimen. Throws InvalidParameter for bad
  /// parameters or a specimen that does not fit the test.
  BasicRockTestRun(const RockParams& p, RockTestKind kind, Specimen<double> sp)
      : p_(p), t_start_(std::chrono::steady_clock::now()), sim_(setup(kind, std::move(sp))) {}

  /// Continues a test from a Simulator and a state saved between two steps (same parameters).
  BasicRockTestRun(const RockParams& p, RockSim sim, RockTestState state)
      : p_(p), st_(std::move(state)), t_start_(std::chrono::steady_clock::now()), sim_(std::move(sim)) {
    p_.validate();
  }

  [[nodiscard]] bool finished() const { return st_.phase == RockTestState::Phase::finished; }
  [[nodiscard]] const RockSim& sim() const { return sim_; }
  [[nodiscard]] const RockTestState& state() const { return st_; }
  [[nodiscard]] const RockParams& params() const { return p_; }
  /// Steps done so far, relaxation and loading.
  [[nodiscard]] std::size_t steps_done() const { return st_.relax_done + st_.step; }
  /// The state with wall_before including the time spent in this process (what a checkpoint saves).
  [[nodiscard]] RockTestState state_for_checkpoint() const {
    RockTestState s = st_;
    s.wall_before = wall_seconds();
    return s;
  }

  /// One step: a relaxation step, or (the first time after the relaxation: the start of the
  /// loading, with its sample at strain 0) a loading step with its sample and stop tests.
  /// Does nothing once finished.
  void advance(const RockCallbacks& cb = {}) {
    using Phase = RockTestState::Phase;
    if (st_.phase == Phase::finished) return;
    if (st_.phase == Phase::relaxing && st_.relax_done >= p_.relax_steps) begin_loading(cb);
    if (st_.phase == Phase::relaxing) {
      const std::size_t k = st_.relax_done;
      if (!st_.servo.members.empty()) st_.servo.update(sim_);
      step_and_recheck();
      ++st_.relax_done;
      if (cb.on_step) cb.on_step(sim_, false);
      if (k % 1000 == 999) check_finite("relaxing");
      return;
    }
    load_step(cb);
  }

  /// The evaluation of a finished test (see the header comment for every quantity).
  [[nodiscard]] RockResult finish() const {
    if (!finished()) throw Error("RockTestRun::finish: the test has not finished");
    RockResult res = st_.res;
    const RockParams& p = p_;
    const bool disc = st_.shape == SpecimenShape::disc;
    const std::size_t peak = st_.peak, drop_index = st_.drop_index;
    const auto& smp = res.samples;
    const RockSample& pk = smp[peak];
    res.peak_stress = pk.stress;
    res.peak_force = disc ? pk.stress / st_.stress_scale : pk.stress * st_.A0;
    res.strain_at_peak = pk.strain;
    res.broken_at_peak = pk.broken;
    res.final_strain = smp.back().strain;
    res.broken_bonds = smp.back().broken;
    res.compressive_breaks = smp.back().compressive;
    res.compressive_failure_fraction = res.broken_bonds ? double(res.compressive_breaks) / double(res.broken_bonds) : 0.0;
    for (std::size_t k = st_.log0; k < sim_.break_log().size(); ++k) res.shear_breaks += sim_.break_log()[k].mode == BreakMode::shear;
    res.shear_failure_fraction = res.broken_bonds ? double(res.shear_breaks) / double(res.broken_bonds) : 0.0;
    res.kinetic_to_elastic_at_peak = st_.elastic_at_peak > 0 ? st_.ke_at_peak / st_.elastic_at_peak : 0.0;
    res.inertial_number_at_peak = pk.stress > 0 ? p.strain_rate * 2 * st_.rmean * std::sqrt(p.density / pk.stress) : 0.0;
    if (st_.kind == RockTestKind::triaxial) {
      // tracking error up to the peak (after it the specimen may dilate faster than the servo follows)
      double err = 0;
      for (std::size_t k = 0; k <= peak; ++k) err += std::abs(smp[k].lateral_stress - p.confinement) / p.confinement;
      res.lateral_stress_error = err / double(peak + 1);
    }
    // secant modulus at 50 % of the peak: first pre-peak crossing, linearly interpolated
    const double s50 = 0.5 * pk.stress;
    if (peak > 0 && smp[0].stress < s50) {
      for (std::size_t k = 1; k <= peak; ++k)
        if (smp[k].stress >= s50) {
          const double f = (s50 - smp[k - 1].stress) / (smp[k].stress - smp[k - 1].stress);
          const double e50 = smp[k - 1].strain + f * (smp[k].strain - smp[k - 1].strain);
          if (e50 > 0) res.youngs_modulus = (s50 - smp[0].stress) / e50;
          break;
        }
    }
    res.tangent_modulus = detail::tangent_slope(smp, peak, 0.4 * pk.stress, 0.6 * pk.stress);
    if (drop_index > 0) {
      res.failed = true;
      res.drop_strain = smp[drop_index].strain - pk.strain;
      res.class_ii = res.drop_strain <= p.class_ii_strain_ratio * pk.strain;
      res.residual_stress = smp[drop_index].stress;
      res.post_drop_min_stress = smp[drop_index].stress;
      for (std::size_t k = drop_index; k < smp.size(); ++k) {
        res.residual_stress = std::max(res.residual_stress, smp[k].stress);
        res.post_drop_min_stress = std::min(res.post_drop_min_stress, smp[k].stress);
      }
    }
    res.wall_seconds = wall_seconds();
    res.neighbor_rebuilds = sim_.neighbor().rebuilds();
    res.final_time_step = double(sim_.time_step());
    return res;
  }

 private:
  using S = double;
  using V = Vec3<S>;

  [[nodiscard]] static double grip_length(const RockParams& p) { return p.grip_length > 0 ? p.grip_length : 2 * p.radius_max; }
  /// Lowest and highest centre z of the particles, m.
  template <class Sys>
  [[nodiscard]] static std::pair<double, double> z_extent(const Sys& X) {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (std::size_t i = 0; i < X.size(); ++i) {
      lo = std::min(lo, double(X.x[i].z()));
      hi = std::max(hi, double(X.x[i].z()));
    }
    return {lo, hi};
  }
  /// Brazilian jaws (RockParams::jaw_angle_deg > 0): +1 for each particle of the top jaw, -1 of
  /// the bottom jaw, 0 otherwise. A jaw particle lies in the disc's outer shell (its surface within
  /// the largest radius of the outermost surface, measured from the centre of the x-z extent) and
  /// its centre within jaw_angle_deg of the loaded (z) diameter's end. Only particles with an
  /// intact bond count, for the extent too (a loose surface particle may have drifted away while
  /// the disc relaxed).
  template <class Sys, class Bonds>
  [[nodiscard]] static std::vector<int> jaw_members(const Sys& X, const Bonds& B, const RockParams& p) {
    std::vector<std::uint8_t> bonded(X.size(), 0);
    for (std::size_t b = 0; b < B.size(); ++b)
      if (B.alive[b]) bonded[B.i[b]] = bonded[B.j[b]] = 1;
    double xlo = std::numeric_limits<double>::max(), xhi = -xlo, zlo = xlo, zhi = -xlo, rmax = 0;
    for (std::size_t i = 0; i < X.size(); ++i) {
      if (!bonded[i]) continue;
      xlo = std::min(xlo, double(X.x[i].x()));
      xhi = std::max(xhi, double(X.x[i].x()));
      zlo = std::min(zlo, double(X.x[i].z()));
      zhi = std::max(zhi, double(X.x[i].z()));
      rmax = std::max(rmax, double(X.radius[i]));
    }
    const double cx = 0.5 * (xlo + xhi), cz = 0.5 * (zlo + zhi);
    double rout = 0;
    for (std::size_t i = 0; i < X.size(); ++i)
      if (bonded[i]) rout = std::max(rout, std::hypot(double(X.x[i].x()) - cx, double(X.x[i].z()) - cz) + double(X.radius[i]));
    const double alpha = p.jaw_angle_deg * std::numbers::pi / 180;
    std::vector<int> m(X.size(), 0);
    for (std::size_t i = 0; i < X.size(); ++i) {
      if (!bonded[i]) continue;
      const double dx = double(X.x[i].x()) - cx, dz = double(X.x[i].z()) - cz;
      if (std::hypot(dx, dz) + double(X.radius[i]) < rout - rmax) continue;
      if (std::atan2(std::abs(dx), dz) <= alpha) m[i] = 1;
      else if (std::atan2(std::abs(dx), -dz) <= alpha) m[i] = -1;
    }
    return m;
  }
  /// The Brazilian test loads through conforming jaws (RockParams::jaw_angle_deg > 0).
  [[nodiscard]] static bool uses_jaws(const RockParams& p, RockTestKind kind) {
    return kind == RockTestKind::brazilian && p.jaw_angle_deg > 0;
  }
  [[nodiscard]] bool jaws() const { return uses_jaws(p_, st_.kind); }
  /// Particles in the bottom grip, the top grip and the gauge section between them.
  template <class Sys>
  [[nodiscard]] static std::tuple<std::size_t, std::size_t, std::size_t> grip_counts(const Sys& X, const RockParams& p) {
    const auto [zlo, zhi] = z_extent(X);
    const double g = grip_length(p);
    std::size_t nb = 0, nt = 0, nfree = 0;
    for (std::size_t i = 0; i < X.size(); ++i) {
      const double z = double(X.x[i].z());
      if (z - zlo < g) ++nb;
      else if (zhi - z < g) ++nt;
      else ++nfree;
    }
    return {nb, nt, nfree};
  }

  [[nodiscard]] double wall_seconds() const {
    return st_.wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  /// One Simulator step; with the spectral method, a new spectral step when the step broke
  /// another spectral_recheck_fraction of the bonds (detail::spectral_recheck_due).
  void step_and_recheck() {
    const std::size_t before = sim_.break_log().size();
    sim_.step();
    if (p_.time_step_method != TimeStepMethod::spectral) return;
    const std::size_t period = detail::spectral_recheck_period(sim_.bonds().size(), p_.spectral_recheck_fraction);
    if (detail::spectral_recheck_due(before, sim_.break_log().size(), period)) respectral();
  }
  /// The spectral step now (the relaxation's damping cap 0.1 / eta while it is on).
  void respectral() {
    const double eta = double(sim_.integrator().eta);
    (void)set_spectral_time_step(sim_, p_.dt_fraction, eta > 0 ? 0.1 / eta : std::numeric_limits<double>::infinity());
  }

  double check_finite(const char* phase) const {
    const double ke = sim_.kinetic_energy();
    if (!std::isfinite(ke))
      throw Error(std::string("rock_test: the kinetic energy became non-finite while ") + phase + " at step " +
                  std::to_string(sim_.steps()) + " (time step too large?)");
    return ke;
  }

  /// Platens, face planes, servo and Simulator (called once, from the first constructor).
  RockSim setup(RockTestKind kind, Specimen<double> sp) {
    const RockParams& p = p_;
    p.validate();
    if (kind == RockTestKind::brazilian && sp.shape != SpecimenShape::disc)
      throw InvalidParameter("the Brazilian test needs a disc specimen (make_specimen with RockTestKind::brazilian)");
    if (kind != RockTestKind::brazilian && sp.shape == SpecimenShape::disc)
      throw InvalidParameter("a disc specimen is for the Brazilian test only");
    if (kind == RockTestKind::triaxial && sp.shape != SpecimenShape::prism)
      throw InvalidParameter("the triaxial test needs a prism specimen");
    if (kind == RockTestKind::triaxial && !(p.confinement > 0))
      throw_invalid("confinement", p.confinement, "> 0 for the triaxial test", "Pa");

    RockResult& res = st_.res;
    st_.kind = kind;
    st_.shape = sp.shape;
    st_.specimen_area = sp.area;
    st_.specimen_width = sp.width;
    st_.specimen_thickness = sp.thickness;
    res.kind = kind;
    res.confinement = kind == RockTestKind::triaxial ? p.confinement : 0.0;
    res.particles = sp.system.size();
    res.bonds = sp.bonds.size();

    const double kb = sp.mean_bond_stiffness;
    const double kc = p.contact_stiffness > 0 ? p.contact_stiffness : kb;
    const double kw = p.platen_stiffness > 0 ? p.platen_stiffness : p.platen_stiffness_factor * kb;
    const double e = restitution_from_damping_ratio(p.damping_ratio);

    // Platens and face planes.
    PlaneWalls<S> walls;
    double zlo = sp.box_lo.z(), zhi = sp.box_hi.z();
    if (sp.shape == SpecimenShape::disc) {
      zlo = std::numeric_limits<double>::max();
      zhi = -zlo;
      for (std::size_t i = 0; i < sp.system.size(); ++i) {
        zlo = std::min(zlo, double(sp.system.x[i].z() - sp.system.radius[i]));
        zhi = std::max(zhi, double(sp.system.x[i].z() + sp.system.radius[i]));
      }
    }
    const std::size_t bottom = walls.add_plane("bottom", V(0, 0, zlo), V(0, 0, 1), kw, e);
    const std::size_t top = walls.add_plane("top", V(0, 0, zhi), V(0, 0, -1), kw, e);
    st_.bottom = bottom;
    st_.top = top;
    ConfiningServo& servo = st_.servo;
    servo.gain = p.servo_gain;
    servo.max_velocity = p.servo_max_velocity;
    std::vector<std::size_t>& faces = st_.faces;
    const double lateral_target = kind == RockTestKind::triaxial ? p.confinement : 0.0;
    if (sp.shape == SpecimenShape::prism) {
      const std::size_t x0 = walls.add_plane("xmin", sp.box_lo, V(1, 0, 0), kw, e);
      const std::size_t x1 = walls.add_plane("xmax", sp.box_hi, V(-1, 0, 0), kw, e);
      const std::size_t y0 = walls.add_plane("ymin", sp.box_lo, V(0, 1, 0), kw, e);
      const std::size_t y1 = walls.add_plane("ymax", sp.box_hi, V(0, -1, 0), kw, e);
      for (std::size_t w : {x0, x1}) servo.members.push_back({w, lateral_target, bottom, top, y0, y1});
      for (std::size_t w : {y0, y1}) servo.members.push_back({w, lateral_target, bottom, top, x0, x1});
      faces = {x0, x1, y0, y1};
    } else if (sp.shape == SpecimenShape::disc) {
      const std::size_t y0 = walls.add_plane("ymin", sp.box_lo, V(0, 1, 0), kw, e);
      const std::size_t y1 = walls.add_plane("ymax", sp.box_hi, V(0, -1, 0), kw, e);
      const double face = std::numbers::pi / 4 * sp.width * sp.width;
      for (std::size_t w : {y0, y1}) servo.members.push_back({w, 0.0, 0, 0, 0, 0, face});
      faces = {y0, y1};
    }

    if (p.touching_planes) {
      // each plane to the outermost particle surface along its normal n (into the specimen):
      // n . point = min_i (n . x_i - r_i), so no particle overlaps it at the first step
      for (std::size_t w = 0; w < walls.size(); ++w) {
        const V n = walls[w].normal;
        double gap = std::numeric_limits<double>::max();
        for (std::size_t i = 0; i < sp.system.size(); ++i)
          gap = std::min(gap, double(n.dot(sp.system.x[i] - walls[w].point)) - double(sp.system.radius[i]));
        walls[w].point += n * S(gap);
      }
      zlo = double(walls[bottom].point.z());
      zhi = double(walls[top].point.z());
    }
    if (uses_jaws(p, kind)) {
      // conforming jaws (gripped when loading starts, see begin_loading); the platens are parked
      const auto m = jaw_members(sp.system, sp.bonds, p);
      const auto nt = std::count(m.begin(), m.end(), 1), nb = std::count(m.begin(), m.end(), -1);
      if (nt == 0 || nb == 0)
        throw_invalid("jaw_angle_deg", p.jaw_angle_deg, "such that both jaws hold particles of the disc's surface", "deg");
      walls[bottom].point.z() -= S(10 * (zhi - zlo));
      walls[top].point.z() += S(10 * (zhi - zlo));
    }
    if (kind == RockTestKind::tension) {
      // Grips (fixed when loading starts, see begin_loading): check that both grips and the
      // gauge section between them hold particles. The platens are parked far away: the
      // specimen relaxes free of end forces.
      const auto [nb, nt, nfree] = grip_counts(sp.system, p);
      if (nb == 0 || nt == 0 || nfree == 0)
        throw_invalid("grip_length", grip_length(p), "such that both grips and the gauge section between them hold particles", "m");
      walls[bottom].point.z() -= S(10 * (zhi - zlo));
      walls[top].point.z() += S(10 * (zhi - zlo));
    }
    st_.rmean = sp.mean_radius;
    st_.H_box = zhi - zlo;
    double eta = p.relax_damping_rate;
    if (!(eta > 0)) eta = std::numbers::pi * std::sqrt(p.bond_modulus / p.density) / st_.H_box;

    typename Sim::integrator_type integ{};
    integ.eta = S(eta);
    const S skin = S(p.skin_fraction * st_.rmean);
    constexpr bool beyond = Sim::bond_shear;
    if (p.beyond_seed_contacts() != beyond)
      throw InvalidParameter(beyond ? "this rock test runs shear bonds and friction (RockShearConfig): set "
                                      "bond_shear_stiffness_ratio > 0 or friction > 0, or use RockTestRun"
                                    : "bond_shear_stiffness_ratio > 0 or friction > 0 need RockShearConfig "
                                      "(BasicRockTestRun<RockShearSim>; run_rock_test picks it)");
    auto contact = [&] {
      if constexpr (beyond) return CoulombSpringDashpot<S>(S(kc), S(e), S(p.friction), S(p.contact_tangential_stiffness_ratio));
      else return typename Sim::contact_type{S(kc), S(e)};
    };
    auto bonds = [&] {
      if constexpr (beyond)
        return ShearBondStore<S>(std::move(sp.bonds), S(p.bond_shear_stiffness_ratio), S(p.bond_cohesion_ratio), S(p.bond_friction));
      else return std::move(sp.bonds);
    };
    auto system = [&] {
      if constexpr (beyond) return with_rotation<true>(std::move(sp.system));
      else return std::move(sp.system);
    };
    RockSim sim(system(), {.neighbor = typename Sim::neighbor_type(skin),
                           .contact = contact(),
                           .walls = std::move(walls),
                           .integrator = integ,
                           .bonds = bonds(),
                           .failure = ProgressiveFailure<S>(S(p.alpha), S(p.b))});
    sim.set_max_contacts(p.max_contacts);
    res.critical_time_step = double(sim.critical_time_step());
    res.time_step_method = to_string(p.time_step_method);
    if (p.time_step_method == TimeStepMethod::spectral) {
      const SpectralTimeStep sts = set_spectral_time_step(sim, p.dt_fraction, 0.1 / eta);
      res.stable_time_step = sts.time_step_with_allowance;
      res.spectral_time_step = sts.time_step;
      res.time_step = double(sim.time_step());
    } else {
      res.stable_time_step = res.critical_time_step;
      double dt = p.dt_fraction * res.critical_time_step;
      dt = std::min(dt, 0.1 / eta);
      sim.set_time_step(S(dt));
      res.time_step = dt;
    }

    // servo of the top platen while relaxing
    const bool disc = sp.shape == SpecimenShape::disc;
    const double a_top = disc ? 0.0 : sp.area;  // disc: the platen stress is 2F / (pi D t), set below
    const bool top_servo = kind == RockTestKind::triaxial || (p.preload >= 0 && kind != RockTestKind::tension && !uses_jaws(p, kind));
    if (kind == RockTestKind::triaxial) servo.members.push_back({top, p.confinement, faces[0], faces[1], faces[2], faces[3]});
    else if (top_servo) {
      ConfiningServo::Member m{top, p.preload, 0, 0, 0, 0, disc ? std::numbers::pi * sp.width * sp.thickness / 2 : a_top};
      servo.members.push_back(m);
    }
    st_.top_servo = top_servo;
    return sim;
  }

  /// End of the relaxation and start of the loading: free faces parked, damping off, the
  /// bond prestress percentiles, the loading constants and the sample at strain 0.
  void begin_loading(const RockCallbacks& cb) {
    const RockParams& p = p_;
    RockResult& res = st_.res;
    auto& W = sim_.walls();
    const std::size_t top = st_.top, bottom = st_.bottom;
    const auto& faces = st_.faces;
    res.relax_steps = p.relax_steps;
    res.broken_before_loading = sim_.break_log().size();
    for (const auto& ev : sim_.break_log()) res.compressive_before_loading += ev.mode == BreakMode::compression;
    if (st_.top_servo) st_.servo.members.pop_back();
    if (st_.kind != RockTestKind::triaxial) {
      // free faces: park the face planes far away
      for (std::size_t w : faces) {
        W[w].velocity = V::Zero();
        W[w].point -= W[w].normal * S(10 * st_.H_box);
      }
      st_.servo.members.clear();
    }
    W[top].velocity = V::Zero();
    sim_.integrator().eta = S(0);
    check_finite("relaxing");
    // spectral method: the step of the loading configuration (free faces parked, no damping)
    if (p.time_step_method == TimeStepMethod::spectral) respectral();
    {
      // prestress left in the bonds
      const auto& B = sim_.bonds();
      const auto& X = sim_.system();
      std::vector<double> st;
      for (std::size_t b = 0; b < B.size(); ++b) {
        if (!B.alive[b] || !B.breakable[b]) continue;
        const Index i = B.i[b], j = B.j[b];
        const double rb = 0.5 * double(X.radius[i] + X.radius[j]);
        const double ref = detail::bond_rest_length(B, b, double(X.radius[i] + X.radius[j]));
        const double delta = ref - double((X.x[i] - X.x[j]).norm());
        st.push_back(double(B.stiffness[b]) * delta / (std::numbers::pi * rb * rb));
      }
      if (!st.empty()) {
        std::sort(st.begin(), st.end());
        auto pct = [&](double q) { return st[std::min(st.size() - 1, std::size_t(q * double(st.size() - 1) + 0.5))]; };
        res.bond_stress_p01 = pct(0.01);
        res.bond_stress_p50 = pct(0.5);
        res.bond_stress_p99 = pct(0.99);
      }
    }

    // ---- loading ----
    const bool disc = st_.shape == SpecimenShape::disc;
    const bool tension = st_.kind == RockTestKind::tension;
    st_.H0 = tension || jaws() ? st_.H_box : double(W[top].point.z() - W[bottom].point.z());
    st_.A0 = st_.specimen_area;
    if (st_.kind == RockTestKind::triaxial)
      st_.A0 = double((W[faces[1]].point.x() - W[faces[0]].point.x()) * (W[faces[3]].point.y() - W[faces[2]].point.y()));
    st_.stress_scale = disc ? 2.0 / (std::numbers::pi * st_.specimen_width * st_.specimen_thickness) : 1.0 / st_.A0;
    const double vplat = p.strain_rate * st_.H0;
    res.platen_velocity = vplat;
    res.height0 = st_.H0;
    res.area0 = disc ? st_.specimen_width * st_.specimen_thickness : st_.A0;
    if (tension) {
      // grip the relaxed specimen: the particles within grip_length of its ends are fixed, the
      // top ones move up rigidly
      auto& X = sim_.mutable_system();
      const auto [zlo, zhi] = z_extent(X);
      const double g = grip_length(p);
      st_.grip_mid = 0.5 * (zlo + zhi);
      for (std::size_t i = 0; i < X.size(); ++i) {
        const double z = double(X.x[i].z());
        if (z - zlo < g || zhi - z < g) X.fix(Index(i));
        if (zhi - z < g) X.v[i] = V(0, 0, S(vplat));
      }
    } else if (jaws()) {
      // grip the jaws of the relaxed disc: fixed, the top one moves down rigidly
      auto& X = sim_.mutable_system();
      const auto m = jaw_members(X, sim_.bonds(), p);
      double zt = std::numeric_limits<double>::max(), zb = -zt;  // the lowest top-jaw and the highest bottom-jaw centre
      for (std::size_t i = 0; i < X.size(); ++i) {
        if (m[i] > 0) zt = std::min(zt, double(X.x[i].z()));
        if (m[i] < 0) zb = std::max(zb, double(X.x[i].z()));
      }
      st_.grip_mid = 0.5 * (zt + zb);
      for (std::size_t i = 0; i < X.size(); ++i) {
        if (m[i] == 0) continue;
        X.fix(Index(i));
        if (m[i] > 0) X.v[i] = V(0, 0, S(-vplat));
      }
    } else {
      W[top].velocity = V(0, 0, S(-vplat));
    }
    st_.t_load = sim_.time();
    st_.log0 = sim_.break_log().size();
    st_.log_seen = st_.log0;
    st_.compressive = 0;
    st_.peak = 0;
    st_.elastic_at_peak = 0;
    st_.ke_at_peak = 0;
    st_.drop_index = 0;
    res.samples.push_back(sample_now(0));
    if (cb.on_sample) cb.on_sample(res.samples.back());
    res.initial_stress = res.samples[0].stress;
    st_.step = 0;
    res.stopped_by = "max_steps";
    st_.phase = RockTestState::Phase::loading;
  }

  RockSample sample_now(std::size_t step) {
    const auto& W = sim_.walls();
    const std::size_t top = st_.top, bottom = st_.bottom;
    RockSample s;
    s.step = step;
    s.time = sim_.time() - st_.t_load;
    if (st_.kind == RockTestKind::tension || jaws()) {
      // tension: tensile stress positive, the specimen pulls the top grip down and the bottom
      // grip up; jaws: compressive force positive, the disc pushes the top jaw up
      const auto& X = sim_.system();
      const double sign = jaws() ? -1.0 : 1.0;
      double ft = 0, fb = 0;
      for (std::size_t i = 0; i < X.size(); ++i) {
        if (!(X.flags[i] & flag::fixed)) continue;
        if (double(X.x[i].z()) > st_.grip_mid) ft -= sign * double(X.f[i].z());
        else fb += sign * double(X.f[i].z());
      }
      s.strain = st_.res.platen_velocity * s.time / st_.H0;
      s.stress_top = ft * st_.stress_scale;
      s.stress_bottom = fb * st_.stress_scale;
    } else {
      s.strain = (st_.H0 - double(W[top].point.z() - W[bottom].point.z())) / st_.H0;
      s.stress_top = double(W[top].normal_force()) * st_.stress_scale;
      s.stress_bottom = double(W[bottom].normal_force()) * st_.stress_scale;
    }
    s.stress = 0.5 * (s.stress_top + s.stress_bottom);
    const auto& log = sim_.break_log();
    for (; st_.log_seen < log.size(); ++st_.log_seen)
      if (log[st_.log_seen].mode == BreakMode::compression) ++st_.compressive;
    s.broken = log.size() - st_.log0;
    s.compressive = st_.compressive;
    s.kinetic_energy = check_finite("loading");
    if (st_.kind == RockTestKind::triaxial) {
      double acc = 0;
      for (const auto& m : st_.servo.members) acc += ConfiningServo::stress(W, m);
      s.lateral_stress = acc / double(st_.servo.members.size());
    }
    return s;
  }

  void load_step(const RockCallbacks& cb) {
    const RockParams& p = p_;
    RockResult& res = st_.res;
    if (!st_.servo.members.empty()) st_.servo.update(sim_);
    step_and_recheck();
    const std::size_t step = ++st_.step;
    if (cb.on_step) cb.on_step(sim_, true);
    bool stop = false;
    if (step % p.sample_every == 0) {
      const RockSample s = sample_now(step);
      res.samples.push_back(s);
      if (cb.on_sample) cb.on_sample(s);
      const std::size_t k = res.samples.size() - 1;
      std::size_t& peak = st_.peak;
      std::size_t& drop_index = st_.drop_index;
      if (drop_index == 0 && s.stress > res.samples[peak].stress) {
        peak = k;
        const Energies en = sim_.energies();
        st_.elastic_at_peak = en.bond + en.contact + en.wall;
        st_.ke_at_peak = en.kinetic;
      }
      const RockSample& pk = res.samples[peak];
      // a failure peak: bonds have broken since it (the stress of an elastic specimen can
      // oscillate by more than drop_fraction after the relaxation, with the top platen backing
      // off the prestress, without anything failing), and beyond min_peak_strain or, before it,
      // with early_peak_break_fraction of the bonds broken since it
      const std::size_t since = s.broken - std::min(s.broken, pk.broken);
      const bool early_failure = double(since) >= p.early_peak_break_fraction * double(res.bonds);
      const bool real_peak = peak > 0 && (pk.strain >= p.min_peak_strain || early_failure) && since >= p.min_failure_breaks;
      if (drop_index == 0 && real_peak && s.stress < p.drop_fraction * pk.stress) drop_index = k;
      if (drop_index > 0 && s.strain >= res.samples[drop_index].strain + p.post_failure_strain_ratio * pk.strain) {
        res.stopped_by = "failure";
        stop = true;
      } else if (drop_index == 0 && real_peak && s.strain > pk.strain * (1 + p.max_post_peak_ratio) &&
                 s.strain > pk.strain + p.min_post_peak_strain) {
        res.stopped_by = "post_peak_plateau";
        stop = true;
      } else if (s.strain >= p.max_strain) {
        res.stopped_by = "max_strain";
        stop = true;
      }
    }
    if (stop || step >= p.max_steps) {
      res.loading_steps = step;
      st_.phase = RockTestState::Phase::finished;
    }
  }

  RockParams p_;
  RockTestState st_;
  std::chrono::steady_clock::time_point t_start_;
  RockSim sim_;
};

using RockTestRun = BasicRockTestRun<RockSim>;
using RockShearTestRun = BasicRockTestRun<RockShearSim>;

/// Runs one test on (a copy of) the specimen. Throws InvalidParameter for bad parameters and
/// Error if the run blows up (non-finite energy). The loop of RockTestRun, which see for a
/// test that can be checkpointed. With shear bonds or friction (RockParams::beyond_seed_contacts)
/// it runs RockShearTestRun; cb.on_step (typed for RockSim) must then be empty.
inline RockResult run_rock_test(const RockParams& p, RockTestKind kind, Specimen<double> sp,
                                const RockCallbacks& cb = {}) {
  if (p.beyond_seed_contacts()) {
    if (cb.on_step)
      throw InvalidParameter("run_rock_test: on_step takes a RockSim, but shear bonds or friction run a RockShearSim "
                             "(use RockShearTestRun with BasicRockCallbacks<RockShearSim>)");
    RockShearTestRun run(p, kind, std::move(sp));
    BasicRockCallbacks<RockShearSim> c2;
    c2.on_sample = cb.on_sample;
    while (!run.finished()) run.advance(c2);
    return run.finish();
  }
  RockTestRun run(p, kind, std::move(sp));
  while (!run.finished()) run.advance(cb);
  return run.finish();
}

/// Writes the description of a specimen (everything but its particles and bonds: those are in
/// the Simulator of a test) for a checkpoint; read_specimen_info reads it.
template <class W, class S>
void write_specimen_info(W& w, const Specimen<S>& sp) {
  w.put(sp.cluster); w.put(sp.clusters); w.put(sp.shape); w.put(sp.box_lo); w.put(sp.box_hi); w.put(sp.height);
  w.put(sp.width); w.put(sp.thickness); w.put(sp.area); w.put(sp.mean_radius); w.put(sp.bond_coordination);
  w.put(sp.mean_bond_stiffness); w.put(sp.mean_bond_overlap); w.put(sp.packing_particles); w.put(sp.packing_stop);
  w.put(sp.packing_steps); w.put(sp.deflation_rounds); w.put(sp.packing_wall_seconds);
  const PackingStats& s = sp.packing;
  w.put(s.solid_fraction); w.put(s.solid_fraction_net); w.put(s.interior_solid_fraction); w.put(s.mean_coordination);
  w.put(s.interior_mean_coordination); w.put(s.rattler_fraction); w.put(s.mean_coordination_non_rattlers); w.put(s.contacts);
  w.put(s.wall_contacts); w.put(s.interior_particles); w.put(s.mean_overlap); w.put(s.max_overlap); w.put(s.max_wall_overlap);
  w.put(s.wall_pressure); w.put(s.kinetic_energy); w.put(s.elastic_energy); w.put(s.radius_min); w.put(s.radius_max); w.put(s.radius_mean);
  w.put(sp.interior_bond_coordination); w.put(sp.interior_particles);  // appended 2026-12-13 (read only when present)
}
/// Reads what write_specimen_info wrote (the specimen's system and bonds stay as they are).
template <class R, class S>
void read_specimen_info(R& r, Specimen<S>& sp) {
  r.get(sp.cluster); r.get(sp.clusters); r.get(sp.shape); r.get(sp.box_lo); r.get(sp.box_hi); r.get(sp.height);
  r.get(sp.width); r.get(sp.thickness); r.get(sp.area); r.get(sp.mean_radius); r.get(sp.bond_coordination);
  r.get(sp.mean_bond_stiffness); r.get(sp.mean_bond_overlap); r.get(sp.packing_particles); r.get(sp.packing_stop);
  r.get(sp.packing_steps); r.get(sp.deflation_rounds); r.get(sp.packing_wall_seconds);
  PackingStats& s = sp.packing;
  r.get(s.solid_fraction); r.get(s.solid_fraction_net); r.get(s.interior_solid_fraction); r.get(s.mean_coordination);
  r.get(s.interior_mean_coordination); r.get(s.rattler_fraction); r.get(s.mean_coordination_non_rattlers); r.get(s.contacts);
  r.get(s.wall_contacts); r.get(s.interior_particles); r.get(s.mean_overlap); r.get(s.max_overlap); r.get(s.max_wall_overlap);
  r.get(s.wall_pressure); r.get(s.kinetic_energy); r.get(s.elastic_energy); r.get(s.radius_min); r.get(s.radius_max); r.get(s.radius_mean);
  if (r.remaining() > 0) {  // absent from checkpoints written before 2026-12-13: reported as 0
    r.get(sp.interior_bond_coordination);
    r.get(sp.interior_particles);
  }
  r.expect_end();
}

/// Adds the results of one test to a flat JSON summary, every key prefixed with `prefix`.
inline void add_result_to_summary(io::JsonSummary& js, const RockResult& r, const std::string& prefix) {
  js.set(prefix + "strain_at_peak", r.strain_at_peak);
  js.set(prefix + "initial_stress_pa", r.initial_stress);
  js.set(prefix + "broken_bonds", static_cast<long long>(r.broken_bonds));
  js.set(prefix + "compressive_breaks", static_cast<long long>(r.compressive_breaks));
  js.set(prefix + "compressive_failure_fraction", r.compressive_failure_fraction);
  js.set(prefix + "shear_breaks", static_cast<long long>(r.shear_breaks));
  js.set(prefix + "shear_failure_fraction", r.shear_failure_fraction);
  js.set(prefix + "broken_bonds_at_peak", static_cast<long long>(r.broken_at_peak));
  js.set(prefix + "broken_bonds_before_loading", static_cast<long long>(r.broken_before_loading));
  js.set(prefix + "compressive_breaks_before_loading", static_cast<long long>(r.compressive_before_loading));
  js.set(prefix + "bond_prestress_p01_pa", r.bond_stress_p01);
  js.set(prefix + "bond_prestress_p50_pa", r.bond_stress_p50);
  js.set(prefix + "bond_prestress_p99_pa", r.bond_stress_p99);
  js.set(prefix + "failed", r.failed);
  js.set(prefix + "class_ii", r.class_ii);
  js.set(prefix + "drop_strain", r.drop_strain);
  js.set(prefix + "residual_stress_pa", r.residual_stress);
  js.set(prefix + "post_drop_min_stress_pa", r.post_drop_min_stress);
  js.set(prefix + "final_strain", r.final_strain);
  js.set(prefix + "kinetic_to_elastic_at_peak", r.kinetic_to_elastic_at_peak);
  js.set(prefix + "inertial_number_at_peak", r.inertial_number_at_peak);
  js.set(prefix + "platen_velocity_m_per_s", r.platen_velocity);
  js.set(prefix + "height0_m", r.height0);
  js.set(prefix + "area0_m2", r.area0);
  js.set(prefix + "loading_steps", static_cast<long long>(r.loading_steps));
  js.set(prefix + "relax_steps", static_cast<long long>(r.relax_steps));
  js.set(prefix + "stopped_by", r.stopped_by);
  js.set(prefix + "wall_seconds", r.wall_seconds);
  js.set(prefix + "neighbor_rebuilds", static_cast<long long>(r.neighbor_rebuilds));
  js.set(prefix + "time_step_method", r.time_step_method);
  js.set(prefix + "stable_time_step_s", r.stable_time_step);
  js.set(prefix + "spectral_time_step_s", r.spectral_time_step);
  js.set(prefix + "final_time_step_s", r.final_time_step);
}

/// The headline keys of one test: ucs_pa, youngs_modulus_pa, tangent_modulus_pa (uniaxial);
/// peak_axial_stress_pa, confinement_pa, youngs_modulus_pa, lateral_stress_error (triaxial);
/// tensile_strength_pa, peak_force_n, disc_diameter_m, disc_thickness_m (Brazilian);
/// tensile_strength_pa, peak_force_n, youngs_modulus_pa (tension).
template <class S>
void add_headline_to_summary(io::JsonSummary& js, RockTestKind kind, const RockResult& r, const Specimen<S>& sp) {
  if (kind == RockTestKind::uniaxial) {
    js.set("ucs_pa", r.peak_stress);
    js.set("youngs_modulus_pa", r.youngs_modulus);
    js.set("tangent_modulus_pa", r.tangent_modulus);
  } else if (kind == RockTestKind::triaxial) {
    js.set("peak_axial_stress_pa", r.peak_stress);
    js.set("confinement_pa", r.confinement);
    js.set("youngs_modulus_pa", r.youngs_modulus);
    js.set("lateral_stress_error", r.lateral_stress_error);
  } else if (kind == RockTestKind::tension) {
    js.set("tensile_strength_pa", r.peak_stress);
    js.set("peak_force_n", r.peak_force);
    js.set("youngs_modulus_pa", r.youngs_modulus);
  } else {
    js.set("tensile_strength_pa", r.peak_stress);
    js.set("peak_force_n", r.peak_force);
    js.set("disc_diameter_m", sp.width);
    js.set("disc_thickness_m", sp.thickness);
  }
}

/// Adds the specimen and packing description to a flat JSON summary.
template <class S>
void add_specimen_to_summary(io::JsonSummary& js, const Specimen<S>& sp) {
  js.set("shape", to_string(sp.shape));
  js.set("specimen_width_m", sp.width);
  js.set("specimen_height_m", sp.height);
  js.set("specimen_area_m2", sp.area);
  js.set("mean_radius_m", sp.mean_radius);
  js.set("bond_coordination", sp.bond_coordination);
  js.set("interior_bond_coordination", sp.interior_bond_coordination);
  js.set("interior_particles", static_cast<long long>(sp.interior_particles));
  js.set("mean_bond_overlap", sp.mean_bond_overlap);
  js.set("mean_bond_stiffness_n_per_m", sp.mean_bond_stiffness);
  js.set("clusters", static_cast<long long>(sp.clusters));
  js.set("packing_particles", static_cast<long long>(sp.packing_particles));
  js.set("packing_stopped_by", bdem::to_string(sp.packing_stop));
  js.set("packing_steps", static_cast<long long>(sp.packing_steps));
  js.set("packing_solid_fraction", sp.packing.solid_fraction);
  js.set("packing_interior_solid_fraction", sp.packing.interior_solid_fraction);
  js.set("packing_mean_coordination", sp.packing.mean_coordination);
  js.set("packing_interior_mean_coordination", sp.packing.interior_mean_coordination);
  js.set("packing_mean_overlap", sp.packing.mean_overlap);
  js.set("packing_rattler_fraction", sp.packing.rattler_fraction);
  js.set("deflation_rounds", static_cast<long long>(sp.deflation_rounds));
  js.set("packing_wall_seconds", sp.packing_wall_seconds);
}

/// Adds the material and loading parameters to a flat JSON summary.
template <class S>
void add_params_to_summary(io::JsonSummary& js, const RockParams& p, const Specimen<S>& sp) {
  js.set("engine_has_bond_rest_length", stress_free_bonds_supported);
  js.set("param_bond_modulus_pa", p.bond_modulus);
  js.set("param_tensile_strength_pa", p.tensile_strength);
  js.set("param_compressive_strength_pa", p.compressive_strength);
  js.set("param_alpha", p.alpha);
  js.set("param_b", p.b);
  js.set("param_cluster_fraction", p.cluster_fraction);
  js.set("param_cluster_stiffness_factor", p.cluster_stiffness_factor);
  js.set("param_cluster_shells", static_cast<long long>(p.cluster_shells));
  js.set("param_max_cluster_size", static_cast<long long>(p.max_cluster_size));
  js.set("param_damping_ratio", p.damping_ratio);
  js.set("param_bond_shear_stiffness_ratio", p.bond_shear_stiffness_ratio);
  js.set("param_bond_cohesion_ratio", p.bond_cohesion_ratio);
  js.set("param_bond_friction", p.bond_friction);
  js.set("param_friction", p.friction);
  js.set("param_contact_tangential_stiffness_ratio", p.contact_tangential_stiffness_ratio);
  js.set("param_bond_gap", p.bond_gap);
  js.set("param_prestress_fraction", p.prestress_fraction);
  js.set("param_spatial_order", p.spatial_order);
  js.set("param_touching_planes", p.touching_planes);
  js.set("param_jaw_angle_deg", p.jaw_angle_deg);
  js.set("param_density_kg_per_m3", p.density);
  js.set("param_radius_min_m", p.radius_min);
  js.set("param_radius_max_m", p.radius_max);
  js.set("param_packing_overlap", p.packing_overlap);
  js.set("param_c_hat", p.c_hat);
  js.set("param_strain_rate_per_s", p.strain_rate);
  js.set("param_dt_fraction", p.dt_fraction);
  js.set("param_skin_fraction", p.skin_fraction);
  js.set("param_time_step_method", to_string(p.time_step_method));
  js.set("param_spectral_recheck_fraction", p.spectral_recheck_fraction);
  js.set("contact_stiffness_n_per_m", p.contact_stiffness > 0 ? p.contact_stiffness : sp.mean_bond_stiffness);
  js.set("platen_stiffness_n_per_m", p.platen_stiffness > 0 ? p.platen_stiffness : p.platen_stiffness_factor * sp.mean_bond_stiffness);
}

/// Mohr-Coulomb friction angle (degrees) from the slope q = d sigma_1 / d sigma_3 of the
/// envelope sigma_1 = C_0 + q sigma_3: phi = asin((q - 1) / (q + 1)). NaN for q <= 0.
inline double friction_angle_deg(double q) {
  if (!(q > 0) || !std::isfinite(q)) return std::numeric_limits<double>::quiet_NaN();
  return std::asin((q - 1) / (q + 1)) * 180.0 / std::numbers::pi;
}

}  // namespace bdem::scenes
