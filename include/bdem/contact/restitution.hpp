#pragma once
// Relations between the coefficient of restitution, the damping ratio and the contact duration
// for the linear spring-dashpot in the normal direction.
//
// Relative motion of two spheres in contact (effective mass m_eff, spring k, dashpot c):
//   m_eff d'' + c d' + k d = 0,  omega0 = sqrt(k / m_eff),  zeta = c / (2 sqrt(k m_eff)).
// bdem's contact law is repulsive only: the force max(k d + c d', 0) never pulls. The contact
// therefore ends when k d + c d' reaches zero, slightly before the overlap d returns to zero,
// and the restitution is not the textbook exp(-pi zeta / sqrt(1 - zeta^2)) of the law that
// is allowed to pull at the end of the contact. The functions below are exact for the
// repulsive-only law (underdamped and overdamped branches); `restitution_textbook` is given
// for comparison only.
#include <bdem/core/error.hpp>

#include <cmath>
#include <numbers>

namespace bdem {

/// Restitution of the repulsive-only linear spring-dashpot with damping ratio zeta >= 0.
inline double restitution_from_damping_ratio(double zeta) {
  if (!(zeta >= 0) || !std::isfinite(zeta)) throw_invalid("damping_ratio", zeta, ">= 0 and finite");
  if (zeta == 0) return 1.0;
  if (zeta < 1) {
    const double b = std::sqrt(1 - zeta * zeta);
    const double phi = std::atan2(2 * zeta * b, 2 * zeta * zeta - 1);  // omega_d * t at force zero
    return -std::exp(-zeta * phi / b) * (std::cos(phi) - zeta / b * std::sin(phi));
  }
  if (zeta == 1) {
    // Critically damped: d = v0 t exp(-t), force ~ exp(-t) (2 - t) vanishes at t = 2 (units of
    // 1/omega0), where d' / v0 = (1 - 2) exp(-2).
    return std::exp(-2.0);
  }
  // Overdamped: roots l+ = -1/q, l- = -q with q = zeta + sqrt(zeta^2 - 1) (no cancellation);
  // the force vanishes at t = 2 ln q / sqrt(zeta^2 - 1).
  const double g = std::sqrt(zeta * zeta - 1);
  const double q = zeta + g;
  const double lp = -1 / q, lm = -q;
  const double t = 2 * std::log(q) / g;
  return -(lp * std::exp(lp * t) - lm * std::exp(lm * t)) / (lp - lm);
}

/// Contact duration in units of 1/omega0 (multiply by sqrt(m_eff / k) for seconds).
inline double contact_duration_dimensionless(double zeta) {
  if (!(zeta >= 0) || !std::isfinite(zeta)) throw_invalid("damping_ratio", zeta, ">= 0 and finite");
  if (zeta == 0) return std::numbers::pi;
  if (zeta < 1) {
    const double b = std::sqrt(1 - zeta * zeta);
    return std::atan2(2 * zeta * b, 2 * zeta * zeta - 1) / b;
  }
  if (zeta == 1) return 2.0;
  const double g = std::sqrt(zeta * zeta - 1);
  return 2 * std::log(zeta + g) / g;
}

/// Contact duration (s) for stiffness k (N/m), effective mass m_eff (kg) and damping ratio zeta.
inline double contact_duration(double k, double m_eff, double zeta) {
  return contact_duration_dimensionless(zeta) * std::sqrt(m_eff / k);
}

/// Damping ratio that gives restitution e in (0, 1] with the repulsive-only law.
/// e(zeta) falls monotonically from 1 at zeta = 0 towards 0 as zeta grows; solved by bisection
/// on log(zeta) to full double precision.
inline double damping_ratio_from_restitution(double e) {
  if (!(e > 0 && e <= 1)) throw_invalid("restitution", e, "in (0, 1]");
  if (e == 1) return 0.0;
  double lo = 0.0, hi = 1.0;
  while (restitution_from_damping_ratio(hi) > e) {
    hi *= 2;
    if (hi > 1e12) throw_invalid("restitution", e, "large enough to be reached by a finite damping ratio");
  }
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (restitution_from_damping_ratio(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Textbook restitution exp(-pi zeta / sqrt(1 - zeta^2)) of the law that may pull at the end of
/// the contact (zeta < 1). Not used by bdem's laws; kept for comparisons and tests.
inline double restitution_textbook(double zeta) {
  return std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
}

/// Dashpot coefficient c = 2 zeta sqrt(k m_eff), N s/m.
inline double dashpot_coefficient(double zeta, double k, double m_eff) {
  return 2 * zeta * std::sqrt(k * m_eff);
}

}  // namespace bdem
