#pragma once
// One car on one track: the physics loop (0.002 s substeps), the race bookkeeping (laps, distance raced)
// and the SCR sensors (SCR manual Tables 1–2), shared by the TorcsEnv and the SCR server.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "torcs/car.hpp"
#include "torcs/track.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

namespace mapg::torcs {

/// The 19 rangefinder angles (degrees) the gym_torcs / DDPG-Keras-Torcs client asks for in its init string.
inline constexpr std::array<double, 19> gym_torcs_track_angles{-45, -19, -12, -7, -4, -2.5, -1.7, -1, -0.5, 0,
                                                                0.5, 1,   1.7, 2.5, 4,  7,    12,   19, 45};
/// The SCR server's default angles: −90..90 every 10°.
inline constexpr std::array<double, 19> scr_default_track_angles{-90, -80, -70, -60, -50, -40, -30, -20, -10, 0,
                                                                  10,  20,  30,  40,  50,  60,  70,  80,  90};

/// The 19 rangefinder angles as a setting, with the doc of its owner (the env, the SCR client, the scripted
/// driver): each in [−180, 180] degrees.
template <class Angles>
Setting<Angles> track_angles_setting(Angles& angles, std::string_view doc) {
  return Setting("track_angles", angles, doc).at_least(-180).at_most(180);
}

/// The SCR sensor values, in SCR's units (km/h, m, rad, rad/s). Angles of the rangefinders follow the SCR
/// manual: they span clockwise, so a negative angle looks to the left of the car's axis.
struct Sensors {
  double angle = 0.0;            ///< rad, track axis direction minus car heading, in [−π, π)
  double cur_lap_time = 0.0;     ///< s
  double damage = 0.0;
  double dist_from_start = 0.0;  ///< m along the centre line from the start line
  double dist_raced = 0.0;       ///< m, signed: driving backwards decreases it
  double fuel = 94.0;            ///< l (fuel is not consumed: TORCS's -nofuel)
  int gear = 1;
  double last_lap_time = 0.0;    ///< s
  std::array<double, 36> opponents{};  ///< m; no opponents, so all at the 200 m range
  int race_pos = 1;
  double rpm = 0.0;              ///< SCR's value: engine speed in rad/s times 10 (≈ 1.047 × rpm)
  double speed_x = 0.0, speed_y = 0.0, speed_z = 0.0;  ///< km/h, car frame (y to the left)
  std::array<double, 19> track{};  ///< m to the track edge; all −1 off track
  double track_pos = 0.0;        ///< +1 left edge, −1 right edge, |.| > 1 off track
  std::array<double, 4> wheel_spin_vel{};  ///< rad/s, FR FL RR RL
  double z = 0.0;                ///< m, CG above the track
  std::array<double, 5> focus{-1, -1, -1, -1, -1};  ///< m, or −1 when not available
};

/// Settings of the physics loop and the sensors. `describe` covers the physics and the range; the rangefinders'
/// angles are described by the config that sets them (TorcsEnvConfig; an SCR server takes its client's).
struct SimulationConfig {
  double substep = 0.002;               ///< s, TORCS's RCM_MAX_DT_SIMU
  double off_track_friction = 0.4;      ///< surface friction beside the track (grass)
  double sensor_range = 200.0;          ///< m, rangefinder range (SCR "2010")
  std::array<double, 19> track_angles = gym_torcs_track_angles;  ///< degrees

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("substep", self.substep, "s per physics step (TORCS's RCM_MAX_DT_SIMU)").above(0).at_most(0.01));
    visit(Setting("off_track_friction", self.off_track_friction, "surface friction beside the track (grass)")
              .above(0));
    visit(Setting("sensor_range", self.sensor_range, "m, range of the rangefinders").above(0));
  }

  void validate(std::string_view name = "torcs.SimulationConfig") const {
    check_settings(*this, name);
    track_angles_setting(track_angles, "").check(std::string(name) + ".track_angles");
  }
};

/// A car on a track with TORCS's race bookkeeping. `place` it, `advance` it with a control for a period,
/// read `sensors()`. Used by TorcsEnv (one control step per env step) and by the SCR server (one per tick).
class Simulation {
public:
  Simulation(Track track, SimulationConfig config = {}, CarParams car = {})
      : track_(std::move(track)), config_(config), car_(car) {
    config_.validate();
    place(0.0, 0.0);
  }

  [[nodiscard]] const Track& track() const noexcept { return track_; }
  [[nodiscard]] const Car& car() const noexcept { return car_; }
  [[nodiscard]] Car& car() noexcept { return car_; }
  [[nodiscard]] const SimulationConfig& config() const noexcept { return config_; }
  void set_track_angles(const std::array<double, 19>& angles) { config_.track_angles = angles; }

  /// Puts the car at rest on the centre line plus `to_middle` (m, + left) at `distance` from the start,
  /// facing along the track, and restarts the race clock and the distance raced.
  void place(double distance, double to_middle) {
    const CentrePoint c = track_.point_at(distance);
    car_.place(c.x - std::sin(c.heading) * to_middle, c.y + std::cos(c.heading) * to_middle, c.heading);
    position_ = track_.locate(car_.state().x, car_.state().y);
    time_ = lap_time_ = last_lap_time_ = distance_raced_ = 0.0;
    laps_ = 0;
    since_focus_ = 1e9;
  }

