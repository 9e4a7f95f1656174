#pragma once
// TorcsEnv: the thesis's driving task (§5.1.2) on the built-in simulator as a mapg::Env — 29 sensors in,
// steer/accel/brake out, reward v·cos α, episodes ending off track, backwards, stuck or at a step limit.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/envs/checked_env.hpp"
#include "torcs/simulation.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mapg::torcs {

/// When a driving episode ends and what it earns; the same rules serve TorcsEnv and the SCR client.
/// `describe` covers all but the clock, `control_period`: TorcsEnvConfig sets it (`control_period_setting`), the
/// SCR client derives it from the server's tick.
struct EpisodeRules {
  double control_period = 0.04;   ///< s per env step (thesis: 0.04; stock TORCS robots 0.02)
  int max_episode_steps = 2500;   ///< truncation (100 s at 0.04 s)
  double start_phase = 4.0;       ///< s before the stuck rule applies
  double stuck_speed = 5.0;       ///< km/h of progress below which the car counts as stuck (gym_torcs)
  bool end_off_track = true;      ///< terminate when |trackPos| > 1
  bool end_backwards = true;      ///< terminate when cos(angle) < 0 (gym_torcs)
  double reward_scale = 0.1;      ///< reward = reward_scale · v·cos α with v in m/s

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("max_episode_steps", self.max_episode_steps, "time limit in env steps, a truncation").at_least(1));
    visit(Setting("start_phase", self.start_phase, "s from the start before the stuck rule applies").at_least(0));
    visit(Setting("stuck_speed", self.stuck_speed, "km/h of progress below which the car is stuck (terminated)")
              .at_least(0));
    visit(Setting("end_off_track", self.end_off_track, "terminate when the car leaves the track (|trackPos| > 1)"));
    visit(Setting("end_backwards", self.end_backwards, "terminate when the car faces backwards (cos(angle) < 0)"));
    visit(Setting("reward_scale", self.reward_scale, "reward = reward_scale * v cos(alpha), v in m/s").above(0));
  }
};

/// The env step's length as a setting: in (0, 1] s.
template <class Seconds>
Setting<Seconds> control_period_setting(Seconds& period) {
  return Setting("control_period", period, "s of simulation per env step (thesis 0.04; TORCS robots 0.02)")
      .above(0)
      .at_most(1);
}

/// The lower bound of the brake action as a setting (TorcsEnvConfig, ScrClientConfig): in [−1, 0].
template <class Low>
Setting<Low> brake_action_low_setting(Low& low) {
  return Setting("brake_action_low", low, "lower bound of the brake action; the pedal is max(0, action)")
      .at_least(-1)
      .at_most(0);
}

/// Why an episode ended.
enum class EndReason { running, off_track, backwards, stuck, time_limit };

[[nodiscard]] constexpr std::string_view to_string(EndReason r) noexcept {
  switch (r) {
    case EndReason::running: return "running";
    case EndReason::off_track: return "off_track";
    case EndReason::backwards: return "backwards";
    case EndReason::stuck: return "stuck";
    case EndReason::time_limit: return "time_limit";
  }
  return "?";
}

/// One finished episode: the thesis's metric is `distance_raced` (m along the track, signed).
struct EpisodeSummary {
  double distance_raced = 0.0;
  int steps = 0;
  int laps = 0;
  EndReason reason = EndReason::running;
  int braking_steps = 0;  ///< steps with the brake pedal down (> 0); the rest had the brake action in its dead zone
};

/// The end of an episode after `steps` steps with sensors `s`, by `rules`.
inline EndReason judge(const EpisodeRules& rules, const Sensors& s, int steps) {
  if (rules.end_off_track && std::abs(s.track_pos) > 1.0) return EndReason::off_track;
  if (rules.end_backwards && std::cos(s.angle) < 0.0) return EndReason::backwards;
  if (steps * rules.control_period > rules.start_phase && progress_kmh(s) < rules.stuck_speed) return EndReason::stuck;
  if (steps >= rules.max_episode_steps) return EndReason::time_limit;
  return EndReason::running;
}

