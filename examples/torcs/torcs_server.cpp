// torcs_server: the built-in simulator behind TORCS's SCR protocol, so an SCR client (snakeoil, gym_torcs,
// `drive --scr`, or an agent on ScrClientEnv) races it over UDP as it would race TORCS's scr_server robot.
//
//   torcs_server --track ridge                 # port 3001, 0.02 s ticks, 100 ms reply time-out
//   torcs_server --track oval -p 3101 -t 10000 --tick 0.04 --laps 3

#include "torcs/scr_server.hpp"
#include "torcs/torcs_env.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::atomic<bool> stop{false};
extern "C" void on_signal(int) { stop.store(true); }

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(stderr,
               "torcs_server: %s\n"
               "usage: torcs_server [--track NAME|FILE] [--address A] [-p PORT] [-t TIMEOUT_US] [--tick S]\n"
               "                    [--laps N] [--max-ticks N] [--races N]\n",
               problem.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mapg::torcs;
  std::string track = "ridge";
  ScrServerConfig config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage("option " + a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--track") track = next();
      else if (a == "--address") config.address = next();
      else if (a == "-p" || a == "--port") config.port = static_cast<std::uint16_t>(std::stoi(next()));
      else if (a == "-t" || a == "--timeout") config.timeout_us = std::stoll(next());
      else if (a == "--tick") config.tick = std::stod(next());
      else if (a == "--laps") config.laps = std::stoi(next());
      else if (a == "--max-ticks") config.max_ticks = std::stoll(next());
      else if (a == "--races") config.races = std::stoi(next());
      else usage("unknown option " + a);
    } catch (const std::logic_error&) {
      usage("bad value for " + a);
    }
  }
  try {
    ScrServer server(load_track(track, shipped_track_dir()), config);
    std::printf("torcs_server: %s (%.1f m) on %s:%u, tick %.3f s, reply time-out %lld us; waiting for a client\n",
                server.simulation().track().name().c_str(), server.simulation().track().length(),
                config.address.c_str(), static_cast<unsigned>(server.port()), config.tick,
                static_cast<long long>(config.timeout_us));
    std::fflush(stdout);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto report = server.run(&stop);
    std::printf("torcs_server: %d races, %lld ticks, %lld time-outs, %lld malformed replies%s\n", report.races,
                static_cast<long long>(report.ticks), static_cast<long long>(report.timeouts),
                static_cast<long long>(report.malformed), report.shutdown ? ", race over" : "");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torcs_server: %s\n", e.what());
    return 1;
  }
}
