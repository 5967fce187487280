// StressServo: a plane held at a target stress on a single layer of spheres between a fixed
// floor and the servo plane, a sample whose stiffness is known exactly: N spheres, each a mass
// m between two wall springs k, so the apparent stiffness is N k / 2, the wall springs in
// parallel N k, and the equilibrium gap 2 r - 2 sigma A / (N k). Constant target (tolerance,
// overshoot after a step), ramp (lag), sudden softening (2/3 of the spheres removed) and loss of
// contact (the spheres shrink): velocity limit, no NaN, no flying off.
#include <bdem/bdem.hpp>
#include <bdem/wall/stress_piston.hpp>
#include <bdem/wall/stress_servo.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

using Catch::Matchers::Contains;
using V3 = Eigen::Vector3d;

namespace {

struct LayerConfig : bdem::DefaultConfig<double> {
  using body_force = bdem::NoBodyForce<double>;
};
using Sim = bdem::Simulator<LayerConfig>;

constexpr double kR = 0.001, kK = 1e6, kRho = 2650.0;
constexpr int kSide = 3;                           // 3 x 3 spheres
constexpr double kPitch = 3 * kR;                  // not touching each other
constexpr double kArea = (kSide * kPitch) * (kSide * kPitch);  // m^2

/// The layer; `restitution` of the wall contacts (their dashpots damp the layer's vibration).
Sim make_layer(double restitution) {
  bdem::System<double> s;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) s.add(V3((i + 0.5) * kPitch, (j + 0.5) * kPitch, kR), kR, kRho);
  bdem::PlaneWalls<double> walls;
  walls.add_plane("floor", V3::Zero(), V3::UnitZ(), kK, restitution);
  walls.add_plane("servo", V3(0, 0, 2.02 * kR), -V3::UnitZ(), kK, restitution);
  Sim sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.2 * kR), .contact = {kK, 0.5}, .walls = walls});
  sim.set_time_step(0.5 * sim.critical_time_step());
  return sim;
}

struct Trace {
  double max_stress = -1e300, min_stress = 1e300, max_abs_v_over_limit = 0, min_wall_z = 1e300;
  bool finite = true;
  bool limited = false;  // the velocity limit was reached at least once
  double sum_lag = 0;
  long n_lag = 0;
};

/// Runs n steps; records the stress range, velocity against its limit, the lowest wall position.
void run(Sim& sim, bdem::StressServo& servo, std::size_t n, Trace& tr, double lag_from = 1e300, double lag_to = -1) {
  for (std::size_t k = 0; k < n; ++k) {
    servo.update(sim);
    tr.max_abs_v_over_limit = std::max(tr.max_abs_v_over_limit, std::abs(servo.velocity()) / servo.velocity_limit());
    tr.limited = tr.limited || std::abs(servo.velocity()) >= servo.velocity_limit() * (1 - 1e-12);
    sim.step();
    const double sig = sim.walls()[1].normal_force() / kArea;
    tr.finite = tr.finite && std::isfinite(sig) && sim.walls()[1].point.allFinite();
    tr.max_stress = std::max(tr.max_stress, sig);
    tr.min_stress = std::min(tr.min_stress, sig);
    tr.min_wall_z = std::min(tr.min_wall_z, sim.walls()[1].point.z());
    if (sim.time() >= lag_from && sim.time() <= lag_to) {
      tr.sum_lag += servo.path().at(sim.time()) - sig;
      ++tr.n_lag;
    }
  }
}

/// Equilibrium position of the servo plane with n spheres of radius r carrying stress sigma.
double gap(double sigma, int n, double r) { return 2 * r - 2 * sigma * kArea / (n * kK); }

}  // namespace

