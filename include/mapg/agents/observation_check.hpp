#pragma once
// The check every agent makes where an observation comes in (act, explore, remember, the head-spread
// measures): a wrong size is reported at the agent's door, naming the call and the env, not deep in a network.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <string>
#include <string_view>

namespace mapg::detail {

/// Throws mapg::Error unless `size` is `expected`, the observation size of env `env_name` the agent was made
/// for: e.g. "Mapg::act: observation has 4 entries, the agent expects 3 (made for env 'pendulum')". `what` names
/// the input ("observation", "next_observation"). Allocates nothing unless it throws.
inline void check_observation_size(Index size, Index expected, std::string_view env_name, std::string_view agent,
                                   std::string_view call, std::string_view what = "observation") {
  if (size != expected) {
    fail(std::string(agent) + "::" + std::string(call), what, " has ", size, " entries, the agent expects ", expected,
         " (made for env '", env_name, "')");
  }
}

}  // namespace mapg::detail
