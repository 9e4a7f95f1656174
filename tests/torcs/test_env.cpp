// TorcsEnv: the Env contract, the 29 observations, the reward and the ends of an episode, and the
// scripted driver completing a lap of the oval.
#include "torcs/scr_client_env.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>

using namespace mapg::torcs;
using Catch::Matchers::Contains;

namespace {
Track oval() { return load_track("oval", shipped_track_dir()); }

mapg::Vector<double> action(double steer, double accel, double brake) {
  mapg::Vector<double> a(3);
  a << steer, accel, brake;
  return a;
}

mapg::Vector<double> scripted(const ScriptedDriver& d, const Sensors& s) {
  const CarControl c = d.drive(s);
  return action(c.steer, c.accel, c.brake);
}

// Holds the same action from a fresh episode until the episode ends, or for 1000 steps; returns the last step.
mapg::Step<double> hold_until_done(TorcsEnv<double>& env, mapg::Rng& rng, const mapg::Vector<double>& held) {
  env.reset(rng);
  mapg::Step<double> r;
  int steps = 0;
  do {
    r = env.step(held);
  } while (!r.done() && ++steps < 1000);
  return r;
}

}  // namespace

TEST_CASE("TorcsEnv and ScrClientEnv model mapg::Env", "[torcs][env]") {
  STATIC_REQUIRE(mapg::Env<TorcsEnv<float>>);
  STATIC_REQUIRE(mapg::Env<TorcsEnv<double>>);
  STATIC_REQUIRE(mapg::Env<ScrClientEnv<float>>);
  TorcsEnv<float> env(oval(), {.brake_action_low = -1.0});
  CHECK(env.name() == "torcs:oval");
  CHECK(env.observation_size() == 29);
  CHECK(env.action_size() == 3);
  CHECK(env.action_low()[2] == -1.0f);
  CHECK(env.action_high()[1] == 1.0f);
  CHECK_THROWS_WITH(TorcsEnv<float>(oval(), {.brake_action_low = 0.5}), Contains("brake_action_low"));
  CHECK_THROWS_WITH(TorcsEnv<float>(oval(), {.rules = {.control_period = 0.0}}), Contains("control_period"));
}

TEST_CASE("TorcsEnv rejects steps before reset, after the end, of the wrong size or not finite", "[torcs][env]") {
  TorcsEnv<double> env(oval(), {.rules = {.max_episode_steps = 2}, .random_start = false});
  mapg::Rng rng(3);
  CHECK_THROWS_WITH(env.step(action(0, 0, 0)), Contains("step 1: step() called before reset()"));
  env.reset(rng);
  CHECK_THROWS_WITH(env.step(mapg::Vector<double>::Zero(2)), Contains("action has size 2, expected 3"));
  CHECK_THROWS_WITH(env.step(action(0, std::numeric_limits<double>::quiet_NaN(), 0)), Contains("not finite"));
  CHECK_FALSE(env.step(action(0, 1, 0)).done());
  const auto last = env.step(action(0, 1, 0));
  CHECK(last.truncated);
  CHECK_FALSE(last.terminated);
  CHECK(env.last_reason() == EndReason::time_limit);
  CHECK_THROWS_WITH(env.step(action(0, 1, 0)), Contains("after the episode ended at step 2"));
}

TEST_CASE("the 29 observations are the normalised SCR sensors", "[torcs][env]") {
  Simulation sim(oval());
  sim.place(100.0, 2.0);  // on the first straight, 2 m left of the axis
  const Sensors s = sim.sensors();
  CHECK(s.track_pos == Approx(2.0 / 7.5));
  CHECK(s.angle == Approx(0.0).margin(1e-12));
  // −45° looks left (SCR: clockwise from −90 to +90): 5.5 m to the left edge, 9.5 m to the right one.
  CHECK(s.track[0] == Approx(5.5 * std::sqrt(2.0)));
  CHECK(s.track[18] == Approx(9.5 * std::sqrt(2.0)));
  CHECK(s.track[9] == 200.0);  // 300 m of straight ahead: the range
  const auto o = observation_of<double>(s);
  REQUIRE(o.size() == 29);
  CHECK(o[1] == Approx(5.5 * std::sqrt(2.0) / 200));
  CHECK(o[20] == Approx(2.0 / 7.5));
  CHECK(o[28] == Approx(CarParams{}.rpm_tickover * Car::rpm_to_rad * 10 / 10000));  // SCR's rpm quirk
  // Off the track every rangefinder reads −1.
  sim.place(100.0, 9.0);
  const Sensors off = sim.sensors();
  CHECK(off.track_pos > 1.0);
  for (const double t : off.track) CHECK(t == -1.0);
}