TEST_CASE("StressServo: holds a constant target, overshoot after a step below the bound, follows a ramp with the predicted lag",
          "[stress_servo]") {
  const auto t0 = std::chrono::steady_clock::now();
  // Undamped wall contacts (e = 1): the overshoot is the servo's own, the worst case.
  Sim sim = make_layer(1.0);
  const double dt = sim.time_step();
  const double s1 = 1e5, s2 = 2e5, s3 = 4e5;  // Pa
  bdem::StressServoParams p;
  p.area = kArea;
  bdem::StressServo servo(1, bdem::StressPath::constant(s1), p);

  // Approach from a gap of 0.02 r, then hold.
  Trace a;
  run(sim, servo, 6000, a);
  Trace hold;
  run(sim, servo, 2000, hold);
  const double z1 = sim.walls()[1].point.z();
  const double m = sim.system().mass[0];
  const double lambda = servo.rate();
  // K = 9 k (the wall springs), M = 9 m: lambda = overshoot sqrt(k / m) (the inertia limit binds).
  CHECK(servo.touching() == 9);
  CHECK(servo.stiffness() == Approx(9 * kK));
  CHECK(lambda == Approx(p.overshoot * std::sqrt(kK / m)).epsilon(1e-12));
  CHECK(lambda < p.relaxation / dt);
  std::cout << "[stress_servo] dt " << dt << " s, lambda " << lambda << " 1/s (relaxation limit " << p.relaxation / dt
            << "), hold at " << s1 << " Pa: stress range [" << hold.min_stress << ", " << hold.max_stress
            << "] Pa, wall at " << z1 << " m (exact " << gap(s1, 9, kR) << " m), approach v_max "
            << a.max_abs_v_over_limit << " of limit, limited " << a.limited << "\n";
  CHECK(a.finite);
  CHECK(hold.finite);
  CHECK(std::abs(hold.max_stress / s1 - 1) < 1e-4);
  CHECK(std::abs(hold.min_stress / s1 - 1) < 1e-4);
  const double delta1 = s1 * kArea / (9 * kK);  // overlap per wall contact, m
  CHECK(std::abs(z1 - gap(s1, 9, kR)) < 1e-3 * delta1);

  // Step of the target s1 -> s2 from equilibrium: overshoot <= p.overshoot (s2 - s1).
  servo.set_path(bdem::StressPath::constant(s2));
  Trace step;
  run(sim, servo, 4000, step);
  const double over = (step.max_stress - s2) / (s2 - s1);
  // 1-DOF prediction without damping: lambda sqrt(m) k2 / (k1 + k2)^(3/2) with k1 = k2 = k.
  const double predicted = lambda * std::sqrt(m) * kK / std::pow(2 * kK, 1.5);
  Trace hold2;
  run(sim, servo, 2000, hold2);
  std::cout << "[stress_servo] step " << s1 << " -> " << s2 << " Pa: overshoot " << over << " of the step (bound "
            << p.overshoot << ", undamped 1-DOF amplitude " << predicted << "), then stress range ["
            << hold2.min_stress << ", " << hold2.max_stress << "] Pa\n";
  CHECK(step.finite);
  CHECK(over < p.overshoot);
  CHECK(over < predicted * 1.05);  // the first-order rise hides most of the excited vibration
  CHECK(std::abs(hold2.max_stress / s2 - 1) < 1e-4);
  CHECK(std::abs(hold2.min_stress / s2 - 1) < 1e-4);

  // Ramp s2 -> s3 over 3 ms: steady lag r (K / K_a - 1) / lambda = r / lambda (K = 2 K_a here).
  const double rate = (s3 - s2) / 3e-3;  // Pa/s
  const double tr0 = sim.time();
  servo.set_path(bdem::StressPath::ramp(s2, rate, s3, tr0));
  Trace ramp;
  run(sim, servo, std::size_t(3.5e-3 / dt), ramp, tr0 + 1e-3, tr0 + 2.5e-3);
  const double lag = ramp.sum_lag / double(ramp.n_lag);
  const double lag_pred = rate / lambda;
  Trace hold3;
  run(sim, servo, 2000, hold3);
  std::cout << "[stress_servo] ramp at " << rate << " Pa/s: mean lag " << lag << " Pa (predicted r / lambda = " << lag_pred
            << " Pa, bound r K / (K_a lambda) = " << 2 * lag_pred << " Pa; without feed-forward it would be "
            << 2 * lag_pred << " Pa), overshoot at the end " << (ramp.max_stress - s3) / s3 << " of the target, then ["
            << hold3.min_stress << ", " << hold3.max_stress << "] Pa; wall " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s\n";
  CHECK(ramp.finite);
  CHECK(ramp.n_lag > 1000);
  CHECK(lag < 2 * lag_pred);           // the stated bound
  CHECK(lag == Approx(lag_pred).epsilon(0.15));  // the analysis (dashpots shift it a little)
  CHECK(ramp.max_stress < s3 * (1 + 0.01));
  CHECK(std::abs(hold3.max_stress / s3 - 1) < 1e-4);
  CHECK(std::abs(sim.walls()[1].point.z() - gap(s3, 9, kR)) < 1e-3 * (s3 * kArea / (9 * kK)));
}

