// Tests of the exploration noises: Ornstein–Uhlenbeck moments against the exact AR(1) formulas,
// Gaussian moments, NoNoise, reset behaviour and config validation. Tolerances are five standard
// errors of each estimator at the sample size used.

#include "mapg/noise/gaussian.hpp"
#include "mapg/noise/no_noise.hpp"
#include "mapg/noise/ornstein_uhlenbeck.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace {

using mapg::GaussianNoise;
using mapg::NoNoise;
using mapg::OrnsteinUhlenbeck;
using mapg::OrnsteinUhlenbeckConfig;
using mapg::Rng;
using Catch::Matchers::Contains;

struct Moments {
  double mean, variance, lag1;
};

Moments moments(const std::vector<double>& x) {
  const auto n = static_cast<double>(x.size());
  double mean = 0;
  for (const double v : x) mean += v;
  mean /= n;
  double c0 = 0, c1 = 0;
  for (std::size_t t = 0; t < x.size(); ++t) {
    c0 += (x[t] - mean) * (x[t] - mean);
    if (t + 1 < x.size()) c1 += (x[t] - mean) * (x[t + 1] - mean);
  }
  return {mean, c0 / n, c1 / c0};
}

double correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const Moments mx = moments(x), my = moments(y);
  double c = 0;
  for (std::size_t t = 0; t < x.size(); ++t) c += (x[t] - mx.mean) * (y[t] - my.mean);
  return c / static_cast<double>(x.size()) / std::sqrt(mx.variance * my.variance);
}

// The two coordinates of `n` samples of a two-dimensional noise, as two series.
template <class Noise>
std::pair<std::vector<double>, std::vector<double>> sample_series(Noise& noise, Rng& rng, std::size_t n) {
  std::vector<double> x0, x1;
  x0.reserve(n);
  x1.reserve(n);
  for (std::size_t t = 0; t < n; ++t) {
    const auto& x = noise.sample(rng);
    REQUIRE(x.size() == 2);
    x0.push_back(x[0]);
    x1.push_back(x[1]);
  }
  return {std::move(x0), std::move(x1)};
}

}  // namespace

TEST_CASE("The noises model mapg::Noise", "[noise]") {
  STATIC_REQUIRE(mapg::Noise<OrnsteinUhlenbeck>);
  STATIC_REQUIRE(mapg::Noise<GaussianNoise>);
  STATIC_REQUIRE(mapg::Noise<NoNoise>);
}

TEST_CASE("Ornstein-Uhlenbeck has the stationary moments of its AR(1) recursion", "[noise]") {
  // x' = a·x + (1 − a)·μ + σ√dt·ε with a = 1 − θdt: mean μ, variance σ²dt/(1 − a²), lag-1 correlation a.
  // The thesis's μ 0, σ 0.2, θ 0.15 with dt 1, and a config with every field off its default.
  const OrnsteinUhlenbeckConfig config =
      GENERATE(OrnsteinUhlenbeckConfig{}, OrnsteinUhlenbeckConfig{.mu = 0.5, .sigma = 0.3, .theta = 0.6, .dt = 0.5});
  CAPTURE(config.mu, config.sigma, config.theta, config.dt);
  const double a = 1.0 - config.theta * config.dt;
  const double variance = config.sigma * config.sigma * config.dt / (1.0 - a * a);
  const std::size_t n = 200000;
  const int burn_in = 1000;  // a^1000 is negligible for both configs

  OrnsteinUhlenbeck noise(config);
  Rng rng(2024);
  noise.reset(2);
  for (int t = 0; t < burn_in; ++t) noise.sample(rng);
  const auto [x0, x1] = sample_series(noise, rng, n);

  const auto nd = static_cast<double>(n);
  // Standard errors for a Gaussian AR(1) with coefficient a.
  const double se_mean = std::sqrt(variance / nd * (1 + a) / (1 - a));
  const double se_variance = variance * std::sqrt(2.0 / nd * (1 + a * a) / (1 - a * a));
  const double se_lag1 = std::sqrt((1 - a * a) / nd);
  for (const auto* series : {&x0, &x1}) {
    const Moments m = moments(*series);
    CHECK(std::abs(m.mean - config.mu) < 5 * se_mean);
    CHECK(std::abs(m.variance - variance) < 5 * se_variance);
    CHECK(std::abs(m.lag1 - a) < 5 * se_lag1);
  }
  // The dimensions are independent processes.
  const double se_cross = std::sqrt((1 + a * a) / (1 - a * a) / nd);
  CHECK(std::abs(correlation(x0, x1)) < 5 * se_cross);
}

TEST_CASE("Ornstein-Uhlenbeck reset returns the process to mu", "[noise]") {
  const OrnsteinUhlenbeckConfig config{.mu = -0.4, .sigma = 0.5, .theta = 0.3, .dt = 0.2};
  OrnsteinUhlenbeck noise(config);
  Rng rng(5);
  noise.reset(3);
  CHECK((noise.state().array() == -0.4).all());
  for (int t = 0; t < 50; ++t) noise.sample(rng);
  CHECK((noise.state().array() != -0.4).all());

  // The first sample after a reset is μ + σ√dt·ε: mean μ, standard deviation σ√dt.
  const int episodes = 20000;
  const double step_sd = config.sigma * std::sqrt(config.dt);
  double sum = 0, sum_sq = 0;
  for (int e = 0; e < episodes; ++e) {
    for (int t = 0; t < 5; ++t) noise.sample(rng);
    noise.reset(1);
    REQUIRE(noise.state()[0] == config.mu);
    const double d = noise.sample(rng)[0] - config.mu;
    sum += d;
    sum_sq += d * d;
  }
  const double mean = sum / episodes;
  const double sd = std::sqrt(sum_sq / episodes - mean * mean);
  CHECK(std::abs(mean) < 5 * step_sd / std::sqrt(episodes));
  CHECK(std::abs(sd - step_sd) < 5 * step_sd / std::sqrt(2.0 * episodes));

  // reset changes the size.
  noise.reset(4);
  CHECK(noise.sample(rng).size() == 4);
}

