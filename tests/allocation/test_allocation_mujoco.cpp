// The MuJoCo tasks' env steps allocate only the observation they return (mapg::Env's step returns it by value):
// MuJoCo's own arena, the adapter's preallocated buffers and the time limit and checks allocate nothing.
// Built when MuJoCo is found (tests/allocation/CMakeLists.txt).

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <catch2/catch.hpp>

#include "env_steps.hpp"

namespace mj = mapg::mujoco;

namespace {

template <class Env>
void check_steps() {
  Env env;
  const auto counted = mapg_test::allocations_of_steps(env, 300);
  INFO(env.name() << ": " << counted.allocations << " allocations for " << counted.observations << " observations");
  CHECK(counted.allocations == counted.observations);
}

}  // namespace

TEST_CASE("a MuJoCo task's env step allocates only the observation it returns", "[mujoco][env][allocation]") {
  check_steps<mj::HopperEnv<float>>();
  check_steps<mj::Walker2dEnv<float>>();
  check_steps<mj::HalfCheetahEnv<float>>();
  check_steps<mj::SwimmerEnv<float>>();
  check_steps<mj::HumanoidEnv<float>>();
}