/// Observation size: angle, 19 track, trackPos, speedX/Y/Z, 4 wheelSpinVel, rpm.
inline constexpr Index observation_size = 29;

namespace detail {

/// The action space both racing envs have (TorcsCore, ScrClientCore): [steer, accel, brake] with steer in [−1, 1],
/// accel in [0, 1] and brake in [brake_action_low, 1]. A base of each env, so that it answers the Env concept's
/// action_size, action_low and action_high from one place.
template <class S>
class RacingActions {
public:
  explicit RacingActions(double brake_action_low) : low_(3), high_(3) {
    low_ << S(-1), S(0), static_cast<S>(brake_action_low);
    high_ << S(1), S(1), S(1);
  }

  [[nodiscard]] Index action_size() const noexcept { return 3; }
  [[nodiscard]] const Vector<S>& action_low() const noexcept { return low_; }
  [[nodiscard]] const Vector<S>& action_high() const noexcept { return high_; }

private:
  Vector<S> low_, high_;
};

}  // namespace detail

/// The 29 observations, normalised as DDPG-Keras-Torcs does: angle/π, track/200, trackPos, speeds/300,
/// wheelSpinVel/100, rpm/10000.
template <class S>
Vector<S> observation_of(const Sensors& s) {
  Vector<S> o(observation_size);
  Index k = 0;
  o[k++] = static_cast<S>(s.angle / std::numbers::pi);
  for (const double t : s.track) o[k++] = static_cast<S>(t / 200.0);
  o[k++] = static_cast<S>(s.track_pos);
  o[k++] = static_cast<S>(s.speed_x / 300.0);
  o[k++] = static_cast<S>(s.speed_y / 300.0);
  o[k++] = static_cast<S>(s.speed_z / 300.0);
  for (const double w : s.wheel_spin_vel) o[k++] = static_cast<S>(w / 100.0);
  o[k++] = static_cast<S>(s.rpm / 10000.0);
  return o;
}

/// Settings of a TorcsEnv. Use designated initialisers: `TorcsEnv<float> env(track, {.random_start = false});`.
/// Described with the rules at its own level (`max_episode_steps`, `control_period`, ...) and the simulation's and
/// the car's settings as groups (`simulation.substep`, `car.mass`); the rangefinders' angles are `track_angles`.
struct TorcsEnvConfig {
  EpisodeRules rules{};
  SimulationConfig simulation{};
  CarParams car{};
  bool random_start = true;  ///< start each episode at a uniform distance along the track (else at the line)
  /// Lower bound of the brake action. The pedal is max(0, action), SCR's [0, 1]; a bound of −1 centres the
  /// box on "pedal up", so an untrained actor (tanh output near 0) does not stand on the brake.
  double brake_action_low = 0.0;

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(control_period_setting(self.rules.control_period));
    visit(merged(self.rules));
    visit(Setting("random_start", self.random_start, "start each episode at a uniform distance along the track"));
    visit(brake_action_low_setting(self.brake_action_low));
    visit(track_angles_setting(self.simulation.track_angles, "degrees of the 19 rangefinders (negative: left)"));
    visit(group("simulation", self.simulation, "the physics loop and the sensors"));
    visit(group("car", self.car, "the car (TORCS car1-trb1)"));
  }

  void validate(std::string_view name = "torcs.TorcsEnvConfig") const {
    check_settings(*this, name);
    car.validate(std::string(name) + ".car");
  }
};

/// The driving task on the built-in simulator as a raw env, with no checks: the inside of `TorcsEnv<S>`, which
/// adds them (CheckedEnv). Use TorcsEnv; the core is for code that guarantees what CheckedEnv checks.
/// Its episodes end by EpisodeRules (`judge`), the step limit included: the limit is one of the end reasons
/// the episode log records, shared with the SCR client, so it stays a rule here rather than a TimeLimit.
template <Scalar S = float>
class TorcsCore : public detail::RacingActions<S> {
public:
  using Scalar = S;

