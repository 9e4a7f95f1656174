#pragma once
// The car: a planar four-wheel dynamic model with TORCS car1-trb1's numbers (mass, yaw inertia, axles,
// Pacejka combined-slip tyres with load sensitivity, engine torque curve, gearbox, brakes, drag).

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

namespace mapg::torcs {

/// The numbers of the car. Defaults are TORCS car1-trb1 (the car scr_server drives); the few TORCS does not
/// state in the car file are marked "assumed" and listed in docs/torcs.md.
struct CarParams {
  double mass = 1150.0;          ///< kg
  double length = 4.52;          ///< m
  double width = 1.94;           ///< m
  double cg_height = 0.25;       ///< m, for load transfer
  double front_weight = 0.52;    ///< share of the static weight on the front axle
  double inertia_k = 0.62;       ///< mass repartition coefficient: Izz = m (w² + k l²) / 12 (simuv2 car.cpp)
  double front_axle_x = 1.22;    ///< m ahead of the CG
  double rear_axle_x = -1.42;    ///< m
  double front_half_track = 0.84, rear_half_track = 0.80;  ///< m, wheel y
  double front_wheel_radius = 0.3306, rear_wheel_radius = 0.3276;  ///< m (255/40 R18, 330/30 R18)
  double wheel_inertia = 1.2;    ///< kg·m² per wheel (assumed)
  // Tyres (simuv2 wheel.cpp).
  double tyre_mu = 1.6;
  double tyre_stiffness = 20.0;         ///< Ca
  double tyre_dynamic_friction = 0.8;   ///< sets C = 2 − (2/π) asin(dynamic friction)
  double tyre_elasticity = 0.7;         ///< E
  double load_min = 0.8, load_max = 1.6, load_k = -0.5;  ///< load sensitivity lfMin, lfMax, lfK (lfK assumed)
  double rolling_resistance = 0.02;     ///< × Fz
  double slip_speed_floor = 2.0;        ///< m/s; slips divide by max(|v|, this) so a car at rest is not singular
  // Engine and drivetrain.
  std::array<double, 11> torque_curve{100, 160, 190, 280, 350, 405, 443, 465, 483, 415, 360};  ///< N·m at 0..10000 rpm
  double rpm_limiter = 9152.0, rpm_tickover = 900.0, rpm_max = 10000.0;
  double engine_inertia = 0.15;       ///< kg·m² (assumed)
  double clutch_rpm = 4000.0;         ///< full pedal revs the engine to this while the clutch slips at launch (assumed)
  double engine_brake = 30.0;         ///< N·m at the limiter with the pedal up, linear in rpm (assumed)
  std::array<double, 6> gear_ratio{3.0, 1.9, 1.4, 1.1, 0.9, 0.77};
  double reverse_ratio = -2.0;
  double gear_efficiency = 0.95;      ///< per gear (car1-trb1: 0.94–0.983)
  double final_ratio = 4.5, final_efficiency = 0.9625;
  double shift_time = 0.15;           ///< s without drive while a gear changes
  double shift_up_rpm = 9100.0;       ///< automatic gearbox: up just below the limiter (max power)
  double shift_down_rpm = 8600.0;     ///< down when the lower gear would still turn below this
  // Brakes: torque per wheel = pressure · share · piston area · pad mu · disc radius.
  double brake_pressure = 29e6;       ///< Pa at full pedal
  double brake_front_share = 0.54;
  double front_disc_radius = 0.19, rear_disc_radius = 0.165;     ///< m (380 / 330 mm discs)
  double front_piston_area = 50e-4, rear_piston_area = 25e-4;    ///< m²
  double pad_mu = 0.4;
  // Steering and aerodynamics.
  double steer_lock = 0.366519;       ///< rad (21°): steer ±1 turns the front wheels this far
  double steer_speed = 2.0 * std::numbers::pi;  ///< rad/s (360°/s)
  double drag = 0.645 * 0.345 * 1.92; ///< N/(m/s)², simuv2 aero.cpp: 0.645 Cx A
  double front_lift = 0.69, rear_lift = 0.7;   ///< downforce per axle Clift·v² N (assumed: Clift used as N/(m/s)²)
  double gravity = 9.81;

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("mass", self.mass, "kg").above(0));
    visit(Setting("length", self.length, "m, for the yaw inertia").above(0));
    visit(Setting("width", self.width, "m, for the yaw inertia").above(0));
    visit(Setting("cg_height", self.cg_height, "m, centre of gravity above the ground, for load transfer").at_least(0));
    visit(Setting("front_weight", self.front_weight, "share of the static weight on the front axle").above(0).below(1));
    visit(Setting("inertia_k", self.inertia_k, "mass repartition: yaw inertia = mass (width^2 + k length^2) / 12")
              .above(0));
    visit(Setting("front_axle_x", self.front_axle_x, "m, front axle ahead of the CG").above(0));
    visit(Setting("rear_axle_x", self.rear_axle_x, "m, rear axle from the CG (behind it: negative)").below(0));
    visit(Setting("front_half_track", self.front_half_track, "m, front wheels' distance from the axis").above(0));
    visit(Setting("rear_half_track", self.rear_half_track, "m, rear wheels' distance from the axis").above(0));
    visit(Setting("front_wheel_radius", self.front_wheel_radius, "m").above(0));
    visit(Setting("rear_wheel_radius", self.rear_wheel_radius, "m").above(0));
    visit(Setting("wheel_inertia", self.wheel_inertia, "kg m^2 per wheel (assumed)").above(0));
    visit(Setting("tyre_mu", self.tyre_mu, "tyre friction coefficient").above(0));
    visit(Setting("tyre_stiffness", self.tyre_stiffness, "magic formula stiffness Ca").above(0));
    visit(Setting("tyre_dynamic_friction", self.tyre_dynamic_friction,
                  "sets the magic formula's shape C = 2 - (2/pi) asin(this)")
              .above(0)
              .at_most(1));
    visit(Setting("tyre_elasticity", self.tyre_elasticity, "magic formula curvature E").at_most(1));
    visit(Setting("load_min", self.load_min, "load sensitivity: lowest tyre mu factor (lfMin)").above(0));
    visit(Setting("load_max", self.load_max, "load sensitivity: highest tyre mu factor (lfMax)").above(0));
    visit(Setting("load_k", self.load_k, "load sensitivity: exponent per operating load (lfK, assumed)"));
    visit(Setting("rolling_resistance", self.rolling_resistance, "rolling resistance force per unit of load")
              .at_least(0));
    visit(Setting("slip_speed_floor", self.slip_speed_floor, "m/s; slips divide by max(|v|, this)").above(0));
    visit(Setting("torque_curve", self.torque_curve, "N m at full throttle at 0, 1000, ..., 10000 rpm").at_least(0));
    visit(Setting("rpm_limiter", self.rpm_limiter, "rpm where the engine cuts its torque").above(0));
    visit(Setting("rpm_tickover", self.rpm_tickover, "rpm of the idling engine").above(0));
    visit(Setting("rpm_max", self.rpm_max, "rpm where the torque curve ends").above(0));
    visit(Setting("engine_inertia", self.engine_inertia, "kg m^2 (assumed)").above(0));
    visit(Setting("clutch_rpm", self.clutch_rpm, "rpm a full pedal revs the engine to while the clutch slips at launch "
                                                 "(assumed)")
              .above(0));
    visit(Setting("engine_brake", self.engine_brake, "N m at the limiter with the pedal up, linear in rpm (assumed)")
              .at_least(0));
    visit(Setting("gear_ratio", self.gear_ratio, "ratios of gears 1 to 6").above(0));
    visit(Setting("reverse_ratio", self.reverse_ratio, "ratio of the reverse gear").below(0));
    visit(Setting("gear_efficiency", self.gear_efficiency, "efficiency of every gear").above(0).at_most(1));
    visit(Setting("final_ratio", self.final_ratio, "final drive ratio").above(0));
    visit(Setting("final_efficiency", self.final_efficiency, "final drive efficiency").above(0).at_most(1));
    visit(Setting("shift_time", self.shift_time, "s without drive while a gear changes").at_least(0));
    visit(Setting("shift_up_rpm", self.shift_up_rpm, "automatic gearbox: up above this rpm").above(0));
    visit(Setting("shift_down_rpm", self.shift_down_rpm, "automatic gearbox: down when the lower gear stays below this "
                                                         "rpm")
              .above(0));
    visit(Setting("brake_pressure", self.brake_pressure, "Pa at full pedal").at_least(0));
    visit(Setting("brake_front_share", self.brake_front_share, "share of the brake pressure on the front wheels")
              .at_least(0)
              .at_most(1));
    visit(Setting("front_disc_radius", self.front_disc_radius, "m").above(0));
    visit(Setting("rear_disc_radius", self.rear_disc_radius, "m").above(0));
    visit(Setting("front_piston_area", self.front_piston_area, "m^2").above(0));
    visit(Setting("rear_piston_area", self.rear_piston_area, "m^2").above(0));
    visit(Setting("pad_mu", self.pad_mu, "brake pad friction coefficient").at_least(0));
    visit(Setting("steer_lock", self.steer_lock, "rad the front wheels turn at steer +-1").above(0));
    visit(Setting("steer_speed", self.steer_speed, "rad/s the front wheels turn at most").above(0));
    visit(Setting("drag", self.drag, "N/(m/s)^2 of air drag (0.645 Cx A)").at_least(0));
    visit(Setting("front_lift", self.front_lift, "N/(m/s)^2 of downforce on the front axle (assumed)").at_least(0));
    visit(Setting("rear_lift", self.rear_lift, "N/(m/s)^2 of downforce on the rear axle (assumed)").at_least(0));
    visit(Setting("gravity", self.gravity, "m/s^2").above(0));
  }

  /// Throws mapg::Error naming `name.field` for a value out of its bounds or numbers that do not fit together.
  void validate(std::string_view name = "torcs.CarParams") const {
    check_settings(*this, name);
    const std::string where(name);
    if (!(rpm_tickover < rpm_limiter)) {
      fail(where + ".rpm_tickover", "must be below rpm_limiter = ", rpm_limiter, " (got ", rpm_tickover, ")");
    }
    if (!(shift_down_rpm < shift_up_rpm)) {
      fail(where + ".shift_down_rpm", "must be below shift_up_rpm = ", shift_up_rpm, " (got ", shift_down_rpm, ")");
    }
    if (!(load_min <= load_max)) {
      fail(where + ".load_min", "must be at most load_max = ", load_max, " (got ", load_min, ")");
    }
  }

  [[nodiscard]] double yaw_inertia() const noexcept {
    return mass * (width * width + inertia_k * length * length) / 12.0;
  }
  [[nodiscard]] double wheelbase() const noexcept { return front_axle_x - rear_axle_x; }
  /// The magic formula's shape C and stiffness B from the car file's numbers.
  [[nodiscard]] double tyre_c() const noexcept {
    return 2.0 - 2.0 / std::numbers::pi * std::asin(tyre_dynamic_friction);
  }
  [[nodiscard]] double tyre_b() const noexcept { return tyre_stiffness / tyre_c(); }
};

