#pragma once
// The agents the programs know, by name. Each entry is a type with:
//   static constexpr std::string_view name, description;
//   static constexpr std::array<std::string_view, N> noise_types;  the noise it takes, the default first
//   using Config = ...;                                             a described config (core/settings.hpp)
//   using Training = ...;                                           how it trains: OffPolicyTraining (from a
//                                                                   replay) or A3cTraining; its has_replay
//   static Config defaults(); static TrainConfig train_defaults(); the settings it starts from
//   static int heads(const Config&); static void validate(const Config&, std::string_view name);
//   static int build(const Env&, const Config&, const NoiseSettings&, Rng&, Use&& use);
//     constructs the agent and returns use(agent, Training{})
// and, for an agent that can train data-parallel over MPI ranks (train under mpirun, docs/distributed.md):
//   static constexpr bool replicable = true;
//   static int build(const Env&, const Config&, const NoiseSettings&, Rng&, RuntimeReplica, Use&& use);
//     the same, the agent one replica of the run unless the RuntimeReplica is alone
// Adding an agent is one header under agents/ and one line below (docs/guide.md shows it).

#include "common/agents/a3c.hpp"
#include "common/agents/mapg.hpp"
#include "common/agents/svg0.hpp"
#include "common/agents/td3.hpp"
#include "common/registry.hpp"

namespace mapg::examples {

using AgentRegistry = Registry<MapgAgent, DdpgAgent, Td3Agent, Svg0Agent, A3cAgent>;

/// Whether the registry entry `Kind` trains data-parallel (its `replicable` is true; absent, it trains alone).
template <class Kind>
inline constexpr bool replicable = requires { requires Kind::replicable; };

}  // namespace mapg::examples
