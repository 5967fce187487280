#pragma once
// Dense sphere packing by radius expansion in a fixed box (seed §2.1, Eq. 1).
//
// Spheres are placed at random without overlap (random sequential addition at small initial
// radii) inside the box [0, Lx] x [0, Ly] x [0, Lz] of frictionless planes and then inflated.
// Every particle grows at its own normalized rate
//
//   rdot_i / r_i = max(Rdot (1 - c_n,i / c_hat), 0)                                    (Eq. 1)
//
// where c_n,i is the number of particles touching particle i (overlap > 0), Rdot the maximal
// normalized growth rate (1/s) and c_hat the "desired" coordination number. A particle with
// c_n,i >= c_hat stops growing; less connected ones (rattlers, loose regions) keep growing
// until they are held as well. Per time step dt the radius becomes
//
//   r_i <- r_i (1 + dt max(Rdot (1 - c_n,i / c_hat), 0)).
//
// Wall contacts do not count in c_n (by default; see RadiusExpansionParams::count_wall_contacts):
// the packing is meant to be bonded and carved (a UCS prism, a stone), and only particle-particle
// contacts become bonds, so the coordination that Eq. 1 controls is the particle-particle one.
//
// Order independence: in each step c_n is first computed for all particles (each particle
// counts its own contacts from the current neighbor list, one thread per particle), and only
// then are all radii updated. The result therefore depends neither on the particle order nor
// on the thread count (it is identical bit for bit at 1, 2, ... threads).
//
// Dynamics during the packing: linear spring-dashpot contacts, the box walls, no gravity, and
// absolute damping -eta m v (AbsoluteDamping<VelocityVerlet>) to drain the kinetic energy the
// growth injects. The critical time step grows with the particles (dt_c ~ sqrt(m / k) ~ r^1.5),
// so dt = time_step_fraction x critical_time_step() is re-evaluated every time_step_interval
// steps (capped at 0.1 / eta). Radii only grow, so an older dt stays below the stable limit;
// the contact count of the time-step guard (Simulator::set_max_contacts, 12 by default) is
// raised to the largest c_n seen + 2 at each re-evaluation, for packings squeezed past 12.
//
// The growth stops at the first of:
//   * the solid fraction sum_i (4/3) pi r_i^3 / (Lx Ly Lz) reaches target_solid_fraction,
//   * the mean overlap over contacts, delta / min(r_i, r_j), reaches max_mean_overlap,
//   * no particle grows any more (every c_n,i >= c_hat),
//   * max_steps growth steps were taken,
// and an optional relaxation without growth (relax_steps, damping still on) follows.
//
// Measured behaviour (4000 spheres, r0 in [0.9, 1.5] mm, k = 4.8e8 N/m, eta = 2e5 1/s, start at
// solid fraction 0.22): below the jamming point the particles barely touch (mean overlap
// < 0.05 %); near it the overlap rises quickly. At 1 % mean overlap the box holds 0.605-0.618
// (interior 0.640-0.649) with interior coordination 6.1-6.5, above the isostatic 6, and the
// walls carry ~0.8 GPa. Slower growth (smaller Rdot) and a smaller c_hat give a denser, better
// connected packing at the same overlap; the cost is steps (~ln(phi_end / phi_0) / (3 Rdot dt)).
// A relaxation at fixed radii afterwards lowers the overlap (to 0.2-0.7 %) at almost unchanged
// coordination. Frictionless spheres hold coordination above 6 only under compression, so the
// interior coordination and the stored stress rise together.
//
// About the solid fraction: with overlaps the sum of sphere volumes counts every lens of two
// overlapping spheres twice and includes the caps that poke through the walls, so it
// overestimates the volume actually occupied. PackingStats reports both the plain sum (used by
// the stop criterion, the usual DEM convention) and a net value with lenses and wall caps
// removed. Wall effects: the first layer of spheres at a flat wall is looser than the bulk, so
// the box-wide value is lower than the bulk value; interior_solid_fraction estimates the bulk.
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>
#include <bdem/force/body_force.hpp>
#include <bdem/integrator/velocity_verlet.hpp>
#include <bdem/simulator/config.hpp>
#include <bdem/simulator/simulator.hpp>
#include <bdem/wall/plane_walls.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace bdem {

// ---------------------------------------------------------------------------------------------
// Eq. 1
// ---------------------------------------------------------------------------------------------

/// Normalized growth rate rdot / r of Eq. 1, in 1/s: max(Rdot (1 - contacts / c_hat), 0).
/// Zero for contacts >= c_hat.
/// @param contacts  current number of contacts c_n of the particle
/// @param growth_rate  maximal normalized growth rate Rdot, 1/s
/// @param c_hat  desired coordination number (> 0)
inline double normalized_growth_rate(double contacts, double growth_rate, double c_hat) {
  const double g = growth_rate * (1.0 - contacts / c_hat);
  return g > 0.0 ? g : 0.0;
}

