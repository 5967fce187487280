#pragma once
// Weibull statistics of strengths (seed section 4, Eq. 5; model.md §7.5).
//
// Model: survival probability P_s(sigma) = exp[-(sigma / sigma0)^m], Weibull modulus m,
// sigma0 = the stress at which P_s = 1/e ~ 37 % survive.
//
// weibull_fit (the seed's procedure, after McDowell & Amon [44]): sort the M strengths
// ascending, rank k = 1..M, P_s,k = 1 - k/(M + 1) (Eq. 5); ordinary least squares of
// y = ln(ln(1/P_s)) on x = ln(sigma):
//   m = Sxy / Sxx,  c = y_mean - m x_mean,  sigma0 = exp(-c/m)  (where y = 0, i.e. P_s = 1/e),
//   R^2 = Sxy^2 / (Sxx Syy)   (coefficient of determination = squared correlation).
// m_hat/m and m (ln sigma0_hat - ln sigma0) have distributions that depend on M only. Measured
// at M = 20 (20000 replicate sets, tests/unit/test_weibull.cpp): E[m_hat]/m = 0.893 (bias
// -10.7 % +- 0.15 %, mean ranks with y regressed on x underestimate m), sd(m_hat)/m = 0.205;
// E[ln sigma0_hat] - ln sigma0 = +0.042/m (+1.7 % at m = 2.5), sd = 0.24/m. So a 20-stone
// series as in the seed's Table 2 determines m to about +-20 % and sigma0 to about +-10 %.
//
// weibull_mle: maximum likelihood, for comparison. m solves
//   g(m) = sum(x_i^m ln x_i) / sum(x_i^m) - 1/m - mean(ln x_i) = 0
// (g is strictly increasing, so the root is unique), by Newton iteration safeguarded by a
// bisection bracket; sigma0 = (mean(x_i^m))^(1/m). Known small-sample bias: E[m_ML] ~ m (M -
// 0.68)/(M - 2) (Ross 1994), +7 % at M = 20.
//
// Strengths are in any stress unit (Pa in bdem); sigma0 comes out in the same unit.
#include <bdem/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <vector>

namespace bdem {

/// Result of the regression fit of Eq. 5.
struct WeibullFit {
  double modulus = 0;     ///< m (slope), dimensionless
  double sigma0 = 0;      ///< scale, stress at P_s = 1/e, unit of the input
  double intercept = 0;   ///< c of y = m x + c, with x = ln(sigma / 1 unit)
  double r_squared = 0;   ///< coefficient of determination of the fit, [0, 1]
  std::vector<double> sorted;    ///< strengths in ascending order (rank k = index + 1)
  std::vector<double> survival;  ///< P_s,k = 1 - k/(M+1), decreasing
  std::vector<double> x;         ///< ln(sorted), plot abscissa
  std::vector<double> y;         ///< ln(ln(1/P_s)), plot ordinate (increasing)
  [[nodiscard]] std::size_t samples() const { return sorted.size(); }
};

/// Result of the maximum-likelihood fit.
struct WeibullMle {
  double modulus = 0;         ///< m
  double sigma0 = 0;          ///< scale, unit of the input
  double log_likelihood = 0;  ///< at the optimum, with the density in 1/(unit of the input)
  int iterations = 0;         ///< Newton / bisection steps used
  bool converged = false;     ///< |dm| <= tol m reached within max_iterations
};

namespace detail {

[[noreturn]] inline void throw_bad_strength(double v, std::size_t i, std::size_t n) {
  std::ostringstream os;
  os.precision(17);
  os << "invalid parameter 'strength' = " << v << ": must be finite and > 0 (sample " << (i + 1)
     << " of " << n << ")";
  throw InvalidParameter(os.str());
}

/// Checks M >= 2, every value finite and > 0, not all equal. Returns the values sorted.
inline std::vector<double> checked_sorted_strengths(std::span<const double> s) {
  if (s.size() < 2)
    throw_invalid("strength count", double(s.size()), ">= 2 (a Weibull fit needs at least two strengths)");
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!(s[i] > 0) || !std::isfinite(s[i])) throw_bad_strength(s[i], i, s.size());
  std::vector<double> v(s.begin(), s.end());
  std::sort(v.begin(), v.end());
  if (v.front() == v.back())
    throw_invalid("strength", v.front(), "not the same for every sample (the Weibull modulus is undefined)");
  return v;
}

}  // namespace detail

/// Survival probability P_s = exp[-(sigma/sigma0)^m].
inline double weibull_survival(double sigma, double modulus, double sigma0) {
  return std::exp(-std::pow(sigma / sigma0, modulus));
}

