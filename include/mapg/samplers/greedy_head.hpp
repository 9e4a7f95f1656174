#pragma once
// Greedy head selection by the critic: execute the proposal with the highest Q(s, ρ_m(s)). The thesis
// (§5.5) evaluated this against uniform choice and found identical performance.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"

#include <cmath>
#include <cstddef>
#include <span>

namespace mapg {

/// Picks argmax_m q[m], the lowest index on ties; draws nothing from the engine.
/// Use it as the agent's Sampler; the agent then passes one critic value per head in `q`.
struct GreedyHead {
  static constexpr bool needs_q_values = true;

  int select(int heads, std::span<const double> q, Rng& /*rng*/) const {
    require(heads > 0, "GreedyHead::select", "heads must be > 0", heads);
    if (q.size() != static_cast<std::size_t>(heads)) {
      fail("GreedyHead::select", "needs one Q value per head: got ", q.size(), " values for ", heads, " heads");
    }
    int best = 0;
    for (int m = 0; m < heads; ++m) {
      const double value = q[static_cast<std::size_t>(m)];
      // A NaN would make every comparison false and silently pick head 0; report it instead.
      if (!std::isfinite(value)) fail("GreedyHead::select", "Q value of head ", m, " is not finite (", value, ")");
      if (value > q[static_cast<std::size_t>(best)]) best = m;  // strict: ties keep the lowest index
    }
    return best;
  }
};

static_assert(Sampler<GreedyHead>, "GreedyHead must model mapg::Sampler");

}  // namespace mapg
