// Hard case 1: an undamped bonded lattice with stiff clusters, integrated near the stability
// limit of the time-step guard.
//
// A stress-free FCC block of 40 equal spheres, every nearest-neighbour pair bonded (NeverFails,
// no bond or contact damping), some bonds in unbreakable clusters 5x stiffer (bond_overlaps with
// cluster_fraction), started from a small random displacement and random velocities. The exact
// highest angular frequency of the bond network, omega_max, is computed here from the
// eigenvalues of M^-1/2 K M^-1/2 (K the stiffness matrix of the central springs at the
// reference configuration), so the test knows the true stability limit dt_true = 2 / omega_max
// of velocity Verlet and can tell how conservative Simulator::critical_time_step() is.
//
// Energy bound used below (exact for the linearised system). For x'' = -w^2 x velocity Verlet
// with step h conserves I = v^2 / (1 - c) + w^2 x^2 exactly, c = (w h / 2)^2 (a two-line check:
// the map has determinant 1 and this quadratic form is its invariant). Since the mode energy is
// E = (v^2 + w^2 x^2) / 2, (1 - c) I / 2 <= E <= I / 2: a mode's energy swings between those
// limits and nowhere else. Summed over the normal modes: E(t) / E(0) is in
// [1 - c_max, 1 / (1 - c_max)], so |E(t) - E(0)| / E(0) <= c_max / (1 - c_max), c_max =
// (omega_max h / 2)^2. Geometric nonlinearity (displacements ~1e-4 of the spacing) perturbs the
// frequencies by ~1e-4 relative, negligible against that bound.
#include <catch2/catch.hpp>

#include <bdem/bdem.hpp>
#include <bdem/generate/bonding.hpp>
#include <bdem/simulator/spectral_time_step.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

