// Tests of the training loop, the evaluation protocol, the progress display and the run records
// (include/mapg/train/), driven by a scripted env and a fake agent whose every call is recorded.

#include "mapg/agents/mapg.hpp"
#include "mapg/envs/pendulum.hpp"
#include "mapg/samplers/greedy_head.hpp"
#include "mapg/samplers/fixed_head.hpp"
#include "mapg/samplers/uniform_head.hpp"
#include "mapg/train/atomic_file.hpp"
#include "mapg/train/csv.hpp"
#include "mapg/train/evaluate.hpp"
#include "mapg/train/loop.hpp"
#include "mapg/train/off_policy_agent.hpp"
#include "mapg/train/progress.hpp"
#include "mapg/train/records.hpp"
#include "mapg/train/train_config.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// An env whose episodes follow a script: episode e lasts lengths[e % n] steps and then terminates if
// terminates[e % n], else is truncated. The observation is [episode, step]; the reward of step k
// (1-based) with action a is k + 10·a, so both the schedule and the executed action show in the returns.
template <class S>
struct ScriptedEnv {
  using Scalar = S;

  std::vector<int> lengths{5, 3, 4};
  std::vector<bool> terminates{false, true, false};
  int episode = -1;
  int t = 0;
  bool ended = true;
  long steps = 0;
  mapg::Vector<S> low = mapg::Vector<S>::Constant(1, S(-1));
  mapg::Vector<S> high = mapg::Vector<S>::Constant(1, S(1));
  std::vector<double> actions;  // every executed action

  [[nodiscard]] std::string_view name() const { return "scripted"; }
  [[nodiscard]] mapg::Index observation_size() const { return 2; }
  [[nodiscard]] mapg::Index action_size() const { return 1; }
  [[nodiscard]] const mapg::Vector<S>& action_low() const { return low; }
  [[nodiscard]] const mapg::Vector<S>& action_high() const { return high; }

  [[nodiscard]] mapg::Vector<S> observation() const {
    mapg::Vector<S> obs(2);
    obs << S(episode), S(t);
    return obs;
  }

  mapg::Vector<S> reset(mapg::Rng& /*rng*/) {
    ++episode;
    t = 0;
    ended = false;
    return observation();
  }

  mapg::Step<S> step(const Eigen::Ref<const mapg::Vector<S>>& action) {
    if (ended) mapg::fail("scripted", "step after the end of episode ", episode);
    ++t;
    ++steps;
    actions.push_back(static_cast<double>(action[0]));
    const auto e = static_cast<std::size_t>(episode) % lengths.size();
    mapg::Step<S> result;
    result.observation = observation();
    result.reward = S(t) + S(10) * action[0];
    if (t >= lengths[e]) {
      result.terminated = terminates[e];
      result.truncated = !terminates[e];
      ended = true;
    }
    return result;
  }
};

struct FakeStats {
  double critic_loss;
  double mean_q;
};

template <class S>
struct Transition {
  mapg::Vector<S> obs, action, next_obs;
  int head;
  S reward;
  bool terminated;
};

// An agent that records every call. explore() returns a constant action and cycles the head through
// 0..M-1; act() returns 0.1 · (the sampler's head); the n-th update returns loss n and mean Q −n.
template <class S>
class FakeAgent {
public:
  FakeAgent(int heads, mapg::Index batch_size, S action_value = S(0.5))
      : heads_(heads), batch_size_(batch_size), action_(mapg::Vector<S>::Constant(1, action_value)) {}

  [[nodiscard]] int heads() const { return heads_; }
  void begin_episode() { ++begin_episodes; }

  const mapg::Vector<S>& explore(const Eigen::Ref<const mapg::Vector<S>>& /*obs*/, mapg::Rng& /*rng*/) {
    head_ = static_cast<int>(explores % heads_);
    ++explores;
    explore_at_replay.push_back(transitions.size());
    return action_;
  }

  [[nodiscard]] int last_head() const { return head_; }

  template <mapg::Sampler Smp>
  const mapg::Vector<S>& act(const Eigen::Ref<const mapg::Vector<S>>& /*obs*/, Smp& sampler, mapg::Rng& rng) {
    head_ = sampler.select(heads_, {}, rng);
    ++acts;
    eval_action_.setConstant(1, S(0.1) * S(head_));
    return eval_action_;
  }

  void remember(const Eigen::Ref<const mapg::Vector<S>>& obs, const Eigen::Ref<const mapg::Vector<S>>& action,
                int head, S reward, const Eigen::Ref<const mapg::Vector<S>>& next_obs, bool terminated) {
    transitions.push_back({obs, action, next_obs, head, reward, terminated});
  }

  [[nodiscard]] mapg::Index replay_size() const { return static_cast<mapg::Index>(transitions.size()); }

  FakeStats update(mapg::Rng& /*rng*/) {
    ++updates;
    update_at_step.push_back(transitions.size());  // transitions stored = env steps done
    return {static_cast<double>(updates), -static_cast<double>(updates)};
  }

  [[nodiscard]] mapg::Index batch_size() const { return batch_size_; }

  long begin_episodes = 0;
  long explores = 0;
  long acts = 0;
  long updates = 0;
  std::vector<std::size_t> update_at_step;
  std::vector<std::size_t> explore_at_replay;
  std::vector<Transition<S>> transitions;

private:
  int heads_;
  mapg::Index batch_size_;
  int head_ = 0;
  mapg::Vector<S> action_;
  mapg::Vector<S> eval_action_;
};

// Agents that break the concept in one place each.
struct NoLastHead {
  int heads() const { return 1; }
  void begin_episode() {}
  const mapg::Vector<double>& explore(const mapg::Vector<double>&, mapg::Rng&) { return a; }
  void remember(const mapg::Vector<double>&, const mapg::Vector<double>&, int, double, const mapg::Vector<double>&,
                bool) {}
  mapg::Index replay_size() const { return 0; }
  FakeStats update(mapg::Rng&) { return {}; }
  mapg::Index batch_size() const { return 4; }
  mapg::Vector<double> a;
};

