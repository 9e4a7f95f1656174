// Tests of mapg::Pendulum: Pendulum-v1's dynamics and reward against values worked out from the
// formulas, the clips, the time limit, the reset distribution, determinism and the errors.

#include "mapg/envs/pendulum.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using mapg::Pendulum;
using mapg::Rng;
using mapg::Vector;
using Catch::Matchers::Contains;

constexpr double pi = std::numbers::pi;

template <class S>
Vector<S> torque(double u) {
  return Vector<S>::Constant(1, static_cast<S>(u));
}

// Pendulum-v1 written out once more, independently of the header, for scripted comparisons.
struct Expected {
  double theta, theta_dot, reward;
};

Expected by_hand(double theta, double theta_dot, double u, double g = 10.0) {
  const double clipped_u = std::fmin(std::fmax(u, -2.0), 2.0);
  double wrapped = std::fmod(theta + pi, 2.0 * pi);
  if (wrapped < 0) wrapped += 2.0 * pi;
  wrapped -= pi;
  const double reward = -(wrapped * wrapped + 0.1 * theta_dot * theta_dot + 0.001 * clipped_u * clipped_u);
  double next_dot = theta_dot + (1.5 * g * std::sin(theta) + 3.0 * clipped_u) * 0.05;
  next_dot = std::fmin(std::fmax(next_dot, -8.0), 8.0);
  return {theta + next_dot * 0.05, next_dot, reward};
}

}  // namespace

TEST_CASE("Pendulum models mapg::Env for float and double", "[env]") {
  STATIC_REQUIRE(mapg::Env<Pendulum<float>>);
  STATIC_REQUIRE(mapg::Env<Pendulum<double>>);
  const Pendulum<float> env;
  CHECK(env.name() == "pendulum");
  CHECK(env.observation_size() == 3);
  CHECK(env.action_size() == 1);
  CHECK(env.action_low()[0] == -2.0f);
  CHECK(env.action_high()[0] == 2.0f);
}

TEST_CASE("Pendulum step from theta = pi/4, theta_dot = 0.5, u = 1.5 matches the formulas", "[env]") {
  // θdot' = 0.5 + (3·10/2·sin(π/4) + 3·1.5)·0.05, θ' = π/4 + θdot'·0.05,
  // reward = −((π/4)² + 0.1·0.5² + 0.001·1.5²).
  const double theta_dot = 0.5 + (15.0 * std::sqrt(0.5) + 4.5) * 0.05;
  const double theta = pi / 4 + theta_dot * 0.05;
  const double reward = -(pi * pi / 16 + 0.025 + 0.00225);

  Rng rng(1);
  // The step in the env's own scalar; its observation and reward within `margin` of the formulas.
  const auto check_step = [&](auto& env, double margin) {
    using S = typename std::remove_reference_t<decltype(env)>::Scalar;
    env.reset(rng);
    env.set_state(pi / 4, 0.5);
    const auto step = env.step(torque<S>(1.5));
    CHECK(step.observation[0] == Approx(std::cos(theta)).margin(margin));
    CHECK(step.observation[1] == Approx(std::sin(theta)).margin(margin));
    CHECK(step.observation[2] == Approx(theta_dot).margin(margin));
    CHECK(step.reward == Approx(reward).margin(margin));
    return step;
  };

  Pendulum<double> env;
  const auto step = check_step(env, 1e-12);
  CHECK(env.state().theta == Approx(theta).margin(1e-12));
  CHECK_FALSE(step.terminated);
  CHECK_FALSE(step.truncated);

  Pendulum<float> single;
  check_step(single, 1e-6);
}

TEST_CASE("Pendulum follows a scripted sequence of torques", "[env]") {
  const std::vector<double> actions{1.5, -0.7, 2.0, -2.0, 0.0, 0.3, -1.9, 1.1};
  Rng rng(3);
  Pendulum<double> env;
  env.reset(rng);
  double theta = 2.5, theta_dot = -0.8;
  env.set_state(theta, theta_dot);
  for (const double u : actions) {
    const Expected e = by_hand(theta, theta_dot, u);
    const auto step = env.step(torque<double>(u));
    CHECK(step.reward == Approx(e.reward).margin(1e-12));
    CHECK(step.observation[0] == Approx(std::cos(e.theta)).margin(1e-12));
    CHECK(step.observation[1] == Approx(std::sin(e.theta)).margin(1e-12));
    CHECK(step.observation[2] == Approx(e.theta_dot).margin(1e-12));
    theta = e.theta;
    theta_dot = e.theta_dot;
  }
  CHECK(env.episode_step() == static_cast<int>(actions.size()));
}

