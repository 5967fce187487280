#pragma once
// RigidClusters<S>: an integrator policy for the Simulator that moves groups of particles as
// rigid bodies (stones made of spheres) and every other particle with velocity Verlet.
//
// Use (SI units throughout):
//
//   struct StoneConfig : bdem::DefaultConfig<double> {     // gravity, plane walls, Verlet lists
//     using integrator = bdem::RigidClusters<double>;
//   };
//   std::vector<std::int32_t> body_of = bdem::body_ids_from_members(sys.size(), stones);  // -1: free
//   bdem::RigidClusters<double> rc(sys, body_of, {.damping_rate = 5.0});  // prepares sys (below)
//   bdem::Simulator<StoneConfig> sim(std::move(sys), {.neighbor = ..., .contact = {k, e},
//                                                     .walls = walls, .integrator = rc});
//   const double dt = 0.5 * sim.integrator().critical_time_step(sim, 24, 8);
//   sim.set_time_step(dt, bdem::TimeStepCheck::allow_unstable);  // see "Time step" below
//   sim.run(n);
//   auto out = bdem::to_system_bodies(sim.system(), sim.integrator());  // back to particles
//
// State. Body b (RigidBody of rigid/rigid_body.hpp: centre of mass x, orientation q, velocity v,
// angular momentum L about x, principal moments I) is built from its member particles (mass
// properties of solid spheres, overlaps not subtracted). The initial v and L are the momentum
// and angular momentum of the members' velocities (v = sum m_k v_k / M, L = sum m_k d_k x
// (v_k - v) [+ sum (2/5) m_k r_k^2 omega_k when the System stores rotation]), i.e. the rigid
// motion closest to them; the constructor then writes the rigid pose and velocities back into
// the System, so the Simulator's first force evaluation already sees a consistent state. From
// then on the integrator owns the members' positions and velocities: in every step it
// overwrites them with x_k = x + R(q) b_k and v_k = v + omega x (x_k - x) (omega = I_world^-1 L;
// also written into sys.rot.omega when the System has rotation fields).
//
// Step (the Simulator calls pre_force, moves walls, computes forces at the new positions with
// the half-step velocities, then calls post_force):
//   pre_force(dt):  for each body, wrench W = (sum_k f_k, sum_k (x_k - x) x f_k [+ sum_k tau_k])
//                   from the forces of the last evaluation; kick(dt/2) with W; drift(dt) (exact
//                   translation and the symmetric free-rotor splitting of RigidBody::drift);
//                   write member x_k, v_k. Free particles: v += dt/2 f/m, x += dt v.
//   post_force(dt): for each body, W from the new forces, kick(dt/2), write member v_k.
//                   Free particles: v += dt/2 f/m.
// This is RigidBody::step (the rigid-body analogue of velocity Verlet: second order,
// symplectic and time reversible for conservative forces, one force evaluation per step) driven
// by the Simulator's force phase, and plain velocity Verlet (bitwise VelocityVerlet<S> when
// damping_rate = 0) for the free particles. Every body's wrench is summed by one thread over its
// members in increasing particle index, bodies and free particles are distributed over threads
// with one writer per particle: results are bitwise identical at any thread count.
//
// Damping (optional, damping_rate = eta >= 0, 1/s): absolute damping of v and L of every body
// (RigidBody::kick: each half kick integrates dv/dt = F/M - eta v, dL/dt = T - eta L exactly
// for the constant wrench, factor e^{-eta dt/2}) and of the velocity of every free particle in
// the same exact form. Unconditionally stable; it never limits the time step. Meant for
// sedimentation and settling (like AbsoluteDamping in velocity_verlet.hpp); set it to 0 for
// dynamics that should conserve energy.
//
// Gravity: Simulator::force_phase adds m_k g to the force of every mobile particle (inv_mass >
// 0) and the members stay mobile, so each body receives sum_k m_k g = M g at its centre of mass
// (torque sum_k m_k d_k x g = 0 up to rounding, as sum_k m_k d_k = 0). Gravity therefore acts
// exactly once; the integrator adds no body force itself.
//
// Contacts inside one body. The neighbor search does not know the bodies: pairs of members
// that overlap (a packing cut with overlaps) are evaluated like any contact. They are internal
// forces: the pair force is central and computed antisymmetrically (f_ji = -f_ij bitwise, in
// full and half lists), and the relative velocity of two members of one rigid body is
// omega x (x_i - x_j), perpendicular to the line of centres, so the dashpot part vanishes up to
// rounding. In the wrench, f_ij + f_ji cancels and (x_i - x) x f_ij + (x_j - x) x f_ji =
// (x_i - x_j) x f_ij = 0 for a central force: they cancel up to floating-point rounding of the
// sums (relative ~1e-16 of the internal force), which is harmless. They cost pair evaluations,
// add a constant to Energies::contact, and make the Simulator's NaN diagnostics list them. A
// stone cut from a packing without overlaps (e.g. a lattice at touching distance) has none. An
// exclusion filter in the neighbor search (skip pairs with the same body id) would remove the
// cost; it needs a hook in the neighbor lists (not done here).
//
// Contact damping mass (ContactMass). bdem's contact laws take the effective mass of the pair
// from the particles' inverse masses (dashpot c = 2 zeta sqrt(k m_eff)). For members that would
// be the sphere's mass, tiny against the body's, so the dashpots of stone contacts would act as
// if the stones were single spheres: damping ratio zeta sqrt(m_sphere / m_eff,body), nearly
// elastic impacts. With ContactMass::body (default) the constructor sets the members'
// inv_mass to 1/M of their body, so a stone-stone contact uses M_a M_b / (M_a + M_b) and a
// stone-wall contact M, and a central impact rebounds with about the set restitution (an impact
// off the centre, where the body's effective mass 1/(1/M + a.I^-1 a) is smaller, is somewhat
// more damped). ContactMass::particle leaves inv_mass alone. Either way sys.mass stays the sphere
// mass, so gravity, Simulator::kinetic_energy and Energies are per sphere. Note that
// Simulator::kinetic_energy (sum m_k v_k^2 / 2 over spheres) of a body is its kinetic energy
// without the members' own spin terms sum (1/5) m_k r_k^2 |omega|^2; kinetic_energy() here is the
// exact value. to_system_bodies restores the particle inverse masses.
//
// Time step. Simulator::critical_time_step bounds the frequency of particle springs against
// the lightest sphere's mass; for rigid bodies the relevant masses are the bodies' effective
// masses at their member spheres (much larger), so the Simulator's guard is conservative, by a
// factor of about sqrt(m_eff,body / m_sphere) in the step. critical_time_step(k, k_wall, Z, Z_w)
// here gives the bound of the coupled bodies: with generalised coordinates (x, theta) of all
// bodies, mass matrix M and contact c acting along J_c = (n, a x n) on each of its bodies (arm a
// from the body's centre of mass to the member's centre; the contact point differs from it
// along n, which gives no torque), the squared frequencies are the eigenvalues of
// M^-1/2 K M^-1/2 with K = sum_c k_c g_c g_c^T, equal to those of G D with G_cd = g_c^T M^-1 g_d
// (contact space) and D = diag(k_c). |G_cd| <= mu when c and d share a body (Cauchy-Schwarz),
// G_cc <= 2 mu for a body-body contact (mu for a wall contact), where
//   mu = max over bodies and member spheres k of 1/M + lambda_max([b_k]x^T diag(1/I) [b_k]x)
// (the largest inverse effective mass of any contact point in any direction, as in
// settle_on_plane.hpp; 1/m for a free particle). Gershgorin on G D, with at most Z particle
// contacts and Z_w wall contacts per body:
//   omega^2 <= W = 2 mu (Z k + Z_w k_w)     (Z > 0; mu Z_w k_w when Z = 0: bodies on walls only)
// and, with the dashpots C = sum c_c g_c g_c^T (c_c = 2 zeta sqrt(k m_law), m_law the mass the
// law sees: <= m_max/2 for a pair, m_max for a wall, m_max = 1/min inv_mass of the members and
// free particles), the damping rate gamma <= 2 mu (Z c_pair + Z_w c_wall) in the same way. For a
// damped mode the kick-drift-kick step is stable for
//   dt <= 2 / (sqrt(W + gamma^2/4) + gamma/2)   (= (2/omega)(sqrt(1 + zeta^2) - zeta))
// which decreases in both W and gamma, so the upper bounds give a safe step. Z counts sphere
// pairs in contact per body (a flat face lying on another stone has several); count them in a
// run with max_contacts_per_body(sim) and keep Z above the count. Recommended: dt = 0.5 x this
// bound, set with TimeStepCheck::allow_unstable since the Simulator's per-sphere guard would
// refuse it (the guard is still correct for free particles; the bound here includes them).
//
// Measured (tests/unit/test_rigid_clusters.cpp, Release, one core): a torque-free asymmetric
// body in the Simulator reproduces RigidBody::step bit for bit (20000 steps, |omega| dt = 0.01,
// energy error 2.1e-7, world L exact); stones of 48-56 spheres dropped on a floor (k = 1e5 N/m,
// e = 0.5, eta = 5/s) rest on the same face as settle_on_plane (same touching spheres, down
// direction within 1.5e-8 rad), floor force = weight within 4e-14; 6 stones of 35-41 spheres
// sedimented in a box (k = 3e4 N/m, eta = 20/s) reach rest at t = 1.36 s with max overlap /
// r = 3.4e-3 (bound W_total / (k r) = 5.1e-3), floor force = weight within 6e-5, coordination
// 2.3 stone-stone contacts per stone. The bound above came out at 9.0e-6 s for the floor drop
// (Z = 0, Z_w = 24, ContactMass::body: the dashpot term dominates) against 1.29e-5 s of the
// Simulator's per-sphere guard, and 2.0e-5 s against 2.3e-5 s in the sedimentation (Z = 40,
// Z_w = 16, ContactMass::particle): Gershgorin over up to Z contacts per body with the largest
// inverse effective mass is conservative (the vertical mode of a stone resting on 18 spheres
// allows ~6e-5 s), so for stones of ~50 spheres the rigid bound is not larger than the
// per-sphere one; it is the safe one for bodies with many contacts.
//
// Per-body bound (body_time_step(sim, margin)). The same stiffness matrix K = sum_c k_c g_c g_c^T,
// bounded by blocks instead of by Gershgorin: for a contact between bodies a and b,
// g_c g_c^T = (J_a, -J_b)(J_a, -J_b)^T <= 2 (J_a J_a^T (+) J_b J_b^T) (Loewner order), so
// K <= blockdiag_a(K_a) with K_a = sum over a's pair contacts 2 k J J^T + sum over its wall
// contacts k_w J J^T, and omega^2 <= max_a lambda_max(M_a^-1/2 K_a M_a^-1/2) (6 x 6 per body,
// M_a = diag(M, I); a free particle: (2 k n_pairs + k_w n_walls) / m). The dashpots give gamma
// in the same way; the step formula is the one above. The contacts counted are those closer to
// touching than `margin` at their current normals (BodyVerletList pairs inside a body are never
// contacts), and each body gets one more pair and wall contact at its worst point
// (mu (2 k + k_w) by Weyl's inequality). Unlike the Gershgorin bound it does not assume Z
// contacts at the worst point in the worst direction: for the oedometer's stones it is 1.8-3.5x
// larger in the sedimentation (27-100 spheres per stone), 3.5-7x in the compaction stages (tests/unit/test_rigid_clusters.cpp: 3.1x on 6 stacked stones, stable with elastic
// contacts at the bound, blowing up at 6x). It holds while no contact beyond the margin forms:
// recompute it often enough, with a margin covering the relative motion in between (the
// oedometer: every rest check, margin = skin + 2 (v_max T + g T^2 / 2) for T the check interval).
//
// With a frictional contact law (contact/coulomb_spring_dashpot.hpp) each contact also adds two
// tangential springs k_t (and dashpots) acting at the contact point, arm x_i - r_i n from the
// body's centre, to K_a in the same way, and the extra contact's allowance counts them at a
// point r_max beyond the farthest member centre.
//
// Particles flagged removed by the escape check keep their place in their body (the body goes
// on; the removed sphere no longer feels forces); use EscapeAction::stop with rigid bodies.
#include <bdem/core/error.hpp>
#include <bdem/core/parallel.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>
#include <bdem/neighbor/cell_grid.hpp>
#include <bdem/neighbor/verlet_list.hpp>
#include <bdem/rigid/rigid_body.hpp>
#include <bdem/integrator/velocity_verlet.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdem {

/// Which mass the contact law's dashpot sees for a member sphere (file comment).
enum class ContactMass {
  body,      ///< members' inv_mass = 1 / (mass of their body) (default)
  particle,  ///< members' inv_mass left at 1 / (sphere mass)
};

/// Options of RigidClusters.
struct RigidClusterOptions {
  double damping_rate = 0;                  ///< eta, 1/s, >= 0: absolute damping of bodies and free particles
  ContactMass contact_mass = ContactMass::body;
};

/// Body ids per particle (-1: free) from lists of member indices, list s getting id s. Throws
/// InvalidParameter for an index beyond n_particles or a particle listed twice.
inline std::vector<std::int32_t> body_ids_from_members(std::size_t n_particles,
                                                       const std::vector<std::vector<Index>>& bodies) {
  std::vector<std::int32_t> id(n_particles, -1);
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (Index i : bodies[b]) {
      if (i >= n_particles)
        throw InvalidParameter("invalid parameter 'bodies[" + std::to_string(b) + "]': index " + std::to_string(i) +
                               " beyond the " + std::to_string(n_particles) + " particles");
      if (id[i] != -1)
        throw InvalidParameter("invalid parameter 'bodies': particle " + std::to_string(i) + " is in bodies " +
                               std::to_string(id[i]) + " and " + std::to_string(b));
      id[i] = std::int32_t(b);
    }
  return id;
}