/// Radius after one step of dt (s): r (1 + dt max(Rdot (1 - contacts / c_hat), 0)), in m.
inline double grown_radius(double r, double contacts, double growth_rate, double c_hat, double dt) {
  return r * (1.0 + dt * normalized_growth_rate(contacts, growth_rate, c_hat));
}

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Parameters of the radius-expansion packing. SI units throughout. The defaults give about a
/// thousand granite-like spheres (model.md §4: rho = 2650 kg/m^3, k = 4.8e8 N/m, k_wall = 2 k)
/// that end near r = 1.2-2.1 mm, stopped by the 1 % mean-overlap limit at a box solid fraction
/// of ~0.59 (interior ~0.65), after ~37000 steps (~3.5 s of one core).
struct RadiusExpansionParams {
  // ---- domain and particles ----
  double box_x = 0.032;               ///< box edge Lx, m (box is [0, Lx] x [0, Ly] x [0, Lz])
  double box_y = 0.032;               ///< box edge Ly, m
  double box_z = 0.032;               ///< box edge Lz, m
  std::size_t particles = 1000;       ///< number of spheres
  double radius_min = 0.9e-3;         ///< smallest initial radius, m (radii uniform in [min, max])
  double radius_max = 1.5e-3;         ///< largest initial radius, m. The size ratio max/min is
                                      ///< only approximately kept: Eq. 1 is a relative rate that
                                      ///< depends on coordination alone, so all particles scale
                                      ///< alike until they touch; particles with few contacts
                                      ///< (near walls, rattlers) grow a little more later.

  // ---- growth law (Eq. 1) ----
  double growth_rate = 500;           ///< Rdot, maximal normalized growth rate, 1/s (with the
                                      ///< defaults Rdot dt ~ 1.4e-5 per step)
  double c_hat = 10;                  ///< desired coordination number (model.md §3.3: ~10, 8-12)
  bool count_wall_contacts = false;   ///< whether wall contacts count in c_n (default: no, only
                                      ///< particle-particle contacts become bonds)

  // ---- material and dynamics during packing ----
  double density = 2650;              ///< kg/m^3
  double stiffness = 4.8e8;           ///< particle-particle normal spring k, N/m
  double restitution = 0.5;           ///< particle-particle and wall restitution, in (0, 1]
  double wall_stiffness = 9.6e8;      ///< wall normal spring, N/m (seed oedometer: 2 x k)
  double damping_rate = 2e5;          ///< absolute damping eta, 1/s (force -eta m v), >= 0. It
                                      ///< damps a mode of angular frequency w with ratio
                                      ///< eta / (2 w): here ~0.1 for the slow collective modes
                                      ///< (~1e6 rad/s). Much more resists the rearrangements
                                      ///< (measured: eta = 1e6 gave 1.65 % mean overlap where
                                      ///< 2e5 gave 1.4 %). dt is capped at 0.1 / eta.
  double time_step_fraction = 0.5;    ///< dt / critical_time_step(), in (0, 1]
  std::size_t time_step_interval = 500;  ///< steps between re-evaluations of dt (>= 1)
  double skin = 0.2;                  ///< Verlet skin, as a fraction of the largest initial
                                      ///< diameter 2 radius_max

  // ---- stop criteria (the first one reached ends the growth) ----
  double target_solid_fraction = 0.64;  ///< sum of sphere volumes / box volume, in (0, 1]. 0.64
                                      ///< is random close packing of frictionless spheres in the
                                      ///< bulk; a box of walls stays below it (looser wall layer),
                                      ///< so with the defaults the overlap limit ends the growth
  double max_mean_overlap = 0.01;     ///< mean over contacts of delta / min(r_i, r_j), in (0, 1].
                                      ///< Overlap is stored stress: with k = 4.8e8 N/m and
                                      ///< r ~ 2 mm, 1 % pushes ~0.8 GPa on the walls
  std::size_t max_steps = 2'000'000;  ///< growth steps (>= 1)

  // ---- afterwards ----
  std::size_t relax_steps = 0;        ///< steps without growth (damping on) after the growth
  double interior_margin = 2.0;       ///< interior region for the bulk estimates: the box shrunk
                                      ///< by this many final mean diameters on every side (>= 0)
  std::size_t observe_every = 1000;   ///< steps between observer calls (>= 1)

  /// Mean particle volume of the initial radius distribution, m^3.
  [[nodiscard]] double mean_initial_volume() const {
    const double a = radius_min, b = radius_max;
    // mean of r^3 for r uniform in [a, b]
    const double r3 = b > a ? (b * b * b * b - a * a * a * a) / (4 * (b - a)) : a * a * a;
    return 4.0 / 3.0 * std::numbers::pi * r3;
  }

  /// Expected initial solid fraction N <4/3 pi r^3> / (Lx Ly Lz) of the random start.
  [[nodiscard]] double initial_solid_fraction() const {
    return double(particles) * mean_initial_volume() / (box_x * box_y * box_z);
  }