namespace {

using Vec = bdem::Vec3<double>;

struct LatticeCfg : bdem::DefaultConfig<double> {
  using walls = bdem::NoWalls<double>;
  using body_force = bdem::NoBodyForce<double>;
  using bonds = bdem::BondStore<double>;
  using failure = bdem::NeverFails<double>;
};
using Sim = bdem::Simulator<LatticeCfg>;

constexpr double kR = 1e-3;       // sphere radius, m
constexpr double kRho = 2650;     // kg/m^3
constexpr double kSpacing = 2 * kR;  // nearest-neighbour distance of the lattice, m

/// FCC sites (i, j, k) a/2 with i + j + k even, a = sqrt(2) * spacing.
std::vector<Vec> fcc_sites(int nx, int ny, int nz, double spacing) {
  const double h = 0.5 * std::sqrt(2.0) * spacing;
  std::vector<Vec> p;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if ((i + j + k) % 2 == 0) p.emplace_back(h * i, h * j, h * k);
  return p;
}

struct Lattice {
  bdem::System<double> sys;
  bdem::BondStore<double> bonds;
  std::size_t cluster_bonds = 0;
  double k_bond = 0;  // ordinary bond stiffness, N/m
};

/// 40 spheres on FCC sites, radius a hair above half the spacing so that nearest neighbours
/// overlap by 2e-9 m and bond_overlaps bonds exactly them; rest lengths are then set to the
/// bonded distance, so the lattice is stress-free.
Lattice make_lattice(std::uint64_t seed) {
  Lattice L;
  for (const Vec& p : fcc_sites(5, 4, 4, kSpacing)) L.sys.add(p, kR * (1 + 1e-6), kRho);
  bdem::BondParams bp;
  bp.modulus = 100e9;
  bp.damping_ratio = 0;
  bp.cluster_fraction = 0.3;
  bp.cluster_stiffness_factor = 5;
  std::mt19937_64 rng(seed);
  auto bonded = bdem::bond_overlaps(L.sys, bp, rng);
  L.bonds = std::move(bonded.bonds);
  L.bonds.rest_length.resize(L.bonds.size());
  double kmin = 1e300;
  for (std::size_t b = 0; b < L.bonds.size(); ++b) {
    L.bonds.rest_length[b] = (L.sys.x[L.bonds.i[b]] - L.sys.x[L.bonds.j[b]]).norm();
    kmin = std::min(kmin, double(L.bonds.stiffness[b]));
    L.cluster_bonds += L.bonds.breakable[b] ? 0 : 1;
  }
  L.k_bond = kmin;
  return L;
}

/// Exact omega_max^2 (rad^2/s^2) of the bond network at the reference configuration.
double omega_max_squared(const Lattice& L) {
  const auto n = static_cast<Eigen::Index>(L.sys.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (std::size_t b = 0; b < L.bonds.size(); ++b) {
    const auto i = static_cast<Eigen::Index>(L.bonds.i[b]), j = static_cast<Eigen::Index>(L.bonds.j[b]);
    const Vec e = (L.sys.x[i] - L.sys.x[j]).normalized();
    const Eigen::Matrix3d kb = double(L.bonds.stiffness[b]) * e * e.transpose();
    K.block<3, 3>(3 * i, 3 * i) += kb;
    K.block<3, 3>(3 * j, 3 * j) += kb;
    K.block<3, 3>(3 * i, 3 * j) -= kb;
    K.block<3, 3>(3 * j, 3 * i) -= kb;
  }
  Eigen::VectorXd s(3 * n);
  for (Eigen::Index p = 0; p < n; ++p) s.segment<3>(3 * p).setConstant(1 / std::sqrt(double(L.sys.mass[p])));
  const Eigen::MatrixXd A = s.asDiagonal() * K * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

/// Gershgorin's bound on omega_max^2 over the bonds alone (the guard without its contact and wall
/// terms): max_i sum_b k_b (1/m_i + 1/sqrt(m_i m_j)).
double gershgorin_bonds(const Lattice& L) {
  std::vector<double> row(L.sys.size(), 0.0);
  for (std::size_t b = 0; b < L.bonds.size(); ++b) {
    const auto i = L.bonds.i[b], j = L.bonds.j[b];
    const double mi = L.sys.mass[i], mj = L.sys.mass[j], k = L.bonds.stiffness[b];
    row[i] += k * (1 / mi + 1 / std::sqrt(mi * mj));
    row[j] += k * (1 / mj + 1 / std::sqrt(mi * mj));
  }
  return *std::max_element(row.begin(), row.end());
}

/// The lattice with a random displacement (up to 1e-4 of the spacing per component) and random
/// velocities (up to 0.3 m/s per component, zero total momentum): bond and kinetic energy of the
/// same order, every normal mode excited.
Sim make_sim(const Lattice& L, std::uint64_t seed) {
  bdem::System<double> s = L.sys;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Vec mean = Vec::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += 1e-4 * kSpacing * Vec(u(rng), u(rng), u(rng));
    s.v[i] = 0.3 * Vec(u(rng), u(rng), u(rng));
    mean += s.v[i];
  }
  mean /= double(s.size());
  for (auto& v : s.v) v -= mean;
  // Contact stiffness = the ordinary bond stiffness (the scenes' choice); no pair that is not
  // bonded ever touches here (second neighbours are 2.8 r apart), but the guard counts contacts.
  return Sim(std::move(s), {.neighbor = bdem::VerletList<double>(0.2 * kR), .contact = {L.k_bond, 1.0},
                            .bonds = L.bonds});
}

struct EnergyTrace {
  double e0 = 0, max_rel = 0, first = 0, last = 0;
  std::vector<double> rel;  // |E - E0| / E0 per sample
  bool finite = true;
  /// max |E - E0| / E0 over the first `fraction` of the samples
  [[nodiscard]] double max_rel_until(double fraction) const {
    const auto n = static_cast<std::size_t>(fraction * double(rel.size()));
    return *std::max_element(rel.begin(), rel.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(n, 1)));
  }
};

/// Runs `steps` steps, sampling the total energy every `every` steps.
EnergyTrace run_trace(Sim& sim, std::size_t steps, std::size_t every) {
  EnergyTrace t;
  t.e0 = sim.energies().total();
  std::vector<double> e;
  e.reserve(steps / every);
  for (std::size_t s = 0; s < steps; s += every) {
    sim.run(every);
    const double et = sim.energies().total();
    if (!std::isfinite(et)) {
      t.finite = false;
      break;
    }
    e.push_back(et);
    t.rel.push_back(std::abs(et - t.e0) / t.e0);
    t.max_rel = std::max(t.max_rel, t.rel.back());
  }
  const std::size_t tenth = std::max<std::size_t>(1, e.size() / 10);
  for (std::size_t k = 0; k < tenth && e.size() >= tenth; ++k) {
    t.first += e[k] / double(tenth);
    t.last += e[e.size() - 1 - k] / double(tenth);
  }
  return t;
}

}  // namespace