TEST_CASE("StressServo: the overshoot after a step grows with the gain and stays below its bound", "[stress_servo]") {
  std::vector<double> over;
  for (const double beta : {0.1, 0.3, 1.0}) {
    Sim sim = make_layer(1.0);
    bdem::StressServoParams p;
    p.area = kArea;
    p.overshoot = beta;
    bdem::StressServo servo(1, bdem::StressPath::constant(1e5), p);
    Trace a, step;
    run(sim, servo, 8000, a);
    servo.set_path(bdem::StressPath::constant(2e5));
    run(sim, servo, 4000, step);
    over.push_back((step.max_stress - 2e5) / 1e5);
    const double m = sim.system().mass[0];
    const double amp = servo.rate() * std::sqrt(m) * kK / std::pow(2 * kK, 1.5);
    std::cout << "[stress_servo] overshoot parameter " << beta << ": lambda " << servo.rate() << " 1/s, overshoot "
              << over.back() << " of the step (undamped 1-DOF vibration amplitude " << amp << ")\n";
    CHECK(step.finite);
    CHECK(over.back() < beta);
    CHECK(over.back() < amp);
  }
  CHECK(over[2] > 10 * std::max(over[0], 1e-6));  // a stiffer loop does overshoot more
}

TEST_CASE("StressServo: stays stable when the sample softens and when it lets go of the plane", "[stress_servo]") {
  Sim sim = make_layer(0.5);
  const double dt = sim.time_step();
  const double s = 2e5;
  bdem::StressServoParams p;
  p.area = kArea;
  bdem::StressServo servo(1, bdem::StressPath::constant(s), p);
  Trace warm;
  run(sim, servo, 8000, warm);
  REQUIRE(std::abs(sim.walls()[1].normal_force() / kArea / s - 1) < 1e-4);
  const double vlim0 = servo.velocity_limit();

  // Softening: 6 of the 9 spheres are taken out (crushed); the stiffness drops to a third.
  {
    auto& sys = sim.mutable_system();
    for (std::size_t i = 0; i < sys.size(); ++i)
      if (i % 3 != 1) {
        sys.flags[i] |= bdem::flag::removed;
        sys.inv_mass[i] = 0;
        sys.v[i].setZero();
      }
  }
  Trace soft;
  run(sim, servo, 6000, soft);
  const double over_soft = (soft.max_stress - s) / s;
  std::cout << "[stress_servo] softening (9 -> 3 spheres): stress fell to " << soft.min_stress << " Pa, peak "
            << soft.max_stress << " Pa (overshoot " << over_soft << " of the target), |v|/v_max <= "
            << soft.max_abs_v_over_limit << ", wall at " << sim.walls()[1].point.z() << " m (exact "
            << gap(s, 3, kR) << " m)\n";
  CHECK(soft.finite);
  CHECK(soft.max_abs_v_over_limit <= 1.0);
  CHECK(soft.min_stress < 0.4 * s);            // it really softened
  CHECK(over_soft < p.overshoot * (2.0 / 3));  // a step of 2/3 of the target
  CHECK(servo.touching() == 3);
  CHECK(std::abs(sim.walls()[1].normal_force() / kArea / s - 1) < 1e-3);
  CHECK(std::abs(sim.walls()[1].point.z() - gap(s, 3, kR)) < 1e-2 * (s * kArea / (3 * kK)));

  // Loss of contact: the remaining spheres shrink to 0.9 r; the plane must travel 0.2 r at most
  // at the velocity limit, and must not go further than the new equilibrium.
  for (std::size_t i = 1; i < sim.system().size(); i += 3) sim.set_radius(bdem::Index(i), 0.9 * kR);
  const double z_before = sim.walls()[1].point.z();
  const double t_before = sim.time();
  Trace lost;
  run(sim, servo, 30000, lost);
  const double z_eq = gap(s, 3, 0.9 * kR);
  const double vmax = servo.velocity_limit();
  // Re-contact overshoot bound: v_max sqrt(K_a M) / A with K_a = 3 k / 2, M = 3 m.
  const double m = sim.system().mass[1];
  const double recontact = vmax * std::sqrt(1.5 * kK * 3 * m) / kArea;
  std::cout << "[stress_servo] loss of contact: v_max " << vmax << " m/s (automatic; " << vlim0
            << " m/s with 9 spheres), limit reached " << lost.limited << ", |v|/v_max <= " << lost.max_abs_v_over_limit
            << ", wall travelled " << z_before - sim.walls()[1].point.z() << " m in " << sim.time() - t_before
            << " s (lowest " << lost.min_wall_z << " m, equilibrium " << z_eq << " m), peak stress " << lost.max_stress
            << " Pa (bound s + v_max sqrt(K_a M) / A = " << s + recontact << " Pa)\n";
  CHECK(lost.finite);
  CHECK(lost.limited);                       // the plane did run at its velocity limit
  CHECK(lost.max_abs_v_over_limit <= 1.0 + 1e-12);
  CHECK(vmax <= vlim0 * (1 + 1e-12));        // the automatic limit keeps the stiffest state's value
  CHECK(z_before - lost.min_wall_z <= vmax * (sim.time() - t_before) + 1e-15);
  CHECK(lost.min_wall_z > z_eq - 0.05 * (z_before - z_eq));  // no flying past the new equilibrium
  CHECK(lost.max_stress < s + recontact);
  CHECK(lost.max_stress < s * (1 + p.overshoot));
  CHECK(std::abs(sim.walls()[1].normal_force() / kArea / s - 1) < 1e-3);
  CHECK(std::abs(sim.walls()[1].point.z() - z_eq) < 1e-2 * (s * kArea / (3 * kK)));
  (void)dt;
}