/// The "perfect" sample of size M: sigma_k = sigma0 (ln(1/P_s,k))^(1/m) with P_s,k = 1 -
/// k/(M+1), k = 1..M (ascending). weibull_fit of it returns m, sigma0 exactly and R^2 = 1.
inline std::vector<double> weibull_plotting_sample(std::size_t M, double modulus, double sigma0) {
  require_positive("weibull_modulus", modulus);
  require_positive("sigma0", sigma0);
  std::vector<double> v(M);
  for (std::size_t k = 1; k <= M; ++k) {
    const double ps = 1.0 - double(k) / double(M + 1);
    v[k - 1] = sigma0 * std::pow(std::log(1.0 / ps), 1.0 / modulus);
  }
  return v;
}

/// The seed's Weibull analysis (Eq. 5 and least squares); see the file comment. Throws
/// InvalidParameter for fewer than 2 strengths, a non-finite or non-positive strength, or
/// strengths that are all equal.
inline WeibullFit weibull_fit(std::span<const double> strengths) {
  WeibullFit f;
  f.sorted = detail::checked_sorted_strengths(strengths);
  const std::size_t M = f.sorted.size();
  f.survival.resize(M);
  f.x.resize(M);
  f.y.resize(M);
  double xm = 0, ym = 0;
  for (std::size_t k = 1; k <= M; ++k) {
    const double ps = 1.0 - double(k) / double(M + 1);
    f.survival[k - 1] = ps;
    f.x[k - 1] = std::log(f.sorted[k - 1]);
    f.y[k - 1] = std::log(-std::log(ps));
    xm += f.x[k - 1];
    ym += f.y[k - 1];
  }
  xm /= double(M);
  ym /= double(M);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < M; ++k) {
    const double dx = f.x[k] - xm, dy = f.y[k] - ym;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  f.modulus = sxy / sxx;
  f.intercept = ym - f.modulus * xm;
  f.sigma0 = std::exp(xm - ym / f.modulus);  // = exp(-intercept / m), without the cancellation
  f.r_squared = sxy * sxy / (sxx * syy);
  return f;
}

/// Maximum-likelihood Weibull fit (see the file comment). tol: relative tolerance on m.
/// Same input checks as weibull_fit.
inline WeibullMle weibull_mle(std::span<const double> strengths, double tol = 1e-12, int max_iterations = 200) {
  require_positive("tol", tol);
  require_range("max_iterations", max_iterations, 1, 1000000);
  const std::vector<double> v = detail::checked_sorted_strengths(strengths);
  const std::size_t n = v.size();
  std::vector<double> t(n);
  double mu = 0;
  for (std::size_t i = 0; i < n; ++i) mu += std::log(v[i]);
  mu /= double(n);
  double var = 0;
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = std::log(v[i]) - mu;  // centred logs: scale free, no overflow in x^m
    var += t[i] * t[i];
  }
  var /= double(n);
  const double tmax = t.back();

  // Sums of w_i t_i^p with w_i = exp(m t_i - m tmax) in (0, 1].
  struct Sums { double s0, s1, s2; };
  auto sums = [&](double m) {
    Sums s{0, 0, 0};
    for (double ti : t) {
      const double w = std::exp(m * (ti - tmax));
      s.s0 += w;
      s.s1 += w * ti;
      s.s2 += w * ti * ti;
    }
    return s;
  };
  auto g = [&](double m, const Sums& s) { return s.s1 / s.s0 - 1.0 / m; };

  // Start: moment estimate from sd(ln x) = pi / (m sqrt 6).
  double m = std::numbers::pi / std::sqrt(6.0 * var);
  double lo = m, hi = m;
  for (int i = 0; i < 2000 && g(lo, sums(lo)) > 0; ++i) lo *= 0.5;
  for (int i = 0; i < 2000 && g(hi, sums(hi)) < 0; ++i) hi *= 2.0;

  WeibullMle r;
  for (int it = 1; it <= max_iterations; ++it) {
    const Sums s = sums(m);
    const double gm = g(m, s);
    r.iterations = it;
    if (gm == 0) {  // exact root
      r.converged = true;
      break;
    }
    if (gm < 0) lo = m; else hi = m;
    const double a1 = s.s1 / s.s0;
    const double dg = s.s2 / s.s0 - a1 * a1 + 1.0 / (m * m);  // > 0
    double next = m - gm / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    const double dm = next - m;
    m = next;
    if (std::abs(dm) <= tol * m) {
      r.converged = true;
      break;
    }
  }
  const Sums s = sums(m);
  // sigma0^m = mean(x^m): ln sigma0 = mu + tmax + ln(s0/n)/m.
  const double ln_s0 = mu + tmax + std::log(s.s0 / double(n)) / m;
  r.modulus = m;
  r.sigma0 = std::exp(ln_s0);
  double ll = double(n) * (std::log(m) - m * ln_s0);
  for (double x : v) {
    const double lx = std::log(x);
    ll += (m - 1.0) * lx - std::exp(m * (lx - ln_s0));
  }
  r.log_likelihood = ll;
  return r;
}

}  // namespace bdem