  /// Runs the physics for `duration` seconds (whole substeps) with control `c`; when `automatic_gearbox`,
  /// the gearbox picks the gear first, else `c.gear` is engaged.
  void advance(const CarControl& c, double duration, bool automatic_gearbox) {
    CarControl control = c;
    control.steer = std::clamp(c.steer, -1.0, 1.0);
    control.accel = std::clamp(c.accel, 0.0, 1.0);
    control.brake = std::clamp(c.brake, 0.0, 1.0);
    const CarState& s = car_.state();
    if (automatic_gearbox) {
      if (s.shift_left <= 0.0) car_.select_gear(car_.automatic_gear(s.gear, s.engine_speed / Car::rpm_to_rad));
    } else {
      car_.select_gear(c.gear);
    }
    const int substeps = std::max(1, static_cast<int>(std::lround(duration / config_.substep)));
    for (int k = 0; k < substeps; ++k) {
      const double friction = std::abs(position_.to_middle) > track_.width() / 2.0 ? config_.off_track_friction
                                                                                 : position_.friction;
      car_.substep(control, friction, config_.substep);
      const TrackPosition next = track_.locate(car_.state().x, car_.state().y);
      double delta = next.distance - position_.distance;  // SCR's ±length correction for the line crossing
      if (delta > track_.length() / 2.0) delta -= track_.length();
      if (delta < -track_.length() / 2.0) delta += track_.length();
      distance_raced_ += delta;
      time_ += config_.substep;
      lap_time_ += config_.substep;
      since_focus_ += config_.substep;
      if (delta > 0.0 && next.distance < position_.distance) {  // crossed the line forwards
        ++laps_;
        last_lap_time_ = lap_time_;
        lap_time_ = 0.0;
      }
      position_ = next;
      const CarState& st = car_.state();
      if (!std::isfinite(st.x) || !std::isfinite(st.y) || !std::isfinite(st.vx) || !std::isfinite(st.yaw_rate)) {
        fail("torcs.Simulation", "the car's state became non-finite at t = ", time_, " s");
      }
    }
  }

  [[nodiscard]] const TrackPosition& position() const noexcept { return position_; }
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] double distance_raced() const noexcept { return distance_raced_; }
  [[nodiscard]] int laps() const noexcept { return laps_; }
  [[nodiscard]] double speed() const noexcept { return std::hypot(car_.state().vx, car_.state().vy); }
  [[nodiscard]] bool off_track() const noexcept { return std::abs(position_.to_middle) > track_.width() / 2.0; }

  /// The SCR sensors now. `focus_degrees` in [−90, 90] asks for the 5 focus rangefinders, which SCR
  /// delivers at most once per simulated second (else, off track or out of range, they read −1).
  [[nodiscard]] Sensors sensors(double focus_degrees = 360.0) {
    const CarState& s = car_.state();
    Sensors out;
    out.angle = detail::wrap_angle(position_.axis_heading - s.yaw);
    out.cur_lap_time = lap_time_;
    out.dist_from_start = position_.distance;
    out.dist_raced = distance_raced_;
    out.gear = s.gear;
    out.last_lap_time = last_lap_time_;
    out.opponents.fill(config_.sensor_range);
    out.rpm = s.engine_speed * 10.0;
    out.speed_x = s.vx * 3.6;
    out.speed_y = s.vy * 3.6;
    out.track_pos = position_.to_middle / (track_.width() / 2.0);
    out.wheel_spin_vel = s.spin;
    out.z = car_.params().cg_height;
    const bool off = std::abs(out.track_pos) > 1.0;
    constexpr double degree = std::numbers::pi / 180.0;
    for (std::size_t i = 0; i < out.track.size(); ++i) {
      out.track[i] = off ? -1.0
                         : track_.edge_distance(s.x, s.y, s.yaw - config_.track_angles[i] * degree,
                                                config_.sensor_range);
    }
    if (!off && focus_degrees >= -90.0 && focus_degrees <= 90.0 && since_focus_ >= 1.0) {
      for (int i = 0; i < 5; ++i) {
        out.focus[static_cast<std::size_t>(i)] =
            track_.edge_distance(s.x, s.y, s.yaw - (focus_degrees + i - 2) * degree, config_.sensor_range);
      }
      since_focus_ = 0.0;
    }
    return out;
  }

private:
  Track track_;
  SimulationConfig config_;
  Car car_;
  TrackPosition position_{};
  double time_ = 0.0, lap_time_ = 0.0, last_lap_time_ = 0.0, distance_raced_ = 0.0, since_focus_ = 0.0;
  int laps_ = 0;
};

namespace detail {

/// `config` after its validate() has passed: for the constructors that build a Simulation from a config's parts
/// (TorcsCore, ScrServer), so that a bad setting is reported by its name before the car or the track see it.
template <class Config>
const Config& validated(const Config& config) {
  config.validate();
  return config;
}

}  // namespace detail

/// Progress along the track axis in km/h from SCR sensors: v·cos α with α the angle between the velocity
/// and the axis (thesis §5.1.2). In the car frame the axis points at `angle`, so v·cos α = vx cos θ + vy sin θ.
/// Not SCR's `angle`, which is the heading's angle to the axis; gym_torcs uses speedX·cos(angle).
inline double progress_kmh(const Sensors& s) {
  return s.speed_x * std::cos(s.angle) + s.speed_y * std::sin(s.angle);
}

}  // namespace mapg::torcs