struct ExploreByValue : NoLastHead {
  int last_head() const { return 0; }
  mapg::Vector<double> explore(const mapg::Vector<double>&, mapg::Rng&) { return a; }  // would dangle in the loop
};

struct Complete : NoLastHead {
  int last_head() const { return 0; }
};

// The number of updates the documented schedule gives, counted step by step.
long expected_updates(long steps, long warmup, long every, long per_step, long batch) {
  long count = 0;
  for (long t = 1; t <= steps; ++t) {
    if (t > warmup && t % every == 0 && t >= batch) count += per_step;
  }
  return count;
}

std::filesystem::path fresh_directory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mapg-test-train-" + name + "-" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string read_stream(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  int c;
  while ((c = std::fgetc(file)) != EOF) text.push_back(static_cast<char>(c));
  return text;
}

// What `run()` writes to the process's stdout and stderr (file descriptors 1 and 2, so writes that bypass
// std::cout/std::cerr are caught too).
template <class Run>
std::string console_output_of(Run&& run) {
  std::FILE* capture = std::tmpfile();
  REQUIRE(capture != nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved_out = ::dup(1);
  const int saved_err = ::dup(2);
  ::dup2(::fileno(capture), 1);
  ::dup2(::fileno(capture), 2);
  run();
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(saved_out, 1);
  ::dup2(saved_err, 2);
  ::close(saved_out);
  ::close(saved_err);
  const std::string text = read_stream(capture);
  std::fclose(capture);
  return text;
}

}  // namespace

TEST_CASE("the agent concepts accept the fake agent and reject broken ones", "[train]") {
  using E = ScriptedEnv<double>;
  STATIC_REQUIRE(mapg::OffPolicyAgent<FakeAgent<double>, E>);
  STATIC_REQUIRE(mapg::OffPolicyAgent<Complete, E>);
  STATIC_REQUIRE_FALSE(mapg::OffPolicyAgent<NoLastHead, E>);
  STATIC_REQUIRE_FALSE(mapg::OffPolicyAgent<ExploreByValue, E>);
  STATIC_REQUIRE_FALSE(mapg::OffPolicyAgent<FakeAgent<float>, E>);  // scalar mismatch
  STATIC_REQUIRE(mapg::EvaluableAgent<FakeAgent<double>, E, mapg::UniformHead>);
  STATIC_REQUIRE_FALSE(mapg::EvaluableAgent<Complete, E, mapg::UniformHead>);
}

TEST_CASE("updates follow warmup, train_every, updates_per_step and the batch size", "[train]") {
  SECTION("a hand-counted case: updates after steps 8, 12, 16, 20, three each") {
    ScriptedEnv<double> env;
    FakeAgent<double> agent(1, 1);
    mapg::Rng rng(3);
    const auto summary =
        mapg::train(env, agent, {.steps = 20, .warmup_steps = 5, .train_every = 4, .updates_per_step = 3}, rng);
    CHECK(agent.updates == 12);
    CHECK(summary.updates == 12);
    CHECK(agent.update_at_step == std::vector<std::size_t>{8, 8, 8, 12, 12, 12, 16, 16, 16, 20, 20, 20});
  }

  struct Case {
    long steps, warmup, every, per_step, batch;
  };
  const auto c = GENERATE(Case{100, 10, 3, 2, 4}, Case{100, 0, 1, 1, 1}, Case{97, 5, 7, 1, 20}, Case{50, 49, 1, 4, 8},
                          Case{65, 3, 5, 3, 64});  // the last: one update step, 65
  CAPTURE(c.steps, c.warmup, c.every, c.per_step, c.batch);
  ScriptedEnv<double> env;
  FakeAgent<double> agent(3, c.batch);
  mapg::Rng rng(1);
  const auto summary = mapg::train(env, agent,
                                   {.steps = c.steps, .warmup_steps = c.warmup, .train_every = c.every,
                                    .updates_per_step = c.per_step},
                                   rng);
  CHECK(summary.steps == c.steps);
  CHECK(env.steps == c.steps);
  CHECK(agent.updates == expected_updates(c.steps, c.warmup, c.every, c.per_step, c.batch));
  CHECK(summary.updates == agent.updates);
  for (std::size_t step : agent.update_at_step) {
    CHECK(static_cast<long>(step) > c.warmup);
    CHECK(static_cast<long>(step) % c.every == 0);
    CHECK(static_cast<long>(step) >= c.batch);
  }
}

TEST_CASE("remember gets terminated but not truncated, and episodes restart cleanly", "[train]") {
  ScriptedEnv<double> env;  // lengths 5, 3, 4: truncated, terminated, truncated
  FakeAgent<double> agent(4, 2);
  mapg::Rng rng(7);
  std::vector<mapg::EpisodeRecord> records;
  const auto summary = mapg::train(env, agent, {.steps = 30, .warmup_steps = 2}, rng,
                                   {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); }});

  // 30 steps: episodes of 5,3,4,5,3,4,5 (29 steps), then 1 step of an 8th that the budget cuts.
  REQUIRE(agent.transitions.size() == 30);
  REQUIRE(summary.episodes == 7);
  REQUIRE(records.size() == 7);
  int terminated_flags = 0;
  std::size_t i = 0;
  for (int e = 0; i < agent.transitions.size(); ++e) {
    const int length = env.lengths[static_cast<std::size_t>(e) % 3];
    const bool terminates = env.terminates[static_cast<std::size_t>(e) % 3];
    for (int k = 1; k <= length && i < agent.transitions.size(); ++k, ++i) {
      const auto& tr = agent.transitions[i];
      CAPTURE(e, k);
      CHECK(tr.obs[0] == e);      // the episode's own observations: the env was reset in between
      CHECK(tr.obs[1] == k - 1);
      CHECK(tr.next_obs[0] == e);
      CHECK(tr.next_obs[1] == k);
      CHECK(tr.terminated == (terminates && k == length));  // truncation is never passed as terminated
      CHECK(tr.head == static_cast<int>(i % 4));              // the head explore() reported
      terminated_flags += tr.terminated ? 1 : 0;
    }
  }
  CHECK(terminated_flags == 2);
  CHECK(agent.begin_episodes == 8);  // one per episode started, the cut 8th included
  CHECK(agent.explores == 30);
  CHECK(!summary.stopped);
}