  /// The same, relative to the region where centres may go (the box shrunk by the mean radius on
  /// every side): what random sequential addition actually has to fill.
  [[nodiscard]] double initial_insertion_fraction() const {
    const double rm = 0.5 * (radius_min + radius_max);
    const double v = std::max(0.0, box_x - 2 * rm) * std::max(0.0, box_y - 2 * rm) * std::max(0.0, box_z - 2 * rm);
    return v > 0 ? double(particles) * mean_initial_volume() / v : std::numeric_limits<double>::infinity();
  }

  /// Largest initial_insertion_fraction() accepted: random sequential addition of spheres jams
  /// near 0.38 and gets slow well before.
  static constexpr double max_initial_insertion_fraction = 0.33;

  /// Throws InvalidParameter naming the first offending parameter.
  void validate() const {
    require_positive("box_x", box_x, "m");
    require_positive("box_y", box_y, "m");
    require_positive("box_z", box_z, "m");
    if (particles < 1) throw_invalid("particles", double(particles), ">= 1");
    require_positive("radius_min", radius_min, "m");
    require_positive("radius_max", radius_max, "m");
    if (radius_max < radius_min) throw_invalid("radius_max", radius_max, ">= radius_min", "m");
    const char* names[] = {"box_x", "box_y", "box_z"};
    const double edges[] = {box_x, box_y, box_z};
    for (int d = 0; d < 3; ++d)
      if (!(edges[d] > 2 * radius_max)) {
        std::ostringstream os;
        os.precision(6);
        os << "> 2 radius_max = " << 2 * radius_max << " m (the box must hold the largest particle)";
        throw_invalid(names[d], edges[d], os.str(), "m");
      }
    require_positive("growth_rate", growth_rate, "1/s");
    require_positive("c_hat", c_hat);
    require_positive("density", density, "kg/m^3");
    require_positive("stiffness", stiffness, "N/m");
    require_range("restitution", restitution, 0.0, 1.0, false, true);
    require_positive("wall_stiffness", wall_stiffness, "N/m");
    require_range("damping_rate", damping_rate, 0.0, 1e300, true, true, "1/s");
    require_range("time_step_fraction", time_step_fraction, 0.0, 1.0, false, true);
    if (time_step_interval < 1) throw_invalid("time_step_interval", 0.0, ">= 1", "steps");
    require_positive("skin", skin);
    require_range("target_solid_fraction", target_solid_fraction, 0.0, 1.0, false, true);
    require_range("max_mean_overlap", max_mean_overlap, 0.0, 1.0, false, true);
    if (max_steps < 1) throw_invalid("max_steps", 0.0, ">= 1", "steps");
    require_range("interior_margin", interior_margin, 0.0, 1e6);
    if (observe_every < 1) throw_invalid("observe_every", 0.0, ">= 1", "steps");
    const double phi0 = initial_solid_fraction();
    if (!(initial_insertion_fraction() <= max_initial_insertion_fraction)) {
      std::ostringstream os;
      os.precision(4);
      os << "<= " << max_initial_insertion_fraction
         << " (N <4/3 pi r^3> / volume open to centres, the box shrunk by the mean radius; random "
            "sequential addition jams near 0.38): enlarge the box or use fewer or smaller initial particles";
      throw_invalid("initial_solid_fraction", initial_insertion_fraction(), os.str());
    }
    if (!(target_solid_fraction > phi0)) {
      std::ostringstream os;
      os.precision(6);
      os << "> the initial solid fraction " << phi0;
      throw_invalid("target_solid_fraction", target_solid_fraction, os.str());
    }
  }
};

// ---------------------------------------------------------------------------------------------
// Results
// ---------------------------------------------------------------------------------------------

/// Which criterion ended the growth.
enum class PackingStop {
  solid_fraction,  ///< target_solid_fraction reached
  mean_overlap,    ///< max_mean_overlap reached
  growth_ceased,   ///< every particle had c_n >= c_hat
  max_steps,       ///< max_steps growth steps taken
};

inline const char* to_string(PackingStop s) {
  switch (s) {
    case PackingStop::solid_fraction: return "solid_fraction";
    case PackingStop::mean_overlap: return "mean_overlap";
    case PackingStop::growth_ceased: return "growth_ceased";
    case PackingStop::max_steps: return "max_steps";
  }
  return "?";
}