TEST_CASE("reward is v cos α along the axis, not SCR's heading angle", "[torcs][env]") {
  Sensors s;
  s.angle = 0.3;
  s.speed_x = 100.0;
  s.speed_y = 10.0;
  CHECK(progress_kmh(s) == Approx(100 * std::cos(0.3) + 10 * std::sin(0.3)));
  s.speed_y = 100.0 * std::tan(0.3);  // velocity exactly along the axis: α = 0
  CHECK(progress_kmh(s) == Approx(std::hypot(100.0, s.speed_y)));

  TorcsEnv<double> env(oval(), {.random_start = false});
  mapg::Rng rng(1);
  env.reset(rng);
  double total = 0.0;
  for (int i = 0; i < 50; ++i) total += env.step(action(0, 1, 0)).reward;
  const auto& st = env.simulation().car().state();
  CHECK(total > 0.0);
  const double reward = env.step(action(0, 1, 0)).reward;
  CHECK(reward == Approx(0.1 * progress_kmh(env.sensors()) / 3.6));
  CHECK(st.vx > 10.0);  // 2 s of full throttle from rest
}

TEST_CASE("the episode log counts the steps with the brake pedal down, not those in the brake's dead zone",
          "[torcs][env]") {
  mapg::Rng rng(2);
  TorcsEnv<double> env(oval(), {.rules = {.max_episode_steps = 30}, .random_start = false, .brake_action_low = -1.0});
  env.reset(rng);
  for (int i = 0; i < 10; ++i) env.step(action(0.0, 1.0, 0.3));   // pedal at 0.3
  for (int i = 0; i < 12; ++i) env.step(action(0.0, 1.0, -0.4));  // below 0: pedal up
  for (int i = 0; i < 7; ++i) env.step(action(0.0, 1.0, 0.0));    // exactly 0: pedal up
  const mapg::Step<double> last = env.step(action(0.0, 1.0, 1.0));
  REQUIRE(last.truncated);
  REQUIRE(env.episode_log().size() == 1);
  CHECK(env.episode_log()[0].steps == 30);
  CHECK(env.episode_log()[0].braking_steps == 11);

  env.reset(rng);  // a new episode counts from 0
  hold_until_done(env, rng, action(0.0, 1.0, -1.0));
  REQUIRE(env.episode_log().size() == 2);
  CHECK(env.episode_log()[1].braking_steps == 0);
}

TEST_CASE("episodes end off track, backwards and stuck", "[torcs][env]") {
  mapg::Rng rng(5);
  SECTION("off track") {
    TorcsEnv<double> env(oval(), {.random_start = false});
    const mapg::Step<double> r = hold_until_done(env, rng, action(1.0, 1.0, 0.0));
    CHECK(r.terminated);
    CHECK(env.last_reason() == EndReason::off_track);
    REQUIRE(env.episode_log().size() == 1);
    CHECK(env.episode_log()[0].reason == EndReason::off_track);
    CHECK(env.episode_log()[0].distance_raced > 0.0);
  }
  SECTION("stuck: standing on the brake past the start phase") {
    TorcsEnv<double> env(oval(), {.rules = {.start_phase = 2.0}, .random_start = false});
    const mapg::Step<double> r = hold_until_done(env, rng, action(0.0, 0.0, 1.0));
    CHECK(r.terminated);
    CHECK(env.last_reason() == EndReason::stuck);
    CHECK(env.episode_step() == 51);  // the first step after 2 s at 0.04 s
  }
  SECTION("backwards") {
    Sensors s;
    s.angle = std::numbers::pi - 0.2;
    s.speed_x = 50.0;
    CHECK(judge(EpisodeRules{}, s, 10) == EndReason::backwards);
    s.angle = 0.2;
    CHECK(judge(EpisodeRules{}, s, 10) == EndReason::running);
    CHECK(judge(EpisodeRules{.end_backwards = false}, Sensors{.angle = 3.0, .speed_x = 50.0, .speed_y = 0.0}, 10) ==
          EndReason::running);
  }
}

TEST_CASE("the scripted driver completes a lap of the oval", "[torcs][env][driver]") {
  TorcsEnv<double> env(oval(), {.random_start = false});
  ScriptedDriver driver;
  mapg::Rng rng(1);
  env.reset(rng);
  mapg::Step<double> r;
  int steps = 0;
  double top = 0.0;
  while (env.simulation().laps() < 1 && steps < 2500) {
    r = env.step(scripted(driver, env.sensors()));
    ++steps;
    top = std::max(top, env.sensors().speed_x);
    REQUIRE_FALSE(r.done());
  }
  CHECK(env.simulation().laps() == 1);
  CHECK(env.distance_raced() == Approx(env.simulation().track().length()).margin(5.0));
  const double lap_time = env.sensors().last_lap_time;
  CHECK(lap_time > 20.0);  // 1428 m: faster would be over 250 km/h on average
  CHECK(lap_time < 60.0);
  CHECK(top > 150.0);
}

TEST_CASE("random starts spread episodes over the track", "[torcs][env]") {
  TorcsEnv<float> env(oval());
  mapg::Rng rng(11);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 20; ++i) {
    env.reset(rng);
    lo = std::min(lo, env.sensors().dist_from_start);
    hi = std::max(hi, env.sensors().dist_from_start);
  }
  CHECK(hi - lo > 700.0);
}
