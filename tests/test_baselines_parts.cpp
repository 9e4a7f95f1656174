// The parts of baselines' 2018 DDPG in the off-policy agents: the running observation normaliser (its statistics,
// where the networks see it, its checkpoint), critic L2 in the update, both gradients of an update from the same
// parameters, and a time-limit end stored as terminal.

#include <mapg/agents/mapg.hpp>
#include <mapg/agents/observation_normalizer.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/core/flush_denormals.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/noise/no_noise.hpp>
#include <mapg/train/checkpoint.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

using Env = mapg::Pendulum<double>;
using Vec = mapg::Vector<double>;
using Mat = mapg::Matrix<double>;

// A small baselines-like agent: every part on.
mapg::MapgConfig baselines_config() {
  mapg::MapgConfig config;
  config.actor_hidden = {8, 8};
  config.critic_hidden = {8, 8};
  config.batch_size = 16;
  config.replay_capacity = 500;
  config.tau = 0.01;
  config.initialization = mapg::Initialization::glorot;
  config.layer_norm = true;
  config.critic_l2 = 1e-2;
  config.normalize_observations = true;
  config.observation_clip = 5;
  return config;
}

// `steps` env steps with the agent's exploration, an update per step once a batch is stored.
template <class Agent>
void run(Agent& agent, Env& env, Vec& observation, mapg::Rng& rng, int steps) {
  for (int t = 0; t < steps; ++t) {
    const Vec action = agent.explore(observation, rng);
    const mapg::Step<double> step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (step.done()) {
      observation = env.reset(rng);
      agent.begin_episode();
    }
    if (agent.replay_size() >= agent.batch_size()) agent.update(rng);
  }
}

}  // namespace

TEST_CASE("the observation normaliser keeps baselines' running statistics", "[baselines][normalizer]") {
  mapg::ObservationNormalizer<double> normalizer(2, 5.0);
  // Empty: the prior sums give mean 0 and std 1.
  CHECK(normalizer.mean() == Vec::Zero(2));
  CHECK(normalizer.std().isApprox(Vec::Ones(2)));

  const std::vector<Vec> data{Vec{{1.0, 10.0}}, Vec{{3.0, 10.0}}, Vec{{2.0, 10.0}}};
  for (const auto& x : data) normalizer.update(x);
  // sum / (n + prior), and the variance from the sum of squares (prior included), floored at 1e-2.
  const double count = 3 + 1e-2;
  const double mean0 = 6 / count, mean1 = 30 / count;
  const double var0 = (14 + 1e-2) / count - mean0 * mean0;
  const double var1 = std::max((300 + 1e-2) / count - mean1 * mean1, 1e-2);
  CHECK(normalizer.count() == Approx(count));
  CHECK(normalizer.mean()[0] == Approx(mean0).epsilon(1e-12));
  CHECK(normalizer.mean()[1] == Approx(mean1).epsilon(1e-12));
  CHECK(normalizer.std()[0] == Approx(std::sqrt(var0)).epsilon(1e-12));
  CHECK(normalizer.std()[1] == Approx(std::sqrt(var1)).epsilon(1e-12));

  // (x − mean)/std, clipped to ±5: 100 is far more than 5 σ from the second component's mean of about 10.
  Mat x(2, 2);
  x << 2.0, 0.0, 100.0, 10.0;
  normalizer.normalize(x);
  CHECK(x(0, 0) == Approx((2 - mean0) / std::sqrt(var0)).epsilon(1e-12));
  CHECK(x(0, 1) == Approx((0 - mean0) / std::sqrt(var0)).epsilon(1e-12));
  CHECK(x(1, 0) == 5.0);
  CHECK(x(1, 1) == Approx((10 - mean1) / std::sqrt(var1)).epsilon(1e-12));

  CHECK_THROWS_WITH(mapg::ObservationNormalizer<double>(2, 0.0), Catch::Contains("clip must be positive"));
  // Checked before anything is allocated: a negative size would otherwise stop at Eigen's assertion.
  CHECK_THROWS_WITH(mapg::ObservationNormalizer<double>(-3, 5.0), Catch::Contains("size must be positive (got -3)"));
}

