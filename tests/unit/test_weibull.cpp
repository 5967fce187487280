// Weibull analysis of strengths (seed section 4, Eq. 5): regression fit and maximum likelihood.
#include <bdem/analysis/weibull.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using Catch::Matchers::Contains;

namespace {

/// One Weibull variate by inverse transform, from 53 random bits (platform independent).
double draw_weibull(std::mt19937_64& rng, double m, double sigma0) {
  const double u = (double(rng() >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
  return sigma0 * std::pow(-std::log(u), 1.0 / m);
}

struct Moments {
  double n = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  void add(double x) { n += 1; s1 += x; s2 += x * x; s3 += x * x * x; s4 += x * x * x * x; }
  [[nodiscard]] double mean() const { return s1 / n; }
  [[nodiscard]] double var() const { return (s2 - n * mean() * mean()) / (n - 1); }
  [[nodiscard]] double sd() const { return std::sqrt(var()); }
  [[nodiscard]] double se() const { return sd() / std::sqrt(n); }
  /// Kurtosis E[(x - mu)^4] / sigma^4 (3 for a normal distribution).
  [[nodiscard]] double kurtosis() const {
    const double mu = mean();
    const double m4 = s4 / n - 4 * mu * s3 / n + 6 * mu * mu * s2 / n - 3 * mu * mu * mu * mu;
    const double m2 = s2 / n - mu * mu;
    return m4 / (m2 * m2);
  }
};

struct Study {
  Moments m_reg, lns0_reg, r2, m_mle, lns0_mle;
};

/// R replicate sets of M strengths from Weibull(m, sigma0), analysed both ways.
Study replicate(std::uint64_t seed, int R, int M, double m, double sigma0) {
  std::mt19937_64 rng(seed);
  Study st;
  std::vector<double> s(M);
  for (int r = 0; r < R; ++r) {
    for (auto& x : s) x = draw_weibull(rng, m, sigma0);
    const auto f = bdem::weibull_fit(s);
    st.m_reg.add(f.modulus);
    st.lns0_reg.add(std::log(f.sigma0));
    st.r2.add(f.r_squared);
    const auto g = bdem::weibull_mle(s);
    REQUIRE(g.converged);
    st.m_mle.add(g.modulus);
    st.lns0_mle.add(std::log(g.sigma0));
  }
  return st;
}

}  // namespace

TEST_CASE("a perfect Weibull sample gives m and sigma0 exactly and R^2 = 1") {
  for (double m : {1.0, 2.5, 7.0}) {
    for (std::size_t M : {2u, 5u, 20u, 200u}) {
      const double s0 = 50e6;
      auto v = bdem::weibull_plotting_sample(M, m, s0);
      std::reverse(v.begin(), v.end());  // order of the input does not matter
      const auto f = bdem::weibull_fit(v);
      CAPTURE(m, M);
      CHECK(f.samples() == M);
      CHECK(f.modulus == Approx(m).epsilon(1e-12));
      CHECK(f.sigma0 == Approx(s0).epsilon(1e-12));
      CHECK(f.intercept == Approx(-m * std::log(s0)).epsilon(1e-12));
      CHECK(f.r_squared == Approx(1.0).epsilon(1e-12));
      for (std::size_t k = 1; k <= M; ++k) {
        const double ps = 1.0 - double(k) / double(M + 1);  // Eq. 5
        CHECK(f.survival[k - 1] == Approx(ps).epsilon(1e-15));
        CHECK(f.x[k - 1] == Approx(std::log(f.sorted[k - 1])).epsilon(1e-15));
        CHECK(f.y[k - 1] == Approx(std::log(std::log(1.0 / ps))).epsilon(1e-12));
        if (k > 1) CHECK(f.sorted[k - 1] > f.sorted[k - 2]);
      }
      CHECK(bdem::weibull_survival(f.sigma0, f.modulus, f.sigma0) == Approx(std::exp(-1.0)));
    }
  }
}

TEST_CASE("Weibull fit of a known sample by hand") {
  // Strengths 10, 20, 40 (any unit): x = ln s; P_s = 3/4, 1/2, 1/4.
  const std::vector<double> s{40, 10, 20};
  const auto f = bdem::weibull_fit(s);
  const double x[3] = {std::log(10.0), std::log(20.0), std::log(40.0)};
  const double y[3] = {std::log(std::log(4.0 / 3.0)), std::log(std::log(2.0)), std::log(std::log(4.0))};
  // Equally spaced x: slope = (y3 - y1) / (x3 - x1).
  const double m = (y[2] - y[0]) / (x[2] - x[0]);
  const double c = (y[0] + y[1] + y[2]) / 3 - m * (x[0] + x[1] + x[2]) / 3;
  CHECK(f.modulus == Approx(m).epsilon(1e-13));
  CHECK(f.intercept == Approx(c).epsilon(1e-13));
  CHECK(f.sigma0 == Approx(std::exp(-c / m)).epsilon(1e-13));
  const double ym = (y[0] + y[1] + y[2]) / 3, dx = x[1] - x[0];
  const double sxy = (y[2] - y[0]) * dx, sxx = 2 * dx * dx;
  const double syy = (y[0] - ym) * (y[0] - ym) + (y[1] - ym) * (y[1] - ym) + (y[2] - ym) * (y[2] - ym);
  CHECK(f.r_squared == Approx(sxy * sxy / (sxx * syy)).epsilon(1e-13));
  CHECK(f.r_squared < 1.0);
}

TEST_CASE("bad input throws InvalidParameter naming 'strength'") {
  using V = std::vector<double>;
  CHECK_THROWS_AS(bdem::weibull_fit(V{}), bdem::InvalidParameter);
  CHECK_THROWS_WITH(bdem::weibull_fit(V{1e6}), Contains("'strength count'") && Contains(">= 2"));
  CHECK_THROWS_WITH(bdem::weibull_fit(V{1e6, -1.0, 2e6}), Contains("'strength'") && Contains("sample 2 of 3"));
  CHECK_THROWS_WITH(bdem::weibull_fit(V{1e6, 0.0}), Contains("'strength'"));
  CHECK_THROWS_WITH(bdem::weibull_fit(V{1e6, std::numeric_limits<double>::quiet_NaN()}), Contains("'strength'"));
  CHECK_THROWS_WITH(bdem::weibull_fit(V{1e6, std::numeric_limits<double>::infinity()}), Contains("'strength'"));
  CHECK_THROWS_WITH(bdem::weibull_fit(V{3e6, 3e6, 3e6}), Contains("'strength'"));
  CHECK_THROWS_WITH(bdem::weibull_mle(V{1e6}), Contains("'strength count'"));
  CHECK_THROWS_WITH(bdem::weibull_mle(V{1e6, -2e6}), Contains("'strength'"));
  CHECK_THROWS_WITH(bdem::weibull_mle(V{2e6, 2e6}), Contains("'strength'"));
  CHECK_THROWS_AS(bdem::weibull_plotting_sample(5, 0.0, 1.0), bdem::InvalidParameter);
  CHECK_NOTHROW(bdem::weibull_fit(V{1e6, 1e6, 2e6}));  // ties are fine
}

TEST_CASE("maximum likelihood: stationary point, scale invariance") {
  std::mt19937_64 rng(5);
  std::vector<double> s(20);
  for (auto& x : s) x = draw_weibull(rng, 2.5, 50e6);
  const auto g = bdem::weibull_mle(s);
  REQUIRE(g.converged);
  CHECK(g.iterations < 30);
  // The likelihood equations hold: sigma0^m = mean(x^m) and the profile equation g(m) = 0.
  double sm = 0, sml = 0, sl = 0;
  for (double x : s) {
    sm += std::pow(x, g.modulus);
    sml += std::pow(x, g.modulus) * std::log(x);
    sl += std::log(x);
  }
  CHECK(std::pow(g.sigma0, g.modulus) == Approx(sm / 20).epsilon(1e-10));
  CHECK(sml / sm - 1 / g.modulus - sl / 20 == Approx(0.0).margin(1e-12));
  // A maximum: moving either parameter lowers the log-likelihood.
  auto ll = [&](double m, double s0) {
    double l = 0;
    for (double x : s) l += std::log(m / s0) + (m - 1) * std::log(x / s0) - std::pow(x / s0, m);
    return l;
  };
  CHECK(g.log_likelihood == Approx(ll(g.modulus, g.sigma0)).epsilon(1e-12));
  for (double f : {0.99, 1.01}) {
    CHECK(ll(g.modulus * f, g.sigma0) < g.log_likelihood);
    CHECK(ll(g.modulus, g.sigma0 * f) < g.log_likelihood);
  }
  // Units do not matter: MPa instead of Pa.
  std::vector<double> mpa(s);
  for (auto& x : mpa) x *= 1e-6;
  const auto h = bdem::weibull_mle(mpa);
  CHECK(h.modulus == Approx(g.modulus).epsilon(1e-10));
  CHECK(h.sigma0 == Approx(g.sigma0 * 1e-6).epsilon(1e-10));
  const auto f1 = bdem::weibull_fit(s), f2 = bdem::weibull_fit(mpa);
  CHECK(f2.modulus == Approx(f1.modulus).epsilon(1e-12));
  CHECK(f2.sigma0 == Approx(f1.sigma0 * 1e-6).epsilon(1e-12));
  CHECK(f2.r_squared == Approx(f1.r_squared).epsilon(1e-12));
  // Very large and very small moduli converge too.
  for (double m : {0.3, 40.0}) {
    for (auto& x : s) x = draw_weibull(rng, m, 1.0);
    const auto q = bdem::weibull_mle(s);
    CAPTURE(m, q.modulus);
    CHECK(q.converged);
    CHECK(q.modulus == Approx(m).epsilon(0.6));
  }
}

TEST_CASE("sampling distribution of the estimators at M = 20, m = 2.5, sigma0 = 50 MPa") {
  // The seed fits 20 stones per N (Table 2). A reference study of 20000 replicate sets measures
  // the bias and spread of each estimator; a second, independent study of 1000 sets (the test)
  // must agree with it within 4 combined standard errors, its spread within 4 standard errors
  // of a standard deviation (sd(s)/s = sqrt((kurtosis - 1) / (4 n)), kurtosis measured). The
  // bias itself must be small against the spread of one 20-stone series. Literature anchors:
  // MLE E[m_ML]/m ~ (M - 0.68)/(M - 2) = 1.073 (Ross 1994, within ~1 %); MLE asymptotic sd(m)/m
  // = 0.78/sqrt(M), sd(ln sigma0) = 1.053/(m sqrt(M)) (Cramer-Rao).
  const int M = 20;
  const double m = 2.5, s0 = 50e6;
  const Study ref = replicate(0xC0FFEE, 20000, M, m, s0);
  const Study test = replicate(0xBEEF, 1000, M, m, s0);

  const double bias_m = ref.m_reg.mean() - m;
  const double bias_s0 = ref.lns0_reg.mean() - std::log(s0);
  INFO("regression: E[m] = " << ref.m_reg.mean() << " (bias " << 100 * bias_m / m << " % +- " << 100 * ref.m_reg.se() / m
                             << " %), sd(m)/m = " << ref.m_reg.sd() / m << ", E[ln s0] - ln s0 = " << bias_s0
                             << ", sd(ln s0) = " << ref.lns0_reg.sd() << ", mean R^2 = " << ref.r2.mean());
  INFO("MLE: E[m]/m = " << ref.m_mle.mean() / m << ", sd(m)/m = " << ref.m_mle.sd() / m
                        << ", E[ln s0] - ln s0 = " << ref.lns0_mle.mean() - std::log(s0)
                        << ", sd(ln s0) = " << ref.lns0_mle.sd());
  INFO("test set: E[m] = " << test.m_reg.mean() << ", sd(m) = " << test.m_reg.sd()
                           << ", E[ln s0] = " << test.lns0_reg.mean() << ", sd(ln s0) = " << test.lns0_reg.sd());

  auto consistent_mean = [](const Moments& a, const Moments& b) {
    return std::abs(a.mean() - b.mean()) <= 4 * std::sqrt(a.se() * a.se() + b.se() * b.se());
  };
  auto consistent_sd = [](const Moments& t, const Moments& r) {
    const double rel = std::sqrt((r.kurtosis() - 1) / (4 * t.n)) ;  // relative se of t's sd
    return std::abs(t.sd() / r.sd() - 1) <= 4 * rel;
  };

  // Regression (Eq. 5): the 1000-set study reproduces the reference bias and spread.
  CHECK(consistent_mean(test.m_reg, ref.m_reg));
  CHECK(consistent_mean(test.lns0_reg, ref.lns0_reg));
  CHECK(consistent_sd(test.m_reg, ref.m_reg));
  CHECK(consistent_sd(test.lns0_reg, ref.lns0_reg));
  // The bias is not zero: the reference study resolves it (> 4 of its standard errors; m is
  // underestimated by ~11 %, sigma0 overestimated by ~2 %, with P_s = 1 - k/(M+1) and y on x).
  CHECK(std::abs(bias_m) > 4 * ref.m_reg.se());
  CHECK(bias_m < 0);
  CHECK(std::abs(bias_s0) > 4 * ref.lns0_reg.se());
  // But it is small: one 20-stone series recovers m and sigma0 within its sampling error
  // (the bias is below one standard deviation of the estimator, in both studies).
  CHECK(std::abs(bias_m) < ref.m_reg.sd());
  CHECK(std::abs(bias_s0) < ref.lns0_reg.sd());
  CHECK(std::abs(test.m_reg.mean() - m) < test.m_reg.sd());
  CHECK(std::abs(test.lns0_reg.mean() - std::log(s0)) < test.lns0_reg.sd());
  // The regression is not more precise than the likelihood bound.
  CHECK(ref.m_reg.sd() / m > 0.78 / std::sqrt(double(M)));
  CHECK(ref.lns0_reg.sd() > 0.95 * 1.053 / (m * std::sqrt(double(M))));
  CHECK(ref.r2.mean() > 0.85);

  // MLE against the literature.
  CHECK(ref.m_mle.mean() / m == Approx((M - 0.68) / (M - 2.0)).margin(4 * ref.m_mle.se() / m + 0.01));
  CHECK(std::abs(ref.lns0_mle.mean() - std::log(s0)) < 4 * ref.lns0_mle.se() + 0.005);
  CHECK(ref.m_mle.sd() / m > 0.78 / std::sqrt(double(M)));
  CHECK(ref.m_mle.sd() / m < 1.5 * 0.78 / std::sqrt(double(M)));
  CHECK(ref.lns0_mle.sd() == Approx(1.053 / (m * std::sqrt(double(M)))).epsilon(0.1));
  CHECK(consistent_mean(test.m_mle, ref.m_mle));
  CHECK(consistent_sd(test.m_mle, ref.m_mle));
}