TEST_CASE("Pendulum reward wraps the angle into -pi..pi", "[env]") {
  Rng rng(4);
  Pendulum<double> env;
  SECTION("theta = 7.5 pi is -pi/2 from upright") {
    env.reset(rng);
    env.set_state(7.5 * pi, 0.0);
    CHECK(env.step(torque<double>(0.0)).reward == Approx(-(pi * pi / 4)).margin(1e-9));
  }
  SECTION("theta = -5 pi/4 is 3 pi/4 from upright") {
    env.reset(rng);
    env.set_state(-1.25 * pi, 0.0);
    CHECK(env.step(torque<double>(0.0)).reward == Approx(-(9 * pi * pi / 16)).margin(1e-9));
  }
  SECTION("upright and at rest costs nothing and stays put without torque") {
    env.reset(rng);
    env.set_state(0.0, 0.0);
    const auto step = env.step(torque<double>(0.0));
    CHECK(step.reward == 0.0);
    CHECK(step.observation[0] == 1.0);
    CHECK(step.observation[2] == 0.0);
  }
}

TEST_CASE("Pendulum clips the angular velocity at 8 before it moves the angle", "[env]") {
  Rng rng(5);
  Pendulum<double> env;
  env.reset(rng);
  // Unclipped: 7.9 + (15·1 + 3·2)·0.05 = 8.95.
  env.set_state(pi / 2, 7.9);
  auto step = env.step(torque<double>(2.0));
  CHECK(step.observation[2] == 8.0);
  // v1 order: θ' = θ + 8·dt, not θ + 8.95·dt (which v0 used).
  CHECK(env.state().theta == Approx(pi / 2 + 8.0 * 0.05).margin(1e-12));

  env.set_state(-pi / 2, -7.9);
  step = env.step(torque<double>(-2.0));
  CHECK(step.observation[2] == -8.0);
  CHECK(env.state().theta == Approx(-pi / 2 - 8.0 * 0.05).margin(1e-12));
}

TEST_CASE("Pendulum clips the torque to +-2, in the dynamics and in the reward", "[env]") {
  Rng rng(6);
  Pendulum<double> big, limit;
  big.reset(rng);
  limit.reset(rng);
  for (const double u : {100.0, -100.0, 2.5}) {
    big.set_state(0.3, -0.2);
    limit.set_state(0.3, -0.2);
    const auto a = big.step(torque<double>(u));
    const auto b = limit.step(torque<double>(u > 0 ? 2.0 : -2.0));
    CHECK(a.observation == b.observation);
    CHECK(a.reward == b.reward);
    CHECK(a.reward == Approx(-(0.09 + 0.1 * 0.04 + 0.001 * 4.0)).margin(1e-12));
  }
}

TEST_CASE("Pendulum truncates exactly at max_episode_steps and never terminates", "[env]") {
  Rng rng(7);
  SECTION("default limit of 200") {
    Pendulum<float> env;
    CHECK(env.config().max_episode_steps == 200);
    env.reset(rng);
    for (int t = 1; t < 200; ++t) {
      const auto step = env.step(torque<float>(mapg::uniform(rng, -2.0, 2.0)));
      REQUIRE_FALSE(step.truncated);
      REQUIRE_FALSE(step.terminated);
    }
    const auto last = env.step(torque<float>(0.0));
    CHECK(last.truncated);
    CHECK_FALSE(last.terminated);
    CHECK(last.done());
    CHECK(env.episode_step() == 200);
    // A new episode starts the count again.
    env.reset(rng);
    CHECK(env.episode_step() == 0);
    CHECK_FALSE(env.step(torque<float>(0.0)).truncated);
  }
  SECTION("a configured limit") {
    Pendulum<double> env({.max_episode_steps = 3});
    env.reset(rng);
    CHECK_FALSE(env.step(torque<double>(0.0)).truncated);
    CHECK_FALSE(env.step(torque<double>(0.0)).truncated);
    CHECK(env.step(torque<double>(0.0)).truncated);
  }
}

