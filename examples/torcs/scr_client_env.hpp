#pragma once
// ScrClientEnv: the thesis's driving task as a mapg::Env that is an SCR client, so an agent drives a real
// TORCS (scr_server robot) or this project's torcs_server over UDP exactly as it drives TorcsEnv.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/settings.hpp"
#include "mapg/core/step.hpp"
#include "mapg/core/types.hpp"
#include "mapg/envs/checked_env.hpp"
#include "torcs/car.hpp"
#include "torcs/scr_protocol.hpp"
#include "torcs/torcs_env.hpp"
#include "torcs/udp_socket.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::torcs {

/// Settings of an ScrClientEnv. `rules.control_period` is set to server_tick × action_repeat. Described with the
/// rules at its own level (`max_episode_steps`, ...) and the car's settings as a group (`car.shift_up_rpm`).
struct ScrClientConfig {
  std::string host = "127.0.0.1";
  std::uint16_t port = 3001;
  std::string id = "SCR";
  std::array<double, 19> track_angles = gym_torcs_track_angles;  ///< sent in the init message
  double server_tick = 0.02;         ///< s per server message (stock TORCS 0.02)
  int action_repeat = 2;             ///< server ticks per env step (2 × 0.02 s = the thesis's 0.04 s)
  EpisodeRules rules{};
  double brake_action_low = 0.0;     ///< as TorcsEnvConfig::brake_action_low
  double reply_timeout = 2.0;        ///< s to wait for a server message before giving up (mapg::Error)
  double identify_interval = 1.0;    ///< s between init retries (snakeoil: 1 s)
  int identify_attempts = 10;        ///< init retries before giving up
  CarParams car{};                   ///< for the automatic gear rule the client applies from gear and rpm

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("host", self.host, "the SCR server's host name or address").not_empty());
    visit(Setting("port", self.port, "the SCR server's UDP port").at_least(1));
    visit(Setting("id", self.id, "the client's name in the init message").not_empty());
    visit(track_angles_setting(self.track_angles, "degrees of the 19 rangefinders, sent in the init message"));
    visit(Setting("server_tick", self.server_tick, "s of simulation per server message (TORCS: 0.02)").above(0));
    visit(Setting("action_repeat", self.action_repeat, "server ticks per env step").at_least(1));
    visit(merged(self.rules));
    visit(brake_action_low_setting(self.brake_action_low));
    visit(Setting("reply_timeout", self.reply_timeout, "s to wait for a server message before giving up").above(0));
    visit(Setting("identify_interval", self.identify_interval, "s between init retries").above(0));
    visit(Setting("identify_attempts", self.identify_attempts, "init retries before giving up").at_least(1));
    visit(group("car", self.car, "the car, for the automatic gear rule the client applies"));
  }

  /// The env step's length: server_tick × action_repeat.
  [[nodiscard]] double control_period() const noexcept { return server_tick * action_repeat; }

  void validate(std::string_view name = "torcs.ScrClientConfig") const {
    check_settings(*this, name);
    car.validate(std::string(name) + ".car");
    const double period = control_period();
    if (const auto problem = control_period_setting(period).problem(period)) {
      fail(std::string(name) + ".action_repeat", "server_tick * action_repeat is the control period, which ", *problem,
           " (got ", period, ")");
    }
  }
};

/// The SCR client as a raw env, with no checks: the inside of `ScrClientEnv<S>`, which adds them (CheckedEnv).
/// `reset` restarts the race when one is running (meta = 1, wait for ***restart***) and identifies again, as
/// gym_torcs does; `step` sends one action per server tick for `action_repeat` ticks and returns the last
/// sensors, judged by the same EpisodeRules as TorcsEnv (the step limit is one of them, as there).
/// ***shutdown*** from the server truncates the episode; the next reset then fails (the race is over).
template <Scalar S = float>
class ScrClientCore : public detail::RacingActions<S> {
public:
  using Scalar = S;

  explicit ScrClientCore(ScrClientConfig config)
      : detail::RacingActions<S>(config.brake_action_low), config_(std::move(config)) {
    config_.validate();
    config_.rules.control_period = config_.control_period();
    server_ = UdpEndpoint::resolve(config_.host, config_.port);
    name_ = "torcs-scr:" + config_.host + ":" + std::to_string(config_.port);
  }

  [[nodiscard]] std::string_view name() const noexcept { return name_; }
  [[nodiscard]] Index observation_size() const noexcept { return torcs::observation_size; }
  [[nodiscard]] const ScrClientConfig& config() const noexcept { return config_; }

  /// Starts an episode: restarts the running race, if any, then identifies and reads the first sensors.
  /// The server decides the start, so `rng` is not used.
  Vector<S> reset(Rng&) {
    if (shut_down_) fail(name_, "reset: the server sent ***shutdown***; the race is over");
    if (in_race_) {
      ScrAction restart;
      restart.meta = 1;
      socket_.send_to(format_scr_action(restart), server_);
      for (;;) {  // skip sensor messages already in flight
        const std::string m = receive("waiting for ***restart***");
        if (m == scr_restart) break;
        if (m == scr_shutdown) {
          shut_down_ = true;
          fail(name_, "reset: the server shut down instead of restarting");
        }
      }
      in_race_ = false;
    }
    identify();
    sensors_ = parse_scr_sensors(parse_scr_message(receive("waiting for the first sensors")));
    in_race_ = true;
    steps_ = 0;
    laps_ = 0;
    braking_steps_ = 0;
    return observation_of<S>(sensors_);
  }

