// A user-defined network as the agents' Networks template argument (examples/guide/residual_actor.hpp, docs/guide.md
// §10): the concepts accept it and refuse broken ones, its gradients are right, the MAPG update routes through it
// exactly as through the default actor, every agent (DDPG, MAPG, TD3, SVG(0), A3C) takes it and checkpoints
// keep it. That DDPG learns Pendulum with it is in test_learning.cpp.

#include "finite_differences.hpp"
#include "guide/residual_actor.hpp"

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/checkpoint.hpp>

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <type_traits>
#include <unistd.h>

namespace {

using Vec = mapg::Vector<double>;
using Mat = mapg::Matrix<double>;
using Pendulum = mapg::Pendulum<double>;

// --- Types that are not networks ------------------------------------------------------------------------

// A residual actor that forgot its backward pass.
struct NoBackward : guide::ResidualActor<double> {
  using guide::ResidualActor<double>::ResidualActor;
  void backward() = delete;
};

// The default critic without the M-head evaluation the Eq. 4.2 target needs.
struct NoHeads : mapg::Critic<double> {
  using mapg::Critic<double>::Critic;
  void predict_heads() = delete;
};

// A factory whose "actor" is the two-input critic.
struct CriticAsActor : mapg::MapgNetworks<double> {
  using Actor = mapg::Critic<double>;
  Actor actor(const mapg::ActorShape& shape, const mapg::MapgConfig&, mapg::Rng&) const {
    return Actor(shape.input, shape.action);
  }
};

// A factory whose actor ignores the head count: one action out whatever M is.
struct OneHeadOnly : guide::ResidualNetworks<double> {
  Actor actor(const mapg::ActorShape& shape, const mapg::MapgConfig& config, mapg::Rng& rng) const {
    return Actor(shape.input, config.actor_hidden.front(), shape.action, config.output_init_scale, rng);
  }
};

// A3C with the residual mean network and the default V critic.
template <mapg::Scalar S>
struct ResidualA3cNetworks : mapg::A3cNetworks<S> {
  using Actor = guide::ResidualActor<S>;
  Actor actor(const mapg::ActorShape& shape, const mapg::A3cConfig& config, mapg::Rng& rng) const {
    return Actor(shape.input, config.actor_hidden.front(), shape.output(), config.output_init_scale, rng);
  }
};

mapg::MapgConfig small_config() {
  mapg::MapgConfig config;
  config.actor_hidden = {8};
  config.critic_hidden = {8, 8};
  config.batch_size = 16;
  config.replay_capacity = 64;
  return config;
}

// Fills the replay with `n` Pendulum transitions from random actions, all stored as produced by `head`.
template <class Agent>
void fill_replay(Agent& agent, int n, int head, mapg::Rng& rng) {
  Pendulum env;
  Vec observation = env.reset(rng);
  for (int i = 0; i < n; ++i) {
    const Vec action = Vec::Constant(1, mapg::uniform(rng, -2.0, 2.0));
    const mapg::Step<double> step = env.step(action);
    agent.remember(observation, action, head, step.reward, step.observation, step.terminated);
    observation = step.done() ? env.reset(rng) : step.observation;
  }
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_custom_network_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST_CASE("the network concepts accept the shipped and the user's networks and refuse broken ones", "[network]") {
  STATIC_REQUIRE(mapg::Network<guide::ResidualActor<double>>);
  STATIC_REQUIRE(mapg::Network<guide::ResidualActor<float>>);
  STATIC_REQUIRE(mapg::ActionValueNetwork<mapg::Critic<float>>);
  STATIC_REQUIRE(mapg::ActorCriticNetworks<guide::ResidualNetworks<double>, mapg::MapgConfig>);
  STATIC_REQUIRE(mapg::ActorCriticNetworks<mapg::MapgNetworks<float>, mapg::MapgConfig>);
  STATIC_REQUIRE(mapg::ActorValueNetworks<mapg::A3cNetworks<float>, mapg::A3cConfig>);
  STATIC_REQUIRE(mapg::ActorValueNetworks<ResidualA3cNetworks<double>, mapg::A3cConfig>);

  STATIC_REQUIRE_FALSE(mapg::Network<NoBackward>);
  STATIC_REQUIRE_FALSE(mapg::ActionValueNetwork<NoHeads>);
  STATIC_REQUIRE_FALSE(mapg::ActionValueNetwork<guide::ResidualActor<double>>);  // one input: not a critic
  STATIC_REQUIRE_FALSE(mapg::Network<mapg::Critic<double>>);             // two inputs: not a Network
  STATIC_REQUIRE_FALSE(mapg::ActorCriticNetworks<CriticAsActor, mapg::MapgConfig>);
  STATIC_REQUIRE_FALSE(mapg::ActorCriticNetworks<guide::ResidualNetworks<double>, mapg::A3cConfig>);  // wrong config
  STATIC_REQUIRE_FALSE(mapg::ActorValueNetworks<guide::ResidualNetworks<double>, mapg::A3cConfig>);

  // Today's spellings name the default networks.
  STATIC_REQUIRE(std::is_same_v<mapg::Mapg<Pendulum, 10>,
                                mapg::Mapg<Pendulum, 10, mapg::OrnsteinUhlenbeck, mapg::UniformHead,
                                           mapg::MapgNetworks<double>>>);
  STATIC_REQUIRE(std::is_same_v<mapg::Ddpg<Pendulum>::Actor, mapg::Mlp<double>>);
  STATIC_REQUIRE(std::is_same_v<mapg::Td3<Pendulum>::Critic, mapg::Critic<double>>);
  STATIC_REQUIRE(std::is_same_v<mapg::A3c<Pendulum>, mapg::A3c<Pendulum, mapg::A3cNetworks<double>>>);
  STATIC_REQUIRE(std::is_same_v<mapg::Ddpg<Pendulum, mapg::OrnsteinUhlenbeck, guide::ResidualNetworks<double>>::Actor,
                                guide::ResidualActor<double>>);
}

TEST_CASE("the residual actor's gradients match finite differences", "[network]") {
  mapg::Rng rng(11);
  guide::ResidualActor<double> actor(3, 5, 4, 0.5, rng);  // a large output scale, so tanh is far from linear
  REQUIRE(actor.parameter_count() == (5 * 3 + 5) + (5 * 5 + 5) + (4 * 5 + 4));
  Mat x = Mat::Random(3, 6);
  const Mat w = Mat::Random(4, 6);  // L = Σ w ⊙ y
  actor.zero_gradients();
  actor.forward(x);
  const Mat dx = actor.backward(w);
  guide::ResidualActor<double>::Workspace ws;
  const auto loss = [&] { return actor.predict(x, ws).cwiseProduct(w).sum(); };
  check_gradients(actor.parameters(), Vec(actor.gradients()), loss);
  check_gradients(Eigen::Map<Vec>(x.data(), x.size()), Eigen::Map<const Vec>(dx.data(), dx.size()), loss);  // dL/dx
}

TEST_CASE("MAPG's update trains a user's actor through the stored head only", "[network][agent]") {
  // Three heads, every transition stored as head 1's: the policy gradient −(1/B) Σ Q(s, ρ_1(s)) must reach the
  // actor exactly (finite differences through the updated critic), and head 0's and head 2's output rows not at all.
  mapg::Rng rng(12);
  mapg::Mapg<Pendulum, 3, mapg::OrnsteinUhlenbeck, mapg::UniformHead, guide::ResidualNetworks<double>> agent(
      Pendulum{}, small_config(), rng);
  REQUIRE(agent.actor().input_size() == 3);
  REQUIRE(agent.actor().output_size() == 3);
  fill_replay(agent, 64, 1, rng);
  guide::ResidualActor<double> before = agent.actor();
  const Vec target_before = agent.target_actor().parameters();
  agent.update(rng);

  const Mat& s = agent.last_batch().observation;
  auto& critic = agent.critic();
  guide::ResidualActor<double>::Workspace ws;
  mapg::Critic<double>::Workspace cws;
  const auto policy_loss = [&] {
    const Mat heads = before.predict(s, ws);
    return -critic.predict(s, heads.row(1), cws).mean();
  };
  check_gradients(before.parameters(), Vec(agent.actor().gradients()), policy_loss);

  // Layout (examples/guide/residual_actor.hpp): W0 8x3, b0, W1 8x8, b1, then W2 3x8 and b2, one row per head.
  const mapg::Index w2 = (8 * 3 + 8) + (8 * 8 + 8);
  const Mat step = Vec(agent.actor().parameters()) - Vec(before.parameters());
  const Eigen::Map<const Mat> w2_step(step.data() + w2, 3, 8);
  const Eigen::Map<const Vec> b2_step(step.data() + w2 + 24, 3);
  CHECK(w2_step.row(0).cwiseAbs().maxCoeff() == 0.0);
  CHECK(w2_step.row(2).cwiseAbs().maxCoeff() == 0.0);
  CHECK(b2_step[0] == 0.0);
  CHECK(b2_step[2] == 0.0);
  CHECK(w2_step.row(1).cwiseAbs().maxCoeff() > 0.0);
  CHECK(b2_step[1] != 0.0);
  CHECK(step.topRows(w2).cwiseAbs().maxCoeff() > 0.0);  // the shared layers learn every update
  // Eq. 2.10 on the user's buffer: θ' ← (1 − τ) θ' + τ θ.
  const Vec expected = (1 - 0.001) * target_before + 0.001 * Vec(agent.actor().parameters());
  CHECK((Vec(agent.target_actor().parameters()) - expected).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("every agent takes a user's network", "[network][agent]") {
  mapg::Rng rng(13);
  SECTION("TD3 with M heads") {
    mapg::Td3Config config{.actor_critic = small_config()};
    using Agent = mapg::Td3<Pendulum, 2, mapg::GaussianNoise, mapg::UniformHead, guide::ResidualNetworks<double>>;
    Agent agent(Pendulum{}, config, rng);
    fill_replay(agent, 64, 0, rng);
    const Vec before = agent.actor().parameters();
    agent.update(rng);
    agent.update(rng);  // the delayed actor step
    CHECK(Vec(agent.actor().parameters()) != before);
    CHECK(agent.critic(1).parameter_count() == agent.critic(0).parameter_count());
  }
  SECTION("SVG(0): the actor reads [s; ε]") {
    mapg::Svg0Config config{.actor_critic = small_config()};
    using Agent = mapg::Svg0<Pendulum, 1, mapg::NoNoise, mapg::UniformHead, guide::ResidualNetworks<double>>;
    Agent agent(Pendulum{}, config, rng);
    CHECK(agent.actor().input_size() == 3 + 1);
    fill_replay(agent, 64, 0, rng);
    const Vec before = agent.actor().parameters();
    agent.update(rng);
    CHECK(Vec(agent.actor().parameters()) != before);
  }
  SECTION("A3C: the mean network's gradients match finite differences") {
    mapg::A3cConfig config{.threads = 1, .n_steps = 8, .actor_hidden = {6}, .critic_hidden = {6}};
    mapg::A3c<Pendulum, ResidualA3cNetworks<double>> agent(Pendulum{}, config, rng);
    auto worker = agent.make_worker(Pendulum{}, mapg::Rng(14));
    REQUIRE(worker.collect([] { return true; }, [](const mapg::A3cEpisode&) {}) == 8);
    worker.compute_gradients();
    check_gradients(worker.actor().parameters(), Vec(worker.actor().gradients()), [&] { return worker.actor_loss(); });
    const Vec global_before = agent.actor().parameters();
    worker.synchronize();
    CHECK(Vec(agent.actor().parameters()) != global_before);
    CHECK(Vec(agent.actor().parameters()) == Vec(worker.actor().parameters()));
  }
  SECTION("a network of the wrong shape is refused with the sizes") {
    CHECK_THROWS_WITH((mapg::Mapg<Pendulum, 3, mapg::OrnsteinUhlenbeck, mapg::UniformHead, OneHeadOnly>(
                          Pendulum{}, small_config(), rng)),
                      Catch::Contains("Networks::actor") && Catch::Contains("3 heads of 1"));
  }
}

TEST_CASE("a checkpoint keeps a user's network", "[network][checkpoint]") {
  using Agent = mapg::Ddpg<Pendulum, mapg::OrnsteinUhlenbeck, guide::ResidualNetworks<double>>;
  mapg::Rng rng(15);
  Agent agent(Pendulum{}, small_config(), rng);
  fill_replay(agent, 64, 0, rng);
  agent.update(rng);
  const auto path = scratch("residual.ckpt");
  mapg::save_checkpoint(path, agent, rng, "pendulum", {.include_replay = true});

  mapg::Rng other(16);
  Agent restored(Pendulum{}, small_config(), other);
  mapg::load_checkpoint(path, restored, other, "pendulum");
  CHECK(Vec(restored.actor().parameters()) == Vec(agent.actor().parameters()));
  CHECK(Vec(restored.target_actor().parameters()) == Vec(agent.target_actor().parameters()));
  agent.update(rng);
  restored.update(other);
  CHECK(Vec(restored.actor().parameters()) == Vec(agent.actor().parameters()));
  std::filesystem::remove_all(path.parent_path());
}
