// Tests of mapg::ReplayBuffer: ring order and overwrite, stored fields, continuation, uniform sampling over
// the filled slots only, size and value checks, and batch storage reuse.

#include "mapg/replay/replay_buffer.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace {

using mapg::Index;
using mapg::ReplayBuffer;
using mapg::Rng;
using mapg::Vector;
using Catch::Matchers::Contains;

// Transition number t carries t in every field, so any gathered column says which push it came from:
// observation (t, t + 0.5, ...), action −t, head t % 7, reward 10t, next_observation t + 1,
// terminated when t % 3 == 0.
template <class S>
void push_numbered(ReplayBuffer<S>& buffer, int t) {
  Vector<S> obs(buffer.observation_size()), next(buffer.observation_size());
  for (Index i = 0; i < obs.size(); ++i) {
    obs[i] = static_cast<S>(t + 0.5 * static_cast<double>(i));
    next[i] = static_cast<S>(t + 1);
  }
  const Vector<S> action = Vector<S>::Constant(buffer.action_size(), static_cast<S>(-t));
  buffer.push(obs, action, t % 7, static_cast<S>(10 * t), next, t % 3 == 0);
}

template <class S>
int number_of(const typename ReplayBuffer<S>::Batch& batch, Index b) {
  return static_cast<int>(batch.observation(0, b));
}

template <class S>
void check_column(const typename ReplayBuffer<S>::Batch& batch, Index b, int t) {
  INFO("column " << b << ", transition " << t);
  for (Index i = 0; i < batch.observation.rows(); ++i) {
    REQUIRE(batch.observation(i, b) == static_cast<S>(t + 0.5 * static_cast<double>(i)));
    REQUIRE(batch.next_observation(i, b) == static_cast<S>(t + 1));
  }
  REQUIRE((batch.action.col(b).array() == static_cast<S>(-t)).all());
  REQUIRE(batch.reward[b] == static_cast<S>(10 * t));
  REQUIRE(batch.continuation[b] == (t % 3 == 0 ? S(0) : S(1)));
  REQUIRE(batch.head[static_cast<std::size_t>(b)] == t % 7);
}

// How often each transition of push_numbered (numbers 0 to `numbers` − 1) comes up in `rounds` samples of
// `batch_size`; every sampled column must be one of them, intact.
template <class S>
std::vector<int> sample_counts(ReplayBuffer<S>& buffer, int rounds, int batch_size, Rng& rng, int numbers) {
  typename ReplayBuffer<S>::Batch batch;
  std::vector<int> counts(static_cast<std::size_t>(numbers), 0);
  for (int r = 0; r < rounds; ++r) {
    buffer.sample(batch, batch_size, rng);
    REQUIRE(batch.size() == batch_size);
    for (Index b = 0; b < batch_size; ++b) {
      const int t = number_of<S>(batch, b);
      REQUIRE(t >= 0);
      REQUIRE(t < numbers);
      check_column<S>(batch, b, t);
      ++counts[static_cast<std::size_t>(t)];
    }
  }
  return counts;
}

}  // namespace

TEMPLATE_TEST_CASE("ReplayBuffer stores every field and reads them back by age", "[replay]", float, double) {
  ReplayBuffer<TestType> buffer(10, 3, 2);
  CHECK(buffer.capacity() == 10);
  CHECK(buffer.observation_size() == 3);
  CHECK(buffer.action_size() == 2);
  CHECK(buffer.size() == 0);
  CHECK(buffer.empty());
  for (int t = 0; t < 6; ++t) push_numbered(buffer, t);
  CHECK(buffer.size() == 6);
  CHECK_FALSE(buffer.full());

  typename ReplayBuffer<TestType>::Batch batch;
  const std::vector<Index> indices{0, 5, 2, 2, 3};
  buffer.gather(batch, indices);
  CHECK(batch.size() == 5);
  CHECK(batch.observation.rows() == 3);
  CHECK(batch.action.rows() == 2);
  CHECK(batch.next_observation.rows() == 3);
  for (std::size_t b = 0; b < indices.size(); ++b) {
    check_column<TestType>(batch, static_cast<Index>(b), static_cast<int>(indices[b]));
  }
}

