#pragma once
// A rule-based driver on the SCR sensors: steer to the track axis, pick a target speed from how far the
// track runs straight ahead, hold it with throttle and brake, and shift by rpm. The baseline and test driver.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "torcs/car.hpp"
#include "torcs/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>

namespace mapg::torcs {

/// Gains of the ScriptedDriver.
struct ScriptedDriverConfig {
  double axis_gain = 1.0;        ///< steer per rad of heading error (before dividing by the steer lock)
  double position_gain = 0.3;    ///< rad of steer per unit trackPos, back to the centre
  double decel = 9.0;            ///< m/s² the target speed assumes for braking towards the edge ahead
  double margin = 12.0;          ///< m kept before the edge ahead
  double min_speed = 12.0;       ///< m/s target speed however close the edge
  double max_speed = 90.0;       ///< m/s target speed cap
  double spin_limit = 6.0;       ///< m/s of rear wheel slip above which the throttle is cut (traction control)
  double steer_lock = 0.366519;  ///< rad, to turn an angle into a steer command
  std::array<double, 19> track_angles = gym_torcs_track_angles;  ///< the angles the sensors were set to

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("axis_gain", self.axis_gain, "rad of steer per rad of heading error").at_least(0));
    visit(Setting("position_gain", self.position_gain, "rad of steer per unit of trackPos, back to the centre")
              .at_least(0));
    visit(Setting("decel", self.decel, "m/s^2 of braking the target speed allows for before the edge ahead").above(0));
    visit(Setting("margin", self.margin, "m kept before the edge ahead").at_least(0));
    visit(Setting("min_speed", self.min_speed, "m/s, the lowest target speed").at_least(0));
    visit(Setting("max_speed", self.max_speed, "m/s, the highest target speed").above(0));
    visit(Setting("spin_limit", self.spin_limit, "m/s of rear wheel slip above which the throttle is cut").above(0));
    visit(Setting("steer_lock", self.steer_lock, "rad of wheel angle at steer +-1 (the car's)").above(0));
    visit(track_angles_setting(self.track_angles, "degrees the rangefinders were set to"));
  }

  void validate(std::string_view name = "torcs.ScriptedDriverConfig") const {
    check_settings(*this, name);
    if (!(min_speed <= max_speed)) {
      fail(std::string(name) + ".min_speed", "must be at most max_speed = ", max_speed, " (got ", min_speed, ")");
    }
  }
};

/// Drives from the SCR sensors alone, so it runs the same against TorcsEnv, the SCR server or a real TORCS.
/// `drive(sensors)` returns the control (steer, pedals and the gear of the automatic rule).
class ScriptedDriver {
public:
  explicit ScriptedDriver(ScriptedDriverConfig config = {}, CarParams car = {}) : c_(config), car_(car) {
    c_.validate();
    car_.validate();
  }

  [[nodiscard]] CarControl drive(const Sensors& s) const {
    CarControl out;
    const double steer_angle = c_.axis_gain * s.angle - c_.position_gain * s.track_pos;
    out.steer = std::clamp(steer_angle / c_.steer_lock, -1.0, 1.0);

    // Free road ahead: the longest of the rangefinders within ±20° of the axis.
    double ahead = 0.0;
    const auto& angles = c_.track_angles;
    for (std::size_t i = 0; i < s.track.size(); ++i) {
      if (std::abs(angles[i]) <= 20.0) ahead = std::max(ahead, s.track[i]);
    }
    const double target =
        std::clamp(std::sqrt(2.0 * c_.decel * std::max(0.0, ahead - c_.margin)), c_.min_speed, c_.max_speed);
    const double speed = s.speed_x / 3.6;
    if (speed < target) {
      out.accel = std::clamp((target - speed) / 3.0 + 0.2, 0.0, 1.0);
      const double front = 0.5 * (s.wheel_spin_vel[0] + s.wheel_spin_vel[1]) * car_.front_wheel_radius;
      const double rear = 0.5 * (s.wheel_spin_vel[2] + s.wheel_spin_vel[3]) * car_.rear_wheel_radius;
      if (rear - front > c_.spin_limit) out.accel = 0.0;
    } else {
      out.brake = std::clamp((speed - target) / 8.0, 0.0, 0.6);
    }
    out.gear = automatic_gear(car_, s.gear, s.rpm / 10.0 / Car::rpm_to_rad);
    return out;
  }

private:
  ScriptedDriverConfig c_;
  CarParams car_;
};

}  // namespace mapg::torcs
