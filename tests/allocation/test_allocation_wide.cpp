// Wide networks allocate nothing per update either: at 256-256 with batch 256, the TD3 paper's
// 400-300 with batch 100 and Humanoid's (376, 17) at 256-256, every agent's update after the first — MAPG and
// DDPG, TD3, SVG(0), and the gradients and synchronisation of an A3C worker — makes no heap allocation. Below
// these sizes Eigen's GEMM packs on the stack; above them it would malloc its packing blocks on every product
// (whose pages glibc may hand out fresh, to fault in), so these shapes are where a regression would show.

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>

#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <string_view>

#include "allocation_counter.hpp"

using mapg_test::allocations;

namespace {

using mapg::Index;

// An env of a given shape with varied observations (so that ReLU layers are partly active) that never ends:
// A3C's rollouts then all have the full n steps.
class ShapeEnv {
public:
  using Scalar = float;

  ShapeEnv(Index observation_size, Index action_size)
      : observation_(mapg::Vector<float>::Zero(observation_size)),
        low_(mapg::Vector<float>::Constant(action_size, -1.0f)),
        high_(mapg::Vector<float>::Constant(action_size, 1.0f)) {}

  [[nodiscard]] std::string_view name() const { return "shape"; }
  [[nodiscard]] Index observation_size() const { return observation_.size(); }
  [[nodiscard]] Index action_size() const { return low_.size(); }
  [[nodiscard]] const mapg::Vector<float>& action_low() const { return low_; }
  [[nodiscard]] const mapg::Vector<float>& action_high() const { return high_; }
  mapg::Vector<float> reset(mapg::Rng& rng) {
    rng_ = rng;
    return next();
  }
  mapg::Step<float> step(const mapg::Vector<float>& action) {
    return {next(), static_cast<float>(action.sum()), false, false};
  }

private:
  mapg::Vector<float> next() {
    for (Index i = 0; i < observation_.size(); ++i) observation_(i) = static_cast<float>(mapg::standard_normal(rng_));
    return observation_;
  }

  mapg::Rng rng_{0};
  mapg::Vector<float> observation_;
  mapg::Vector<float> low_, high_;
};
static_assert(mapg::Env<ShapeEnv>);

struct WideShape {
  Index observation, action, first, second, batch;
};

std::string describe(const WideShape& s) {
  // snprintf rather than string concatenation: GCC 12 reports a false -Wrestrict inside operator+ here.
  char text[96];
  std::snprintf(text, sizeof text, "(%lld, %lld) at %lld-%lld, batch %lld", static_cast<long long>(s.observation),
                static_cast<long long>(s.action), static_cast<long long>(s.first), static_cast<long long>(s.second),
                static_cast<long long>(s.batch));
  return text;
}

mapg::MapgConfig wide_config(const WideShape& s) {
  mapg::MapgConfig config;
  config.actor_hidden = {s.first, s.second};
  config.critic_hidden = {s.first, s.second};
  config.batch_size = s.batch;
  config.replay_capacity = 4 * s.batch;
  return config;
}

template <class Agent>
void fill_replay(Agent& agent, ShapeEnv& env, mapg::Rng& rng) {
  mapg::Vector<float> observation = env.reset(rng);
  for (Index t = 0; t < agent.actor_critic_config().replay_capacity; ++t) {
    const mapg::Vector<float> action = agent.explore(observation, rng);
    mapg::Step<float> step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = std::move(step.observation);
  }
}

// Allocations of `rounds` rounds of update, explore and act after two warm-up rounds (TD3 updates its actor
// only on every second update, so its first actor step is in the second round).
template <class Agent>
long allocations_per_updates(Agent& agent, ShapeEnv& env, mapg::Rng& rng, int rounds) {
  fill_replay(agent, env, rng);
  const mapg::Vector<float> observation = env.reset(rng);
  mapg::UniformHead sampler;
  const auto round = [&] {
    agent.update(rng);
    agent.explore(observation, rng);
    agent.act(observation, sampler, rng);
  };
  round();
  round();
  const long before = allocations();
  for (int r = 0; r < rounds; ++r) round();
  return allocations() - before;
}

}  // namespace

TEST_CASE("wide networks: updates, exploring and acting allocate nothing after the first update",
          "[agent][allocation]") {
  const WideShape shape = GENERATE(WideShape{17, 6, 256, 256, 256}, WideShape{17, 6, 400, 300, 100},
                                   WideShape{376, 17, 256, 256, 256});
  INFO(describe(shape));
  ShapeEnv env(shape.observation, shape.action);
  mapg::Rng rng(12);
  const mapg::MapgConfig config = wide_config(shape);

  SECTION("DDPG") {
    mapg::Ddpg<ShapeEnv> agent(env, config, rng);
    CHECK(allocations_per_updates(agent, env, rng, 4) == 0);
  }
  SECTION("MAPG, M = 5, mean-over-heads target") {
    mapg::Mapg<ShapeEnv, 5> agent(env, config, rng);
    CHECK(allocations_per_updates(agent, env, rng, 4) == 0);
  }
  SECTION("MAPG, M = 5, sampled-head target") {
    mapg::MapgConfig sampled = config;
    sampled.target = mapg::CriticTarget::sampled_head;
    mapg::Mapg<ShapeEnv, 5> agent(env, sampled, rng);
    CHECK(allocations_per_updates(agent, env, rng, 4) == 0);
  }
  SECTION("TD3") {
    mapg::Td3Config td3;
    td3.actor_critic = config;
    mapg::Td3<ShapeEnv> agent(env, td3, rng);
    CHECK(allocations_per_updates(agent, env, rng, 4) == 0);
  }
  SECTION("SVG(0)") {
    mapg::Svg0Config svg0;
    svg0.actor_critic = config;
    mapg::Svg0<ShapeEnv> agent(env, svg0, rng);
    CHECK(allocations_per_updates(agent, env, rng, 4) == 0);
  }
  SECTION("A3C worker: gradients of an n-step rollout and the synchronised update") {
    // n = the batch: the rollout is the batch of A3C's products. collect() is left out of the count: the env
    // returns each observation by value (mapg::Env's step), which is the env's allocation, not the agent's.
    mapg::A3cConfig a3c;
    a3c.threads = 1;
    a3c.n_steps = static_cast<int>(shape.batch);
    a3c.actor_hidden = {shape.first, shape.second};
    a3c.critic_hidden = {shape.first, shape.second};
    mapg::A3c<ShapeEnv> agent(env, a3c, rng);
    auto worker = agent.make_worker(env, mapg::Rng(3));
    const auto round = [&] {
      REQUIRE(worker.collect([] { return true; }, [](const mapg::A3cEpisode&) {}) == shape.batch);
      const long before = allocations();
      worker.compute_gradients();
      worker.synchronize();
      return allocations() - before;
    };
    round();  // warm-up: the tapes take the rollout's shape
    long counted = 0;
    for (int r = 0; r < 3; ++r) counted += round();
    CHECK(counted == 0);
  }
}
