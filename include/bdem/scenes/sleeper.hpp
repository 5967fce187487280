#pragma once
// Scene: a sleeper pressed into a bed of breakable ballast stones at a constant speed (seed
// section 5.2, Figs. 9-10; model.md §10). docs/sleeper.md describes the method and the runs.
//
// The bed (the oedometer's generation, scenes/oedometer.hpp, with box_length_ratio = L / W):
// stones cut from the bonded granite are sedimented as rigid bodies into a box [0, L] x [0, W] x
// [0, H] of frictionless planes, compacted under a piston lid at compaction_stress and unloaded
// to unload_fraction x compaction_stress (0.001 x 0.25 MPa = 250 Pa here, about a tenth of the
// bed's weight per area; the oedometer: 0.02); h0 = the lid height then, "the initial height of the
// aggregate". The seed fills its box (0.495 x 0.33 x 0.33 m, 324 stones of about 1000
// particles) by inflating rigid stones instead (section 5.1 uses the sedimentation); generation
// = inflation (inflate_oedometer) grows the stones in the box until the wall stress rises, and
// then either the same compaction and unloading follow, or (the seed's procedure; the program's
// --compact-bed=false) the inflated bed goes to run_sleeper at once, with h0 = the top of the box
// it jammed in and the inflation's preload in its contacts.
//
// The bonded phase (run_sleeper), the bonded granular solid of the oedometer (StoneCrushConfig:
// the stones' bonds with ProgressiveFailure, unbonded pairs repulsive with the mean breakable
// bond stiffness k_c, gravity, no friction; beyond the seed, run_sleeper_friction /
// SleeperFrictionRun with bed.bonded_friction > 0: Coulomb friction between the unbonded and
// broken pairs, on spheres that do not spin, OedometerParams::bonded_friction):
//   1. Conversion and settling: the lid is taken away (the top surface of the bed is free, as
//      beside a sleeper in a track), the walls get wall_stiffness_factor x k_c (the seed: 0.01
//      in this test, to save time; 2 in its oedometer), and the bed settles under gravity with
//      the absolute damping settle_damping_rate until at rest (rest_checks consecutive checks
//      rest_check_every steps apart with the kinetic energy below settle_kinetic_ratio x M g h0)
//      or settle_time.
//   2. The sleeper: a solid axis-aligned box wall (PlaneWalls::add_solid_box) of length
//      sleeper_length_ratio x L along x, centred in x, spanning the full width W (its y extent
//      reaches past both side walls), sleeper_thickness_ratio x h0 high, placed with its bottom
//      face on the highest particle that lies within one radius of its footprint, 1e-6 mean
//      radii above it (no particle overlaps it at the start). It moves down at the constant speed strain_rate x h0 (strain
//      controlled; the seed: "slowly pressed into the ballast at a constant rate"); its
//      rotation is prevented by construction (prescribed motion). Damping loading_damping_rate
//      (default 0: only the bond and contact dashpots).
//   3. Stop at max_strain (the seed: 15 %), strain = sleeper displacement / h0.
// Stress = the sleeper's normal force / (sleeper length x W) (the seed: "calculated using the
// area of the sleeper"). Time step: as in the oedometer's bonded phase (dt_fraction of the
// stable step of stone.rock.time_step_method, taken once on the converted bed).
//
// Results (SleeperResult): the largest stress and its strain; the first peak (the seed's 4.7
// MPa at 0.6 %): on the stress smoothed by a running mean over peak_smooth_strain of strain
// (single particles hitting the sleeper make the raw stress jump), the running maximum at the
// first sample where the smoothed stress falls below (1 - peak_drop_fraction) x that maximum,
// counting only maxima of at least peak_min_fraction x the largest smoothed stress of the run
// (so the first touch of one particle is no peak); its smoothed stress and strain; the mean stress over the last
// final_window of strain (the seed: 6.5 MPa at 15 %); bonds broken in the settling and the
// loading, their compressive share, the share of the loading's breaks under the sleeper's
// footprint (|x - L/2| < half its length; the seed: breakage "most prominent in the area below
// the sleeper"), stones with every bond intact, fragments; the largest kinetic energy over the
// sleeper's work after 1 % strain (quasi-static check), the same for the kinetic energy of the
// stones' rigid-body motion alone (the rest is their vibration), and the largest sleeper overlap
// over the mean radius (the soft sleeper contact).
#include <bdem/scenes/oedometer.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace bdem::scenes {

