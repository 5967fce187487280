#pragma once
// Simulator<Config>: owns a System and the policy objects named by Config, and runs the step.
//
// The step (velocity Verlet shown; other integrators fill the same two hooks):
//   1. integrator.pre_force      (half kick, drift)
//   2. walls.advance             (moving planes)
//   3. neighbor.update           (rebuild when the skin is used up)
//   4. bonds                     (one pass over the bonds: force of each intact bond, and the
//                                 bonds whose spring force exceeds their strength)
//   5. forces                    (body force, contacts, bonds, walls; one pass, each particle
//                                 summing its own force in a fixed order, wall reactions summed
//                                 per fixed-size block of particles)
//   6. breaks                    (bonds found broken in this step, applied in bond order and
//                                 logged; they act as contacts from the next step on)
//   7. integrator.post_force     (damping decorators, final kick)
// A contact law with a tangential force (`tangential = true`, e.g. CoulombSpringDashpot) adds a
// contact history: one tangential elongation per listed pair, advanced by v_t dt in every step
// (a force computation outside step(), e.g. after a checkpoint or mutable_system(), does not
// advance it), carried over to the new lists at every rebuild or insertion by matching the
// partners of each particle, zero for a new pair and reset when a pair separates; the torques
// of the tangential forces go into sys.rot.torque (their sums in the same fixed order as the
// forces). Such a law needs rotation (Config::rotation) and a half neighbor list, or a config
// that declares `static constexpr bool locked_spin = true;` instead of rotation: the spheres do
// not spin (as if their moment of inertia were infinite), the tangential velocity is that of the
// centres, and the tangential force acts on the centres without a torque (for spheres bonded
// into stones by central bonds, which give a sphere no resistance to its own spin: there the
// stone's bonds take the force, and only the moment r x F_t of each contact is left out).
// Slots that a config leaves out (NoWalls, NoBodyForce) are removed at compile time by
// `if constexpr`; they cost nothing at run time. Bonds (Config::bonds = BondStore<S>) and
// their failure model (Config::failure) are optional the same way: the default NoBonds removes
// the bond phase and the contact exclusion, and a failure model with can_fail = false removes
// the break machinery.
#include <bdem/bond/bond_kernel_simd.hpp>
#include <bdem/bond/bond_store.hpp>
#include <bdem/bond/shear_bond_store.hpp>
#include <bdem/concepts/concepts.hpp>
#include <bdem/contact/coulomb_spring_dashpot.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/core/state_hooks.hpp>
#include <bdem/data/system.hpp>
#include <bdem/failure/failure_models.hpp>
#include <bdem/simulator/config.hpp>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace bdem {

/// What set_time_step does with a step above the stable limit.
enum class TimeStepCheck { enforce, allow_unstable };

namespace detail {
struct TimeStepCertifier;
}

/// A stable-step limit proved for one Simulator in one state (its step count): issued only by
/// certify_time_step() of simulator/spectral_time_step.hpp (the spectral bound with its allowance
/// for the contacts that may form later, never below the guard's). set_time_step(dt, certificate)
/// accepts a step up to that limit, above critical_time_step(), without switching the check off.
class TimeStepCertificate {
 public:
  [[nodiscard]] double limit() const { return limit_; }  ///< s
  [[nodiscard]] const void* simulator() const { return sim_; }
  [[nodiscard]] std::size_t step() const { return step_; }

 private:
  friend struct detail::TimeStepCertifier;
  TimeStepCertificate(double limit, const void* sim, std::size_t step) : limit_(limit), sim_(sim), step_(step) {}
  double limit_;
  const void* sim_;
  std::size_t step_;
};

/// Raised when the time step exceeds the stability limit.
class UnstableTimeStep : public InvalidParameter {
 public:
  using InvalidParameter::InvalidParameter;
};

/// What happens to a particle that leaves the escape bounds.
enum class EscapeAction { stop, remove };

/// How the contact loop of the force phase walks a particle's listed pairs. Both loops compute
/// the same forces bit for bit; they differ in speed only. pairwise: one overlap test (a branch)
/// per listed pair, then the force of a touching pair; fast when the branch is predictable (a
/// crystal, or nearly all or no pairs touching). compacted: the overlap test of a chunk of 32
/// listed pairs without a branch, the touching ones collected, then their forces; fast in a
/// disordered packing, where about half of the listed pairs touch in no regular pattern.
/// automatic (the default): with half lists the Simulator times both loops (the other one for 4
/// steps in every 64) and keeps the faster; with full lists, compacted.
enum class ContactLoop { automatic, pairwise, compacted };

/// Raised when a particle leaves the escape bounds and the action is EscapeAction::stop.
class ParticleEscaped : public Error {
 public:
  using Error::Error;
};

/// A particle taken out of the dynamics because it left the escape bounds.
struct EscapeEvent {
  Index particle;
  std::size_t step;
  double time;               ///< s
  Eigen::Vector3d position;  ///< m
  Eigen::Vector3d velocity;  ///< m/s
};

/// Raised when a position, velocity or force stops being finite; the message names the step,
/// the particle, its state, its neighbors and their force contributions.
class NumericalError : public Error {
 public:
  NumericalError(const std::string& what, std::size_t particle) : Error(what), particle_(particle) {}
  [[nodiscard]] std::size_t particle() const { return particle_; }

 private:
  std::size_t particle_;
};

/// Energies of the system, J.
struct Energies {
  double kinetic = 0;    ///< sum of m v^2 / 2
  double contact = 0;    ///< elastic energy of particle-particle contacts, k delta^2 / 2 per pair
  double wall = 0;       ///< elastic energy of wall contacts
  double gravity = 0;    ///< -m g . x (relative to the origin)
  double bond = 0;       ///< elastic energy of intact bonds, k delta^2 / 2 from the touching distance (shear bonds: + k_t |xi|^2 / 2)
  double spin = 0;       ///< systems with rotation: sum of I w^2 / 2 of the spheres' own spin, I = 2/5 m r^2 (for the
                         ///< members of a rigid body (RigidClusters) the terms kinetic leaves out of the body's energy)
  [[nodiscard]] double total() const { return kinetic + contact + wall + gravity + bond + spin; }
};

template <class Config>
class Simulator {
  static_assert(check_config<Config>());

 public:
  using config = Config;
  using scalar = typename Config::scalar;
  using S = scalar;
  using vec3 = Vec3<S>;
  using system_type = System<S, Config::rotation>;
  using neighbor_type = typename Config::neighbor;
  using contact_type = typename Config::contact;
  using integrator_type = typename Config::integrator;
  using walls_type = typename Config::walls;
  using body_force_type = typename Config::body_force;
  using bonds_type = typename Config::bonds;
  using failure_type = typename Config::failure;

  static_assert(NeighborSearch<neighbor_type, system_type>,
                "bdem config: `neighbor` must model bdem::NeighborSearch: update(system) -> bool and "
                "for_each_candidate(i, f)");
  static_assert(Integrator<integrator_type, system_type>,
                "bdem config: `integrator` must model bdem::Integrator: `order`, pre_force(system, dt), "
                "post_force(system, dt)");

  static constexpr bool has_walls = walls_type::enabled;
  static constexpr bool has_body_force = body_force_type::enabled;
  static constexpr bool has_bonds = bonds_type::enabled;
  static constexpr bool can_break = has_bonds && failure_type::can_fail;
  /// The contact law has a tangential force and a contact history (e.g. CoulombSpringDashpot).
  static constexpr bool tangential_contacts = requires { requires Config::contact::tangential; };
  /// The spheres do not spin (Config::locked_spin, see the header): frictional contacts without torques.
  static constexpr bool locked_spin = requires { requires Config::locked_spin; };
  /// Bonds with a tangential spring (ShearBondStore): torques on the spheres.
  static constexpr bool bond_shear = has_bonds && requires { requires bonds_type::shear; };
  static_assert(!bond_shear || Config::rotation,
                "bdem config: bonds with a tangential spring (ShearBondStore) need `static constexpr bool rotation = true;` "
                "(their torques spin the spheres)");

  /// Config::contact_counts = true: every force computation also records, for each particle,
  /// its particle contacts, its wall contacts and the sum and the largest of delta / min(r_i, r_j) over them, the
  /// same numbers in the same order as a pass of for_each_contact (the radius expansion's growth
  /// law reads them after every step, and a second walk of the lists was about a fifth
  /// of a packing's time on one thread). Needs a full neighbor list (every pair seen from both sides) and a law
  /// without tangential force.
  static constexpr bool records_contact_counts = requires { requires Config::contact_counts; };

  /// The policy objects, by name. Slots whose type is default constructible may be omitted.
  struct Parts {
    neighbor_type neighbor;
    contact_type contact;
    walls_type walls{};
    body_force_type body_force{};
    integrator_type integrator{};
    bonds_type bonds{};
    failure_type failure{};
  };

  Simulator(system_type system, Parts parts) : sys_(std::move(system)), p_(std::move(parts)) {
    if constexpr (has_bonds) {
      p_.bonds.finalize(sys_.size());
      if constexpr (requires { p_.neighbor.invalidate(); }) p_.neighbor.invalidate();
      slot_force_.assign(p_.bonds.incidence_size(), vec3::Zero());
      if constexpr (bond_shear) slot_torque_.assign(p_.bonds.incidence_size(), vec3::Zero());
      if constexpr (can_break) {
        factor_.assign(p_.bonds.size(), S(1));
        broken_now_.assign(p_.bonds.size(), 0);
        for (std::size_t b = 0; b < p_.bonds.size(); ++b) factor_[b] = strength_factor(b);
      }
    }
    // Forces, neighbor structures and measurements are valid from the start.
    forces_at(time_, steps_);
  }

  // ---- time step ---------------------------------------------------------------------------

  /// Upper bound on the number of simultaneous contacts per particle used by the time-step
  /// guard (default 12, the kissing number of equal spheres).
  void set_max_contacts(int z) {
    require_range("max_contacts", z, 1, 1000000);
    max_contacts_ = z;
  }
  [[nodiscard]] int max_contacts() const { return max_contacts_; }

