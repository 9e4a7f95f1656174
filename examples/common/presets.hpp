#pragma once
// Named presets: sets of settings that reproduce a known code base's defaults (`train --preset baselines2018`, the
// `preset` key of an experiment file). A preset is a settings object with config.json's key paths, applied over the
// defaults; the settings given after it override it, and config.json records the resolved values.

#include "common/settings_cli.hpp"
#include "common/settings_json.hpp"

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>

#include <algorithm>
#include <cctype>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::examples {

struct Preset {
  std::string_view name;
  std::string_view description;
  std::vector<std::string_view> agents;  ///< the agents it is for; it sets nothing of another agent
  Json settings;                         ///< nested by key path, as in config.json
};

/// Every preset, in the order `--help` and docs/settings.md list them.
inline const std::vector<Preset>& presets() {
  static const std::vector<Preset> all{
      {"baselines2018",
       "what the thesis ran: OpenAI baselines' DDPG of mid-2018 (LayerNorm, observation normalisation, critic L2, "
       "tau 0.01, OU dt 0.01, 50 updates after every 100 steps, Glorot initialisation, both gradients of an update "
       "from the same parameters)",
       {"mapg", "ddpg", "td3", "svg0"},
       Json{{"agent",
             {{"actor_hidden", {64, 64}},
              {"critic_hidden", {64, 64}},
              {"critic_action_layer", 1},  // the action joins after the first layer (thesis §5.2.1)
              {"actor_lr", 1e-4},
              {"critic_lr", 1e-3},
              {"gamma", 0.99},
              {"tau", 0.01},
              {"batch_size", 64},
              {"replay_capacity", 1000000},
              {"adam", {{"beta1", 0.9}, {"beta2", 0.999}, {"epsilon", 1e-8}}},
              {"output_init_scale", 3e-3},
              {"initialization", "glorot"},
              {"layer_norm", true},
              {"critic_l2", 1e-2},
              {"critic_l2_output", true},  // its filter 'output' not in name matched no layer: all kernels decayed
              {"normalize_observations", true},
              {"observation_clip", 5.0},
              {"simultaneous_gradients", true}}},  // ddpg.py's train(): both gradients from one session run
            {"noise", {{"type", "ornstein_uhlenbeck"}, {"mu", 0.0}, {"sigma", 0.2}, {"theta", 0.15}, {"dt", 0.01}}},
            {"train",
             {{"warmup_steps", 0},
              {"train_every", 100},
              {"updates_per_step", 50},
              {"uniform_warmup", false},
              {"time_limit_terminal", false}}}}},
      {"ddpg_paper",
       "mapg's defaults: the DDPG paper's rates, tau 0.001, batch 64, fan-in initialisation and OU noise with dt 1, on "
       "the thesis's 64-64 networks; one update per step after 1000 warm-up steps",
       {"mapg", "ddpg", "td3", "svg0"},
       Json{{"agent",
             {{"actor_hidden", {64, 64}},
              {"critic_hidden", {64, 64}},
              {"critic_action_layer", 1},  // the action joins after the first layer (thesis §5.2.1)
              {"actor_lr", 1e-4},
              {"critic_lr", 1e-3},
              {"gamma", 0.99},
              {"tau", 0.001},
              {"batch_size", 64},
              {"replay_capacity", 1000000},
              {"adam", {{"beta1", 0.9}, {"beta2", 0.999}, {"epsilon", 1e-8}}},
              {"output_init_scale", 3e-3},
              {"initialization", "fan_in"},
              {"layer_norm", false},
              {"critic_l2", 0.0},
              {"critic_l2_output", false},
              {"normalize_observations", false},
              {"simultaneous_gradients", false}}},
            {"noise", {{"type", "ornstein_uhlenbeck"}, {"mu", 0.0}, {"sigma", 0.2}, {"theta", 0.15}, {"dt", 1.0}}},
            {"train",
             {{"warmup_steps", 1000}, {"train_every", 1}, {"updates_per_step", 1}, {"uniform_warmup", false}}}}},
      {"td3_modern",
       "TD3 as its authors' current code and CleanRL run it: 256-256 networks, the action at the critic's input, "
       "batch 256, lr 3e-4, tau 0.005, Gaussian exploration 0.1, 25k uniform start steps, PyTorch's default "
       "output initialisation",
       {"td3", "mapg", "ddpg", "svg0"},
       Json{{"agent",
             {{"actor_hidden", {256, 256}},
              {"critic_hidden", {256, 256}},
              {"critic_action_layer", 0},  // Q([s; a]): the action joins at the input
              {"actor_lr", 3e-4},
              {"critic_lr", 3e-4},
              {"gamma", 0.99},
              {"tau", 0.005},
              {"batch_size", 256},
              {"replay_capacity", 1000000},
              {"adam", {{"beta1", 0.9}, {"beta2", 0.999}, {"epsilon", 1e-8}}},
              {"output_init_scale", 0.0625},  // PyTorch's U(±1/√fan_in) on the 256-wide output layers
              {"initialization", "fan_in"},
              {"layer_norm", false},
              {"critic_l2", 0.0},
              {"critic_l2_output", false},
              {"normalize_observations", false},
              {"simultaneous_gradients", false},
              {"target_noise", 0.2},
              {"target_noise_clip", 0.5},
              {"policy_delay", 2}}},
            {"noise", {{"type", "gaussian"}, {"sigma", 0.1}}},
            {"train",
             {{"warmup_steps", 25000}, {"train_every", 1}, {"updates_per_step", 1}, {"uniform_warmup", true}}}}},
  };
  return all;
}

