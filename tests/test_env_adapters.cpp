// The env adapters: CheckedEnv's refusals (each one, before and after the inner step, and that a refused step
// leaves the env as it was) and TimeLimit's truncation, on a scripted raw env that records every call.

#include "mapg/envs/checked_env.hpp"
#include "mapg/envs/time_limit.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace {

using Catch::Matchers::Contains;
using Vec = mapg::Vector<double>;

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
constexpr double infinity = std::numeric_limits<double>::infinity();

// A raw env with no checks of its own: observation [position, steps], action of size 2, reward 1 per step.
// Its `script` makes the next step misbehave; it counts what it was asked to do.
struct RawEnv {
  using Scalar = double;
  enum class Next { normal, terminate, nan_observation, nan_reward, short_observation, throw_error };

  Vec low = Vec::Constant(2, -1.0), high = Vec::Constant(2, 1.0);
  Next script = Next::normal;
  double position = 0.0;
  int resets = 0;
  int steps = 0;
  bool nan_on_reset = false;

  std::string_view name() const { return "raw"; }
  mapg::Index observation_size() const { return 2; }
  mapg::Index action_size() const { return 2; }
  const Vec& action_low() const { return low; }
  const Vec& action_high() const { return high; }

  Vec reset(mapg::Rng&) {
    ++resets;
    position = 0.0;
    return nan_on_reset ? Vec::Constant(2, not_a_number) : observation();
  }

  mapg::Step<double> step(const Vec& action) {
    if (script == Next::throw_error) throw std::runtime_error("raw: the simulator failed");
    ++steps;
    position += action[0];
    mapg::Step<double> result{observation(), 1.0, script == Next::terminate, false};
    if (script == Next::nan_observation) result.observation[1] = not_a_number;
    if (script == Next::nan_reward) result.reward = infinity;
    if (script == Next::short_observation) result.observation = Vec::Zero(1);
    return result;
  }

  Vec observation() const { return Vec{{position, static_cast<double>(steps)}}; }
};

using Checked = mapg::CheckedEnv<RawEnv>;
using Limited = mapg::TimeLimit<RawEnv>;
using Full = mapg::CheckedEnv<mapg::TimeLimit<RawEnv>>;

static_assert(mapg::Env<Checked> && mapg::Env<Limited> && mapg::Env<Full>);

Vec action(double a, double b) { return Vec{{a, b}}; }

}  // namespace

TEST_CASE("CheckedEnv passes a valid episode through unchanged", "[env][adapters]") {
  Checked env{RawEnv{}};
  mapg::Rng rng(1);
  CHECK(env.name() == "raw");
  CHECK(env.observation_size() == 2);
  CHECK(env.action_size() == 2);
  CHECK(env.action_low() == Vec::Constant(2, -1.0));
  CHECK_FALSE(env.episode_running());
  CHECK(env.reset(rng) == Vec::Zero(2));
  CHECK(env.episode_running());
  const auto result = env.step(action(0.5, 0.0));
  CHECK(result.observation == Vec{{0.5, 1.0}});
  CHECK(result.reward == 1.0);
  CHECK_FALSE(result.done());
  CHECK(env.episode_step() == 1);
  CHECK(env.inner().steps == 1);
}

