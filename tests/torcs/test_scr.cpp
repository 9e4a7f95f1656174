// The SCR protocol: message parsing (with fuzzing by random bytes), the sensor/action/init formats,
// and a server and a client talking over loopback — handshake, lockstep driving, restart, time-out, shutdown.
#include "torcs/scr_client_env.hpp"
#include "torcs/scr_protocol.hpp"
#include "torcs/scr_server.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

using namespace mapg::torcs;
using Catch::Matchers::Contains;

TEST_CASE("SCR messages parse into tagged groups", "[torcs][scr]") {
  const auto m = parse_scr_message(std::string("(angle 0.5)(track 1 2.5 -3e2) (gear 1.000)(steer +0.25)\n", 56) + '\0');
  REQUIRE(m.groups.size() == 4);
  CHECK(m.groups[0].tag == "angle");
  CHECK(m.groups[0].values == std::vector<double>{0.5});
  CHECK(m.groups[1].values == std::vector<double>{1, 2.5, -300});
  REQUIRE(m.find("steer") != nullptr);
  CHECK(m.find("steer")->values[0] == 0.25);
  CHECK(m.find("nosuch") == nullptr);
  CHECK(parse_scr_action(m).gear == 1);  // "1.000" reads as gear 1, as the server's int parse does
  CHECK(parse_scr_message("").groups.empty());
  CHECK(parse_scr_message("(meta)").groups[0].values.empty());
}

TEST_CASE("malformed SCR messages are rejected with the byte offset", "[torcs][scr]") {
  CHECK_THROWS_WITH(parse_scr_message("(angle 1"), Contains("is not closed"));
  CHECK_THROWS_WITH(parse_scr_message("angle 1"), Contains("at byte 0: expected '('"));
  CHECK_THROWS_WITH(parse_scr_message("(angle 1)x"), Contains("at byte 9"));
  CHECK_THROWS_WITH(parse_scr_message("(angle (x 2))"), Contains("cannot nest"));
  CHECK_THROWS_WITH(parse_scr_message("( 1)"), Contains("needs a tag"));
  CHECK_THROWS_WITH(parse_scr_message("(angle nan)"), Contains("not a finite number"));
  CHECK_THROWS_WITH(parse_scr_message("(angle 1e999)"), Contains("not a finite number"));
  CHECK_THROWS_WITH(parse_scr_message("(angle 1x)"), Contains("value '1x'"));
  CHECK_THROWS_WITH(parse_scr_message(std::string(70000, ' ')), Contains("exceeds"));
  std::string many;
  for (int i = 0; i < 65; ++i) many += "(a 1)";
  CHECK_THROWS_WITH(parse_scr_message(many), Contains("more than 64 groups"));
  // A sensor message missing an observation sensor, or with the wrong count.
  CHECK_THROWS_WITH(parse_scr_sensors(parse_scr_message("(angle 0)")), Contains("no 'track'"));
  std::string msg = format_scr_sensors(Sensors{});
  msg.replace(msg.find("(wheelSpinVel"), 13, "(wheelSpinVel 1");
  CHECK_THROWS_WITH(parse_scr_sensors(parse_scr_message(msg)), Contains("'wheelSpinVel' needs 4 values (got 5)"));
}

TEST_CASE("random bytes never crash the parser: it parses or throws mapg::Error", "[torcs][scr][fuzz]") {
  mapg::Rng rng(20240601);
  const std::string alphabet = "()  ()angletrack-+.e0123456789\0\xff\n";
  const std::string valid = format_scr_sensors(Sensors{}) + format_scr_action(ScrAction{});
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text;
    if (trial % 2 == 0) {  // random bytes, biased to the protocol's characters
      const auto n = mapg::uniform_index(rng, 120);
      for (std::uint64_t i = 0; i < n; ++i) {
        text.push_back(mapg::uniform01(rng) < 0.7 ? alphabet[mapg::uniform_index(rng, alphabet.size())]
                                                  : static_cast<char>(mapg::uniform_index(rng, 256)));
      }
    } else {  // a valid message, truncated and with a few bytes changed
      text = valid.substr(0, mapg::uniform_index(rng, valid.size() + 1));
      const auto flips = mapg::uniform_index(rng, 4);
      for (std::uint64_t k = 0; k < flips && !text.empty(); ++k) {
        text[mapg::uniform_index(rng, text.size())] = static_cast<char>(mapg::uniform_index(rng, 256));
      }
    }
    try {
      const auto m = parse_scr_message(text);
      ++parsed;
      for (const auto& g : m.groups) {
        REQUIRE_FALSE(g.tag.empty());
        for (const double v : g.values) REQUIRE(std::isfinite(v));
      }
      (void)parse_scr_action(m);  // never throws on a parsed message with sane sizes: or mapg::Error
    } catch (const mapg::Error&) {
      ++rejected;
    }
  }
  CHECK(parsed > 50);  // both outcomes happen
  CHECK(rejected > 500);
}

