// A3C (agents/a3c.hpp, train/a3c_loop.hpp): hand-computed n-step returns with termination and truncation,
// the worker's bootstrapping and action clipping on a scripted env, the loss gradients against finite
// differences, no lost or torn updates from concurrent workers, the training loop's step accounting,
// determinism on one thread, stop and error paths, evaluation, config validation, and learning Pendulum.
// tests/tsan builds this file alone with ThreadSanitizer.

#include "finite_differences.hpp"
#include "learning_state.hpp"

#include <mapg/agents/a3c.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/a3c_loop.hpp>
#include <mapg/train/evaluate.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

namespace {

// A scripted task: observation [cos(φ + t), sin(φ + t)] with φ drawn at reset, reward t at step t (1-based),
// the end after `length` steps — terminated or truncated as configured. Action box [0, 4]. It counts every
// step in a counter shared by its copies and remembers the actions it received.
template <class S>
struct ScriptEnv {
  using Scalar = S;

  int length = 3;
  bool terminates = true;
  int throw_at_step = 0;  // > 0: step number (over this env's life) at which step() throws
  std::shared_ptr<std::atomic<long long>> total_steps = std::make_shared<std::atomic<long long>>(0);
  std::vector<S> received;
  bool record = false;

  mapg::Vector<S> low_ = mapg::Vector<S>::Constant(1, S(0));
  mapg::Vector<S> high_ = mapg::Vector<S>::Constant(1, S(4));
  int t_ = 0;
  long long lifetime_steps_ = 0;
  double phase_ = 0.0;

  [[nodiscard]] std::string_view name() const { return "script"; }
  [[nodiscard]] mapg::Index observation_size() const { return 2; }
  [[nodiscard]] mapg::Index action_size() const { return 1; }
  [[nodiscard]] const mapg::Vector<S>& action_low() const { return low_; }
  [[nodiscard]] const mapg::Vector<S>& action_high() const { return high_; }

  mapg::Vector<S> observation() const {
    mapg::Vector<S> obs(2);
    obs << static_cast<S>(std::cos(phase_ + t_)), static_cast<S>(std::sin(phase_ + t_));
    return obs;
  }
  mapg::Vector<S> reset(mapg::Rng& rng) {
    t_ = 0;
    phase_ = mapg::uniform(rng, -3.0, 3.0);
    return observation();
  }
  mapg::Step<S> step(const mapg::Vector<S>& action) {
    ++lifetime_steps_;
    if (throw_at_step > 0 && lifetime_steps_ == throw_at_step) mapg::fail("script", "scripted failure");
    if (!(action[0] >= low_[0] && action[0] <= high_[0])) mapg::fail("script", "action out of bounds ", action[0]);
    if (record) received.push_back(action[0]);
    total_steps->fetch_add(1);
    ++t_;
    mapg::Step<S> result;
    result.observation = observation();
    result.reward = static_cast<S>(t_);
    result.terminated = terminates && t_ >= length;
    result.truncated = !terminates && t_ >= length;
    return result;
  }
};
static_assert(mapg::Env<ScriptEnv<float>>);
static_assert(mapg::Env<ScriptEnv<double>>);

template <class S>
mapg::A3cConfig small_config() {
  mapg::A3cConfig config;
  config.threads = 1;
  config.actor_hidden = {5};
  config.critic_hidden = {6};
  config.output_init_scale = 0.3;  // visible outputs, so gradients are not all tiny
  return config;
}

// Makes the worker's critic output the constant c: last layer's weights 0, bias c.
template <class Worker>
void constant_critic(Worker& worker, double c) {
  auto& critic = worker.critic();
  const std::size_t last = critic.layers().size() - 1;
  critic.weights(last).setZero();
  critic.bias(last).setConstant(static_cast<typename Worker::Scalar>(c));
}

const auto always = [] { return true; };
const auto ignore_episode = [](const mapg::A3cEpisode&) {};

// An agent on a 10-step ScriptEnv<double> with rollouts of 10 steps, and a worker that has collected its first.
struct FirstRollout {
  using Agent = mapg::A3c<ScriptEnv<double>>;

