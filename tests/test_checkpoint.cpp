// Checkpoints: a saved and restored agent continues bit-identically; corrupt, truncated and mismatched files
// are refused with a clear message and change nothing.

#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/checkpoint.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include "checkpoint_damage.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

using Env = mapg::Pendulum<float>;

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_checkpoint_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

mapg::MapgConfig small_config() {
  mapg::MapgConfig config;
  config.replay_capacity = 2000;
  config.batch_size = 32;
  return config;
}

// Runs `steps` env steps with an update per step after 64; the agent, env and engine carry on from where they are.
template <class Agent>
void run(Agent& agent, Env& env, mapg::Vector<float>& observation, mapg::Rng& rng, int steps) {
  for (int t = 0; t < steps; ++t) {
    const auto& action = agent.explore(observation, rng);
    const mapg::Step<float> step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (step.done()) {
      observation = env.reset(rng);
      agent.begin_episode();
    }
    if (agent.replay_size() >= 64) agent.update(rng);
  }
}

// A 4-head agent that has run `steps` steps from `seed` and been saved with its replay to `path`: where the tests of
// a restore (and of a refused one) start, going on from its env, agent, engine and observation.
struct SavedRun {
  Env env;
  mapg::Rng rng;
  mapg::Mapg<Env, 4> agent;
  mapg::Vector<float> observation;

  SavedRun(const std::filesystem::path& path, std::uint64_t seed, int steps)
      : rng(seed), agent(env, small_config(), rng), observation(env.reset(rng)) {
    run(agent, env, observation, rng, steps);
    mapg::save_checkpoint(path, agent, rng, env.name(), {.include_replay = true});
  }
};

template <class Agent>
mapg::Vector<float> all_parameters(Agent& agent) {
  mapg::Vector<float> out(agent.actor().parameter_count() + agent.target_critic().parameter_count());
  out << agent.actor().parameters(), agent.target_critic().parameters();
  return out;
}

}  // namespace