TEST_CASE("Pendulum rewards lie between -16.2736044 and 0", "[env]") {
  // The worst case: |angle| = π, |θdot| = 8, |u| = 2 gives π² + 6.4 + 0.004 = 16.2736044.
  const double worst = -(pi * pi + 6.4 + 0.004);
  CHECK(worst == Approx(-16.2736044).margin(1e-7));
  Rng rng(8);
  Pendulum<double> env;
  double lowest = 0.0;
  for (int episode = 0; episode < 20; ++episode) {
    env.reset(rng);
    bool done = false;
    while (!done) {
      // Bang-bang torque drives the pendulum to high speed, so the range is exercised.
      const auto step = env.step(torque<double>(mapg::uniform01(rng) < 0.5 ? -2.0 : 2.0));
      REQUIRE(step.reward <= 0.0);
      REQUIRE(step.reward >= worst - 1e-12);
      lowest = std::fmin(lowest, step.reward);
      done = step.done();
    }
  }
  CHECK(lowest < -5.0);
  env.reset(rng);
  env.set_state(pi, 8.0);
  CHECK(env.step(torque<double>(2.0)).reward == Approx(worst).margin(1e-12));
}

TEST_CASE("Pendulum reset draws theta in -pi..pi and theta_dot in -1..1", "[env]") {
  Rng rng(9);
  Pendulum<double> env;
  const int n = 20000;
  double min_theta = 10, max_theta = -10, min_dot = 10, max_dot = -10, sum_theta = 0, sum_dot = 0;
  for (int i = 0; i < n; ++i) {
    const Vector<double> obs = env.reset(rng);
    const auto s = env.state();
    REQUIRE(s.theta >= -pi);
    REQUIRE(s.theta < pi);
    REQUIRE(s.theta_dot >= -1.0);
    REQUIRE(s.theta_dot < 1.0);
    REQUIRE(obs[0] == std::cos(s.theta));
    REQUIRE(obs[1] == std::sin(s.theta));
    REQUIRE(obs[2] == s.theta_dot);
    min_theta = std::fmin(min_theta, s.theta);
    max_theta = std::fmax(max_theta, s.theta);
    min_dot = std::fmin(min_dot, s.theta_dot);
    max_dot = std::fmax(max_dot, s.theta_dot);
    sum_theta += s.theta;
    sum_dot += s.theta_dot;
  }
  // The extremes of 20000 uniform draws sit within 0.005 of the ends except with probability ~e^-30.
  CHECK(min_theta < -pi + 0.005);
  CHECK(max_theta > pi - 0.005);
  CHECK(min_dot < -1.0 + 0.005);
  CHECK(max_dot > 1.0 - 0.005);
  // Means: standard errors π/√3/√n ≈ 0.0128 and 1/√3/√n ≈ 0.0041; allow 5 of them.
  CHECK(std::abs(sum_theta / n) < 5 * pi / std::sqrt(3.0 * n));
  CHECK(std::abs(sum_dot / n) < 5 / std::sqrt(3.0 * n));
}

TEST_CASE("Pendulum with the same seed repeats its trajectory bit for bit", "[env]") {
  auto run = [](std::uint64_t seed) {
    Rng rng(seed);
    Pendulum<float> env;
    std::vector<float> trace;
    for (int episode = 0; episode < 2; ++episode) {
      Vector<float> obs = env.reset(rng);
      trace.insert(trace.end(), obs.data(), obs.data() + obs.size());
      bool done = false;
      while (!done) {
        const auto step = env.step(torque<float>(mapg::uniform(rng, -3.0, 3.0)));
        trace.insert(trace.end(), step.observation.data(), step.observation.data() + 3);
        trace.push_back(step.reward);
        done = step.done();
      }
    }
    return trace;
  };
  const auto a = run(42);
  CHECK(a.size() == 2 * (3 + 200 * 4));
  CHECK(a == run(42));
  CHECK(a != run(43));
}

TEST_CASE("Pendulum float and double agree up to float rounding", "[env]") {
  Rng rng_f(11), rng_d(11), actions(12);
  Pendulum<float> f;
  Pendulum<double> d;
  f.reset(rng_f);
  d.reset(rng_d);
  for (int t = 0; t < 200; ++t) {
    const double u = mapg::uniform(actions, -2.0, 2.0);
    // Feed both the same float-representable torque, so only the output rounding differs.
    const auto uf = static_cast<float>(u);
    const auto sf = f.step(torque<float>(uf));
    const auto sd = d.step(torque<double>(static_cast<double>(uf)));
    REQUIRE(sf.reward == Approx(sd.reward).margin(1e-5));
    for (int i = 0; i < 3; ++i) REQUIRE(sf.observation[i] == Approx(sd.observation[i]).margin(1e-5));
  }
}

