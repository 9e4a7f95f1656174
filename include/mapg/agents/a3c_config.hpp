#pragma once
// A3cConfig: every tunable number of the A3C agent (thesis §3.2.4, §5.2.2), with documented defaults.
// Set fields with designated initialisers; the agent validates the whole aggregate on construction.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"

#include <cmath>
#include <string>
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
  AdamConfig adam{};                        ///< the moments of every Adam (actor, σ, critic)
  double output_init_scale = 3e-3;          ///< output layers start in U(±scale), as MAPG's (DDPG paper §7)

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("threads", self.threads, "asynchronous workers, each with its own env").at_least(1).at_most(1024));
    visit(Setting("n_steps", self.n_steps, "longest rollout before an update (n of the n-step return)").at_least(1));
    visit(Setting("actor_hidden", self.actor_hidden, "actor hidden widths (ReLU); the output is the mean, tanh")
              .not_empty()
              .above(0));
    visit(Setting("critic_hidden", self.critic_hidden, "V critic hidden widths (ReLU); the output is V(s)")
              .not_empty()
              .above(0));
    visit(Setting("gamma", self.gamma, "discount").at_least(0).at_most(1));
    visit(Setting("actor_lr", self.actor_lr, "Adam learning rate of the actor and of sigma").above(0));
    visit(Setting("critic_lr", self.critic_lr, "Adam learning rate of the critic").above(0));
    visit(Setting("entropy_weight", self.entropy_weight, "beta of the entropy bonus (thesis 5.2.2)").at_least(0));
    visit(Setting("initial_sigma", self.initial_sigma, "policy sigma at the start (> sigma_floor)").above(0));
    visit(Setting("sigma_floor", self.sigma_floor, "sigma = sigma_floor + softplus(rho) stays above this").above(0));
    visit(Setting("reward_scale", self.reward_scale, "rewards are multiplied by this for learning only").above(0));
    visit(Setting("max_gradient_norm", self.max_gradient_norm, "clip each worker's gradient norm; 0: no clipping")
              .at_least(0));
    visit(group("adam", self.adam, "Adam's moments, for the actor, sigma and the critic"));
    visit(Setting("output_init_scale", self.output_init_scale, "output layers start in U(-scale, scale)")
              .at_least(0));
  }

  /// Throws mapg::Error naming the first field that is out of range, and its value.
  void validate(std::string_view name = "A3cConfig") const {
    check_settings(*this, name);
    if (!(initial_sigma > sigma_floor)) {
      fail(std::string(name) + ".initial_sigma", "must be above sigma_floor = ", sigma_floor, " (got ", initial_sigma,
           ")");
    }
  }
};

}  // namespace mapg