/// Parameters of the sleeper test, SI units (see the header comment).
struct SleeperParams {
  /// the stones and the bed's generation (the oedometer's); box_length_ratio = L / W
  OedometerParams bed = [] {
    OedometerParams o;
    o.box_length_ratio = 0.495 / 0.33;  // the seed's box
    o.stones = 135;  // the oedometer's 90 stones per cube of side W (4.5 per side), in a 1.5 W x W box
    // the rigid bed is unloaded to 250 Pa (the oedometer: 5 kPa, twice the weight of this bed per
    // area) before the conversion: the lid goes away after it, and a frictionless bed whose
    // confinement is taken away rearranges (stones slide into the room the lid held them from);
    // it should do so as rigid stones, cheaply and damped, not in the bonded phase (docs/sleeper.md)
    o.unload_fraction = 0.001;
    return o;
  }();
  double sleeper_length_ratio = 0.2 / 0.495;  ///< sleeper length along x / L (the seed: 0.2 m of 0.495 m)
  double sleeper_thickness_ratio = 0.5;       ///< sleeper height / h0
  double wall_stiffness_factor = 0.01;        ///< box walls and sleeper: contact stiffness / k_c (the seed's sleeper test: 0.01)
  /// Beyond the seed: Coulomb coefficient at the sleeper's faces, [0, 10], or -1 (the default) for
  /// the bed's wall_friction (which the box walls and the floor take either way)
  double sleeper_friction = -1;
  double settle_time = 0.05;                  ///< s, longest settling after the conversion
  double settle_damping_rate = 500;           ///< 1/s
  double settle_kinetic_ratio = 1e-7;         ///< at rest: kinetic energy < this x M g h0
  double strain_rate = 0.5;                   ///< 1/s; sleeper speed = this x h0
  double max_strain = 0.15;                   ///< the seed: 15 %
  double loading_damping_rate = 0;            ///< 1/s
  double peak_drop_fraction = 0.25;           ///< first peak: the smoothed stress falls below (1 - this) x the running maximum
  double peak_smooth_strain = 0.002;          ///< first peak: running mean of the stress over this of strain
  double peak_min_fraction = 0.25;            ///< first peak: only maxima of at least this x the largest smoothed stress
  double final_window = 0.01;                 ///< the final stress is the mean over the last this of strain (at most the whole run)
  std::size_t sample_every = 50;              ///< steps between samples (CSV rows)
  std::size_t max_steps = 200'000'000;        ///< hard limit of bonded steps

  /// The Coulomb coefficient at the sleeper's faces (sleeper_friction, or the bed's wall_friction).
  [[nodiscard]] double sleeper_face_friction() const { return sleeper_friction >= 0 ? sleeper_friction : bed.wall_friction; }

