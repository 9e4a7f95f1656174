// After warm-up an update allocates nothing (DESIGN §4): global operator new is counted around updates.

#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <cstddef>
#include <vector>

namespace {
std::atomic<long> allocations{0};
}  // namespace

// Eigen allocates with std::malloc, and libstdc++'s operator new calls malloc too, so counting the C
// allocator counts both. glibc lets the executable interpose these and forward to its own entry points.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(pointer, size);
}
}

namespace {

template <class Agent>
long allocations_during_updates(Agent& agent, mapg::Rng& rng, int updates) {
  const long before = allocations.load();
  for (int i = 0; i < updates; ++i) agent.update(rng);
  return allocations.load() - before;
}

template <class Agent>
void fill_replay(Agent& agent, mapg::Pendulum<float>& env, mapg::Rng& rng, int steps) {
  auto observation = env.reset(rng);
  for (int t = 0; t < steps; ++t) {
    const auto& action = agent.explore(observation, rng);
    auto step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (step.done()) {
      observation = env.reset(rng);
      agent.begin_episode();
    }
  }
}

}  // namespace

TEST_CASE("updates allocate nothing after the first one", "[agent][allocation]") {
  mapg::Pendulum<float> env;
  mapg::Rng rng(1);
  mapg::MapgConfig config;
  config.replay_capacity = 5000;
  SECTION("MAPG, mean-over-heads target") {
    mapg::Mapg<mapg::Pendulum<float>, 10> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);  // warm-up: buffers take their batch shapes
    CHECK(allocations_during_updates(agent, rng, 100) == 0);
  }
  SECTION("MAPG, sampled-head target") {
    config.target = mapg::CriticTarget::sampled_head;
    mapg::Mapg<mapg::Pendulum<float>, 5> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);
    CHECK(allocations_during_updates(agent, rng, 100) == 0);
  }
  SECTION("DDPG, with acting interleaved") {
    mapg::Ddpg<mapg::Pendulum<float>> agent(env, config, rng);
    fill_replay(agent, env, rng, 500);
    agent.update(rng);
    mapg::Vector<float> observation = env.reset(rng);
    agent.explore(observation, rng);
    const long before = allocations.load();
    for (int i = 0; i < 50; ++i) {
      agent.explore(observation, rng);
      agent.update(rng);
    }
    CHECK(allocations.load() - before == 0);
  }
  SECTION("the counter sees Eigen's and the standard library's heap allocations") {
    long before = allocations.load();
    mapg::Matrix<float> m(64, 64);
    m.setZero();
    CHECK(allocations.load() - before >= 1);
    before = allocations.load();
    std::vector<int> v(100);
    CHECK(allocations.load() - before >= 1);
  }
}