template <class S>
class RigidClusters {
 public:
  using scalar = S;
  using Vec = Eigen::Vector3d;
  static constexpr int order = 2;

  /// No bodies: every particle is free (velocity Verlet).
  RigidClusters() = default;

  /// Bodies of the particles of `sys` with body_of[i] = the body id (>= 0) of particle i, or
  /// -1 for a free particle. Ids need not be contiguous; bodies are ordered by increasing id.
  /// Members must be mobile (inv_mass > 0) and not removed. Writes the rigid pose and velocities
  /// (file comment) and, with ContactMass::body, the members' inverse masses into `sys`. Throws
  /// InvalidParameter naming the parameter.
  template <bool R>
  RigidClusters(System<S, R>& sys, const std::vector<std::int32_t>& body_of, RigidClusterOptions opt = {}) {
    if (body_of.size() != sys.size())
      throw InvalidParameter("invalid parameter 'body_of': " + std::to_string(body_of.size()) + " ids for " +
                             std::to_string(sys.size()) + " particles");
    if (!(opt.damping_rate >= 0) || !std::isfinite(opt.damping_rate))
      throw_invalid("damping_rate", opt.damping_rate, ">= 0 and finite", "1/s");
    eta_ = opt.damping_rate;
    contact_mass_ = opt.contact_mass;
    body_of_ = body_of;
    std::vector<std::int32_t> ids;
    for (std::size_t i = 0; i < sys.size(); ++i) {
      const std::int32_t b = body_of[i];
      if (b < -1) throw InvalidParameter("invalid parameter 'body_of[" + std::to_string(i) + "]': " + std::to_string(b) + ", must be >= 0 or -1 (free)");
      if (b < 0) continue;
      if (!(sys.inv_mass[i] > S(0)) || (sys.flags[i] & flag::removed))
        throw InvalidParameter("invalid parameter 'body_of[" + std::to_string(i) + "]': particle " + std::to_string(i) +
                               " is fixed or removed and cannot be a member of a rigid body");
      ids.push_back(b);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    ids_ = ids;
    const std::size_t nb = ids_.size();
    internal_.assign(sys.size(), -1);
    std::vector<std::size_t> count(nb, 0);
    for (std::size_t i = 0; i < sys.size(); ++i) {
      if (body_of[i] < 0) {
        free_.push_back(Index(i));
        continue;
      }
      const auto b = std::size_t(std::lower_bound(ids_.begin(), ids_.end(), body_of[i]) - ids_.begin());
      internal_[i] = std::int32_t(b);
      ++count[b];
    }
    begin_.assign(nb + 1, 0);
    for (std::size_t b = 0; b < nb; ++b) begin_[b + 1] = begin_[b] + count[b];
    members_.resize(begin_[nb]);
    std::vector<std::size_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < sys.size(); ++i)
      if (internal_[i] >= 0) members_[fill[std::size_t(internal_[i])]++] = Index(i);  // ascending per body

    particle_inv_mass_.assign(members_.size(), S(0));
    bodies_.resize(nb);
    wrench_.assign(nb, Wrench{});
    for (std::size_t b = 0; b < nb; ++b) {
      std::vector<Vec> x;
      std::vector<double> r, m;
      for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) {
        const Index i = members_[k];
        x.push_back(sys.x[i].template cast<double>());
        r.push_back(double(sys.radius[i]));
        m.push_back(double(sys.mass[i]));
        particle_inv_mass_[k] = sys.inv_mass[i];
      }
      RigidBody body(x, r, m);
      // Momentum and angular momentum of the members' velocities.
      Vec P = Vec::Zero();
      for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) P += m[k - begin_[b]] * sys.v[members_[k]].template cast<double>();
      const Vec vc = P / body.mass();
      Vec L = Vec::Zero();
      for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) {
        const Index i = members_[k];
        const double mk = m[k - begin_[b]];
        L += mk * (x[k - begin_[b]] - body.position()).cross(sys.v[i].template cast<double>() - vc);
        if constexpr (R) L += (0.4 * mk * r[k - begin_[b]] * r[k - begin_[b]]) * sys.rot.omega[i].template cast<double>();
      }
      body.set_velocity(vc);
      body.set_angular_momentum(L);
      body.set_damping_rate(eta_);
      bodies_[b] = std::move(body);
      write_members(sys, b, true);
      if (contact_mass_ == ContactMass::body)
        for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) sys.inv_mass[members_[k]] = S(1.0 / bodies_[b].mass());
    }
  }

  // ---- bodies ----------------------------------------------------------------------------

  [[nodiscard]] std::size_t body_count() const { return bodies_.size(); }
  /// Body b (0 <= b < body_count(), in increasing id order).
  [[nodiscard]] const RigidBody& body(std::size_t b) const { return bodies_[b]; }
  /// Mutable body b (e.g. to set a velocity); call sync(sys) afterwards to write the members.
  RigidBody& mutable_body(std::size_t b) { return bodies_[b]; }
  /// The id (as given to the constructor) of body b.
  [[nodiscard]] std::int32_t body_id(std::size_t b) const { return ids_[b]; }
  /// Members of body b: particle indices, ascending; body(b).body_positions()[k] belongs to members(b)[k].
  [[nodiscard]] std::vector<Index> members(std::size_t b) const {
    return {members_.begin() + std::ptrdiff_t(begin_[b]), members_.begin() + std::ptrdiff_t(begin_[b + 1])};
  }
  /// The body id given for every particle (-1: free).
  [[nodiscard]] const std::vector<std::int32_t>& body_of() const { return body_of_; }
  /// Index b of the body of particle i, or -1 for a free particle.
  [[nodiscard]] std::int32_t body_index(Index i) const { return internal_.empty() ? -1 : internal_[i]; }
  /// Free particles, ascending.
  [[nodiscard]] const std::vector<Index>& free_particles() const { return free_; }
  /// Wrench on body b from the last force evaluation seen by the integrator (post_force).
  [[nodiscard]] const Wrench& wrench(std::size_t b) const { return wrench_[b]; }
  [[nodiscard]] double damping_rate() const { return eta_; }
  [[nodiscard]] ContactMass contact_mass() const { return contact_mass_; }
  /// Inverse mass (1/kg) member particle i had before the constructor (1/sphere mass).
  [[nodiscard]] S particle_inv_mass(Index i) const {
    const std::int32_t b = body_index(i);
    if (b < 0) throw InvalidParameter("particle_inv_mass: particle " + std::to_string(i) + " is free");
    const auto it = std::lower_bound(members_.begin() + std::ptrdiff_t(begin_[b]), members_.begin() + std::ptrdiff_t(begin_[b + 1]), i);
    return particle_inv_mass_[std::size_t(it - members_.begin())];
  }

  /// Sets the damping rate eta (1/s, >= 0) of bodies and free particles.
  void set_damping_rate(double eta) {
    if (!(eta >= 0) || !std::isfinite(eta)) throw_invalid("damping_rate", eta, ">= 0 and finite", "1/s");
    eta_ = eta;
    for (auto& b : bodies_) b.set_damping_rate(eta);
  }

  /// Homogeneous contraction of the positions about `centre` (m) at `rate` (1/s; > 0 contracts,
  /// < 0 expands, 0 switches it off, the default): in every step, after the drift, each body's
  /// centre of mass and each free particle's position x becomes centre + (1 - rate dt)(x -
  /// centre); velocities, orientations and the bodies' shapes are left alone (the map moves the
  /// bodies, the velocities are those relative to it). Stones of a fixed size in a box whose
  /// walls move with velocity -rate (p - centre) (p the wall's point) then see the same geometry,
  /// scaled by the box size, as stones growing at the rate `rate` in a fixed box: the inflation
  /// of the oedometer scene (scenes/oedometer.hpp). Throws InvalidParameter for a non-finite rate
  /// or centre.
  void set_affine_contraction(double rate, const Vec& centre) {
    if (!std::isfinite(rate)) throw_invalid("affine contraction rate", rate, "finite", "1/s");
    if (!centre.allFinite()) throw InvalidParameter("invalid parameter 'affine contraction centre': not finite");
    affine_rate_ = rate;
    affine_centre_ = centre;
  }
  [[nodiscard]] double affine_contraction_rate() const { return affine_rate_; }
  [[nodiscard]] const Vec& affine_contraction_centre() const { return affine_centre_; }

  /// Writes the pose and velocities of every body into its members (after mutable_body()).
  template <class Sys>
  void sync(Sys& s) const {
    for (std::size_t b = 0; b < bodies_.size(); ++b) write_members(s, b, true);
  }

  /// Kinetic energy of the bodies (translation + rotation, exact), J.
  [[nodiscard]] double body_kinetic_energy() const {
    double e = 0;
    for (const auto& b : bodies_) e += b.kinetic_energy();
    return e;
  }
  /// Exact kinetic energy: bodies plus free particles (m v^2 / 2 with m = sys.mass), J.
  template <class Sys>
  [[nodiscard]] double kinetic_energy(const Sys& s) const {
    double e = body_kinetic_energy();
    for (Index i : free_)
      if (s.inv_mass[i] > S(0)) e += 0.5 * double(s.mass[i]) * double(s.v[i].squaredNorm());
    return e;
  }

  // ---- Integrator hooks ---------------------------------------------------------------------
  // The Integrator concept calls the hooks on a const object; the body state is mutable.

  template <class Sys>
  void pre_force(Sys& s, S dt) const {
    const double h = 0.5 * double(dt);
    const auto nb = static_cast<std::ptrdiff_t>(bodies_.size());
    // bodies in parallel when their members are many (the work per body is over its members)
    const bool par_bodies = bdem::parallel_worth(std::ptrdiff_t(members_.size()), bdem::parallel_min_heavy);
    bdem::parallel_for(nb, par_bodies ? 1 : nb + 1, [&](std::ptrdiff_t bb) {
      const auto b = std::size_t(bb);
      wrench_[b] = sum_wrench(s, b);
      bodies_[b].kick(wrench_[b], h);
      bodies_[b].drift(double(dt));
      if (affine_rate_ != 0) bodies_[b].set_position(affine_centre_ + (1 - affine_rate_ * double(dt)) * (bodies_[b].position() - affine_centre_));
      write_members(s, b, true);
    });
    const S hs = S(0.5) * dt;
    update_free_factors(hs);
    const auto nf = static_cast<std::ptrdiff_t>(free_.size());
    if (eta_ > 0) {
      const S a = free_a_, c = free_b_;
      bdem::parallel_for(nf, bdem::parallel_min_light, [&](std::ptrdiff_t k) {
        const Index i = free_[std::size_t(k)];
        if (!(s.inv_mass[i] > S(0))) return;
        s.v[i] = a * s.v[i] + (c * s.inv_mass[i]) * s.f[i];
        s.x[i] += dt * s.v[i];
        if constexpr (Sys::has_rotation) s.rot.omega[i] = a * s.rot.omega[i] + (c * s.rot.inv_inertia[i]) * s.rot.torque[i];
      });
    } else {
      bdem::parallel_for(nf, bdem::parallel_min_light, [&](std::ptrdiff_t k) {
        const Index i = free_[std::size_t(k)];
        s.v[i] += (hs * s.inv_mass[i]) * s.f[i];
        s.x[i] += dt * s.v[i];
        detail::kick_spin(s, i, hs);
      });
    }
    if (free_.empty() && bodies_.empty()) {
      // a default-constructed RigidClusters used on a System: all particles are free
      const auto n = static_cast<std::ptrdiff_t>(s.size());
      bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
        s.v[i] += (hs * s.inv_mass[i]) * s.f[i];
        s.x[i] += dt * s.v[i];
        detail::kick_spin(s, i, hs);
      });
    }
    if (affine_rate_ != 0) {
      const S f = S(1 - affine_rate_ * double(dt));
      const Vec3<S> c = affine_centre_.template cast<S>();
      const bool all = free_.empty() && bodies_.empty();
      const auto n = static_cast<std::ptrdiff_t>(all ? s.size() : free_.size());
      bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t k) {
        const Index i = all ? Index(k) : free_[std::size_t(k)];
        if (s.inv_mass[i] > S(0)) s.x[i] = c + f * (s.x[i] - c);
      });
    }
  }

  template <class Sys>
  void post_force(Sys& s, S dt) const {
    const double h = 0.5 * double(dt);
    const auto nb = static_cast<std::ptrdiff_t>(bodies_.size());
    const bool par_bodies = bdem::parallel_worth(std::ptrdiff_t(members_.size()), bdem::parallel_min_heavy);
    bdem::parallel_for(nb, par_bodies ? 1 : nb + 1, [&](std::ptrdiff_t bb) {
      const auto b = std::size_t(bb);
      wrench_[b] = sum_wrench(s, b);
      bodies_[b].kick(wrench_[b], h);
      write_members(s, b, false);
    });
    const S hs = S(0.5) * dt;
    update_free_factors(hs);
    const auto nf = static_cast<std::ptrdiff_t>(free_.size());
    if (eta_ > 0) {
      const S a = free_a_, c = free_b_;
      bdem::parallel_for(nf, bdem::parallel_min_light, [&](std::ptrdiff_t k) {
        const Index i = free_[std::size_t(k)];
        if (!(s.inv_mass[i] > S(0))) return;
        s.v[i] = a * s.v[i] + (c * s.inv_mass[i]) * s.f[i];
        if constexpr (Sys::has_rotation) s.rot.omega[i] = a * s.rot.omega[i] + (c * s.rot.inv_inertia[i]) * s.rot.torque[i];
      });
    } else {
      bdem::parallel_for(nf, bdem::parallel_min_light, [&](std::ptrdiff_t k) {
        const Index i = free_[std::size_t(k)];
        s.v[i] += (hs * s.inv_mass[i]) * s.f[i];
        detail::kick_spin(s, i, hs);
      });
    }
    if (free_.empty() && bodies_.empty()) {
      const auto n = static_cast<std::ptrdiff_t>(s.size());
      bdem::parallel_for(n, bdem::parallel_min_light, [&](std::ptrdiff_t i) {
        s.v[i] += (hs * s.inv_mass[i]) * s.f[i];
        detail::kick_spin(s, i, hs);
      });
    }
  }

  // ---- time step ---------------------------------------------------------------------------

  /// Largest inverse effective mass mu (1/kg) of any contact point of any body in any direction
  /// (and 1/m of the free mobile particles of `s`); see the file comment.
  template <class Sys>
  [[nodiscard]] double max_inverse_effective_mass(const Sys& s) const {
    double mu = 0;
    for (const auto& body : bodies_) mu = std::max(mu, body_inverse_effective_mass(body));
    if (bodies_.empty() && free_.empty()) {
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s.inv_mass[i] > S(0)) mu = std::max(mu, 1.0 / double(s.mass[i]));
    }
    for (Index i : free_)
      if (s.inv_mass[i] > S(0)) mu = std::max(mu, 1.0 / double(s.mass[i]));
    return mu;
  }

  /// Stable time step (s) of the coupled bodies and free particles of `s` (file comment):
  /// contact stiffness k (N/m) and damping ratio zeta of particle contacts, k_wall and
  /// zeta_wall of wall contacts, at most max_contacts particle contacts (sphere pairs) and
  /// max_wall_contacts wall contacts per body.
  template <class Sys>
  [[nodiscard]] double critical_time_step(const Sys& s, double k, double k_wall, int max_contacts, int max_wall_contacts,
                                          double zeta = 0, double zeta_wall = 0) const {
    require_range("max_contacts", max_contacts, 0, 1 << 30);
    require_range("max_wall_contacts", max_wall_contacts, 0, 1 << 30);
    if (!(k >= 0) || !(k_wall >= 0)) throw_invalid("stiffness", std::min(k, k_wall), ">= 0", "N/m");
    const double mu = max_inverse_effective_mass(s);
    if (!(mu > 0)) return std::numeric_limits<double>::infinity();
    double inv_min = std::numeric_limits<double>::infinity();  // smallest inverse mass the laws see
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.inv_mass[i] > S(0)) inv_min = std::min(inv_min, double(s.inv_mass[i]));
    const double m_max = 1.0 / inv_min;
    const double Z = max_contacts, Zw = max_wall_contacts;
    const double c_pair = 2 * zeta * std::sqrt(k * 0.5 * m_max), c_wall = 2 * zeta_wall * std::sqrt(k_wall * m_max);
    double W, gamma;
    if (Z > 0) {
      W = 2 * mu * (Z * k + Zw * k_wall);
      gamma = 2 * mu * (Z * c_pair + Zw * c_wall);
    } else {
      W = mu * Zw * k_wall;
      gamma = mu * Zw * c_wall;
    }
    if (!(W > 0)) return std::numeric_limits<double>::infinity();
    return 2.0 / (std::sqrt(W + 0.25 * gamma * gamma) + 0.5 * gamma);
  }

  /// critical_time_step with the stiffness and damping ratio of the simulator's contact law and
  /// the stiffest wall (0 without walls).
  template <class Sim>
  [[nodiscard]] double critical_time_step(const Sim& sim, int max_contacts, int max_wall_contacts) const {
    double kw = 0, zw = 0;
    if constexpr (Sim::has_walls) {
      kw = double(sim.walls().max_stiffness());
      zw = double(sim.walls().max_damping_ratio());
    }
    return critical_time_step(sim.system(), double(sim.contact().stiffness()), kw, max_contacts, max_wall_contacts,
                              double(sim.contact().damping_ratio()), zw);
  }

  /// Per-body stable time step (s) of the current configuration (file comment, "Per-body
  /// bound"): the contacts counted are the sphere pairs and sphere-wall pairs closer than
  /// `margin` (m, >= 0) to touching, each at its current normal, plus one more contact of the
  /// worst kind per body (allowance). Needs plane walls (operator[] with point, normal, law).
  /// If `counted` is given, it receives the largest numbers of pair and wall contacts of one
  /// body that the bound counted (those within `margin`; never fewer than the touching ones).
  template <class Sim, class Counts = std::nullptr_t>
  [[nodiscard]] double body_time_step(const Sim& sim, double margin, Counts* counted = nullptr) const {
    if (!(margin >= 0) || !std::isfinite(margin)) throw_invalid("margin", margin, ">= 0 and finite", "m");
    const auto& s = sim.system();
    // a frictional law (contact/coulomb_spring_dashpot.hpp): the normal spring k and, at the
    // contact point, two tangential springs k_t with their dashpots in the same bound
    constexpr bool tangential = requires { requires Sim::contact_type::tangential; };
    double k, kt = 0;
    if constexpr (tangential) {
      k = double(sim.contact().normal_stiffness());
      kt = double(sim.contact().tangential_stiffness());
    } else {
      k = double(sim.contact().stiffness());
    }
    const double zeta = double(sim.contact().damping_ratio());
    double kw_max = 0, zw_max = 0;
    if constexpr (Sim::has_walls) {
      kw_max = double(sim.walls().max_stiffness());
      zw_max = double(sim.walls().max_damping_ratio());
    }
    const std::size_t n = s.size();
    if (n == 0) return std::numeric_limits<double>::infinity();
    detail::CellGrid<S> grid;
    grid.build(s.x, S(2) * s.max_radius() + S(margin));
    double inv_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      if (s.inv_mass[i] > S(0)) inv_min = std::min(inv_min, double(s.inv_mass[i]));
    const double m_max = 1.0 / inv_min;
    const double r_max = double(s.max_radius());
    // allowance: one more pair and one more wall contact at the worst point of a body
    const double c_pair_max = 2 * zeta * (std::sqrt(k * 0.5 * m_max) + 2 * std::sqrt(kt * 0.5 * m_max)),
                 c_wall_max = 2 * zw_max * std::sqrt(kw_max * m_max);
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    const std::size_t nb = bodies_.size();
    std::vector<double> W(nb + free_.size(), 0.0), G(nb + free_.size(), 0.0);
    std::vector<std::size_t> npair(nb, 0), nwall(nb, 0);
    auto near = [&](Index i, std::int32_t own, auto&& pair, auto&& wall) {
      const Vec xi = s.x[i].template cast<double>();
      const double ri = double(s.radius[i]);
      grid.for_each_near(i, [&](Index j) {
        if (j == i || (s.flags[j] & flag::removed) || (own >= 0 && body_index(j) == own)) return;
        const Vec d = xi - s.x[j].template cast<double>();
        const double reach = ri + double(s.radius[j]) + margin, r2 = d.squaredNorm();
        if (!(r2 < reach * reach)) return;
        const double dist = std::sqrt(r2);
        pair(dist > 0 ? Vec(d / dist) : Vec(0, 0, 1), j);
      });
      if constexpr (Sim::has_walls)
        for (std::size_t w = 0; w < sim.walls().size(); ++w) {
          const auto& walls = sim.walls();
          const double gap = double(walls.clearance(w, s.x[i], s.radius[i]));
          if (gap < margin)
            wall(walls.contact_normal(w, s.x[i]).template cast<double>(), double(walls[w].law.stiffness()),
                 double(walls[w].law.damping_ratio()));
        }
    };
    bdem::parallel_for(std::ptrdiff_t(nb), 1, [&](std::ptrdiff_t bb) {
      const auto b = std::size_t(bb);
      const RigidBody& body = bodies_[b];
      const Eigen::Matrix3d Rt = body.rotation().transpose();
      const Vec c = body.position(), Dh = body.principal_moments().cwiseInverse().cwiseSqrt();
      const double sm = 1.0 / std::sqrt(body.mass());
      Mat6 A = Mat6::Zero(), C = Mat6::Zero();
      for (std::size_t kk = begin_[b]; kk < begin_[b + 1]; ++kk) {
        const Index i = members_[kk];
        if (s.flags[i] & flag::removed) continue;
        const Vec arm = s.x[i].template cast<double>() - c;
        const double imi = double(s.inv_mass[i]);
        auto u_of = [&](const Vec& nrm) {
          Vec6 u;
          u.template head<3>() = sm * nrm;
          u.template tail<3>() = Dh.cwiseProduct(Rt * arm.cross(nrm));
          return u;
        };
        const double ri = double(s.radius[i]);
        near(
            i, std::int32_t(b),
            [&](const Vec& nrm, Index j) {
              const Vec6 u = u_of(nrm);
              const double ims = imi + double(s.inv_mass[j]);
              const double cp = ims > 0 ? 2 * zeta * std::sqrt(k / ims) : 0.0;
              ++npair[b];
              A.noalias() += (2 * k) * u * u.transpose();  // (g_a - g_b)(g_a - g_b)^T <= 2 (g_a g_a^T + g_b g_b^T)
              C.noalias() += (2 * cp) * u * u.transpose();
              if constexpr (tangential) {
                // two tangent directions, acting at the contact point arm - r_i n
                const Vec t1 = nrm.unitOrthogonal(), t2 = nrm.cross(t1);
                const Vec at = arm - ri * nrm;
                const double cpt = ims > 0 ? 2 * zeta * std::sqrt(kt / ims) : 0.0;
                for (const Vec& t : {t1, t2}) {
                  Vec6 ut;
                  ut.template head<3>() = sm * t;
                  ut.template tail<3>() = Dh.cwiseProduct(Rt * at.cross(t));
                  A.noalias() += (2 * kt) * ut * ut.transpose();
                  C.noalias() += (2 * cpt) * ut * ut.transpose();
                }
              }
            },
            [&](const Vec& nrm, double kw, double zw) {
              const Vec6 u = u_of(nrm);
              ++nwall[b];
              A.noalias() += kw * u * u.transpose();
              C.noalias() += (imi > 0 ? 2 * zw * std::sqrt(kw / imi) : 0.0) * u * u.transpose();
            });
      }
      Eigen::SelfAdjointEigenSolver<Mat6> es;
      const double mu = body_inverse_effective_mass(body);
      es.compute(A, Eigen::EigenvaluesOnly);
      // the tangential springs of the extra contact act at a contact point, up to r_max beyond
      // the farthest member centre
      const double reach = body.max_member_distance() + r_max;
      const double mu_t = 1.0 / body.mass() + reach * reach * body.principal_moments().cwiseInverse().maxCoeff();
      W[b] = std::max(es.eigenvalues()[5], 0.0) * (1 + 1e-12) + mu * (2 * k + kw_max) + mu_t * 4 * kt;
      es.compute(C, Eigen::EigenvaluesOnly);
      G[b] = std::max(es.eigenvalues()[5], 0.0) * (1 + 1e-12) + (tangential ? std::max(mu, mu_t) : mu) * (2 * c_pair_max + c_wall_max);
    });
    for (std::size_t f = 0; f < free_.size(); ++f) {
      const Index i = free_[f];
      if (!(s.inv_mass[i] > S(0)) || (s.flags[i] & flag::removed)) continue;
      const double im = 1.0 / double(s.mass[i]);
      // a free sphere's tangential springs act on its translation and spin: 3.5 / m per direction
      double kk = 2 * (k + 7 * kt) + kw_max, cc = 2 * c_pair_max + c_wall_max;  // allowance
      near(
          i, -1,
          [&](const Vec&, Index j) {
            const double ims = double(s.inv_mass[i]) + double(s.inv_mass[j]);
            kk += 2 * (k + 7 * kt);
            cc += ims > 0 ? 4 * zeta * (std::sqrt(k / ims) + 2 * 3.5 * std::sqrt(kt / ims)) : 0.0;
          },
          [&](const Vec&, double kw, double zw) {
            kk += kw;
            cc += 2 * zw * std::sqrt(kw / double(s.inv_mass[i]));
          });
      W[nb + f] = im * kk;
      G[nb + f] = im * cc;
    }
    if constexpr (!std::is_same_v<Counts, std::nullptr_t>)
      if (counted && nb > 0) {
        counted->max_particle_contacts = *std::max_element(npair.begin(), npair.end());
        counted->max_wall_contacts = *std::max_element(nwall.begin(), nwall.end());
      }
    const double Wm = *std::max_element(W.begin(), W.end()), gm = *std::max_element(G.begin(), G.end());
    if (!(Wm > 0)) return std::numeric_limits<double>::infinity();
    return 2.0 / (std::sqrt(Wm + 0.25 * gm * gm) + 0.5 * gm);
  }

  /// Largest speed (m/s) of any member sphere centre of any body (|v| + |omega| x the largest
  /// member distance) or free particle.
  template <class Sys>
  [[nodiscard]] double max_point_speed(const Sys& s) const {
    double v = 0;
    for (const auto& b : bodies_) v = std::max(v, b.velocity().norm() + b.angular_velocity().norm() * b.max_member_distance());
    for (Index i : free_) v = std::max(v, double(s.v[i].norm()));
    return v;
  }

 private:
  static double body_inverse_effective_mass(const RigidBody& body) {
    const Vec Dinv = body.principal_moments().cwiseInverse();
    double best = 0;
    for (const Vec& bk : body.body_positions()) {
      Eigen::Matrix3d X;  // [b]x
      X << 0, -bk.z(), bk.y(), bk.z(), 0, -bk.x(), -bk.y(), bk.x(), 0;
      const Eigen::Matrix3d C = X.transpose() * Dinv.asDiagonal() * X;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C, Eigen::EigenvaluesOnly);
      best = std::max(best, std::max(es.eigenvalues()[2], 0.0));
    }
    const double R = body.max_member_distance();
    return 1.0 / body.mass() + std::min(best * (1 + 1e-12), R * R * Dinv[0]);
  }

  template <class Sys>
  Wrench sum_wrench(const Sys& s, std::size_t b) const {
    Wrench w;
    const Vec c = bodies_[b].position();
    for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) {
      const Index i = members_[k];
      const Vec f = s.f[i].template cast<double>();
      w.force += f;
      w.torque += (s.x[i].template cast<double>() - c).cross(f);
      if constexpr (Sys::has_rotation) w.torque += s.rot.torque[i].template cast<double>();
    }
    return w;
  }

  template <class Sys>
  void write_members(Sys& s, std::size_t b, bool positions) const {
    const RigidBody& body = bodies_[b];
    const Eigen::Matrix3d Rm = body.rotation();
    const Vec x = body.position(), v = body.velocity(), w = body.angular_velocity();
    const auto& bp = body.body_positions();
    for (std::size_t k = begin_[b]; k < begin_[b + 1]; ++k) {
      const Index i = members_[k];
      const Vec arm = Rm * bp[k - begin_[b]];
      if (positions) s.x[i] = (x + arm).template cast<S>();
      s.v[i] = (v + w.cross(arm)).template cast<S>();
      if constexpr (Sys::has_rotation) s.rot.omega[i] = w.template cast<S>();
    }
  }

  void update_free_factors(S hs) const {
    if (!(eta_ > 0)) return;
    if (hs != free_h_ || eta_ != free_eta_) {
      free_h_ = hs;
      free_eta_ = eta_;
      free_a_ = S(std::exp(-eta_ * double(hs)));
      free_b_ = S(-std::expm1(-eta_ * double(hs)) / eta_);
    }
  }

  mutable std::vector<RigidBody> bodies_;
  mutable std::vector<Wrench> wrench_;
  std::vector<std::int32_t> ids_;
  std::vector<std::int32_t> body_of_;
  std::vector<std::int32_t> internal_;
  std::vector<std::size_t> begin_{0};
  std::vector<Index> members_;
  std::vector<S> particle_inv_mass_;
  std::vector<Index> free_;
  double eta_ = 0;
  double affine_rate_ = 0;
  Vec affine_centre_ = Vec::Zero();
  ContactMass contact_mass_ = ContactMass::body;
  mutable S free_h_ = 0, free_a_ = 1, free_b_ = 0;
  mutable double free_eta_ = 0;
};

