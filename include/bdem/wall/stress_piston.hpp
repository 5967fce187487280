#pragma once
// StressPiston: a plane of PlaneWalls that moves as a rigid piston of mass M along its inward
// normal n, pushed by an applied force sigma*(t) A (a StressPath, wall/stress_servo.hpp) and by
// the contact force F_c of the particles on it, with a viscous damper on its own velocity. It is
// the physical oedometer piston: the lid stress follows the target because the piston is in
// force balance, not because a controller estimates the sample's stiffness, and a piston under
// a positive load cannot stay away from the sample (with no contact it accelerates towards it).
//
// Equation of motion (u: displacement along n, into the sample; v = du/dt; SI units):
//   M dv/dt = sigma*(t) A - F_c - c v,     F_c = PlaneWall::normal_force() (>= 0, N)
//   c = damping + 2 damping_ratio sqrt(max(N_t, 1) k_w M)   (N s/m; N_t particles touching the
//       plane, k_w its contact stiffness: damping_ratio is the ratio to critical damping of the
//       piston on its own contact springs, the stiffest path into the sample)
// Weight of the piston: not included (set by the user through the path if wanted).
// Optional velocity filter (velocity_filter_time T > 0): the damper acts on the piston's velocity
// relative to its own running mean, c (v - w), with dw/dt = (v - w) / T, instead of c v. It still
// damps the piston's oscillations (those faster than 1 / T) but not the slow, steady approach of
// a ramp, so the lag c r / K_a of the plain damper (below) goes to c T dv/dt + M a, near zero on a
// steady ramp. Linear analysis on a sample of stiffness K: M T s^3 + (M + c T) s^2 + K T s + K = 0,
// stable by Routh-Hurwitz for every c, T > 0 ((M + c T) K T > M T K). At rest w -> 0 like v.
// Discretisation, once per step after Simulator::step() (the force is that of the positions at
// the end of the step): v <- (v + dt (sigma*(t) A - F_c) / M + c dt w / M) / (1 + c dt / M)
// (explicit in the forces, implicit in the damper, so the damper never destabilises; w = 0
// without the filter, else w <- w + (1 - exp(-dt / T)) (v - w) after it), then the plane's velocity
// is set to v n and the next Simulator::step() moves it by v n dt (symplectic Euler; with the
// particles' velocity Verlet the piston is one more leapfrog degree of freedom). Optional speed
// limit |v| <= max_velocity.
//
// Overshoot bound (overshoot_fraction f > 0): the piston's speed is also limited to
//   v_f = f max(sigma*, sigma) A / sqrt(K_ref M),
//   K_ref = max(overshoot_stiffness, k_w x the largest number of particles seen touching, k_w)
// (N/m: the stiffest contact set the piston has rested on, including the particles touching it
// now, or the user's value). Why: a piston that lands on contact springs of total stiffness K
// (held fixed: the stiffest case) at speed v exceeds its applied force by at most v sqrt(K M)
// once the contact force has reached it (the undamped amplitude of its oscillation about the
// equilibrium; the damper only lowers it), and before that the clamp keeps v <= v_f while the
// applied force would accelerate it. K_ref includes the particles touching in the current
// step, so K <= K_ref and the contact force never exceeds the applied force by more than
//   f sigma* A sqrt(K / K_ref) <= f sigma* A     (stated bound),
// up to the discretisation and the change of sigma* within the landing. Tested in
// tests/unit/test_stress_servo.cpp on nine springs held by 1e8x heavier spheres, undamped:
// overshoot 0.09999 at f = 0.1 (the known answer f), f / 2 with K_ref = 4 K given, 6.74 without
// the bound (the free-fall landing: a suddenly applied load on a spring overshoots by at least
// 100 %). Softer samples (contact springs in series with mobile particles) only lower it. The bound is on the piston's own landing:
// particles of a sample in motion that hit the piston add their own impact forces, which no
// controller of the piston can bound. The price: a piston that must follow a sample faster
// than v_f (a collapse, or a ramp on a sample much softer than K_ref) lags its target.
//
// Stability: the piston on N_t contact springs held fixed oscillates at omega_p = sqrt(N_t k_w /
// M) (against free particles of mass m: sqrt(k_w (N_t / M + 1 / m))); the explicit update is
// stable for omega_p dt < 2. The user chooses M so that omega_p dt stays well below that for the
// largest possible N_t (e.g. M >= the mass of the particles that can touch the plane, which makes
// omega_p^2 <= 2 k_w / m, a term the simulator's critical step already contains).
// Optional implicit contact (implicit_contact = true): the contact force of the next step is
// linearised in the piston's own velocity v' (the particles held fixed, the stiffest case),
//   F_c + K_t dt v' + C_t (v' - v),   K_t = k_w N_r,   C_t = sum over the N_r of 2 zeta_w sqrt(k_w m_i)
// (N_r the particles closer to the plane than the next move can bring it, max(v, v_e, 0) dt with
// v_e the explicit update below without K_t, C_t: touching, or touched by the next move, counted
// as if touching, which only slows the last step of an approach; C_t their contact dashpots),
// and the velocity update takes it implicitly:
//   v' = (M v + C_t dt v + dt (sigma*(t) A - F_c) + c dt w) / (M + (c + C_t) dt + K_t dt^2).
// On fixed springs this is backward Euler in the contact stiffness and dashpots: the
// amplification factor is at most 1 / sqrt(1 + K_t dt^2 / M) < 1 for every dt (the contact
// dashpot, integrated explicitly, would also need C_t dt / M < 2), so M needs no sizing from the
// time step and can be the physical choice. The price is a numerical damper K_t dt on the piston
// (the lid velocity meets an extra force K_t dt v'; dynamic_stress() includes it), negligible
// where omega_p dt << 1 and the dominant damping of the unresolved lid-on-contact oscillation
// where omega_p dt >~ 1 (which the explicit update could not integrate at all). A creep at v has
// the lag (c + K_t dt) v / A instead of c v / A. Tested in tests/unit/test_stress_servo.cpp (a
// piston 400x lighter than its layer at omega_p dt = 3: the explicit update blows up).
//
// Tracking (quasi-static sample of apparent stiffness K_a, target ramp at rate r), without the
// velocity filter: exactly,
//   sigma = F_c / A = sigma* - (c v + M dv/dt) / A,
// so the lag is (c v + M a) / A; on a steady ramp v = r A / K_a and a = 0: lag = c r / K_a, and
// with c critical on K (>= K_a) the lag is 2 r sqrt(K M) / K_a. At a step of the target the
// piston (mass M on K_a, damping c) responds with the natural frequency sqrt(K_a / M) and the
// damping ratio c / (2 sqrt(K_a M)) >= damping_ratio: no overshoot for damping_ratio >= 1.
// Tested in tests/unit/test_stress_servo.cpp (a column of spheres between two planes).
#include <bdem/core/error.hpp>
#include <bdem/wall/stress_servo.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace bdem {

