#pragma once
// The MAPG head sampler: each step one of the M proposed actions is executed, chosen uniformly
// (thesis Algorithm 1, "Uniformly sample an action j from A_t"; also the thesis's evaluation protocol).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"

#include <cstdint>
#include <span>

namespace mapg {

/// Picks a head uniformly at random from [0, heads); ignores Q values, so the agent computes none.
/// Use it as the agent's Sampler (the default): `int j = sampler.select(M, {}, rng);`.
struct UniformHead {
  static constexpr bool needs_q_values = false;

  int select(int heads, std::span<const double> /*q*/, Rng& rng) const {
    require(heads > 0, "UniformHead::select", "heads must be > 0", heads);
    if (heads == 1) return 0;  // draws nothing, so MAPG with M = 1 consumes the same numbers as DDPG
    return static_cast<int>(uniform_index(rng, static_cast<std::uint64_t>(heads)));
  }
};

static_assert(Sampler<UniformHead>, "UniformHead must model mapg::Sampler");

}  // namespace mapg