  ScriptEnv<double> env;
  mapg::Rng rng;
  Agent agent;
  Agent::Worker worker;

  FirstRollout(mapg::A3cConfig config, std::uint64_t seed)
      : env(ten_steps()), rng(seed), agent(env, (config.n_steps = 10, config), rng),
        worker(agent.make_worker(env, mapg::Rng(seed + 1))) {
    REQUIRE(worker.collect(always, ignore_episode) == 10);
  }

  static ScriptEnv<double> ten_steps() {
    ScriptEnv<double> env;
    env.length = 10;
    return env;
  }
};

template <class V>
std::vector<double> to_std(const V& v) {
  std::vector<double> out;
  for (mapg::Index i = 0; i < v.size(); ++i) out.push_back(static_cast<double>(v[i]));
  return out;
}

}  // namespace

TEST_CASE("n-step returns are hand-computed with termination and truncation", "[a3c]") {
  const std::vector<double> rewards{1.0, 2.0, 3.0};
  mapg::RowVector<double> returns;
  SECTION("terminated: no bootstrap, whatever V(s_T) is") {
    mapg::n_step_returns<double>(rewards, 0.5, 100.0, true, returns);
    CHECK(to_std(returns) == std::vector<double>{2.75, 3.5, 3.0});
  }
  SECTION("truncated or cut: bootstrap from V(s_T)") {
    mapg::n_step_returns<double>(rewards, 0.5, 4.0, false, returns);
    CHECK(to_std(returns) == std::vector<double>{3.25, 4.5, 5.0});
  }
  SECTION("γ = 0 keeps the rewards, γ = 1 sums them") {
    mapg::n_step_returns<double>(rewards, 0.0, 4.0, false, returns);
    CHECK(to_std(returns) == std::vector<double>{1.0, 2.0, 3.0});
    mapg::n_step_returns<double>(rewards, 1.0, 4.0, false, returns);
    CHECK(to_std(returns) == std::vector<double>{10.0, 9.0, 7.0});
  }
}

TEST_CASE("a3c worker bootstraps on truncation and cuts, not on termination", "[a3c]") {
  const bool terminates = GENERATE(true, false);
  const int n_steps = GENERATE(2, 5);
  INFO((terminates ? "terminated" : "truncated") << ", n = " << n_steps);
  ScriptEnv<double> env;
  env.terminates = terminates;
  mapg::A3cConfig config = small_config<double>();
  config.n_steps = n_steps;
  config.gamma = 0.5;
  mapg::Rng rng(1);
  mapg::A3c<ScriptEnv<double>> agent(env, config, rng);
  auto worker = agent.make_worker(env, mapg::Rng(2));
  constant_critic(worker, 4.0);

  int episodes = 0;
  const auto count = [&](const mapg::A3cEpisode& e) {
    ++episodes;
    CHECK(e.length == 3);
    CHECK(e.episode_return == 6.0);
    CHECK(e.terminated == terminates);
    CHECK(e.truncated == !terminates);
  };
  const double tail = terminates ? 0.0 : 4.0;  // γ · V(s_T) contribution is 0.5 · tail at the last step
  if (n_steps == 5) {  // the whole episode in one rollout
    REQUIRE(worker.collect(always, count) == 3);
    CHECK(worker.terminated() == terminates);
    CHECK(to_std(worker.returns()) ==
          std::vector<double>{1 + 0.5 * (2 + 0.5 * (3 + 0.5 * tail)), 2 + 0.5 * (3 + 0.5 * tail), 3 + 0.5 * tail});
    CHECK(episodes == 1);
  } else {  // cut after 2 steps (bootstrap), then the last step
    REQUIRE(worker.collect(always, count) == 2);
    CHECK_FALSE(worker.terminated());
    CHECK(to_std(worker.returns()) == std::vector<double>{1 + 0.5 * (2 + 0.5 * 4.0), 2 + 0.5 * 4.0});
    CHECK(episodes == 0);
    REQUIRE(worker.collect(always, count) == 1);
    CHECK(to_std(worker.returns()) == std::vector<double>{3 + 0.5 * tail});
    CHECK(episodes == 1);
  }
  // The next collect starts a new episode (the env is reset, rewards restart at 1).
  REQUIRE(worker.collect(always, count) >= 1);
  CHECK(worker.returns()[0] >= 1.0);
}