TEST_CASE("CheckedEnv refuses bad steps before the inner env moves, naming the env and the step",
          "[env][adapters]") {
  Checked env{RawEnv{}};
  mapg::Rng rng(2);
  // Each refusal below leaves the raw env's state and the episode count exactly as they were.
  const auto unchanged = [&](int steps, int resets) {
    CHECK(env.inner().steps == steps);
    CHECK(env.inner().resets == resets);
    CHECK(env.inner().position == 0.5 * steps);
    CHECK(env.episode_step() == steps);
  };

  SECTION("a step before reset") {
    CHECK_THROWS_WITH(env.step(action(0.5, 0.0)), Contains("raw: step 1: step() called before reset()"));
    unchanged(0, 0);
  }
  SECTION("a wrong action size") {
    env.reset(rng);
    env.step(action(0.5, 0.0));
    CHECK_THROWS_WITH(env.step(Vec::Zero(3)), Contains("raw: step 2: action has size 3, expected 2"));
    CHECK_THROWS_WITH(env.step(Vec(0)), Contains("raw: step 2: action has size 0, expected 2"));
    unchanged(1, 1);
    CHECK_NOTHROW(env.step(action(0.5, 0.0)));  // the episode goes on
    CHECK(env.episode_step() == 2);
  }
  SECTION("a NaN or infinite action entry, by index") {
    env.reset(rng);
    CHECK_THROWS_WITH(env.step(action(0.5, not_a_number)),
                      Contains("raw: step 1: action[1] is not finite (nan)"));
    CHECK_THROWS_WITH(env.step(action(-infinity, 0.0)), Contains("raw: step 1: action[0] is not finite (-inf)"));
    unchanged(0, 1);
    CHECK_NOTHROW(env.step(action(0.5, 0.0)));
  }
  SECTION("a step after the episode terminated") {
    env.reset(rng);
    env.inner().script = RawEnv::Next::terminate;
    CHECK(env.step(action(0.5, 0.0)).terminated);
    CHECK_FALSE(env.episode_running());
    CHECK_THROWS_WITH(env.step(action(0.5, 0.0)),
                      Contains("raw: step 2: step() called after the episode ended at step 1; call reset() first"));
    unchanged(1, 1);
    env.inner().script = RawEnv::Next::normal;
    env.reset(rng);  // a new episode starts the count again
    CHECK(env.episode_step() == 0);
    CHECK_NOTHROW(env.step(action(0.5, 0.0)));
  }
}

TEST_CASE("CheckedEnv refuses a non-finite or mis-sized result and ends the episode", "[env][adapters]") {
  Checked env{RawEnv{}};
  mapg::Rng rng(3);
  env.reset(rng);
  env.step(action(0.25, 0.0));

  SECTION("a NaN observation entry") {
    env.inner().script = RawEnv::Next::nan_observation;
    CHECK_THROWS_WITH(env.step(action(0.25, 0.0)),
                      Contains("raw: step 2: observation[1] is not finite (nan)"));
  }
  SECTION("an infinite reward") {
    env.inner().script = RawEnv::Next::nan_reward;
    CHECK_THROWS_WITH(env.step(action(0.25, 0.0)), Contains("raw: step 2: the reward is not finite (inf)"));
  }
  SECTION("an observation of the wrong size") {
    env.inner().script = RawEnv::Next::short_observation;
    CHECK_THROWS_WITH(env.step(action(0.25, 0.0)), Contains("raw: step 2: observation has size 1, expected 2"));
  }
  SECTION("an exception from the inner step passes through") {
    env.inner().script = RawEnv::Next::throw_error;
    CHECK_THROWS_WITH(env.step(action(0.25, 0.0)), "raw: the simulator failed");
  }
  // In every case the episode is over: the inner state is not trusted, only reset goes on.
  CHECK_FALSE(env.episode_running());
  CHECK(env.episode_step() == 1);
  env.inner().script = RawEnv::Next::normal;
  CHECK_THROWS_WITH(env.step(action(0.25, 0.0)),
                    Contains("raw: step 2: step() called after an error ended the episode (at step 2); call reset() "
                             "first"));
  env.reset(rng);
  CHECK(env.step(action(0.25, 0.0)).observation.allFinite());
}

TEST_CASE("CheckedEnv checks the first observation: a reset that fails leaves no episode", "[env][adapters]") {
  Checked env{RawEnv{.nan_on_reset = true}};
  mapg::Rng rng(4);
  CHECK_THROWS_WITH(env.reset(rng), Contains("raw: reset: observation[0] is not finite (nan)"));
  CHECK_THROWS_WITH(env.step(action(0.0, 0.0)), Contains("after an error ended the episode (at reset)"));
  CHECK(env.inner().steps == 0);
  env.inner().nan_on_reset = false;
  env.reset(rng);
  CHECK_NOTHROW(env.step(action(0.0, 0.0)));
}