/// The magic formula of simuv2: F/(Fz μ) = sin(C atan(B s (1 − E) + E atan(B s))), slip magnitude s capped at 1.5.
inline double magic_formula(const CarParams& p, double slip) {
  const double s = std::min(std::abs(slip), 1.5);
  const double b = p.tyre_b(), c = p.tyre_c(), e = p.tyre_elasticity;
  return std::sin(c * std::atan(b * s * (1.0 - e) + e * std::atan(b * s)));
}

/// Load sensitivity: the tyre mu factor lfMin + (lfMax − lfMin) exp(lfK Fz / opLoad), opLoad 1.2 × static load.
inline double load_factor(const CarParams& p, double load, double static_load) {
  return p.load_min + (p.load_max - p.load_min) * std::exp(p.load_k * load / (1.2 * static_load));
}

/// Engine torque at full throttle (N·m) at `rpm`, linear in the car file's table; 0 at and above the limiter.
inline double engine_torque(const CarParams& p, double rpm) {
  if (rpm >= p.rpm_limiter) return 0.0;
  const double x = std::clamp(rpm, 0.0, p.rpm_max) / 1000.0;
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(x), p.torque_curve.size() - 2);
  const double f = x - static_cast<double>(i);
  return p.torque_curve[i] * (1.0 - f) + p.torque_curve[i + 1] * f;
}