TEST_CASE("a3c clips actions only on the way to the env and keeps the unclipped sample", "[a3c]") {
  ScriptEnv<double> env;
  env.length = 1000;
  env.record = true;
  mapg::A3cConfig config = small_config<double>();
  config.n_steps = 50;
  config.initial_sigma = 3.0;  // most samples fall outside [−1, 1]
  mapg::Rng rng(3);
  mapg::A3c<ScriptEnv<double>> agent(env, config, rng);
  auto worker = agent.make_worker(env, mapg::Rng(4));
  REQUIRE(worker.collect(always, ignore_episode) == 50);
  const auto& received = worker.env().received;
  REQUIRE(received.size() == 50);
  int outside = 0;
  for (mapg::Index t = 0; t < 50; ++t) {
    const double sample = worker.actions()(0, t);
    if (std::abs(sample) > 1.0) ++outside;
    const double expected = 2.0 + 2.0 * std::clamp(sample, -1.0, 1.0);  // box [0, 4]: center 2, half-range 2
    CHECK(received[static_cast<std::size_t>(t)] == Approx(expected).epsilon(1e-12));
  }
  CHECK(outside > 10);
  CHECK(worker.sigma() == Approx(3.0).epsilon(1e-12));
}

TEST_CASE("a3c loss gradients match finite differences", "[a3c]") {
  const bool terminates = GENERATE(true, false);
  ScriptEnv<double> env;
  env.length = 5;
  env.terminates = terminates;
  mapg::A3cConfig config = small_config<double>();
  config.n_steps = 8;
  config.entropy_weight = 0.3;  // large, so the entropy term is visible in σ's gradient
  config.initial_sigma = 0.8;
  mapg::Rng rng(5);
  mapg::A3c<ScriptEnv<double>> agent(env, config, rng);
  auto worker = agent.make_worker(env, mapg::Rng(6));
  REQUIRE(worker.collect(always, ignore_episode) == 5);
  const mapg::A3cStats stats = worker.compute_gradients();
  CHECK(stats.critic_loss == Approx(worker.critic_loss()).epsilon(1e-12));
  CHECK(stats.sigma == Approx(0.8).epsilon(1e-12));

  const auto check = [](auto parameters, auto gradients, auto loss, const char* what) {
    INFO(what);
    check_gradients(parameters, gradients, loss);
  };
  check(worker.actor().parameters(), worker.actor().gradients(), [&] { return worker.actor_loss(); }, "actor");
  check(mapg::VectorMap<double>(worker.sigma_parameter().data(), 1),
        mapg::VectorMap<double>(worker.sigma_gradient().data(), 1), [&] { return worker.actor_loss(); }, "sigma");
  check(worker.critic().parameters(), worker.critic().gradients(), [&] { return worker.critic_loss(); }, "critic");
  CHECK(worker.actor().gradients().norm() > 1e-6);
  CHECK(worker.critic().gradients().norm() > 1e-6);
}

TEST_CASE("a3c clips the gradient norm when asked", "[a3c]") {
  mapg::A3cConfig config = small_config<double>();
  config.max_gradient_norm = 1e-3;
  FirstRollout run(config, 7);
  auto& worker = run.worker;
  worker.compute_gradients();
  const double norm = std::sqrt(worker.actor().gradients().squaredNorm() + worker.critic().gradients().squaredNorm() +
                                worker.sigma_gradient().squaredNorm());
  CHECK(norm == Approx(1e-3).epsilon(1e-9));
}