  void validate() const {
    bed.validate();
    require_range("sleeper_length_ratio", sleeper_length_ratio, 0.0, 1.0, false, false);
    require_range("sleeper_thickness_ratio", sleeper_thickness_ratio, 1e-3, 10.0);
    require_range("wall_stiffness_factor", wall_stiffness_factor, 1e-6, 1e6);
    if (sleeper_friction != -1.0 && !(sleeper_friction >= 0.0 && sleeper_friction <= 10.0))
      throw_invalid("sleeper_friction", sleeper_friction, "-1 (the bed's wall_friction) or in [0, 10]");
    require_range("settle_time", settle_time, 0.0, 1e3, true, true, "s");
    require_range("settle_damping_rate", settle_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_positive("settle_kinetic_ratio", settle_kinetic_ratio);
    require_range("strain_rate", strain_rate, 0.0, 1e4, false, true, "1/s");
    require_range("max_strain", max_strain, 0.0, 0.9, false, true);
    require_range("loading_damping_rate", loading_damping_rate, 0.0, 1e9, true, true, "1/s");
    require_range("peak_drop_fraction", peak_drop_fraction, 0.0, 1.0, false, false);
    require_range("peak_smooth_strain", peak_smooth_strain, 0.0, 0.9, true, true);
    require_range("peak_min_fraction", peak_min_fraction, 0.0, 1.0, true, true);
    require_range("final_window", final_window, 0.0, 0.9, false, true);
    if (sample_every < 1) throw_invalid("sample_every", 0.0, ">= 1", "steps");
    if (max_steps < 1) throw_invalid("max_steps", 0.0, ">= 1", "steps");
  }
};

/// One sample of the loading.
struct SleeperSample {
  double time = 0;             ///< since the start of loading, s
  double displacement = 0;     ///< sleeper displacement, m
  double strain = 0;           ///< displacement / h0
  double stress = 0;           ///< sleeper normal force / (sleeper length x W), Pa
  double floor_stress = 0;     ///< floor normal force / (L W), Pa (includes the weight)
  std::size_t broken = 0;      ///< bonds broken since the start of loading
  std::size_t broken_total = 0;///< since the conversion
  double kinetic_energy = 0;   ///< J
  double rigid_kinetic_energy = 0;  ///< J, of the stones' rigid-body motion (detail::rigid_stone_kinetic_energy); the rest is their vibration and deformation
  double work = 0;             ///< work of the sleeper on the bed since the start of loading, J
  std::size_t touching = 0;    ///< particles touching the sleeper
  double max_overlap = 0;      ///< largest sleeper overlap / mean radius
  std::size_t step = 0;        ///< loading steps
};

/// Result of the bonded phase.
struct SleeperResult {
  double h0 = 0;                        ///< m, the bed's height (lid height after compaction)
  double top_after_settling = 0;        ///< m, top of the highest particle after the settling
  double sleeper_start = 0;             ///< m, height of the sleeper's bottom face at the start
  double sleeper_length = 0, sleeper_width = 0;  ///< m (the loaded area is their product)
  double sleeper_speed = 0;             ///< m/s
  double wall_stiffness = 0, contact_stiffness = 0;  ///< N/m
  std::size_t settle_steps = 0;
  bool settled = false;                 ///< the settling ended at rest (not at settle_time)
  std::size_t broken_in_settling = 0;
  double max_stress = 0, strain_at_max_stress = 0;  ///< Pa
  bool first_peak_found = false;
  double first_peak_stress = 0, first_peak_strain = 0;  ///< Pa
  double final_stress = 0;              ///< mean over the last final_window of strain, Pa
  std::size_t broken_loading = 0, broken_total = 0, compressive_total = 0, breakable_bonds = 0;
  double breaks_under_sleeper_fraction = 0;  ///< of the loading's breaks
  double footprint_fraction = 0;        ///< sleeper length / L: the share of the breaks under it if they were spread evenly in x
  std::size_t stones_intact = 0;
  double stones_intact_fraction = 0;
  std::size_t fragments = 0, fragments_over_10 = 0;
  double largest_fragment_fraction = 0;
  double kinetic_to_work_max = 0;       ///< largest kinetic energy / sleeper work after 1 % strain
  double rigid_kinetic_to_work_max = 0; ///< the same for the stones' rigid-body kinetic energy
  double max_sleeper_overlap = 0;       ///< largest sleeper overlap / mean radius
  std::size_t loading_steps = 0;
  double time_step = 0, critical_time_step = 0, stable_time_step = 0;
  std::string time_step_method;
  std::string stopped_by;
  std::vector<SleeperSample> samples;
  double settle_wall_seconds = 0, wall_seconds = 0;  ///< wall-clock s of the settling, and of the whole bonded phase
};

/// The bonded phase with friction between the stones (bed.bonded_friction > 0; see there).
using SleeperFrictionSim = BondedFrictionSim;

/// Hooks of the bonded phase (Sim: OedometerSim, or SleeperFrictionSim with friction).
template <class Sim>
struct BasicSleeperCallbacks {
  std::function<void(const SleeperSample&)> on_sample;
  std::function<void(const Sim&)> on_settled;  ///< after the settling, the sleeper in place
  std::function<void(const Sim&)> on_end;
  std::function<void(const Sim&, bool loading)> on_step;
};
using SleeperCallbacks = BasicSleeperCallbacks<OedometerSim>;
using SleeperFrictionCallbacks = BasicSleeperCallbacks<SleeperFrictionSim>;

namespace detail {

/// The stress of the samples smoothed by a running mean over `window` of strain (the samples
/// within [strain - window / 2, strain + window / 2]); window 0: the stress itself.
inline std::vector<double> smoothed_stress(const std::vector<SleeperSample>& s, double window) {
  std::vector<double> out(s.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    while (hi < s.size() && s[hi].strain <= s[k].strain + 0.5 * window) sum += s[hi++].stress;
    while (lo < hi && s[lo].strain < s[k].strain - 0.5 * window) sum -= s[lo++].stress;
    out[k] = hi > lo ? sum / double(hi - lo) : s[k].stress;
  }
  return out;
}

/// The kinetic energy of the stones' rigid-body motion: for every stone (the particles with
/// stone id k), 1/2 M |v_c|^2 + 1/2 L . I^-1 L with M, v_c its mass and centre-of-mass velocity,
/// L its angular momentum about the centre of mass and I the inertia tensor of its particles as
/// point masses (the bonded particles carry no rotation). The total kinetic energy minus this is
/// the energy of the stones' vibration and deformation (and of the relative motion of the pieces
/// of a broken stone). A stone whose inertia tensor is singular (fewer than three particles not
/// on a line) counts its translation only.
inline double rigid_stone_kinetic_energy(const System<double>& X, const std::vector<std::int32_t>& stone_of, std::size_t stones) {
  struct Acc {
    double m = 0;
    Eigen::Vector3d mx = Eigen::Vector3d::Zero(), mv = Eigen::Vector3d::Zero();
  };
  std::vector<Acc> acc(stones);
  for (std::size_t i = 0; i < X.size(); ++i) {
    const auto k = stone_of[i];
    if (k < 0 || std::size_t(k) >= stones) continue;
    const double m = double(X.mass[i]);
    acc[std::size_t(k)].m += m;
    acc[std::size_t(k)].mx += m * X.x[i].template cast<double>();
    acc[std::size_t(k)].mv += m * X.v[i].template cast<double>();
  }
  std::vector<Eigen::Matrix3d> inertia(stones, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> ang(stones, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < X.size(); ++i) {
    const auto k = stone_of[i];
    if (k < 0 || std::size_t(k) >= stones || !(acc[std::size_t(k)].m > 0)) continue;
    const Acc& c = acc[std::size_t(k)];
    const double m = double(X.mass[i]);
    const Eigen::Vector3d r = X.x[i].template cast<double>() - c.mx / c.m;
    const Eigen::Vector3d u = X.v[i].template cast<double>() - c.mv / c.m;
    inertia[std::size_t(k)] += m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    ang[std::size_t(k)] += m * r.cross(u);
  }
  double e = 0;
  for (std::size_t k = 0; k < stones; ++k) {
    if (!(acc[k].m > 0)) continue;
    e += 0.5 * acc[k].mv.squaredNorm() / acc[k].m;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(inertia[k]);
    const double scale = inertia[k].trace();
    if (scale > 0 && ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 1e-9 * scale) e += 0.5 * ang[k].dot(ldlt.solve(ang[k]));
  }
  return e;
}

/// The first peak of a (smoothed) stress curve (header comment): the index of the running
/// maximum at the first sample where the stress falls below (1 - drop) x that maximum, among
/// maxima of at least min_fraction x the largest stress; the sample count when there is none.
inline std::size_t first_peak(const std::vector<double>& s, double drop, double min_fraction) {
  double top = 0;
  for (double v : s) top = std::max(top, v);
  std::size_t best = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] > s[best]) best = k;
    if (s[best] > 0 && s[best] >= min_fraction * top && s[k] < (1 - drop) * s[best]) return best;
  }
  return s.size();
}

