#pragma once
// Adam (Kingma & Ba 2015) over one flat parameter buffer, and the soft target update of Eq. 2.10.
// Construct with the buffer size and a learning rate, then `step(params, grads)` once per update.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/types.hpp"

#include <cmath>

namespace mapg {

/// Adam's moment settings (the learning rate is the caller's: each network has its own); defaults are the
/// paper's. Every agent's config holds one as its `adam` group.
struct AdamConfig {
  double beta1 = 0.9;    ///< decay of the first moment
  double beta2 = 0.999;  ///< decay of the second moment
  double epsilon = 1e-8;

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("beta1", self.beta1, "Adam's first-moment decay").at_least(0).below(1));
    visit(Setting("beta2", self.beta2, "Adam's second-moment decay").at_least(0).below(1));
    visit(Setting("epsilon", self.epsilon, "Adam's denominator offset").above(0));
  }

  /// Throws mapg::Error naming the first bad field as `name.field`, and its value.
  void validate(std::string_view name = "AdamConfig") const { check_settings(*this, name); }
};

/// Adam state (first and second moments, step count) for a buffer of fixed size. One pass over the buffer
/// per step, no allocation. `step` takes a step at once; `stage` computes one without taking it, and `commit`
/// takes the staged step, so that an update can check everything before it changes anything.
template <class S>
class Adam {
public:
  Adam() = default;
  Adam(Index size, double learning_rate, const AdamConfig& config = {})
      : learning_rate_(learning_rate), config_(config) {
    require(std::isfinite(learning_rate) && learning_rate > 0, "Adam.learning_rate", "must be positive and finite",
            learning_rate);
    config.validate();
    require(size >= 0, "Adam.size", "must be >= 0", size);
    m_ = Vector<S>::Zero(size);
    v_ = Vector<S>::Zero(size);
    staged_m_ = Vector<S>::Zero(size);
    staged_v_ = Vector<S>::Zero(size);
  }

  /// θ ← θ − lr · m̂ / (√v̂ + ε), with the bias corrections folded into the step size.
  template <class DerivedP, class DerivedG>
  void step(Eigen::MatrixBase<DerivedP>&& parameters, const Eigen::MatrixBase<DerivedG>& gradients) {
    step(parameters, gradients);
  }
  template <class DerivedP, class DerivedG>
  void step(Eigen::MatrixBase<DerivedP>& parameters, const Eigen::MatrixBase<DerivedG>& gradients) {
    stage(parameters, gradients, parameters);
    commit();
  }

  /// The step `step(parameters, gradients)` would take, without taking it: the parameters it would give into
  /// `updated` (which may be `parameters` itself), its moments kept aside. The optimiser is unchanged until
  /// `commit`; a second `stage` replaces the first.
  template <class DerivedP, class DerivedG, class DerivedU>
  void stage(const Eigen::MatrixBase<DerivedP>& parameters, const Eigen::MatrixBase<DerivedG>& gradients,
             Eigen::MatrixBase<DerivedU>&& updated) {
    stage(parameters, gradients, updated);
  }
  template <class DerivedP, class DerivedG, class DerivedU>
  void stage(const Eigen::MatrixBase<DerivedP>& parameters, const Eigen::MatrixBase<DerivedG>& gradients,
             Eigen::MatrixBase<DerivedU>& updated) {
    if (parameters.size() != m_.size() || gradients.size() != m_.size() || updated.size() != m_.size()) {
      fail("Adam::step", "buffer sizes ", parameters.size(), "/", gradients.size(), "/", updated.size(),
           " differ from the optimiser's ", m_.size());
    }
    const auto steps = static_cast<double>(steps_ + 1);
    const double correction1 = 1.0 - std::pow(config_.beta1, steps);
    const double correction2 = 1.0 - std::pow(config_.beta2, steps);
    const S b1 = static_cast<S>(config_.beta1);
    const S b2 = static_cast<S>(config_.beta2);
    const S rate = static_cast<S>(learning_rate_ * std::sqrt(correction2) / correction1);
    const S eps = static_cast<S>(config_.epsilon * std::sqrt(correction2));
    staged_m_.array() = b1 * m_.array() + (S(1) - b1) * gradients.array();
    staged_v_.array() = b2 * v_.array() + (S(1) - b2) * gradients.array().square();
    updated.array() = parameters.array() - rate * staged_m_.array() / (staged_v_.array().sqrt() + eps);
  }

  /// Takes the step of the last `stage`: its moments become the optimiser's and the step count advances
  /// (the parameters are the caller's to replace by what `stage` gave).
  void commit() noexcept {
    m_.swap(staged_m_);
    v_.swap(staged_v_);
    ++steps_;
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
  [[nodiscard]] double learning_rate() const noexcept { return learning_rate_; }
  [[nodiscard]] const AdamConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Vector<S>& first_moment() const noexcept { return m_; }
  [[nodiscard]] const Vector<S>& second_moment() const noexcept { return v_; }

private:
  double learning_rate_ = 1e-3;
  AdamConfig config_{};
  Vector<S> m_;
  Vector<S> v_;
  Vector<S> staged_m_, staged_v_;  // the moments of a staged step, until it is committed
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