TEST_CASE("a3c refuses a rollout whose loss or gradient is not finite before it reaches the global parameters",
          "[a3c][errors]") {
  FirstRollout run(small_config<double>(), 9);
  auto& worker = run.worker;
  worker.compute_gradients();
  worker.synchronize();
  REQUIRE(worker.collect(always, ignore_episode) == 10);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto refused = [&](const char* what) {
    check_refused(run.agent, run.rng, [&] {
      worker.compute_gradients();
      worker.synchronize();
    }, Catch::Contains(what));
  };
  SECTION("the critic's loss") {
    worker.critic().parameters().setConstant(nan);
    refused("critic loss is not finite");
  }
  SECTION("the policy's gradient") {
    worker.actor().parameters().setConstant(nan);
    refused("gradient is not finite");
  }
}

TEST_CASE("a3c workers lose no update and see no torn parameters", "[a3c][threads]") {
  // Every worker pushes the same fixed gradient, so the k-th global update gives the same parameters
  // whichever worker applies it: the parameters each worker gets back must be exactly the sequential
  // reference after some update k, and every k from 1 to threads·rounds must occur exactly once.
  constexpr int threads = 4;
  constexpr int rounds = 300;
  ScriptEnv<float> env;
  mapg::A3cConfig config = small_config<float>();
  config.threads = threads;
  config.actor_lr = 1e-2;  // visible moves, so states after different k differ
  config.critic_lr = 1e-2;

  const auto fix_gradients = [](mapg::A3cWorker<ScriptEnv<float>>& worker) {
    auto a = worker.actor().gradients();
    for (mapg::Index i = 0; i < a.size(); ++i) a[i] = static_cast<float>(std::sin(1.0 + static_cast<double>(i)));
    auto c = worker.critic().gradients();
    for (mapg::Index i = 0; i < c.size(); ++i) c[i] = static_cast<float>(std::cos(2.0 + static_cast<double>(i)));
    worker.sigma_gradient()[0] = 0.25f;
  };
  const auto snapshot = [](mapg::A3cWorker<ScriptEnv<float>>& worker) {
    std::vector<float> s;
    for (const float p : worker.actor().parameters()) s.push_back(p);
    for (const float p : worker.critic().parameters()) s.push_back(p);
    s.push_back(worker.sigma_parameter()[0]);
    return s;
  };

  // Sequential reference: the state after each update k = 1 … threads·rounds.
  mapg::Rng reference_rng(9);
  mapg::A3c<ScriptEnv<float>> reference(env, config, reference_rng);
  auto single = reference.make_worker(env, mapg::Rng(0));
  std::vector<std::vector<float>> expected(threads * rounds + 1);
  for (int k = 1; k <= threads * rounds; ++k) {
    fix_gradients(single);
    const long long index = single.synchronize();
    REQUIRE(index == k);
    expected[static_cast<std::size_t>(k)] = snapshot(single);
  }

  mapg::Rng rng(9);
  mapg::A3c<ScriptEnv<float>> agent(env, config, rng);
  std::vector<mapg::A3cWorker<ScriptEnv<float>>> workers;
  for (int w = 0; w < threads; ++w) workers.push_back(agent.make_worker(env, mapg::Rng(static_cast<std::uint64_t>(w))));
  struct Seen {
    long long index;
    std::vector<float> state;
  };
  std::vector<std::vector<Seen>> seen(threads);
  {
    std::vector<std::jthread> pool;
    for (int w = 0; w < threads; ++w) {
      pool.emplace_back([&, w] {
        auto& worker = workers[static_cast<std::size_t>(w)];
        for (int r = 0; r < rounds; ++r) {
          fix_gradients(worker);
          const long long index = worker.synchronize();
          seen[static_cast<std::size_t>(w)].push_back({index, snapshot(worker)});
        }
      });
    }
  }

  std::vector<int> times(threads * rounds + 1, 0);
  int mismatches = 0;
  for (const auto& list : seen) {
    REQUIRE(list.size() == rounds);
    for (const Seen& s : list) {
      REQUIRE(s.index >= 1);
      REQUIRE(s.index <= threads * rounds);
      ++times[static_cast<std::size_t>(s.index)];
      if (s.state != expected[static_cast<std::size_t>(s.index)]) ++mismatches;
    }
  }
  CHECK(mismatches == 0);
  CHECK(std::count(times.begin() + 1, times.end(), 1) == threads * rounds);
  CHECK(agent.updates() == threads * rounds);
  CHECK(agent.actor_optimizer().steps() == threads * rounds);
  std::vector<float> final_state;
  for (const float p : agent.actor().parameters()) final_state.push_back(p);
  for (const float p : agent.critic().parameters()) final_state.push_back(p);
  final_state.push_back(agent.sigma_parameter()[0]);
  CHECK(final_state == expected.back());
}