TEST_CASE("ReplayBuffer continuation is 1 - terminated, so truncated transitions bootstrap", "[replay]") {
  ReplayBuffer<float> buffer(4, 1, 1);
  const Vector<float> x = Vector<float>::Zero(1);
  buffer.push(x, x, 0, 1.0f, x, true);   // a true end
  buffer.push(x, x, 0, 1.0f, x, false);  // an ordinary step, or one cut by the time limit
  ReplayBuffer<float>::Batch batch;
  const std::vector<Index> indices{0, 1};
  buffer.gather(batch, indices);
  CHECK(batch.continuation[0] == 0.0f);
  CHECK(batch.continuation[1] == 1.0f);
}

TEST_CASE("ReplayBuffer overwrites the oldest transitions when full and keeps age order", "[replay]") {
  const Index capacity = 8;
  const int extra = GENERATE(0, 1, 3, 8, 13);
  CAPTURE(extra);
  ReplayBuffer<double> buffer(capacity, 2, 1);
  const int pushed = static_cast<int>(capacity) + extra;
  for (int t = 0; t < pushed; ++t) push_numbered(buffer, t);
  CHECK(buffer.size() == capacity);
  CHECK(buffer.full());

  std::vector<Index> all(static_cast<std::size_t>(capacity));
  std::iota(all.begin(), all.end(), Index{0});
  ReplayBuffer<double>::Batch batch;
  buffer.gather(batch, all);
  // The first `extra` pushes are gone; age 0 is push number `extra`, the newest is the last push.
  for (Index b = 0; b < capacity; ++b) check_column<double>(batch, b, extra + static_cast<int>(b));
}

TEST_CASE("ReplayBuffer clear forgets everything and restarts the ring", "[replay]") {
  ReplayBuffer<float> buffer(4, 1, 1);
  for (int t = 0; t < 6; ++t) push_numbered(buffer, t);
  buffer.clear();
  CHECK(buffer.size() == 0);
  Rng rng(1);
  ReplayBuffer<float>::Batch batch;
  REQUIRE_THROWS_AS(buffer.sample(batch, 1, rng), mapg::Error);
  push_numbered(buffer, 40);
  push_numbered(buffer, 41);
  const std::vector<Index> indices{0, 1};
  buffer.gather(batch, indices);
  check_column<float>(batch, 0, 40);
  check_column<float>(batch, 1, 41);
}