TEST_CASE("with normalize_observations the networks see normalised observations, the replay keeps raw ones",
          "[baselines][normalizer]") {
  Env env;
  mapg::Rng rng(3);
  auto config = baselines_config();
  config.heads = 3;
  mapg::Mapg<Env, mapg::dynamic_heads, mapg::NoNoise> agent(env, config, rng);
  Vec observation = env.reset(rng);
  run(agent, env, observation, rng, 40);

  const auto& normalizer = agent.observation_normalizer();
  CHECK(normalizer.count() == Approx(40 + 1e-2));  // every remembered observation, once

  // Acting: the actor's input is the normalised observation.
  Vec seen = observation;
  normalizer.normalize(seen);
  typename mapg::Mlp<double>::Workspace workspace;
  const Mat expected = agent.actor().predict(seen, workspace);
  const Mat proposals = agent.proposals(observation);
  const Mat unscaled = agent.actor().predict(observation, workspace);
  for (int m = 0; m < 3; ++m) {
    CHECK(proposals(0, m) == Approx(2.0 * expected(m, 0)).epsilon(1e-12));  // the pendulum's torque is in [−2, 2]
  }
  CHECK((expected - unscaled).norm() > 1e-6);  // the statistics did change what the actor sees

  // The update's batch: each column is a stored transition whose observation and next observation (the critic's
  // and the targets' inputs) are both normalised by the statistics of the update.
  const auto& batch = agent.last_batch();
  const auto& replay = agent.replay();
  typename mapg::ReplayBuffer<double>::Batch all;
  std::vector<mapg::Index> ages(static_cast<std::size_t>(replay.size()));
  for (std::size_t i = 0; i < ages.size(); ++i) ages[i] = static_cast<mapg::Index>(i);
  replay.gather(all, ages);
  Mat raw = all.observation, raw_next = all.next_observation;
  CHECK(raw.cwiseAbs().maxCoeff() <= 8.0 + 1e-12);  // the pendulum's raw observation; angular velocity up to 8
  normalizer.normalize(raw);
  normalizer.normalize(raw_next);
  CHECK((raw_next - all.next_observation).norm() > 1e-3);  // normalising moves them: the check below can tell
  for (mapg::Index j = 0; j < batch.observation.cols(); ++j) {
    double nearest = 1e9;
    for (mapg::Index i = 0; i < raw.cols(); ++i) {
      nearest = std::min(nearest, (raw.col(i) - batch.observation.col(j)).norm() +
                                      (raw_next.col(i) - batch.next_observation.col(j)).norm());
    }
    CHECK(nearest < 1e-12);
  }
  CHECK(batch.observation.cwiseAbs().maxCoeff() <= 5.0);
  CHECK(batch.next_observation.cwiseAbs().maxCoeff() <= 5.0);
}

TEST_CASE("without normalize_observations the statistics stay empty and the actor sees the observation",
          "[baselines][normalizer]") {
  Env env;
  mapg::Rng rng(4);
  auto config = baselines_config();
  config.normalize_observations = false;
  mapg::Ddpg<Env, mapg::NoNoise> agent(env, config, rng);
  Vec observation = env.reset(rng);
  run(agent, env, observation, rng, 20);
  CHECK(agent.observation_normalizer().count() == Approx(1e-2));
  typename mapg::Mlp<double>::Workspace workspace;
  CHECK(agent.proposals(observation)(0, 0) == Approx(2.0 * agent.actor().predict(observation, workspace)(0, 0)));
}

TEST_CASE("critic_l2 adds critic_l2 times the decayed weight matrices to the critic's gradient", "[baselines]") {
  Env env;
  auto config = baselines_config();
  const double c = GENERATE(1e-2, 0.5);
  const bool output = GENERATE(false, true);
  config.critic_l2_output = output;
  mapg::Rng rng_a(5), rng_b(5);
  config.critic_l2 = 0;
  mapg::Ddpg<Env, mapg::NoNoise> plain(env, config, rng_a);
  config.critic_l2 = c;
  mapg::Ddpg<Env, mapg::NoNoise> decayed(env, config, rng_b);
  REQUIRE(Vec(plain.critic().parameters()) == Vec(decayed.critic().parameters()));

  // The same transitions, then one update each from the same engine state.
  mapg::Rng data(6);
  Vec observation = env.reset(data);
  for (int t = 0; t < 32; ++t) {
    const Vec action = Vec::Constant(1, mapg::uniform(data, -2.0, 2.0));
    const auto step = env.step(action);
    plain.remember(observation, action, 0, step.reward, step.observation, step.terminated);
    decayed.remember(observation, action, 0, step.reward, step.observation, step.terminated);
    observation = step.observation;
  }
  auto before = plain.critic();  // the parameters both updates start from
  mapg::Rng update_a(7), update_b(7);
  plain.update(update_a);
  decayed.update(update_b);

  // The expected difference: c · W on the hidden weight matrices (and the output weights with critic_l2_output),
  // nothing on biases and gains.
  before.zero_gradients();
  before.add_weight_decay(c, output);
  const Vec difference = Vec(decayed.critic().gradients()) - Vec(plain.critic().gradients());
  CHECK((difference - Vec(before.gradients())).norm() < 1e-12);
  CHECK(Vec(before.gradients()).norm() > 0);
  CHECK(Vec(before.gradients()).norm() ==
        Approx(c * std::sqrt(2 * before.weight_penalty(output))).epsilon(1e-12));
  // The output layer's weights are the 8 entries before the buffer's last (its bias).
  const mapg::Index count = before.parameter_count();
  CHECK((Vec(before.gradients()).segment(count - 9, 8).norm() > 0) == output);
}

