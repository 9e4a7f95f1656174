#pragma once
// Counting the allocations of an env's steps (tests/allocation/): the pendulum's in test_allocation.cpp, the
// MuJoCo tasks' in test_allocation_mujoco.cpp.

#include <mapg/core/random.hpp>
#include <mapg/core/types.hpp>

#include "allocation_counter.hpp"

namespace mapg_test {

/// What `steps` env steps of zero actions made (after one warm-up episode): the allocations, and the observations
/// the env handed out (one per step and one per reset). mapg::Env's step returns its observation by value, a
/// mapg::Vector of the observation size: that one allocation per observation is the Env concept's, and nothing else
/// of a step (physics, time limit, checks, reward) may allocate.
struct StepAllocations {
  long allocations = 0;
  long observations = 0;
};

template <class Env>
StepAllocations allocations_of_steps(Env& env, int steps) {
  mapg::Rng rng(4);
  const mapg::Vector<typename Env::Scalar> action = mapg::Vector<typename Env::Scalar>::Zero(env.action_size());
  env.reset(rng);
  while (!env.step(action).done()) {
  }
  StepAllocations counted;
  const long before = allocations();
  env.reset(rng);
  ++counted.observations;
  for (int t = 0; t < steps; ++t) {
    const bool done = env.step(action).done();
    ++counted.observations;
    if (done) {
      env.reset(rng);
      ++counted.observations;
    }
  }
  counted.allocations = allocations() - before;
  return counted;
}

}  // namespace mapg_test
