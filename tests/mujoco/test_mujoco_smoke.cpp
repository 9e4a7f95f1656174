// Smoke training on each MuJoCo task: a short MAPG run through mapg::train and mapg::evaluate completes
// with finite numbers. Learning is checked by hand over 300k steps (docs/mujoco.md), not here.

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include <cmath>

namespace mj = mapg::mujoco;

namespace {

template <class E>
void smoke(std::int64_t steps) {
  E env;
  E eval_env(env.shared_model());
  mapg::Rng init(1);
  mapg::Rng rng(2);
  mapg::Mapg<E, 3> agent(env, mapg::MapgConfig{}, init);
  mapg::TrainConfig config{.steps = steps, .warmup_steps = steps / 2};
  std::int64_t episodes = 0;
  const auto summary = mapg::train(env, agent, config, rng, {.on_episode = [&](const mapg::EpisodeRecord& r) {
                                     ++episodes;
                                     REQUIRE(std::isfinite(r.episode_return));
                                   }});
  CHECK(summary.steps == steps);
  CHECK(summary.updates == steps - steps / 2);
  CHECK(summary.episodes == episodes);
  mapg::UniformHead sampler;
  const auto evaluation = mapg::evaluate(eval_env, agent, sampler, 2, rng);
  CHECK(std::isfinite(evaluation.mean));
  CHECK(agent.critic().parameters().allFinite());
}

}  // namespace

TEST_CASE("mujoco smoke: hopper trains 3000 steps", "[mujoco][smoke]") { smoke<mj::HopperEnv<>>(3000); }
TEST_CASE("mujoco smoke: walker2d trains 3000 steps", "[mujoco][smoke]") { smoke<mj::Walker2dEnv<>>(3000); }
TEST_CASE("mujoco smoke: halfcheetah trains 3000 steps", "[mujoco][smoke]") { smoke<mj::HalfCheetahEnv<>>(3000); }
TEST_CASE("mujoco smoke: swimmer trains 3000 steps", "[mujoco][smoke]") { smoke<mj::SwimmerEnv<>>(3000); }
TEST_CASE("mujoco smoke: humanoid trains 2000 steps", "[mujoco][smoke]") { smoke<mj::HumanoidEnv<>>(2000); }
