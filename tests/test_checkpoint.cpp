// Checkpoints: a saved and restored agent continues bit-identically; corrupt, truncated and mismatched files
// are refused with a clear message and change nothing.

#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/noise/no_noise.hpp>
#include <mapg/noise/ornstein_uhlenbeck.hpp>
#include <mapg/train/checkpoint.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include "checkpoint_damage.hpp"
#include "learning_state.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <limits>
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

// An agent of type Agent with its own env and engine from `seed`, run for `steps` steps: a target whose every part
// of the learning state (networks, Adam, replay, noise, statistics, engine) is its own.
template <class Agent>
struct Trained {
  Env env;
  mapg::Rng rng;
  Agent agent;
  mapg::Vector<float> observation;

  template <class Config>
  Trained(const Config& config, std::uint64_t seed, int steps)
      : rng(seed), agent(env, config, rng), observation(env.reset(rng)) {
    run(agent, env, observation, rng, steps);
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
  const std::string bytes = read_bytes(path);

  // A target that has trained itself, so that every part of its state is its own.
  mapg::Rng other(4);
  Trained<mapg::Mapg<Env, 4>> target(small_config(), 4, 80);
  const auto load = [&](const std::filesystem::path& file) {
    mapg::load_checkpoint(file, target.agent, target.rng, env.name());
  };
  const CheckpointFile before = learning_state(target.agent, target.rng);
  const auto unchanged = [&] { CHECK(changes_since(before, target.agent, target.rng) == ""); };

  check_damaged_copies_refused(path.parent_path(), bytes, bytes.size() / 3, load, unchanged);
  SECTION("not a checkpoint at all") {
    check_refused(target.agent, target.rng, [&] { load(write_bytes(scratch("text.ckpt"), "hello")); },
                  Catch::Contains("not a mapg checkpoint"));
    check_refused(target.agent, target.rng, [&] { load(scratch("missing.ckpt")); }, Catch::Contains("cannot open"));
    check_refused(target.agent, target.rng, [&] { load(path.parent_path()); },
                  Catch::Contains("cannot read '" + path.parent_path().string() + "': it is a directory"));
  }
  SECTION("another env") {
    check_refused(target.agent, target.rng, [&] { mapg::load_checkpoint(path, target.agent, target.rng, "hopper"); },
                  Catch::Contains("env = pendulum") && Catch::Contains("env = hopper"));
  }
  SECTION("another head count") {
    Trained<mapg::Mapg<Env, 5>> five(small_config(), 5, 80);
    check_refused(five.agent, five.rng, [&] { mapg::load_checkpoint(path, five.agent, five.rng, env.name()); },
                  Catch::Contains("heads = 4") && Catch::Contains("heads = 5"));
  }
  SECTION("another agent kind and another scalar") {
    mapg::Td3Config config{};
    config.actor_critic.replay_capacity = 1000;
    Trained<mapg::Td3<Env, 4>> td3(config, 6, 80);
    check_refused(td3.agent, td3.rng, [&] { mapg::load_checkpoint(path, td3.agent, td3.rng, env.name()); },
                  Catch::Contains("agent = mapg"));
    mapg::Pendulum<double> env_double;
    mapg::Mapg<mapg::Pendulum<double>, 4> double_agent(env_double, small_config(), other);
    check_refused(double_agent, other, [&] { mapg::load_checkpoint(path, double_agent, other, env.name()); },
                  Catch::Contains("scalar = float"));
  }
  SECTION("other network sizes") {
    auto wide = small_config();
    wide.actor_hidden = {32, 32};
    Trained<mapg::Mapg<Env, 4>> narrow(wide, 7, 80);
    check_refused(narrow.agent, narrow.rng, [&] { mapg::load_checkpoint(path, narrow.agent, narrow.rng, env.name()); },
                  Catch::Contains("field 'actor'"));
  }
  SECTION("a save that fails part way leaves the previous file in place, whole") {
    // The save writes `path.tmp` and renames it over `path`; a directory in the temporary's place makes it fail
    // after the checkpoint has been assembled, where a crash or a full disk would.
    auto temporary = path;
    temporary += ".tmp";
    std::filesystem::create_directory(temporary);
    CHECK_THROWS_WITH(mapg::save_checkpoint(path, target.agent, target.rng, env.name()),
                      Catch::Contains("save_checkpoint") && Catch::Contains(temporary.string()));
    CHECK(read_bytes(path) == bytes);
    std::filesystem::remove(temporary);
    CHECK_THROWS(mapg::save_checkpoint(path.parent_path() / "no_such_dir" / "x.ckpt", agent, rng, env.name()));
    CHECK(read_bytes(path) == bytes);
  }
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("a replay larger than the agent's capacity is refused before anything is restored",
          "[checkpoint][errors]") {
  const auto path = scratch("large.ckpt");
  auto large = small_config();
  large.replay_capacity = 5000;
  large.normalize_observations = true;
  Trained<mapg::Mapg<Env, 4>> source(large, 8, 2500);
  mapg::save_checkpoint(path, source.agent, source.rng, source.env.name(), {.include_replay = true});

  auto small = small_config();
  small.normalize_observations = true;
  Trained<mapg::Mapg<Env, 4>> target(small, 9, 300);
  check_refused(target.agent, target.rng,
                [&] { mapg::load_checkpoint(path, target.agent, target.rng, target.env.name()); },
                Catch::Contains("replay") && Catch::Contains("2500") && Catch::Contains("2000"));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("every field of a checkpoint, reshaped behind a recomputed checksum, is refused by name",
          "[checkpoint][errors]") {
  const auto path = scratch("reshaped.ckpt");
  SavedRun saved(path, 10, 150);
  const mapg::TrainPosition position{.steps = 150, .episodes = 0, .updates = 87};
  mapg::save_checkpoint(path, saved.agent, saved.rng, saved.env.name(),
                        {.include_replay = true, .position = &position});
  const CheckpointFile file(read_bytes(path));
  REQUIRE(file.field("replay.reward").cols == 150);
  REQUIRE(file.field("train.steps").rows == 1);

  Trained<mapg::Mapg<Env, 4>> target(small_config(), 11, 80);
  mapg::TrainPosition restored{.steps = 1};
  for (const auto& field : file.fields) {
    INFO("field " << field.name);
    CheckpointFile damaged = file;
    damaged.field(field.name).shrink();
    const auto crafted = write_bytes(scratch("crafted.ckpt"), damaged.bytes());
    check_refused(target.agent, target.rng,
                  [&] { mapg::load_checkpoint(crafted, target.agent, target.rng, target.env.name(), &restored); },
                  Catch::Contains("'" + field.name + "'"));
    CHECK(restored.steps == 1);
  }
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("crafted values behind a recomputed checksum are refused, naming the field", "[checkpoint][errors]") {
  const auto path = scratch("values.ckpt");
  SavedRun saved(path, 12, 150);
  const CheckpointFile file(read_bytes(path));
  Trained<mapg::Mapg<Env, 4>> target(small_config(), 13, 80);
  const auto refused = [&](const CheckpointFile& crafted, const std::string& name, const std::string& what) {
    const auto crafted_path = write_bytes(scratch("crafted.ckpt"), crafted.bytes());
    check_refused(target.agent, target.rng,
                  [&] { mapg::load_checkpoint(crafted_path, target.agent, target.rng, target.env.name()); },
                  Catch::Contains("'" + name + "'") && Catch::Contains(what));
  };
  const auto with = [&](const std::string& name, std::size_t index, auto value, const std::string& what) {
    CheckpointFile crafted = file;
    crafted.field(name).set(index, value);
    refused(crafted, name, what);
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();

  SECTION("a stored action outside the box") { with("replay.action", 7, 1.5f, "1.5"); }
  SECTION("a stored action that is not finite") { with("replay.action", 7, nan, "nan"); }
  SECTION("a stored head outside [0, M)") {
    with("replay.head", 3, std::int64_t{4}, "4");
    with("replay.head", 3, std::int64_t{-1}, "-1");
  }
  SECTION("a stored observation, next observation or reward that is not finite") {
    with("replay.observation", 5, nan, "not finite");
    with("replay.next_observation", 5, std::numeric_limits<float>::infinity(), "not finite");
    with("replay.reward", 5, nan, "not finite");
  }
  SECTION("a continuation other than 0 or 1") { with("replay.continuation", 2, 0.5f, "0.5"); }
  SECTION("a replay size that the arrays do not hold") { with("replay.size", 0, std::int64_t{149}, "149"); }
  SECTION("an engine state of zeros, which xoshiro256++ never leaves") {
    CheckpointFile crafted = file;
    for (int i = 0; i < 4; ++i) crafted.field("rng." + std::to_string(i)).set(0, std::uint64_t{0});
    refused(crafted, "rng.0", "zero");
  }
  SECTION("a last head outside [0, M)") { with("last_head", 0, std::int64_t{4}, "4"); }
  SECTION("negative counts") {
    with("updates", 0, std::int64_t{-1}, "-1");
    with("actor.adam.steps", 0, std::int64_t{-3}, "-3");
    with("critic0.adam.steps", 0, std::int64_t{-3}, "-3");
  }
  SECTION("a negative second moment, a non-finite parameter or noise state") {
    with("critic0.adam.v", 9, -1.0f, "-1");
    with("actor.target", 9, nan, "not finite");
    with("noise.state", 0, std::numeric_limits<double>::quiet_NaN(), "not finite");
  }
  SECTION("observation statistics of no observations") {
    with("observation_statistics.count", 0, 0.0, "0");
    with("observation_statistics.sum_squares", 1, -1.0, "-1");
  }
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("a checkpoint of another noise type is refused, naming both", "[checkpoint][errors]") {
  const auto path = scratch("noise.ckpt");
  SavedRun saved(path, 14, 100);  // Ornstein-Uhlenbeck
  Trained<mapg::Mapg<Env, 4, mapg::NoNoise>> quiet(small_config(), 15, 80);
  check_refused(quiet.agent, quiet.rng, [&] { mapg::load_checkpoint(path, quiet.agent, quiet.rng, saved.env.name()); },
                Catch::Contains("noise = ornstein_uhlenbeck") && Catch::Contains("noise = none"));

  mapg::Td3Config config{};
  config.actor_critic.replay_capacity = 1000;
  Trained<mapg::Td3<Env, 2>> gaussian(config, 16, 80);
  mapg::save_checkpoint(path, gaussian.agent, gaussian.rng, saved.env.name());
  Trained<mapg::Td3<Env, 2, mapg::OrnsteinUhlenbeck>> ou(config, 17, 80);
  check_refused(ou.agent, ou.rng, [&] { mapg::load_checkpoint(path, ou.agent, ou.rng, saved.env.name()); },
                Catch::Contains("noise = gaussian") && Catch::Contains("noise = ornstein_uhlenbeck"));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("a version 2 checkpoint, which records no noise type, is still read", "[checkpoint]") {
  const auto path = scratch("v2.ckpt");
  SavedRun saved(path, 18, 120);
  CheckpointFile file(read_bytes(path));
  REQUIRE(file.version == mapg::checkpoint_version);
  file.version = 2;
  file.erase_header("noise");
  const auto old = write_bytes(scratch("old.ckpt"), file.bytes());

  Trained<mapg::Mapg<Env, 4>> target(small_config(), 19, 80);
  REQUIRE(mapg::load_checkpoint(old, target.agent, target.rng, saved.env.name()));
  CHECK(changes_since(learning_state(saved.agent, saved.rng), target.agent, target.rng) == "");

  file.version = 1;
  const auto older = write_bytes(scratch("older.ckpt"), file.bytes());
  check_refused(target.agent, target.rng,
                [&] { mapg::load_checkpoint(older, target.agent, target.rng, saved.env.name()); },
                Catch::Contains("format version 1"));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("a checkpoint read from its bytes restores what its file does", "[checkpoint]") {
  const auto path = scratch("bytes.ckpt");
  SavedRun saved(path, 21, 120);
  const std::string bytes = mapg::checkpoint_bytes(saved.agent, saved.rng, saved.env.name(), {.include_replay = true});
  CHECK(bytes == read_bytes(path));
  Trained<mapg::Mapg<Env, 4>> target(small_config(), 22, 80);
  mapg::CheckpointReader reader(bytes, "in memory");
  CHECK(reader.source() == "in memory");
  REQUIRE(mapg::load_checkpoint(reader, target.agent, target.rng, saved.env.name()));
  CHECK(changes_since(learning_state(saved.agent, saved.rng), target.agent, target.rng) == "");
  CHECK_THROWS_WITH(mapg::CheckpointReader(bytes.substr(0, 40), "cut short"),
                    Catch::Contains("checkpoint cut short: ") && Catch::Contains("corrupt or truncated"));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("a crafted structure behind a recomputed checksum is refused by the reader and changes nothing",
          "[checkpoint][errors]") {
  const auto path = scratch("structure.ckpt");
  SavedRun saved(path, 23, 100);
  const CheckpointFile file(read_bytes(path));
  Trained<mapg::Mapg<Env, 4>> target(small_config(), 24, 80);
  const auto refused = [&](const CheckpointFile& crafted, const std::string& what) {
    check_refused(target.agent, target.rng,
                  [&] {
                    mapg::CheckpointReader reader(crafted.bytes(), "crafted.ckpt");
                    mapg::load_checkpoint(reader, target.agent, target.rng, target.env.name());
                  },
                  Catch::Contains("checkpoint crafted.ckpt: ") && Catch::Contains(what));
  };
  // The file of an empty replay, whose arrays hold no column and, but for their shape, nothing to check.
  CheckpointFile empty = file;
  empty.field("replay.size").set(0, std::int64_t{0});
  for (const char* name : {"replay.observation", "replay.action", "replay.next_observation", "replay.reward",
                           "replay.continuation", "replay.head"}) {
    auto& f = empty.field(name);
    (f.cols == 1 ? f.rows : f.cols) = 0;
    f.values.clear();
  }
  const std::uint64_t two_to_63 = std::uint64_t{1} << 63;

  SECTION("an empty array of 2^63 rows or columns, which no file could hold") {
    CheckpointFile rows = empty;
    rows.field("replay.observation").rows = two_to_63;  // was resized to a negative row count
    refused(rows, "field 'replay.observation' is 9223372036854775808x0, larger than the whole file");
    CheckpointFile cols = empty;
    cols.field("replay.reward").rows = 0;
    cols.field("replay.reward").cols = std::uint64_t{1} << 62;  // its columns were looped over, one by one
    refused(cols, "field 'replay.reward' is 0x4611686018427387904, larger than the whole file");
  }
  SECTION("a header key or a field given twice") {
    CheckpointFile key = file;
    key.header.emplace_back("env", "pendulum");
    refused(key, "has the header key 'env' twice");
    CheckpointFile field = file;
    field.fields.push_back(field.field("updates"));
    field.fields.back().set(0, std::int64_t{7});
    refused(field, "has the field 'updates' twice");
  }
  SECTION("counts beyond 2^62") {
    for (const char* name : {"updates", "actor.adam.steps", "critic0.adam.steps"}) {
      CheckpointFile crafted = file;
      crafted.field(name).set(0, (std::int64_t{1} << 62) + 1);
      refused(crafted,
              std::string("field '") + name + "' is 4611686018427387905; it must be at most 4611686018427387904");
    }
  }
  SECTION("observation statistics whose mean float cannot hold or whose variance or count is unusable") {
    CheckpointFile mean = file;
    mean.field("observation_statistics.sum").set(1, 1e300);  // over the prior's count of 0.01: 1e302
    refused(mean, "give component 1 a mean of 1e+302");
    CheckpointFile variance = file;
    variance.field("observation_statistics.sum_squares").set(0, 1e307);
    refused(variance, "a variance of inf");
    CheckpointFile count = file;
    count.field("observation_statistics.count").set(0, 1e-5);
    refused(count, "field 'observation_statistics.count' is 1e-05; a count of observations starts at the prior's 0.01");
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
