// The car against TORCS car1-trb1's facts: inertia, tyre and engine curves, the gearbox rule, and the
// straight-line top speed and braking distance against the kinematics the facts imply.
#include "torcs/car.hpp"
#include "torcs/simulation.hpp"
#include "torcs/track.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace mapg::torcs;

namespace {
// A 40 km straight with wide ends, for straight-line runs.
Track drag_strip() {
  return Track::parse("track 1\nname strip\nwidth 20\nstraight 40000\nleft 500 180\nstraight 40000\nleft 500 180\n");
}
}  // namespace

TEST_CASE("car1-trb1's derived numbers", "[torcs][car]") {
  const CarParams p;
  CHECK(p.yaw_inertia() == Approx(1575).epsilon(0.002));  // m (w² + 0.62 l²) / 12
  CHECK(p.wheelbase() == Approx(2.64));
  CHECK(p.tyre_c() == Approx(1.41).epsilon(0.002));
  CHECK(p.tyre_b() == Approx(14.2).epsilon(0.002));
  CHECK(p.drag == Approx(0.427).epsilon(0.002));
}

TEST_CASE("the magic formula rises steeply, peaks, then falls to the sliding value", "[torcs][car]") {
  const CarParams p;
  CHECK(magic_formula(p, 0.0) == 0.0);
  // Initial slope B·C = Ca = 20.
  CHECK(magic_formula(p, 1e-5) / 1e-5 == Approx(20.0).epsilon(1e-3));
  double peak = 0.0, peak_slip = 0.0;
  for (double s = 0.0; s <= 1.5; s += 0.001) {
    if (magic_formula(p, s) > peak) {
      peak = magic_formula(p, s);
      peak_slip = s;
    }
  }
  CHECK(peak == Approx(1.0).margin(1e-4));  // sin reaches 1
  // The peak is where C atan(x) = π/2, x = B s (1 − E) + E atan(B s): found by bisection here.
  double lo = 0.0, hi = 1.5;
  for (int i = 0; i < 60; ++i) {
    const double s = (lo + hi) / 2;
    const double x = p.tyre_b() * s * (1 - p.tyre_elasticity) + p.tyre_elasticity * std::atan(p.tyre_b() * s);
    (p.tyre_c() * std::atan(x) < std::numbers::pi / 2 ? lo : hi) = s;
  }
  CHECK(peak_slip == Approx(lo).margin(0.002));
  // Locked wheel: sin(C atan(B(1−E) + E atan B)) by hand, 0.928.
  CHECK(magic_formula(p, 1.0) == Approx(std::sin(1.4097 * std::atan(14.19 * 0.3 + 0.7 * std::atan(14.19)))).epsilon(1e-3));
  CHECK(magic_formula(p, 3.0) == magic_formula(p, 1.5));  // slip capped at 1.5
  // Load sensitivity: more load, less mu per newton; at zero load lfMax.
  CHECK(load_factor(p, 0.0, 3000) == Approx(1.6));
  CHECK(load_factor(p, 6000, 3000) < load_factor(p, 3000, 3000));
  CHECK(load_factor(p, 3000, 3000) == Approx(0.8 + 0.8 * std::exp(-0.5 / 1.2)));
}

TEST_CASE("the engine follows the torque table and cuts at the limiter", "[torcs][car]") {
  const CarParams p;
  CHECK(engine_torque(p, 0) == 100);
  CHECK(engine_torque(p, 8000) == 483);
  CHECK(engine_torque(p, 8500) == Approx((483 + 415) / 2.0));
  CHECK(engine_torque(p, 3500) == Approx((280 + 350) / 2.0));
  CHECK(engine_torque(p, 9151) > 400);
  CHECK(engine_torque(p, 9152) == 0.0);
}

TEST_CASE("the automatic gearbox shifts up at the limiter and down without hunting", "[torcs][car]") {
  const CarParams p;
  CHECK(automatic_gear(p, 0, 900) == 1);
  CHECK(automatic_gear(p, 1, 9000) == 1);
  CHECK(automatic_gear(p, 1, 9120) == 2);
  CHECK(automatic_gear(p, 6, 9500) == 6);
  CHECK(automatic_gear(p, 3, 5000) == 2);
  // Right after an upshift at 9100 rpm the lower gear would turn 9100 rpm again: no downshift.
  const double after = 9100 * p.gear_ratio[2] / p.gear_ratio[1];
  CHECK(automatic_gear(p, 3, after) == 3);
}

TEST_CASE("straight-line top speed matches the kinematic top speed in 6th at the limiter", "[torcs][car]") {
  Simulation sim(drag_strip());
  sim.place(0.0, 0.0);
  double top = 0.0;
  for (int i = 0; i < 70 * 25; ++i) {
    sim.advance({0.0, 1.0, 0.0, 1}, 0.04, true);
    top = std::max(top, sim.speed() * 3.6);
  }
  const CarParams p;
  const double kinematic = p.rpm_limiter * Car::rpm_to_rad / (p.gear_ratio[5] * p.final_ratio) * p.rear_wheel_radius * 3.6;
  CHECK(kinematic == Approx(326.2).epsilon(0.001));
  std::printf("top speed %.1f km/h (kinematic %.1f km/h)\n", top, kinematic);
  CHECK(top == Approx(kinematic).epsilon(0.10));
  CHECK(sim.car().state().gear == 6);
  CHECK(std::abs(sim.position().to_middle) < 0.5);  // it went straight
}

TEST_CASE("braking distance matches the locked-wheel kinematics of the facts", "[torcs][car]") {
  const CarParams p;
  for (const double v0_kmh : {100.0, 200.0}) {
    Simulation sim(drag_strip());
    sim.place(0.0, 0.0);
    while (sim.speed() * 3.6 < v0_kmh) sim.advance({0.0, 1.0, 0.0, 1}, 0.002, true);
    const double v0 = sim.speed();
    const double x0 = sim.car().state().x;
    int guard = 0;
    while (sim.speed() > 0.2 && ++guard < 100000) sim.advance({0.0, 0.0, 1.0, sim.car().state().gear}, 0.002, false);
    const double distance = sim.car().state().x - x0;

    // Point-mass kinematics of the facts: all four tyres sliding (slip 1) on asphalt (friction 1.2),
    // mu at the mean wheel load, plus drag, downforce and rolling resistance.
    const double m = p.mass, g = p.gravity, lift = p.front_lift + p.rear_lift;
    double v = v0, x = 0.0;
    const double dt = 1e-4;
    while (v > 0.2) {
      const double load = m * g + lift * v * v;
      const double mu = p.tyre_mu * 1.2 * magic_formula(p, 1.0) * load_factor(p, load / 4, m * g / 4);
      const double decel = (mu * load + p.drag * v * v + p.rolling_resistance * load) / m;
      x += v * dt;
      v -= decel * dt;
    }
    std::printf("braking from %.0f km/h: %.1f m (kinematics %.1f m)\n", v0 * 3.6, distance, x);
    CHECK(distance == Approx(x).epsilon(0.10));
  }
}

TEST_CASE("full lock at low speed turns the car in a circle to the left", "[torcs][car]") {
  Simulation sim(drag_strip());
  sim.place(100.0, 0.0);
  for (int i = 0; i < 100; ++i) sim.advance({1.0, 0.3, 0.0, 1}, 0.04, true);
  const auto& s = sim.car().state();
  CHECK(s.yaw_rate > 0.1);  // left = counter-clockwise
  CHECK(s.y > 0.0);
  CHECK(s.steer_angle == Approx(CarParams{}.steer_lock));
}
