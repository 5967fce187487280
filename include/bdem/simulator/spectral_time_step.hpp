#pragma once
// The stable time step of the current configuration from the spectrum of the linearised system,
// as a companion to Simulator::critical_time_step() (a guaranteed but conservative bound).
//
// Velocity Verlet is stable for omega_max h < 2, omega_max^2 the largest eigenvalue of
// A = M^-1/2 K M^-1/2, K the stiffness matrix of the springs acting now: every intact bond,
// every touching unbonded pair (the contact law's pair stiffness) and every wall contact, each
// a central spring k n n^T (a frictional contact law on spheres that do not spin,
// Config::locked_spin, adds its tangential spring k_t (I - n n^T) to the pair, and a frictional
// wall its k_t to the wall contact; frictional laws or walls on spinning spheres and shear bonds
// are refused) (the geometric stiffness of the prestress, ~ force / distance, is
// left out: it is ~1e-3 of k at the strains of rock). critical_time_step() bounds omega_max^2
// by Gershgorin's row sums and adds `max_contacts` contacts per particle that may form later; for
// a bonded packing it is 2-3 times too small. Here omega_max^2 is found by the Lanczos iteration
// (matrix-free: one pass over bonds, contacts and walls per iteration; no reorthogonalisation,
// which does not disturb the largest Ritz value), and the residual of its Ritz pair bounds the
// error: an eigenvalue of A lies within `residual` of the estimate.
//
//   dt_spectral = 2 / sqrt(lambda_max + residual) * (sqrt(1 + zeta^2) - zeta)
//
// with zeta the largest damping ratio of the system (as in critical_time_step()). Contacts that
// form after the call (a platen arriving, fragments colliding) raise omega_max. For them
// `time_step_with_allowance` adds the guard's own contact terms (sim.max_contacts() contacts of
// the contact stiffness against the lightest particle, and up to three walls, per particle:
// Gershgorin's bound of the springs that may appear) to the estimate; by Weyl's inequality the
// top eigenvalue of the sum is at most the sum of the two, so that step holds (for the linear
// system) whatever contacts of that kind form later, as long as the bonds and contacts present now
// do not stiffen. It is never below critical_time_step() (the larger of the two bounds).
// The result is deterministic (fixed start vector, sums in index order: the contacts are sorted
// by their particle indices first) and independent of the thread count (it runs on the calling
// thread). certify_time_step(sim) turns time_step_with_allowance into a TimeStepCertificate that
// Simulator::set_time_step(dt, certificate) accepts; set_spectral_time_step(sim, fraction) sets
// fraction x that step in one go (what the scenes' time_step_method = spectral does).
#include <bdem/concepts/concepts.hpp>
#include <bdem/core/error.hpp>
#include <bdem/core/types.hpp>
#include <bdem/data/system.hpp>
#include <bdem/simulator/simulator.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace bdem {

struct SpectralTimeStep {
  double omega_max_squared = 0;  ///< Ritz estimate of the largest eigenvalue of M^-1/2 K M^-1/2, rad^2/s^2
  double residual = 0;           ///< an eigenvalue of A lies within this of the estimate, rad^2/s^2
  double damping_ratio = 0;      ///< largest damping ratio used for the step
  double time_step = 0;          ///< stable step (s) from omega_max_squared + residual; inf without springs
  double allowance = 0;          ///< Gershgorin bound of the contacts that may form later, rad^2/s^2
  double time_step_with_allowance = 0;  ///< stable step (s) from omega_max_squared + residual + allowance, at least the guard's
  int iterations = 0;            ///< Lanczos iterations done
};