/// Parameters of StressPiston (SI units).
struct StressPistonParams {
  double area = 0;           ///< A, m^2, > 0: applied force = sigma* A, measured stress = F_c / A
  double mass = 0;           ///< M, kg, > 0
  double damping = 0;        ///< fixed damper, N s/m, >= 0
  double damping_ratio = 0;  ///< damper as a ratio to critical on the piston's contact springs, >= 0
  double max_velocity = 0;   ///< m/s, >= 0; 0: no limit
  double velocity_filter_time = 0;  ///< T, s, >= 0: the damper acts on v - (running mean of v over T); 0: on v
  bool implicit_contact = false;     ///< the next step's contact force linearised and taken implicitly (header comment): stable for any M and dt
  double overshoot_fraction = 0;     ///< f, >= 0: speed limit v_f = f max(sigma*, sigma) A / sqrt(K_ref M) (header comment, "Overshoot bound"); 0: none
  double overshoot_stiffness = 0;    ///< K_ref at least this, N/m, >= 0 (0: learned from the contacts, k_w x the most particles seen touching)

  void validate() const {
    require_positive("area", area, "m^2");
    require_positive("mass", mass, "kg");
    if (!(damping >= 0) || !std::isfinite(damping)) throw_invalid("damping", damping, ">= 0 and finite", "N s/m");
    if (!(damping_ratio >= 0) || !std::isfinite(damping_ratio)) throw_invalid("damping_ratio", damping_ratio, ">= 0 and finite");
    if (!(max_velocity >= 0) || !std::isfinite(max_velocity)) throw_invalid("max_velocity", max_velocity, ">= 0 and finite", "m/s");
    if (!(velocity_filter_time >= 0) || !std::isfinite(velocity_filter_time))
      throw_invalid("velocity_filter_time", velocity_filter_time, ">= 0 and finite", "s");
    if (!(overshoot_fraction >= 0) || !std::isfinite(overshoot_fraction)) throw_invalid("overshoot_fraction", overshoot_fraction, ">= 0 and finite");
    if (!(overshoot_stiffness >= 0) || !std::isfinite(overshoot_stiffness))
      throw_invalid("overshoot_stiffness", overshoot_stiffness, ">= 0 and finite", "N/m");
  }
};