TEST_CASE("episode records equal a hand run of the env", "[train]") {
  ScriptedEnv<double> env;
  env.lengths = {6, 2, 9, 4};
  env.terminates = {true, false, false, true};
  FakeAgent<double> agent(2, 3, 0.25);
  mapg::Rng rng(11);
  std::vector<mapg::EpisodeRecord> records;
  const auto summary =
      mapg::train(env, agent, {.steps = 50, .warmup_steps = 4, .train_every = 2, .updates_per_step = 1}, rng,
                  {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); }});

  // The same env stepped by hand with the agent's constant action.
  ScriptedEnv<double> hand;
  hand.lengths = env.lengths;
  hand.terminates = env.terminates;
  mapg::Rng unused(0);
  std::vector<double> returns;
  std::vector<long> lengths, ends;
  std::vector<bool> terminated;
  long total = 0;
  mapg::Vector<double> action = mapg::Vector<double>::Constant(1, 0.25);
  while (true) {
    hand.reset(unused);
    double ret = 0.0;
    long length = 0;
    mapg::Step<double> s;
    do {
      s = hand.step(action);
      ret += s.reward;
      ++length;
      ++total;
    } while (!s.done() && total < 50);
    if (!s.done()) break;
    returns.push_back(ret);
    lengths.push_back(length);
    ends.push_back(total);
    terminated.push_back(s.terminated);
    if (total == 50) break;
  }
  REQUIRE(records.size() == returns.size());
  REQUIRE(summary.episodes == static_cast<long>(returns.size()));
  CHECK(records[0].episode_return == Approx(21.0 + 6 * 2.5));  // Σ k for k = 1..6, plus 10 · 0.25 per step
  double loss_so_far = 0.0;
  long updates_so_far = 0;
  for (std::size_t e = 0; e < records.size(); ++e) {
    CAPTURE(e);
    CHECK(records[e].episode == static_cast<long>(e));
    CHECK(records[e].episode_return == Approx(returns[e]));
    CHECK(records[e].length == lengths[e]);
    CHECK(records[e].end_step == ends[e]);
    CHECK(records[e].terminated == terminated[e]);
    CHECK(records[e].truncated == !terminated[e]);
    CHECK(records[e].seconds >= 0.0);
    CHECK(records[e].elapsed_seconds >= records[e].seconds);
    // Update n returns loss n: the episode's mean loss is the mean of the update numbers in it.
    const long first = updates_so_far + 1;
    const long last = updates_so_far + records[e].updates;
    if (records[e].updates > 0) {
      CHECK(records[e].mean_critic_loss == Approx(0.5 * static_cast<double>(first + last)));
      CHECK(records[e].mean_q == Approx(-0.5 * static_cast<double>(first + last)));
    } else {
      CHECK(std::isnan(records[e].mean_critic_loss));
    }
    updates_so_far = last;
    loss_so_far += records[e].mean_critic_loss;
  }
  CHECK(records[0].updates == 1);  // steps 1..6: only step 6 is past warm-up (4) and even
  CHECK(updates_so_far <= summary.updates);
}

TEST_CASE("uniform warm-up draws actions in the bounds instead of exploring", "[train]") {
  ScriptedEnv<double> env;
  env.low[0] = -0.5;
  env.high[0] = 2.0;
  FakeAgent<double> agent(5, 1, 0.75);
  mapg::Rng rng(5);
  mapg::train(env, agent, {.steps = 400, .warmup_steps = 300, .uniform_warmup = true}, rng);
  REQUIRE(env.actions.size() == 400);
  CHECK(agent.explores == 100);
  double low = 1e9, high = -1e9, sum = 0.0;
  std::vector<int> head_counts(5, 0);
  for (std::size_t i = 0; i < 300; ++i) {
    low = std::min(low, env.actions[i]);
    high = std::max(high, env.actions[i]);
    sum += env.actions[i];
    head_counts[static_cast<std::size_t>(agent.transitions[i].head)] += 1;
  }
  CHECK(low >= -0.5);
  CHECK(high < 2.0);
  CHECK(high - low > 2.0);                  // spread over the box, not one value
  CHECK(sum / 300 == Approx(0.75).margin(0.15));  // mean of U(-0.5, 2) is 0.75; σ/√300 ≈ 0.04
  for (int count : head_counts) CHECK(count > 30);  // every head drawn (expected 60 each)
  for (std::size_t i = 300; i < 400; ++i) CHECK(env.actions[i] == 0.75);
  CHECK(agent.explore_at_replay.front() == 300);  // explore() only after warm-up
}

TEST_CASE("the stop flag ends the run cleanly", "[train]") {
  SECTION("set from the episode callback") {
    ScriptedEnv<double> env;
    FakeAgent<double> agent(1, 1);
    mapg::Rng rng(2);
    std::atomic<bool> stop{false};
    long seen = 0;
    const auto summary = mapg::train(env, agent, {.steps = 1000, .warmup_steps = 0}, rng,
                                     {.on_episode =
                                          [&](const mapg::EpisodeRecord&) {
                                            if (++seen == 2) stop = true;
                                          },
                                      .stop = &stop});
    CHECK(summary.stopped);
    CHECK(summary.episodes == 2);
    CHECK(summary.steps == 8);  // episodes of 5 and 3 steps
    CHECK(env.steps == 8);
    CHECK(agent.updates == 8);
  }
  SECTION("already set: no step at all") {
    ScriptedEnv<double> env;
    FakeAgent<double> agent(1, 1);
    mapg::Rng rng(2);
    std::atomic<bool> stop{true};
    const auto summary = mapg::train(env, agent, {.steps = 1000, .warmup_steps = 0}, rng, {.stop = &stop});
    CHECK(summary.stopped);
    CHECK(summary.steps == 0);
    CHECK(env.steps == 0);
  }
}