TEST_CASE("sensor and action messages survive a round trip", "[torcs][scr]") {
  Simulation sim(load_track("ridge", shipped_track_dir()));
  sim.place(200.0, 1.5);
  for (int i = 0; i < 100; ++i) sim.advance({0.05, 1.0, 0.0, 1}, 0.04, true);
  const Sensors s = sim.sensors();
  const Sensors r = parse_scr_sensors(parse_scr_message(format_scr_sensors(s) + '\0'));
  CHECK(r.angle == Approx(s.angle).epsilon(1e-5));
  CHECK(r.speed_x == Approx(s.speed_x).epsilon(1e-5));
  CHECK(r.speed_y == Approx(s.speed_y).epsilon(1e-5));
  CHECK(r.rpm == Approx(s.rpm).epsilon(1e-5));
  CHECK(r.dist_raced == Approx(s.dist_raced).epsilon(1e-5));
  CHECK(r.gear == s.gear);
  for (std::size_t i = 0; i < 19; ++i) CHECK(r.track[i] == Approx(s.track[i]).epsilon(1e-5));
  for (std::size_t i = 0; i < 4; ++i) CHECK(r.wheel_spin_vel[i] == Approx(s.wheel_spin_vel[i]).epsilon(1e-5));

  const ScrAction a{.accel = 0.75, .brake = 0.125, .clutch = 0, .gear = 3, .steer = -0.3333, .focus = 10, .meta = 0};
  const ScrAction b = parse_scr_action(parse_scr_message(format_scr_action(a)));
  CHECK(b.accel == a.accel);
  CHECK(b.brake == a.brake);
  CHECK(b.gear == 3);
  CHECK(b.steer == Approx(a.steer));
  CHECK(b.focus == 10);
  // Missing tags take SCR's defaults; out-of-range values are clamped; focus outside ±90 means none.
  const ScrAction d = parse_scr_action(parse_scr_message("(steer 4)(focus 120)"));
  CHECK(d.steer == 1.0);
  CHECK(d.gear == 1);
  CHECK(d.accel == 0.0);
  CHECK(d.focus == 360);
}

TEST_CASE("the init message carries the rangefinder angles", "[torcs][scr]") {
  const std::string init = format_scr_init("SCR", gym_torcs_track_angles);
  CHECK(init.rfind("SCR(init -45 -19", 0) == 0);
  CHECK(parse_scr_init(init) == gym_torcs_track_angles);
  CHECK(parse_scr_init("SCR-VIS(init 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19)").value()[18] == 19.0);
  CHECK(parse_scr_init("SCR(init 1 2)") == scr_default_track_angles);  // a bad init: the defaults
  CHECK(parse_scr_init("SCR") == scr_default_track_angles);
  CHECK_FALSE(parse_scr_init("XYZ(init 1)").has_value());
  CHECK_FALSE(parse_scr_init("SC").has_value());
}

namespace {

// A server on a thread, bound to loopback on a port the system picks; stopped and joined on scope exit.
struct ServerThread {
  ScrServer server;
  std::atomic<bool> stop{false};
  ScrServerReport report;
  std::thread thread;

  ServerThread(const std::string& track, ScrServerConfig config)
      : server(load_track(track, shipped_track_dir()), config), thread([this] { report = server.run(&stop); }) {}
  ~ServerThread() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  void join() {
    if (thread.joinable()) thread.join();
  }
};

ScrServerConfig loopback(double tick) {
  ScrServerConfig c;
  c.address = "127.0.0.1";
  c.port = 0;
  c.tick = tick;
  c.timeout_us = 2'000'000;  // lockstep: the test client always answers well within this
  c.idle_timeout = 20.0;     // bounds the test if the client never comes
  return c;
}

ScrClientConfig client_of(std::uint16_t port, double tick) {
  ScrClientConfig c;
  c.port = port;
  c.server_tick = tick;
  c.action_repeat = 1;
  c.reply_timeout = 5.0;
  c.identify_interval = 0.5;
  c.identify_attempts = 10;
  return c;
}

}  // namespace

