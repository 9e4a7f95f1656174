#pragma once
// An env that is only its sizes and bounds, for the agent tests (test_agent.cpp, test_td3_svg0.cpp) that feed the
// agents observations of their own and look at the networks, not at a task.

#include <mapg/core/random.hpp>
#include <mapg/core/step.hpp>
#include <mapg/core/types.hpp>

#include <string_view>

/// Actions in [low, high]; reset and step return `observations` zeros, with reward 0, never done. The tests derive
/// their envs from it with their own name, sizes and bounds.
struct BoundsOnlyEnv {
  using Scalar = double;
  using Vec = mapg::Vector<double>;

  std::string_view label;
  mapg::Index observations = 0;
  Vec low, high;

  std::string_view name() const { return label; }
  mapg::Index observation_size() const { return observations; }
  mapg::Index action_size() const { return low.size(); }
  const Vec& action_low() const { return low; }
  const Vec& action_high() const { return high; }
  Vec reset(mapg::Rng&) { return Vec::Zero(observations); }
  mapg::Step<double> step(const Vec&) { return {Vec::Zero(observations), 0.0, false, false}; }
};