TEST_CASE("StressServo: bad parameters throw InvalidParameter naming the parameter", "[stress_servo]") {
  bdem::StressServoParams p;
  CHECK_THROWS_WITH(bdem::StressServo(0, bdem::StressPath::constant(1), p), Contains("area"));
  p.area = 1;
  p.relaxation = 0;
  CHECK_THROWS_WITH(bdem::StressServo(0, bdem::StressPath::constant(1), p), Contains("relaxation"));
  p.relaxation = 0.1;
  p.max_velocity = -1;
  CHECK_THROWS_WITH(bdem::StressServo(0, bdem::StressPath::constant(1), p), Contains("max_velocity"));
  const auto r = bdem::StressPath::ramp(1, 2, 5, 1);
  CHECK(r.at(0.5) == 1);
  CHECK(r.at(2) == 3);
  CHECK(r.at(10) == 5);
  CHECK(r.slope(2) == 2);
  CHECK(r.slope(10) == 0);
}

// StressPiston on the same layer: N = 9 spheres of mass m between the floor and the piston
// (wall springs k each side): apparent stiffness K_a = N k / 2, equilibrium gap gap(sigma).
// Piston mass M = N m (the mass of the particles that can touch it), damper critical on its
// contact springs, c = 2 sqrt(N k M). Checks: hold from first touch (no overshoot beyond the
// damped bound, settles on the exact equilibrium), ramp lag = c r / K_a (the piston's equation
// of motion), loss of contact (spheres shrink to 0.9 r): the piston follows and re-contacts.
TEST_CASE("StressPiston: holds a target on an elastic layer, ramp lag c r / K_a, re-contacts after losing the sample",
          "[stress_servo]") {
  Sim sim = make_layer(0.5);
  const double m = sim.system().mass[0];
  const double N = kSide * kSide;
  bdem::StressPistonParams p{.area = kArea, .mass = N * m, .damping = 0, .damping_ratio = 1, .max_velocity = 0};
  // start with the piston just touching the spheres
  sim.walls()[1].point.z() = 2 * kR;
  const double s = 1e5;  // Pa
  bdem::StressPiston piston(1, bdem::StressPath::constant(s), p);
  piston.update(sim);
  double peak = 0;
  bool finite = true;
  for (int k = 0; k < 40000; ++k) {
    sim.step();
    piston.update(sim);
    peak = std::max(peak, piston.stress());
    finite = finite && std::isfinite(piston.velocity());
  }
  const double z_eq = gap(s, int(N), kR);
  std::cout << "[stress_piston] hold: M " << p.mass << " kg, c " << piston.damping() << " N s/m, peak " << peak / s
            << " x target, final stress " << piston.stress() / s << " x target, wall " << sim.walls()[1].point.z() << " m (equilibrium "
            << z_eq << " m)\n";
  CHECK(finite);
  CHECK(piston.touching() == 9);
  CHECK(std::abs(piston.stress() / s - 1) < 1e-3);
  CHECK(std::abs(sim.walls()[1].point.z() - z_eq) < 1e-3 * (2 * kR - z_eq));
  CHECK(peak < 1.3 * s);  // a critically damped piston on K_a < its contact springs: a bounded overshoot from the first touch

  // ramp: the lag is (c v + M a) / A -> c r / K_a (stress) on the steady ramp
  const double rate = 2e8;  // Pa/s
  const double t0 = sim.time();
  piston.set_path(bdem::StressPath::ramp(s, rate, 1e9, t0));
  double lag = 0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    piston.update(sim);
    lag = piston.target() - piston.stress();
  }
  const double Ka = N * kK / 2;
  const double predicted = piston.damping() * rate / Ka;
  std::cout << "[stress_piston] ramp at " << rate << " Pa/s: lag " << lag << " Pa, c r / K_a = " << predicted << " Pa, dynamic stress "
            << piston.dynamic_stress() << " Pa, target " << piston.target() << " Pa\n";
  CHECK(lag > 0);
  CHECK(std::abs(lag / predicted - 1) < 0.05);
  CHECK(std::abs(piston.dynamic_stress() / lag - 1) < 0.05);

  // loss of contact: the spheres shrink; the piston must come down onto them again
  piston.set_path(bdem::StressPath::constant(s));
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    piston.update(sim);
  }
  for (std::size_t i = 0; i < sim.system().size(); ++i) sim.set_radius(bdem::Index(i), 0.9 * kR);
  int zero = 0;
  for (int k = 0; k < 60000; ++k) {
    sim.step();
    piston.update(sim);
    zero += piston.stress() == 0 ? 1 : 0;
  }
  const double z_eq2 = gap(s, int(N), 0.9 * kR);
  std::cout << "[stress_piston] after shrinking: " << zero << " steps without contact, stress " << piston.stress() / s
            << " x target, wall " << sim.walls()[1].point.z() << " m (equilibrium " << z_eq2 << " m)\n";
  CHECK(std::isfinite(piston.velocity()));
  CHECK(zero > 0);
  CHECK(std::abs(piston.stress() / s - 1) < 1e-3);
  CHECK(std::abs(sim.walls()[1].point.z() - z_eq2) < 1e-3 * (2 * kR - z_eq2));
}