namespace {

// 450 steps of the fake agent on the real pendulum (warm-up 100), its episodes collected in `records`.
mapg::TrainSummary pendulum_run(FakeAgent<float>& agent, std::vector<mapg::EpisodeRecord>& records,
                                bool finish_last_episode) {
  mapg::Pendulum<float> env;
  mapg::Rng rng(42);
  return mapg::train(env, agent, {.steps = 450, .warmup_steps = 100, .finish_last_episode = finish_last_episode}, rng,
                     {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); }});
}

}  // namespace

TEST_CASE("finish_last_episode runs the episode the step budget ends in to its end", "[train][checkpoint]") {
  FakeAgent<float> agent(2, 16, 1.0f);
  std::vector<mapg::EpisodeRecord> records;
  const auto summary = pendulum_run(agent, records, true);
  CHECK(summary.steps == 600);  // the third 200-step episode, begun at step 401, ends at 600
  CHECK(summary.episodes == 3);
  CHECK(summary.at_episode_boundary);
  REQUIRE(records.size() == 3);
  CHECK(records[2].end_step == 600);
  CHECK(agent.updates == 500);  // the schedule goes on past the budget
  // Ending at a boundary already, it takes no step more.
  mapg::Pendulum<float> env;
  mapg::Rng rng(43);
  const auto exact = mapg::train(env, agent, {.steps = 800, .warmup_steps = 100, .finish_last_episode = true}, rng,
                                 {.resume = summary.position()});
  CHECK(exact.steps == 800);
  CHECK(exact.at_episode_boundary);
}

TEST_CASE("an exception from the episode callback propagates out of train", "[train]") {
  ScriptedEnv<double> env;
  FakeAgent<double> agent(1, 1);
  mapg::Rng rng(2);
  CHECK_THROWS_WITH(mapg::train(env, agent, {.steps = 100, .warmup_steps = 0}, rng,
                                {.on_episode = [](const mapg::EpisodeRecord&) { mapg::fail("sink", "disk full"); }}),
                    Contains("disk full"));
  CHECK(env.steps == 5);
}

TEST_CASE("TrainConfig validation names the field and the value", "[train]") {
  using mapg::TrainConfig;
  const auto message = [](TrainConfig config) -> std::string {
    try {
      mapg::validate(config);
    } catch (const mapg::Error& e) {
      return e.what();
    }
    return "";
  };
  CHECK(message(TrainConfig{}).empty());
  CHECK_THAT(message({.steps = 0}), Contains("TrainConfig.steps") && Contains("got 0"));
  CHECK_THAT(message({.steps = 100, .warmup_steps = -3}), Contains("TrainConfig.warmup_steps") && Contains("-3"));
  CHECK_THAT(message({.steps = 100, .warmup_steps = 100}), Contains("TrainConfig.warmup_steps") && Contains("100"));
  CHECK_THAT(message({.steps = 100, .warmup_steps = 10, .train_every = 0}),
             Contains("TrainConfig.train_every") && Contains("got 0"));
  CHECK_THAT(message({.steps = 100, .warmup_steps = 10, .updates_per_step = -2}),
             Contains("TrainConfig.updates_per_step") && Contains("-2"));
  TrainConfig bad_interval;  // the intervals are checked with the display off, too
  REQUIRE_FALSE(bad_interval.progress.enabled());
  bad_interval.progress.redraw_seconds = 0.0;
  CHECK_THAT(message(bad_interval), Contains("TrainConfig.progress.redraw_seconds") && Contains("got 0"));
  bad_interval.progress.redraw_seconds = 0.2;
  bad_interval.progress.plain_every_seconds = std::nan("");
  CHECK_THAT(message(bad_interval), Contains("TrainConfig.progress.plain_every_seconds") && Contains("nan"));

  // train() validates before it touches the env or the agent.
  ScriptedEnv<double> env;
  FakeAgent<double> agent(1, 1);
  mapg::Rng rng(1);
  CHECK_THROWS_AS(mapg::train(env, agent, {.steps = 10, .warmup_steps = 0, .train_every = 0}, rng),
                  mapg::Error);
  CHECK(env.episode == -1);
  CHECK(agent.begin_episodes == 0);
}

