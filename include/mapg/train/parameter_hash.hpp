#pragma once
// parameter_hash(agent): one 64-bit FNV-1a hash of an agent's parameter bytes, to check cheaply that two agents
// (the replicas of a data-parallel run, a run and its re-run) hold exactly the same networks.

#include "mapg/train/checkpoint.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace mapg {

/// FNV-1a (64 bit) of an agent's parameter bytes, in a fixed order: for an off-policy agent (Mapg, Ddpg, Td3,
/// Svg0) the actor, its target, then each critic and its target; for A3c the actor, the critic and σ's
/// parameter. Equal hashes mean equal parameters, bit for bit (up to a hash collision).
template <class Agent>
  requires requires(Agent& agent) { agent.actor().parameters(); }
[[nodiscard]] std::uint64_t parameter_hash(Agent& agent) {
  std::uint64_t hash = detail::fnv1a_offset_basis;
  const auto add = [&hash](const auto& parameters) {
    const auto* bytes = reinterpret_cast<const char*>(parameters.data());
    const auto length = static_cast<std::size_t>(parameters.size()) * sizeof(*parameters.data());
    hash = detail::fnv1a(std::string_view(bytes, length), hash);
  };
  add(agent.actor().parameters());
  if constexpr (requires { agent.critic_count(); }) {
    add(agent.target_actor().parameters());
    for (std::size_t k = 0; k < agent.critic_count(); ++k) {
      add(agent.critic(k).parameters());
      add(agent.target_critic(k).parameters());
    }
  } else {
    add(agent.critic().parameters());
    add(agent.sigma_parameter());
  }
  return hash;
}

}  // namespace mapg