class StressPiston {
 public:
  /// Drives plane `wall` of the simulator's PlaneWalls along `path`; initial velocity v0 (m/s, along the inward normal).
  StressPiston(std::size_t wall, StressPath path, StressPistonParams p, double v0 = 0) : wall_(wall), path_(path), p_(p), v_(v0) {
    p_.validate();
    if (!std::isfinite(path.initial) || !std::isfinite(path.rate) || std::isnan(path.limit) || !std::isfinite(path.start_time))
      throw InvalidParameter("invalid parameter 'path': initial, rate and start_time must be finite");
    if (!std::isfinite(v0)) throw_invalid("v0", v0, "finite", "m/s");
  }

  /// Integrates the piston over the last step from the wall force of that step and sets the
  /// plane's velocity for the next step. Call once after every Simulator::step() (and once
  /// before the first, which sets the velocity from the forces at the start).
  template <class Sim>
  void update(Sim& sim) {
    auto& walls = sim.walls();
    if (wall_ >= walls.size())
      throw InvalidParameter("invalid parameter 'wall': " + std::to_string(wall_) + " beyond the " + std::to_string(walls.size()) + " walls");
    auto& pl = walls[wall_];
    const double dt = double(sim.time_step());
    if (!(dt > 0)) throw Error("StressPiston::update: set the simulator's time step first");
    const double kw = double(pl.law.stiffness());
    const double two_zeta_sqrt_k = 2 * double(pl.law.damping_ratio()) * std::sqrt(kw);
    force_ = double(pl.normal_force());
    target_ = path_.at(sim.time());
    const double applied = target_ * p_.area;
    const double M = p_.mass;
    std::size_t touching = 0, near = 0;
    double c_contacts = 0;  // sum of the contact dashpots of the near particles, N s/m
    if (p_.damping_ratio > 0 || p_.implicit_contact || p_.overshoot_fraction > 0) {
      const auto& s = sim.system();
      // the plane's move in the next step into the sample, at most (the explicit velocity update
      // bounds the implicit one from above when it is positive)
      const double reach = std::max({v_, v_ + dt * (applied - force_) / M, 0.0}) * dt;
      for (std::size_t i = 0; i < s.size(); ++i) {
        const double overlap = double(s.radius[i]) - double(pl.normal.dot(s.x[i] - pl.point));
        touching += overlap > 0;
        if (overlap > -reach) {
          ++near;
          if (s.inv_mass[i] > 0) c_contacts += two_zeta_sqrt_k / std::sqrt(double(s.inv_mass[i]));
        }
      }
    }
    touching_ = touching;
    c_ = p_.damping + 2 * p_.damping_ratio * std::sqrt(double(std::max<std::size_t>(touching, 1)) * kw * M);
    k_implicit_ = p_.implicit_contact ? kw * double(near) : 0.0;
    c_implicit_ = p_.implicit_contact ? c_contacts : 0.0;
    // the next step's contact force F_c + K_t dt v' + C_t (v' - v) (implicit_contact; else K_t = C_t = 0)
    double v = p_.implicit_contact
                   ? (M * v_ + c_implicit_ * dt * v_ + dt * (applied - force_) + c_ * dt * w_) /
                         (M + (c_ + c_implicit_) * dt + k_implicit_ * dt * dt)
                   : (v_ + dt * (applied - force_) / M + c_ * dt * w_ / M) / (1 + c_ * dt / M);
    if (p_.max_velocity > 0) v = std::clamp(v, -p_.max_velocity, p_.max_velocity);
    if (p_.overshoot_fraction > 0) {
      k_ref_ = std::max({k_ref_, p_.overshoot_stiffness, kw * double(std::max<std::size_t>(touching, 1))});
      v_limit_ = p_.overshoot_fraction * std::max(target_, stress()) * p_.area / std::sqrt(k_ref_ * M);
      v = std::clamp(v, -v_limit_, v_limit_);
    }
    if (!std::isfinite(v)) throw Error("StressPiston::update: the piston velocity became non-finite (time step too large for the piston mass?)");
    accel_ = (v - v_) / dt;
    damper_force_ = p_.implicit_contact ? c_ * (v - w_) + k_implicit_ * dt * v + c_implicit_ * (v - v_) : c_ * (v - w_);
    v_ = v;
    if (p_.velocity_filter_time > 0) w_ += -std::expm1(-dt / p_.velocity_filter_time) * (v - w_);
    pl.velocity = pl.normal * static_cast<typename Sim::scalar>(v);
  }