TEST_CASE("simultaneous_gradients takes the actor's gradient under the critic before its step", "[baselines]") {
  // Then the actor's step does not depend on how far the critic steps in the same update: two agents that differ
  // in critic_lr only take the same actor step, bit for bit. Under the stepped critic (the default) they do not.
  const bool simultaneous = GENERATE(false, true);
  const auto actor_after_one_update = [&](double critic_lr) {
    Env env;
    auto config = baselines_config();
    config.simultaneous_gradients = simultaneous;
    config.critic_lr = critic_lr;
    mapg::Rng rng(5);
    mapg::Ddpg<Env> agent(env, config, rng);
    Vec observation = env.reset(rng);
    run(agent, env, observation, rng, 16);  // the replay holds a batch at the 16th step: one update
    REQUIRE(agent.updates() == 1);
    return Vec(agent.actor().parameters());
  };
  const Vec slow = actor_after_one_update(1e-3);
  const Vec fast = actor_after_one_update(0.5);
  CHECK((slow == fast) == simultaneous);
  CHECK(actor_after_one_update(1e-3) == slow);  // and the same settings repeat the same step
}

TEST_CASE("time_limit_terminal stores a time-limit end as terminal, by default it bootstraps", "[baselines][train]") {
  Env env;  // 200 steps, never terminated by the task
  const bool flawed = GENERATE(false, true);
  mapg::Rng rng(8);
  auto config = baselines_config();
  mapg::Ddpg<Env> agent(env, config, rng);
  const mapg::TrainConfig schedule{.steps = 450, .warmup_steps = 449, .time_limit_terminal = flawed};
  mapg::train(env, agent, schedule, rng);

  typename mapg::ReplayBuffer<double>::Batch all;
  std::vector<mapg::Index> ages(450);
  for (std::size_t i = 0; i < ages.size(); ++i) ages[i] = static_cast<mapg::Index>(i);
  agent.replay().gather(all, ages);
  std::vector<mapg::Index> ends;
  for (mapg::Index i = 0; i < 450; ++i) {
    if (all.continuation[i] == 0) ends.push_back(i);
  }
  if (flawed) {
    CHECK(ends == std::vector<mapg::Index>{199, 399});  // the last step of each 200-step episode
  } else {
    CHECK(ends.empty());
  }
}

TEST_CASE("a baselines-like agent restored from its checkpoint continues bit-identically, statistics included",
          "[baselines][checkpoint]") {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_baselines_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "baselines.ckpt";
  Env env;
  mapg::Rng rng(9);
  auto config = baselines_config();
  config.heads = 4;
  mapg::Mapg<Env, mapg::dynamic_heads> agent(env, config, rng);
  Vec observation = env.reset(rng);
  run(agent, env, observation, rng, 120);
  mapg::save_checkpoint(path, agent, rng, env.name(), {.include_replay = true});

  mapg::Rng other(77);
  mapg::Mapg<Env, mapg::dynamic_heads> restored(env, config, other);
  mapg::Rng rng_b(1);
  REQUIRE(mapg::load_checkpoint(path, restored, rng_b, env.name()));
  CHECK(restored.observation_normalizer().mean() == agent.observation_normalizer().mean());
  CHECK(restored.observation_normalizer().count() == agent.observation_normalizer().count());

  Env env_a = env, env_b = env;
  Vec obs_a = observation, obs_b = observation;
  mapg::Rng rng_a = rng;
  run(agent, env_a, obs_a, rng_a, 80);
  run(restored, env_b, obs_b, rng_b, 80);
  CHECK(Vec(restored.actor().parameters()) == Vec(agent.actor().parameters()));
  CHECK(Vec(restored.target_critic().parameters()) == Vec(agent.target_critic().parameters()));
  CHECK(restored.observation_normalizer().mean() == agent.observation_normalizer().mean());
  std::filesystem::remove_all(dir);
}