/// The walls of both sleeper tests: the open box [0, L] x [0, W] (no top) and the sleeper, a solid
/// box of half extent `half` parked 3 h0 above the floor, all at stiffness kw (N/m) and restitution e.
struct SleeperWalls {
  PlaneWalls<double> walls;
  std::size_t floor = 0, sleeper = 0;  ///< wall indices
};
inline SleeperWalls sleeper_walls(double L, double W, double h0, const Vec3<double>& half, double kw, double e) {
  using V = Vec3<double>;
  SleeperWalls w;
  const V ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  w.walls.add_plane("xmin", V::Zero(), ex, kw, e);
  w.walls.add_plane("xmax", V(L, 0, 0), -ex, kw, e);
  w.walls.add_plane("ymin", V::Zero(), ey, kw, e);
  w.walls.add_plane("ymax", V(0, W, 0), -ey, kw, e);
  w.floor = w.walls.add_plane("zmin", V::Zero(), ez, kw, e);
  w.sleeper = w.walls.add_solid_box("sleeper", V(0.5 * L, 0.5 * W, 3 * h0 + half.z()), half, -ez, kw, e);
  return w;
}

/// The top of the bed, and where both tests place the sleeper's bottom face: on the highest
/// particle within one radius of its footprint (length `length` centred in x in [0, L]), 1e-6
/// mean radii above it.
struct SleeperStart {
  double top = 0, bottom = 0;  ///< m
};
template <class Sys>
SleeperStart sleeper_start(const Sys& X, double L, double length, double mean_radius) {
  SleeperStart s;
  const double x0 = 0.5 * L - 0.5 * length, x1 = 0.5 * L + 0.5 * length;
  for (std::size_t i = 0; i < X.size(); ++i) {
    const double zi = double(X.x[i].z()), ri = double(X.radius[i]), xi = double(X.x[i].x());
    s.top = std::max(s.top, zi + ri);
    if (xi + ri > x0 && xi - ri < x1) s.bottom = std::max(s.bottom, zi + ri);
  }
  s.bottom += 1e-6 * mean_radius;  // clear of the highest particle also after the rounding of the box's centre
  return s;
}

/// The evaluation shared by the bonded and the rigid-stone test (header comment, "Results"):
/// largest stress, first peak, final stress, overlap and kinetic ratios from res.samples.
inline void evaluate_sleeper_samples(const SleeperParams& p, SleeperResult& res) {
  const auto& smp = res.samples;
  if (smp.empty()) throw Error("sleeper: no samples to evaluate");
  std::size_t kmax = 0;
  for (std::size_t k = 0; k < smp.size(); ++k)
    if (smp[k].stress > smp[kmax].stress) kmax = k;
  res.max_stress = smp[kmax].stress;
  res.strain_at_max_stress = smp[kmax].strain;
  const std::vector<double> smooth = smoothed_stress(smp, p.peak_smooth_strain);
  const std::size_t kp = first_peak(smooth, p.peak_drop_fraction, p.peak_min_fraction);
  res.first_peak_found = kp < smp.size();
  if (res.first_peak_found) {
    res.first_peak_stress = smooth[kp];
    res.first_peak_strain = smp[kp].strain;
  }
  const double from = smp.back().strain - p.final_window;
  double sum = 0;
  std::size_t n = 0;
  for (const auto& s : smp)
    if (s.strain >= from) {
      sum += s.stress;
      ++n;
    }
  res.final_stress = n ? sum / double(n) : 0.0;
  for (const auto& s : smp) {
    res.max_sleeper_overlap = std::max(res.max_sleeper_overlap, s.max_overlap);
    if (s.strain > 0.01 && s.work > 0) {
      res.kinetic_to_work_max = std::max(res.kinetic_to_work_max, s.kinetic_energy / s.work);
      res.rigid_kinetic_to_work_max = std::max(res.rigid_kinetic_to_work_max, s.rigid_kinetic_energy / s.work);
    }
  }
}

}  // namespace detail

