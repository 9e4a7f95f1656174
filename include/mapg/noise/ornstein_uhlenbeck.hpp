#pragma once
// Ornstein–Uhlenbeck exploration noise: temporally correlated, mean-reverting noise added to the actor's
// action, as in DDPG and in the thesis's experiments (§5.2.1: μ = 0, σ = 0.2, θ = 0.15).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <cmath>

namespace mapg {

/// Parameters of the Ornstein–Uhlenbeck process; the defaults are the thesis's (§5.2.1) with dt = 1.
/// Use designated initialisers, e.g. `OrnsteinUhlenbeck noise({.sigma = 0.3, .theta = 0.6});`.
struct OrnsteinUhlenbeckConfig {
  double mu = 0.0;      ///< the mean the process reverts to (finite)
  double sigma = 0.2;   ///< diffusion scale (finite, >= 0)
  double theta = 0.15;  ///< reversion rate (finite, >= 0; theta·dt < 2 so the process stays bounded)
  double dt = 1.0;      ///< time step of one sample (finite, > 0)
};

/// An Ornstein–Uhlenbeck process per action dimension, discretised by Euler–Maruyama:
/// x ← x + θ(μ − x)dt + σ√dt·N(0, 1). Call `reset(action_size)` at episode start, `sample(rng)` per step.
///
/// Per dimension this is the AR(1) process x' = (1 − θdt)x + θdt·μ + σ√dt·ε, so (for 0 < θdt < 2) its
/// stationary mean is μ, its stationary variance σ²dt / (1 − (1 − θdt)²) and its lag-1 autocorrelation
/// 1 − θdt. `reset` puts x back at μ; dimensions are independent.
class OrnsteinUhlenbeck {
public:
  explicit OrnsteinUhlenbeck(OrnsteinUhlenbeckConfig config = {}) : config_(config) {
    require(std::isfinite(config_.mu), "OrnsteinUhlenbeckConfig.mu", "must be finite", config_.mu);
    require(std::isfinite(config_.sigma) && config_.sigma >= 0.0, "OrnsteinUhlenbeckConfig.sigma",
            "must be finite and >= 0", config_.sigma);
    require(std::isfinite(config_.theta) && config_.theta >= 0.0, "OrnsteinUhlenbeckConfig.theta",
            "must be finite and >= 0", config_.theta);
    require(std::isfinite(config_.dt) && config_.dt > 0.0, "OrnsteinUhlenbeckConfig.dt", "must be finite and > 0",
            config_.dt);
    // With θdt >= 2 the factor (1 − θdt) has magnitude >= 1 and the "noise" grows without bound.
    if (!(config_.theta * config_.dt < 2.0)) {
      fail("OrnsteinUhlenbeckConfig.theta", "theta * dt must be < 2, or the process diverges (got theta ",
           config_.theta, ", dt ", config_.dt, ")");
    }
  }

  /// Starts a new episode for an action of `size` dimensions, with every component at μ.
  void reset(Index size) {
    require(size > 0, "OrnsteinUhlenbeck.reset", "size must be > 0", size);
    state_.setConstant(size, config_.mu);
  }

  /// Advances the process one step and returns it (size from the last reset).
  const Vector<double>& sample(Rng& rng) {
    if (state_.size() == 0) fail("OrnsteinUhlenbeck.sample", "called before reset(size)");
    const double decay = config_.theta * config_.dt;
    const double scale = config_.sigma * std::sqrt(config_.dt);
    for (Index i = 0; i < state_.size(); ++i) {
      state_[i] += decay * (config_.mu - state_[i]) + scale * standard_normal(rng);
    }
    return state_;
  }

  /// The current value (the last sample, or μ right after reset).
  [[nodiscard]] const Vector<double>& state() const noexcept { return state_; }
  /// Continues the process from a saved state (checkpoints); the values must be finite.
  void set_state(const Vector<double>& state) {
    if (!state.allFinite()) fail("OrnsteinUhlenbeck.set_state", "state must be finite, got ", state.transpose());
    state_ = state;
  }
  [[nodiscard]] const OrnsteinUhlenbeckConfig& config() const noexcept { return config_; }

private:
  OrnsteinUhlenbeckConfig config_;
  Vector<double> state_;
};

static_assert(Noise<OrnsteinUhlenbeck>, "OrnsteinUhlenbeck must model mapg::Noise");

}  // namespace mapg
