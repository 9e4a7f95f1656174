#pragma once
// Ornstein–Uhlenbeck exploration noise: temporally correlated, mean-reverting noise added to the actor's
// action, as in DDPG and in the thesis's experiments (§5.2.1: μ = 0, σ = 0.2, θ = 0.15).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <string_view>

namespace mapg {

/// Parameters of the Ornstein–Uhlenbeck process; μ, σ and θ are the thesis's (§5.2.1), dt = 1 the DDPG
/// paper's discretisation (baselines 2018, which the thesis ran, used dt = 0.01).
/// Use designated initialisers, e.g. `OrnsteinUhlenbeck noise({.sigma = 0.3, .theta = 0.6});`.
struct OrnsteinUhlenbeckConfig {
  double mu = 0.0;      ///< the mean the process reverts to (finite)
  double sigma = 0.2;   ///< diffusion scale (finite, >= 0)
  double theta = 0.15;  ///< reversion rate (finite, >= 0; theta·dt < 2 so the process stays bounded)
  double dt = 1.0;      ///< time step of one sample (finite, > 0)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("mu", self.mu, "the mean the process reverts to"));
    visit(Setting("sigma", self.sigma, "diffusion scale").at_least(0));
    visit(Setting("theta", self.theta, "reversion rate (theta * dt < 2)").at_least(0));
    visit(Setting("dt", self.dt, "time step of one sample").above(0));
  }

  /// Throws mapg::Error naming the first bad field as `name.field`, and its value.
  void validate(std::string_view name = "OrnsteinUhlenbeckConfig") const {
    check_settings(*this, name);
    // With θdt >= 2 the factor (1 − θdt) has magnitude >= 1 and the "noise" grows without bound.
    if (!(theta * dt < 2.0)) {
      fail(std::string(name) + ".theta", "theta * dt must be < 2, or the process diverges (got theta ", theta,
           ", dt ", dt, ")");
    }
  }
};

/// An Ornstein–Uhlenbeck process per action dimension, discretised by Euler–Maruyama:
/// x ← x + θ(μ − x)dt + σ√dt·N(0, 1). Call `reset(action_size)` at episode start, `sample(rng)` per step.
///
/// Per dimension this is the AR(1) process x' = (1 − θdt)x + θdt·μ + σ√dt·ε, so (for 0 < θdt < 2) its
/// stationary mean is μ, its stationary variance σ²dt / (1 − (1 − θdt)²) and its lag-1 autocorrelation
/// 1 − θdt. `reset` puts x back at μ; dimensions are independent.
class OrnsteinUhlenbeck {
public:
  static constexpr std::string_view checkpoint_kind = "ornstein_uhlenbeck";  ///< recorded and checked in checkpoints

  explicit OrnsteinUhlenbeck(OrnsteinUhlenbeckConfig config = {}) : config_(config) { config_.validate(); }

  /// Starts a new episode for an action of `size` dimensions, with every component at μ.
  void reset(Index size) {
    require(size > 0, "OrnsteinUhlenbeck::reset", "size must be > 0", size);
    state_.setConstant(size, config_.mu);
  }

  /// Advances the process one step and returns it (size from the last reset).
  const Vector<double>& sample(Rng& rng) {
    if (state_.size() == 0) fail("OrnsteinUhlenbeck::sample", "called before reset(size)");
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
    if (!state.allFinite()) fail("OrnsteinUhlenbeck::set_state", "state must be finite, got ", state.transpose());
    state_ = state;
  }
  [[nodiscard]] const OrnsteinUhlenbeckConfig& config() const noexcept { return config_; }

private:
  OrnsteinUhlenbeckConfig config_;
  Vector<double> state_;
};

static_assert(Noise<OrnsteinUhlenbeck>, "OrnsteinUhlenbeck must model mapg::Noise");

}  // namespace mapg
