#pragma once
// StressServo: a plane of PlaneWalls moved along its normal so that the measured wall stress
// follows a prescribed path sigma*(t) (constant, or a ramp at a given rate up to a limit). It
// generalises the ConfiningServo of scenes/rock_test.hpp (gain from the contact stiffness and
// the number of touching particles) with a gain limit from the sample's inertia, a feed-forward
// of the ramp rate, and an automatic velocity limit; the user sets only the path and the area.
//
// Use: once per step, before Simulator::step, call servo.update(sim) (or servo.run(sim, n)). It
// reads the wall force of the last step and sets the plane's velocity for the next step. SI units.
//
// Measured stress: sigma = F_n / A, F_n = PlaneWall::normal_force() (the push of the particles
// on the plane, N, compressive positive), A = params.area (m^2), fixed.
//
// Control law (v along the inward normal n: v > 0 advances into the sample and compresses it):
//   K      = apparent_stiffness if given, else max(N, 1) k_w   (N: particles touching the plane,
//            k_w its contact stiffness: the stiffness of the plane's own contact springs in
//            parallel, an upper bound of the sample's apparent stiffness, which is that in series
//            with the rest of the sample)
//   M      = sample_mass if given, else the mass of all mobile particles
//   lambda = min(relaxation / dt, overshoot * sqrt(K / M))          (1/s)
//   v      = (A / K) [lambda (sigma*(t + dt) - sigma) + d sigma*/dt]  clamped to [-v_max, v_max]
// For a quasi-static sample of apparent stiffness K_a <= K, d sigma/dt = (K_a / A) v, so the
// error relaxes as a first-order system with rate lambda_a = lambda K_a / K <= lambda, and by at
// most relaxation (<= 1: no sign change) per step.
//
// Bounds (linear elastic sample, documented and checked in tests/unit/test_stress_servo.cpp):
// * Step of the target by Delta from equilibrium: overshoot <= overshoot_param x |Delta|. For a
//   sample mass m held by a spring k1 (the rest of the sample) and pushed through the wall
//   springs k2 = K, the transfer function from F* to F is k2 g (m s^2 + k1) / (m s^3 + k2 g m s^2
//   + (k1 + k2) s + k1 k2 g), g = lambda / K. For lambda << omega_2 = sqrt((k1 + k2)/m) the step
//   response is a monotone first-order rise of rate lambda_a plus an oscillation at omega_2 of
//   relative amplitude (residue at i omega_2) lambda sqrt(m) k2 / (k1 + k2)^(3/2) <= lambda /
//   sqrt(K / m) <= overshoot_param. A continuous sample (rod of stiffness K_a, mass M, lowest
//   mode (pi/2) sqrt(K_a / M)) gives lambda_a / omega_1 <= (2/pi) overshoot_param sqrt(K_a / K).
//   The contact dashpots only reduce it.
// * Ramp at rate r: steady lag sigma* - sigma = r (K / K_a - 1) / lambda with the feed-forward
//   (r K / (K_a lambda) without), i.e. at most r K / (K_a lambda).
// * Velocity: |v| <= v_max always. Automatic v_max (max_velocity = 0): lambda_ref A
//   max(|sigma*|, |sigma|) / K_ref, with K_ref, lambda_ref those of the stiffest state seen with
//   particles touching (before any contact: the current K, lambda): the proportional command for
//   an error of 100 % of the stress. It only bites when the sample lets go (softening, collapse,
//   loss of contact); the plane then advances at v_max and re-contacts with an overshoot of at
//   most about v_max sqrt(K_a M) / A (the inertial response of the sample to a wall arriving at
//   v_max), <= overshoot_param max(|sigma*|, |sigma|) with the automatic limit. A plane that
//   loses its sample entirely moves at v_max: after a time T it is at most v_max T away.
//
// Measured (tests/unit/test_stress_servo.cpp: 3 x 3 spheres of 1 mm between two planes of k = 1e6
// N/m, A = 81 mm^2, dt = 5.1e-7 s, lambda = 3.0e4 1/s set by the inertia limit): hold within 1e-4
// of the target and the wall within 1e-3 of the overlap of the exact equilibrium; step 1e5 -> 2e5
// Pa with undamped contacts: overshoot 3.1e-4 of the step (0.0029 at overshoot = 0.3, 0.017 at 1;
// the undamped 1-DOF vibration amplitudes are 0.035, 0.11, 0.23: the first-order rise lets the
// vibration excited at the start decay before the target is reached); ramp at 6.7e7 Pa/s: lag
// 2187 Pa against r / lambda = 2221 Pa predicted; 6 of 9 spheres removed: recovered without
// overshoot; contact lost (radii -10 %): the plane advanced at v_max = 0.054 m/s and re-contacted
// without overshoot.
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace bdem {

/// A target stress path sigma*(t) (Pa): `initial` until start_time, then changing at `rate`
/// (Pa/s) until it reaches `limit` (a maximum for rate > 0, a minimum for rate < 0).
struct StressPath {
  double initial = 0;     ///< Pa
  double rate = 0;        ///< Pa/s
  double limit = std::numeric_limits<double>::infinity();  ///< Pa
  double start_time = 0;  ///< s

  static StressPath constant(double sigma) { return {sigma, 0.0, sigma, 0.0}; }
  static StressPath ramp(double sigma0, double rate, double limit, double start_time = 0) {
    return {sigma0, rate, limit, start_time};
  }
  /// sigma*(t), Pa.
  [[nodiscard]] double at(double t) const {
    if (t <= start_time || rate == 0) return initial;
    const double s = initial + rate * (t - start_time);
    return rate > 0 ? std::min(s, limit) : std::max(s, limit);
  }
  /// d sigma*/dt at t, Pa/s.
  [[nodiscard]] double slope(double t) const {
    if (t < start_time || rate == 0) return 0;
    const double s = initial + rate * (t - start_time);
    return (rate > 0 ? s < limit : s > limit) ? rate : 0.0;
  }
};

/// Parameters of StressServo (SI units).
struct StressServoParams {
  double area = 0;                ///< A, m^2, > 0: stress = normal force / A
  double relaxation = 0.1;        ///< fraction of the error removed per step at most, (0, 1]
  double overshoot = 0.1;         ///< overshoot bound as a fraction of a target step, (0, 1]
  double max_velocity = 0;        ///< m/s, >= 0; 0: automatic (file comment)
  double sample_mass = 0;         ///< kg, >= 0; 0: all mobile particles
  double apparent_stiffness = 0;  ///< N/m, >= 0; 0: touching particles x wall stiffness
  bool feedforward = true;        ///< add the path's rate (A / K) d sigma*/dt

  void validate() const {
    require_positive("area", area, "m^2");
    require_range("relaxation", relaxation, 0.0, 1.0, false, true);
    require_range("overshoot", overshoot, 0.0, 1.0, false, true);
    if (!(max_velocity >= 0) || !std::isfinite(max_velocity)) throw_invalid("max_velocity", max_velocity, ">= 0 and finite", "m/s");
    if (!(sample_mass >= 0) || !std::isfinite(sample_mass)) throw_invalid("sample_mass", sample_mass, ">= 0 and finite", "kg");
    if (!(apparent_stiffness >= 0) || !std::isfinite(apparent_stiffness))
      throw_invalid("apparent_stiffness", apparent_stiffness, ">= 0 and finite", "N/m");
  }
};

class StressServo {
 public:
  /// Controls plane `wall` of the simulator's PlaneWalls along `path`.
  StressServo(std::size_t wall, StressPath path, StressServoParams p) : wall_(wall), path_(path), p_(p) {
    p_.validate();
    if (!std::isfinite(path.initial) || !std::isfinite(path.rate) || std::isnan(path.limit) || !std::isfinite(path.start_time))
      throw InvalidParameter("invalid parameter 'path': initial, rate and start_time must be finite");
  }

  /// Sets the plane's velocity for the next step from the force of the last step.
  template <class Sim>
  void update(Sim& sim) {
    auto& walls = sim.walls();
    if (wall_ >= walls.size()) throw InvalidParameter("invalid parameter 'wall': " + std::to_string(wall_) + " beyond the " + std::to_string(walls.size()) + " walls");
    auto& pl = walls[wall_];
    const auto& s = sim.system();
    const double dt = double(sim.time_step());
    if (!(dt > 0)) throw Error("StressServo::update: set the simulator's time step first");
    std::size_t touching = 0;
    double mass = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if ((s.flags[i] & flag::removed) || !(s.inv_mass[i] > 0)) continue;
      mass += double(s.mass[i]);
      if (double(s.radius[i]) - double(pl.normal.dot(s.x[i] - pl.point)) > 0) ++touching;
    }
    touching_ = touching;
    const double A = p_.area;
    const double K = p_.apparent_stiffness > 0 ? p_.apparent_stiffness : double(std::max<std::size_t>(touching, 1)) * double(pl.law.stiffness());
    const double M = p_.sample_mass > 0 ? p_.sample_mass : mass;
    double lambda = p_.relaxation / dt;
    if (M > 0) lambda = std::min(lambda, p_.overshoot * std::sqrt(K / M));
    stiffness_ = K;
    lambda_ = lambda;
    stress_ = double(pl.normal_force()) / A;
    const double t = sim.time() + dt;
    target_ = path_.at(t);
    const double err = target_ - stress_;
    double v = (A / K) * (lambda * err + (p_.feedforward ? path_.slope(t) : 0.0));
    if (touching > 0 && K / lambda > k_ref_ / lambda_ref_) {  // stiffest state seen: largest K / lambda, smallest limit
      k_ref_ = K;
      lambda_ref_ = lambda;
    }
    if (p_.max_velocity > 0) {
      vmax_ = p_.max_velocity;
    } else {
      const double kr = k_ref_ > 0 ? k_ref_ : K, lr = k_ref_ > 0 ? lambda_ref_ : lambda;
      vmax_ = lr * A * std::max(std::abs(target_), std::abs(stress_)) / kr;
    }
    v = std::clamp(v, -vmax_, vmax_);
    if (!std::isfinite(v)) v = 0;
    velocity_ = v;
    pl.velocity = pl.normal * static_cast<typename Sim::scalar>(v);
  }

  /// n times: update(sim), sim.step().
  template <class Sim>
  void run(Sim& sim, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      update(sim);
      sim.step();
    }
  }

  [[nodiscard]] std::size_t wall() const { return wall_; }
  [[nodiscard]] const StressPath& path() const { return path_; }
  void set_path(const StressPath& p) { path_ = p; }
  [[nodiscard]] const StressServoParams& params() const { return p_; }
  /// Values of the last update: measured stress (Pa), target at the next step (Pa), velocity
  /// set along the inward normal (m/s), its limit (m/s), stiffness K (N/m), rate lambda (1/s),
  /// particles touching the plane.
  [[nodiscard]] double stress() const { return stress_; }
  [[nodiscard]] double target() const { return target_; }
  [[nodiscard]] double velocity() const { return velocity_; }
  [[nodiscard]] double velocity_limit() const { return vmax_; }
  [[nodiscard]] double stiffness() const { return stiffness_; }
  [[nodiscard]] double rate() const { return lambda_; }
  [[nodiscard]] std::size_t touching() const { return touching_; }

 private:
  std::size_t wall_;
  StressPath path_;
  StressServoParams p_;
  double stress_ = 0, target_ = 0, velocity_ = 0, vmax_ = 0, stiffness_ = 0, lambda_ = 0;
  double k_ref_ = 0, lambda_ref_ = 1;
  std::size_t touching_ = 0;
};

}  // namespace bdem