TEST_CASE("train_a3c takes exactly the step budget across its workers", "[a3c][threads]") {
  const int threads = GENERATE(1, 4);
  INFO("threads " << threads);
  ScriptEnv<float> env;
  env.length = 7;
  const auto counter = env.total_steps;
  mapg::A3cConfig config = small_config<float>();
  config.threads = threads;
  config.n_steps = 3;
  mapg::Rng rng(10);
  mapg::A3c<ScriptEnv<float>> agent(env, config, rng);
  std::vector<mapg::EpisodeRecord> records;
  const mapg::TrainSummary summary = mapg::train_a3c(
      [&] { return env; }, agent, {.steps = 1000}, rng,
      {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); }});

  CHECK(summary.steps == 1000);
  CHECK(counter->load() == 1000);  // no env step without a claim on the budget
  CHECK_FALSE(summary.stopped);
  CHECK(summary.episodes == static_cast<std::int64_t>(records.size()));
  // Each worker leaves at most one unfinished episode (< 7 steps) behind.
  CHECK(7 * summary.episodes <= 1000);
  CHECK(7 * summary.episodes >= 1000 - threads * 6);
  CHECK(summary.updates == agent.updates());
  CHECK(summary.updates >= 3 * summary.episodes);  // 7 steps = rollouts of 3, 3 and 1
  std::int64_t previous_end = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    CHECK(r.episode == static_cast<std::int64_t>(i));
    CHECK(r.length == 7);
    CHECK(r.episode_return == 28.0);
    CHECK(r.terminated);
    CHECK(r.updates == 3);
    CHECK(std::isfinite(r.mean_critic_loss));
    CHECK(r.end_step >= previous_end);
    previous_end = r.end_step;
  }
}