/// The particles of a rigid-body run, ready to become bonded granular solids again.
template <class S, bool R>
struct RigidExport {
  System<S, R> system;              ///< final positions (rigid poses) and velocities; inv_mass restored to 1/mass; field "body" = body id (-1 free)
  std::vector<std::int32_t> body_of;///< body id per particle (-1: free), as given to RigidClusters
};

/// Copies `sys` (the Simulator's system after a run with `rc`), restores the members' particle
/// inverse masses (ContactMass::body changed them) and records the body id of every particle,
/// both in body_of and as the scalar field "body".
template <class S, bool R>
RigidExport<S, R> to_system_bodies(const System<S, R>& sys, const RigidClusters<S>& rc) {
  RigidExport<S, R> out{sys, rc.body_of()};
  if (out.body_of.size() != sys.size())
    out.body_of.assign(sys.size(), -1);  // a default-constructed RigidClusters: all free
  auto& fld = out.system.field("body");
  for (std::size_t i = 0; i < sys.size(); ++i) {
    fld[i] = S(out.body_of[i]);
    if (out.body_of[i] >= 0 && !(sys.flags[i] & flag::removed)) out.system.inv_mass[i] = rc.particle_inv_mass(Index(i));
  }
  return out;
}

/// Half Verlet lists (neighbor/verlet_list.hpp) that leave out the pairs of two members of one
/// rigid body: their forces are internal and cancel in the body's wrench (file comment,
/// "Contacts inside one body"), so evaluating them only costs time. For a stone cut from a dense
/// packing they are nearly all the listed pairs (~6 per sphere against well under 1 to other
/// stones), so this list removes most of the pair work of a rigid-body run. body_of as given to
/// RigidClusters (-1: free; free particles are never excluded). The motion differs from plain
/// lists only by the rounding of the internal forces' sums, and Energies::contact no longer
/// contains the internal overlaps.
template <class S>
class BodyVerletList : public VerletList<S, true> {
 public:
  /// exclude = false lists the same pairs in the same order as HalfVerletList (bitwise the same run).
  BodyVerletList(S skin, std::vector<std::int32_t> body_of, bool exclude = true)
      : VerletList<S, true>(skin), excl_{std::move(body_of), exclude} {}