TEST_CASE("An undamped bonded FCC lattice with 5x stiff clusters at 0.9 x the guard's step conserves energy over 1e6 steps",
          "[stability][bonds][energy]") {
  bdem::set_threads(1);
  const Lattice L = make_lattice(11);
  REQUIRE(L.sys.size() == 40);
  REQUIRE(L.cluster_bonds > 0);                 // the 5x stiff bonds are there
  REQUIRE(L.cluster_bonds < L.bonds.size());
  Sim sim = make_sim(L, 5);
  const double dt_guard = sim.critical_time_step();
  const double w2 = omega_max_squared(L);
  const double dt_true = 2 / std::sqrt(w2);
  const double h = 0.9 * dt_guard;
  sim.set_time_step(h);
  const double c = 0.25 * w2 * h * h;
  const double bound = c / (1 - c);
  const EnergyTrace t = run_trace(sim, 1000000, 100);
  const double drift = (t.last - t.first) / t.e0;
  // The same start at h / 2 over the first tenth of that physical time (2e5 steps).
  Sim half = make_sim(L, 5);
  half.set_time_step(0.5 * h);
  const EnergyTrace th = run_trace(half, 200000, 200);
  const double order_ratio = t.max_rel_until(0.1) / th.max_rel;
  const double dt_bonds_only = 2 / std::sqrt(gershgorin_bonds(L));
  std::cout << "[stability_bonded_lattice] N = " << L.sys.size() << ", bonds " << L.bonds.size() << " (" << L.cluster_bonds
            << " cluster), guard dt " << dt_guard << " s, true limit " << dt_true << " s (ratio " << dt_true / dt_guard
            << "; Gershgorin over the bonds alone " << dt_bonds_only << " s, ratio " << dt_true / dt_bonds_only
            << "); at 0.9 x guard: omega_max h = " << std::sqrt(w2) * h << ", max |E-E0|/E0 = " << t.max_rel
            << " (bound c/(1-c) = " << bound << "), drift last-first 10 % = " << drift << "; first 1e5 steps "
            << t.max_rel_until(0.1) << ", same time at h/2 " << th.max_rel << " (ratio " << order_ratio << ")\n";
  INFO("max rel energy error " << t.max_rel << ", bound " << bound << ", drift " << drift);
  REQUIRE(t.finite);
  REQUIRE_NOTHROW(sim.check_finite());
  CHECK(sim.steps() == 1000000);
  // The guard is a bound, never optimistic: its step is at most the true limit.
  CHECK(dt_guard <= dt_true);
  CHECK(dt_guard <= dt_bonds_only);  // the contact terms only lower it
  CHECK(dt_bonds_only <= dt_true);   // Gershgorin's theorem
  // The exact linear-system bound (file comment), with 10 % added for the nonlinearity and the
  // sampling; a non-symplectic or first-order scheme, or an unstable step, breaks it.
  CHECK(t.max_rel <= 1.1 * bound);
  // No secular trend: the mean energy of the last tenth of the samples is that of the first
  // tenth. Each window averages 1e5 steps, thousands of periods of the slowest mode, so the
  // bounded oscillations (amplitude ~5e-2 here) cancel to far below 1e-3 (measured 2e-6 to
  // 1.6e-4 over four seeds of lattice and start); a drift of 1e-3 per 9e5 steps is excluded.
  CHECK(std::abs(drift) <= 1e-3);
  // Second order: halving the step divides the energy error by 4 (c ~ h^2), by up to 4.8 for
  // the stiffest modes (c / (1 - c) at c = 0.21 and 0.05); a first-order error would give 2.
  // Measured 3.8 to 4.2 over four seeds; the band leaves room for the sampling of the maximum.
  CHECK(th.finite);
  CHECK(order_ratio >= 3.2);
  CHECK(order_ratio <= 5.5);
}