/// Measurements of a packing in a box.
struct PackingStats {
  double solid_fraction = 0;           ///< sum of sphere volumes / box volume
  double solid_fraction_net = 0;       ///< same, minus pair lenses and wall caps outside the box
  double interior_solid_fraction = 0;  ///< volume of the spheres' parts inside the interior
                                       ///< region / its volume (0 if the region is empty)
  double mean_coordination = 0;        ///< particle-particle contacts per particle
  double interior_mean_coordination = 0;  ///< same, for particles with centres in the interior
  double rattler_fraction = 0;         ///< fraction of particles with fewer than 4 contacts,
                                       ///< particles and walls together (rattlers, not held)
  double mean_coordination_non_rattlers = 0;  ///< particle-particle contacts per non-rattler
  std::size_t contacts = 0;            ///< touching particle pairs
  std::size_t wall_contacts = 0;       ///< touching particle-wall pairs
  std::size_t interior_particles = 0;  ///< particles with centres in the interior region
  double mean_overlap = 0;             ///< mean over contacts of delta / min(r_i, r_j)
  double max_overlap = 0;              ///< max over contacts of delta / min(r_i, r_j)
  double max_wall_overlap = 0;         ///< max over wall contacts of delta / r_i
  double wall_pressure = 0;            ///< mean over the walls of the normal force the particles
                                       ///< exerted in the last step / wall area, Pa (axis-aligned
                                       ///< walls of the box only)
  double kinetic_energy = 0;           ///< J
  double elastic_energy = 0;           ///< stored in particle and wall contacts, J
  double radius_min = 0, radius_max = 0, radius_mean = 0;  ///< m
};

/// Progress report handed to the observer.
struct RadiusExpansionProgress {
  bool growing = true;           ///< false during the relaxation phase
  std::size_t step = 0;          ///< steps taken so far (growth + relaxation)
  double time = 0;               ///< simulated time, s
  double time_step = 0;          ///< current dt, s
  double solid_fraction = 0;     ///< sum of sphere volumes / box volume
  double mean_coordination = 0;  ///< particle-particle contacts per particle
  double mean_overlap = 0;       ///< mean over contacts of delta / min(r_i, r_j)
  double max_overlap = 0;        ///< max over contacts of delta / min(r_i, r_j)
  double kinetic_energy = 0;     ///< J
};

template <class S>
using RadiusExpansionObserver = std::function<void(const RadiusExpansionProgress&, const System<S>&)>;

template <class S>
struct RadiusExpansionResult {
  System<S> system;               ///< final particles (velocities as at the end)
  Vec3<S> box_lo, box_hi;         ///< the box, m
  PlaneWalls<S> walls;            ///< its six planes (names xmin ... zmax)
  PackingStop stopped_by = PackingStop::max_steps;  ///< criterion that ended the growth
  std::size_t growth_steps = 0;   ///< steps with growth
  std::size_t relax_steps = 0;    ///< steps of the relaxation phase
  double time = 0;                ///< simulated time, s
  double final_time_step = 0;     ///< dt at the end, s
  double initial_solid_fraction = 0;  ///< of the random start
  PackingStats at_stop;           ///< when the growth stopped
  PackingStats at_end;            ///< after the relaxation (a copy of at_stop if relax_steps == 0)
};

/// The Simulator configuration of the packing: Verlet lists, linear spring-dashpot, box of
/// planes, no gravity, absolute damping around velocity Verlet.
template <class S>
struct RadiusExpansionConfig : DefaultConfig<S> {
  using integrator = AbsoluteDamping<VelocityVerlet<S>>;
  using body_force = NoBodyForce<S>;
  /// the force phase records every particle's contacts for the growth law (Simulator::contact_count)
  static constexpr bool contact_counts = true;
};