  template <class Sys, class Excl = NoBonds>
  bool update(const Sys& s, const Excl& = {}) {
    if (excl_.body_of.size() != s.size())
      throw InvalidParameter("invalid parameter 'body_of' of BodyVerletList: " + std::to_string(excl_.body_of.size()) +
                             " ids for " + std::to_string(s.size()) + " particles");
    return VerletList<S, true>::update(s, excl_);
  }
  [[nodiscard]] const std::vector<std::int32_t>& body_of() const { return excl_.body_of; }

 private:
  struct SameBody {
    std::vector<std::int32_t> body_of;
    bool on = true;
    [[nodiscard]] bool excluded(Index i, Index j) const { return on && body_of[i] >= 0 && body_of[i] == body_of[j]; }
    [[nodiscard]] static constexpr std::size_t version() { return 0; }
  };
  SameBody excl_;
};

/// Largest numbers of particle contacts (sphere pairs with a member of a body on one side and a
/// particle of another body or a free particle on the other) and of wall contacts of any one
/// body in the current state of `sim` (whose integrator is a RigidClusters). Compare with the
/// max_contacts and max_wall_contacts given to critical_time_step.
struct BodyContactCounts {
  std::size_t max_particle_contacts = 0;
  std::size_t max_wall_contacts = 0;
};

template <class Sim>
BodyContactCounts max_contacts_per_body(Sim& sim) {
  const auto& rc = sim.integrator();
  const auto& s = sim.system();
  BodyContactCounts out;
  for (std::size_t b = 0; b < rc.body_count(); ++b) {
    std::size_t pc = 0, wc = 0;
    for (Index i : rc.members(b)) {
      sim.for_each_contact(i, [&](Index j, auto, const auto&) {
        if (rc.body_index(j) != std::int32_t(b)) ++pc;
      });
      if constexpr (Sim::has_walls)
        for (std::size_t w = 0; w < sim.walls().size(); ++w)
          if (sim.walls().touches(w, s.x[i], s.radius[i])) ++wc;
    }
    out.max_particle_contacts = std::max(out.max_particle_contacts, pc);
    out.max_wall_contacts = std::max(out.max_wall_contacts, wc);
  }
  return out;
}

}  // namespace bdem