TEST_CASE("TimeLimit truncates on the step that reaches the limit, and only then", "[env][adapters]") {
  mapg::Rng rng(5);
  SECTION("the truncation flag") {
    Limited env(RawEnv{}, 3);
    CHECK(env.max_episode_steps() == 3);
    env.reset(rng);
    CHECK_FALSE(env.step(action(0.0, 0.0)).truncated);
    CHECK_FALSE(env.step(action(0.0, 0.0)).truncated);
    const auto last = env.step(action(0.0, 0.0));
    CHECK(last.truncated);
    CHECK_FALSE(last.terminated);  // a time limit is never a true end: targets still bootstrap
    CHECK(env.episode_step() == 3);
    env.reset(rng);
    CHECK(env.episode_step() == 0);
    CHECK_FALSE(env.step(action(0.0, 0.0)).truncated);
  }
  SECTION("a termination passes through, and a step at the limit that terminates is both") {
    Limited env(RawEnv{}, 2);
    env.reset(rng);
    env.inner().script = RawEnv::Next::terminate;
    const auto first = env.step(action(0.0, 0.0));
    CHECK(first.terminated);
    CHECK_FALSE(first.truncated);
    const auto second = env.step(action(0.0, 0.0));
    CHECK(second.terminated);
    CHECK(second.truncated);
  }
  SECTION("a step that throws does not count") {
    Limited env(RawEnv{}, 2);
    env.reset(rng);
    env.inner().script = RawEnv::Next::throw_error;
    CHECK_THROWS(env.step(action(0.0, 0.0)));
    CHECK(env.episode_step() == 0);
  }
  SECTION("the limit must be positive") {
    CHECK_THROWS_WITH(Limited(RawEnv{}, 0), Contains("TimeLimit(raw).max_episode_steps") && Contains("got 0"));
  }
}

TEST_CASE("CheckedEnv over TimeLimit refuses the step after the truncation", "[env][adapters]") {
  Full env(std::in_place, RawEnv{}, 2);
  mapg::Rng rng(6);
  env.reset(rng);
  env.step(action(0.0, 0.0));
  CHECK(env.step(action(0.0, 0.0)).truncated);
  CHECK_THROWS_WITH(env.step(action(0.0, 0.0)),
                    Contains("raw: step 3: step() called after the episode ended at step 2"));
  CHECK(env.inner().inner().steps == 2);
  CHECK(env.inner().episode_step() == 2);
}

namespace {

// A move-only raw env that can clone itself (as the MuJoCo envs do).
struct MoveOnlyEnv : RawEnv {
  std::unique_ptr<int> resource = std::make_unique<int>(7);
  MoveOnlyEnv() = default;
  MoveOnlyEnv(MoveOnlyEnv&&) = default;
  MoveOnlyEnv& operator=(MoveOnlyEnv&&) = default;
  MoveOnlyEnv clone() const {
    MoveOnlyEnv copy;
    static_cast<RawEnv&>(copy) = *this;
    copy.resource = std::make_unique<int>(*resource);
    return copy;
  }
};

}  // namespace

TEST_CASE("the adapters clone a move-only env that clones itself, episode status included", "[env][adapters]") {
  mapg::CheckedEnv<mapg::TimeLimit<MoveOnlyEnv>> env(std::in_place, MoveOnlyEnv{}, 3);
  mapg::Rng rng(7);
  env.reset(rng);
  env.step(action(0.5, 0.0));
  env.step(action(0.5, 0.0));
  auto copy = env.clone();
  CHECK(copy.episode_step() == 2);
  CHECK(copy.inner().episode_step() == 2);
  CHECK(copy.inner().inner().position == 1.0);
  CHECK(copy.step(action(0.5, 0.0)).truncated);  // the copy's time limit counts on from 2
  CHECK_THROWS_WITH(copy.step(action(0.5, 0.0)), Contains("ended at step 3"));
  CHECK(env.episode_running());  // the original is untouched
  CHECK(env.inner().inner().position == 1.0);
}