  TorcsCore(Track track, TorcsEnvConfig config)
      : detail::RacingActions<S>(config.brake_action_low),
        config_(detail::validated(config)),
        sim_(std::move(track), config.simulation, config.car) {
    name_ = "torcs:" + sim_.track().name();
  }

  [[nodiscard]] std::string_view name() const noexcept { return name_; }
  [[nodiscard]] Index observation_size() const noexcept { return torcs::observation_size; }
  [[nodiscard]] const TorcsEnvConfig& config() const noexcept { return config_; }

  Vector<S> reset(Rng& rng) {
    const double start = config_.random_start ? uniform(rng, 0.0, sim_.track().length()) : 0.0;
    sim_.place(start, 0.0);
    steps_ = 0;
    braking_steps_ = 0;
    sensors_ = sim_.sensors();
    return observation_of<S>(sensors_);
  }

  Step<S> step(const Eigen::Ref<const Vector<S>>& action) {
    CarControl control;
    control.steer = static_cast<double>(action[0]);
    control.accel = static_cast<double>(action[1]);
    control.brake = std::max(0.0, static_cast<double>(action[2]));
    sim_.advance(control, config_.rules.control_period, true);
    ++steps_;
    if (control.brake > 0.0) ++braking_steps_;
    sensors_ = sim_.sensors();

    Step<S> result;
    result.observation = observation_of<S>(sensors_);
    result.reward = static_cast<S>(config_.rules.reward_scale * progress_kmh(sensors_) / 3.6);
    const EndReason reason = judge(config_.rules, sensors_, steps_);
    result.terminated = reason != EndReason::running && reason != EndReason::time_limit;
    result.truncated = reason == EndReason::time_limit;
    if (result.done()) log_.push_back({sim_.distance_raced(), steps_, sim_.laps(), reason, braking_steps_});
    last_reason_ = reason;
    return result;
  }

  [[nodiscard]] const Sensors& sensors() const noexcept { return sensors_; }
  [[nodiscard]] const Simulation& simulation() const noexcept { return sim_; }
  [[nodiscard]] EndReason last_reason() const noexcept { return last_reason_; }
  [[nodiscard]] const std::vector<EpisodeSummary>& episode_log() const noexcept { return log_; }
  void clear_episode_log() { log_.clear(); }

private:
  TorcsEnvConfig config_;
  Simulation sim_;
  std::string name_;
  Sensors sensors_{};
  int steps_ = 0;
  int braking_steps_ = 0;
  EndReason last_reason_ = EndReason::running;
  std::vector<EpisodeSummary> log_;
};

/// The driving task on the built-in simulator. Action [steer, accel, brake] (DDPG-Keras-Torcs order):
/// steer in [−1, 1] (+ left), pedals in [0, 1]; the gearbox is automatic. Create, `reset(rng)`, `step`.
/// Each finished episode is appended to `episode_log()` (its distance raced is the thesis's metric).
/// Actions outside the box saturate (the pedals and the steering rack stop there); a non-finite one is an error
/// (CheckedEnv, which also refuses a step before reset or after the end, naming the env and the step).
template <Scalar S = float>
class TorcsEnv : public CheckedEnv<TorcsCore<S>> {
  using Base = CheckedEnv<TorcsCore<S>>;

public:
  using Core = TorcsCore<S>;

  TorcsEnv(Track track, TorcsEnvConfig config = {}) : Base(std::in_place, std::move(track), config) {}