/// The automatic gearbox's rule, shared by the car and the SCR client (which sees only gear and rpm): up
/// above shift_up_rpm, down when the lower gear would turn below shift_down_rpm; from neutral or reverse to 1.
inline int automatic_gear(const CarParams& p, int gear, double engine_rpm) {
  if (gear < 1) return 1;
  if (gear < 6 && engine_rpm > p.shift_up_rpm) return gear + 1;
  if (gear > 1) {
    const double lower = engine_rpm * p.gear_ratio[static_cast<std::size_t>(gear - 2)] /
                         p.gear_ratio[static_cast<std::size_t>(gear - 1)];
    if (lower < p.shift_down_rpm) return gear - 1;
  }
  return gear;
}

/// The car's full state. Frames: world x, y, yaw CCW from +x; body velocities vx forward, vy to the left.
/// Wheels in TORCS order: 0 FR, 1 FL, 2 RR, 3 RL.
struct CarState {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;
  double ax = 0.0, ay = 0.0;      ///< body-frame acceleration of the last substep (for load transfer)
  std::array<double, 4> spin{};   ///< wheel spin rates, rad/s
  double steer_angle = 0.0;       ///< front wheel angle, rad, + left
  int gear = 1;                   ///< −1 reverse, 0 neutral, 1..6
  double shift_left = 0.0;        ///< s until the clutch closes after a change
  double engine_speed = 0.0;      ///< rad/s
};