/// The spectral stable time step of `sim` now (see the header comment). `max_iterations`
/// Lanczos steps at most (default 80); stops early once the residual is below `tolerance` x the
/// estimate.
template <class Sim>
[[nodiscard]] SpectralTimeStep spectral_time_step(const Sim& sim, int max_iterations = 80, double tolerance = 1e-6) {
  using S = typename Sim::scalar;
  if constexpr (Sim::bond_shear)
    throw InvalidParameter("time_step_method = spectral: the spectral step models central springs only, not the "
                           "tangential springs of shear bonds (ShearBondStore); use time_step_method = guard");
  if constexpr (Sim::tangential_contacts && !Sim::locked_spin)
    throw InvalidParameter("time_step_method = spectral: the spectral step does not model the spin of spheres under "
                           "frictional contacts (a config with rotation); use time_step_method = guard");
  if constexpr (Sim::has_walls && Sim::system_type::has_rotation) {
    if constexpr (requires { sim.walls().any_frictional(); })
      if (sim.walls().any_frictional())
        throw InvalidParameter("time_step_method = spectral: the spectral step does not model the spin of spheres under "
                               "frictional walls (a config with rotation); use time_step_method = guard");
  }
  require_range("max_iterations", max_iterations, 1, 100000);
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw_invalid("tolerance", tolerance, ">= 0 and finite");
  const auto& sys = sim.system();
  const std::size_t n = sys.size();
  SpectralTimeStep out;
  out.time_step = std::numeric_limits<double>::infinity();

  std::vector<double> w_inv(n, 0.0);  // 1 / sqrt(m_i), 0 for fixed or removed particles
  for (std::size_t i = 0; i < n; ++i)
    if (sys.is_mobile(i) && !(sys.flags[i] & flag::removed)) w_inv[i] = 1.0 / std::sqrt(double(sys.mass[i]));

  // The touching unbonded pairs, each once (i < j), in index order: the result does not depend
  // on the order in which the neighbor structure lists them (thread count, time of its last
  // rebuild, a restored checkpoint).
  struct Pair {
    std::size_t i, j;
    double k, kt;  // normal and tangential spring (kt = 0 for frictionless laws)
    Eigen::Vector3d e;
  };
  // the normal spring of a frictional law is its normal_stiffness, of the others the pair stiffness
  auto pair_springs = [&](std::size_t i, std::size_t j) -> std::pair<double, double> {
    if constexpr (Sim::tangential_contacts)
      return {double(sim.contact().normal_stiffness()), double(sim.contact().tangential_stiffness())};
    else
      return {double(contact_stiffness(sim.contact(), sys.radius[i], sys.radius[j])), 0.0};
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < n; ++i) {
    if (sys.flags[i] & flag::removed) continue;
    sim.for_each_contact(Index(i), [&](Index j, S, const Vec3<S>& nrm) {
      if (std::size_t(j) <= i) return;  // each pair once
      const auto [k, kt] = pair_springs(i, std::size_t(j));
      pairs.push_back({i, std::size_t(j), k, kt, nrm.template cast<double>()});
    });
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });

  // y = A x, x and y of length 3n.
  auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
    std::fill(y.begin(), y.end(), 0.0);
    auto spring = [&](std::size_t i, std::size_t j, double k, const Eigen::Vector3d& e) {
      const Eigen::Vector3d ui(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      const Eigen::Vector3d uj(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
      const double s = k * e.dot(ui * w_inv[i] - uj * w_inv[j]);
      for (int d = 0; d < 3; ++d) {
        y[3 * i + d] += s * e[d] * w_inv[i];
        y[3 * j + d] -= s * e[d] * w_inv[j];
      }
    };
    if constexpr (Sim::has_bonds) {
      const auto& B = sim.bonds();
      for (std::size_t b = 0; b < B.size(); ++b) {
        if (!B.alive[b]) continue;
        const std::size_t i = B.i[b], j = B.j[b];
        const Eigen::Vector3d d = (sys.x[i] - sys.x[j]).template cast<double>();
        const double len = d.norm();
        if (len > 0) spring(i, j, double(B.stiffness[b]), d / len);
      }
    }
    for (const Pair& c : pairs) {
      spring(c.i, c.j, c.k, c.e);
      if (c.kt > 0) {
        // the tangential spring kt (I - e e^T): kt on each of two directions perpendicular to e
        const Eigen::Vector3d a = c.e.unitOrthogonal(), b = c.e.cross(a);
        spring(c.i, c.j, c.kt, a);
        spring(c.i, c.j, c.kt, b);
      }
    }
    if constexpr (Sim::has_walls) {
      const auto& W = sim.walls();
      for (std::size_t i = 0; i < n; ++i) {
        if (w_inv[i] == 0) continue;
        for (std::size_t w = 0; w < W.size(); ++w) {
          if (!W.touches(w, sys.x[i], sys.radius[i])) continue;
          const Eigen::Vector3d e = W.contact_normal(w, sys.x[i]).template cast<double>();  // a plane's normal, or a box's contact direction
          auto wall_spring = [&](double k, const Eigen::Vector3d& u) {
            const double s = k * w_inv[i] * w_inv[i] * (u[0] * x[3 * i] + u[1] * x[3 * i + 1] + u[2] * x[3 * i + 2]);
            for (int d = 0; d < 3; ++d) y[3 * i + d] += s * u[d];
          };
          wall_spring(double(W[w].law.stiffness()), e);
          if constexpr (requires { W.frictional(w); }) {
            if (W.frictional(w)) {  // a frictional wall's tangential spring kt (I - e e^T)
              const double kt = double(W[w].tangential_stiffness());
              const Eigen::Vector3d a = e.unitOrthogonal();
              wall_spring(kt, a);
              wall_spring(kt, e.cross(a));
            }
          }
        }
      }
    }
  };

  // Lanczos from a fixed pseudo-random start vector (a simple LCG: no library state involved).
  const std::size_t m = 3 * n;
  std::vector<double> v(m, 0.0), v_prev(m, 0.0), w(m, 0.0);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  double norm2 = 0;
  for (std::size_t q = 0; q < m; ++q) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    v[q] = (w_inv[q / 3] > 0) ? double(state >> 11) * 0x1.0p-53 - 0.5 : 0.0;
    norm2 += v[q] * v[q];
  }
  if (!(norm2 > 0)) return out;
  for (double& a : v) a /= std::sqrt(norm2);

  std::vector<double> alpha, beta;  // diagonal and off-diagonal of the tridiagonal matrix
  double beta_prev = 0;
  double theta = 0, resid = std::numeric_limits<double>::infinity();
  for (int it = 0; it < max_iterations; ++it) {
    apply(v, w);
    double a = 0;
    for (std::size_t q = 0; q < m; ++q) a += w[q] * v[q];
    for (std::size_t q = 0; q < m; ++q) w[q] -= a * v[q] + beta_prev * v_prev[q];
    double b = 0;
    for (std::size_t q = 0; q < m; ++q) b += w[q] * w[q];
    b = std::sqrt(b);
    alpha.push_back(a);
    out.iterations = it + 1;
    // largest Ritz value and its residual beta_k |last component of its eigenvector|
    const auto k = static_cast<Eigen::Index>(alpha.size());
    Eigen::VectorXd diag = Eigen::Map<const Eigen::VectorXd>(alpha.data(), k);
    Eigen::VectorXd sub = k > 1 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(beta.data(), k - 1)) : Eigen::VectorXd();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
    es.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
    Eigen::Index top = 0;
    es.eigenvalues().maxCoeff(&top);
    theta = es.eigenvalues()[top];
    resid = b * std::abs(es.eigenvectors()(k - 1, top));
    if (theta > 0 && resid <= tolerance * theta) break;
    if (!(b > 1e-300 * std::max(1.0, std::abs(theta)))) break;  // invariant subspace found: exact
    beta.push_back(b);
    for (std::size_t q = 0; q < m; ++q) {
      v_prev[q] = v[q];
      v[q] = w[q] / b;
    }
    beta_prev = b;
  }
  out.omega_max_squared = theta;
  out.residual = std::isfinite(resid) ? resid : 0.0;

  // largest damping ratio, as in critical_time_step()
  double zeta = double(sim.contact().damping_ratio());
  if constexpr (Sim::has_walls) zeta = std::max(zeta, double(sim.walls().max_damping_ratio()));
  if constexpr (Sim::has_bonds) {
    const auto& B = sim.bonds();
    for (std::size_t b = 0; b < B.size(); ++b) {
      if (!B.alive[b]) continue;
      const double mi = sys.mass[B.i[b]], mj = sys.mass[B.j[b]];
      const double k = B.stiffness[b];
      if (k > 0) zeta = std::max(zeta, double(B.damping[b]) / (2.0 * std::sqrt(k * mi * mj / (mi + mj))));
    }
  }
  out.damping_ratio = zeta;
  const double factor = std::sqrt(1.0 + zeta * zeta) - zeta;
  const double lam = out.omega_max_squared + out.residual;
  if (lam > 0) out.time_step = 2.0 / std::sqrt(lam) * factor;

  // the guard's terms for contacts that may form (Simulator::critical_time_step without bonds)
  const double kc = double(sim.contact().stiffness());
  double kw = 0, nw = 0;
  if constexpr (Sim::has_walls) {
    kw = double(sim.walls().max_stiffness());
    nw = double(std::min<std::size_t>(sim.walls().size(), 3));
  }
  const double m_min = double(sys.min_mobile_mass());
  if (std::isfinite(m_min)) {
    for (std::size_t i = 0; i < n; ++i) {
      if (w_inv[i] == 0) continue;
      const double mi = sys.mass[i];
      out.allowance = std::max(out.allowance, sim.max_contacts() * kc * (1.0 / mi + 1.0 / std::sqrt(mi * m_min)) + nw * kw / mi);
    }
  }
  const double lam_a = lam + out.allowance;
  out.time_step_with_allowance = lam_a > 0 ? 2.0 / std::sqrt(lam_a) * factor : std::numeric_limits<double>::infinity();
  // The guard's step is a bound of its own (it counts a present contact once, the sum above
  // counts it in both terms): the larger of two valid bounds is valid.
  out.time_step_with_allowance = std::max(out.time_step_with_allowance, double(sim.critical_time_step()));
  return out;
}

