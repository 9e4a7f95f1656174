// The racing env's settings: every field of TorcsEnvConfig (its rules, simulation and car), the SCR client and
// server and the scripted driver described once, through text, config.json and flags; bad values refused naming
// the config and the field; TorcsSettings making the env its settings describe.
#include "../settings_walk.hpp"
#include "torcs/scr_client_env.hpp"
#include "torcs/scr_server.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"
#include "torcs/torcs_record.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

using namespace mapg::torcs;
using Catch::Matchers::Contains;
using mapg::examples::setting_paths;

namespace {
bool has(const std::vector<std::string>& paths, const std::string& path) {
  return std::find(paths.begin(), paths.end(), path) != paths.end();
}
}  // namespace

TEST_CASE("torcs: every setting is described, and round-trips through text, JSON and flags", "[torcs][settings]") {
  SECTION("the racing env") { mapg::test::walk_description(TorcsSettings{}, "env."); }
  SECTION("the env's config") { mapg::test::walk_description(TorcsEnvConfig{}, "env."); }
  SECTION("the SCR client") { mapg::test::walk_description(ScrClientConfig{}, "scr."); }
  SECTION("the SCR server") { mapg::test::walk_description(ScrServerConfig{}, "server."); }
  SECTION("the scripted driver") { mapg::test::walk_description(ScriptedDriverConfig{}, "scripted."); }
}

TEST_CASE("torcs: the settings' paths: rules at the env's level, simulation and car as groups", "[torcs][settings]") {
  const auto env = setting_paths(TorcsSettings{});
  CHECK(env.front() == "track");
  for (const auto* path : {"control_period", "max_episode_steps", "start_phase", "stuck_speed", "end_off_track",
                           "end_backwards", "reward_scale", "random_start", "brake_action_low", "track_angles",
                           "simulation.substep", "simulation.off_track_friction", "simulation.sensor_range",
                           "car.mass", "car.torque_curve", "car.gear_ratio", "car.gravity"}) {
    INFO(path);
    CHECK(has(env, path));
  }
  CHECK(env.size() == 1 + 10 + 3 + 50);  // the track, the env's own ten, the simulation's three, the car's 50
  // The car's numbers are all described: their sizes add up to the struct's (it is doubles only, no padding).
  std::size_t described = 0;
  const CarParams car;
  mapg::for_each_setting(car, [&](const std::string&, const auto& s) { described += sizeof(s.value()); });
  CHECK(described == sizeof(CarParams));
  // A server's rangefinder angles come from its client; a client's control period from the server's tick.
  CHECK_FALSE(has(setting_paths(ScrServerConfig{}), "simulation.track_angles"));
  CHECK_FALSE(has(setting_paths(ScrClientConfig{}), "control_period"));
  CHECK(has(setting_paths(ScrClientConfig{}), "max_episode_steps"));
  CHECK(has(setting_paths(ScrServerConfig{}), "car.mass"));
  // The programs' defaults: the training track and training_config()'s brake box.
  CHECK(TorcsSettings{}.track == "ridge");
  CHECK(TorcsSettings{}.config.brake_action_low == -1.0);
}

