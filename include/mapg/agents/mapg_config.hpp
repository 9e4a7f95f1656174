#pragma once
// MapgConfig: every tunable number of the MAPG/DDPG agent, with the thesis's defaults (§5.2.1).
// Set fields with designated initialisers; the agent validates the whole aggregate on construction.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace mapg {

/// How the critic's bootstrap target treats the M heads of the target actor at s'.
enum class CriticTarget {
  mean_over_heads,  ///< y = r + γ c · (1/M) Σ_m Q'(s', ρ'_m(s')), thesis Eq. 4.2 (the default)
  sampled_head,     ///< y = r + γ c · Q'(s', ρ'_k(s')), k uniform per sample: one critic pass instead of M
};

[[nodiscard]] constexpr std::string_view to_string(CriticTarget target) noexcept {
  return target == CriticTarget::mean_over_heads ? "mean_over_heads" : "sampled_head";
}

/// The M of `Mapg<E, dynamic_heads>`: the head count is read from `MapgConfig::heads` at run time.
inline constexpr int dynamic_heads = 0;

/// Hyper-parameters of Mapg (and so of Ddpg). Defaults: thesis §5.2.1 and the DDPG paper.
struct MapgConfig {
  int heads = 0;  ///< M for `Mapg<E, dynamic_heads>` (>= 1); with a compile-time M leave 0 or give M itself
  std::vector<Index> actor_hidden{64, 64};     ///< actor hidden widths, ReLU; the output is M·act with tanh
  std::array<Index, 2> critic_hidden{64, 64};  ///< critic: obs → [0], action joins, → [1] → 1
  double actor_lr = 1e-4;
  double critic_lr = 1e-3;
  double gamma = 0.99;   ///< discount
  double tau = 0.001;    ///< soft target update rate, Eq. 2.10
  Index batch_size = 64;
  Index replay_capacity = 1'000'000;
  CriticTarget target = CriticTarget::mean_over_heads;
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  double output_init_scale = 3e-3;  ///< output layers start in U(±scale) (DDPG paper §7)

  /// Throws mapg::Error naming the first field that is out of range (as `name.field`), and its value.
  void validate(std::string_view name = "MapgConfig") const {
    const auto field = [name](std::string_view f) { return std::string(name) + "." + std::string(f); };
    require(heads >= 0, field("heads"), "must be >= 0", heads);
    require(!actor_hidden.empty(), field("actor_hidden"), "needs at least one hidden layer; size",
            actor_hidden.size());
    for (const Index width : actor_hidden) {
      require(width > 0, field("actor_hidden"), "widths must be positive", width);
    }
    require(critic_hidden[0] > 0, field("critic_hidden[0]"), "must be positive", critic_hidden[0]);
    require(critic_hidden[1] > 0, field("critic_hidden[1]"), "must be positive", critic_hidden[1]);
    positive(actor_lr, field("actor_lr"));
    positive(critic_lr, field("critic_lr"));
    require(std::isfinite(gamma) && gamma >= 0 && gamma <= 1, field("gamma"), "must be in [0, 1]", gamma);
    require(std::isfinite(tau) && tau > 0 && tau <= 1, field("tau"), "must be in (0, 1]", tau);
    require(batch_size > 0, field("batch_size"), "must be positive", batch_size);
    require(replay_capacity >= batch_size, field("replay_capacity"), "must hold at least one batch",
            replay_capacity);
    require(replay_capacity < (Index{1} << 32), field("replay_capacity"), "must be below 2^32",
            replay_capacity);
    require(adam_beta1 >= 0 && adam_beta1 < 1, field("adam_beta1"), "must be in [0, 1)", adam_beta1);
    require(adam_beta2 >= 0 && adam_beta2 < 1, field("adam_beta2"), "must be in [0, 1)", adam_beta2);
    positive(adam_epsilon, field("adam_epsilon"));
    require(std::isfinite(output_init_scale) && output_init_scale >= 0, field("output_init_scale"),
            "must be finite and non-negative", output_init_scale);
  }

private:
  static void positive(double value, const std::string& field) {
    require(std::isfinite(value) && value > 0, field, "must be positive and finite", value);
  }
};

}  // namespace mapg