// ---------------------------------------------------------------------------------------------
// Implementation details
// ---------------------------------------------------------------------------------------------
namespace detail {

/// Random sequential addition of n spheres with radii uniform in [rmin, rmax] inside the box
/// [0, L] (no overlap with each other or with the walls). Throws Error when a particle cannot
/// be placed after many attempts.
template <class S>
System<S> random_sequential_addition(const RadiusExpansionParams& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double L[3] = {p.box_x, p.box_y, p.box_z};
  // Grid of cells at least one largest diameter wide: touching pairs lie in adjacent cells.
  const double h = 2 * p.radius_max;
  int nc[3];
  double w[3];
  for (int d = 0; d < 3; ++d) {
    nc[d] = std::max(1, std::min(1 << 20, int(std::floor(L[d] / h))));
    w[d] = L[d] / nc[d];
  }
  // Cells are capped near 8 n so that a huge box with few particles stays cheap.
  while (double(nc[0]) * nc[1] * nc[2] > 8.0 * double(p.particles) + 64) {
    for (int d = 0; d < 3; ++d) {
      nc[d] = std::max(1, nc[d] / 2);
      w[d] = L[d] / nc[d];
    }
  }
  const std::size_t ncells = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
  std::vector<std::vector<Index>> cells(ncells);
  auto cell_of = [&](const Vec3<double>& x, int c[3]) {
    for (int d = 0; d < 3; ++d) c[d] = std::clamp(int(x[d] / w[d]), 0, nc[d] - 1);
  };
  System<S> s;
  s.reserve(p.particles);
  const std::size_t max_attempts = 1000000;
  for (std::size_t k = 0; k < p.particles; ++k) {
    const double r = p.radius_min + (p.radius_max - p.radius_min) * u01(rng);
    bool placed = false;
    for (std::size_t attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      Vec3<double> x;
      for (int d = 0; d < 3; ++d) x[d] = r + (L[d] - 2 * r) * u01(rng);
      int c[3];
      cell_of(x, c);
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
            if (cx < 0 || cy < 0 || cz < 0 || cx >= nc[0] || cy >= nc[1] || cz >= nc[2]) continue;
            for (Index j : cells[(std::size_t(cz) * nc[1] + cy) * nc[0] + cx]) {
              const double rs = r + double(s.radius[j]);
              if ((x - s.x[j].template cast<double>()).squaredNorm() < rs * rs) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      const Index i = s.add(x.cast<S>(), S(r), S(p.density));
      cells[(std::size_t(c[2]) * nc[1] + c[1]) * nc[0] + c[0]].push_back(i);
      placed = true;
    }
    if (!placed) {
      std::ostringstream os;
      os << "radius_expansion: random sequential addition could not place particle " << k + 1 << " of "
         << p.particles << " after " << max_attempts << " attempts (initial solid fraction "
         << p.initial_solid_fraction() << "); enlarge the box or use smaller initial radii";
      throw Error(os.str());
    }
  }
  return s;
}

/// Per-particle contact counts and overlap sums of the current state.
struct ContactCounts {
  std::vector<int> particle;      ///< particle-particle contacts c_n of each particle
  std::vector<int> wall;          ///< wall contacts of each particle
  std::vector<double> overlap;    ///< sum over its contacts of delta / min(r_i, r_j)
  std::vector<double> max_overlap;///< max over its contacts of delta / min(r_i, r_j)
};

/// Counts contacts of every particle from the simulator's neighbor list (which must be current:
/// call right after a step or compute_forces, before radii change). One thread per particle,
/// fixed order: independent of the thread count. A simulator that recorded the counts in its
/// last force computation (Config::contact_counts, RadiusExpansionConfig) gives its particle
/// counts, the same numbers (`fused` = false walks the lists anyway: tests compare the two).
template <class Sim>
void count_contacts(const Sim& sim, ContactCounts& cc, bool fused = true) {
  using S = typename Sim::scalar;
  const auto& sys = sim.system();
  const std::size_t n = sys.size();
  bool recorded = false;
  if constexpr (requires { sim.contact_counts_current(); }) recorded = fused && sim.contact_counts_current();
  bool recorded_walls = recorded;  // the recorded wall counts see the walls in reach: all of them for planes
  if constexpr (Sim::has_walls)
    for (const auto& pl : sim.walls()) {
      if constexpr (requires { pl.solid_box; }) recorded_walls = recorded_walls && !pl.solid_box;
      else recorded_walls = false;
    }
  cc.particle.assign(n, 0);
  cc.wall.assign(n, 0);
  cc.overlap.assign(n, 0.0);
  cc.max_overlap.assign(n, 0.0);
  // copying recorded counts is a streaming loop: a parallel region (a thread wake-up per call,
  // every step of a packing) only pays from parallel_min_light particles on
  const std::ptrdiff_t min_items = recorded_walls ? bdem::parallel_min_light : bdem::parallel_min_heavy;
  bdem::parallel_for(static_cast<std::ptrdiff_t>(n), min_items, [&](std::ptrdiff_t ii) {
    const auto i = static_cast<Index>(ii);
    const S ri = sys.radius[i];
    int c = 0;
    double ov = 0, mx = 0;
    if constexpr (requires { sim.contact_counts_current(); }) {
      if (recorded && !(sys.flags[i] & flag::removed)) {
        c = sim.contact_count()[i];
        ov = sim.contact_overlap_sum()[i];
        mx = sim.contact_overlap_max()[i];
      }
    }
    if (!recorded || (sys.flags[i] & flag::removed))  // (the force phase skips removed particles)
      sim.for_each_contact(i, [&](Index j, S delta, const Vec3<S>&) {
        ++c;
        const double q = double(delta) / double(std::min(ri, sys.radius[j]));
        ov += q;
        mx = std::max(mx, q);
      });
    int cw = 0;
    if constexpr (Sim::has_walls) {
      if (recorded_walls && !(sys.flags[i] & flag::removed)) {
        cw = sim.contact_wall_count()[i];
      } else {
        for (const auto& pl : sim.walls())
          if (ri - pl.normal.dot(sys.x[i] - pl.point) > S(0)) ++cw;
      }
    }
    cc.particle[i] = c;
    cc.wall[i] = cw;
    cc.overlap[i] = ov;
    cc.max_overlap[i] = mx;
  });
}

/// Box-wide quantities the growth loop checks every step.
struct QuickStats {
  double solid_fraction = 0, mean_coordination = 0, mean_overlap = 0, max_overlap = 0;
  int max_contacts = 0;
};

/// Serial on purpose: a few flops per particle, cheaper than a parallel region at the sizes of
/// a packing run, and trivially independent of the thread count.
template <class Sys>
QuickStats quick_stats(const Sys& s, const ContactCounts& cc, double box_volume) {
  const std::size_t n = s.size();
  QuickStats q;
  double vol = 0, ordered = 0, ov = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vol += sphere_volume(double(s.radius[i]));
    ordered += double(cc.particle[i]);
    ov += cc.overlap[i];
    q.max_overlap = std::max(q.max_overlap, cc.max_overlap[i]);
    q.max_contacts = std::max(q.max_contacts, cc.particle[i]);
  }
  q.solid_fraction = vol / box_volume;
  q.mean_coordination = n ? ordered / double(n) : 0.0;
  q.mean_overlap = ordered > 0 ? ov / ordered : 0.0;  // each pair is seen twice, with the same value
  return q;
}

/// Volume of the lens common to two spheres of radii a, b (m) at centre distance d (m), m^3.
inline double lens_volume(double a, double b, double d) {
  if (d >= a + b) return 0.0;
  const double small = std::min(a, b);
  if (d <= std::abs(a - b)) return 4.0 / 3.0 * std::numbers::pi * small * small * small;
  const double h = a + b - d;
  return std::numbers::pi * h * h * (d * d + 2 * d * (a + b) - 3 * (a - b) * (a - b)) / (12 * d);
}

/// Volume of the part of the sphere (centre c, radius r, m) inside the axis-aligned box
/// [lo, hi] (m), in m^3. Exact for a sphere wholly inside or outside; otherwise by a midpoint
/// rule on z = c_z + r sin(theta) and x = c_x + rho sin(psi) (the substitutions remove the
/// square-root end singularities), with the y extent exact: relative error ~1e-4 of the sphere.
inline double sphere_box_volume(const double c[3], double r, const double lo[3], const double hi[3]) {
  bool inside = true;
  for (int d = 0; d < 3; ++d) {
    if (c[d] + r <= lo[d] || c[d] - r >= hi[d]) return 0.0;
    inside = inside && c[d] - r >= lo[d] && c[d] + r <= hi[d];
  }
  if (inside) return 4.0 / 3.0 * std::numbers::pi * r * r * r;
  constexpr int m = 48;
  const double t0 = std::asin(std::clamp((lo[2] - c[2]) / r, -1.0, 1.0));
  const double t1 = std::asin(std::clamp((hi[2] - c[2]) / r, -1.0, 1.0));
  double vol = 0;
  for (int a = 0; a < m; ++a) {
    const double th = t0 + (t1 - t0) * (a + 0.5) / m;
    const double rho = r * std::cos(th);            // slice radius
    const double dz = r * std::cos(th) * (t1 - t0) / m;
    if (!(rho > 0)) continue;
    const double p0 = std::asin(std::clamp((lo[0] - c[0]) / rho, -1.0, 1.0));
    const double p1 = std::asin(std::clamp((hi[0] - c[0]) / rho, -1.0, 1.0));
    double area = 0;
    for (int b = 0; b < m; ++b) {
      const double ps = p0 + (p1 - p0) * (b + 0.5) / m;
      const double h = rho * std::cos(ps);          // half chord along y
      const double len = std::max(0.0, std::min(hi[1], c[1] + h) - std::max(lo[1], c[1] - h));
      area += len * rho * std::cos(ps) * (p1 - p0) / m;
    }
    vol += area * dz;
  }
  return vol;
}

}  // namespace detail