TEST_CASE("torcs: bad settings are refused naming the config, the field and the value", "[torcs][settings]") {
  CHECK_THROWS_WITH(TorcsEnvConfig{.rules = {.max_episode_steps = 0}}.validate(),
                    "mapg: torcs.TorcsEnvConfig.max_episode_steps: must be >= 1 (got 0)");
  CHECK_THROWS_WITH((TorcsEnvConfig{.car = {.mass = -5}}.validate()),
                    "mapg: torcs.TorcsEnvConfig.car.mass: must be > 0 (got -5)");
  TorcsEnvConfig angles;
  angles.simulation.track_angles[3] = 200;
  CHECK_THROWS_WITH(angles.validate(), Contains("torcs.TorcsEnvConfig.track_angles: each entry must be in [-180, 180]"));
  CHECK_THROWS_WITH((TorcsEnvConfig{.simulation = {.substep = 0.02}}.validate()),
                    "mapg: torcs.TorcsEnvConfig.simulation.substep: must be in (0, 0.01] (got 0.02)");
  CHECK_THROWS_WITH((TorcsEnvConfig{.car = {.rpm_limiter = 800}}.validate()),
                    Contains("torcs.TorcsEnvConfig.car.rpm_tickover: must be below rpm_limiter = 800"));
  CHECK_THROWS_WITH(ScrClientConfig{.action_repeat = 60}.validate(),
                    Contains("torcs.ScrClientConfig.action_repeat: server_tick * action_repeat is the control period, "
                             "which must be in (0, 1] (got 1.2)"));
  CHECK_THROWS_WITH(ScrClientConfig{.host = ""}.validate(), "mapg: torcs.ScrClientConfig.host: must not be empty (got )");
  CHECK_THROWS_WITH(ScrServerConfig{.tick = 0}.validate(), "mapg: torcs.ScrServerConfig.tick: must be in (0, 1] (got 0)");
  CHECK_THROWS_WITH((ScriptedDriverConfig{.min_speed = 50, .max_speed = 40}.validate()),
                    Contains("torcs.ScriptedDriverConfig.min_speed: must be at most max_speed = 40"));
  CHECK_THROWS_WITH(TorcsSettings{.track = ""}.validate(), "mapg: torcs.TorcsSettings.track: must not be empty (got )");
  // The objects that take a config check it themselves.
  CHECK_THROWS_WITH(Car(CarParams{.slip_speed_floor = 0}), Contains("torcs.CarParams.slip_speed_floor: must be > 0"));
  CHECK_THROWS_WITH(ScriptedDriver(ScriptedDriverConfig{.decel = 0}), Contains("ScriptedDriverConfig.decel"));

  // A JSON record and a flag are checked against the same bounds.
  TorcsSettings settings;
  CHECK_THROWS_WITH(mapg::examples::settings_from_json(mapg::examples::Json{{"car", {{"mass", 0}}}}, settings,
                                                       "config.json", "env."),
                    "mapg: config.json: env.car.mass: must be > 0 (got 0)");
  CLI::App app;
  mapg::examples::add_setting_flags(app, settings, "env.", "Env");
  CHECK_THROWS_WITH(app.parse("--env.brake_action_low=0.5"), Contains("--env.brake_action_low") && Contains("0.5"));
  CHECK(settings.config.brake_action_low == -1.0);
}

TEST_CASE("torcs: TorcsSettings makes the env its settings describe", "[torcs][settings]") {
  TorcsSettings settings{.track = "oval"};
  settings.config.random_start = false;
  settings.config.rules.max_episode_steps = 40;
  const auto env = settings.make<double>();
  CHECK(env.name() == "torcs:oval");
  CHECK(env.action_low()[2] == -1.0);
  CHECK(mapg::test::texts_of(TorcsSettings::of(env, "oval")) == mapg::test::texts_of(settings));
  CHECK(make_torcs_env().name() == "torcs:ridge");
  CHECK_THROWS_WITH(TorcsSettings{.track = "nowhere"}.make(), Contains("no shipped track named 'nowhere'"));
}

TEST_CASE("torcs: a run's record of the env: its settings and the facts of its track", "[torcs][settings]") {
  const TorcsSettings settings{.track = "oval"};
  const auto env = settings.make();
  const auto facts = torcs_env_facts(env);
  CHECK(facts["track"] == "oval");
  CHECK(facts["track_length_m"].get<double>() == Approx(env.simulation().track().length()));
  CHECK(facts["track_width_m"].get<double>() == 15.0);
  const auto record = mapg::examples::settings_to_json(settings);
  CHECK(record["track"] == "oval");
  CHECK(record["car"]["mass"] == 1150.0);
  TorcsSettings read;
  mapg::examples::settings_from_json(record, read, "config.json", "env.");
  CHECK(mapg::test::texts_of(read) == mapg::test::texts_of(settings));
}