namespace detail {
struct TimeStepCertifier {
  template <class Sim>
  static TimeStepCertificate issue(const Sim& sim, double limit) {
    return TimeStepCertificate(limit, static_cast<const void*>(&sim), sim.steps());
  }
};
}  // namespace detail

/// The certificate of the step `st.time_step_with_allowance` (st = spectral_time_step(sim), of
/// sim as it is now) for Simulator::set_time_step(dt, certificate).
template <class Sim>
[[nodiscard]] TimeStepCertificate certify_time_step(const Sim& sim, const SpectralTimeStep& st) {
  return detail::TimeStepCertifier::issue(sim, st.time_step_with_allowance);
}
/// Computes the spectral step of sim now and certifies its time_step_with_allowance.
template <class Sim>
[[nodiscard]] TimeStepCertificate certify_time_step(const Sim& sim) {
  return certify_time_step(sim, spectral_time_step(sim));
}

/// Sets the time step of sim to min(fraction x the spectral step with allowance of the
/// configuration now, max_step) through its certificate, and returns the spectral step (one
/// Lanczos run). Throws InvalidParameter naming `fraction` unless 0 < fraction <= 1 and
/// `max_step` unless it is > 0 (nothing changed then).
template <class Sim>
SpectralTimeStep set_spectral_time_step(Sim& sim, double fraction, double max_step = std::numeric_limits<double>::infinity()) {
  require_range("fraction", fraction, 0.0, 1.0, false, true);
  if (!(max_step > 0)) throw_invalid("max_step", max_step, "> 0", "s");
  const SpectralTimeStep st = spectral_time_step(sim);
  const double dt = std::min(fraction * st.time_step_with_allowance, max_step);
  if (!(dt > 0) || !std::isfinite(dt))
    throw_invalid("spectral time step", dt, "> 0 and finite (a system without springs has no spectral step: use set_time_step)", "s");
  using S = typename Sim::scalar;
  // the scalar's rounding must not lift the step over its limit
  S h = S(dt);
  if (double(h) > st.time_step_with_allowance) h = std::nextafter(h, S(0));
  sim.set_time_step(h, certify_time_step(sim, st));
  return st;
}

}  // namespace bdem