  /// Largest stable time step (s) of the explicit integration, from the Gershgorin bound on the
  /// highest angular frequency: omega^2 <= max_i sum_c k_c (1/m_i + 1/sqrt(m_i m_c)) over the
  /// springs acting on particle i, with max_contacts contacts of the contact stiffness against
  /// the lightest particle and up to three walls (a particle can touch at most three mutually
  /// inclined planes of a box); dt_c = 2/omega * (sqrt(1 + zeta^2) - zeta) with the largest
  /// damping ratio zeta.
  [[nodiscard]] S critical_time_step() const {
    const S kc = p_.contact.stiffness();
    S zeta = p_.contact.damping_ratio();
    S kw = 0;
    std::size_t nw = 0;
    if constexpr (has_walls) {
      kw = p_.walls.max_stiffness();
      zeta = std::max(zeta, p_.walls.max_damping_ratio());
      nw = std::min<std::size_t>(p_.walls.size(), 3);
    }
    const S m_min = sys_.min_mobile_mass();
    double zeta_b = 0;
    if (!std::isfinite(m_min)) return std::numeric_limits<S>::infinity();
    double w2 = 0;
    for (std::size_t i = 0; i < sys_.size(); ++i) {
      if (!sys_.is_mobile(i)) continue;
      const double mi = sys_.mass[i];
      double row = max_contacts_ * kc * (1.0 / mi + 1.0 / std::sqrt(mi * m_min)) + double(nw) * kw / mi;
      if constexpr (has_bonds) {
        // bonds: exact Gershgorin row of M^-1/2 K M^-1/2; a bonded pair is not also a contact
        p_.bonds.for_each_bond_of(Index(i), [&](Index b, Index side) {
          const Index o = side ? p_.bonds.i[b] : p_.bonds.j[b];
          const double mo = sys_.mass[o];
          double kb = double(p_.bonds.stiffness[b]);
          if constexpr (bond_shear) {
            // the tangential spring acts at arms lambda r from the centres (lambda >= 1 across a
            // gap); with the spins (I = 2/5 m r^2) its mode is k_t (1 + 5/2 lambda^2) in the
            // units of a central spring, orthogonal to the normal one: the block row takes the larger
            const double rs = double(sys_.radius[i] + sys_.radius[o]);
            const double lam = std::max(1.0, double((sys_.x[i] - sys_.x[o]).norm()) / rs);
            kb = std::max(kb, double(p_.bonds.shear_stiffness[b]) * (1.0 + 2.5 * lam * lam));
            // and its damping ratio in that mode, c_t sqrt(1 + 5/2 lambda^2) / (2 sqrt(k_t m_eff))
            const double kt = double(p_.bonds.shear_stiffness[b]);
            if (kt > 0)
              zeta_b = std::max(zeta_b, double(p_.bonds.shear_damping[b]) * std::sqrt(1.0 + 2.5 * lam * lam) /
                                            (2.0 * std::sqrt(kt * mi * mo / (mi + mo))));
          }
          row += kb * (1.0 / mi + (sys_.is_mobile(o) ? 1.0 / std::sqrt(mi * mo) : 0.0));
          const double zb = double(p_.bonds.damping[b]) / (2.0 * std::sqrt(double(p_.bonds.stiffness[b]) * mi * mo / (mi + mo)));
          zeta_b = std::max(zeta_b, zb);
        });
      }
      w2 = std::max(w2, row);
    }
    zeta = std::max<S>(zeta, S(zeta_b));
    if (!(w2 > 0)) return std::numeric_limits<S>::infinity();
    return static_cast<S>(2.0 / std::sqrt(w2) * (std::sqrt(1.0 + double(zeta) * zeta) - zeta));
  }

  /// Sets the time step (s). Throws UnstableTimeStep, stating both numbers, when dt exceeds
  /// critical_time_step() unless `check` is allow_unstable.
  void set_time_step(S dt, TimeStepCheck check = TimeStepCheck::enforce) {
    require_positive("time_step", dt, "s");
    if (check == TimeStepCheck::enforce) check_time_step(dt, double(critical_time_step()), "stable limit");
    dt_ = dt;
  }

  /// Sets the time step (s) against a certified limit (TimeStepCertificate, issued by
  /// certify_time_step() for this Simulator at its current step count): throws UnstableTimeStep
  /// above certificate.limit(), InvalidParameter for a certificate of another Simulator or
  /// state; the time step is untouched then.
  void set_time_step(S dt, const TimeStepCertificate& certificate) {
    require_positive("time_step", dt, "s");
    if (certificate.simulator() != static_cast<const void*>(this) || certificate.step() != steps_)
      throw InvalidParameter("time step certificate: issued for another simulator or at another step (step " +
                             std::to_string(certificate.step()) + ", now " + std::to_string(steps_) +
                             "); certify the step again (certify_time_step)");
    check_time_step(dt, certificate.limit(), "certified stable limit");
    dt_ = dt;
  }
  [[nodiscard]] S time_step() const { return dt_; }

 private:
  static void check_time_step(double dt, double limit, const char* what) {
    if (dt > limit) {
      std::ostringstream os;
      os.precision(6);
      os << "time step " << dt << " s exceeds the " << what << " " << limit << " s (ratio " << dt / limit
         << "); choose time_step <= " << limit << " s, or pass TimeStepCheck::allow_unstable to override";
      throw UnstableTimeStep(os.str());
    }
  }

 public:

  // ---- stepping ----------------------------------------------------------------------------

  void step() {
    if (!(dt_ > 0)) throw Error("Simulator::step: call set_time_step first");
    if (!forces_valid_) compute_forces();
    p_.integrator.pre_force(sys_, dt_);
    if constexpr (has_walls) p_.walls.advance(dt_);
    forces_at(time_ + dt_, steps_ + 1, dt_);
    p_.integrator.post_force(sys_, dt_);
    time_ += dt_;
    ++steps_;
    if (check_every_ > 0 && steps_ % check_every_ == 0) {
      check_finite();
      if (escape_) check_escapes();
    }
  }

  /// Particles whose centre leaves the box [lo, hi] (m) are detected at every finite check
  /// (set_finite_check_every) and either stop the run with ParticleEscaped naming them
  /// (EscapeAction::stop) or are taken out of the dynamics: flagged removed, velocity and
  /// inverse mass set to zero, logged in escapes() (EscapeAction::remove). A box with an open
  /// side otherwise lets particles fly to infinity unnoticed.
  void set_escape_bounds(const vec3& lo, const vec3& hi, EscapeAction action) {
    for (int d = 0; d < 3; ++d)
      if (!(hi[d] > lo[d])) throw_invalid("escape bounds upper - lower", double(hi[d] - lo[d]), "> 0 on every axis", "m");
    escape_lo_ = lo;
    escape_hi_ = hi;
    escape_action_ = action;
    escape_ = true;
  }
  [[nodiscard]] const std::vector<EscapeEvent>& escapes() const { return escapes_; }

  /// Applies the escape bounds now (also done at every finite check).
  void check_escapes() {
    if (!escape_) return;
    bool removed_any = false;
    for (std::size_t i = 0; i < sys_.size(); ++i) {
      if (sys_.flags[i] & flag::removed) continue;
      const vec3& xi = sys_.x[i];
      const bool inside = (xi.array() >= escape_lo_.array()).all() && (xi.array() <= escape_hi_.array()).all();
      if (inside) continue;
      if (escape_action_ == EscapeAction::stop) {
        std::ostringstream os;
        os.precision(9);
        os << "particle " << i << " (id " << sys_.id[i] << ") left the escape bounds [" << escape_lo_.transpose() << "] - ["
           << escape_hi_.transpose() << "] m at step " << steps_ << " (t = " << time_ << " s): x = (" << xi.transpose()
           << ") m, v = (" << sys_.v[i].transpose() << ") m/s";
        throw ParticleEscaped(os.str());
      }
      escapes_.push_back({Index(i), steps_, time_, xi.template cast<double>(), sys_.v[i].template cast<double>()});
      sys_.flags[i] |= flag::removed;
      sys_.v[i].setZero();
      sys_.f[i].setZero();
      sys_.inv_mass[i] = S(0);
      removed_any = true;
    }
    if (removed_any) {
      if constexpr (requires { p_.neighbor.invalidate(); }) p_.neighbor.invalidate();
      forces_at(time_, steps_);
    }
  }

  /// Steps between checks that every position, velocity and force is finite (default 100;
  /// 0 = never). A failed check throws NumericalError before a NaN spreads further.
  void set_finite_check_every(std::size_t n) { check_every_ = n; }

  /// The loop the contact forces are computed with (ContactLoop; the same results with each).
  void set_contact_loop(ContactLoop m) { contact_loop_ = m; }
  [[nodiscard]] ContactLoop contact_loop() const { return contact_loop_; }

  /// Throws NumericalError naming the first particle (lowest index) with a non-finite
  /// position, velocity or force, with its neighbors and their force contributions.
  void check_finite() const {
    const auto n = static_cast<std::ptrdiff_t>(sys_.size());
    std::ptrdiff_t bad = n;  // min is exact and order independent
    if (bdem::parallel_worth(n, bdem::parallel_min_light)) {
#pragma omp parallel for schedule(static) reduction(min : bad)
      for (std::ptrdiff_t i = 0; i < n; ++i)
        if (!(sys_.x[i].allFinite() && sys_.v[i].allFinite() && sys_.f[i].allFinite())) bad = std::min(bad, i);
    } else {
      for (std::ptrdiff_t i = 0; i < n; ++i)
        if (!(sys_.x[i].allFinite() && sys_.v[i].allFinite() && sys_.f[i].allFinite())) bad = std::min(bad, i);
    }
    if (bad == n) return;
    const auto i = static_cast<Index>(bad);
    std::ostringstream os;
    os.precision(9);
    os << "non-finite state at step " << steps_ << " (t = " << time_ << " s) in particle " << i << " (id " << sys_.id[i]
       << ", radius " << sys_.radius[i] << " m, mass " << sys_.mass[i] << " kg): x = (" << sys_.x[i].transpose()
       << ") m, v = (" << sys_.v[i].transpose() << ") m/s, f = (" << sys_.f[i].transpose() << ") N";
    int listed = 0;
    os << "; neighbors and their forces on it:";
    p_.neighbor.for_each_candidate(i, [&](Index j) {
      const vec3 d = sys_.x[i] - sys_.x[j];
      const S rs = sys_.radius[i] + sys_.radius[j];
      if (!(d.squaredNorm() < rs * rs) && d.allFinite()) return;
      if (++listed > 12) return;
      const S dist = d.norm();
      const vec3 nrm = dist > S(0) ? vec3(d / dist) : vec3(0, 0, 1);
      const S fn = contact_force(p_.contact, S(rs - dist), S(-(sys_.v[i] - sys_.v[j]).dot(nrm)),
                                 S(sys_.inv_mass[i] + sys_.inv_mass[j]), sys_.radius[i], sys_.radius[j]);
      os << " [j = " << j << ", overlap " << rs - dist << " m, force (" << (fn * nrm).transpose() << ") N]";
    });
    if (listed == 0) os << " none in contact";
    if constexpr (has_bonds) {
      p_.bonds.for_each_bond_of(i, [&](Index b, Index side) {
        os << " [bond " << b << (p_.bonds.alive[b] ? "" : " (broken)") << " to " << (side ? p_.bonds.i[b] : p_.bonds.j[b])
           << ", force (" << (side ? vec3(-bond_force(b)) : bond_force(b)).transpose() << ") N]";
      });
    }
    if constexpr (has_walls) {
      for (std::size_t w = 0; w < p_.walls.size(); ++w)
        if (p_.walls.touches(w, sys_.x[i], sys_.radius[i])) {
          os << " [wall '" << p_.walls[w].name << "', normal force ("
             << p_.walls.force_on(w, sys_.x[i], sys_.radius[i], sys_.v[i], sys_.inv_mass[i]).transpose() << ") N";
          if constexpr (requires { p_.walls.elongation(w, i); })
            if (p_.walls.frictional(w)) os << ", friction " << p_.walls[w].friction() << ", elongation " << p_.walls.elongation(w, i).norm() << " m";
          os << "]";
        }
    }
    os << ". Usual causes: a time step above the stable limit (TimeStepCheck::allow_unstable), a stiffness or "
          "mass of the wrong order, or particles created on top of each other.";
    throw NumericalError(os.str(), i);
  }