/// The names of the presets, as `a, b, c`.
inline std::string preset_names() {
  std::string names;
  for (const auto& preset : presets()) names += (names.empty() ? "" : ", ") + std::string(preset.name);
  return names;
}

/// The preset called `name`; mapg::Error naming `where` and the presets there are for any other name.
inline const Preset& find_preset(std::string_view name, const std::string& where) {
  const auto& all = presets();
  const auto it = std::find_if(all.begin(), all.end(), [&](const Preset& p) { return p.name == name; });
  if (it == all.end()) fail(where, "no preset is called '", std::string(name), "'; the presets are ", preset_names());
  return *it;
}

/// The agents `preset` is for, as `a, b, c`.
inline std::string preset_agents(const Preset& preset) {
  std::string names;
  for (const auto agent : preset.agents) names += (names.empty() ? "" : ", ") + std::string(agent);
  return names;
}

/// The presets as Markdown for docs/settings.md: each one's description, its agents and every setting it sets.
inline std::string presets_doc() {
  std::string doc;
  for (const auto& preset : presets()) {
    std::string description(preset.description);
    description[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(description[0])));
    doc += "\n### " + std::string(preset.name) + "\n\n" + description + ". For " + preset_agents(preset) +
           ".\n\n| setting | value |\n|---|---|\n";
    std::vector<std::string> leaves;
    detail::collect_leaves(preset.settings, "", leaves);
    for (const auto& leaf : leaves) {
      doc += "| `" + leaf + "` | `" + detail::find_path(preset.settings, leaf)->dump() + "` |\n";
    }
  }
  return doc;
}

/// Whether `preset` sets the settings of agent `agent`.
[[nodiscard]] inline bool preset_applies(const Preset& preset, std::string_view agent) {
  return std::find(preset.agents.begin(), preset.agents.end(), agent) != preset.agents.end();
}

/// Applies `preset` to `settings` (a RunSettings), all or nothing, and returns the paths of the preset's settings
/// that `settings` does not have (TD3's own settings on DDPG) and so left out. The noise type is set first, since it
/// decides which noise settings exist; an agent that does not explore with the preset's noise type keeps its own
/// noise and its settings. Nothing is set for an agent the preset is not for.
template <Described Settings>
std::vector<std::string> apply_preset(const Preset& preset, Settings& settings, std::string_view agent,
                                      std::span<const std::string_view> agent_noise_types) {
  std::vector<std::string> leaves;
  detail::collect_leaves(preset.settings, "", leaves);
  if (!preset_applies(preset, agent)) return leaves;
  const std::string where = "preset " + std::string(preset.name);
  Settings result = settings;
  Json chosen = preset.settings;
  if (const Json* type = detail::find_path(chosen, "noise.type"); type != nullptr) {
    const std::string name = type->get<std::string>();
    if (std::find(agent_noise_types.begin(), agent_noise_types.end(), name) != agent_noise_types.end()) {
      set_setting(result, "noise.type", name, where);
    } else {
      chosen.erase("noise");
    }
  }
  std::vector<std::string> applied;
  const std::string no_prefix;
  for_each_setting(result, detail::ReadSettings{chosen, where, no_prefix, applied});
  settings = std::move(result);
  std::vector<std::string> left_out;
  for (const auto& leaf : leaves) {
    if (std::find(applied.begin(), applied.end(), leaf) == applied.end()) left_out.push_back(leaf);
  }
  return left_out;
}

}  // namespace mapg::examples