TEST_CASE("Ornstein-Uhlenbeck is deterministic given the engine, and sigma = 0 stays at mu", "[noise]") {
  OrnsteinUhlenbeck a, b;
  Rng ra(9), rb(9);
  a.reset(2);
  b.reset(2);
  for (int t = 0; t < 100; ++t) REQUIRE(a.sample(ra) == b.sample(rb));

  OrnsteinUhlenbeck still({.mu = 0.7, .sigma = 0.0, .theta = 0.15});
  still.reset(2);
  for (int t = 0; t < 10; ++t) REQUIRE((still.sample(ra).array() == 0.7).all());
}

TEST_CASE("Ornstein-Uhlenbeck config is validated, naming the field", "[noise]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.sigma = -0.1}),
                      Contains("OrnsteinUhlenbeckConfig.sigma") && Contains("-0.1"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.sigma = nan}), Contains("OrnsteinUhlenbeckConfig.sigma"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.theta = -1.0}), Contains("OrnsteinUhlenbeckConfig.theta"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.theta = inf}), Contains("OrnsteinUhlenbeckConfig.theta"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.dt = 0.0}), Contains("OrnsteinUhlenbeckConfig.dt") && Contains("got 0"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.dt = -0.5}), Contains("OrnsteinUhlenbeckConfig.dt"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.dt = nan}), Contains("OrnsteinUhlenbeckConfig.dt"));
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.mu = inf}), Contains("OrnsteinUhlenbeckConfig.mu"));
  // θ·dt >= 2 makes |1 − θdt| >= 1: the recursion diverges.
  REQUIRE_THROWS_WITH(OrnsteinUhlenbeck({.theta = 1.0, .dt = 2.0}),
                      Contains("OrnsteinUhlenbeckConfig.theta") && Contains("dt"));
  CHECK_NOTHROW(OrnsteinUhlenbeck({.sigma = 0.0, .theta = 0.0}));  // no noise, no reversion: allowed
  CHECK_NOTHROW(OrnsteinUhlenbeck({.theta = 1.0, .dt = 1.0}));     // i.i.d. around μ
}

TEST_CASE("Gaussian noise is i.i.d. N(0, sigma^2)", "[noise]") {
  const double sigma = 0.3;
  GaussianNoise noise({.sigma = sigma});
  Rng rng(77);
  noise.reset(2);
  const std::size_t n = 200000;
  const auto [x0, x1] = sample_series(noise, rng, n);
  const auto nd = static_cast<double>(n);
  for (const auto* series : {&x0, &x1}) {
    const Moments m = moments(*series);
    CHECK(std::abs(m.mean) < 5 * sigma / std::sqrt(nd));
    CHECK(std::abs(std::sqrt(m.variance) - sigma) < 5 * sigma / std::sqrt(2 * nd));
    CHECK(std::abs(m.lag1) < 5 / std::sqrt(nd));
  }
  CHECK(std::abs(correlation(x0, x1)) < 5 / std::sqrt(nd));
  CHECK(GaussianNoise().config().sigma == 0.1);
}

TEST_CASE("NoNoise is zero and draws nothing", "[noise]") {
  NoNoise noise;
  Rng rng(3);
  const Rng before = rng;
  noise.reset(3);
  for (int t = 0; t < 10; ++t) {
    const auto& x = noise.sample(rng);
    REQUIRE(x.size() == 3);
    REQUIRE(x.isZero(0.0));
  }
  CHECK(rng == before);
}

TEST_CASE("Noises reject bad sizes, use before reset and bad Gaussian sigma", "[noise]") {
  Rng rng(1);
  OrnsteinUhlenbeck ou;
  GaussianNoise gauss;
  NoNoise none;
  REQUIRE_THROWS_WITH(ou.sample(rng), Contains("OrnsteinUhlenbeck::sample") && Contains("reset"));
  REQUIRE_THROWS_WITH(gauss.sample(rng), Contains("GaussianNoise::sample") && Contains("reset"));
  REQUIRE_THROWS_WITH(none.sample(rng), Contains("NoNoise::sample") && Contains("reset"));
  REQUIRE_THROWS_WITH(ou.reset(0), Contains("OrnsteinUhlenbeck::reset") && Contains("got 0"));
  REQUIRE_THROWS_WITH(gauss.reset(-1), Contains("GaussianNoise::reset"));
  REQUIRE_THROWS_WITH(none.reset(0), Contains("NoNoise::reset"));
  REQUIRE_THROWS_WITH(GaussianNoise({.sigma = -0.2}), Contains("GaussianNoiseConfig.sigma") && Contains("-0.2"));
  REQUIRE_THROWS_WITH(GaussianNoise({.sigma = std::numeric_limits<double>::infinity()}),
                      Contains("GaussianNoiseConfig.sigma"));
}
