// The parallel env runner (examples/mujoco/parallel_runner.hpp): N envs on N threads sharing one model.

#include "mujoco/hopper.hpp"
#include "mujoco/parallel_runner.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/samplers/uniform_head.hpp>

#include <catch2/catch.hpp>

#include <thread>

namespace mj = mapg::mujoco;
using Catch::Matchers::Contains;

TEST_CASE("mujoco runner: lockstep steps in parallel equal the same steps done one env at a time",
          "[mujoco][runner]") {
  const auto model = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  mj::ParallelRunner<mj::HopperEnv<double>> runner(3, [&](int) { return mj::HopperEnv<double>(model); });
  REQUIRE(runner.size() == 3);
  std::vector<mj::HopperEnv<double>> serial;
  for (int i = 0; i < 3; ++i) serial.emplace_back(model);

  std::vector<mapg::Rng> rngs{mapg::Rng(1), mapg::Rng(2), mapg::Rng(3)};
  std::vector<mapg::Rng> serial_rngs = rngs;
  const auto first = runner.reset(rngs);
  for (int i = 0; i < 3; ++i) CHECK(first[static_cast<std::size_t>(i)] == serial[i].reset(serial_rngs[i]));
  CHECK(first[0] != first[1]);

  mapg::Rng actions(5);
  for (int t = 0; t < 10; ++t) {
    mapg::Matrix<double> a(3, 3);
    for (auto& x : a.reshaped()) x = mapg::uniform(actions, -1.0, 1.0);
    const auto& steps = runner.step(a);
    for (int i = 0; i < 3; ++i) {
      const auto expected = serial[static_cast<std::size_t>(i)].step(a.col(i));
      REQUIRE(steps[static_cast<std::size_t>(i)].observation == expected.observation);
      REQUIRE(steps[static_cast<std::size_t>(i)].reward == expected.reward);
      if (expected.done()) {
        runner.env(i).reset(rngs[static_cast<std::size_t>(i)]);
        serial[static_cast<std::size_t>(i)].reset(serial_rngs[static_cast<std::size_t>(i)]);
      }
    }
  }
  CHECK(&runner.env(0).model() == &runner.env(2).model());  // one model for all
}

TEST_CASE("mujoco runner: run() uses one thread per env and rethrows a worker's error", "[mujoco][runner]") {
  const auto model = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  mj::ParallelRunner<mj::HopperEnv<>> runner(2, [&](int) { return mj::HopperEnv<>(model); });
  std::vector<std::thread::id> ids(2);
  runner.run([&](int i, mj::HopperEnv<>&) { ids[static_cast<std::size_t>(i)] = std::this_thread::get_id(); });
  CHECK(ids[0] != ids[1]);
  CHECK(ids[0] != std::this_thread::get_id());
  // Env 1 steps before reset: its error reaches the caller, and the runner keeps working.
  CHECK_THROWS_WITH(runner.run([](int i, mj::HopperEnv<>& env) {
                      if (i == 1) env.step(mapg::Vector<float>::Zero(3));
                    }),
                    Contains("before reset"));
  int calls = 0;
  std::mutex m;
  runner.run([&](int, mj::HopperEnv<>&) {
    const std::lock_guard lock(m);
    ++calls;
  });
  CHECK(calls == 2);
  CHECK_THROWS_WITH(runner.step(mapg::Matrix<float>::Zero(3, 1)), Contains("one action column per env"));
}

TEST_CASE("mujoco runner: parallel evaluation does not depend on the number of threads", "[mujoco][runner]") {
  const auto model = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  using Env = mj::HopperEnv<>;
  Env env(model);
  mapg::Rng init(3);
  // A small replay: each worker copies the whole agent, replay included.
  const mapg::Mapg<Env, 3> agent(env, mapg::MapgConfig{.replay_capacity = 1000}, init);
  mapg::UniformHead sampler;
  mj::ParallelRunner<Env> one(1, [&](int) { return Env(model); });
  mj::ParallelRunner<Env> two(2, [&](int) { return Env(model); });
  mapg::Rng rng_one(17);
  mapg::Rng rng_two(17);
  const auto a = mj::evaluate_parallel(one, agent, sampler, 6, rng_one);
  const auto b = mj::evaluate_parallel(two, agent, sampler, 6, rng_two);
  REQUIRE(a.episodes() == 6);
  CHECK(a.returns == b.returns);
  CHECK(a.lengths == b.lengths);
  CHECK(a.returns[0] != a.returns[1]);  // the episodes have their own seeds
}