  Step<S> step(const Eigen::Ref<const Vector<S>>& action) {
    ScrAction a;
    a.steer = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
    a.accel = std::clamp(static_cast<double>(action[1]), 0.0, 1.0);
    a.brake = std::clamp(static_cast<double>(action[2]), 0.0, 1.0);
    bool shutdown = false;
    for (int k = 0; k < config_.action_repeat && !shutdown; ++k) {
      a.gear = automatic_gear(config_.car, sensors_.gear, sensors_.rpm / 10.0 / Car::rpm_to_rad);
      socket_.send_to(format_scr_action(a), server_);
      const std::string m = receive_latest("waiting for sensors");
      if (m == scr_shutdown || m == scr_restart) {
        shutdown = true;
        shut_down_ = m == scr_shutdown;
        in_race_ = false;
      } else {
        const double lap_time = sensors_.cur_lap_time;
        sensors_ = parse_scr_sensors(parse_scr_message(m));
        if (sensors_.cur_lap_time < lap_time) ++laps_;  // the lap clock restarts at the line
      }
    }
    ++steps_;
    if (a.brake > 0.0) ++braking_steps_;
    Step<S> result;
    result.observation = observation_of<S>(sensors_);
    result.reward = static_cast<S>(config_.rules.reward_scale * progress_kmh(sensors_) / 3.6);
    const EndReason reason = shutdown ? EndReason::time_limit : judge(config_.rules, sensors_, steps_);
    result.terminated = reason != EndReason::running && reason != EndReason::time_limit;
    result.truncated = reason == EndReason::time_limit;
    if (result.done()) log_.push_back({sensors_.dist_raced, steps_, laps_, reason, braking_steps_});
    return result;
  }

  /// Ends the connection politely: asks for a restart so the server waits for the next client.
  void close() {
    if (in_race_ && !shut_down_) {
      ScrAction restart;
      restart.meta = 1;
      socket_.send_to(format_scr_action(restart), server_);
    }
    in_race_ = false;
  }

  [[nodiscard]] const Sensors& sensors() const noexcept { return sensors_; }
  [[nodiscard]] double distance_raced() const noexcept { return sensors_.dist_raced; }
  [[nodiscard]] const std::vector<EpisodeSummary>& episode_log() const noexcept { return log_; }

private:
  ScrClientConfig config_;
  UdpSocket socket_;
  UdpEndpoint server_;
  std::string name_;
  Sensors sensors_{};
  int steps_ = 0, laps_ = 0, braking_steps_ = 0;
  bool in_race_ = false, shut_down_ = false;
  std::vector<EpisodeSummary> log_;

  std::chrono::microseconds reply_timeout() const {
    return std::chrono::microseconds(static_cast<std::int64_t>(config_.reply_timeout * 1e6));
  }

  std::string receive(const char* what) {
    const auto deadline = std::chrono::steady_clock::now() + reply_timeout();
    for (;;) {  // datagrams from elsewhere are skipped, within the same deadline
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
      auto d = left.count() > 0 ? socket_.receive(left) : std::nullopt;
      if (!d) fail(name_, what, ": no message from the server within ", config_.reply_timeout, " s");
      if (d->from == server_) return std::string(scr_trim(d->data));
    }
  }

  // The newest of the messages waiting: if the server ran on (its time-out passed while the agent was
  // busy), older sensor messages are stale. Special strings are never skipped.
  std::string receive_latest(const char* what) {
    std::string m = receive(what);
    while (m != scr_shutdown && m != scr_restart) {
      auto d = socket_.receive(std::chrono::microseconds(0));
      if (!d) break;
      if (d->from == server_) m = std::string(scr_trim(d->data));
    }
    return m;
  }

  void identify() {
    const std::string init = format_scr_init(config_.id, config_.track_angles);
    const auto interval = std::chrono::microseconds(static_cast<std::int64_t>(config_.identify_interval * 1e6));
    for (int attempt = 0; attempt < config_.identify_attempts; ++attempt) {
      socket_.send_to(init, server_);
      const auto deadline = std::chrono::steady_clock::now() + interval;
      for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        auto d = socket_.receive(left);
        if (!d) break;
        if (d->from == server_ && scr_trim(d->data) == scr_identified) return;
      }
    }
    fail(name_, "no ***identified*** from ", server_.str(), " after ", config_.identify_attempts, " attempts, ",
         config_.identify_interval, " s apart");
  }
};

/// A mapg::Env over the SCR protocol, so an agent drives a real TORCS or torcs_server exactly as it drives
/// TorcsEnv: ScrClientCore's protocol, with CheckedEnv refusing a step before reset or after the end, a wrong
/// action size and a non-finite action, naming the env ("torcs-scr:host:port") and the step.
template <Scalar S = float>
class ScrClientEnv : public CheckedEnv<ScrClientCore<S>> {
  using Base = CheckedEnv<ScrClientCore<S>>;

public:
  using Core = ScrClientCore<S>;

  explicit ScrClientEnv(ScrClientConfig config = {}) : Base(std::in_place, std::move(config)) {}

  [[nodiscard]] const ScrClientConfig& config() const noexcept { return this->inner().config(); }
  /// Ends the connection politely: asks for a restart so the server waits for the next client.
  void close() { this->inner().close(); }
  [[nodiscard]] const Sensors& sensors() const noexcept { return this->inner().sensors(); }
  [[nodiscard]] double distance_raced() const noexcept { return this->inner().distance_raced(); }
  [[nodiscard]] const std::vector<EpisodeSummary>& episode_log() const noexcept { return this->inner().episode_log(); }
};

static_assert(Env<ScrClientEnv<float>>, "ScrClientEnv<float> must model mapg::Env");

}  // namespace mapg::torcs
