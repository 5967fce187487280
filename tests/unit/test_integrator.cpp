// Convergence order of the integrators, measured on a sphere resting on a plane under gravity:
// the sphere never leaves the plane, so the force k (r - z) - m g is linear and smooth and the
// motion is a harmonic oscillation about the equilibrium overlap with a known exact solution.
#include <bdem/bdem.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>

namespace {

using Vec = bdem::Vec3<double>;

using bdem::ScopedThreads;

template <class I>
struct OscillatorConfig : bdem::DefaultConfig<double> {
  using neighbor = bdem::BruteForce<double>;
  using integrator = I;
};

/// The oscillator: sphere (r = 1 cm, 2600 kg/m^3, m = 10.9 g) on the plane z = 0 of stiffness
/// 1e3 N/m, undamped (e = 1), under g = 9.81: equilibrium overlap d_eq = m g / k = 0.107 mm,
/// omega = sqrt(k/m) = 303 rad/s. Released at rest from overlap 1.5 d_eq, so the overlap stays in
/// [0.5, 1.5] d_eq: permanent contact, no kink in the force.
struct Oscillator {
  static constexpr double r = 0.01, rho = 2600, k = 1e3, g = 9.81;
  double m = bdem::sphere_mass(r, rho);
  double omega = std::sqrt(k / m);
  double d_eq = m * g / k;
  double amplitude = 0.5 * d_eq;
  /// Final time: 3.25 periods, where the sphere passes the equilibrium at full speed, so a phase
  /// error shows fully in the position.
  double T = 3.25 * 2 * bdem::pi<double> / omega;

  /// Exact height of the centre at time t with absolute damping rate eta (1/s).
  [[nodiscard]] double exact_z(double t, double eta = 0) const {
    const double gam = eta / 2, wd = std::sqrt(omega * omega - gam * gam);
    const double x = std::exp(-gam * t) * (-amplitude) * (std::cos(wd * t) + gam / wd * std::sin(wd * t));
    // With damping the equilibrium is unchanged: at rest the damping force vanishes.
    return r - d_eq + x;
  }

  /// Runs n steps of T/n with integrator I; returns the centre's height at T.
  template <class I>
  [[nodiscard]] double run(int n, I integrator = {}) const {
    bdem::System<double> s;
    s.add(Vec(0, 0, r - d_eq - amplitude), r, rho);
    bdem::PlaneWalls<double> walls;
    walls.add_plane("floor", Vec::Zero(), Vec(0, 0, 1), k, 1.0);
    bdem::Simulator<OscillatorConfig<I>> sim(std::move(s), {.neighbor = {},
                                                            .contact = {1.0, 1.0},  // no partner
                                                            .walls = walls,
                                                            .body_force = {Vec(0, 0, -g)},
                                                            .integrator = integrator});
    sim.set_time_step(T / n);
    double min_overlap = 1, max_overlap = 0;
    for (int i = 0; i < n; ++i) {
      sim.step();
      const double ov = r - sim.system().x[0].z();
      min_overlap = std::min(min_overlap, ov);
      max_overlap = std::max(max_overlap, ov);
    }
    // Permanent contact, as the test requires (otherwise the order would be spoilt by the kink).
    REQUIRE(min_overlap > 0.4 * d_eq);
    REQUIRE(max_overlap < 1.6 * d_eq);
    return sim.system().x[0].z();
  }
};

/// Errors at T for n0, 2 n0, 4 n0, 8 n0 steps, and the observed orders log2(e_k / e_{k+1}).
struct Convergence {
  std::array<double, 4> error{};
  std::array<double, 3> order{};
};

template <class I>
Convergence convergence(const Oscillator& osc, int n0, I integrator = {}, double eta = 0) {
  Convergence c;
  for (int k = 0; k < 4; ++k) c.error[k] = std::abs(osc.run<I>(n0 << k, integrator) - osc.exact_z(osc.T, eta));
  for (int k = 0; k < 3; ++k) c.order[k] = std::log2(c.error[k] / c.error[k + 1]);
  return c;
}

}  // namespace

TEST_CASE("The oscillator reference is the limit of the simulation", "[integrator]") {
  const ScopedThreads one(1);
  const Oscillator osc;
  // A run with omega dt = 2.5e-4 (80000 steps): the velocity Verlet error is
  // ~ A omega T (omega dt)^2 / 24 ~ 5e-8 A. Tolerance 1e-6 A leaves room for that and for the
  // round-off of 80000 position updates of a number ~1 cm (~1e-13 m against A = 5e-5 m).
  const double z = osc.run<bdem::VelocityVerlet<double>>(80000);
  INFO("z(T) = " << z << ", exact " << osc.exact_z(osc.T) << ", difference " << z - osc.exact_z(osc.T) << " m");
  CHECK(std::abs(z - osc.exact_z(osc.T)) <= 1e-6 * osc.amplitude);
}