  [[nodiscard]] const TorcsEnvConfig& config() const noexcept { return this->inner().config(); }
  /// The sensors after the last reset/step (SCR units).
  [[nodiscard]] const Sensors& sensors() const noexcept { return this->inner().sensors(); }
  [[nodiscard]] const Simulation& simulation() const noexcept { return this->inner().simulation(); }
  [[nodiscard]] double distance_raced() const noexcept { return simulation().distance_raced(); }
  [[nodiscard]] EndReason last_reason() const noexcept { return this->inner().last_reason(); }
  [[nodiscard]] const std::vector<EpisodeSummary>& episode_log() const noexcept { return this->inner().episode_log(); }
  void clear_episode_log() { this->inner().clear_episode_log(); }
};

static_assert(Env<TorcsEnv<float>>, "TorcsEnv<float> must model mapg::Env");
static_assert(Env<TorcsEnv<double>>, "TorcsEnv<double> must model mapg::Env");

/// Resolves a track spec: a shipped track's name ("oval", "ridge", "canyon") looked up in `track_dir`, or a
/// path to a track file (anything containing '/' or ending in ".trk").
inline Track load_track(std::string_view spec, const std::filesystem::path& track_dir) {
  const std::string s(spec);
  if (s.empty()) fail("torcs.load_track", "empty track spec");
  if (s.find('/') != std::string::npos || (s.size() > 4 && s.ends_with(".trk"))) return Track::load(s);
  const auto path = track_dir / (s + ".trk");
  if (!std::filesystem::exists(path)) {
    fail("torcs.load_track", "no shipped track named '", s, "' (looked for ", path.string(),
         "; shipped: oval, ridge, canyon; or give a path to a .trk file)");
  }
  return Track::load(path.string());
}

/// The settings the learning runs of docs/torcs.md use: the defaults, with the brake box reaching down to
/// −1 (pedal up below 0), so that an untrained actor does not start by standing on the brake.
inline TorcsEnvConfig training_config() {
  TorcsEnvConfig c;
  c.brake_action_low = -1.0;
  return c;
}

#ifdef MAPG_TORCS_TRACK_DIR
/// The directory of the shipped tracks, compiled in by the mapg_torcs CMake target.
inline std::filesystem::path shipped_track_dir() { return MAPG_TORCS_TRACK_DIR; }
#endif

/// The racing env as the programs run it: the track and the env's settings, described as one level
/// (`track`, `max_episode_steps`, `car.mass`, ...; the flags `--env.track`, `--env.car.mass`). The defaults are
/// the learning runs': the training track and `training_config()`. `TorcsSettings{.track = "oval"}.make()`.
struct TorcsSettings {
  std::string track = "ridge";  ///< a shipped track's name (oval, ridge, canyon) or the path of a .trk file
  TorcsEnvConfig config = training_config();

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("track", self.track, "a shipped track (oval, ridge, canyon) or the path of a .trk file").not_empty());
    visit(merged(self.config));
  }

  void validate(std::string_view name = "torcs.TorcsSettings") const {
    check_settings(*this, name);
    config.validate(name);
  }

  /// The settings of `env` on a track named `track` (the env knows its track, not the spec it was loaded by).
  template <class S>
  [[nodiscard]] static TorcsSettings of(const TorcsEnv<S>& env, std::string track) {
    return {std::move(track), env.config()};
  }

  /// The env, its track looked up in `track_dir` unless `track` is a file's path (see load_track).
  template <Scalar S = float>
  [[nodiscard]] TorcsEnv<S> make(const std::filesystem::path& track_dir) const {
    validate();
    return TorcsEnv<S>(load_track(track, track_dir), config);
  }

#ifdef MAPG_TORCS_TRACK_DIR
  /// The env on a shipped track (or a track file).
  template <Scalar S = float>
  [[nodiscard]] TorcsEnv<S> make() const {
    return make<S>(shipped_track_dir());
  }
#endif
};

#ifdef MAPG_TORCS_TRACK_DIR
/// The factory `train --env torcs` uses: the env `settings` describe (by default the training track "ridge"
/// with `training_config()`).
inline TorcsEnv<float> make_torcs_env(const TorcsSettings& settings = {}) { return settings.make(); }
#endif

}  // namespace mapg::torcs
