// torcs_server: the built-in simulator behind TORCS's SCR protocol, so an SCR client (snakeoil, gym_torcs,
// `drive --scr`, or an agent on ScrClientEnv) races it over UDP as it would race TORCS's scr_server robot.
// Every setting of the server, its simulation and its car is a flag (`--server.car.mass 1200`), made from the
// settings' descriptions, as is the table `--list-settings` prints.
//
// It listens on loopback (127.0.0.1) unless --address says otherwise: a client on another machine needs
// `--address 0.0.0.0` (every interface) or that interface's address, and whoever reaches the port drives the car.
//
//   torcs_server --track ridge                 # 127.0.0.1:3001, 0.02 s ticks, 100 ms reply time-out
//   torcs_server --track oval -p 3101 -t 10000 --tick 0.04 --laps 3

#include "common/parse_flags.hpp"
#include "common/settings_cli.hpp"
#include "common/settings_table.hpp"
#include "torcs/scr_server.hpp"
#include "torcs/torcs_env.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

namespace {

std::atomic<bool> stop{false};
extern "C" void on_signal(int) { stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using namespace mapg::torcs;
  std::string track = "ridge";
  ScrServerConfig config;
  bool list = false;
  CLI::App app("torcs_server: the TORCS-style simulator as an SCR server (UDP), on 127.0.0.1 (this machine only) "
               "unless --address says otherwise (0.0.0.0: every interface)", "torcs_server");
  app.get_formatter()->column_width(40);
  app.add_option("--track", track, "a shipped track (oval, ridge, canyon) or the path of a .trk file")
      ->capture_default_str();
  app.add_flag("--list-settings", list, "print the settings as a Markdown table and exit");
  mapg::examples::add_setting_flags(app, config, "server.", "Server settings",
                                    {{"server.address", "--address"},
                                     {"server.port", "-p,--port"},
                                     {"server.timeout_us", "-t,--timeout"},
                                     {"server.tick", "--tick"},
                                     {"server.laps", "--laps"},
                                     {"server.max_ticks", "--max-ticks"},
                                     {"server.races", "--races"}});
  if (const auto status = mapg::examples::parse_flags(app, argc, argv, "torcs_server")) return *status;
  if (list) {
    std::printf("%s", mapg::examples::settings_table(config, "server.").c_str());
    return 0;
  }
  std::optional<Track> loaded;
  try {  // what the flags' own bounds cannot see: relations between settings, and the track named
    config.validate("server");
    loaded = load_track(track, shipped_track_dir());
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "torcs_server: %s\nRun with --help for the flags.\n", e.what());
    return 2;
  }
  try {
    ScrServer server(std::move(*loaded), config);
    // Where it listens, and whether only this machine can reach it (the default) or others too.
    const bool loopback = config.address == "127.0.0.1" || config.address == "localhost";
    std::printf("torcs_server: %s (%.1f m) on %s:%u (%s), tick %.3f s, reply time-out %lld us; waiting for a "
                "client\n",
                server.simulation().track().name().c_str(), server.simulation().track().length(),
                config.address.c_str(), static_cast<unsigned>(server.port()),
                loopback ? "loopback only; --address 0.0.0.0 for every interface" : "reachable from other machines",
                config.tick, static_cast<long long>(config.timeout_us));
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
