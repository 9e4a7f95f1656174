#pragma once
// The diagonal Gaussian policy distribution with one standard deviation shared by every action dimension
// (thesis §5.2.2): log-density, differential entropy and their gradients, and the σ parameterisation.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <numbers>

namespace mapg {

/// The map from an unconstrained parameter ρ to a standard deviation with a floor: σ = floor + softplus(ρ).
/// Used by A3c: gradients reach ρ through `derivative(ρ)` = dσ/dρ, which is the logistic function.
///
/// softplus keeps σ positive with a gradient that never vanishes as σ grows (log-σ's exp grows without
/// bound, softplus only linearly), and the floor keeps σ away from zero, where the log-density's gradient
/// (∝ 1/σ²) would blow up once the policy has become nearly deterministic.
struct SoftplusSigma {
  double floor = 0.0;  ///< the least σ (finite, >= 0)

  /// log(1 + e^ρ), computed without overflow for large ρ and without losing small values.
  [[nodiscard]] static double softplus(double rho) noexcept {
    return rho > 0.0 ? rho + std::log1p(std::exp(-rho)) : std::log1p(std::exp(rho));
  }

  /// 1 / (1 + e^−ρ), the derivative of softplus.
  [[nodiscard]] static double logistic(double rho) noexcept {
    if (rho >= 0.0) return 1.0 / (1.0 + std::exp(-rho));
    const double e = std::exp(rho);
    return e / (1.0 + e);
  }

  [[nodiscard]] double sigma(double rho) const noexcept { return floor + softplus(rho); }
  [[nodiscard]] double derivative(double rho) const noexcept { return logistic(rho); }

  /// The ρ with sigma(ρ) = σ; σ must exceed the floor (throws mapg::Error otherwise).
  [[nodiscard]] double parameter_for(double sigma) const {
    const double excess = sigma - floor;
    if (!std::isfinite(sigma) || !(excess > 0.0)) {
      fail("SoftplusSigma", "sigma must be finite and above the floor ", floor, " (got ", sigma, ")");
    }
    // softplus⁻¹(y) = log(e^y − 1) = y + log(1 − e^−y), the second form for large y.
    return excess > 20.0 ? excess + std::log1p(-std::exp(-excess)) : std::log(std::expm1(excess));
  }
};

/// log N(x_t; μ_t, σ² I) of every column t of `x` and `mean` (`d x T`), into `out` (`1 x T`).
template <class DerivedX, class DerivedM, class S>
void gaussian_log_density(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedM>& mean,
                          double sigma, RowVector<S>& out) {
  if (x.rows() != mean.rows() || x.cols() != mean.cols()) {
    fail("gaussian_log_density", "samples are ", x.rows(), "x", x.cols(), " but means ", mean.rows(), "x",
         mean.cols());
  }
  const auto d = static_cast<double>(x.rows());
  const double constant = -d * (std::log(sigma) + 0.5 * std::log(2.0 * std::numbers::pi));
  const double inverse_variance = 1.0 / (sigma * sigma);
  out.resize(x.cols());
  for (Index t = 0; t < x.cols(); ++t) {
    const double squared = static_cast<double>((x.col(t) - mean.col(t)).squaredNorm());
    out[t] = static_cast<S>(constant - 0.5 * inverse_variance * squared);
  }
}

/// Gradients of L = Σ_t w_t · log N(x_t; μ_t, σ² I): writes ∂L/∂μ_t = w_t (x_t − μ_t) / σ² into the
/// columns of `mean_gradient` (`d x T`) and returns ∂L/∂σ = Σ_t w_t (‖x_t − μ_t‖² / σ³ − d / σ).
/// With the weights an advantage, this is the policy-gradient term of Eq. 3.8 with Eq. 3.9.
template <class DerivedX, class DerivedM, class DerivedW, class S>
double gaussian_log_density_gradient(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedM>& mean,
                                     double sigma, const Eigen::MatrixBase<DerivedW>& weights,
                                     Matrix<S>& mean_gradient) {
  if (x.rows() != mean.rows() || x.cols() != mean.cols() || weights.size() != x.cols()) {
    fail("gaussian_log_density_gradient", "samples are ", x.rows(), "x", x.cols(), ", means ", mean.rows(), "x",
         mean.cols(), ", weights ", weights.size());
  }
  const auto d = static_cast<double>(x.rows());
  const double inverse_variance = 1.0 / (sigma * sigma);
  mean_gradient.resize(x.rows(), x.cols());
  double sigma_gradient = 0.0;
  for (Index t = 0; t < x.cols(); ++t) {
    const double w = static_cast<double>(weights(t));
    mean_gradient.col(t) = (x.col(t) - mean.col(t)) * static_cast<S>(w * inverse_variance);
    const double squared = static_cast<double>((x.col(t) - mean.col(t)).squaredNorm());
    sigma_gradient += w * (squared * inverse_variance / sigma - d / sigma);
  }
  return sigma_gradient;
}

/// Differential entropy of N(μ, σ² I) in `dimensions` dimensions: d (½ log(2πe) + log σ). It does not
/// depend on μ, so the entropy bonus of A3C acts on σ alone.
[[nodiscard]] inline double gaussian_entropy(Index dimensions, double sigma) {
  const auto d = static_cast<double>(dimensions);
  return d * (0.5 * std::log(2.0 * std::numbers::pi * std::numbers::e) + std::log(sigma));
}

/// ∂/∂σ of gaussian_entropy: d / σ.
[[nodiscard]] inline double gaussian_entropy_gradient(Index dimensions, double sigma) {
  return static_cast<double>(dimensions) / sigma;
}

}  // namespace mapg