// The velocity filter (StressPistonParams::velocity_filter_time T): the damper acts on v minus
// its running mean, so the steady-ramp lag c r / K_a of the plain damper goes away while the
// piston stays damped (same layer and piston as above; T = 20 periods of the piston on K_a).
TEST_CASE("StressPiston: with the velocity filter the ramp lag vanishes and the piston stays stable", "[stress_servo]") {
  const double N = kSide * kSide;
  double plain_lag = 0;
  for (const bool filtered : {false, true}) {
    Sim sim = make_layer(0.5);
    const double m = sim.system().mass[0];
    const double Ka = N * kK / 2, M = N * m;
    const double T = filtered ? 20 * 2 * std::numbers::pi * std::sqrt(M / Ka) : 0.0;
    bdem::StressPistonParams p{.area = kArea, .mass = M, .damping = 0, .damping_ratio = 1, .max_velocity = 0, .velocity_filter_time = T};
    sim.walls()[1].point.z() = 2 * kR;
    const double s = 1e5;  // Pa
    bdem::StressPiston piston(1, bdem::StressPath::constant(s), p);
    piston.update(sim);
    double peak = 0;
    for (int k = 0; k < 40000; ++k) {
      sim.step();
      piston.update(sim);
      peak = std::max(peak, piston.stress());
    }
    CHECK(std::isfinite(piston.velocity()));
    CHECK(std::abs(piston.stress() / s - 1) < 1e-3);  // settles on the target
    CHECK(std::abs(piston.filtered_velocity()) <= std::abs(piston.velocity()) + 1e-6);
    CHECK(peak < 2 * s);
    const double rate = 2e8;  // Pa/s
    piston.set_path(bdem::StressPath::ramp(s, rate, 1e9, sim.time()));
    double lag = 0, worst_late = 0;
    for (int k = 0; k < 20000; ++k) {
      sim.step();
      piston.update(sim);
      lag = piston.target() - piston.stress();
      if (k > 10000) worst_late = std::max(worst_late, std::abs(lag));
    }
    const double predicted = piston.damping() * rate / Ka;  // the plain damper's lag
    std::cout << "[stress_piston] ramp at " << rate << " Pa/s, velocity filter T = " << T << " s: lag " << lag
              << " Pa (worst in the second half " << worst_late << " Pa), c r / K_a = " << predicted << " Pa, hold peak " << peak / s
              << " x target\n";
    if (!filtered) {
      plain_lag = lag;
      CHECK(std::abs(lag / predicted - 1) < 0.05);
    } else {
      CHECK(worst_late < 0.05 * plain_lag);
      CHECK(std::abs(piston.dynamic_stress() - lag) < 0.05 * plain_lag);
      // and after the ramp stops, the piston settles on the new target
      const double s2 = piston.target();
      piston.set_path(bdem::StressPath::constant(s2));
      for (int k = 0; k < 40000; ++k) {
        sim.step();
        piston.update(sim);
      }
      CHECK(std::abs(piston.stress() / s2 - 1) < 1e-3);
      CHECK(std::abs(sim.walls()[1].point.z() - gap(s2, int(N), kR)) < 1e-3 * (2 * kR - gap(s2, int(N), kR)));
    }
  }
}