TEST_CASE("a run under which no update would ever run is refused before it starts", "[train]") {
  ScriptedEnv<double> env;
  mapg::Rng rng(1);
  // Updates come on multiples of train_every after warm-up, once the replay holds a batch (one transition a step).
  SECTION("no batch stored by the end") {
    FakeAgent<double> agent(1, 31);
    CHECK_THROWS_WITH(mapg::train(env, agent, {.steps = 30, .warmup_steps = 2}, rng),
                      "mapg: TrainConfig: no update would ever run: updates run on multiples of train_every = 1 "
                      "after warmup_steps = 2, once the replay holds a batch of 31 (it holds 0 at step 0), and none "
                      "of them comes by steps = 30");
    CHECK(env.episode == -1);
    CHECK(agent.begin_episodes == 0);
    FakeAgent<double> fits(1, 30);
    CHECK(mapg::train(env, fits, {.steps = 30, .warmup_steps = 2}, rng).updates == 1);
  }
  SECTION("no step of the cadence past warm-up") {
    FakeAgent<double> agent(1, 1);
    CHECK_THROWS_WITH(mapg::train(env, agent, {.steps = 30, .warmup_steps = 20, .train_every = 16}, rng),
                      Catch::Contains("no update would ever run"));
    CHECK(agent.begin_episodes == 0);
  }
  SECTION("a resumed run counts the steps left and what its replay holds") {
    FakeAgent<double> agent(1, 20);
    const mapg::TrainConfig config{.steps = 30, .warmup_steps = 0};
    // Resumed at step 15 with an empty replay (one saved without it): 15 steps left store too few for a batch.
    CHECK_THROWS_WITH(mapg::train(env, agent, config, rng, {.resume = {.steps = 15}}),
                      Catch::Contains("(it holds 0 at step 15)"));
    // With the first 15 steps' transitions restored, a batch is there at step 20.
    agent.transitions.resize(15);
    CHECK(mapg::train(env, agent, config, rng, {.resume = {.steps = 15}}).updates == 11);  // steps 20 to 30
  }
  SECTION("a resumed run that has updated may end without another") {
    FakeAgent<double> agent(1, 1);
    const auto summary = mapg::train(env, agent, {.steps = 30, .warmup_steps = 0, .train_every = 100}, rng,
                                     {.resume = {.steps = 20, .updates = 5}});
    CHECK(summary.updates == 5);
    CHECK(summary.steps == 30);
  }
}

TEST_CASE("the loop runs the real pendulum: 200-step truncated episodes, never terminated", "[train]") {
  FakeAgent<float> agent(2, 16, 1.0f);
  std::vector<mapg::EpisodeRecord> records;
  const auto summary = pendulum_run(agent, records, false);
  CHECK(summary.steps == 450);
  REQUIRE(records.size() == 2);
  for (const auto& r : records) {
    CHECK(r.length == 200);
    CHECK(r.truncated);
    CHECK(!r.terminated);
    CHECK(r.episode_return < 0.0);  // Pendulum's reward is a cost, <= 0
  }
  CHECK(records[1].end_step == 400);
  for (const auto& tr : agent.transitions) CHECK(!tr.terminated);
  CHECK(agent.updates == 350);
}

TEST_CASE("evaluation statistics: mean and population standard deviation", "[train]") {
  const auto e = mapg::make_evaluation({1.0, 2.0, 3.0, 4.0}, {10, 10, 20, 20});
  CHECK(e.mean == Approx(2.5));
  CHECK(e.stddev == Approx(std::sqrt(1.25)));  // population σ: divide by n = 4, not 3
  CHECK(e.min == 1.0);
  CHECK(e.max == 4.0);
  CHECK(e.episodes() == 4);
  const auto one = mapg::make_evaluation({-7.0}, {3});
  CHECK(one.stddev == 0.0);
  CHECK(mapg::format_evaluation(one, "uniform") == "-7.0 \u00b1 0.0 (mean \u00b1 3\u03c3 over 1 episode, sampler uniform)");
  CHECK_THROWS_AS(mapg::make_evaluation({}, {}), mapg::Error);
  CHECK_THROWS_WITH(mapg::make_evaluation({1.0, 2.0}, {1}), Contains("2 vs 1"));
}

TEST_CASE("evaluate runs act() with the sampler and no exploration, on a deterministic env", "[train]") {
  ScriptedEnv<double> env;
  env.lengths = {2, 3};
  env.terminates = {true, false};
  FakeAgent<double> agent(4, 1);
  mapg::FixedHead sampler{.head = 2};  // the fake's action is 0.1 · head = 0.2: reward k + 2 at step k
  mapg::Rng rng(9);
  const auto e = mapg::evaluate(env, agent, sampler, 4, rng);
  // Episodes of 2 and 3 steps: (1+2) + 2·2 = 7 and (1+2+3) + 3·2 = 12, alternating.
  REQUIRE(e.returns.size() == 4);
  CHECK(e.returns[0] == Approx(7.0));
  CHECK(e.returns[1] == Approx(12.0));
  CHECK(e.returns[2] == Approx(7.0));
  CHECK(e.returns[3] == Approx(12.0));
  CHECK(e.lengths == std::vector<int>{2, 3, 2, 3});
  CHECK(e.mean == Approx(9.5));
  CHECK(e.stddev == Approx(2.5));
  CHECK(e.min == Approx(7.0));
  CHECK(e.max == Approx(12.0));
  CHECK(agent.acts == 10);
  CHECK(agent.explores == 0);
  CHECK(agent.begin_episodes == 0);
  CHECK(agent.transitions.empty());
  CHECK(mapg::format_evaluation(e, "fixed:2") == "9.5 \u00b1 7.5 (mean \u00b1 3\u03c3 over 4 episodes, sampler fixed:2)");
  CHECK_THROWS_WITH(mapg::evaluate(env, agent, sampler, 0, rng), Contains("episodes must be > 0"));

  mapg::FixedHead missing{.head = 7};  // the sampler's own error comes through
  CHECK_THROWS_WITH(mapg::evaluate(env, agent, missing, 1, rng), Contains("FixedHead.head"));
}