  void run(std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) step();
  }

  /// Recomputes forces at the current state (done automatically before the first step and
  /// after anything changed the system through `mutable_system()`).
  void compute_forces() { forces_at(time_, steps_); }

  /// The bond phase alone, at the current positions: the force of every intact bond and the
  /// flags of the bonds over their strength, which the next step's force computation redoes
  /// before it applies any break (nothing else changes). For benchmarks of the bond kernel.
  void compute_bond_forces()
    requires(has_bonds)
  {
    bond_phase();
  }

  [[nodiscard]] const bonds_type& bonds() const { return p_.bonds; }
  [[nodiscard]] const failure_type& failure() const { return p_.failure; }
  /// Every bond break so far, in the order applied.
  [[nodiscard]] const std::vector<BreakEvent>& break_log() const { return break_log_; }
  /// Current strength factor of bond b (Eq. 2 of the seed for ProgressiveFailure; 1 otherwise).
  [[nodiscard]] S bond_strength_factor(std::size_t b) const {
    if constexpr (can_break) return factor_[b];
    else return S(1);
  }
  /// Force of bond b on its particle i in the last step, N.
  [[nodiscard]] const vec3& bond_force(std::size_t b) const { return slot_force_[p_.bonds.slot(b, 0)]; }

  // ---- access ------------------------------------------------------------------------------

  [[nodiscard]] const system_type& system() const { return sys_; }
  /// Mutable access; forces are recomputed before the next step.
  system_type& mutable_system() {
    forces_valid_ = false;
    counts_current_ = false;
    if constexpr (requires { p_.neighbor.invalidate(); }) p_.neighbor.invalidate();
    return sys_;
  }
  /// Changes the radius of particle i (m), keeping its density (mass ~ r^3). Cheap: the Verlet
  /// list accounts for radius growth in its rebuild test, and forces are recomputed in the next
  /// step anyway. Call critical_time_step() again after growing particles a lot.
  void set_radius(Index i, S r) {
    sys_.set_radius(i, r);
    counts_current_ = false;
  }

  /// With Config::contact_counts (records_contact_counts): whether the recorded contact counts
  /// belong to the current state (true after a step or compute_forces until a radius or the
  /// system is changed), and the counts: particle contacts of particle i, the sum and the largest
  /// of delta / min(r_i, r_j) over them (0 for a removed particle).
  [[nodiscard]] bool contact_counts_current() const { return records_contact_counts && counts_current_; }
  [[nodiscard]] const std::vector<int>& contact_count() const { return contact_n_; }
  /// ... and the walls whose plane it crosses (r - n . (x - p) > 0), counted among the walls in
  /// its reach: all such walls if no wall is a solid box
  [[nodiscard]] const std::vector<int>& contact_wall_count() const { return contact_walls_; }
  [[nodiscard]] const std::vector<double>& contact_overlap_sum() const { return contact_sum_; }
  [[nodiscard]] const std::vector<double>& contact_overlap_max() const { return contact_max_; }

  /// Hands the System to the next stage of a scene.
  system_type release_system() && { return std::move(sys_); }

  [[nodiscard]] const walls_type& walls() const { return p_.walls; }
  walls_type& walls() { return p_.walls; }
  [[nodiscard]] const neighbor_type& neighbor() const { return p_.neighbor; }
  [[nodiscard]] const contact_type& contact() const { return p_.contact; }
  [[nodiscard]] const body_force_type& body_force() const { return p_.body_force; }
  integrator_type& integrator() { return p_.integrator; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] std::size_t steps() const { return steps_; }

  // ---- measurements ------------------------------------------------------------------------

  [[nodiscard]] double kinetic_energy() const {
    return deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
      return sys_.is_mobile(i) ? 0.5 * double(sys_.mass[i]) * double(sys_.v[i].squaredNorm()) : 0.0;
    });
  }

  /// Sum of I w^2 / 2 over the mobile spheres, J (0 without rotation fields).
  [[nodiscard]] double spin_energy() const {
    if constexpr (Config::rotation) {
      return deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
        return sys_.is_mobile(i) ? 0.5 * double(sys_.rot.omega[i].squaredNorm()) / double(sys_.rot.inv_inertia[i]) : 0.0;
      });
    } else {
      return 0.0;
    }
  }

  [[nodiscard]] Energies energies() const {
    Energies e;
    e.kinetic = kinetic_energy();
    e.spin = spin_energy();
    // full neighbor lists see every pair twice: 1/4 k delta^2 per ordered pair
    e.contact = deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
      double acc = 0;
      if (sys_.flags[i] & flag::removed) return acc;
      for_each_contact(static_cast<Index>(i), [&](Index j, S delta, const vec3&) {
        double k;
        if constexpr (frictional) k = double(p_.contact.normal_stiffness());
        else k = double(contact_stiffness(p_.contact, sys_.radius[i], sys_.radius[j]));
        acc += 0.25 * k * double(delta) * delta;
      });
      return acc;
    });
    if constexpr (frictional) {
      // the tangential springs, k_t |xi|^2 / 2 per touching pair (zero for the others)
      for (const vec3& xt : shear_) e.contact += 0.5 * double(p_.contact.tangential_stiffness()) * double(xt.squaredNorm());
    }
    if constexpr (has_walls) {
      e.wall = deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
        double acc = 0;
        for (std::size_t w = 0; w < p_.walls.size(); ++w) {
          const double d = double(p_.walls.overlap(w, sys_.x[i], sys_.radius[i]));
          if (d > 0) acc += 0.5 * double(p_.walls[w].law.stiffness()) * d * d;
        }
        return acc;
      });
      if constexpr (requires { p_.walls.tangential_energy(); }) e.wall += p_.walls.tangential_energy();
    }
    if constexpr (has_bonds) {
      for (std::size_t b = 0; b < p_.bonds.size(); ++b) {
        if (!p_.bonds.alive[b]) continue;
        const Index i = p_.bonds.i[b], j = p_.bonds.j[b];
        const double d = double(p_.bonds.reference(b, sys_.radius[i] + sys_.radius[j])) - double((sys_.x[i] - sys_.x[j]).norm());
        e.bond += 0.5 * double(p_.bonds.stiffness[b]) * d * d;
        if constexpr (bond_shear) e.bond += 0.5 * double(p_.bonds.shear_stiffness[b]) * double(p_.bonds.elongation[b].squaredNorm());
      }
    }
    if constexpr (has_body_force) {
      const vec3 g = p_.body_force.acceleration();
      e.gravity = deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
        return sys_.is_mobile(i) ? -double(sys_.mass[i]) * double(g.dot(sys_.x[i])) : 0.0;
      });
    }
    return e;
  }

  /// Calls f(j, overlap, unit normal from j to i) for every particle j touching particle i.
  template <class F>
  void for_each_contact(Index i, F&& f) const {
    const vec3 xi = sys_.x[i];
    const S ri = sys_.radius[i];
    p_.neighbor.for_each_candidate(i, [&](Index j) {
      const vec3 d = xi - sys_.x[j];
      const S rs = ri + sys_.radius[j];
      const S r2 = d.squaredNorm();
      if (r2 < rs * rs && !skip_bonded(i, j)) {
        const S dist = std::sqrt(r2);
        f(j, rs - dist, dist > S(0) ? vec3(d / dist) : vec3(0, 0, i < j ? S(1) : S(-1)));
      }
    });
  }

  /// Mean number of particle-particle contacts per mobile particle.
  [[nodiscard]] double mean_coordination() const {
    std::size_t mobile = 0;
    for (std::size_t i = 0; i < sys_.size(); ++i) mobile += sys_.is_mobile(i) && !(sys_.flags[i] & flag::removed);
    if (mobile == 0) return 0;
    const double z = deterministic_sum(sys_.size(), 0.0, [&](std::size_t i) {
      if (!sys_.is_mobile(i) || (sys_.flags[i] & flag::removed)) return 0.0;
      double c = 0;
      for_each_contact(static_cast<Index>(i), [&](Index, S, const vec3&) { c += 1; });
      return c;
    });
    return z / double(mobile);
  }

  // ---- checkpoint hooks (io/checkpoint.hpp has the file format and save/load_checkpoint) ----
  //
  // write_state(section) calls section("name") for each part of the state and writes into the
  // StateWriter it returns: "system" (every particle field), one section per policy slot
  // ("neighbor", "contact", "walls", "body_force", "integrator", "bonds", "failure"; a
  // stateless policy writes nothing, see core/state_hooks.hpp) and "simulator" (last bond
  // forces, strength factors, break log, escape bounds and log, time step, time, step counter,
  // guard settings). read_state(section) reads the same sections back in the same order and
  // leaves the Simulator exactly as it was when written, forces included, so the next step()
  // continues bit for bit. Scratch arrays (pair forces, wall partial sums) are not saved.

  template <class Out>
  void write_state(Out&& section) const {
    { auto w = section("system"); sys_.write_state(w); }
    { auto w = section("neighbor"); detail::write_policy_state(w, p_.neighbor); }
    { auto w = section("contact"); detail::write_policy_state(w, p_.contact); }
    { auto w = section("walls"); detail::write_policy_state(w, p_.walls); }
    { auto w = section("body_force"); detail::write_policy_state(w, p_.body_force); }
    { auto w = section("integrator"); detail::write_policy_state(w, p_.integrator); }
    { auto w = section("bonds"); detail::write_policy_state(w, p_.bonds); }
    { auto w = section("failure"); detail::write_policy_state(w, p_.failure); }
    auto w = section("simulator");
    {
      // the last bond forces (on each bond's i), as the format has them
      std::vector<vec3> last(has_bonds ? p_.bonds.size() : 0);
      if constexpr (has_bonds)
        for (std::size_t b = 0; b < last.size(); ++b) last[b] = bond_force(b);
      w.put(last);
    }
    w.put(factor_);
    w.put(static_cast<std::uint64_t>(break_log_.size()));
    for (const BreakEvent& e : break_log_) {
      w.put(e.time); w.put(static_cast<std::uint64_t>(e.step)); w.put(e.position); w.put(e.mode);
      w.put(e.i); w.put(e.j); w.put(e.group); w.put(e.force); w.put(e.strength);
    }
    w.put(dt_); w.put(time_); w.put(static_cast<std::uint64_t>(steps_));
    w.put(max_contacts_); w.put(static_cast<std::uint64_t>(check_every_));
    w.put(escape_); w.put(escape_lo_); w.put(escape_hi_); w.put(escape_action_);
    w.put(static_cast<std::uint64_t>(escapes_.size()));
    for (const EscapeEvent& e : escapes_) {
      w.put(e.particle); w.put(static_cast<std::uint64_t>(e.step)); w.put(e.time); w.put(e.position); w.put(e.velocity);
    }
    w.put(forces_valid_);
    if constexpr (frictional) {  // the contact history (absent from the sections of other laws)
      w.put(shear_);
      w.put(hist_offset_);
      w.put(hist_partner_);
    }
  }

  template <class In>
  void read_state(In&& section) {
    counts_current_ = false;
    { auto r = section("system"); sys_.read_state(r); r.expect_end(); }
    { auto r = section("neighbor"); detail::read_policy_state(r, p_.neighbor); r.expect_end(); }
    { auto r = section("contact"); detail::read_policy_state(r, p_.contact); r.expect_end(); }
    { auto r = section("walls"); detail::read_policy_state(r, p_.walls); r.expect_end(); }
    { auto r = section("body_force"); detail::read_policy_state(r, p_.body_force); r.expect_end(); }
    { auto r = section("integrator"); detail::read_policy_state(r, p_.integrator); r.expect_end(); }
    { auto r = section("bonds"); detail::read_policy_state(r, p_.bonds); r.expect_end(); }
    { auto r = section("failure"); detail::read_policy_state(r, p_.failure); r.expect_end(); }
    if constexpr (has_bonds) p_.bonds.finalize(sys_.size());
    auto r = section("simulator");
    std::vector<vec3> last_bond_force;  // on each bond's i, see write_state
    r.get(last_bond_force);
    r.get(factor_);
    const auto nbreaks = r.template get<std::uint64_t>();
    break_log_.clear();
    for (std::uint64_t k = 0; k < nbreaks; ++k) {
      BreakEvent e;
      r.get(e.time); e.step = static_cast<std::size_t>(r.template get<std::uint64_t>()); r.get(e.position); r.get(e.mode);
      r.get(e.i); r.get(e.j); r.get(e.group); r.get(e.force); r.get(e.strength);
      break_log_.push_back(e);
    }
    r.get(dt_); r.get(time_); steps_ = static_cast<std::size_t>(r.template get<std::uint64_t>());
    r.get(max_contacts_); check_every_ = static_cast<std::size_t>(r.template get<std::uint64_t>());
    r.get(escape_); r.get(escape_lo_); r.get(escape_hi_); r.get(escape_action_);
    const auto nesc = r.template get<std::uint64_t>();
    escapes_.clear();
    for (std::uint64_t k = 0; k < nesc; ++k) {
      EscapeEvent e;
      r.get(e.particle); e.step = static_cast<std::size_t>(r.template get<std::uint64_t>()); r.get(e.time); r.get(e.position);
      r.get(e.velocity);
      escapes_.push_back(e);
    }
    r.get(forces_valid_);
    if constexpr (frictional) {
      r.get(shear_);
      r.get(hist_offset_);
      r.get(hist_partner_);
      const std::size_t n = sys_.size();
      bool ok = shear_.size() == hist_partner_.size() && (hist_offset_.empty() || hist_offset_.size() == n + 1);
      if (ok && !hist_offset_.empty()) ok = hist_offset_.back() == hist_partner_.size();
      for (std::size_t i = 0; ok && i + 1 < hist_offset_.size(); ++i) ok = hist_offset_[i] <= hist_offset_[i + 1];
      for (const Index j : hist_partner_) ok = ok && j < n;
      if (!ok) throw Error("checkpoint: inconsistent contact history (corrupted simulator section)");
      hist_valid_ = false;  // matched to the restored lists at the next force computation (the same pairs)
    }
    r.expect_end();
    const std::size_t nb = p_.bonds.size();
    if (last_bond_force.size() != (has_bonds ? nb : 0) || factor_.size() != (can_break ? nb : 0))
      throw Error("checkpoint: bond forces or strength factors do not match the bond count (corrupted simulator section)");
    broken_now_.assign(can_break ? nb : 0, 0);
    if constexpr (has_bonds) {
      slot_force_.assign(p_.bonds.incidence_size(), vec3::Zero());
      for (std::size_t b = 0; b < nb; ++b) {
        slot_force_[p_.bonds.slot(b, 0)] = last_bond_force[b];
        slot_force_[p_.bonds.slot(b, 1)] = -last_bond_force[b];
      }
      if constexpr (bond_shear) slot_torque_.assign(p_.bonds.incidence_size(), vec3::Zero());  // recomputed with the forces
    }
    pair_force_.clear();
    wall_partial_.clear();
    wall_seen_.clear();  // every wall is tested again at the next force computation
    wall_far_.clear();
    active_walls_.clear();
    wall_near_.clear();
    wall_masks_ = false;
  }

 private:
  /// Particles per block of the force loop; also the granularity of the wall-reaction sums, so it
  /// must not depend on the thread count.
  static constexpr std::size_t force_block = 256;
  /// Listed pairs per chunk of the contact loops' branch-free overlap test (force_phase).
  static constexpr Index contact_chunk = 32;
  /// ContactLoop::automatic: the first `probe` steps of every `epoch` steps run the other loop;
  /// at the end of an epoch the loop with the smaller least time over its last `probe` steps is
  /// kept (least times: a step slowed by another job on the machine does not decide). Only the
  /// speed depends on the choice, never a result.
  struct LoopTuner {
    static constexpr unsigned epoch = 64, probe = 4;
    unsigned step = 0;
    bool compacted = true;              // the loop in use
    float last[2][probe] = {};          // the last pass-1 times (s) of each loop, ring buffers
    unsigned count[2] = {0, 0};
    [[nodiscard]] bool choose() const { return step % epoch < probe ? !compacted : compacted; }
    void record(bool c, float sec) {
      last[c][count[c]++ % probe] = sec;
      if (step % epoch == epoch - 1 && count[0] >= probe && count[1] >= probe)
        compacted = *std::min_element(last[1], last[1] + probe) <= *std::min_element(last[0], last[0] + probe);
      ++step;
    }
  };
  static constexpr bool half_pairs = requires { requires neighbor_type::half; };
  static constexpr bool frictional = requires { requires contact_type::tangential; };
  static_assert(!frictional || Config::rotation || locked_spin,
                "bdem config: a contact law with a tangential force (e.g. CoulombSpringDashpot) needs "
                "`static constexpr bool rotation = true;` (its torques and the spin of the contact points), or "
                "`static constexpr bool locked_spin = true;` for spheres that do not spin (see the header)");
  static_assert(!(locked_spin && Config::rotation),
                "bdem config: `locked_spin = true` is for configs without rotation (the spheres do not spin)");
  /// Frictional contacts on spheres that do not spin: the tangential force acts on the centres.
  static constexpr bool spin_torques = frictional && Config::rotation;
  static_assert(!frictional || half_pairs,
                "bdem config: a contact law with a tangential force (e.g. CoulombSpringDashpot) needs a half neighbor "
                "list (HalfVerletList or BodyVerletList), which keeps one contact history per pair");

  /// The contact history follows the lists: at a rebuild or insertion (or after a checkpoint),
  /// each pair of the new lists takes the elongation its pair had in the old ones, zero if new.
  void remap_history() {
    const std::size_t n = sys_.size();
    const std::size_t np = p_.neighbor.pair_count();
    const std::size_t sig[3] = {p_.neighbor.rebuilds(), p_.neighbor.insertions(), np};
    if (hist_valid_ && sig[0] == hist_sig_[0] && sig[1] == hist_sig_[1] && sig[2] == hist_sig_[2] && shear_.size() == np) return;
    std::vector<vec3> ns(np, vec3::Zero());
    if (hist_offset_.size() == n + 1 && hist_partner_.size() == shear_.size()) {
      bdem::parallel_for(static_cast<std::ptrdiff_t>(n), bdem::parallel_min_heavy, [&](std::ptrdiff_t ip) {
        const Index i = static_cast<Index>(ip);
        const Index ob = hist_offset_[ip], oe = hist_offset_[ip + 1];
        for (Index k = p_.neighbor.pair_begin(i); k < p_.neighbor.pair_end(i); ++k) {
          const Index j = p_.neighbor.partner(k);
          for (Index m = ob; m < oe; ++m)
            if (hist_partner_[m] == j) {
              ns[k] = shear_[m];
              break;
            }
        }
      });
    }
    shear_ = std::move(ns);
    hist_offset_.resize(n + 1);
    for (std::size_t i = 0; i < n; ++i) hist_offset_[i] = p_.neighbor.pair_begin(Index(i));
    hist_offset_[n] = n > 0 ? p_.neighbor.pair_end(Index(n - 1)) : 0;
    hist_partner_.resize(np);
    for (std::size_t k = 0; k < np; ++k) hist_partner_[k] = p_.neighbor.partner(Index(k));
    if constexpr (spin_torques) {
      pair_torque_i_.resize(np);
      pair_torque_j_.resize(np);
    }
    for (int c = 0; c < 3; ++c) hist_sig_[c] = sig[c];
    hist_valid_ = true;
  }

  void force_phase() {
    const std::size_t n = sys_.size();
    if constexpr (records_contact_counts) {
      static_assert(!half_pairs && !frictional,
                    "bdem config: contact_counts needs a full neighbor list and a contact law without tangential force");
      counts_current_ = false;
      contact_n_.resize(n);
      contact_walls_.resize(n);
      contact_sum_.resize(n);
      contact_max_.resize(n);
    }
    const std::size_t nb = (n + force_block - 1) / force_block;
    std::size_t nw = 0;
    bool wall_friction = false;  // some wall has friction: the wall loop keeps a history (PlaneWalls::set_friction)
    if constexpr (has_walls) {
      nw = p_.walls.size();
      wall_partial_.assign(nb * nw, vec3::Zero());
      if constexpr (requires { p_.walls.any_frictional(); }) {
        wall_friction = p_.walls.any_frictional();
        if (wall_friction) p_.walls.prepare_history(n);
      }
    }
    const vec3 g = p_.body_force.acceleration();
    const auto* x = sys_.x.data();
    const auto* v = sys_.v.data();
    const auto* r = sys_.radius.data();
    const auto* im = sys_.inv_mass.data();
    const auto* fl = sys_.flags.data();
    auto* f = sys_.f.data();
    const contact_type& law = p_.contact;

    // Force on particle i from a touching particle j (zero when apart or bonded).
    // With records_contact_counts it also counts the contact for i (as for_each_contact would:
    // r2 < rs^2, not bonded, whatever the masses).
    auto pair_force = [&](Index i, Index j, const vec3& xi, const vec3& vi, S ri, S imi) -> vec3 {
      const vec3 d = xi - x[j];
      const S rs = ri + r[j];
      const S r2 = d.squaredNorm();
      if (r2 >= rs * rs || skip_bonded(i, j)) return vec3::Zero();
      const S dist = std::sqrt(r2);
      if constexpr (records_contact_counts) {
        if (r2 < rs * rs) {  // not for a NaN distance (which the force does not skip)
          const double q = double(S(rs - dist)) / double(std::min(ri, r[j]));
          ++contact_n_[i];
          contact_sum_[i] += q;
          contact_max_[i] = std::max(contact_max_[i], q);
        }
      }
      const S ims = imi + im[j];
      if (!(ims > S(0))) return vec3::Zero();
      // one division for the unit normal; coincident centres get a fixed, antisymmetric normal
      const vec3 nrm = dist > S(0) ? vec3(d * (S(1) / dist)) : vec3(0, 0, i < j ? S(1) : S(-1));
      const S rate = -(vi - v[j]).dot(nrm);
      return contact_force(law, S(rs - dist), rate, ims, ri, r[j]) * nrm;
    };

    if constexpr (frictional) {
      // Pass 1 with the contact history: each listed pair once, its force on the smaller index
      // into pair_force_, the torques on both particles into pair_torque_i_ / _j_, its
      // elongation in shear_ (one writer per pair: any thread count gives the same numbers).
      pair_force_.resize(p_.neighbor.pair_count());
      vec3* pf = pair_force_.data();
      vec3* tqi = pair_torque_i_.data();
      vec3* tqj = pair_torque_j_.data();
      vec3* hist = shear_.data();
      const vec3* w = nullptr;  // spins (none with locked_spin: the centres' velocities only)
      if constexpr (spin_torques) w = sys_.rot.omega.data();
      const S hdt = history_dt_;
      // the force of listed pair k of particle i, its torques and its new elongation
      auto friction_pair = [&](Index i, Index k, const vec3& xi, const vec3& vi, const vec3& wi, S ri, S imi) {
        const Index j = p_.neighbor.partner(k);
        const vec3 d = xi - x[j];
        const S rs = ri + r[j];
        const S r2 = d.squaredNorm();
        const S ims = imi + im[j];
        if (r2 >= rs * rs || skip_bonded(i, j) || !(ims > S(0))) {
          pf[k].setZero();
          if constexpr (spin_torques) {
            tqi[k].setZero();
            tqj[k].setZero();
          }
          hist[k].setZero();
          return;
        }
        const S dist = std::sqrt(r2);
        const vec3 nrm = dist > S(0) ? vec3(d * (S(1) / dist)) : vec3(0, 0, S(1));
        const S delta = rs - dist;
        const S fn = contact_force(law, delta, S(-(vi - v[j]).dot(nrm)), ims, ri, r[j]);
        // arms from each centre to the contact point, in the middle of the overlap
        const vec3 ai = -(ri - S(0.5) * delta) * nrm, aj = (r[j] - S(0.5) * delta) * nrm;
        vec3 vrel;
        if constexpr (spin_torques) vrel = (vi + wi.cross(ai)) - (v[j] + w[j].cross(aj));
        else vrel = vi - v[j];  // locked spin: the centres' relative velocity
        const vec3 vt = vrel - vrel.dot(nrm) * nrm;
        vec3 xt = advance_elongation(hist[k], nrm, vt, hdt);  // tangential_force caps it at sliding
        const vec3 ft = law.tangential_force(fn, vt, ims, xt);
        hist[k] = xt;
        pf[k] = fn * nrm + ft;
        if constexpr (spin_torques) {
          tqi[k] = ai.cross(ft);
          tqj[k] = ft.cross(aj);  // aj x (-ft)
        } else {
          (void)ai;
          (void)aj;
          (void)wi;
        }
      };
      bdem::parallel_for(static_cast<std::ptrdiff_t>(nb), bdem::parallel_min_heavy / std::ptrdiff_t(force_block), [&](std::ptrdiff_t b) {
        const std::size_t lo = static_cast<std::size_t>(b) * force_block;
        const std::size_t hi = std::min(n, lo + force_block);
        for (std::size_t i = lo; i < hi; ++i) {
          const Index ii = static_cast<Index>(i);
          const vec3 xi = x[i], vi = v[i];
          vec3 wi = vec3::Zero();
          if constexpr (spin_torques) wi = w[i];
          const S ri = r[i], imi = im[i];
          const Index e = p_.neighbor.pair_end(ii);
          for (Index k = p_.neighbor.pair_begin(ii); k < e;) {
            // as the frictionless compacted loop: the overlap test of a chunk without a branch,
            // the pairs apart cleared (their history too), then the touching ones
            const Index ce = std::min(e, Index(k + contact_chunk));
            Index touch[contact_chunk];
            Index nt = 0;
            for (Index q = k; q < ce; ++q) {
              const Index j = p_.neighbor.partner(q);
              const S rs = ri + r[j];
              const bool t = !((xi - x[j]).squaredNorm() >= rs * rs);  // NaN counts as touching
              pf[q].setZero();
              if constexpr (spin_torques) {
                tqi[q].setZero();
                tqj[q].setZero();
              }
              hist[q] *= S(t);
              touch[nt] = q;
              nt += t ? 1 : 0;
            }
            for (Index t = 0; t < nt; ++t) friction_pair(ii, touch[t], xi, vi, wi, ri, imi);
            k = ce;
          }
        }
      });
    } else if constexpr (half_pairs) {
      // Pass 1: each listed pair once, into pair_force_ (force on the pair's smaller index).
      pair_force_.resize(p_.neighbor.pair_count());
      vec3* pf = pair_force_.data();
      // which of the two loops (see ContactLoop); both give the same forces bit for bit
      const bool timed = contact_loop_ == ContactLoop::automatic;
      bool compacted = contact_loop_ == ContactLoop::compacted;
      if (timed) compacted = tuner_.choose();
      const auto t0 = timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
      bdem::parallel_for(static_cast<std::ptrdiff_t>(nb), bdem::parallel_min_heavy / std::ptrdiff_t(force_block), [&](std::ptrdiff_t b) {
        const std::size_t lo = static_cast<std::size_t>(b) * force_block;
        const std::size_t hi = std::min(n, lo + force_block);
        // two particle loops rather than one with the choice inside: the choice per particle made
        // the pairwise loop 5 % slower on the FCC crystal (bench/ab_settle.sh, 2026-12-23)
        if (!compacted) {
          for (std::size_t i = lo; i < hi; ++i) {
            const Index ii = static_cast<Index>(i);
            const vec3 xi = x[i], vi = v[i];
            const S ri = r[i], imi = im[i];
            const Index e = p_.neighbor.pair_end(ii);
            for (Index k = p_.neighbor.pair_begin(ii); k < e; ++k) pf[k] = pair_force(ii, p_.neighbor.partner(k), xi, vi, ri, imi);
          }
        } else {
        for (std::size_t i = lo; i < hi; ++i) {
          const Index ii = static_cast<Index>(i);
          const vec3 xi = x[i], vi = v[i];
          const S ri = r[i], imi = im[i];
          const Index e = p_.neighbor.pair_end(ii);
          for (Index k = p_.neighbor.pair_begin(ii); k < e;) {
            // A chunk of i's list: the overlap test without a branch, the touching pairs
            // compacted into `touch`, then their forces. In a settled packing about half of the
            // listed pairs touch, and a branch per pair on the overlap was mispredicted about half
            // the time; the loop over the touching pairs has no such branch. Same numbers as
            // pair_force on every listed pair (it returns zero for the others).
            const Index ce = std::min(e, Index(k + contact_chunk));
            Index touch[contact_chunk];
            Index nt = 0;
            for (Index q = k; q < ce; ++q) {
              const Index j = p_.neighbor.partner(q);
              const S rs = ri + r[j];
              pf[q] = vec3::Zero();
              touch[nt] = q;
              nt += !((xi - x[j]).squaredNorm() >= rs * rs) ? 1 : 0;  // NaN counts as touching, as in pair_force
            }
            for (Index t = 0; t < nt; ++t) {
              const Index q = touch[t];
              pf[q] = pair_force(ii, p_.neighbor.partner(q), xi, vi, ri, imi);
            }
            k = ce;
          }
        }
        }
      });
      if (timed) tuner_.record(compacted, std::chrono::duration<float>(std::chrono::steady_clock::now() - t0).count());
    }

    bdem::parallel_for(static_cast<std::ptrdiff_t>(nb), bdem::parallel_min_heavy / std::ptrdiff_t(force_block), [&](std::ptrdiff_t b) {
      const std::size_t lo = static_cast<std::size_t>(b) * force_block;
      const std::size_t hi = std::min(n, lo + force_block);
      for (std::size_t i = lo; i < hi; ++i) {
        if constexpr (records_contact_counts) {
          contact_n_[i] = 0;
          contact_walls_[i] = 0;
          contact_sum_[i] = 0;
          contact_max_[i] = 0;
        }
        if (fl[i] & flag::removed) {
          f[i].setZero();
          if constexpr (spin_torques || bond_shear) sys_.rot.torque[i].setZero();
          continue;
        }
        const vec3 xi = x[i], vi = v[i];
        const S ri = r[i], imi = im[i];
        vec3 fi = vec3::Zero();
        if constexpr (has_body_force) {
          if (imi > S(0)) fi = sys_.mass[i] * g;
        }
        if constexpr (half_pairs) {
          // Pass 2: gather, pairs where i is the larger index first, then its own pairs.
          const vec3* pf = pair_force_.data();
          const Index e = p_.neighbor.pair_end(Index(i));
          if constexpr (spin_torques) {
            // forces and torques in one pass, each summed in the same order as the forces alone
            const vec3 *tqi = pair_torque_i_.data(), *tqj = pair_torque_j_.data();
            vec3 ti = vec3::Zero();
            p_.neighbor.for_each_reverse(Index(i), [&](Index k) {
              fi -= pf[k];
              ti += tqj[k];
            });
            for (Index k = p_.neighbor.pair_begin(Index(i)); k < e; ++k) {
              fi += pf[k];
              ti += tqi[k];
            }
            sys_.rot.torque[i] = ti;
          } else {
            p_.neighbor.for_each_reverse(Index(i), [&](Index k) { fi -= pf[k]; });
            for (Index k = p_.neighbor.pair_begin(Index(i)); k < e; ++k) fi += pf[k];
          }
        } else if (contact_loop_ == ContactLoop::pairwise) {
          p_.neighbor.for_each_candidate(static_cast<Index>(i),
                                         [&](Index j) { fi += pair_force(Index(i), j, xi, vi, ri, imi); });
        } else {
          // the candidates that touch, compacted without a branch per candidate (see pass 1),
          // their forces added in the candidate order; the others would add exact zeros
          Index touch[contact_chunk];
          Index nt = 0;
          auto flush = [&] {
            for (Index t = 0; t < nt; ++t) fi += pair_force(Index(i), touch[t], xi, vi, ri, imi);
            nt = 0;
          };
          p_.neighbor.for_each_candidate(static_cast<Index>(i), [&](Index j) {
            const S rs = ri + r[j];
            touch[nt] = j;
            nt += !((xi - x[j]).squaredNorm() >= rs * rs) ? 1 : 0;
            if (nt == contact_chunk) flush();
          });
          flush();
        }
        if constexpr (has_bonds) {
          // the bond forces on i in increasing bond index, as stored by bond_phase (fi + (-F) is
          // exactly fi - F, so this sums the same numbers in the same order as a pass over the
          // bonds of i with a sign per side would)
          const vec3* sf = slot_force_.data();
          const Index e = p_.bonds.incidence_end(Index(i));
          for (Index k = p_.bonds.incidence_begin(Index(i)); k < e; ++k) fi += sf[k];
          if constexpr (bond_shear) {
            // their torques the same way, after the contacts' (frictional laws) or alone
            const vec3* stq = slot_torque_.data();
            vec3 tb = vec3::Zero();
            for (Index k = p_.bonds.incidence_begin(Index(i)); k < e; ++k) tb += stq[k];
            if constexpr (spin_torques) sys_.rot.torque[i] += tb;
            else sys_.rot.torque[i] = tb;
          }
        }
        if constexpr (has_walls) {
          if (imi > S(0) && wall_friction) [[unlikely]] {
            if constexpr (requires { p_.walls.any_frictional(); })
              fi += frictional_wall_forces(i, xi, vi, ri, imi, wall_partial_.data() + static_cast<std::size_t>(b) * nw);
          } else if (imi > S(0)) {
            vec3* part = wall_partial_.data() + static_cast<std::size_t>(b) * nw;
            for_each_wall_in_reach(i, [&](std::size_t w) {
              if (!p_.walls.touches(w, xi, ri)) return;
              const vec3 fw = p_.walls.force_on(w, xi, ri, vi, imi);
              fi += fw;
              part[w] -= fw;
            });
          }
          if constexpr (records_contact_counts) {
            // the walls whose plane it crosses, among those in reach (all of them for planes;
            // count_contacts does not use these with a solid box among the walls)
            int cw = 0;
            for_each_wall_in_reach(i, [&](std::size_t w) {
              const auto& pl = p_.walls[w];
              cw += ri - pl.normal.dot(xi - pl.point) > S(0) ? 1 : 0;
            });
            contact_walls_[i] = cw;
          }
        }
        f[i] = fi;
      }
    });
    if constexpr (has_walls) {
      for (std::size_t w = 0; w < nw; ++w) {
        vec3 acc = vec3::Zero();
        for (std::size_t b = 0; b < nb; ++b) acc += wall_partial_[b * nw + w];
        p_.walls[w].force = acc;
      }
    }
    if constexpr (records_contact_counts) counts_current_ = true;
  }

  /// Calls f(w) for each wall in reach of particle i, in increasing index: the walls of its mask
  /// and the moving ones (wall_masks_), else every wall in reach (see update_far_walls).
  template <class F>
  void for_each_wall_in_reach(std::size_t i, F&& f) const {
    if (wall_masks_) {
      std::uint64_t m = wall_near_[i] | wall_all_;
      while (m != 0) {
        const auto w = static_cast<std::size_t>(std::countr_zero(m));
        m &= m - 1;
        f(w);
      }
    } else {
      for (const std::size_t w : active_walls_) f(w);
    }
  }

  /// The forces of the walls in reach on particle i when some wall has friction (the wall loop of
  /// force_phase with PlaneWalls::friction_force_on for the frictional walls): their sum (N),
  /// the reactions into part[w], and with rotation their torques added to (or, when no contact
  /// or bond puts torques on the spheres, written into) sys_.rot.torque[i]. A frictional wall
  /// out of touch has its history reset; the walls are visited in the same order as without
  /// friction.
  vec3 frictional_wall_forces(std::size_t i, const vec3& xi, const vec3& vi, S ri, S imi, vec3* part) {
    vec3 fsum = vec3::Zero(), tsum = vec3::Zero();
    vec3 wi = vec3::Zero();
    if constexpr (Config::rotation) wi = sys_.rot.omega[i];
    auto one = [&](std::size_t w) {
      if (p_.walls.frictional(w)) {
        vec3 tq;
        const vec3 fw = p_.walls.friction_force_on(w, i, xi, ri, vi, wi, imi, history_dt_, tq);
        fsum += fw;
        part[w] -= fw;
        tsum += tq;
        return;
      }
      if (!p_.walls.touches(w, xi, ri)) return;
      const vec3 fw = p_.walls.force_on(w, xi, ri, vi, imi);
      fsum += fw;
      part[w] -= fw;
    };
    for_each_wall_in_reach(i, one);
    if constexpr (Config::rotation) {
      if constexpr (spin_torques || bond_shear) sys_.rot.torque[i] += tsum;
      else sys_.rot.torque[i] = tsum;
    } else {
      (void)tsum;
    }
    return fsum;
  }

  /// Neighbor update, bonds, forces and breaks, with t (s) the time the positions refer to.
  /// Forces at time t, the state after `step` steps (breaks are logged with that step number).
  /// history_dt (s): the time the contact history advances by (the step's dt in step(), else 0).
  void forces_at(double t, std::size_t step, S history_dt = S(0)) {
    bool rebuilt = false;
    if constexpr (has_bonds) {
      rebuilt = p_.neighbor.update(sys_, p_.bonds);
      bond_phase(history_dt);
    } else {
      rebuilt = p_.neighbor.update(sys_);
    }
    if constexpr (frictional) remap_history();
    history_dt_ = history_dt;  // contacts and frictional walls
    if constexpr (has_walls) update_far_walls(rebuilt);
    force_phase();
    if constexpr (can_break) apply_breaks(t, step);
    forces_valid_ = true;
  }

  // ---- walls out of reach -------------------------------------------------------------------
  //
  // A wall that no particle can touch until the next neighbor rebuild is left out of the force
  // loop (e.g. the parked face planes of the uniaxial test). It would contribute exactly zero
  // (no force on any particle, a reaction sum of zeros), so skipping it changes no result. The
  // proof uses the Verlet list's guarantee: until the next rebuild every particle stays within
  // skin / 2 of its position at the last rebuild, its radius growth included (see VerletList,
  // whose reference positions and radii are used here). A wall is out of reach when it does not
  // move (velocity zero) and every particle that is not removed had a clearance
  // n . (x0 - p) - r0 > 2 skin from it at the last rebuild (PlaneWalls::clearance; for a box wall
  // the distance from x0 to the box less r0) (skin / 2 would do; the margin is far
  // above the rounding of the clearance). Walls are tested at every rebuild, and a wall whose
  // point, normal or velocity differ from those at its last test (a scene moved it), or every
  // wall when the wall count changed, at once. Neighbor searches without that guarantee skip no
  // wall.
  //
  // With at most 64 walls the same test is made per particle: at every rebuild (or when the
  // wall count or the particle count changed) each particle gets a bit mask of the still walls
  // it had a clearance of at most 2 skins from (wall_near_), and the walls that move, or that a
  // scene moved since the rebuild, are tested for every particle (wall_all_) until the next
  // rebuild. The force loop tests only the walls of (its mask | wall_all_), in increasing order,
  // so it adds the same forces in the same order as the loop over all walls in reach: a closed
  // box (a floor and four sides in reach) costs one mask load per particle instead of five
  // plane tests. A wall left out of a particle's mask cannot touch it before the next rebuild.
  static constexpr bool can_skip_walls =
      has_walls && requires(const neighbor_type& nb) {
        nb.skin();
        nb.reference_positions();
        nb.reference_radii();
      };

  void update_far_walls(bool rebuilt) {
    const std::size_t nw = p_.walls.size();
    if constexpr (!can_skip_walls) {
      if (active_walls_.size() != nw) {
        active_walls_.resize(nw);
        for (std::size_t w = 0; w < nw; ++w) active_walls_[w] = w;
      }
      return;
    } else {
      if (nw <= 64) {
        const bool full = rebuilt || wall_seen_.size() != nw || wall_near_.size() != sys_.size() || !wall_masks_;
        if (full) {
          wall_seen_.resize(nw);
          for (std::size_t w = 0; w < nw; ++w) {
            const auto& pl = p_.walls[w];
            wall_seen_[w] = {pl.point, pl.normal, pl.velocity, pl.half_extent};
          }
          compute_wall_masks();
        } else {
          for (std::size_t w = 0; w < nw; ++w) {
            const auto& pl = p_.walls[w];
            WallSeen& ws = wall_seen_[w];
            if (ws.point == pl.point && ws.normal == pl.normal && ws.velocity == pl.velocity && ws.half == pl.half_extent) continue;
            ws = {pl.point, pl.normal, pl.velocity, pl.half_extent};
            wall_all_ |= std::uint64_t(1) << w;  // moved by the scene: every particle until the next rebuild
          }
        }
        wall_masks_ = true;
        return;
      }
      if (wall_masks_) {  // more than 64 walls now: the loop over the walls in reach, tested anew
        wall_masks_ = false;
        wall_seen_.clear();
      }
      bool changed = false;
      if (wall_seen_.size() != nw) {
        wall_seen_.resize(nw);
        wall_far_.assign(nw, 0);
        changed = true;
        rebuilt = true;  // test every wall now
      }
      for (std::size_t w = 0; w < nw; ++w) {
        const auto& pl = p_.walls[w];
        WallSeen& ws = wall_seen_[w];
        const bool same = ws.point == pl.point && ws.normal == pl.normal && ws.velocity == pl.velocity && ws.half == pl.half_extent;
        if (rebuilt || !same) {
          ws = {pl.point, pl.normal, pl.velocity, pl.half_extent};
          const std::uint8_t far = wall_out_of_reach(w) ? 1 : 0;
          changed = changed || far != wall_far_[w];
          wall_far_[w] = far;
        }
      }
      if (changed) {
        active_walls_.clear();
        for (std::size_t w = 0; w < nw; ++w)
          if (!wall_far_[w]) active_walls_.push_back(w);
      }
    }
  }

  /// The per-particle wall masks of update_far_walls: bit w of wall_near_[i] is set when wall w is
  /// still and particle i had a clearance of at most 2 skins from it at the last rebuild (or the
  /// clearance is not a number); moving walls go to wall_all_, and so does every wall when the
  /// neighbor search has no reference positions for the current particles.
  void compute_wall_masks() {
    const std::size_t nw = p_.walls.size(), n = sys_.size();
    wall_all_ = 0;
    std::uint64_t still = 0;
    for (std::size_t w = 0; w < nw; ++w) {
      const std::uint64_t bit = std::uint64_t(1) << w;
      if ((p_.walls[w].velocity.array() == S(0)).all()) still |= bit;
      else wall_all_ |= bit;
    }
    const auto& x0 = p_.neighbor.reference_positions();
    const auto& r0 = p_.neighbor.reference_radii();
    if (x0.size() != n || r0.size() != n) {
      wall_all_ |= still;
      still = 0;
    }
    wall_near_.assign(n, 0);
    if (still == 0) return;
    const S margin = S(2) * p_.neighbor.skin();
    std::uint64_t* near = wall_near_.data();
    const auto* fl = sys_.flags.data();
    auto mask_of = [&](std::ptrdiff_t i) {
      if (fl[i] & flag::removed) return;
      std::uint64_t m = 0, left = still;
      while (left != 0) {
        const auto w = static_cast<std::size_t>(std::countr_zero(left));
        left &= left - 1;
        const S clearance = p_.walls.clearance(w, x0[i], r0[i]);
        if (!(clearance > margin)) m |= std::uint64_t(1) << w;  // a NaN keeps the wall in
      }
      near[i] = m;
    };
    const auto ni = static_cast<std::ptrdiff_t>(n);
    if (bdem::parallel_worth(ni, bdem::parallel_min_light)) {
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < ni; ++i) mask_of(i);
    } else {
      for (std::ptrdiff_t i = 0; i < ni; ++i) mask_of(i);
    }
  }

  /// Whether wall w is still and every particle that is not removed had a clearance above two
  /// skins from it at the last neighbor rebuild (see update_far_walls).
  [[nodiscard]] bool wall_out_of_reach(std::size_t w) const {
    if constexpr (!can_skip_walls) {
      return false;
    } else {
      const auto& pl = p_.walls[w];
      if (!(pl.velocity.array() == S(0)).all()) return false;
      const auto& x0 = p_.neighbor.reference_positions();
      const auto& r0 = p_.neighbor.reference_radii();
      if (x0.size() != sys_.size() || r0.size() != sys_.size()) return false;
      const S margin = S(2) * p_.neighbor.skin();
      for (std::size_t i = 0; i < sys_.size(); ++i) {
        if (sys_.flags[i] & flag::removed) continue;
        const S clearance = p_.walls.clearance(w, x0[i], r0[i]);
        if (!(clearance > margin)) return false;  // a NaN keeps the wall in
      }
      return true;
    }
  }

  /// True for a pair joined by an intact bond when the neighbor search does not filter those.
  [[nodiscard]] bool skip_bonded(Index i, Index j) const {
    if constexpr (has_bonds && !neighbor_type::handles_exclusion) return p_.bonds.excluded(i, j);
    else return false;
  }

  [[nodiscard]] S strength_factor(std::size_t b) const {
    const Index i = p_.bonds.i[b], j = p_.bonds.j[b];
    return p_.failure.strength_factor(p_.bonds.count(i), p_.bonds.count(j), p_.bonds.initial_count(i),
                                      p_.bonds.initial_count(j));
  }

  /// Force of every intact bond (on its particle i), and the bonds that exceed their strength
  /// (flagged in broken_now_, counted in flagged_). The force is stored at the bond's two
  /// entries of the incidence lists only (+F at i's, -F at j's, see force_phase); bond_force(b)
  /// reads it back from i's entry. Raw pointers: the loop body is inlined and keeps no vector
  /// headers to reload per bond.
  /// history_dt (s): the time the shear bonds' elongations advance by (see forces_at).
  void bond_phase([[maybe_unused]] S history_dt = S(0)) {
    if constexpr (bond_shear) {
      shear_bond_phase(history_dt);
      return;
    }
    const auto& B = p_.bonds;
    const auto nbonds = static_cast<std::ptrdiff_t>(B.size());
    // B.reference(b, r_i + r_j) without reading the radii when every bond has a rest length
    const bool rest = B.rest_length.size() == B.size();
    const Index* bi = B.i.data();
    const Index* bj = B.j.data();
    const std::uint8_t* alive = B.alive.data();
    const S* stiff = B.stiffness.data();
    const S* damp = B.damping.data();
    const S* rest_len = B.rest_length.data();
    const Index* slot = B.slots();
    const vec3* x = sys_.x.data();
    const vec3* v = sys_.v.data();
    const S* rad = sys_.radius.data();
    vec3* sf = slot_force_.data();
    [[maybe_unused]] const std::uint8_t* breakable = B.breakable.data();
    [[maybe_unused]] const S* comp = B.compressive_strength.data();
    [[maybe_unused]] const S* tens = B.tensile_strength.data();
    [[maybe_unused]] const S* fac = factor_.data();
    [[maybe_unused]] std::uint8_t* broken = broken_now_.data();
    std::size_t flagged = 0;
    auto one = [&](std::ptrdiff_t bb) __attribute__((always_inline)) -> std::size_t {  // 1 if bond bb exceeds its strength
      const auto b = static_cast<std::size_t>(bb);
      if (!alive[b]) {
        sf[slot[2 * b]].setZero();
        sf[slot[2 * b + 1]].setZero();
        return 0;
      }
      const Index i = bi[b], j = bj[b];
      const vec3 d = x[i] - x[j];
      const S dist = d.norm();
      const vec3 nrm = dist > S(0) ? vec3(d / dist) : vec3(0, 0, 1);
      const S ref = rest ? rest_len[b] : S(rad[i] + rad[j]);
      const S delta = ref - dist;                                    // > 0 compression
      const S rate = -(v[i] - v[j]).dot(nrm);                        // d delta / dt
      const S spring = stiff[b] * delta;
      const vec3 fb = (spring + damp[b] * rate) * nrm;
      sf[slot[2 * b]] = fb;       // on i
      sf[slot[2 * b + 1]] = -fb;  // on j
      if constexpr (can_break) {
        broken[b] = 0;
        if (breakable[b]) {
          const S lim = spring > S(0) ? comp[b] : tens[b];
          if (std::abs(spring) > lim * fac[b]) {
            broken[b] = 1;
            return 1;
          }
        }
      }
      return 0;
    };
#if BDEM_HAVE_AVX2_KERNEL
    if constexpr (std::is_same_v<S, double>) {
      if (simd_level() == SimdLevel::avx2) {
        // Four bonds per pass (bond/bond_kernel_simd.hpp), in blocks of quads; same bits.
        const detail::BondKernelArrays arr{bi, bj, alive, stiff, damp, rest_len, rest, slot, x, v, rad, sf,
                                           breakable, comp, tens, fac, broken};
        constexpr std::ptrdiff_t quads_per_block = 256;
        const std::ptrdiff_t nquads = nbonds / 4;
        const std::ptrdiff_t nblocks = (nquads + quads_per_block - 1) / quads_per_block;
        auto block = [&](std::ptrdiff_t k) -> std::size_t {
          const auto lo = static_cast<std::size_t>(k * quads_per_block);
          const auto hi = static_cast<std::size_t>(std::min(nquads, (k + 1) * quads_per_block));
          return detail::bond_quads_avx2<can_break>(arr, lo, hi);
        };
        if (bdem::parallel_worth(nbonds, bdem::parallel_min_heavy)) {
#pragma omp parallel for schedule(static) reduction(+ : flagged)
          for (std::ptrdiff_t k = 0; k < nblocks; ++k) flagged += block(k);
        } else {
          for (std::ptrdiff_t k = 0; k < nblocks; ++k) flagged += block(k);
        }
        for (std::ptrdiff_t bb = 4 * nquads; bb < nbonds; ++bb) flagged += one(bb);
        flagged_ = flagged;
        return;
      }
    }
#endif
#if defined(__SSE2__)
    if constexpr (std::is_same_v<S, double>) {
      if (simd_level() != SimdLevel::scalar) {
        // Two bonds per pass in the two lanes of SSE2 registers: the same IEEE operations in the
        // same order as one() (which the tail and other scalar types use), so the same bits; half
        // the instructions per bond, which is what limits this loop (its data fit the cache).
        const __m128d zero = _mm_setzero_pd(), unit = _mm_set1_pd(1.0), sign = _mm_set1_pd(-0.0);
        auto two = [&](std::ptrdiff_t q) __attribute__((always_inline)) -> std::size_t {
          const auto b = static_cast<std::size_t>(2 * q);
          const Index i0 = bi[b], j0 = bj[b], i1 = bi[b + 1], j1 = bj[b + 1];
          const double *xi0 = x[i0].data(), *xj0 = x[j0].data(), *xi1 = x[i1].data(), *xj1 = x[j1].data();
          const double *vi0 = v[i0].data(), *vj0 = v[j0].data(), *vi1 = v[i1].data(), *vj1 = v[j1].data();
          const __m128d dx = _mm_sub_pd(_mm_set_pd(xi1[0], xi0[0]), _mm_set_pd(xj1[0], xj0[0]));
          const __m128d dy = _mm_sub_pd(_mm_set_pd(xi1[1], xi0[1]), _mm_set_pd(xj1[1], xj0[1]));
          const __m128d dz = _mm_sub_pd(_mm_set_pd(xi1[2], xi0[2]), _mm_set_pd(xj1[2], xj0[2]));
          // |d| = sqrt((dx^2 + dy^2) + dz^2), Eigen's order
          const __m128d dist = _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz)));
          const __m128d pos = _mm_cmpgt_pd(dist, zero);  // else the normal is (0, 0, 1)
          const __m128d nx = _mm_and_pd(pos, _mm_div_pd(dx, dist));
          const __m128d ny = _mm_and_pd(pos, _mm_div_pd(dy, dist));
          const __m128d nz = _mm_or_pd(_mm_and_pd(pos, _mm_div_pd(dz, dist)), _mm_andnot_pd(pos, unit));
          const __m128d ref = rest ? _mm_loadu_pd(rest_len + b)
                                   : _mm_add_pd(_mm_set_pd(rad[i1], rad[i0]), _mm_set_pd(rad[j1], rad[j0]));
          const __m128d delta = _mm_sub_pd(ref, dist);
          const __m128d wx = _mm_sub_pd(_mm_set_pd(vi1[0], vi0[0]), _mm_set_pd(vj1[0], vj0[0]));
          const __m128d wy = _mm_sub_pd(_mm_set_pd(vi1[1], vi0[1]), _mm_set_pd(vj1[1], vj0[1]));
          const __m128d wz = _mm_sub_pd(_mm_set_pd(vi1[2], vi0[2]), _mm_set_pd(vj1[2], vj0[2]));
          const __m128d rate =  // -((wx nx + wy ny) + wz nz)
              _mm_xor_pd(sign, _mm_add_pd(_mm_add_pd(_mm_mul_pd(wx, nx), _mm_mul_pd(wy, ny)), _mm_mul_pd(wz, nz)));
          const __m128d spring = _mm_mul_pd(_mm_loadu_pd(stiff + b), delta);
          const __m128d mag = _mm_add_pd(spring, _mm_mul_pd(_mm_loadu_pd(damp + b), rate));
          alignas(16) double f[3][2], g[3][2], sp[2];
          const __m128d fx = _mm_mul_pd(mag, nx), fy = _mm_mul_pd(mag, ny), fz = _mm_mul_pd(mag, nz);
          _mm_store_pd(f[0], fx); _mm_store_pd(f[1], fy); _mm_store_pd(f[2], fz);
          _mm_store_pd(g[0], _mm_xor_pd(sign, fx)); _mm_store_pd(g[1], _mm_xor_pd(sign, fy)); _mm_store_pd(g[2], _mm_xor_pd(sign, fz));
          _mm_store_pd(sp, spring);
          std::size_t over = 0;
          for (int l = 0; l < 2; ++l) {
            const std::size_t c = b + std::size_t(l);
            vec3& fi = sf[slot[2 * c]];
            vec3& fj = sf[slot[2 * c + 1]];
            if (!alive[c]) {
              fi.setZero();
              fj.setZero();
              continue;
            }
            fi = vec3(f[0][l], f[1][l], f[2][l]);  // on i
            fj = vec3(g[0][l], g[1][l], g[2][l]);  // on j
            if constexpr (can_break) {
              broken[c] = 0;
              if (breakable[c]) {
                const S lim = sp[l] > S(0) ? comp[c] : tens[c];
                if (std::abs(sp[l]) > lim * fac[c]) {
                  broken[c] = 1;
                  ++over;
                }
              }
            }
          }
          return over;
        };
        const std::ptrdiff_t npairs = nbonds / 2;
        if (bdem::parallel_worth(nbonds, bdem::parallel_min_heavy)) {
#pragma omp parallel for schedule(static) reduction(+ : flagged)
          for (std::ptrdiff_t q = 0; q < npairs; ++q) flagged += two(q);
        } else {
          for (std::ptrdiff_t q = 0; q < npairs; ++q) flagged += two(q);
        }
        if (nbonds % 2) flagged += one(nbonds - 1);
        flagged_ = flagged;
        return;
      }
    }