TEST_CASE("Velocity Verlet converges with second order when the time step is halved", "[integrator][order]") {
  const ScopedThreads one(1);
  const Oscillator osc;
  // n0 = 200: omega dt = 0.1, asymptotic regime (next term relative O((omega dt)^2) ~ 1 %).
  const Convergence c = convergence<bdem::VelocityVerlet<double>>(osc, 200);
  INFO("errors " << c.error[0] << " " << c.error[1] << " " << c.error[2] << " " << c.error[3] << " m; orders "
                 << c.order[0] << " " << c.order[1] << " " << c.order[2]);
  STATIC_REQUIRE(bdem::VelocityVerlet<double>::order == 2);
  // Tolerance +-0.3 on the observed order (brief): distinguishes order 2 from 1 and 3 clearly.
  for (double p : c.order) CHECK(std::abs(p - bdem::VelocityVerlet<double>::order) <= 0.3);
  // And it converges to the right answer: at omega dt = 0.0125 the error is a small fraction of
  // the amplitude (expected A omega T (omega dt)^2 / 24 ~ 1.3e-4 A; bound 1e-3 A).
  CHECK(c.error[3] <= 1e-3 * osc.amplitude);
}

TEST_CASE("Symplectic Euler converges with first order when the time step is halved", "[integrator][order]") {
  const ScopedThreads one(1);
  const Oscillator osc;
  const Convergence c = convergence<bdem::SymplecticEuler<double>>(osc, 200);
  INFO("errors " << c.error[0] << " " << c.error[1] << " " << c.error[2] << " " << c.error[3] << " m; orders "
                 << c.order[0] << " " << c.order[1] << " " << c.order[2]);
  STATIC_REQUIRE(bdem::SymplecticEuler<double>::order == 1);
  // Tolerance +-0.3 on the observed order (brief).
  for (double p : c.order) CHECK(std::abs(p - bdem::SymplecticEuler<double>::order) <= 0.3);
  // First order: its error exceeds velocity Verlet's by far at the same step (sanity check that
  // the two integrators really differ; factor 10 is conservative, measured ~50 at n = 1600).
  const double vv = std::abs(osc.run<bdem::VelocityVerlet<double>>(1600) - osc.exact_z(osc.T));
  CHECK(c.error[3] > 10 * vv);
}

TEST_CASE("AbsoluteDamping with zero rate is exactly its inner integrator", "[integrator][damping]") {
  const ScopedThreads one(1);
  const Oscillator osc;
  bdem::AbsoluteDamping<bdem::VelocityVerlet<double>> off;
  off.eta = 0;
  const double a = osc.run<bdem::VelocityVerlet<double>>(400);
  const double b = osc.run(400, off);
  CHECK(std::memcmp(&a, &b, sizeof a) == 0);  // bitwise: eta = 0 skips the damping loop
}

TEST_CASE("AbsoluteDamping converges to the damped oscillator", "[integrator][damping]") {
  const ScopedThreads one(1);
  const Oscillator osc;
  bdem::AbsoluteDamping<bdem::VelocityVerlet<double>> damped;
  damped.eta = 50;  // 1/s: damping ratio eta / (2 omega) = 0.08
  const Convergence c = convergence(osc, 200, damped, damped.eta);
  INFO("errors " << c.error[0] << " " << c.error[1] << " " << c.error[2] << " " << c.error[3] << " m; orders "
                 << c.order[0] << " " << c.order[1] << " " << c.order[2]);
  // It converges (order at least 0.7, i.e. at least first order within the brief's +-0.3) ...
  for (double p : c.order) CHECK(p >= 0.7);
  // ... to the damped solution: the error at omega dt = 0.0125 is below 1 % of the amplitude.
  CHECK(c.error[3] <= 1e-2 * osc.amplitude);
}

TEST_CASE("AbsoluteDamping shows the order it declares", "[integrator][damping]") {
  // KNOWN HEADER BUG (reported): integrator/velocity_verlet.hpp, AbsoluteDamping declares
  // `order = Inner::order` (2 with velocity Verlet), but the damping force -eta m v is evaluated
  // with the half-step velocity and reused for the next half kick, a lag of dt/2 that makes the
  // scheme first order for eta > 0 (measured ~1.0). Fix: treat the damping implicitly in the
  // final half kick, v = (v_half + dt/2 f/m) / (1 + eta dt/2), then store f - eta m v in s.f;
  // this measures order 2.0.
  const ScopedThreads one(1);
  const Oscillator osc;
  using D = bdem::AbsoluteDamping<bdem::VelocityVerlet<double>>;
  D damped;
  damped.eta = 50;
  const Convergence c = convergence(osc, 200, damped, damped.eta);
  INFO("orders " << c.order[0] << " " << c.order[1] << " " << c.order[2] << ", declared " << D::order);
  for (double p : c.order) CHECK(std::abs(p - D::order) <= 0.3);
}
