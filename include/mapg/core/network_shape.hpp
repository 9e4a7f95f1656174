#pragma once
// The sizes an agent asks its network factory for (concepts.hpp: ActorCriticNetworks, ActorValueNetworks).
// The agent fills them from the env and the algorithm; the factory builds a network of exactly that shape.

#include "mapg/core/types.hpp"

namespace mapg {

/// An actor of `input` rows in (the observation, plus SVG(0)'s ε) and `heads` actions of `action` rows out,
/// stacked head by head: head m is rows [m·action, (m+1)·action) of the `output()` rows, each in [−1, 1].
struct ActorShape {
  Index input = 0;
  int heads = 1;
  Index action = 0;

  [[nodiscard]] constexpr Index output() const noexcept { return Index{heads} * action; }
};

/// An action-value critic Q(s, a) of an `observation`-row state and an `action`-row (normalised) action.
struct CriticShape {
  Index observation = 0;
  Index action = 0;
};

/// A state-value critic V(s) of an `observation`-row state: one output row.
struct ValueShape {
  Index observation = 0;
};

}  // namespace mapg