/// What the driver does this control period: pedals in [0, 1], steer in [−1, 1] (+1 full left) and the
/// gear asked for (used when the car's gearbox is manual).
struct CarControl {
  double steer = 0.0, accel = 0.0, brake = 0.0;
  int gear = 1;
};

/// A car that `step`s by the physics substep on a surface of given friction. `Car` knows nothing of the
/// track: the caller passes the surface friction under the car each substep.
class Car {
public:
  explicit Car(CarParams params = {}) : p_(params) {
    p_.validate();
    const double w = p_.mass * p_.gravity;
    static_load_ = {w * p_.front_weight / 2, w * p_.front_weight / 2, w * (1 - p_.front_weight) / 2,
                    w * (1 - p_.front_weight) / 2};
    wheel_x_ = {p_.front_axle_x, p_.front_axle_x, p_.rear_axle_x, p_.rear_axle_x};
    wheel_y_ = {-p_.front_half_track, p_.front_half_track, -p_.rear_half_track, p_.rear_half_track};
    radius_ = {p_.front_wheel_radius, p_.front_wheel_radius, p_.rear_wheel_radius, p_.rear_wheel_radius};
  }

  [[nodiscard]] const CarParams& params() const noexcept { return p_; }
  [[nodiscard]] const CarState& state() const noexcept { return s_; }
  [[nodiscard]] CarState& state() noexcept { return s_; }

  /// Puts the car at rest at (x, y) heading `yaw`, in first gear with the engine at tickover.
  void place(double x, double y, double yaw) {
    s_ = CarState{};
    s_.x = x;
    s_.y = y;
    s_.yaw = yaw;
    s_.engine_speed = p_.rpm_tickover * rpm_to_rad;
  }

  /// The gear the automatic gearbox wants at the current engine speed.
  [[nodiscard]] int automatic_gear(int gear, double engine_rpm) const { return torcs::automatic_gear(p_, gear, engine_rpm); }

  /// Asks for gear `gear` (−1..6); a change opens the clutch for shift_time.
  void select_gear(int gear) {
    gear = std::clamp(gear, -1, 6);
    if (gear != s_.gear) {
      s_.gear = gear;
      s_.shift_left = p_.shift_time;
    }
  }