/// Where the bonded phase (SleeperRun) stands between two steps: everything besides the
/// Simulator that the settling and loading loops need (phase, counters, the loading constants,
/// the sleeper's work so far, the result fields set so far and the samples). A checkpoint saves
/// it (write / read) next to the Simulator. A field added to the loops must be added to write
/// and read (and the sections version of examples/sleeper.cpp raised).
struct SleeperState {
  enum class Phase : std::uint8_t { settling = 0, loading = 1, finished = 2 };
  Phase phase = Phase::settling;
  std::size_t sleeper = 0, floor = 0;  ///< wall indices
  std::size_t settle_done = 0;         ///< settling steps done
  std::size_t max_settle = 0;          ///< longest settling, steps
  int quiet = 0;                       ///< consecutive rest checks passed
  std::size_t log0 = 0;                ///< break log size when the loading starts
  std::size_t step = 0;                ///< loading steps done
  double t0 = 0;                       ///< s, time when the loading starts
  double work = 0;                     ///< J, work of the sleeper so far
  double wall_before = 0;              ///< s of wall-clock time spent before the current process
  SleeperResult res;                   ///< what is known so far: set-up values, settling results, samples

  template <class W>
  static void put_sample(W& w, const SleeperSample& s) {
    w.put(s.time); w.put(s.displacement); w.put(s.strain); w.put(s.stress); w.put(s.floor_stress); w.put(s.broken);
    w.put(s.broken_total); w.put(s.kinetic_energy); w.put(s.rigid_kinetic_energy); w.put(s.work); w.put(s.touching); w.put(s.max_overlap);
    w.put(s.step);
  }
  template <class R>
  static void get_sample(R& r, SleeperSample& s) {
    r.get(s.time); r.get(s.displacement); r.get(s.strain); r.get(s.stress); r.get(s.floor_stress); r.get(s.broken);
    r.get(s.broken_total); r.get(s.kinetic_energy); r.get(s.rigid_kinetic_energy); r.get(s.work); r.get(s.touching); r.get(s.max_overlap);
    r.get(s.step);
  }
  template <class W>
  void write(W& w) const {
    w.put(phase); w.put(sleeper); w.put(floor); w.put(settle_done); w.put(max_settle); w.put(quiet); w.put(log0); w.put(step);
    w.put(t0); w.put(work); w.put(wall_before);
    w.put(res.h0); w.put(res.top_after_settling); w.put(res.sleeper_start); w.put(res.sleeper_length); w.put(res.sleeper_width);
    w.put(res.sleeper_speed); w.put(res.wall_stiffness); w.put(res.contact_stiffness); w.put(res.settle_steps); w.put(res.settled);
    w.put(res.broken_in_settling); w.put(res.breakable_bonds); w.put(res.time_step); w.put(res.critical_time_step);
    w.put(res.stable_time_step); w.put(res.time_step_method); w.put(res.stopped_by); w.put(res.settle_wall_seconds);
    w.put(static_cast<std::uint64_t>(res.samples.size()));
    for (const SleeperSample& s : res.samples) put_sample(w, s);
  }
  template <class R>
  void read(R& r) {
    r.get(phase); r.get(sleeper); r.get(floor); r.get(settle_done); r.get(max_settle); r.get(quiet); r.get(log0); r.get(step);
    r.get(t0); r.get(work); r.get(wall_before);
    res = SleeperResult{};
    r.get(res.h0); r.get(res.top_after_settling); r.get(res.sleeper_start); r.get(res.sleeper_length); r.get(res.sleeper_width);
    r.get(res.sleeper_speed); r.get(res.wall_stiffness); r.get(res.contact_stiffness); r.get(res.settle_steps); r.get(res.settled);
    r.get(res.broken_in_settling); r.get(res.breakable_bonds); r.get(res.time_step); r.get(res.critical_time_step);
    r.get(res.stable_time_step); r.get(res.time_step_method); r.get(res.stopped_by); r.get(res.settle_wall_seconds);
    res.samples.resize(static_cast<std::size_t>(r.template get<std::uint64_t>()));
    for (SleeperSample& s : res.samples) get_sample(r, s);
    r.expect_end();
    if (phase != Phase::settling && phase != Phase::loading && phase != Phase::finished)
      throw io::CheckpointError("sleeper state: unknown phase " + std::to_string(int(phase)));
    if (phase == Phase::loading && res.samples.empty()) throw io::CheckpointError("sleeper state: loading without a sample");
  }
};

