#pragma once
// MapgConfig: every tunable number of the MAPG/DDPG agent. The defaults are the DDPG paper's (Lillicrap et al.
// 2016) with the thesis's networks (§5.2.1); the settings the thesis actually ran are the `baselines2018` preset.
// Set fields with designated initialisers; the agent validates the whole aggregate on construction.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"
#include "mapg/nn/initialization.hpp"

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mapg {

/// How the critic's bootstrap target treats the M heads of the target actor at s'.
enum class CriticTarget {
  mean_over_heads,  ///< y = r + γ c · (1/M) Σ_m Q'(s', ρ'_m(s')), thesis Eq. 4.2 (the default)
  sampled_head,     ///< y = r + γ c · Q'(s', ρ'_k(s')), k uniform per sample: one critic pass instead of M
};

/// The names of CriticTarget's values, as settings, flags and records spell them.
constexpr std::array<std::pair<CriticTarget, std::string_view>, 2> setting_choices(CriticTarget) {
  return {{{CriticTarget::mean_over_heads, "mean_over_heads"}, {CriticTarget::sampled_head, "sampled_head"}}};
}

[[nodiscard]] constexpr std::string_view to_string(CriticTarget target) noexcept {
  return target == CriticTarget::mean_over_heads ? "mean_over_heads" : "sampled_head";
}

/// The M of `Mapg<E, dynamic_heads>`: the head count is read from `MapgConfig::heads` at run time.
inline constexpr int dynamic_heads = 0;

/// Hyper-parameters of Mapg (and so of Ddpg, and the actor-critic part of Td3 and Svg0). Defaults: the networks
/// of thesis §5.2.1, everything else the DDPG paper's. Each field is described once in `describe`; `validate` checks those bounds.
struct MapgConfig {
  int heads = 0;  ///< M for `Mapg<E, dynamic_heads>` (>= 1); with a compile-time M leave 0 or give M itself
  std::vector<Index> actor_hidden{64, 64};     ///< actor hidden widths, ReLU; the output is M·act with tanh
  std::vector<Index> critic_hidden{64, 64};    ///< critic hidden widths, ReLU; the output is Q, linear
  Index critic_action_layer = 1;               ///< the critic's hidden layer the action joins (0: the input)
  double actor_lr = 1e-4;
  double critic_lr = 1e-3;
  double gamma = 0.99;   ///< discount
  double tau = 0.001;    ///< soft target update rate, Eq. 2.10
  Index batch_size = 64;
  Index replay_capacity = 1'000'000;
  CriticTarget target = CriticTarget::mean_over_heads;
  AdamConfig adam{};                ///< the moments of both networks' Adam
  double output_init_scale = 3e-3;  ///< output layers start in U(±scale) (DDPG paper §7)
  /// Hidden layers' initialisation: the DDPG paper's U(±1/√fan_in), or Glorot-uniform with zero biases.
  Initialization initialization = Initialization::fan_in;
  bool layer_norm = false;              ///< LayerNorm (learned gain and shift) in every hidden layer of both networks
  double critic_l2 = 0;                 ///< critic loss + critic_l2 · ½‖W‖² over the critic's hidden weight matrices
  bool critic_l2_output = false;        ///< the output layer's weights are decayed too (baselines 2018 did)
  bool normalize_observations = false;  ///< the networks see running-normalised observations (observation_normalizer.hpp)
  double observation_clip = 5;          ///< normalised observations are clipped to ±observation_clip
  /// true: the actor's gradient is taken under the critic as it was before this update's step, both gradients
  /// from the same parameters, as baselines' 2018 DDPG computed them (in one session run); false: under the
  /// critic after its step, Algorithm 1's order (DDPG paper, thesis), as Fujimoto's TD3 code does.
  bool simultaneous_gradients = false;

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("heads", self.heads, "action heads M (with a compile-time M: 0 or M itself)").at_least(0).at_most(1000));
    visit(Setting("actor_hidden", self.actor_hidden, "actor hidden widths (ReLU); the output is M x act, tanh")
              .not_empty()
              .above(0));
    visit(Setting("critic_hidden", self.critic_hidden, "critic hidden widths (ReLU); the output is Q, linear")
              .not_empty()
              .above(0));
    visit(Setting("critic_action_layer", self.critic_action_layer,
                  "critic hidden layer the action joins: 1 after the first (thesis), 0 the input (TD3's code)")
              .at_least(0));
    visit(Setting("actor_lr", self.actor_lr, "actor Adam learning rate").above(0));
    visit(Setting("critic_lr", self.critic_lr, "critic Adam learning rate").above(0));
    visit(Setting("gamma", self.gamma, "discount").at_least(0).at_most(1));
    visit(Setting("tau", self.tau, "soft target update rate (Eq. 2.10)").above(0).at_most(1));
    visit(Setting("batch_size", self.batch_size, "minibatch size").above(0));
    visit(Setting("replay_capacity", self.replay_capacity, "replay transitions kept (>= batch_size)")
              .above(0)
              .below(4294967296.0));
    visit(Setting("target", self.target, "critic target over the heads: Eq. 4.2's mean, or one sampled head"));
    visit(group("adam", self.adam, "Adam's moments, for the actor and the critic"));
    visit(Setting("output_init_scale", self.output_init_scale, "output layers start in U(-scale, scale)")
              .at_least(0));
    visit(Setting("initialization", self.initialization,
                  "hidden layers: fan_in (U(+-1/sqrt(fan_in)), DDPG paper) or glorot (Glorot-uniform, zero biases)"));
    visit(Setting("layer_norm", self.layer_norm, "LayerNorm in every hidden layer of the actor and the critic"));
    visit(Setting("critic_l2", self.critic_l2, "L2 coefficient on the critic's hidden weight matrices").at_least(0));
    visit(Setting("critic_l2_output", self.critic_l2_output, "critic_l2 decays the output layer's weights too"));
    visit(Setting("normalize_observations", self.normalize_observations,
                  "feed the networks running-normalised observations (mean and std of the stored ones)"));
    visit(Setting("observation_clip", self.observation_clip, "normalised observations are clipped to +-this")
              .above(0));
    visit(Setting("simultaneous_gradients", self.simultaneous_gradients,
                  "the actor's gradient under the critic before its step, as baselines 2018 (false: after it)"));
  }

  /// Throws mapg::Error naming the first field that is out of range (as `name.field`), and its value.
  void validate(std::string_view name = "MapgConfig") const {
    check_settings(*this, name);
    if (replay_capacity < batch_size) {
      fail(std::string(name) + ".replay_capacity", "must hold at least one batch of batch_size = ", batch_size,
           " (got ", replay_capacity, ")");
    }
    if (critic_action_layer >= static_cast<Index>(critic_hidden.size())) {
      fail(std::string(name) + ".critic_action_layer", "must name one of the ", critic_hidden.size(),
           " hidden layers of critic_hidden, 0 to ", critic_hidden.size() - 1, " (got ", critic_action_layer, ")");
    }
  }
};

}  // namespace mapg