// Implicit contact (StressPistonParams::implicit_contact): a piston 400x lighter than the layer
// it can touch, at the layer's own time step, oscillates on its contact springs at omega_p dt
// of about 3 (above the explicit limit 2). The explicit update must blow up (or at least leave
// the target: the negative control, so that this case can fail), the implicit one must settle on
// the exact equilibrium and follow a ramp with the lag of its equation of motion, (c + K_t dt) r
// / K_a, which dynamic_stress() reports.
TEST_CASE("StressPiston: implicit contact keeps a light piston stable where the explicit update is not", "[stress_servo]") {
  const double N = kSide * kSide;
  const double s = 1e5;  // Pa
  for (const bool implicit : {false, true}) {
    Sim sim = make_layer(0.5);
    const double m = sim.system().mass[0], dt = double(sim.time_step());
    const double M = 0.0025 * N * m;
    const double omega_dt = std::sqrt(N * kK / M) * dt;
    bdem::StressPistonParams p{.area = kArea, .mass = M, .damping = 0, .damping_ratio = 0.3, .max_velocity = 0,
                               .implicit_contact = implicit};
    sim.walls()[1].point.z() = 2 * kR;
    bdem::StressPiston piston(1, bdem::StressPath::constant(s), p);
    bool finite = true, threw = false;
    double peak = 0;
    try {
      piston.update(sim);
      for (int k = 0; k < 40000 && finite; ++k) {
        sim.step();
        piston.update(sim);
        peak = std::max(peak, piston.stress());
        finite = std::isfinite(piston.stress()) && std::isfinite(sim.walls()[1].point.z());
      }
    } catch (const bdem::Error&) {
      threw = true;
    }
    const double z_eq = gap(s, int(N), kR);
    std::cout << "[stress_piston] light piston, implicit " << implicit << ": omega_p dt " << omega_dt << ", threw " << threw
              << ", final stress " << piston.stress() / s << " x target, peak " << peak / s << " x target, K_t "
              << piston.implicit_stiffness() << " N/m\n";
    REQUIRE(omega_dt > 2.5);  // beyond the explicit limit
    if (!implicit) {
      CHECK((threw || !finite || std::abs(piston.stress() / s - 1) > 0.1 || peak > 10 * s));
      continue;
    }
    REQUIRE_FALSE(threw);
    CHECK(finite);
    CHECK(piston.touching() == 9);
    CHECK(piston.implicit_stiffness() == Approx(9 * kK));
    CHECK(std::abs(piston.stress() / s - 1) < 1e-3);
    CHECK(std::abs(sim.walls()[1].point.z() - z_eq) < 1e-3 * (2 * kR - z_eq));
    CHECK(peak < 2 * s);
    // ramp: lag (c + K_t dt) r / K_a, reported by dynamic_stress()
    const double rate = 2e8;  // Pa/s
    piston.set_path(bdem::StressPath::ramp(s, rate, 1e9, sim.time()));
    double lag = 0;
    for (int k = 0; k < 20000; ++k) {
      sim.step();
      piston.update(sim);
      lag = piston.target() - piston.stress();
    }
    const double Ka = N * kK / 2;
    const double predicted = (piston.damping() + piston.implicit_stiffness() * dt) * rate / Ka;
    std::cout << "[stress_piston] light piston ramp: lag " << lag << " Pa, (c + K_t dt) r / K_a = " << predicted
              << " Pa, dynamic stress " << piston.dynamic_stress() << " Pa\n";
    CHECK(std::isfinite(lag));
    CHECK(std::abs(lag / predicted - 1) < 0.05);
    CHECK(std::abs(piston.dynamic_stress() / lag - 1) < 0.05);
  }
}