  /// n times: sim.step(), update(sim).
  template <class Sim>
  void run(Sim& sim, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      sim.step();
      update(sim);
    }
  }

  [[nodiscard]] std::size_t wall() const { return wall_; }
  [[nodiscard]] const StressPath& path() const { return path_; }
  void set_path(const StressPath& p) { path_ = p; }
  [[nodiscard]] const StressPistonParams& params() const { return p_; }
  /// Changes the area A (m^2, > 0) of the applied force sigma* A and of the measured stress
  /// F_c / A, for a wall whose loaded face changes size (the side walls of a triaxial cell as
  /// its lid comes down). Takes effect at the next update.
  void set_area(double area) {
    require_positive("area", area, "m^2");
    p_.area = area;
  }
  /// Values of the last update: measured stress F_c / A (Pa), target (Pa), velocity along the
  /// inward normal (m/s), acceleration (m/s^2), damper (N s/m), particles touching (counted
  /// only with damping_ratio > 0).
  [[nodiscard]] double stress() const { return force_ / p_.area; }
  [[nodiscard]] double target() const { return target_; }
  [[nodiscard]] double velocity() const { return v_; }
  [[nodiscard]] double acceleration() const { return accel_; }
  [[nodiscard]] double damping() const { return c_; }
  [[nodiscard]] std::size_t touching() const { return touching_; }
  /// K_t and C_t of the implicit contact (N/m, N s/m; 0 without implicit_contact): k_w and the
  /// contact dashpots summed over the particles within the next move.
  [[nodiscard]] double implicit_stiffness() const { return k_implicit_; }
  [[nodiscard]] double implicit_damping() const { return c_implicit_; }
  /// Overshoot bound (overshoot_fraction > 0; else 0): K_ref (N/m) and the speed limit v_f of
  /// the last update (m/s).
  [[nodiscard]] double overshoot_stiffness() const { return k_ref_; }
  [[nodiscard]] double overshoot_velocity_limit() const { return v_limit_; }
  /// (c v + M a) / A, Pa (with implicit_contact: (c v + K_t dt v + C_t dv + M a) / A): the lag of the
  /// measured stress behind the target implied by the piston's equation of motion (equals
  /// target - stress up to the discretisation).
  [[nodiscard]] double dynamic_stress() const { return (damper_force_ + p_.mass * accel_) / p_.area; }
  /// Running mean w of the velocity the damper is relative to (m/s; 0 without the filter).
  [[nodiscard]] double filtered_velocity() const { return w_; }
  /// Continues from a saved state (checkpoints): velocity v, filtered velocity w (m/s).
  void set_velocity_state(double v, double w) {
    if (!std::isfinite(v) || !std::isfinite(w)) throw InvalidParameter("invalid parameter 'v' or 'w': piston velocities must be finite");
    v_ = v;
    w_ = w;
  }

  /// Checkpoint hooks (io/checkpoint.hpp): the wall index, path, parameters and the values of
  /// the last update, so that a restored piston continues bit for bit. A piston with
  /// implicit_contact is refused (the format has no field for it; the oedometer uses it only in
  /// the rigid compaction stages, which are checkpointed at their start, not within). The
  /// overshoot bound is not in this layout: a caller that uses it appends write_overshoot_state
  /// (and reads it back with read_overshoot_state), as the oedometer does; without that, a
  /// restored piston has the bound off.
  template <class W>
  void write_state(W& w) const {
    if (p_.implicit_contact)
      throw InvalidParameter("invalid parameter 'implicit_contact': a StressPiston with implicit_contact cannot be checkpointed");
    w.put(wall_);
    w.put(path_.initial); w.put(path_.rate); w.put(path_.limit); w.put(path_.start_time);
    w.put(p_.area); w.put(p_.mass); w.put(p_.damping); w.put(p_.damping_ratio); w.put(p_.max_velocity);
    w.put(p_.velocity_filter_time);
    w.put(v_); w.put(w_); w.put(accel_); w.put(c_); w.put(force_); w.put(target_); w.put(damper_force_); w.put(touching_);
  }
  /// The overshoot bound's parameters and state, a section of their own so that a checkpoint
  /// written before the bound existed (without it) is still read: the caller appends it after
  /// its own fields and reads it back only if present (read_state leaves the bound off).
  template <class W>
  void write_overshoot_state(W& w) const {
    w.put(p_.overshoot_fraction); w.put(p_.overshoot_stiffness); w.put(k_ref_); w.put(v_limit_);
  }
  template <class R>
  void read_overshoot_state(R& r) {
    r.get(p_.overshoot_fraction); r.get(p_.overshoot_stiffness); r.get(k_ref_); r.get(v_limit_);
    p_.validate();
  }
  template <class R>
  void read_state(R& r) {
    r.get(wall_);
    r.get(path_.initial); r.get(path_.rate); r.get(path_.limit); r.get(path_.start_time);
    r.get(p_.area); r.get(p_.mass); r.get(p_.damping); r.get(p_.damping_ratio); r.get(p_.max_velocity);
    r.get(p_.velocity_filter_time);
    r.get(v_); r.get(w_); r.get(accel_); r.get(c_); r.get(force_); r.get(target_); r.get(damper_force_); r.get(touching_);
    p_.overshoot_fraction = p_.overshoot_stiffness = k_ref_ = v_limit_ = 0;
    p_.implicit_contact = false;
    k_implicit_ = c_implicit_ = 0;
    p_.validate();
  }

 private:
  std::size_t wall_;
  StressPath path_;
  StressPistonParams p_;
  double v_ = 0, w_ = 0, accel_ = 0, c_ = 0, force_ = 0, target_ = 0, damper_force_ = 0, k_implicit_ = 0, c_implicit_ = 0;
  double k_ref_ = 0, v_limit_ = 0;  // overshoot bound: K_ref (N/m), v_f (m/s)
  std::size_t touching_ = 0;
};

}  // namespace bdem