/// Measures a packing held by `sim` in the box [lo, hi] (m). `interior_margin` (m) shrinks the
/// box on every side to the interior region of the bulk estimates. The simulator's neighbor list
/// must be current (right after a step or compute_forces).
template <class Sim>
PackingStats measure_packing(const Sim& sim, const Vec3<typename Sim::scalar>& lo,
                             const Vec3<typename Sim::scalar>& hi, double interior_margin) {
  using S = typename Sim::scalar;
  const auto& s = sim.system();
  const std::size_t n = s.size();
  detail::ContactCounts cc;
  detail::count_contacts(sim, cc);
  const double box_volume = double(hi.x() - lo.x()) * double(hi.y() - lo.y()) * double(hi.z() - lo.z());
  const auto q = detail::quick_stats(s, cc, box_volume);
  PackingStats st;
  st.solid_fraction = q.solid_fraction;
  st.mean_coordination = q.mean_coordination;
  st.mean_overlap = q.mean_overlap;
  st.max_overlap = q.max_overlap;

  // Net solid volume: each lens is subtracted once (half per ordered pair), and the cap beyond
  // each wall a sphere overlaps. Triple overlaps are ignored (tiny at small overlaps).
  const double lens = deterministic_sum(n, 0.0, [&](std::size_t i) {
    double acc = 0;
    const double ri = s.radius[i];
    sim.for_each_contact(static_cast<Index>(i), [&](Index j, S delta, const Vec3<S>&) {
      const double rj = s.radius[j];
      acc += 0.5 * detail::lens_volume(ri, rj, ri + rj - double(delta));
    });
    return acc;
  });
  double caps = 0, max_wall = 0;
  if constexpr (Sim::has_walls) {
    caps = deterministic_sum(n, 0.0, [&](std::size_t i) {
      double acc = 0;
      const double ri = s.radius[i];
      for (const auto& pl : sim.walls()) {
        const double h = std::min(ri - double(pl.normal.dot(s.x[i] - pl.point)), 2 * ri);  // cap height
        if (h > 0) acc += std::numbers::pi * h * h * (3 * ri - h) / 3.0;
      }
      return acc;
    });
    for (std::size_t i = 0; i < n; ++i)
      for (const auto& pl : sim.walls()) {
        const double h = double(s.radius[i]) - double(pl.normal.dot(s.x[i] - pl.point));
        if (h > 0) max_wall = std::max(max_wall, h / double(s.radius[i]));
      }
  }
  if constexpr (Sim::has_walls) {
    // face area of an axis-aligned wall: the product of the box extents across its normal
    double sum = 0;
    std::size_t count = 0;
    for (const auto& pl : sim.walls()) {
      for (int d = 0; d < 3; ++d) {
        if (std::abs(double(pl.normal[d])) < 1 - 1e-12) continue;
        const double area = double(hi[(d + 1) % 3] - lo[(d + 1) % 3]) * double(hi[(d + 2) % 3] - lo[(d + 2) % 3]);
        sum += double(pl.normal_force()) / area;
        ++count;
      }
    }
    st.wall_pressure = count ? sum / double(count) : 0.0;
  }
  st.solid_fraction_net = (q.solid_fraction * box_volume - lens - caps) / box_volume;
  st.max_wall_overlap = max_wall;

  // Interior region and counts.
  double ilo[3], ihi[3], ivol = 1;
  for (int d = 0; d < 3; ++d) {
    ilo[d] = double(lo[d]) + interior_margin;
    ihi[d] = double(hi[d]) - interior_margin;
    ivol *= std::max(0.0, ihi[d] - ilo[d]);
  }
  std::size_t ordered = 0, walls = 0, interior = 0, interior_contacts = 0, rattlers = 0, nr_contacts = 0;
  double ivolume = 0, rsum = 0;
  st.radius_min = n ? std::numeric_limits<double>::max() : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const int c = cc.particle[i];
    ordered += std::size_t(c);
    walls += std::size_t(cc.wall[i]);
    if (c + cc.wall[i] < 4) ++rattlers;  // fewer than d + 1 = 4 constraints: not held
    else nr_contacts += std::size_t(c);
    const double r = s.radius[i];
    st.radius_min = std::min(st.radius_min, r);
    st.radius_max = std::max(st.radius_max, r);
    rsum += r;
    bool in = ivol > 0;
    for (int d = 0; d < 3 && in; ++d) in = double(s.x[i][d]) > ilo[d] && double(s.x[i][d]) < ihi[d];
    if (in) {
      ++interior;
      interior_contacts += std::size_t(c);
    }
    if (ivol > 0) {
      const double ci[3] = {double(s.x[i][0]), double(s.x[i][1]), double(s.x[i][2])};
      ivolume += detail::sphere_box_volume(ci, r, ilo, ihi);
    }
  }
  st.contacts = ordered / 2;
  st.wall_contacts = walls;
  st.interior_particles = interior;
  st.interior_solid_fraction = ivol > 0 ? ivolume / ivol : 0.0;
  st.interior_mean_coordination = interior ? double(interior_contacts) / double(interior) : 0.0;
  st.rattler_fraction = n ? double(rattlers) / double(n) : 0.0;
  st.mean_coordination_non_rattlers = n > rattlers ? double(nr_contacts) / double(n - rattlers) : 0.0;
  st.radius_mean = n ? rsum / double(n) : 0.0;
  const Energies e = sim.energies();
  st.kinetic_energy = e.kinetic;
  st.elastic_energy = e.contact + e.wall;
  return st;
}