TEST_CASE("Pendulum gravity is configurable", "[env]") {
  Rng rng(13);
  Pendulum<double> env({.gravity = 0.0});
  env.reset(rng);
  env.set_state(1.0, 0.0);
  // Without gravity only the torque accelerates: θdot' = 3·u·dt.
  CHECK(env.step(torque<double>(1.0)).observation[2] == Approx(0.15).margin(1e-12));
  Pendulum<double> heavy({.gravity = 9.81});
  heavy.reset(rng);
  heavy.set_state(1.0, 0.0);
  const Expected e = by_hand(1.0, 0.0, 0.0, 9.81);
  CHECK(heavy.step(torque<double>(0.0)).observation[2] == Approx(e.theta_dot).margin(1e-12));
}

TEST_CASE("Pendulum rejects bad use with the env name and the step number", "[env]") {
  Rng rng(14);
  Pendulum<float> env;

  SECTION("step before reset") {
    REQUIRE_THROWS_MATCHES(env.step(torque<float>(0.0)), mapg::Error,
                           Catch::Matchers::Predicate<mapg::Error>([](const mapg::Error& e) {
                             const std::string m = e.what();
                             return m.find("pendulum") != std::string::npos &&
                                    m.find("step 1") != std::string::npos && m.find("reset") != std::string::npos;
                           }));
  }
  SECTION("step after the episode ended") {
    Pendulum<float> short_env({.max_episode_steps = 2});
    short_env.reset(rng);
    short_env.step(torque<float>(0.0));
    REQUIRE(short_env.step(torque<float>(0.0)).truncated);
    REQUIRE_THROWS_WITH(short_env.step(torque<float>(0.0)), Contains("pendulum") && Contains("step 3") &&
                                                                Contains("ended at step 2"));
  }
  SECTION("wrong action size") {
    env.reset(rng);
    env.step(torque<float>(0.0));
    const Vector<float> two = Vector<float>::Zero(2);
    REQUIRE_THROWS_WITH(env.step(two), Contains("pendulum") && Contains("step 2") && Contains("size 2"));
    const Vector<float> none(0);
    REQUIRE_THROWS_WITH(env.step(none), Contains("pendulum") && Contains("size 0"));
  }
  SECTION("non-finite action") {
    env.reset(rng);
    const auto before = env.state();
    REQUIRE_THROWS_WITH(env.step(torque<float>(std::numeric_limits<double>::quiet_NaN())),
                        Contains("pendulum") && Contains("step 1") && Contains("not finite"));
    REQUIRE_THROWS_WITH(env.step(torque<float>(std::numeric_limits<double>::infinity())),
                        Contains("pendulum") && Contains("step 1") && Contains("not finite"));
    // A rejected step changes nothing.
    CHECK(env.state().theta == before.theta);
    CHECK(env.state().theta_dot == before.theta_dot);
    CHECK(env.episode_step() == 0);
    CHECK_NOTHROW(env.step(torque<float>(0.0)));
  }
  SECTION("non-finite state") {
    env.reset(rng);
    REQUIRE_THROWS_AS(env.set_state(std::numeric_limits<double>::quiet_NaN(), 0.0), mapg::Error);
    REQUIRE_THROWS_AS(env.set_state(0.0, std::numeric_limits<double>::infinity()), mapg::Error);
  }
}

TEST_CASE("PendulumConfig is validated on construction", "[env]") {
  REQUIRE_THROWS_WITH(Pendulum<float>({.gravity = -1.0}), Contains("PendulumConfig.gravity") && Contains("-1"));
  REQUIRE_THROWS_WITH(Pendulum<float>({.gravity = std::numeric_limits<double>::quiet_NaN()}),
                      Contains("PendulumConfig.gravity"));
  REQUIRE_THROWS_WITH(Pendulum<float>({.max_episode_steps = 0}),
                      Contains("PendulumConfig.max_episode_steps") && Contains("got 0"));
  CHECK_NOTHROW(Pendulum<double>({.gravity = 0.0, .max_episode_steps = 1}));
}