TEST_CASE("train_a3c with one thread reproduces a run from its seed", "[a3c]") {
  const auto run = [](std::uint64_t seed) {
    mapg::Pendulum<float> env;
    mapg::A3cConfig config;
    config.threads = 1;
    mapg::Rng rng(seed);
    mapg::A3c<mapg::Pendulum<float>> agent(env, config, rng);
    std::vector<double> returns;
    mapg::train_a3c([] { return mapg::Pendulum<float>(); }, agent, {.steps = 3000}, rng,
                    {.on_episode = [&](const mapg::EpisodeRecord& r) { returns.push_back(r.episode_return); }});
    std::vector<float> state(agent.actor().parameters().begin(), agent.actor().parameters().end());
    state.push_back(agent.sigma_parameter()[0]);
    return std::pair{returns, state};
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  REQUIRE(a.first.size() == 15);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  CHECK(a.first != c.first);
  CHECK(a.second != c.second);
}

TEST_CASE("train_a3c stops on the stop flag and rethrows a worker's error", "[a3c][threads]") {
  ScriptEnv<float> env;
  env.length = 5;
  mapg::A3cConfig config = small_config<float>();
  config.threads = 3;
  mapg::Rng rng(11);
  mapg::A3c<ScriptEnv<float>> agent(env, config, rng);

  SECTION("stop flag") {
    std::atomic<bool> stop{false};
    const mapg::TrainSummary summary =
        mapg::train_a3c([&] { return env; }, agent, {.steps = 1'000'000}, rng,
                        {.on_episode = [&](const mapg::EpisodeRecord&) { stop.store(true); }, .stop = &stop});
    CHECK(summary.stopped);
    CHECK(summary.steps < 1'000'000);
    CHECK(summary.episodes >= 1);
  }
  SECTION("an env error in one worker ends the run with that error") {
    int made = 0;
    const auto make = [&] {
      ScriptEnv<float> e = env;
      if (made++ == 1) e.throw_at_step = 40;
      return e;
    };
    CHECK_THROWS_WITH(mapg::train_a3c(make, agent, {.steps = 1'000'000}, rng),
                      Catch::Contains("scripted failure"));
  }
  SECTION("a throwing hook ends the run with its error") {
    CHECK_THROWS_WITH(
        mapg::train_a3c([&] { return env; }, agent, {.steps = 1'000'000}, rng,
                        {.on_episode = [](const mapg::EpisodeRecord&) { mapg::fail("hook", "refused"); }}),
        Catch::Contains("refused"));
  }
}

TEST_CASE("a3c acts with its mean action and runs under mapg::evaluate", "[a3c]") {
  mapg::Pendulum<float> env;
  mapg::A3cConfig config;
  config.output_init_scale = 0.5;  // a mean away from 0
  mapg::Rng rng(12);
  mapg::A3c<mapg::Pendulum<float>> agent(env, config, rng);
  CHECK(agent.heads() == 1);
  CHECK(agent.last_head() == 0);
  mapg::UniformHead sampler;
  mapg::Rng act_rng(13);
  const mapg::Vector<float> obs = env.reset(act_rng);
  mapg::Mlp<float>::Workspace workspace;
  const float mean = agent.actor().predict(obs, workspace)(0, 0);
  const mapg::Rng before = act_rng;
  const mapg::Vector<float> action = agent.act(obs, sampler, act_rng);
  CHECK(action[0] == Approx(2.0f * mean));
  CHECK(act_rng == before);  // deterministic: no random numbers drawn
  CHECK(agent.act(obs, sampler, act_rng)[0] == action[0]);

  const mapg::Evaluation evaluation = mapg::evaluate(env, agent, sampler, 3, act_rng);
  CHECK(evaluation.episodes() == 3);
  CHECK(evaluation.lengths == std::vector<int>{200, 200, 200});
}

TEST_CASE("A3cConfig and A3cTrainConfig reject bad values, naming the field", "[a3c]") {
  mapg::Pendulum<float> env;
  mapg::Rng rng(14);
  const auto rejects = [&](mapg::A3cConfig config, const char* field) {
    INFO(field);
    try {
      mapg::A3c<mapg::Pendulum<float>> agent(env, config, rng);
      FAIL("no error");
    } catch (const mapg::Error& e) {
      CHECK(e.where() == field);
    }
  };
  rejects({.threads = 0}, "A3cConfig.threads");
  rejects({.n_steps = 0}, "A3cConfig.n_steps");
  rejects({.actor_hidden = {}}, "A3cConfig.actor_hidden");
  rejects({.critic_hidden = {64, 0}}, "A3cConfig.critic_hidden");
  rejects({.gamma = 1.5}, "A3cConfig.gamma");
  rejects({.actor_lr = 0.0}, "A3cConfig.actor_lr");
  rejects({.critic_lr = std::nan("")}, "A3cConfig.critic_lr");
  rejects({.entropy_weight = -1e-4}, "A3cConfig.entropy_weight");
  rejects({.initial_sigma = 0.01, .sigma_floor = 0.01}, "A3cConfig.initial_sigma");
  rejects({.sigma_floor = 0.0}, "A3cConfig.sigma_floor");
  rejects({.reward_scale = -1.0}, "A3cConfig.reward_scale");
  rejects({.max_gradient_norm = -1.0}, "A3cConfig.max_gradient_norm");
  rejects({.adam = {.beta1 = 1.0}}, "A3cConfig.adam.beta1");

  mapg::A3c<mapg::Pendulum<float>> agent(env, mapg::A3cConfig{.threads = 1}, rng);
  const auto make = [] { return mapg::Pendulum<float>(); };
  CHECK_THROWS_WITH(mapg::train_a3c(make, agent, {.steps = 0}, rng), Catch::Contains("A3cTrainConfig.steps"));
  CHECK_THROWS_WITH(mapg::train_a3c(make, agent, {.steps = 10, .progress = {.redraw_seconds = 0.0}}, rng),
                    Catch::Contains("A3cTrainConfig.progress.redraw_seconds"));
}
