// sim_bench: throughput of the TORCS-style simulator (examples/torcs) on this machine — physics substeps
// per second, sensor readings per second, TorcsEnv steps per second (with the real-time factor) on each
// shipped track, and SCR round trips per second over loopback. docs/torcs.md records the numbers.
//
//   sim_bench [--seconds S]        # S per timed window (default 1)

#include "torcs/scr_client_env.hpp"
#include "torcs/scr_server.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

using namespace mapg::torcs;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Calls `work()` (which does `unit` units) until `window` seconds pass; returns units per second.
template <class Work>
double rate(double window, double unit, Work&& work) {
  work();  // warm up
  const auto start = Clock::now();
  double done = 0.0;
  while (seconds_since(start) < window) {
    work();
    done += unit;
  }
  return done / seconds_since(start);
}

mapg::Vector<float> scripted(const ScriptedDriver& d, const Sensors& s) {
  const CarControl c = d.drive(s);
  mapg::Vector<float> a(3);
  a << static_cast<float>(c.steer), static_cast<float>(c.accel), static_cast<float>(c.brake);
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  double window = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      window = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: sim_bench [--seconds S]\n");
      return 2;
    }
  }
  try {
    const auto dir = shipped_track_dir();
    std::printf("sim_bench: one thread, %.1f s per window\n", window);
    for (const char* name : {"oval", "ridge", "canyon"}) {
      const Track track = load_track(name, dir);
      Simulation sensing(track);
      sensing.place(300.0, 1.0);
      volatile double sink = 0.0;
      const double readings = rate(window, 100.0, [&] {
        for (int k = 0; k < 100; ++k) sink = sink + sensing.sensors().track[9];
      });
      ScriptedDriver stepper;
      TorcsEnv<float> env(track, {.random_start = false});
      mapg::Rng rng(1);
      env.reset(rng);
      const double steps = rate(window, 100.0, [&] {
        for (int k = 0; k < 100; ++k) {
          if (env.step(scripted(stepper, env.sensors())).done()) env.reset(rng);
        }
      });
      Simulation bare(track);
      bare.place(0.0, 0.0);
      const double physics = rate(window, 1000.0, [&] {
        for (int k = 0; k < 1000; ++k) {
          bare.advance({0.0, 0.3, 0.0, 1}, 0.002, true);
          if (bare.off_track() || bare.speed() > 40.0) bare.place(0.0, 0.0);
        }
      });
      std::printf("%-7s %7.1f m, %2zu segments: %8.0f physics substeps/s (car + track lookup), %7.0f sensor readings/s "
                  "(19 rangefinders), %6.0f env steps/s (%.0fx real time at 0.04 s)\n",
                  name, track.length(), track.segments().size(), physics, readings, steps, steps * 0.04);
    }

    // SCR over loopback: a server thread and the client env in lockstep, one message each way per tick.
    ScrServerConfig config;
    config.address = "127.0.0.1";
    config.port = 0;
    config.tick = 0.02;
    config.idle_timeout = 10.0;
    ScrServer server(load_track("oval", dir), config);
    std::atomic<bool> stop{false};
    std::thread thread([&] { server.run(&stop); });
    ScrClientConfig client_config;
    client_config.port = server.port();
    client_config.action_repeat = 1;
    client_config.rules.max_episode_steps = 1 << 30;
    ScrClientEnv<float> client(client_config);
    mapg::Rng rng(2);
    client.reset(rng);
    ScriptedDriver driver;
    const double ticks = rate(window, 50.0, [&] {
      for (int k = 0; k < 50; ++k) {
        if (client.step(scripted(driver, client.sensors())).done()) client.reset(rng);
      }
    });
    client.close();
    stop = true;
    thread.join();
    std::printf("SCR over loopback: %.0f ticks/s (sensor message out, action back; %.0f× real time at 0.02 s)\n", ticks,
                ticks * 0.02);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sim_bench: %s\n", e.what());
    return 1;
  }
}