TEST_CASE("SVG(0) feeds its actor the normalised observation and its noise input as it is", "[baselines]") {
  Env env;
  mapg::Rng rng(10);
  mapg::Svg0Config config{};
  config.actor_critic = baselines_config();
  config.actor_critic.heads = 1;
  mapg::Svg0<Env, 1> agent(env, config, rng);
  Vec observation = env.reset(rng);
  run(agent, env, observation, rng, 30);
  const Mat& input = agent.last_actor_input();
  CHECK(input.topRows(3).cwiseAbs().maxCoeff() <= 5.0);
  Vec seen = observation;
  agent.observation_normalizer().normalize(seen);
  Vec centre(4);
  centre << seen, 0.0;
  typename mapg::Mlp<double>::Workspace workspace;
  CHECK(agent.proposals(observation)(0, 0) == Approx(2.0 * agent.actor().predict(centre, workspace)(0, 0)));
}

TEST_CASE("actor_saturation is the share of actor outputs beyond |0.99|, NaN without policy steps", "[train]") {
  Env env;
  auto config = baselines_config();
  config.initialization = mapg::Initialization::fan_in;
  config.layer_norm = false;
  // Output weights in U(±scale): 0 gives outputs of tanh(0) = 0 exactly; 50 drives every output into the tails.
  const double scale = GENERATE(0.0, 50.0);
  config.output_init_scale = scale;
  config.heads = 5;
  mapg::Rng rng(11);
  mapg::Mapg<Env, mapg::dynamic_heads, mapg::NoNoise> agent(env, config, rng);
  std::vector<mapg::EpisodeRecord> episodes;
  const mapg::TrainConfig schedule{.steps = 600, .warmup_steps = 599, .uniform_warmup = false};
  mapg::train(env, agent, schedule, rng, {.on_episode = [&](const mapg::EpisodeRecord& r) { episodes.push_back(r); }});
  REQUIRE(episodes.size() == 3);
  for (const auto& episode : episodes) {
    if (scale == 0.0) {
      CHECK(episode.actor_saturation == 0.0);
    } else {
      CHECK(episode.actor_saturation > 0.6);
      CHECK(episode.actor_saturation <= 1.0);
    }
  }

  // Uniform warm-up actions only: the actor did not act, there is nothing to measure.
  episodes.clear();
  mapg::train(env, agent, {.steps = 400, .warmup_steps = 399, .uniform_warmup = true}, rng,
              {.on_episode = [&](const mapg::EpisodeRecord& r) { episodes.push_back(r); }});
  REQUIRE(episodes.size() == 2);
  CHECK(std::isnan(episodes[0].actor_saturation));
}

namespace {

// A user's critic without weight decay: the default critic with add_weight_decay deleted.
struct CriticWithoutDecay : mapg::Critic<double> {
  using mapg::Critic<double>::Critic;
  void add_weight_decay(double, bool) = delete;
};

struct NoDecayNetworks : mapg::MapgNetworks<double> {
  using Critic = CriticWithoutDecay;
  [[nodiscard]] Critic critic(const mapg::CriticShape& shape, const mapg::MapgConfig& config, mapg::Rng& rng) const {
    Critic critic(shape.observation, shape.action, config.critic_hidden);
    critic.initialize(rng, config.output_init_scale);
    return critic;
  }
};

}  // namespace

TEST_CASE("a critic without add_weight_decay refuses critic_l2 when the agent is made", "[baselines][errors]") {
  Env env;
  mapg::Rng rng(12);
  auto config = baselines_config();
  using Agent = mapg::Ddpg<Env, mapg::NoNoise, NoDecayNetworks>;
  CHECK_THROWS_WITH(Agent(env, config, rng),
                    Catch::Contains("MapgConfig.critic_l2") && Catch::Contains("no add_weight_decay") &&
                        Catch::Contains("0.01"));
  config.critic_l2 = 0;
  Agent agent(env, config, rng);
  Vec observation = env.reset(rng);
  run(agent, env, observation, rng, 20);
  CHECK(agent.updates() > 0);
}

TEST_CASE("mapg::train flushes denormal floats while it runs and restores the mode after", "[train]") {
  if (!mapg::FlushDenormals::active()) {
    Env env;
    mapg::Rng rng(13);
    mapg::Ddpg<Env> agent(env, baselines_config(), rng);
    bool inside = false;
    mapg::train(env, agent, {.steps = 400, .warmup_steps = 100}, rng,
                {.on_episode = [&](const mapg::EpisodeRecord&) { inside = mapg::FlushDenormals::active(); }});
    CHECK(inside == (MAPG_HAS_MXCSR == 1));
    CHECK_FALSE(mapg::FlushDenormals::active());
  }
  {
    const mapg::FlushDenormals flush;
    CHECK(mapg::FlushDenormals::active() == (MAPG_HAS_MXCSR == 1));
    volatile float tiny = 1e-39f;  // a denormal
    CHECK((MAPG_HAS_MXCSR == 0 || tiny * 1.0f == 0.0f));
  }
}