TEST_CASE("CSV: quoting follows RFC 4180 and numbers keep full precision", "[train]") {
  CHECK(mapg::csv_quote("plain text") == "plain text");
  CHECK(mapg::csv_quote("") == "");
  CHECK(mapg::csv_quote("a,b") == "\"a,b\"");
  CHECK(mapg::csv_quote("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(mapg::csv_quote("two\nlines") == "\"two\nlines\"");
  CHECK(mapg::csv_quote("cr\r") == "\"cr\r\"");
  CHECK(mapg::csv_quote(" padded") == "\" padded\"");

  mapg::CsvTable table({"name", "value", "count", "flag"});
  const double third = 1.0 / 3.0;
  const double tiny = 6.02214076e-300;
  table.add_row("x,y", third, 42, true);
  table.add_row(std::string("q\"uote"), tiny, -7L, false);
  table.add_row("f", 0.1f, std::int64_t{1} << 40, false);
  table.add_row("nan", std::nan(""), 0, false);
  CHECK(table.rows() == 4);
  const std::string& text = table.text();
  std::istringstream lines(text);
  std::string header, row1, row2, row3, row4;
  std::getline(lines, header);
  std::getline(lines, row1);
  std::getline(lines, row2);
  std::getline(lines, row3);
  std::getline(lines, row4);
  CHECK(header == "name,value,count,flag\r");
  CHECK(row1.rfind("\"x,y\",", 0) == 0);
  CHECK_THAT(row1, Contains(",42,true"));
  CHECK(row2.rfind("\"q\"\"uote\",", 0) == 0);
  CHECK(row3 == "f,0.1,1099511627776,false\r");  // a float in its own shortest form
  CHECK(row4 == "nan,nan,0,false\r");
  // The numbers read back exactly.
  const auto second_field = [](const std::string& row) {
    const auto end = row.rfind(',', row.rfind(',') - 1);
    const auto begin = row.rfind(',', end - 1) + 1;
    return std::strtod(row.substr(begin, end - begin).c_str(), nullptr);
  };
  CHECK(second_field(row1) == third);
  CHECK(second_field(row2) == tiny);

  CHECK_THROWS_WITH(table.add_row("too", "few"), Contains("4 columns") && Contains("2 fields"));
}

TEST_CASE("CsvWriter flushes each row and the run records round-trip", "[train]") {
  const auto dir = fresh_directory("csv");
  const auto path = dir / "episodes.csv";
  {
    mapg::EpisodeLog log(path);
    mapg::EpisodeRecord r;
    r.episode = 3;
    r.end_step = 800;
    r.length = 200;
    r.episode_return = -1234.5678901234567;
    r.truncated = true;
    r.updates = 0;
    log.write(r);
    // Flushed: readable while the writer is still open.
    const std::string text = read_text(path);
    CHECK(text.rfind("episode,end_step,length,return,terminated,truncated,seconds,elapsed_seconds,updates,"
                     "mean_critic_loss,mean_q,mean_head_std,mean_q_deviation,actor_saturation\r\n",
                     0) == 0);
    CHECK_THAT(text, Contains("3,800,200,-1234.5678901234567,false,true,0,0,0,nan,nan,nan,nan,nan\r\n"));
    log.close();
  }
  const auto e = mapg::make_evaluation({-1.5, 2.25}, {200, 199});
  mapg::save_evaluation_csv(dir / "eval.csv", e);
  CHECK(read_text(dir / "eval.csv") ==
        "episode,return,length,head_std,q_deviation\r\n0,-1.5,200,nan,nan\r\n1,2.25,199,nan,nan\r\n");
  CHECK(!std::filesystem::exists(dir / "eval.csv.tmp"));

  // Measured spread and a task's own column.
  auto measured = e;
  measured.head_std = {0.25, 0.5};
  measured.q_deviation = {0.01, std::numeric_limits<double>::quiet_NaN()};
  mapg::save_evaluation_csv(dir / "eval-extra.csv", measured, {{.name = "distance", .values = {12.5, 7.0}}});
  CHECK(read_text(dir / "eval-extra.csv") == "episode,return,length,head_std,q_deviation,distance\r\n"
                                             "0,-1.5,200,0.25,0.01,12.5\r\n1,2.25,199,0.5,nan,7\r\n");
  CHECK(measured.mean_head_std() == Approx(0.375));
  CHECK(measured.mean_q_deviation() == Approx(0.01));
  CHECK_THROWS_WITH(mapg::save_evaluation_csv(dir / "bad.csv", measured, {{.name = "distance", .values = {1.0}}}),
                    Contains("distance") && Contains("1 values for 2 episodes"));
  CHECK(!std::filesystem::exists(dir / "bad.csv"));

  mapg::CsvWriter writer(dir / "w.csv", {"a", "b"});
  CHECK_THROWS_WITH(writer.write_row(1), Contains("w.csv") && Contains("2 columns"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("file errors name the path", "[train]") {
  const auto dir = fresh_directory("errors");
  const auto missing = dir / "no-such-dir" / "episodes.csv";
  CHECK_THROWS_WITH(mapg::CsvWriter(missing, {"a"}), Contains(missing.string()));
  CHECK_THROWS_WITH(mapg::EpisodeLog(missing), Contains(missing.string()));
  CHECK_THROWS_WITH(mapg::save_evaluation_csv(dir / "no-such-dir" / "eval.csv", mapg::make_evaluation({1.0}, {1})),
                    Contains((dir / "no-such-dir" / "eval.csv").string()));
  CHECK_THROWS_WITH(mapg::write_file_atomically(dir / "no-such-dir" / "x", "data"),
                    Contains("no-such-dir") && Contains("No such file"));

  // Renaming onto a directory fails: the message names the target, the temporary is cleaned up.
  std::filesystem::create_directories(dir / "occupied" / "inner");
  CHECK_THROWS_WITH(mapg::write_file_atomically(dir / "occupied", "data"), Contains((dir / "occupied").string()));
  CHECK(!std::filesystem::exists(dir / "occupied.tmp"));

  // A successful atomic write replaces the old content and leaves no temporary.
  mapg::write_file_atomically(dir / "f.txt", "old");
  mapg::write_file_atomically(dir / "f.txt", "new content");
  CHECK(read_text(dir / "f.txt") == "new content");
  CHECK(!std::filesystem::exists(dir / "f.txt.tmp"));

  // Reading: the whole file, byte for byte (a NUL included); a missing file or a directory named by its path.
  const std::string binary("a\0b\r\n", 5);
  mapg::write_file_atomically(dir / "binary", binary);
  CHECK(mapg::read_file(dir / "binary") == binary);
  CHECK_THROWS_WITH(mapg::read_file(missing, "reader"),
                    StartsWith("mapg: reader: cannot open '" + missing.string() + "': No such file"));
  CHECK_THROWS_WITH(mapg::read_file(dir / "occupied"),
                    Contains("cannot read '" + (dir / "occupied").string() + "': it is a directory, not a file"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the progress display: redrawn line on a terminal, plain lines otherwise, nothing when quiet", "[train]") {
  SECTION("terminal: \\r-redrawn, throttled, ended by a newline") {
    std::FILE* out = std::tmpfile();
    REQUIRE(out != nullptr);
    {
      mapg::Progress progress(100, {.stream = out, .style = mapg::ProgressStyle::terminal, .redraw_seconds = 0.2});
      CHECK(progress.terminal());
      progress.update(1, std::nan(""), 0.0);   // drawn
      progress.update(2, std::nan(""), 0.05);  // too soon
      progress.update(3, std::nan(""), 0.1);   // too soon
      progress.update(50, -123.45, 0.25);      // drawn
      progress.finish(100, -99.0, 0.5);
      progress.finish(100, -99.0, 0.6);  // idempotent
    }
    const std::string text = read_stream(out);
    std::fclose(out);
    CHECK(std::count(text.begin(), text.end(), '\r') == 3);
    CHECK(std::count(text.begin(), text.end(), '\n') == 1);
    CHECK(text.back() == '\n');
    CHECK_THAT(text, Contains("50/100") && Contains(" 50.0%") && Contains("200 steps/s") && Contains("-123.5"));
    CHECK_THAT(text, Contains("ETA 0:00"));
    CHECK_THAT(text, Contains("100/100 [####################] 100.0%"));
    CHECK_THAT(text, Contains("[##########----------]"));
  }
  SECTION("terminal line fits 80 columns for a large run") {
    mapg::Progress progress(2000000, {.stream = stderr, .style = mapg::ProgressStyle::terminal});
    const std::string line = progress.line(1234567, -12345.6, 3600.0, false);
    CHECK(line.size() < 80);
    CHECK_THAT(line, Contains("1234567/2000000 [#######-----]  61.7%"));  // a narrower bar still fits
    CHECK_THAT(line, Contains("ETA 37:12"));  // 765433 steps left at 342.9 steps/s ≈ 2232 s
  }
  SECTION("plain: one line per interval and one at the end") {
    std::FILE* out = std::tmpfile();
    REQUIRE(out != nullptr);
    {
      mapg::Progress progress(1000, {.stream = out, .style = mapg::ProgressStyle::plain, .plain_every_seconds = 10.0});
      CHECK(!progress.terminal());
      for (int s = 0; s <= 25; ++s) progress.update(s * 10, -5.0, static_cast<double>(s));
      progress.finish(1000, -4.0, 30.0);
    }
    const std::string text = read_stream(out);
    std::fclose(out);
    CHECK(std::count(text.begin(), text.end(), '\n') == 3);  // at 10 s, 20 s and the end
    CHECK(std::count(text.begin(), text.end(), '\r') == 0);
    CHECK_THAT(text, Contains("step 100/1000 (10.0%)") && Contains("step 200/1000"));
    CHECK_THAT(text, Contains("step 1000/1000 (100.0%)") && Contains("0:30 total"));
  }
  SECTION("steps/s and the ETA follow the recent rate, the final line the average") {
    std::FILE* out = std::tmpfile();
    REQUIRE(out != nullptr);
    {
      mapg::Progress progress(3000, {.stream = out, .style = mapg::ProgressStyle::plain, .plain_every_seconds = 10.0});
      progress.update(1000, -1.0, 10.0);  // 100 steps/s during warm-up
      progress.update(1100, -1.0, 20.0);  // then 10 steps/s: 1900 steps left take 190 s
      progress.finish(3000, -1.0, 210.0);
    }
    const std::string text = read_stream(out);
    std::fclose(out);
    CHECK_THAT(text, Contains("step 1000/3000 (33.3%), 100 steps/s, ETA 0:20"));
    CHECK_THAT(text, Contains("step 1100/3000 (36.7%), 10 steps/s, ETA 3:10"));
    CHECK_THAT(text, Contains("step 3000/3000 (100.0%), 14 steps/s, 3:30 total"));
  }
  SECTION("automatic on a file is plain; quiet writes nothing") {
    std::FILE* out = std::tmpfile();
    REQUIRE(out != nullptr);
    {
      mapg::Progress automatic(10, {.stream = out});
      CHECK(!automatic.terminal());
      mapg::Progress silent(10, {.quiet = true, .stream = out, .style = mapg::ProgressStyle::terminal});
      CHECK(silent.quiet());
      for (int s = 0; s < 10; ++s) silent.update(s, 0.0, s * 1.0);
      silent.finish(10, 0.0, 10.0);
    }
    CHECK(read_stream(out).empty());
    std::fclose(out);
  }
  SECTION("off by default: a default TrainConfig draws nothing, on stderr or stdout") {
    CHECK_FALSE(mapg::ProgressOptions{}.enabled());
    CHECK(mapg::ProgressOptions{}.stream == nullptr);
    CHECK(mapg::ProgressOptions{.stream = stderr}.enabled());
    CHECK_FALSE(mapg::ProgressOptions{.quiet = true, .stream = stderr}.enabled());
    CHECK(mapg::Progress(10, {}).quiet());
    ScriptedEnv<double> env;
    FakeAgent<double> agent(1, 1);
    mapg::Rng rng(1);
    mapg::TrainSummary summary;
    // Plain lines every 10 s would need a long run; a terminal style draws at once, if anything is drawn.
    const std::string text = console_output_of([&] {
      summary = mapg::train(env, agent, {.steps = 40, .warmup_steps = 0}, rng);
      mapg::train(env, agent, {.steps = 40, .warmup_steps = 0, .progress = {.style = mapg::ProgressStyle::terminal}},
                  rng);
    });
    CHECK(summary.steps == 40);
    CHECK(text.empty());
  }
  SECTION("train draws through the configured stream") {
    std::FILE* out = std::tmpfile();
    REQUIRE(out != nullptr);
    ScriptedEnv<double> env;
    FakeAgent<double> agent(1, 1);
    mapg::Rng rng(1);
    mapg::TrainConfig config{.steps = 40, .warmup_steps = 0};
    config.progress = {.stream = out, .style = mapg::ProgressStyle::plain};
    mapg::train(env, agent, config, rng);
    const std::string text = read_stream(out);
    std::fclose(out);
    CHECK_THAT(text, Contains("step 40/40 (100.0%)"));
  }
}

TEST_CASE("the real agents fit the loop and the evaluation, and a seed reproduces a run", "[train]") {
  using Env = mapg::Pendulum<float>;
  STATIC_REQUIRE(mapg::OffPolicyAgent<mapg::Mapg<Env, 5>, Env>);
  STATIC_REQUIRE(mapg::OffPolicyAgent<mapg::Ddpg<Env>, Env>);
  STATIC_REQUIRE(mapg::EvaluableAgent<mapg::Mapg<Env, 5>, Env, mapg::UniformHead>);
  STATIC_REQUIRE(mapg::EvaluableAgent<mapg::Mapg<Env, 5>, Env, mapg::GreedyHead>);
  STATIC_REQUIRE(mapg::EvaluableAgent<mapg::Ddpg<Env>, Env, mapg::FixedHead>);

  const auto run = [](std::uint64_t seed) {
    Env env;
    mapg::Rng rng(seed);
    mapg::Rng init = rng.split();
    mapg::Mapg<Env, 5> agent(env, mapg::MapgConfig{.batch_size = 32}, init);
    std::vector<double> returns;
    const auto summary =
        mapg::train(env, agent, {.steps = 500, .warmup_steps = 100, .uniform_warmup = true}, rng,
                    {.on_episode = [&](const mapg::EpisodeRecord& r) {
                      returns.push_back(r.episode_return);
                      CHECK(r.updates == (r.episode == 0 ? 100 : 200));  // updates after step 100 only
                      CHECK(std::isfinite(r.mean_critic_loss));
                    }});
    CHECK(summary.updates == 400);
    CHECK(agent.replay_size() == 500);
    Env eval_env;
    mapg::GreedyHead greedy;
    const auto evaluation = mapg::evaluate(eval_env, agent, greedy, 2, rng);
    CHECK(evaluation.lengths == std::vector<int>{200, 200});
    returns.insert(returns.end(), evaluation.returns.begin(), evaluation.returns.end());
    return returns;
  };
  const auto first = run(17);
  REQUIRE(first.size() == 4);  // 2 training episodes, 2 evaluation episodes
  CHECK(run(17) == first);     // bit for bit
  CHECK(run(18) != first);
}

TEST_CASE("evaluate takes its sampler as a temporary, a const or a mutable lvalue, and they agree", "[train]") {
  using Env = mapg::Pendulum<float>;
  Env env;
  mapg::Rng init(3);
  mapg::Mapg<Env, 4> agent(env, mapg::MapgConfig{.batch_size = 8, .replay_capacity = 64}, init);
  const auto returns_with = [&](auto&& sampler) {
    mapg::Rng rng(11);
    return mapg::evaluate(env, agent, std::forward<decltype(sampler)>(sampler), 3, rng).returns;
  };
  const std::vector<double> temporary = returns_with(mapg::UniformHead{});
  mapg::UniformHead mutable_sampler;
  const mapg::UniformHead const_sampler;
  CHECK(temporary.size() == 3);
  CHECK(returns_with(mutable_sampler) == temporary);
  CHECK(returns_with(const_sampler) == temporary);
  // A sampler that needs Q values works as a temporary too; the head it chose is the greedy one.
  mapg::Rng rng(12);
  const auto greedy = mapg::evaluate(env, agent, mapg::GreedyHead{}, 1, rng, {}, [&](const auto& step) {
    const mapg::Vector<double>& q = agent.head_values(step.observation);
    Eigen::Index best = 0;
    q.maxCoeff(&best);
    CHECK(step.head == static_cast<int>(best));
  });
  CHECK(greedy.episodes() == 1);
}

TEST_CASE("truncate_csv_rows keeps the header and the first rows, quoted line breaks included", "[train]") {
  const auto dir = fresh_directory("truncate");
  const auto path = dir / "rows.csv";
  {
    mapg::CsvWriter writer(path, {"n", "text"});
    writer.write_row(0, "plain");
    writer.write_row(1, "two\nlines");
    writer.write_row(2, "last");
  }
  CHECK(mapg::count_csv_rows(path) == 3);
  mapg::truncate_csv_rows(path, 2);
  CHECK(read_text(path) == "n,text\r\n0,plain\r\n1,\"two\nlines\"\r\n");
  CHECK(mapg::count_csv_rows(path) == 2);
  mapg::truncate_csv_rows(path, 2);  // nothing to cut
  CHECK(read_text(path) == "n,text\r\n0,plain\r\n1,\"two\nlines\"\r\n");
  CHECK_THROWS_WITH(mapg::truncate_csv_rows(path, 3), Contains("rows.csv") && Contains("2 complete rows"));
  mapg::truncate_csv_rows(path, 0);
  CHECK(read_text(path) == "n,text\r\n");
  CHECK_THROWS_WITH(mapg::truncate_csv_rows(dir / "missing.csv", 0), Contains("missing.csv"));
  CHECK_THROWS_WITH(mapg::count_csv_rows(dir / "missing.csv"), Contains("missing.csv"));
  std::ofstream(dir / "killed.csv", std::ios::binary) << "n,text\r\n0,plain\r\n1,\"half a ro";
  CHECK(mapg::count_csv_rows(dir / "killed.csv") == 1);  // a row without its line break does not count
}
