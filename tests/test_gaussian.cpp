// The shared-σ diagonal Gaussian of A3C (nn/gaussian.hpp): log-density and entropy against their closed forms
// and a Monte-Carlo estimate, their gradients against finite differences (double), and the softplus σ map.

#include <mapg/core/random.hpp>
#include <mapg/nn/gaussian.hpp>

#include <catch2/catch.hpp>

#include "random_matrix.hpp"

#include <cmath>
#include <numbers>

namespace {

using Mat = mapg::Matrix<double>;
using Row = mapg::RowVector<double>;

// Σ_t w_t log N(x_t; μ_t, σ²I) through the library's log-density.
double weighted_log_density(const Mat& x, const Mat& mean, double sigma, const Row& weights) {
  Row log_density;
  mapg::gaussian_log_density(x, mean, sigma, log_density);
  return log_density.cwiseProduct(weights).sum();
}

}  // namespace

TEST_CASE("gaussian log-density is the product of the one-dimensional normal densities", "[nn][gaussian]") {
  mapg::Rng rng(11);
  const Mat x = random_matrix(3, 5, rng, 1.5);
  const Mat mean = random_matrix(3, 5, rng, 1.5);
  const double sigma = 0.7;
  Row log_density;
  mapg::gaussian_log_density(x, mean, sigma, log_density);
  REQUIRE(log_density.size() == 5);
  for (mapg::Index t = 0; t < 5; ++t) {
    double density = 1.0;
    for (mapg::Index i = 0; i < 3; ++i) {
      const double z = (x(i, t) - mean(i, t)) / sigma;
      density *= std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi));
    }
    CHECK(log_density[t] == Approx(std::log(density)).epsilon(1e-12));
  }
}

TEST_CASE("gaussian log-density gradients match finite differences", "[nn][gaussian]") {
  mapg::Rng rng(12);
  Mat x = random_matrix(3, 4, rng, 1.5);
  Mat mean = random_matrix(3, 4, rng, 1.5);
  Row weights(4);
  weights << 0.5, -1.25, 2.0, 0.75;
  double sigma = 0.6;

  Mat mean_gradient;
  const double sigma_gradient = mapg::gaussian_log_density_gradient(x, mean, sigma, weights, mean_gradient);
  REQUIRE(mean_gradient.rows() == 3);
  REQUIRE(mean_gradient.cols() == 4);

  const double h = 1e-6;
  for (mapg::Index i = 0; i < mean.size(); ++i) {
    const double saved = mean.data()[i];
    mean.data()[i] = saved + h;
    const double plus = weighted_log_density(x, mean, sigma, weights);
    mean.data()[i] = saved - h;
    const double minus = weighted_log_density(x, mean, sigma, weights);
    mean.data()[i] = saved;
    CHECK(mean_gradient.data()[i] == Approx((plus - minus) / (2 * h)).epsilon(1e-6).margin(1e-8));
  }
  const double plus = weighted_log_density(x, mean, sigma + h, weights);
  const double minus = weighted_log_density(x, mean, sigma - h, weights);
  CHECK(sigma_gradient == Approx((plus - minus) / (2 * h)).epsilon(1e-6));
}

TEST_CASE("gaussian entropy is the closed form, −E[log p] and has the gradient d/σ", "[nn][gaussian]") {
  const double sigma = 0.4;
  CHECK(mapg::gaussian_entropy(1, sigma) ==
        Approx(0.5 * std::log(2.0 * std::numbers::pi * std::numbers::e * sigma * sigma)).epsilon(1e-14));
  CHECK(mapg::gaussian_entropy(4, sigma) == Approx(4.0 * mapg::gaussian_entropy(1, sigma)).epsilon(1e-14));

  // Monte Carlo: H = −E[log p(x)], x ~ N(μ, σ²I). Fixed seed; the estimator's σ here is about 0.007.
  mapg::Rng rng(13);
  const mapg::Index d = 2;
  const int samples = 20000;
  Mat mean(d, samples);
  mean.row(0).setConstant(0.3);
  mean.row(1).setConstant(-1.0);
  Mat x(d, samples);
  for (mapg::Index i = 0; i < x.size(); ++i) x.data()[i] = mean.data()[i] + sigma * mapg::standard_normal(rng);
  Row log_density;
  mapg::gaussian_log_density(x, mean, sigma, log_density);
  CHECK(-log_density.mean() == Approx(mapg::gaussian_entropy(d, sigma)).margin(0.04));

  const double h = 1e-6;
  const double numeric = (mapg::gaussian_entropy(3, sigma + h) - mapg::gaussian_entropy(3, sigma - h)) / (2 * h);
  CHECK(mapg::gaussian_entropy_gradient(3, sigma) == Approx(numeric).epsilon(1e-7));
  CHECK(mapg::gaussian_entropy_gradient(3, sigma) == Approx(3.0 / sigma).epsilon(1e-14));
}

TEST_CASE("gaussian functions reject mismatched shapes", "[nn][gaussian]") {
  const Mat x = Mat::Zero(2, 3);
  const Mat mean = Mat::Zero(2, 4);
  Row out;
  CHECK_THROWS_AS(mapg::gaussian_log_density(x, mean, 1.0, out), mapg::Error);
  Mat gradient;
  CHECK_THROWS_AS(mapg::gaussian_log_density_gradient(x, Mat::Zero(2, 3), 1.0, Row::Ones(2), gradient), mapg::Error);
}

TEST_CASE("softplus sigma keeps its floor, inverts and has the logistic derivative", "[nn][gaussian]") {
  const mapg::SoftplusSigma map{.floor = 0.05};
  for (const double sigma : {0.051, 0.1, 0.5, 1.0, 3.0, 40.0}) {
    const double rho = map.parameter_for(sigma);
    CHECK(map.sigma(rho) == Approx(sigma).epsilon(1e-12));
  }
  CHECK(map.sigma(-50.0) >= 0.05);
  CHECK(map.sigma(-50.0) == Approx(0.05).margin(1e-15));
  CHECK(std::isfinite(map.sigma(800.0)));  // e^800 overflows; softplus must not
  CHECK(map.sigma(800.0) == Approx(800.05).epsilon(1e-15));
  const double h = 1e-6;
  for (const double rho : {-3.0, -0.2, 0.0, 0.7, 5.0}) {
    const double numeric = (map.sigma(rho + h) - map.sigma(rho - h)) / (2 * h);
    CHECK(map.derivative(rho) == Approx(numeric).epsilon(1e-7));
  }
  CHECK_THROWS_AS(map.parameter_for(0.05), mapg::Error);
  CHECK_THROWS_AS(map.parameter_for(0.01), mapg::Error);
  CHECK_THROWS_AS(map.parameter_for(std::nan("")), mapg::Error);
}
