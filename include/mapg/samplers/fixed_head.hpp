#pragma once
// Fixed head selection: always execute the same proposal (thesis §5.5, "always the first action").
// With M = 1 and head 0 it is DDPG's choice, which is why Ddpg uses it.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"

#include <span>

namespace mapg {

/// Always picks `head`; draws nothing from the engine and ignores Q values.
/// Use it as the agent's Sampler, e.g. `FixedHead{.head = 2}`; a head outside [0, heads) is an error.
struct FixedHead {
  static constexpr bool needs_q_values = false;

  int head = 0;  ///< the head to execute, in [0, heads)

  int select(int heads, std::span<const double> /*q*/, Rng& /*rng*/) const {
    require(heads > 0, "FixedHead::select", "heads must be > 0", heads);
    if (head < 0 || head >= heads) {
      fail("FixedHead.head", "head ", head, " does not exist: the policy has M = ", heads, " heads, numbered 0..",
           heads - 1);
    }
    return head;
  }
};

static_assert(Sampler<FixedHead>, "FixedHead must model mapg::Sampler");

}  // namespace mapg