TEST_CASE("over loopback the SCR client drives like the direct simulator, and restarts", "[torcs][scr][udp]") {
  ServerThread s("oval", loopback(0.04));
  ScrClientConfig config = client_of(s.server.port(), 0.04);
  config.rules.max_episode_steps = 1000;  // 40 s: one lap from the standing start takes 36.5 s
  ScrClientEnv<double> client(config);
  TorcsEnv<double> direct(load_track("oval", shipped_track_dir()), {.random_start = false});
  ScriptedDriver driver;
  mapg::Rng rng(1);
  auto first = client.reset(rng);
  direct.reset(rng);
  CHECK((first - observation_of<double>(direct.sensors())).cwiseAbs().maxCoeff() < 1e-5);
  for (int i = 0; i < 250; ++i) {
    const CarControl c = driver.drive(client.sensors());
    mapg::Vector<double> a(3);
    a << c.steer, c.accel, c.brake;
    const auto rc = client.step(a);
    const auto rd = direct.step(a);
    REQUIRE_FALSE(rc.done());
    REQUIRE_FALSE(rd.done());
  }
  INFO("distance raced over SCR " << client.distance_raced() << " m, direct " << direct.distance_raced() << " m");
  CHECK(client.distance_raced() > 300.0);
  CHECK(client.distance_raced() == Approx(direct.distance_raced()).epsilon(0.01));
  CHECK(client.sensors().speed_x == Approx(direct.sensors().speed_x).epsilon(0.01));
  // On to the step limit: the client counts the lap from the lap clock.
  mapg::Step<double> last;
  for (int i = 250; i < 1000 && !last.done(); ++i) {
    const CarControl c = driver.drive(client.sensors());
    mapg::Vector<double> a(3);
    a << c.steer, c.accel, c.brake;
    last = client.step(a);
  }
  CHECK(last.truncated);
  REQUIRE(client.episode_log().size() == 1);
  CHECK(client.episode_log()[0].laps == 1);
  CHECK(client.episode_log()[0].distance_raced > 1428.0);

  // reset: meta = 1, ***restart***, a fresh identification: the car is back at rest on the line.
  const auto again = client.reset(rng);
  CHECK(client.sensors().speed_x == Approx(0.0).margin(1e-6));
  CHECK(client.sensors().dist_raced == Approx(0.0).margin(1e-6));
  CHECK(again[20] == Approx(0.0).margin(1e-6));  // trackPos
  client.close();
  s.stop = true;
  s.join();
  CHECK(s.report.races == 2);
  CHECK(s.report.timeouts == 0);
  CHECK(s.report.malformed == 0);
}

TEST_CASE("a silent client: the server reuses its last action after the time-out", "[torcs][scr][udp]") {
  ScrServerConfig config = loopback(0.02);
  config.timeout_us = 5000;
  config.max_ticks = 40;
  ServerThread s("oval", config);
  UdpSocket raw;
  const auto server = UdpEndpoint::resolve("127.0.0.1", s.server.port());
  raw.send_to(format_scr_init("SCR", gym_torcs_track_angles), server);
  auto reply = raw.receive(std::chrono::seconds(5));
  REQUIRE(reply.has_value());
  CHECK(scr_trim(reply->data) == scr_identified);
  CHECK(reply->data.back() == '\0');  // server datagrams end with a NUL byte
  auto sensors = raw.receive(std::chrono::seconds(5));
  REQUIRE(sensors.has_value());
  raw.send_to("(accel 1)(gear 1)", server);  // one action, then silence
  double last_speed = -1.0;
  bool shutdown = false;
  int messages = 0;
  int moving_from = 0;  // the first message after the action took effect
  while (!shutdown && messages < 100) {
    auto d = raw.receive(std::chrono::seconds(5));
    REQUIRE(d.has_value());
    if (scr_trim(d->data) == scr_shutdown) {
      shutdown = true;
      break;
    }
    ++messages;
    const double speed = parse_scr_sensors(parse_scr_message(d->data)).speed_x;
    // On a loaded machine the action may miss the first ticks' time-outs; once it has arrived, the server reuses
    // it on every later tick, so the car gains speed on each one (without the reuse it would coast and slow).
    if (moving_from == 0 && speed > 0.0) moving_from = messages;
    if (moving_from != 0 && messages > moving_from) CHECK(speed > last_speed);
    last_speed = speed;
  }
  CHECK(shutdown);
  REQUIRE(moving_from != 0);
  CHECK(moving_from < messages - 10);  // ten ticks of reuse at least
  CHECK(messages == 39);
  s.join();
  CHECK(s.report.shutdown);
  CHECK(s.report.timeouts >= 38);
}

TEST_CASE("***shutdown*** truncates the client's episode and ends the race", "[torcs][scr][udp]") {
  ScrServerConfig config = loopback(0.04);
  config.max_ticks = 10;
  ServerThread s("oval", config);
  ScrClientEnv<float> client(client_of(s.server.port(), 0.04));
  mapg::Rng rng(2);
  client.reset(rng);
  mapg::Vector<float> a(3);
  a << 0.0f, 1.0f, 0.0f;
  int steps = 0;
  mapg::Step<float> r;
  do {
    r = client.step(a);
  } while (!r.done() && ++steps < 50);
  CHECK(r.truncated);
  CHECK(steps == 9);  // the 10th message is ***shutdown***
  REQUIRE(client.episode_log().size() == 1);
  CHECK(client.episode_log()[0].distance_raced > 0.0);
  CHECK_THROWS_WITH(client.reset(rng), Contains("***shutdown***"));
  s.join();
  CHECK(s.report.shutdown);
}

TEST_CASE("a client with no server gives up with a clear error", "[torcs][scr][udp]") {
  UdpSocket unused;  // a bound port nobody answers on
  unused.bind("127.0.0.1", 0);
  ScrClientConfig c = client_of(unused.local_port(), 0.02);
  c.identify_interval = 0.05;
  c.identify_attempts = 3;
  ScrClientEnv<float> client(c);
  mapg::Rng rng(3);
  CHECK_THROWS_WITH(client.reset(rng), Contains("no ***identified***") && Contains("after 3 attempts"));
}
