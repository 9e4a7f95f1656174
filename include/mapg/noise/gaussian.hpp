#pragma once
// Gaussian exploration noise: independent N(0, σ²) in every dimension and step, no memory between steps.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <string_view>

namespace mapg {

/// Parameters of GaussianNoise.
/// Use designated initialisers, e.g. `GaussianNoise noise({.sigma = 0.2});`.
struct GaussianNoiseConfig {
  double sigma = 0.1;  ///< standard deviation (finite, >= 0)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("sigma", self.sigma, "standard deviation of each component").at_least(0));
  }

  void validate(std::string_view name = "GaussianNoiseConfig") const { check_settings(*this, name); }
};

/// i.i.d. zero-mean Gaussian noise, N(0, σ²) per component and step.
/// Call `reset(action_size)` at episode start (it only sets the size), `sample(rng)` per step.
class GaussianNoise {
public:
  static constexpr std::string_view checkpoint_kind = "gaussian";  ///< recorded and checked in checkpoints

  explicit GaussianNoise(GaussianNoiseConfig config = {}) : config_(config) { config_.validate(); }

  /// Sets the action size; there is no state to clear.
  void reset(Index size) {
    require(size > 0, "GaussianNoise::reset", "size must be > 0", size);
    value_.setZero(size);
  }

  /// A fresh draw of size from the last reset.
  const Vector<double>& sample(Rng& rng) {
    if (value_.size() == 0) fail("GaussianNoise::sample", "called before reset(size)");
    for (Index i = 0; i < value_.size(); ++i) value_[i] = config_.sigma * standard_normal(rng);
    return value_;
  }

  [[nodiscard]] const GaussianNoiseConfig& config() const noexcept { return config_; }

private:
  GaussianNoiseConfig config_;
  Vector<double> value_;
};

static_assert(Noise<GaussianNoise>, "GaussianNoise must model mapg::Noise");

}  // namespace mapg
