// A3C checkpoints (A3c::checkpoint_fields, train_a3c's stop and resume): every tensor and the mean action
// round-trip; a checkpoint of another agent kind, a corrupt one and a misfitting one are refused and change
// nothing; a one-thread run stopped at an episode end and resumed from its checkpoint in a fresh agent
// matches the uninterrupted run bit for bit, and a run of several threads resumes to its full budget.

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/a3c_loop.hpp>
#include <mapg/train/checkpoint.hpp>

#include <catch2/catch.hpp>

#include "checkpoint_damage.hpp"
#include "learning_state.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>
#include <unistd.h>

namespace {

// Pendulum-v1 (200-step episodes) that sets `stop` at its `stop_at`-th step, to ask for a stop mid-episode.
struct StoppingPendulum {
  using Scalar = float;

  StoppingPendulum() = default;
  StoppingPendulum(std::atomic<bool>* flag, long long at) : stop(flag), stop_at(at) {}

  mapg::Pendulum<float> inner;
  std::atomic<bool>* stop = nullptr;
  long long stop_at = 0;
  long long steps = 0;

  [[nodiscard]] std::string_view name() const { return inner.name(); }
  [[nodiscard]] mapg::Index observation_size() const { return inner.observation_size(); }
  [[nodiscard]] mapg::Index action_size() const { return inner.action_size(); }
  [[nodiscard]] const mapg::Vector<float>& action_low() const { return inner.action_low(); }
  [[nodiscard]] const mapg::Vector<float>& action_high() const { return inner.action_high(); }
  mapg::Vector<float> reset(mapg::Rng& rng) { return inner.reset(rng); }
  mapg::Step<float> step(const mapg::Vector<float>& action) {
    if (stop != nullptr && ++steps == stop_at) stop->store(true);
    return inner.step(action);
  }
};
static_assert(mapg::Env<StoppingPendulum>);

using Agent = mapg::A3c<StoppingPendulum>;

std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("mapg_a3c_checkpoint_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

mapg::A3cConfig small_config(int threads = 1) {
  mapg::A3cConfig config;
  config.threads = threads;
  config.actor_hidden = {16, 16};
  config.critic_hidden = {16, 16};
  config.output_init_scale = 0.3;  // a visible mean action from the start
  return config;
}

mapg::A3cTrainConfig schedule(std::int64_t steps) { return {.steps = steps}; }

const auto plain = [] { return StoppingPendulum(); };

template <class V>
mapg::Vector<float> copy(const V& values) {
  return mapg::Vector<float>(values);
}

// Everything A3c::checkpoint_fields saves, but for the worker streams (compared on their own).
mapg::Vector<float> saved_tensors(Agent& agent) {
  const auto& actor_adam = agent.actor_optimizer();
  const auto& sigma_adam = agent.sigma_optimizer();
  const auto& critic_adam = agent.critic_optimizer();
  std::vector<mapg::Vector<float>> parts{copy(agent.actor().parameters()), copy(agent.critic().parameters()),
                                         agent.sigma_parameter(),          actor_adam.first_moment(),
                                         actor_adam.second_moment(),       sigma_adam.first_moment(),
                                         sigma_adam.second_moment(),       critic_adam.first_moment(),
                                         critic_adam.second_moment()};
  mapg::Index size = 0;
  for (const auto& part : parts) size += part.size();
  mapg::Vector<float> out(size);
  mapg::Index at = 0;
  for (const auto& part : parts) {
    out.segment(at, part.size()) = part;
    at += part.size();
  }
  return out;
}

struct Counters {
  long long updates, actor_steps, sigma_steps, critic_steps;
  bool operator==(const Counters&) const = default;
};
Counters counters(const Agent& agent) {
  return {agent.updates(), agent.actor_optimizer().steps(), agent.sigma_optimizer().steps(),
          agent.critic_optimizer().steps()};
}

// What an episode record says about the learning (not the wall clock).
using Row = std::tuple<std::int64_t, std::int64_t, std::int64_t, double, std::int64_t, double, double>;
Row row(const mapg::EpisodeRecord& r) {
  return {r.episode, r.end_step, r.length, r.episode_return, r.updates, r.mean_critic_loss, r.mean_q};
}

}  // namespace

TEST_CASE("an A3C checkpoint restores every tensor, counter, stream and the mean action", "[a3c][checkpoint]") {
  const auto path = scratch("a3c.ckpt");
  StoppingPendulum env;
  mapg::Rng rng(1);
  Agent agent(env, small_config(), rng);
  mapg::train_a3c(plain, agent, schedule(700), rng);  // 3 episodes and 100 steps of a fourth
  REQUIRE(agent.updates() == 35);                    // rollouts of 20 steps
  REQUIRE(agent.worker_streams().size() == 1);
  mapg::save_checkpoint(path, agent, rng, env.name());

  mapg::Rng other(2);
  Agent restored(env, small_config(), other);
  REQUIRE(saved_tensors(restored) != saved_tensors(agent));
  REQUIRE(restored.worker_streams().empty());
  mapg::Rng rng_b(3);
  CHECK_FALSE(mapg::load_checkpoint(path, restored, rng_b, env.name()));  // no replay

  CHECK(saved_tensors(restored) == saved_tensors(agent));
  CHECK(counters(restored) == counters(agent));
  CHECK(restored.worker_streams() == agent.worker_streams());
  CHECK(rng_b == rng);
  CHECK(restored.sigma() == agent.sigma());
  mapg::UniformHead sampler;
  mapg::Rng obs_rng(4);
  for (int i = 0; i < 5; ++i) {
    const mapg::Vector<float> obs = env.reset(obs_rng);
    const mapg::Vector<float> expected = agent.act(obs, sampler, obs_rng);
    CHECK(restored.act(obs, sampler, obs_rng) == expected);
  }
  // Saved again, the restored agent writes the same bytes: no field is left out of the round trip.
  const auto again = scratch("again.ckpt");
  mapg::save_checkpoint(again, restored, rng_b, env.name());
  CHECK(read_bytes(again) == read_bytes(path));
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("A3C and off-policy checkpoints are refused by each other's agents", "[a3c][checkpoint][errors]") {
  const auto mapg_path = scratch("mapg.ckpt");
  const auto a3c_path = scratch("a3c.ckpt");
  mapg::Pendulum<float> pendulum;
  mapg::Rng rng(5);
  mapg::MapgConfig mapg_config;
  mapg_config.replay_capacity = 500;
  mapg::Mapg<mapg::Pendulum<float>, 4> off_policy(pendulum, mapg_config, rng);
  mapg::save_checkpoint(mapg_path, off_policy, rng, pendulum.name());
  StoppingPendulum env;
  Agent agent(env, small_config(), rng);
  mapg::train_a3c(plain, agent, schedule(100), rng);
  mapg::save_checkpoint(a3c_path, agent, rng, env.name());

  mapg::Rng engine(6);
  Agent target(env, small_config(), engine);
  check_refused(target, engine, [&] { mapg::load_checkpoint(mapg_path, target, engine, env.name()); },
                Catch::Contains("agent = mapg") && Catch::Contains("agent = a3c"));

  mapg::Rng mapg_engine(7);
  check_refused(off_policy, mapg_engine,
                [&] { mapg::load_checkpoint(a3c_path, off_policy, mapg_engine, pendulum.name()); },
                Catch::Contains("agent = a3c") && Catch::Contains("agent = mapg"));
  std::filesystem::remove_all(mapg_path.parent_path());
}

TEST_CASE("bad A3C checkpoints are refused and change nothing", "[a3c][checkpoint][errors]") {
  const auto path = scratch("source.ckpt");
  StoppingPendulum env;
  mapg::Rng rng(8);
  Agent agent(env, small_config(), rng);
  mapg::train_a3c(plain, agent, schedule(300), rng);
  mapg::save_checkpoint(path, agent, rng, env.name());
  const std::string bytes = read_bytes(path);

  // A target that has trained itself, so that it has streams and counters a refused load must keep.
  mapg::Rng other(9);
  Agent target(env, small_config(), other);
  mapg::train_a3c(plain, target, schedule(60), other);
  const CheckpointFile before = learning_state(target, other);
  const auto unchanged = [&] { CHECK(changes_since(before, target, other) == ""); };

  const auto load = [&](const std::filesystem::path& file) { mapg::load_checkpoint(file, target, other, env.name()); };
  check_damaged_copies_refused(path.parent_path(), bytes, bytes.size() / 2, load, unchanged);
  SECTION("other network sizes") {
    mapg::A3cConfig wide = small_config();
    wide.critic_hidden = {32};
    Agent misfit(env, wide, other);
    check_refused(misfit, other, [&] { mapg::load_checkpoint(path, misfit, other, env.name()); },
                  Catch::Contains("field 'critic'"));
  }
  SECTION("a position asked of a checkpoint that has none") {
    mapg::TrainPosition position{.steps = 1};
    check_refused(target, other, [&] { mapg::load_checkpoint(path, target, other, env.name(), &position); },
                  Catch::Contains("train.steps"));
    CHECK(position.steps == 1);
  }
  SECTION("every field reshaped behind a recomputed checksum") {
    const CheckpointFile file(bytes);
    for (const auto& field : file.fields) {
      INFO("field " << field.name);
      CheckpointFile damaged = file;
      damaged.field(field.name).shrink();
      const auto crafted = write_bytes(scratch("crafted.ckpt"), damaged.bytes());
      check_refused(target, other, [&] { load(crafted); }, Catch::Contains("'" + field.name + "'"));
    }
  }
  SECTION("crafted values behind a recomputed checksum") {
    const auto with = [&](const std::string& name, std::size_t index, auto value, const std::string& what) {
      CheckpointFile crafted(bytes);
      crafted.field(name).set(index, value);
      const auto crafted_path = write_bytes(scratch("crafted.ckpt"), crafted.bytes());
      check_refused(target, other, [&] { load(crafted_path); },
                    Catch::Contains("'" + name + "'") && Catch::Contains(what));
    };
    with("updates", 0, std::int64_t{-2}, "-2");
    with("critic.adam.steps", 0, std::int64_t{-2}, "-2");
    with("sigma_parameter", 0, std::numeric_limits<float>::quiet_NaN(), "not finite");
    with("sigma.adam.v", 0, -1.0f, "-1");
    with("updates", 0, (std::int64_t{1} << 62) + 1, "must be at most 4611686018427387904");
    with("actor.adam.steps", 0, (std::int64_t{1} << 62) + 1, "must be at most 4611686018427387904");
    CheckpointFile zero_stream(bytes);
    for (std::size_t i = 0; i < 4; ++i) zero_stream.field("worker_streams").set(i, std::uint64_t{0});
    const auto zero_path = write_bytes(scratch("zero.ckpt"), zero_stream.bytes());
    check_refused(target, other, [&] { load(zero_path); },
                  Catch::Contains("'worker_streams'") && Catch::Contains("column 0 is all zero"));
  }
  SECTION("a field or a header key given twice behind a recomputed checksum") {
    CheckpointFile field(bytes);
    field.fields.push_back(field.field("sigma_parameter"));
    CheckpointFile key(bytes);
    key.header.emplace_back("agent", "a3c");
    for (const auto& [crafted, what] : {std::pair{field, "has the field 'sigma_parameter' twice"},
                                        std::pair{key, "has the header key 'agent' twice"}}) {
      check_refused(target, other,
                    [&] {
                      mapg::CheckpointReader reader(crafted.bytes(), "crafted.ckpt");
                      mapg::load_checkpoint(reader, target, other, env.name());
                    },
                    Catch::Contains(what));
    }
  }
  SECTION("a save with the replay, which A3C does not have") {
    const auto no_file = scratch("replay.ckpt");
    CHECK_THROWS_WITH(mapg::save_checkpoint(no_file, agent, rng, env.name(), {.include_replay = true}),
                      Catch::Contains("no replay"));
    CHECK_FALSE(std::filesystem::exists(no_file));
  }
  SECTION("a resume without the stopped run's streams, or past the budget") {
    Agent fresh(env, small_config(), other);
    CHECK_THROWS_WITH(mapg::train_a3c(plain, fresh, schedule(1000), other, {.resume = {.steps = 300}}),
                      Catch::Contains("kept no worker streams"));
    CHECK_THROWS_WITH(mapg::train_a3c(plain, target, schedule(1000), other, {.resume = {.steps = 2000}}),
                      Catch::Contains("past the budget"));
  }
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("A3C stopped mid-episode, without waiting for its end, applies its last rollout and says so",
          "[a3c][checkpoint]") {
  std::atomic<bool> stop{false};
  StoppingPendulum env;
  mapg::Rng rng(10);
  Agent agent(env, small_config(), rng);
  const auto summary = mapg::train_a3c([&] { return StoppingPendulum(&stop, 450); }, agent,
                                       schedule(1500), rng, {.stop = &stop});
  CHECK(summary.stopped);
  CHECK(summary.steps == 450);
  CHECK(summary.episodes == 2);
  CHECK_FALSE(summary.at_episode_boundary);
  CHECK(summary.updates == 23);  // 2 × 10 rollouts of 20, then 20, 20 and the 10 steps before the stop
  CHECK(agent.updates() == 23);
}

TEST_CASE("A3C with finish_last_episode lets every worker finish its episode past the budget", "[a3c][checkpoint]") {
  StoppingPendulum env;
  mapg::Rng rng(12);
  mapg::A3cConfig config = small_config();
  config.threads = 2;
  Agent agent(env, config, rng);
  std::int64_t episode_steps = 0;
  const auto summary =
      mapg::train_a3c(plain, agent, {.steps = 1500, .finish_last_episode = true}, rng,
                      {.on_episode = [&](const mapg::EpisodeRecord& r) { episode_steps += r.length; }});
  CHECK(summary.at_episode_boundary);
  CHECK_FALSE(summary.stopped);
  CHECK(summary.steps >= 1500);
  CHECK(summary.steps < 1500 + 2 * 200);  // at most one episode more per worker
  CHECK(summary.steps == episode_steps);  // every step belongs to a finished episode
  CHECK(summary.steps % 200 == 0);
}

TEST_CASE("A3C stopped at an episode end and resumed from its checkpoint matches the uninterrupted run",
          "[a3c][checkpoint]") {
  const auto path = scratch("resume.ckpt");
  constexpr std::int64_t total = 1500;  // 7 episodes and 100 steps

  // The uninterrupted run.
  StoppingPendulum env;
  mapg::Rng rng(21);
  Agent whole(env, small_config(), rng);
  std::vector<Row> whole_rows;
  const auto summary = mapg::train_a3c(plain, whole, schedule(total), rng,
                                       {.on_episode = [&](const mapg::EpisodeRecord& r) { whole_rows.push_back(row(r)); }});
  REQUIRE(summary.steps == total);
  REQUIRE(summary.episodes == 7);

  // The same run asked to stop in the middle of episode 3: it finishes that episode, is checkpointed, and a
  // fresh agent built from another seed resumes it.
  std::vector<Row> rows;
  std::atomic<bool> stop{false};
  mapg::Rng rng_a(21);
  Agent first(env, small_config(), rng_a);
  const auto part = mapg::train_a3c([&] { return StoppingPendulum(&stop, 450); }, first,
                                    schedule(total), rng_a,
                                    {.on_episode = [&](const mapg::EpisodeRecord& r) { rows.push_back(row(r)); },
                                     .stop = &stop,
                                     .stop_at_episode_end = true});
  REQUIRE(part.stopped);
  REQUIRE(part.at_episode_boundary);
  REQUIRE(part.steps == 600);
  REQUIRE(part.episodes == 3);
  const mapg::TrainPosition position = part.position();
  mapg::save_checkpoint(path, first, rng_a, env.name(), {.position = &position});

  mapg::Rng other(99), rng_b(0);
  Agent second(env, small_config(), other);
  mapg::TrainPosition restored;
  mapg::load_checkpoint(path, second, rng_b, env.name(), &restored);
  CHECK(restored.steps == 600);
  CHECK(restored.episodes == 3);
  CHECK(restored.updates == 30);
  const auto rest = mapg::train_a3c(plain, second, schedule(total), rng_b,
                                    {.on_episode = [&](const mapg::EpisodeRecord& r) { rows.push_back(row(r)); },
                                     .resume = restored});
  CHECK_FALSE(rest.stopped);
  CHECK(rest.steps == total);
  CHECK(rest.episodes == summary.episodes);
  CHECK(rest.updates == summary.updates);
  CHECK(rest.at_episode_boundary == summary.at_episode_boundary);
  CHECK(rows == whole_rows);
  CHECK(saved_tensors(second) == saved_tensors(whole));
  CHECK(counters(second) == counters(whole));
  CHECK(second.worker_streams() == whole.worker_streams());
  CHECK(rng_b == rng);
  std::filesystem::remove_all(path.parent_path());
}

TEST_CASE("several A3C workers stop at their episode ends and a resumed run completes the budget",
          "[a3c][checkpoint][threads]") {
  const auto path = scratch("threads.ckpt");
  constexpr std::int64_t total = 2000;
  std::atomic<bool> stop{false};
  StoppingPendulum env;
  mapg::Rng rng(30);
  Agent first(env, small_config(2), rng);
  const auto part = mapg::train_a3c(plain, first, schedule(total), rng,
                                    {.on_episode = [&](const mapg::EpisodeRecord&) { stop.store(true); },
                                     .stop = &stop,
                                     .stop_at_episode_end = true});
  REQUIRE(part.stopped);
  REQUIRE(part.at_episode_boundary);
  REQUIRE(part.steps < total);
  CHECK(part.steps % 200 == 0);  // each worker stopped after whole episodes only
  CHECK(part.episodes == part.steps / 200);
  CHECK(part.updates == first.updates());
  const mapg::TrainPosition position = part.position();
  mapg::save_checkpoint(path, first, rng, env.name(), {.position = &position});

  mapg::Rng other(31), rng_b(0);
  Agent second(env, small_config(2), other);
  mapg::TrainPosition restored;
  mapg::load_checkpoint(path, second, rng_b, env.name(), &restored);
  CHECK(second.worker_streams() == first.worker_streams());
  CHECK(second.worker_streams().size() == 2);
  std::vector<std::int64_t> numbers;
  const auto rest = mapg::train_a3c(plain, second, schedule(total), rng_b,
                                    {.on_episode = [&](const mapg::EpisodeRecord& r) { numbers.push_back(r.episode); },
                                     .resume = restored});
  CHECK(rest.steps == total);
  CHECK(rest.updates == second.updates());
  REQUIRE_FALSE(numbers.empty());
  CHECK(numbers.front() == part.episodes);  // numbering goes on
  CHECK(rest.episodes == part.episodes + static_cast<std::int64_t>(numbers.size()));
  std::filesystem::remove_all(path.parent_path());
}