#endif
    if (bdem::parallel_worth(nbonds, bdem::parallel_min_heavy)) {
#pragma omp parallel for schedule(static) reduction(+ : flagged)
      for (std::ptrdiff_t bb = 0; bb < nbonds; ++bb) flagged += one(bb);
    } else {
      for (std::ptrdiff_t bb = 0; bb < nbonds; ++bb) flagged += one(bb);
    }
    flagged_ = flagged;
  }

  /// A tangential elongation (contact history, shear bonds) one step on: xt turned into the
  /// plane normal to nrm with its length kept, then advanced by dt vt.
  [[nodiscard]] static vec3 advance_elongation(vec3 xt, const vec3& nrm, const vec3& vt, S dt) {
    return bdem::advance_elongation(xt, nrm, vt, dt);
  }

  /// bond_phase of shear bonds (bond/shear_bond_store.hpp): the normal force as for central
  /// bonds, the tangential spring and dashpot at the contact point, the torques, the advanced
  /// elongations, and the flags (1: tension or compression, 2: shear). One writer per bond.
  void shear_bond_phase(S hdt)
    requires(bond_shear)
  {
    auto& B = p_.bonds;
    const auto nbonds = static_cast<std::ptrdiff_t>(B.size());
    const bool rest = B.rest_length.size() == B.size();
    const vec3* x = sys_.x.data();
    const vec3* v = sys_.v.data();
    const vec3* w = sys_.rot.omega.data();
    const S* rad = sys_.radius.data();
    const Index* slot = B.slots();
    vec3* sf = slot_force_.data();
    vec3* st = slot_torque_.data();
    vec3* xi = B.elongation.data();
    // raw pointers: the loop body is inlined and keeps no vector headers to reload per bond
    const Index* bi = B.i.data();
    const Index* bj = B.j.data();
    const std::uint8_t* alive = B.alive.data();
    const S* stiff = B.stiffness.data();
    const S* damp = B.damping.data();
    const S* rest_len = B.rest_length.data();
    const S* kts = B.shear_stiffness.data();
    const S* cts = B.shear_damping.data();
    [[maybe_unused]] const std::uint8_t* breakable = B.breakable.data();
    [[maybe_unused]] const S* comp = B.compressive_strength.data();
    [[maybe_unused]] const S* tens = B.tensile_strength.data();
    [[maybe_unused]] const S* coh = B.cohesion.data();
    [[maybe_unused]] const S* mub = B.friction.data();
    [[maybe_unused]] const S* fac = factor_.data();
    [[maybe_unused]] std::uint8_t* broken = broken_now_.data();
    auto one = [&](std::ptrdiff_t bb) __attribute__((always_inline)) -> std::size_t {
      const auto b = static_cast<std::size_t>(bb);
      const Index si = slot[2 * b], sj = slot[2 * b + 1];
      if (!alive[b]) {
        sf[si].setZero();
        sf[sj].setZero();
        st[si].setZero();
        st[sj].setZero();
        xi[b].setZero();
        return 0;
      }
      const Index i = bi[b], j = bj[b];
      const vec3 d = x[i] - x[j];
      const S dist = d.norm();
      const vec3 nrm = dist > S(0) ? vec3(d / dist) : vec3(0, 0, 1);
      const S ri = rad[i], rj = rad[j];
      const S delta = (rest ? rest_len[b] : S(ri + rj)) - dist;  // > 0 compression
      const S rate = -(v[i] - v[j]).dot(nrm);
      const S spring = stiff[b] * delta;
      // the contact point divides the line of centres in the ratio of the radii
      const S li = dist * (ri / (ri + rj)), lj = dist - li;
      const vec3 ai = -li * nrm, aj = lj * nrm;
      const vec3 vrel = (v[i] + w[i].cross(ai)) - (v[j] + w[j].cross(aj));
      const vec3 vt = vrel - vrel.dot(nrm) * nrm;
      const vec3 xt = advance_elongation(xi[b], nrm, vt, hdt);
      xi[b] = xt;
      const vec3 fs = -kts[b] * xt;
      const vec3 ft = fs - cts[b] * vt;
      const vec3 fb = (spring + damp[b] * rate) * nrm + ft;
      sf[si] = fb;   // on i
      sf[sj] = -fb;  // on j
      st[si] = ai.cross(ft);
      st[sj] = ft.cross(aj);  // aj x (-ft)
      if constexpr (can_break) {
        broken[b] = 0;
        if (breakable[b]) {
          const S lim = spring > S(0) ? comp[b] : tens[b];
          if (std::abs(spring) > lim * fac[b]) {
            broken[b] = 1;
            return 1;
          }
          const S shear_lim = coh[b] * fac[b] + mub[b] * std::max(spring, S(0));  // >= 0
          if (fs.squaredNorm() > shear_lim * shear_lim) {
            broken[b] = 2;
            return 1;
          }
        }
      }
      return 0;
    };
    std::size_t flagged = 0;
    if (bdem::parallel_worth(nbonds, bdem::parallel_min_heavy)) {
#pragma omp parallel for schedule(static) reduction(+ : flagged)
      for (std::ptrdiff_t bb = 0; bb < nbonds; ++bb) flagged += one(bb);
    } else {
      for (std::ptrdiff_t bb = 0; bb < nbonds; ++bb) flagged += one(bb);
    }
    flagged_ = flagged;
  }

  /// Applies the breaks found in this step in increasing bond index, logs them, and updates the
  /// strength factors of the bonds that share a particle with a broken one.
  void apply_breaks(double t, std::size_t step) {
    if (flagged_ == 0) return;  // the usual step: no bond over its strength, nothing to scan
    auto& B = p_.bonds;
    const std::size_t first = break_log_.size();
    for (std::size_t b = 0; b < B.size(); ++b) {
      if (!broken_now_[b]) continue;
      const Index i = B.i[b], j = B.j[b];
      const vec3 d = sys_.x[i] - sys_.x[j];
      const S delta = B.reference(b, sys_.radius[i] + sys_.radius[j]) - d.norm();
      const S spring = B.stiffness[b] * delta;
      const bool by_shear = broken_now_[b] == 2;
      broken_now_[b] = 0;
      BreakEvent ev;
      ev.time = t;
      ev.step = step;
      ev.position = (0.5 * (sys_.x[i] + sys_.x[j])).template cast<double>();
      ev.mode = spring > S(0) ? BreakMode::compression : BreakMode::tension;
      ev.i = i;
      ev.j = j;
      ev.group = B.group[b];
      ev.force = double(spring);
      ev.strength = double((spring > S(0) ? B.compressive_strength[b] : B.tensile_strength[b]) * factor_[b]);
      if constexpr (bond_shear) {
        if (by_shear) {
          ev.mode = BreakMode::shear;
          ev.force = double(B.shear_stiffness[b] * B.elongation[b].norm());
          ev.strength = double(B.cohesion[b] * factor_[b] + B.friction[b] * std::max(spring, S(0)));
        }
      }
      break_log_.push_back(ev);
      B.kill(b);
    }
    for (std::size_t k = first; k < break_log_.size(); ++k)
      for (Index p : {break_log_[k].i, break_log_[k].j})
        B.for_each_bond_of(p, [&](Index bnd, Index) { factor_[bnd] = strength_factor(bnd); });
    // Neighbor lists that leave bonded pairs out take the new contact pairs without a rebuild.
    if constexpr (requires { p_.neighbor.pairs_unbonded(sys_, B, unbonded_); }) {
      unbonded_.clear();
      for (std::size_t k = first; k < break_log_.size(); ++k) unbonded_.emplace_back(break_log_[k].i, break_log_[k].j);
      p_.neighbor.pairs_unbonded(sys_, B, unbonded_);
    }
  }

  system_type sys_;
  Parts p_;
  std::vector<vec3> slot_force_;  // bond forces per incidence entry (on that entry's particle), see bond_phase and force_phase
  std::vector<vec3> slot_torque_; // shear bonds: their torques per incidence entry, the same way
  std::vector<vec3> pair_force_;  // half pair lists only
  // contact history (frictional laws only): elongation per listed pair, the partners it was
  // listed with (offsets per particle), the lists' signature it belongs to, the pair torques
  std::vector<vec3> shear_, pair_torque_i_, pair_torque_j_;
  std::vector<Index> hist_offset_, hist_partner_;
  std::size_t hist_sig_[3] = {0, 0, 0};
  bool hist_valid_ = false;
  S history_dt_ = 0;
  std::vector<S> factor_;
  std::vector<std::uint8_t> broken_now_;
  std::size_t flagged_ = 0;  // bonds flagged in broken_now_ by the last bond_phase()
  std::vector<BreakEvent> break_log_;
  std::vector<std::pair<Index, Index>> unbonded_;  // scratch of apply_breaks
  S dt_ = 0;
  double time_ = 0;
  std::size_t steps_ = 0;
  int max_contacts_ = 12;
  std::size_t check_every_ = 100;
  bool escape_ = false;
  vec3 escape_lo_ = vec3::Zero(), escape_hi_ = vec3::Zero();
  EscapeAction escape_action_ = EscapeAction::stop;
  std::vector<EscapeEvent> escapes_;
  bool forces_valid_ = false;
  bool counts_current_ = false;  // the contact counts (records_contact_counts) are of the current state
  std::vector<int> contact_n_, contact_walls_;
  std::vector<double> contact_sum_, contact_max_;
  std::vector<vec3> wall_partial_;
  struct WallSeen {
    vec3 point, normal, velocity, half;  // half: the half extent of a box wall (zero for a plane)
  };
  std::vector<WallSeen> wall_seen_;       // each wall as last tested by update_far_walls
  std::vector<std::uint8_t> wall_far_;    // 1: out of reach until the next rebuild or change
  std::vector<std::size_t> active_walls_; // the walls the force loop tests, increasing (more than 64 walls)
  std::vector<std::uint64_t> wall_near_;  // per particle: the still walls in its reach (at most 64 walls)
  std::uint64_t wall_all_ = 0;            // walls tested for every particle until the next rebuild
  bool wall_masks_ = false;               // the force loop uses wall_near_ | wall_all_
  ContactLoop contact_loop_ = ContactLoop::automatic;
  LoopTuner tuner_;                       // ContactLoop::automatic with half lists
};

}  // namespace bdem