// ---------------------------------------------------------------------------------------------
// The packing
// ---------------------------------------------------------------------------------------------

/// Builds a dense packing by radius expansion (Eq. 1) in the box of `p`. `rng` draws the random
/// start (radii, then positions, particle by particle); the rest is deterministic and identical
/// at any thread count. `observer`, if set, is called every p.observe_every steps and once at the
/// end of each phase. Throws InvalidParameter for bad parameters (p.validate()) and Error if the
/// random start cannot be placed.
template <class S = double>
RadiusExpansionResult<S> radius_expansion(const RadiusExpansionParams& p, std::mt19937_64& rng,
                                          const RadiusExpansionObserver<S>& observer = {}) {
  p.validate();
  using Config = RadiusExpansionConfig<S>;
  using Sim = Simulator<Config>;

  RadiusExpansionResult<S> out;
  out.box_lo = Vec3<S>::Zero();
  out.box_hi = Vec3<S>(S(p.box_x), S(p.box_y), S(p.box_z));
  const double box_volume = p.box_x * p.box_y * p.box_z;
  PlaneWalls<S> walls;
  walls.add_box(out.box_lo, out.box_hi, S(p.wall_stiffness), S(p.restitution));

  System<S> start = detail::random_sequential_addition<S>(p, rng);
  {
    double v = 0;
    for (S r : start.radius) v += sphere_volume(double(r));
    out.initial_solid_fraction = v / box_volume;
  }

  typename Config::integrator integ{};
  integ.eta = S(p.damping_rate);
  Sim sim(std::move(start), {.neighbor = VerletList<S>(S(p.skin * 2 * p.radius_max)),
                             .contact = {S(p.stiffness), S(p.restitution)},
                             .walls = walls,
                             .integrator = integ});

  // dt = fraction x critical step, and at most 0.1 / eta so that the absolute damping stays
  // resolved in time (velocity loss <= ~5 % per step) whatever eta is chosen.
  int max_contacts = 12;
  auto update_time_step = [&](int observed_max_contacts) {
    max_contacts = std::max(max_contacts, observed_max_contacts + 2);
    sim.set_max_contacts(max_contacts);
    S dt = S(p.time_step_fraction) * sim.critical_time_step();
    if (p.damping_rate > 0) dt = std::min(dt, S(0.1 / p.damping_rate));
    sim.set_time_step(dt);
  };

  detail::ContactCounts cc;
  auto report = [&](bool growing, const detail::QuickStats& q) {
    if (!observer) return;
    RadiusExpansionProgress pr;
    pr.growing = growing;
    pr.step = sim.steps();
    pr.time = sim.time();
    pr.time_step = double(sim.time_step());
    pr.solid_fraction = q.solid_fraction;
    pr.mean_coordination = q.mean_coordination;
    pr.mean_overlap = q.mean_overlap;
    pr.max_overlap = q.max_overlap;
    pr.kinetic_energy = sim.kinetic_energy();
    observer(pr, sim.system());
  };

  sim.compute_forces();  // builds the neighbor list for the first count
  update_time_step(0);
  const std::size_t n = sim.system().size();
  std::size_t since_dt = 0;
  for (;;) {
    // 1. contacts of every particle at the current state (the list is current)
    detail::count_contacts(sim, cc);
    const detail::QuickStats q = detail::quick_stats(sim.system(), cc, box_volume);
    if (out.growth_steps % p.observe_every == 0) report(true, q);

    // 2. stop criteria, in this order of precedence
    auto contacts_of = [&](std::size_t i) {
      return double(cc.particle[i] + (p.count_wall_contacts ? cc.wall[i] : 0));
    };
    bool any_growth = false;
    for (std::size_t i = 0; i < n && !any_growth; ++i)
      any_growth = normalized_growth_rate(contacts_of(i), p.growth_rate, p.c_hat) > 0;
    bool stop = true;
    if (q.solid_fraction >= p.target_solid_fraction) out.stopped_by = PackingStop::solid_fraction;
    else if (q.mean_overlap >= p.max_mean_overlap) out.stopped_by = PackingStop::mean_overlap;
    else if (!any_growth) out.stopped_by = PackingStop::growth_ceased;
    else if (out.growth_steps >= p.max_steps) out.stopped_by = PackingStop::max_steps;
    else stop = false;
    if (stop) {
      if (out.growth_steps % p.observe_every != 0) report(true, q);
      break;
    }

    // 3. grow every particle from the counts of step 1 (all counts first, then all updates)
    //    (serial: one multiply per particle, cheaper than a parallel region)
    const double dt = double(sim.time_step());
    for (std::size_t i = 0; i < n; ++i) {
      const double r = double(sim.system().radius[i]);
      const double r_new = grown_radius(r, contacts_of(i), p.growth_rate, p.c_hat, dt);
      if (r_new != r) sim.set_radius(static_cast<Index>(i), S(r_new));
    }

    // 4. one step of the dynamics (the Verlet list accounts for the growth in its rebuild test)
    sim.step();
    ++out.growth_steps;
    if (++since_dt >= p.time_step_interval) {
      since_dt = 0;
      update_time_step(q.max_contacts);
    }
  }

  // interior margin: in final mean diameters
  auto margin = [&]() {
    double rs = 0;
    for (S r : sim.system().radius) rs += double(r);
    return p.interior_margin * 2.0 * (n ? rs / double(n) : 0.0);
  };
  out.at_stop = measure_packing(sim, out.box_lo, out.box_hi, margin());

  for (std::size_t k = 0; k < p.relax_steps; ++k) {
    sim.step();
    ++out.relax_steps;
    if (observer && (out.relax_steps % p.observe_every == 0 || out.relax_steps == p.relax_steps)) {
      detail::count_contacts(sim, cc);
      report(false, detail::quick_stats(sim.system(), cc, box_volume));
    }
  }
  out.at_end = p.relax_steps > 0 ? measure_packing(sim, out.box_lo, out.box_hi, margin()) : out.at_stop;
  out.time = sim.time();
  out.final_time_step = double(sim.time_step());
  out.walls = sim.walls();
  out.system = std::move(sim).release_system();
  return out;
}

}  // namespace bdem