  /// One physics substep of `dt` seconds with the control `c` (pedals and steer already in range) on a
  /// surface whose friction multiplies the tyre mu.
  void substep(const CarControl& c, double surface_friction, double dt) {
    // Steering: the wheels turn towards the command at most steer_speed.
    const double target = c.steer * p_.steer_lock;
    const double max_turn = p_.steer_speed * dt;
    s_.steer_angle += std::clamp(target - s_.steer_angle, -max_turn, max_turn);
    const double cs = std::cos(s_.steer_angle), sn = std::sin(s_.steer_angle);

    // Loads: static + aero downforce + longitudinal and lateral transfer from the last substep.
    const double v2 = s_.vx * s_.vx + s_.vy * s_.vy;
    const double m = p_.mass;
    const double long_transfer = m * s_.ax * p_.cg_height / p_.wheelbase() / 2.0;  // per wheel
    std::array<double, 4> load{};
    for (int i = 0; i < 4; ++i) {
      const bool front = i < 2;
      const bool left = (i % 2) == 1;
      const double share = front ? p_.front_weight : 1.0 - p_.front_weight;
      const double half_track = front ? p_.front_half_track : p_.rear_half_track;
      const double lat_transfer = m * s_.ay * p_.cg_height * share / (2.0 * half_track);
      double fz = static_load_[i] + (front ? p_.front_lift : p_.rear_lift) * v2 / 2.0;
      fz += front ? -long_transfer : long_transfer;
      fz += left ? -lat_transfer : lat_transfer;
      load[i] = std::max(fz, 0.0);
    }

    // Drive: engine speed from the rear wheels; torque through gearbox and final drive, split evenly.
    const double ratio = drive_ratio();
    const bool coupled = s_.gear != 0 && s_.shift_left <= 0.0;
    const double wheel_speed = 0.5 * (s_.spin[2] + s_.spin[3]);
    const double tickover = p_.rpm_tickover * rpm_to_rad;
    // In gear the engine turns with the rear wheels, also while a shift is under way, so the rpm the
    // gearbox logic reads does not dip mid-shift.
    // Below clutch_rpm the clutch slips at launch: the engine revs with the pedal and passes its torque on.
    const double wheel_engine = std::abs(wheel_speed * ratio);
    const double launch = tickover + c.accel * (p_.clutch_rpm * rpm_to_rad - tickover);
    const bool slipping = s_.gear != 0 && wheel_engine < launch;
    double engine = s_.gear != 0 ? std::max(wheel_engine, launch) : tickover + c.accel * 600.0;
    engine = std::min(engine, p_.rpm_max * 1.2 * rpm_to_rad);
    s_.engine_speed = engine;
    double drive_torque = 0.0;  // at the axle, total
    if (coupled) {
      const double rpm = engine / rpm_to_rad;
      // Engine braking only through a closed clutch: a slipping one (at rest) passes no drag backwards.
      const double braking = slipping ? 0.0 : (1.0 - c.accel) * p_.engine_brake * rpm / p_.rpm_limiter;
      const double torque = c.accel * engine_torque(p_, rpm) - braking;
      drive_torque = torque * ratio * p_.gear_efficiency * p_.final_efficiency;
    }
    if (s_.shift_left > 0.0) s_.shift_left -= dt;
    const double engine_reflected = coupled && !slipping ? p_.engine_inertia * ratio * ratio / 2.0 : 0.0;

    const double front_brake =
        c.brake * p_.brake_pressure * p_.brake_front_share * p_.front_piston_area * p_.pad_mu * p_.front_disc_radius;
    const double rear_brake = c.brake * p_.brake_pressure * (1.0 - p_.brake_front_share) * p_.rear_piston_area *
                              p_.pad_mu * p_.rear_disc_radius;

    double fx_sum = 0.0, fy_sum = 0.0, moment = 0.0;
    for (int i = 0; i < 4; ++i) {
      const bool front = i < 2;
      // Velocity of the wheel centre in the body frame, then in the wheel frame.
      const double ux = s_.vx - s_.yaw_rate * wheel_y_[i];
      const double uy = s_.vy + s_.yaw_rate * wheel_x_[i];
      const double vl = front ? cs * ux + sn * uy : ux;
      const double vt = front ? -sn * ux + cs * uy : uy;
      const double r = radius_[i];
      const double mu = p_.tyre_mu * surface_friction * load_factor(p_, load[i], static_load_[i]) * load[i];

      double fx = 0.0, fy = 0.0;
      tyre_force(vl, vt, s_.spin[i], r, mu, fx, fy);
      // Wheel spin, semi-implicit: the tyre's longitudinal force stiffens fast with slip, so its slope
      // in the spin rate goes into the denominator (an explicit step would diverge at 0.002 s).
      const double h = 1e-3;
      double fx_h = 0.0, fy_h = 0.0;
      tyre_force(vl, vt, s_.spin[i] + h, r, mu, fx_h, fy_h);
      const double slope = std::max(0.0, (fx_h - fx) / h);  // dFx/dω ≥ 0
      const double inertia = p_.wheel_inertia + (front ? 0.0 : engine_reflected);
      const double drive = front ? 0.0 : drive_torque / 2.0;
      const double denominator = inertia + dt * r * slope;
      double spin = s_.spin[i] + dt * (drive - fx * r) / denominator;
      const double brake_step = dt * (front ? front_brake : rear_brake) / denominator;
      spin = spin > 0.0 ? std::max(0.0, spin - brake_step) : std::min(0.0, spin + brake_step);
      s_.spin[i] = spin;

      // Rolling resistance against the rolling direction, smooth through zero.
      fx -= p_.rolling_resistance * load[i] * std::tanh(vl / 0.5);
      const double bx = front ? cs * fx - sn * fy : fx;
      const double by = front ? sn * fx + cs * fy : fy;
      fx_sum += bx;
      fy_sum += by;
      moment += wheel_x_[i] * by - wheel_y_[i] * bx;
    }
    const double speed = std::sqrt(v2);
    if (speed > 1e-9) {
      const double drag = p_.drag * v2;
      fx_sum -= drag * s_.vx / speed;
      fy_sum -= drag * s_.vy / speed;
    }
    // Body: Newton–Euler in the rotating body frame, semi-implicit Euler.
    s_.ax = fx_sum / m;
    s_.ay = fy_sum / m;
    const double dvx = s_.ax + s_.yaw_rate * s_.vy;
    const double dvy = s_.ay - s_.yaw_rate * s_.vx;
    s_.vx += dt * dvx;
    s_.vy += dt * dvy;
    s_.yaw_rate += dt * moment / p_.yaw_inertia();
    s_.yaw += dt * s_.yaw_rate;
    const double cy = std::cos(s_.yaw), sy = std::sin(s_.yaw);
    s_.x += dt * (cy * s_.vx - sy * s_.vy);
    s_.y += dt * (sy * s_.vx + cy * s_.vy);
  }