/// The bonded phase on the bed `a` (header comment, steps 1-3), advanced one step at a time,
/// saved between two steps and continued:
///
///   SleeperRun run(p, a);                     // the bonded Simulator, the sleeper parked above the bed
///   while (!run.finished()) run.advance(cb);  // one step each (settling, then loading)
///   SleeperResult r = run.finish(cb);         // evaluation, then cb.on_end
///
/// run_sleeper is exactly this loop. To checkpoint, save run.sim() and run.state_for_checkpoint()
/// (SleeperState::write); SleeperRun(p, a, restored_sim, restored_state) continues it. The bed
/// `a` must outlive the run: the evaluation needs its stone count. SleeperRun is the frictionless
/// bonded phase (the seed), SleeperFrictionRun the one with p.bed.bonded_friction > 0.
template <class Sim>
class BasicSleeperRun {
 public:
  using sim_type = Sim;
  using callbacks = BasicSleeperCallbacks<Sim>;
  /// Whether this run's contacts have friction (SleeperFrictionSim).
  static constexpr bool frictional = Sim::tangential_contacts;

  /// Converts the bed `a` (h0 = a.lid) and parks the sleeper above it.
  BasicSleeperRun(const SleeperParams& p, const OedometerAssembly& a)
      : p_(p), a_(&a), t_start_(std::chrono::steady_clock::now()), sim_(setup()) {}

  /// Continues a run from a Simulator and a state saved between two steps (same parameters and bed).
  BasicSleeperRun(const SleeperParams& p, const OedometerAssembly& a, Sim sim, SleeperState state)
      : p_(p), a_(&a), st_(std::move(state)), t_start_(std::chrono::steady_clock::now()), sim_(std::move(sim)) {
    p_.validate();
    detail::check_bonded_friction<Sim>(p_.bed, "sleeper");
    if (sim_.system().size() != a.system.size())
      throw io::CheckpointError("sleeper: the saved Simulator has " + std::to_string(sim_.system().size()) + " particles, the bed " +
                                std::to_string(a.system.size()));
    if (st_.sleeper >= sim_.walls().size() || sim_.walls()[st_.sleeper].name != "sleeper" || st_.floor >= sim_.walls().size() ||
        sim_.walls()[st_.floor].name != "zmin")
      throw io::CheckpointError("sleeper: the saved Simulator's walls are not the sleeper test's");
  }

  [[nodiscard]] bool finished() const { return st_.phase == SleeperState::Phase::finished; }
  [[nodiscard]] const Sim& sim() const { return sim_; }
  [[nodiscard]] const SleeperState& state() const { return st_; }
  [[nodiscard]] const SleeperParams& params() const { return p_; }
  /// The state with wall_before including the time spent in this process (what a checkpoint saves).
  [[nodiscard]] SleeperState state_for_checkpoint() const {
    SleeperState s = st_;
    s.wall_before = wall_seconds();
    return s;
  }

  /// One step: a settling step, or (the first time after the settling: its results, the sleeper
  /// placed on the bed, cb.on_settled and the sample at the start of loading) a loading step with
  /// its sample and the stop tests. Does nothing once finished.
  void advance(const callbacks& cb = {}) {
    using Phase = SleeperState::Phase;
    if (st_.phase == Phase::finished) return;
    if (st_.phase == Phase::settling) {
      if (st_.settle_done < st_.max_settle && st_.quiet < p_.bed.rest_checks) {
        settle_step(cb);
        return;
      }
      begin_loading(cb);
    }
    load_step(cb);
  }

