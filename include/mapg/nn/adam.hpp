#pragma once
// Adam (Kingma & Ba 2015) over one flat parameter buffer, and the soft target update of Eq. 2.10.
// Construct with the buffer size and a learning rate, then `step(params, grads)` once per update.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <cmath>

namespace mapg {

/// Adam's hyper-parameters; defaults are the paper's.
struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

/// Adam state (first and second moments, step count) for a buffer of fixed size. One pass over the buffer
/// per step, no allocation.
template <class S>
class Adam {
public:
  Adam() = default;
  Adam(Index size, const AdamConfig& config) : config_(config) {
    require(std::isfinite(config.learning_rate) && config.learning_rate > 0, "AdamConfig.learning_rate",
            "must be positive and finite", config.learning_rate);
    require(config.beta1 >= 0 && config.beta1 < 1, "AdamConfig.beta1", "must be in [0, 1)", config.beta1);
    require(config.beta2 >= 0 && config.beta2 < 1, "AdamConfig.beta2", "must be in [0, 1)", config.beta2);
    require(std::isfinite(config.epsilon) && config.epsilon > 0, "AdamConfig.epsilon", "must be positive",
            config.epsilon);
    m_ = Vector<S>::Zero(size);
    v_ = Vector<S>::Zero(size);
  }

  /// θ ← θ − lr · m̂ / (√v̂ + ε), with the bias corrections folded into the step size.
  template <class DerivedP, class DerivedG>
  void step(Eigen::MatrixBase<DerivedP>&& parameters, const Eigen::MatrixBase<DerivedG>& gradients) {
    step(parameters, gradients);
  }
  template <class DerivedP, class DerivedG>
  void step(Eigen::MatrixBase<DerivedP>& parameters, const Eigen::MatrixBase<DerivedG>& gradients) {
    if (parameters.size() != m_.size() || gradients.size() != m_.size()) {
      fail("Adam::step", "buffer sizes ", parameters.size(), "/", gradients.size(), " differ from the optimiser's ",
           m_.size());
    }
    ++steps_;
    const double correction1 = 1.0 - std::pow(config_.beta1, static_cast<double>(steps_));
    const double correction2 = 1.0 - std::pow(config_.beta2, static_cast<double>(steps_));
    const S b1 = static_cast<S>(config_.beta1);
    const S b2 = static_cast<S>(config_.beta2);
    const S rate = static_cast<S>(config_.learning_rate * std::sqrt(correction2) / correction1);
    const S eps = static_cast<S>(config_.epsilon * std::sqrt(correction2));
    m_.array() = b1 * m_.array() + (S(1) - b1) * gradients.array();
    v_.array() = b2 * v_.array() + (S(1) - b2) * gradients.array().square();
    parameters.array() -= rate * m_.array() / (v_.array().sqrt() + eps);
  }

  [[nodiscard]] long long steps() const noexcept { return steps_; }
  /// Continues from saved moments and step count (checkpoints); sizes must match the optimiser's.
  void restore(const Vector<S>& first_moment, const Vector<S>& second_moment, long long steps) {
    if (first_moment.size() != m_.size() || second_moment.size() != v_.size() || steps < 0) {
      fail("Adam::restore", "moments of sizes ", first_moment.size(), "/", second_moment.size(), " and step count ",
           steps, " do not fit an optimiser of ", m_.size(), " parameters");
    }
    m_ = first_moment;
    v_ = second_moment;
    steps_ = steps;
  }
  [[nodiscard]] const AdamConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Vector<S>& first_moment() const noexcept { return m_; }
  [[nodiscard]] const Vector<S>& second_moment() const noexcept { return v_; }

private:
  AdamConfig config_{};
  Vector<S> m_;
  Vector<S> v_;
  long long steps_ = 0;
};

/// Soft target update, thesis Eq. 2.10: θ' ← (1 − τ) θ' + τ θ, in one pass over the flat buffers.
template <class DerivedT, class DerivedS>
void soft_update(Eigen::MatrixBase<DerivedT>&& target, const Eigen::MatrixBase<DerivedS>& source, double tau) {
  using S = typename DerivedT::Scalar;
  if (target.size() != source.size()) {
    fail("soft_update", "target has ", target.size(), " parameters, source ", source.size());
  }
  const S t = static_cast<S>(tau);
  target.array() = (S(1) - t) * target.array() + t * source.array();
}

}  // namespace mapg