  /// Overall ratio engine/rear wheels in the current gear (0 in neutral).
  [[nodiscard]] double drive_ratio() const noexcept {
    if (s_.gear == 0) return 0.0;
    const double g = s_.gear < 0 ? p_.reverse_ratio : p_.gear_ratio[static_cast<std::size_t>(s_.gear - 1)];
    return g * p_.final_ratio;
  }

  static constexpr double rpm_to_rad = 2.0 * std::numbers::pi / 60.0;

private:
  CarParams p_;
  CarState s_;
  std::array<double, 4> static_load_{}, wheel_x_{}, wheel_y_{}, radius_{};

  // Combined-slip tyre force in the wheel frame (simuv2 wheel.cpp): sx = (v − ωr)/|v|, sy = sin(slip angle).
  void tyre_force(double vl, double vt, double spin, double r, double mu_load, double& fx, double& fy) const {
    const double speed = std::max(std::hypot(vl, vt), p_.slip_speed_floor);
    const double sx = (vl - spin * r) / std::max(std::abs(vl), p_.slip_speed_floor);
    const double sy = vt / speed;
    const double s = std::hypot(sx, sy);
    if (s < 1e-12) {
      fx = fy = 0.0;
      return;
    }
    const double f = magic_formula(p_, s) * mu_load;
    fx = -f * sx / s;
    fy = -f * sy / s;
  }
};

}  // namespace mapg::torcs