TEST_CASE("a restored agent with its replay continues bit-identically", "[checkpoint]") {
  const auto path = scratch("mapg.ckpt");
  SavedRun saved(path, 1, 200);  // mid-episode: 200 steps of 200 end one exactly, then reset
  auto& [env, rng, agent, observation] = saved;

  // The original goes on...
  mapg::Rng rng_a = rng;
  Env env_a = env;
  mapg::Vector<float> obs_a = observation;
  run(agent, env_a, obs_a, rng_a, 150);

  // ...and an agent built from another seed, restored from the file, goes on the same way.
  mapg::Rng other(99);
  mapg::Mapg<Env, 4> restored(env, small_config(), other);
  mapg::Rng rng_b(12345);
  REQUIRE(mapg::load_checkpoint(path, restored, rng_b, env.name()));
  CHECK(rng_b == rng);
  CHECK(restored.replay_size() == 200);
  CHECK(restored.updates() == 137);
  Env env_b = env;
  mapg::Vector<float> obs_b = observation;
  run(restored, env_b, obs_b, rng_b, 150);
  CHECK(all_parameters(restored) == all_parameters(agent));
  CHECK(restored.noise().state() == agent.noise().state());
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("TD3 and SVG(0) round-trip their state", "[checkpoint]") {
  const auto path = scratch("td3.ckpt");
  Env env;
  mapg::Rng rng(2);
  mapg::Td3Config config{};
  config.actor_critic.replay_capacity = 1000;
  mapg::Td3<Env, 2> td3(env, config, rng);
  mapg::Vector<float> observation = env.reset(rng);
  run(td3, env, observation, rng, 100);
  mapg::save_checkpoint(path, td3, rng, env.name());
  mapg::Rng other(7);
  mapg::Td3<Env, 2> restored(env, config, other);
  CHECK_FALSE(mapg::load_checkpoint(path, restored, other, env.name()));  // saved without the replay
  CHECK(mapg::Vector<float>(restored.critic(1).parameters()) == mapg::Vector<float>(td3.critic(1).parameters()));
  CHECK(mapg::Vector<float>(restored.target_critic(1).parameters()) ==
        mapg::Vector<float>(td3.target_critic(1).parameters()));
  CHECK(restored.updates() == td3.updates());
  CHECK(restored.replay_size() == 0);

  mapg::Svg0Config svg_config{};
  svg_config.actor_critic.replay_capacity = 1000;
  mapg::Svg0<Env> svg(env, svg_config, rng);
  run(svg, env, observation, rng, 80);
  mapg::save_checkpoint(path, svg, rng, env.name());
  mapg::Svg0<Env> svg_restored(env, svg_config, other);
  mapg::load_checkpoint(path, svg_restored, other, env.name());
  CHECK(mapg::Vector<float>(svg_restored.actor().parameters()) == mapg::Vector<float>(svg.actor().parameters()));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("bad checkpoints are refused and leave the agent and engine untouched", "[checkpoint][errors]") {
  const auto path = scratch("source.ckpt");
  SavedRun saved(path, 3, 100);
  auto& [env, rng, agent, observation] = saved;
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  mapg::Rng other(4);
  mapg::Mapg<Env, 4> target(env, small_config(), other);
  const mapg::Vector<float> before = all_parameters(target);
  const mapg::Rng engine_before = other;
  const auto unchanged = [&] {
    CHECK(all_parameters(target) == before);
    CHECK(other == engine_before);
    CHECK(target.replay_size() == 0);
  };

  const auto load = [&](const std::filesystem::path& file) { mapg::load_checkpoint(file, target, other, env.name()); };
  check_damaged_copies_refused(path.parent_path(), bytes, bytes.size() / 3, load, unchanged);
  SECTION("not a checkpoint at all") {
    CHECK_THROWS_WITH(mapg::load_checkpoint(write_bytes(scratch("text.ckpt"), "hello"), target, other, env.name()),
                      Catch::Contains("not a mapg checkpoint"));
    CHECK_THROWS_WITH(mapg::load_checkpoint(scratch("missing.ckpt"), target, other, env.name()),
                      Catch::Contains("cannot open"));
    unchanged();
  }
  SECTION("another env") {
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, target, other, "hopper"),
                      Catch::Contains("env = pendulum") && Catch::Contains("env = hopper"));
    unchanged();
  }
  SECTION("another head count") {
    mapg::Mapg<Env, 5> five(env, small_config(), other);
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, five, other, env.name()),
                      Catch::Contains("heads = 4") && Catch::Contains("heads = 5"));
  }
  SECTION("another agent kind and another scalar") {
    mapg::Td3Config config{};
    config.actor_critic.replay_capacity = 1000;
    mapg::Td3<Env, 4> td3(env, config, other);
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, td3, other, env.name()), Catch::Contains("agent = mapg"));
    mapg::Pendulum<double> env_double;
    mapg::Mapg<mapg::Pendulum<double>, 4> double_agent(env_double, small_config(), other);
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, double_agent, other, env.name()), Catch::Contains("scalar = float"));
  }
  SECTION("other network sizes") {
    auto wide = small_config();
    wide.actor_hidden = {32, 32};
    mapg::Mapg<Env, 4> narrow(env, wide, other);
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, narrow, other, env.name()), Catch::Contains("field 'actor'"));
  }
  SECTION("a failed save leaves the previous file in place") {
    CHECK_THROWS(mapg::save_checkpoint(path.parent_path() / "no_such_dir" / "x.ckpt", agent, rng, env.name()));
    std::ifstream in(path, std::ios::binary);
    const std::string again((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(again == bytes);
  }
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("training stopped at an episode end and resumed from its checkpoint matches the uninterrupted run",
          "[checkpoint][train]") {
  const auto path = scratch("resume.ckpt");
  mapg::MapgConfig config = small_config();
  mapg::TrainConfig schedule{.steps = 1500, .warmup_steps = 100};

  // The uninterrupted run.
  Env env;
  mapg::Rng init(11), rng(12);
  mapg::Mapg<Env, 3> whole(env, config, init);
  std::vector<double> whole_returns;
  const auto summary = mapg::train(env, whole, schedule, rng,
                                   {.on_episode = [&](const mapg::EpisodeRecord& r) { whole_returns.push_back(r.episode_return); }});
  REQUIRE(summary.steps == 1500);

  // The same run asked to stop mid-episode: it finishes the episode, is checkpointed, and a new process
  // (a fresh agent from another seed) resumes it.
  std::vector<double> returns;
  std::atomic<bool> stop{false};
  Env env_a;
  mapg::Rng init_a(11), rng_a(12);
  mapg::Mapg<Env, 3> first(env_a, config, init_a);
  const auto part = mapg::train(env_a, first, schedule, rng_a,
                                {.on_episode =
                                     [&](const mapg::EpisodeRecord& r) {
                                       returns.push_back(r.episode_return);
                                       if (returns.size() == 3) stop = true;  // stop requested after episode 3...
                                     },
                                 .stop = &stop,
                                 .stop_at_episode_end = true});
  REQUIRE(part.stopped);
  REQUIRE(part.at_episode_boundary);
  REQUIRE(part.steps == 600);  // ...which ends at 600 (3 × 200 steps)
  const mapg::TrainPosition position = part.position();
  mapg::save_checkpoint(path, first, rng_a, env_a.name(), {.include_replay = true, .position = &position});

  Env env_b;
  mapg::Rng other(99), rng_b(0);
  mapg::Mapg<Env, 3> second(env_b, config, other);
  mapg::TrainPosition restored;
  mapg::load_checkpoint(path, second, rng_b, env_b.name(), &restored);
  CHECK(restored.steps == 600);
  CHECK(restored.episodes == 3);
  const auto rest = mapg::train(env_b, second, schedule, rng_b,
                                {.on_episode = [&](const mapg::EpisodeRecord& r) { returns.push_back(r.episode_return); },
                                 .resume = restored});
  CHECK(rest.steps == 1500);
  CHECK(rest.episodes == summary.episodes);
  CHECK(rest.updates == summary.updates);
  CHECK(returns == whole_returns);
  CHECK(all_parameters(second) == all_parameters(whole));
  std::filesystem::remove_all(path.parent_path());
}