TEST_CASE("StressPiston: bad parameters throw InvalidParameter naming the parameter", "[stress_servo]") {
  bdem::StressPistonParams p;
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("area"));
  p.area = 1;
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("mass"));
  p.mass = 1;
  p.damping_ratio = -1;
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("damping_ratio"));
  p.damping_ratio = 0;
  p.velocity_filter_time = -1e-3;
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("velocity_filter_time"));
  p.velocity_filter_time = 0;
  p.overshoot_fraction = -0.1;
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("overshoot_fraction"));
  p.overshoot_fraction = 0.1;
  p.overshoot_stiffness = std::nan("");
  CHECK_THROWS_WITH(bdem::StressPiston(0, bdem::StressPath::constant(1), p), Contains("overshoot_stiffness"));
}

// The overshoot bound (StressPistonParams::overshoot_fraction f; header comment of
// wall/stress_piston.hpp): the piston starts 0.02 r above the 3 x 3 spheres with a constant
// target and falls onto them. Fixed spheres and undamped contacts and piston: the piston lands on
// known springs K = N k (the heavy spheres: see land()), so the known answer is an overshoot of exactly f sqrt(K / K_ref) (the
// speed is clamped at v_f until the contact force reaches the load, then the piston oscillates
// with amplitude v_f sqrt(K M); a K_ref above K lowers it to f sqrt(K / K_ref)); without the bound it lands at its free-fall speed and exceeds
// the load several times over. The piston is 100x the layer's mass so that omega_p dt ~ 0.05.
namespace overshoot {
struct Landing {
  double overshoot = 0;  // (peak stress - target) / target
  double final_stress = 0;
  double v_limit = 0, k_ref = 0;
  bool finite = true;
};
Landing land(double f, double k_ref, bool fixed_spheres, double damping_ratio, std::size_t steps) {
  Sim sim = make_layer(1.0);  // undamped wall contacts
  const double N = kSide * kSide, m = sim.system().mass[0];
  // "fixed": 1e8 x heavier spheres (a fixed particle carries no wall force); over the 30 ms of
  // the test they move by < 1 % of the piston's contact deflection, and the step stays that of
  // the light layer
  if (fixed_spheres)
    for (std::size_t i = 0; i < sim.system().size(); ++i) {
      sim.mutable_system().mass[i] *= 1e8;
      sim.mutable_system().inv_mass[i] /= 1e8;
    }
  const double s = 1e5;  // Pa
  bdem::StressPistonParams p{.area = kArea, .mass = 100 * N * m, .damping = 0, .damping_ratio = damping_ratio, .max_velocity = 0,
                             .overshoot_fraction = f, .overshoot_stiffness = k_ref};
  bdem::StressPiston piston(1, bdem::StressPath::constant(s), p);  // the plane is 0.02 r above the spheres (make_layer)
  piston.update(sim);
  Landing out;
  double peak = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    sim.step();
    piston.update(sim);
    peak = std::max(peak, piston.stress());
    out.finite = out.finite && std::isfinite(piston.velocity());
  }
  out.overshoot = peak / s - 1;
  out.final_stress = piston.stress() / s;
  out.v_limit = piston.overshoot_velocity_limit();
  out.k_ref = piston.overshoot_stiffness();
  return out;
}
}  // namespace overshoot