  /// The evaluation of a finished run (header comment, "Results"), then cb.on_end.
  SleeperResult finish(const callbacks& cb = {}) const {
    if (!finished()) throw Error("SleeperRun::finish: the run has not finished");
    SleeperResult res = st_.res;
    const OedometerAssembly& a = *a_;
    const double L = a.box_length();
    detail::evaluate_sleeper_samples(p_, res);
    const auto& log = sim_.break_log();
    res.broken_total = log.size();
    res.broken_loading = log.size() - st_.log0;
    res.footprint_fraction = p_.sleeper_length_ratio;
    std::size_t under = 0;
    std::vector<char> damaged(a.stone_volume.size(), 0);
    for (std::size_t k = 0; k < log.size(); ++k) {
      const auto& ev = log[k];
      if (ev.mode == BreakMode::compression) ++res.compressive_total;
      if (ev.group >= 0 && std::size_t(ev.group) < damaged.size()) damaged[std::size_t(ev.group)] = 1;
      if (k >= st_.log0 && std::abs(ev.position.x() - 0.5 * L) < 0.5 * res.sleeper_length) ++under;
    }
    res.breaks_under_sleeper_fraction = res.broken_loading ? double(under) / double(res.broken_loading) : 0.0;
    for (char d : damaged) res.stones_intact += d == 0;
    res.stones_intact_fraction = damaged.empty() ? 0.0 : double(res.stones_intact) / double(damaged.size());
    {
      const Fragments fr = fragments_of(sim_.system().size(), sim_.bonds());
      res.largest_fragment_fraction = fr.largest_fraction();
      res.fragments = fr.sizes.size();
      res.fragments_over_10 = fr.count_at_least(10);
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

  [[nodiscard]] double checked_kinetic_energy(const char* phase) const {
    const double ke = sim_.kinetic_energy();
    if (!std::isfinite(ke))
      throw Error(std::string("sleeper: the kinetic energy became non-finite while ") + phase + " at step " + std::to_string(sim_.steps()) +
                  " (time step too large?)");
    return ke;
  }

  /// The bonded bed in the open box, the sleeper parked above it; the time step; st_ and the set-up values of st_.res.
  Sim setup() {
    p_.validate();
    const OedometerAssembly& a = *a_;
    const RockParams& rp = p_.bed.stone.rock;
    SleeperResult& res = st_.res;
    const double L = a.box_length(), W = a.width, h0 = a.lid;
    if (!(h0 > 0)) throw InvalidParameter("run_sleeper: the bed has no lid height (not compacted?)");
    res.h0 = h0;
    const double e = restitution_from_damping_ratio(rp.damping_ratio);
    const double kc = a.mean_bond_stiffness, kw = p_.wall_stiffness_factor * kc;
    res.contact_stiffness = kc;
    res.wall_stiffness = kw;
    for (auto br : a.bonds.breakable) res.breakable_bonds += br != 0;
    res.sleeper_length = p_.sleeper_length_ratio * L;
    res.sleeper_width = W;
    detail::SleeperWalls sw = detail::sleeper_walls(L, W, h0, sleeper_half_extent(), kw, e);
    st_.floor = sw.floor;
    st_.sleeper = sw.sleeper;
    PlaneWalls<S> walls = detail::with_wall_friction(std::move(sw.walls), p_.bed);
    if (p_.sleeper_face_friction() != p_.bed.wall_friction)
      walls.set_friction(sw.sleeper, p_.sleeper_face_friction(), p_.bed.bonded_tangential_stiffness_ratio);
    typename StoneCrushConfig<S>::integrator integ{};
    integ.eta = S(p_.settle_damping_rate);
    Gravity<S> g;
    g.g = Vec3<S>(0, 0, -p_.bed.gravity);
    System<S> sys = a.system;
    for (auto& v : sys.v) v.setZero();
    Sim sim = detail::bonded_aggregate_sim_with<Sim>(std::move(sys), a, rp, detail::bonded_contact_law<Sim>(p_.bed, kc, e, "sleeper"),
                                                     std::move(walls), g, integ);
    double cap = std::numeric_limits<double>::infinity();
    if (p_.settle_damping_rate > 0) cap = std::min(cap, 0.1 / p_.settle_damping_rate);
    if (p_.loading_damping_rate > 0) cap = std::min(cap, 0.1 / p_.loading_damping_rate);
    res.time_step_method = to_string(rp.time_step_method);
    const detail::BondedTimeStep ts = detail::set_bonded_time_step(sim, rp, cap);
    res.critical_time_step = ts.critical;
    res.stable_time_step = ts.stable;
    res.time_step = ts.dt;
    st_.max_settle = std::size_t(std::ceil(p_.settle_time / ts.dt));
    st_.phase = SleeperState::Phase::settling;
    return sim;
  }

  /// Half the sleeper's extent: half its length, half the box width plus two largest radii (it
  /// reaches past both side walls), half its thickness.
  [[nodiscard]] Vec3<S> sleeper_half_extent() const {
    double r_max = 0;
    for (auto r : a_->system.radius) r_max = std::max(r_max, double(r));
    return Vec3<S>(0.5 * st_.res.sleeper_length, 0.5 * a_->width + 2 * r_max, 0.5 * p_.sleeper_thickness_ratio * a_->lid);
  }

  /// 1. One settling step with a free top surface (rest checked every rest_check_every steps).
  void settle_step(const callbacks& cb) {
    const std::size_t k = st_.settle_done;
    sim_.step();
    if (cb.on_step) cb.on_step(sim_, false);
    if (k % p_.bed.rest_check_every == p_.bed.rest_check_every - 1) {
      const double ref = p_.settle_kinetic_ratio * a_->total_mass * p_.bed.gravity * st_.res.h0;
      st_.quiet = checked_kinetic_energy("settling") < ref ? st_.quiet + 1 : 0;
    }
    ++st_.settle_done;
  }

  /// The end of the settling; 2. the sleeper on the highest particle within one radius of its
  /// footprint, set moving; the sample at the start of loading.
  void begin_loading(const callbacks& cb) {
    SleeperResult& res = st_.res;
    res.settle_steps = st_.settle_done;
    res.settled = st_.quiet >= p_.bed.rest_checks;
    (void)checked_kinetic_energy("settling");  // throws on a non-finite energy
    res.broken_in_settling = sim_.break_log().size();
    const OedometerAssembly& a = *a_;
    const double L = a.box_length(), W = a.width;
    const detail::SleeperStart start = detail::sleeper_start(sim_.system(), L, res.sleeper_length, a.mean_radius);
    res.top_after_settling = start.top;
    const double bottom = start.bottom;
    res.sleeper_start = bottom;
    res.sleeper_speed = p_.strain_rate * res.h0;
    auto& SW = sim_.walls();
    SW[st_.sleeper].point = Vec3<S>(0.5 * L, 0.5 * W, bottom + sleeper_half_extent().z());
    SW[st_.sleeper].start_point = SW[st_.sleeper].point;
    SW[st_.sleeper].velocity = Vec3<S>(0, 0, -res.sleeper_speed);
    sim_.integrator().eta = S(p_.loading_damping_rate);
    res.settle_wall_seconds = wall_seconds();
    if (cb.on_settled) cb.on_settled(sim_);
    st_.log0 = sim_.break_log().size();
    st_.t0 = sim_.time();
    st_.work = 0;
    st_.step = 0;
    res.stopped_by = "max_steps";
    st_.phase = SleeperState::Phase::loading;
    sample(cb);
  }

  /// 3. One loading step: the sleeper's work (the trapezoid of its force over the displacement),
  /// the sample every sample_every steps and at the end, the stop at max_strain or max_steps.
  void load_step(const callbacks& cb) {
    const auto& SW = sim_.walls();
    const double f_before = double(SW[st_.sleeper].normal_force());
    sim_.step();
    ++st_.step;
    st_.work += 0.5 * (f_before + double(SW[st_.sleeper].normal_force())) * st_.res.sleeper_speed * double(sim_.time_step());
    if (cb.on_step) cb.on_step(sim_, true);
    const double strain = -double(SW[st_.sleeper].displacement().z()) / st_.res.h0;
    const bool done = strain >= p_.max_strain;
    if (st_.step % p_.sample_every == 0 || done) sample(cb);
    if (done) st_.res.stopped_by = "max_strain";
    if (done || st_.step >= p_.max_steps) {
      st_.res.loading_steps = st_.step;
      st_.phase = SleeperState::Phase::finished;
    }
  }

  void sample(const callbacks& cb) {
    const auto& SW = sim_.walls();
    const auto& X = sim_.system();
    const double area = st_.res.sleeper_length * a_->width, floor_area = a_->box_length() * a_->width;
    SleeperSample s;
    s.time = sim_.time() - st_.t0;
    s.displacement = -double(SW[st_.sleeper].displacement().z());
    s.strain = s.displacement / st_.res.h0;
    s.stress = double(SW[st_.sleeper].normal_force()) / area;
    s.floor_stress = double(SW[st_.floor].normal_force()) / floor_area;
    s.broken_total = sim_.break_log().size();
    s.broken = s.broken_total - st_.log0;
    s.kinetic_energy = checked_kinetic_energy("loading");
    s.rigid_kinetic_energy = detail::rigid_stone_kinetic_energy(X, a_->stone_of, a_->stone_volume.size());
    s.work = st_.work;
    for (std::size_t i = 0; i < X.size(); ++i) {
      const double ov = double(SW.overlap(st_.sleeper, X.x[i], X.radius[i]));
      if (ov > 0) {
        ++s.touching;
        s.max_overlap = std::max(s.max_overlap, ov / a_->mean_radius);
      }
    }
    s.step = st_.step;
    st_.res.samples.push_back(s);
    if (cb.on_sample) cb.on_sample(s);
  }

  SleeperParams p_;
  const OedometerAssembly* a_;
  SleeperState st_;
  std::chrono::steady_clock::time_point t_start_;
  Sim sim_;
};
using SleeperRun = BasicSleeperRun<OedometerSim>;
using SleeperFrictionRun = BasicSleeperRun<SleeperFrictionSim>;

/// The bonded phase on the bed `a` (header comment, steps 1-3): the loop of SleeperRun.
inline SleeperResult run_sleeper(const SleeperParams& p, const OedometerAssembly& a, const SleeperCallbacks& cb = {}) {
  SleeperRun run(p, a);
  while (!run.finished()) run.advance(cb);
  return run.finish(cb);
}

/// The same with friction between the stones (p.bed.bonded_friction > 0): the loop of SleeperFrictionRun.
inline SleeperResult run_sleeper_friction(const SleeperParams& p, const OedometerAssembly& a, const SleeperFrictionCallbacks& cb = {}) {
  SleeperFrictionRun run(p, a);
  while (!run.finished()) run.advance(cb);
  return run.finish(cb);
}

}  // namespace bdem::scenes
