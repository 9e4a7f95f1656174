#pragma once
// A3cConfig: every tunable number of the A3C agent (thesis §3.2.4, §5.2.2), with documented defaults.
// Set fields with designated initialisers; the agent validates the whole aggregate on construction.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <string_view>
#include <vector>

namespace mapg {

/// Hyper-parameters of A3c. The thesis fixes the networks (64-64, as for MAPG), the Gaussian policy with one
/// shared σ, the entropy weight 1e-4, Adam and four threads (§5.2.2); it gives no learning rates, n or γ for
/// A3C, so those defaults are the ones that learn Pendulum-v1 here (docs/a3c.md).
/// σ is in the normalised action units of the actor's tanh mean ([−1, 1] per dimension, scaled to the env's
/// bounds only when an action is sent).
struct A3cConfig {
  int threads = 4;                          ///< asynchronous workers, each with its own env (>= 1)
  int n_steps = 20;                         ///< longest rollout before an update (n of the n-step return, >= 1)
  std::vector<Index> actor_hidden{64, 64};  ///< actor hidden widths (ReLU); the output is the mean, tanh
  std::vector<Index> critic_hidden{64, 64}; ///< V critic hidden widths (ReLU); the output is V(s), linear
  double gamma = 0.99;                      ///< discount, in [0, 1]
  double actor_lr = 1e-4;                   ///< Adam step of the actor and of σ's parameter
  double critic_lr = 1e-3;                  ///< Adam step of the critic
  double entropy_weight = 1e-4;             ///< β of the differential-entropy bonus (thesis §5.2.2), >= 0
  double initial_sigma = 0.5;               ///< σ at the start (> sigma_floor)
  double sigma_floor = 0.01;                ///< σ = sigma_floor + softplus(ρ) never falls below this (> 0)
  double reward_scale = 1.0;                ///< rewards are multiplied by this for learning only (> 0)
  double max_gradient_norm = 0.0;           ///< clip each worker's gradient to this L2 norm; 0 = no clipping
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  double output_init_scale = 3e-3;          ///< output layers start in U(±scale), as MAPG's (DDPG paper §7)

  /// Throws mapg::Error naming the first field that is out of range, and its value.
  void validate() const {
    require(threads >= 1, "A3cConfig.threads", "must be >= 1", threads);
    require(threads <= 1024, "A3cConfig.threads", "must be <= 1024", threads);
    require(n_steps >= 1, "A3cConfig.n_steps", "must be >= 1", n_steps);
    widths(actor_hidden, "A3cConfig.actor_hidden");
    widths(critic_hidden, "A3cConfig.critic_hidden");
    require(std::isfinite(gamma) && gamma >= 0 && gamma <= 1, "A3cConfig.gamma", "must be in [0, 1]", gamma);
    positive(actor_lr, "A3cConfig.actor_lr");
    positive(critic_lr, "A3cConfig.critic_lr");
    require(std::isfinite(entropy_weight) && entropy_weight >= 0, "A3cConfig.entropy_weight",
            "must be finite and >= 0", entropy_weight);
    positive(sigma_floor, "A3cConfig.sigma_floor");
    require(std::isfinite(initial_sigma) && initial_sigma > sigma_floor, "A3cConfig.initial_sigma",
            "must be finite and above sigma_floor", initial_sigma);
    positive(reward_scale, "A3cConfig.reward_scale");
    require(std::isfinite(max_gradient_norm) && max_gradient_norm >= 0, "A3cConfig.max_gradient_norm",
            "must be finite and >= 0 (0 turns clipping off)", max_gradient_norm);
    require(adam_beta1 >= 0 && adam_beta1 < 1, "A3cConfig.adam_beta1", "must be in [0, 1)", adam_beta1);
    require(adam_beta2 >= 0 && adam_beta2 < 1, "A3cConfig.adam_beta2", "must be in [0, 1)", adam_beta2);
    positive(adam_epsilon, "A3cConfig.adam_epsilon");
    require(std::isfinite(output_init_scale) && output_init_scale >= 0, "A3cConfig.output_init_scale",
            "must be finite and non-negative", output_init_scale);
  }

private:
  static void positive(double value, std::string_view field) {
    require(std::isfinite(value) && value > 0, field, "must be positive and finite", value);
  }
  static void widths(const std::vector<Index>& hidden, std::string_view field) {
    require(!hidden.empty(), field, "needs at least one hidden layer; size", hidden.size());
    for (const Index width : hidden) require(width > 0, field, "widths must be positive", width);
  }
};

}  // namespace mapg