TEST_CASE("The time-step guard refuses 1.1 x its limit before anything runs, its bound is conservative and the true limit is sharp",
          "[stability][bonds][timestep]") {
  bdem::set_threads(1);
  const Lattice L = make_lattice(11);
  const double w2 = omega_max_squared(L);
  const double dt_true = 2 / std::sqrt(w2);

  SECTION("1.1 x the guard's step is refused, leaving the simulator untouched") {
    Sim sim = make_sim(L, 5);
    const double dt_guard = sim.critical_time_step();
    const auto x0 = sim.system().x;
    const auto v0 = sim.system().v;
    CHECK_THROWS_AS(sim.set_time_step(1.1 * dt_guard), bdem::UnstableTimeStep);
    CHECK(sim.time_step() == 0.0);  // not set
    CHECK(sim.steps() == 0);
    CHECK(sim.time() == 0.0);
    CHECK(sim.system().x == x0);
    CHECK(sim.system().v == v0);
    CHECK_THROWS_AS(sim.step(), bdem::Error);  // still no step to run with
    CHECK(sim.system().x == x0);
    // exactly at the limit it is accepted
    CHECK_NOTHROW(sim.set_time_step(dt_guard));
  }

  SECTION("0.9 x the true limit (above the guard's) is stable with the exact energy bound; 1.1 x diverges") {
    Sim stable = make_sim(L, 5);
    const double dt_guard = stable.critical_time_step();
    // the guard counts 12 contacts of the contact stiffness that never occur here, and
    // Gershgorin's bound over-estimates the bond network's omega_max: its step is conservative
    // by the factor printed below (the test requires at least that it is not optimistic).
    REQUIRE(dt_true > dt_guard);
    const double h = 0.9 * dt_true;
    stable.set_time_step(h, bdem::TimeStepCheck::allow_unstable);
    const double c = 0.25 * w2 * h * h;  // 0.81
    const double bound = c / (1 - c);    // 4.26
    const EnergyTrace t = run_trace(stable, 100000, 10);
    std::cout << "[stability_bonded_lattice] at 0.9 x true limit (" << h / dt_guard << " x guard): max |E-E0|/E0 = "
              << t.max_rel << " (bound " << bound << ")\n";
    REQUIRE(t.finite);
    CHECK(t.max_rel <= 1.1 * bound);

    // Just above the true limit the highest mode grows by |lambda| = 2.43 per step (root of
    // lambda^2 + (omega^2 h^2 - 2) lambda + 1 = 0 at omega h = 2.2): from the random start the
    // energy must exceed 1e6 E0 within a few hundred steps. The run stops there, well before
    // positions overflow.
    Sim unstable = make_sim(L, 5);
    const double h_bad = 1.1 * dt_true;
    unstable.set_time_step(h_bad, bdem::TimeStepCheck::allow_unstable);
    unstable.set_finite_check_every(1);
    const double e0 = unstable.energies().total();
    std::size_t diverged_at = 0;
    for (std::size_t s = 1; s <= 5000 && diverged_at == 0; ++s) {
      unstable.step();
      const double e = unstable.energies().total();
      if (!(e < 1e6 * e0)) diverged_at = s;
    }
    std::cout << "[stability_bonded_lattice] at 1.1 x true limit (" << h_bad / dt_guard
              << " x guard): energy > 1e6 E0 after " << diverged_at << " steps\n";
    CHECK(diverged_at > 0);
    CHECK(diverged_at < 1000);
  }
}

TEST_CASE("spectral_time_step finds the lattice's true limit: the dense eigenvalue within 1e-6", "[stability][bonds][timestep]") {
  bdem::set_threads(1);
  const Lattice L = make_lattice(11);
  Sim sim = make_sim(L, 5);
  sim.compute_forces();  // the neighbor lists exist: contacts can be listed (there are none)
  Lattice now = L;  // the dense eigenvalue at the displaced start, where the estimate is taken
  now.sys.x = sim.system().x;
  const double w2 = omega_max_squared(now);
  const bdem::SpectralTimeStep st = bdem::spectral_time_step(sim);
  std::cout << "[stability_bonded_lattice] spectral: omega_max^2 " << st.omega_max_squared << " (dense " << w2 << "), residual "
            << st.residual << ", " << st.iterations << " Lanczos iterations, step " << st.time_step << " s = "
            << st.time_step / sim.critical_time_step() << " x the guard's\n";
  CHECK(st.omega_max_squared == Approx(w2).epsilon(1e-6));
  CHECK(st.residual <= 1e-5 * w2);
  CHECK(st.time_step == Approx(2 / std::sqrt(w2)).epsilon(1e-5));
  CHECK(st.time_step > sim.critical_time_step());
}