TEST_CASE("ReplayBuffer samples uniformly from the filled slots only", "[replay]") {
  // 5 of 100 slots filled: every draw must be one of pushes 0..4, each about equally often.
  ReplayBuffer<float> buffer(100, 2, 1);
  for (int t = 0; t < 5; ++t) push_numbered(buffer, t);
  Rng rng(17);
  const int rounds = 400, batch_size = 50;
  const std::vector<int> counts = sample_counts(buffer, rounds, batch_size, rng, 5);
  // χ²(4) with Laurent & Massart's bound at x = 14: a false failure has probability below 1e-6.
  const double expected = rounds * batch_size / 5.0;
  double chi2 = 0;
  for (const int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  CAPTURE(chi2);
  CHECK(chi2 < 4 + 2 * std::sqrt(4 * 14.0) + 28);
}

TEST_CASE("ReplayBuffer sample after wrap-around draws only live transitions", "[replay]") {
  ReplayBuffer<double> buffer(6, 1, 1);
  for (int t = 0; t < 20; ++t) push_numbered(buffer, t);
  Rng rng(23);
  const std::vector<int> seen = sample_counts(buffer, 200, 16, rng, 20);
  for (int t = 0; t < 14; ++t) CHECK(seen[static_cast<std::size_t>(t)] == 0);
  for (int t = 14; t < 20; ++t) CHECK(seen[static_cast<std::size_t>(t)] > 0);
}

TEST_CASE("ReplayBuffer sample is gather at uniform_index draws, and repeatable by seed", "[replay]") {
  ReplayBuffer<double> buffer(16, 2, 2);
  for (int t = 0; t < 23; ++t) push_numbered(buffer, t);
  Rng rng(99), replay_rng(99);
  ReplayBuffer<double>::Batch sampled, gathered;
  buffer.sample(sampled, 32, rng);
  std::vector<Index> indices;
  for (int b = 0; b < 32; ++b) indices.push_back(static_cast<Index>(mapg::uniform_index(replay_rng, 16)));
  buffer.gather(gathered, indices);
  CHECK(sampled.observation == gathered.observation);
  CHECK(sampled.action == gathered.action);
  CHECK(sampled.next_observation == gathered.next_observation);
  CHECK(sampled.reward == gathered.reward);
  CHECK(sampled.continuation == gathered.continuation);
  CHECK(sampled.head == gathered.head);
  CHECK(rng == replay_rng);
}

TEST_CASE("ReplayBuffer reuses the batch storage on repeated sampling", "[replay]") {
  ReplayBuffer<float> buffer(64, 5, 3);
  for (int t = 0; t < 64; ++t) push_numbered(buffer, t);
  Rng rng(5);
  ReplayBuffer<float>::Batch batch;
  buffer.sample(batch, 32, rng);
  const float* obs = batch.observation.data();
  const float* act = batch.action.data();
  const float* next = batch.next_observation.data();
  const float* reward = batch.reward.data();
  const float* continuation = batch.continuation.data();
  const int* head = batch.head.data();
  for (int r = 0; r < 100; ++r) {
    buffer.sample(batch, 32, rng);
    REQUIRE(batch.observation.data() == obs);
    REQUIRE(batch.action.data() == act);
    REQUIRE(batch.next_observation.data() == next);
    REQUIRE(batch.reward.data() == reward);
    REQUIRE(batch.continuation.data() == continuation);
    REQUIRE(batch.head.data() == head);
  }
  // A different batch size resizes.
  buffer.sample(batch, 8, rng);
  CHECK(batch.size() == 8);
  CHECK(batch.observation.cols() == 8);
  CHECK(batch.head.size() == 8);
}

TEST_CASE("ReplayBuffer rejects bad sizes, values, indices and use when empty", "[replay]") {
  REQUIRE_THROWS_WITH(ReplayBuffer<float>(0, 3, 1), Contains("ReplayBuffer.capacity") && Contains("got 0"));
  REQUIRE_THROWS_WITH(ReplayBuffer<float>(10, 0, 1), Contains("ReplayBuffer.observation_size"));
  REQUIRE_THROWS_WITH(ReplayBuffer<float>(10, 3, -1), Contains("ReplayBuffer.action_size") && Contains("-1"));
  // 2^50 transitions, about 42 PB: more than any address space; refused at construction, naming the capacity.
  REQUIRE_THROWS_WITH(ReplayBuffer<float>(Index{1} << 50, 3, 1),
                      Contains("ReplayBuffer.capacity") && Contains("not enough memory for 1125899906842624"));

  ReplayBuffer<float> buffer(10, 3, 2);
  const Vector<float> obs = Vector<float>::Zero(3), act = Vector<float>::Zero(2);
  const Vector<float> short_obs = Vector<float>::Zero(2), long_act = Vector<float>::Zero(3);
  REQUIRE_THROWS_WITH(buffer.push(short_obs, act, 0, 0.0f, obs, false),
                      Contains("observation has size 2, expected 3"));
  REQUIRE_THROWS_WITH(buffer.push(obs, long_act, 0, 0.0f, obs, false), Contains("action has size 3, expected 2"));
  REQUIRE_THROWS_WITH(buffer.push(obs, act, 0, 0.0f, short_obs, false),
                      Contains("next_observation has size 2, expected 3"));

  const float nan = std::numeric_limits<float>::quiet_NaN();
  Vector<float> bad_obs = obs;
  bad_obs[1] = nan;
  Vector<float> bad_act = act;
  bad_act[0] = std::numeric_limits<float>::infinity();
  REQUIRE_THROWS_WITH(buffer.push(bad_obs, act, 0, 0.0f, obs, false), Contains("observation is not finite"));
  REQUIRE_THROWS_WITH(buffer.push(obs, bad_act, 0, 0.0f, obs, false), Contains("action is not finite"));
  REQUIRE_THROWS_WITH(buffer.push(obs, act, 0, 0.0f, bad_obs, false), Contains("next_observation is not finite"));
  REQUIRE_THROWS_WITH(buffer.push(obs, act, 0, nan, obs, false), Contains("reward"));
  REQUIRE_THROWS_WITH(buffer.push(obs, act, -1, 0.0f, obs, false), Contains("head") && Contains("-1"));
  CHECK(buffer.size() == 0);  // nothing rejected was stored

  Rng rng(0);
  ReplayBuffer<float>::Batch batch;
  REQUIRE_THROWS_WITH(buffer.sample(batch, 4, rng), Contains("ReplayBuffer::sample") && Contains("empty"));
  buffer.push(obs, act, 0, 0.0f, obs, false);
  REQUIRE_THROWS_WITH(buffer.sample(batch, 0, rng), Contains("batch_size"));
  const std::vector<Index> outside{0, 1};
  REQUIRE_THROWS_WITH(buffer.gather(batch, outside), Contains("ReplayBuffer::gather") && Contains("index 1"));
  const std::vector<Index> negative{-1};
  REQUIRE_THROWS_WITH(buffer.gather(batch, negative), Contains("index -1"));
}

TEST_CASE("ReplayBuffer accepts Eigen expressions that view contiguous columns", "[replay]") {
  // Agents push columns of their own matrices; Ref<const Vector> takes them without a copy.
  ReplayBuffer<double> buffer(4, 2, 1);
  mapg::Matrix<double> observations(2, 3);
  observations << 1, 2, 3, 4, 5, 6;
  const Vector<double> action = Vector<double>::Constant(1, 0.5);
  buffer.push(observations.col(0), action, 2, 1.5, observations.col(1), false);
  ReplayBuffer<double>::Batch batch;
  const std::vector<Index> first{0};
  buffer.gather(batch, first);
  CHECK(batch.observation.col(0) == observations.col(0));
  CHECK(batch.next_observation.col(0) == observations.col(1));
  CHECK(batch.head[0] == 2);
  CHECK(batch.reward[0] == 1.5);
}

TEST_CASE("ReplayBuffer states its memory: bytes_for is the ring's layout, a Humanoid 1M replay is 3.09 GB",
          "[replay]") {
  // Per transition: s and s' (2 · obs), a (act) and r in the scalar, one byte `terminated`, one int head.
  STATIC_REQUIRE(mapg::ReplayBuffer<float>::bytes_for(1, 3, 1) == (2 * 3 + 1 + 1) * 4 + 1 + sizeof(int));
  STATIC_REQUIRE(mapg::ReplayBuffer<double>::bytes_for(10, 3, 1) == 10 * ((2 * 3 + 1 + 1) * 8 + 1 + sizeof(int)));
  CHECK(mapg::ReplayBuffer<float>::bytes_for(1'000'000, 376, 17) == 3'085'000'000u);
  const mapg::ReplayBuffer<float> small(100, 3, 1);
  CHECK(small.bytes() == mapg::ReplayBuffer<float>::bytes_for(100, 3, 1));
#ifdef __linux__
  // The arrays are not written at construction, so the resident memory only grows as the ring fills.
  const auto resident_kib = [] {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    }
    return -1L;
  };
  const long before = resident_kib();
  REQUIRE(before > 0);
  const mapg::ReplayBuffer<float> humanoid(1'000'000, 376, 17);
  CHECK(humanoid.bytes() == 3'085'000'000u);
  CHECK(resident_kib() - before < 64 * 1024);  // the per-slot flags and heads (5 MB), not 3 GB
#endif
}