TEST_CASE("StressPiston: the overshoot bound holds on the landing, with the known answer f sqrt(K / K_ref) on fixed springs",
          "[stress_servo]") {
  const double N = kSide * kSide, K = N * kK, f = 0.1;
  const std::size_t steps = 60000;
  const auto exact = overshoot::land(f, K, true, 0.0, steps);         // K_ref = K
  const auto stiffer = overshoot::land(f, 4 * K, true, 0.0, steps);   // K_ref = 4 K given: f sqrt(K / K_ref) = f / 2
  const auto learned = overshoot::land(f, 0.0, true, 0.0, steps);     // K_ref learned: k_w x 1 before the first touch, then 9 k_w
  const auto none = overshoot::land(0.0, 0.0, true, 0.0, steps);      // no bound: free fall onto the springs
  const auto free_damped = overshoot::land(f, K, false, 1.0, steps);  // mobile spheres, damped piston: below the bound, settles
  std::cout << "[stress_piston] overshoot bound f = " << f << ": K_ref = K " << exact.overshoot << " (v_f " << exact.v_limit
            << " m/s), K_ref = 4 K " << stiffer.overshoot << ", learned " << learned.overshoot << " (K_ref at the end "
            << learned.k_ref << " N/m), no bound " << none.overshoot << ", mobile spheres, damped " << free_damped.overshoot
            << " (final " << free_damped.final_stress << " x target)\n";
  CHECK(exact.finite);
  CHECK(exact.overshoot <= f * 1.02);
  CHECK(exact.overshoot >= f * 0.95);                       // the known answer, not just a bound
  CHECK(stiffer.overshoot == Approx(f / 2).epsilon(0.05));  // f sqrt(K / K_ref)
  // learned: K_ref = k_w before the first touch; the nine contacts touch in the same step and
  // the clamp of that step already uses 9 k_w, so the bound f holds without a hint
  CHECK(learned.k_ref == Approx(K));
  CHECK(learned.overshoot <= f * 1.02);
  CHECK(learned.overshoot >= f * 0.95);
  CHECK(none.overshoot > 10 * f);  // the test can fail: without the clamp the landing is far above the bound
  CHECK(free_damped.finite);
  CHECK(free_damped.overshoot <= f * 1.02);
  CHECK(std::abs(free_damped.final_stress - 1) < 1e-3);
}

