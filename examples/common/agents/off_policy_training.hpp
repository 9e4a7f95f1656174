#pragma once
// What the registry's off-policy agents (MAPG, DDPG, TD3, SVG(0)) share: their training, mapg::train on one env
// with replay; the bounds of their run-time head count; and the settings of the agents that extend MAPG's config.

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>
#include <mapg/train/loop.hpp>

#include <string>
#include <string_view>
#include <type_traits>

namespace mapg::examples {

/// The training of the off-policy agents: `mapg::train` on the program's env. `make_env` is unused (A3C's workers
/// make their own envs).
struct OffPolicyTraining {
  static constexpr bool has_replay = true;

  template <class MakeEnv, class Env, class Agent>
  TrainSummary operator()(const MakeEnv& /*make_env*/, Env& env, Agent& agent, const TrainConfig& schedule, Rng& rng,
                          const TrainHooks& hooks) const {
    return mapg::train(env, agent, schedule, rng, hooks);
  }
};

namespace detail {

/// Forwards a config's description to `visit`, with its `heads` setting (MapgConfig's, here or in a merged
/// config) replaced by one with the bounds [Low, High] and the doc `doc`.
template <int Low, int High, class Visit>
struct RunTimeHeadsVisit {
  Visit& visit;
  std::string_view doc;

  template <class T>
  void operator()(const Setting<T>& setting) const {
    if constexpr (std::same_as<std::remove_const_t<T>, int>) {
      if (setting.name() == "heads") {
        visit(Setting("heads", setting.value(), doc).at_least(Low).at_most(High));
        return;
      }
    }
    visit(setting);
  }
  template <class C>
  void operator()(const Group<C>& group) const {
    if (group.name.empty()) std::remove_const_t<C>::describe(group.value, *this);  // merged: its settings are ours
    else visit(group);
  }
};

}  // namespace detail

/// `C` as the programs' agents take it: the head count is read at run time, so `heads` is in [Low, High]. (The
/// library's own bound on MapgConfig::heads also allows 0, "the compile-time M", which these agents do not have.)
/// `Doc` is the setting's one-line description, as `train --help` and docs/settings.md give it.
template <class C, int Low, int High, const char* Doc>
struct RunTimeHeads : C {
  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    C::describe(self, detail::RunTimeHeadsVisit<Low, High, std::remove_reference_t<Visit>>{visit, Doc});
  }
};

inline constexpr int max_heads = 1000;  ///< the most heads a program's agent takes
inline constexpr char heads_doc[] = "action heads M";
inline constexpr char one_head_doc[] = "action heads: this agent has one (mapg is the one with M heads)";

/// What the entries of agents whose config extends MAPG's (`actor_critic`, as Td3Config and Svg0Config do) share:
/// one head by default, and 1 to max_heads.
template <class C>
struct ExtendedActorCritic {
  using Config = RunTimeHeads<C, 1, max_heads, heads_doc>;

  static Config defaults() {
    Config config;
    config.actor_critic.heads = 1;
    return config;
  }
  static int heads(const Config& config) { return config.actor_critic.heads; }
  static Index batch_size(const Config& config) { return config.actor_critic.batch_size; }
  static void validate(const Config& config, std::string_view name) {
    check_settings(config, name);
    config.validate(name);
  }
};

}  // namespace mapg::examples
