#pragma once
// What an environment step returns: the next observation, the reward and the two end flags.

#include "mapg/core/types.hpp"

namespace mapg {

/// The result of `env.step(action)`.
/// `terminated` is a true end of the task (the value of the next state is zero: no bootstrap);
/// `truncated` is a cut from outside (time limit): the episode stops but targets still bootstrap.
template <class S>
struct Step {
  Vector<S> observation;
  S reward{};
  bool terminated = false;
  bool truncated = false;

  [[nodiscard]] bool done() const noexcept { return terminated || truncated; }
};

}  // namespace mapg
