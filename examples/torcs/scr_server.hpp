#pragma once
// The simulator as an SCR server (TORCS's scr_server robot, SCR manual §4–7): wait for a client's
// `SCR(init …)`, answer `***identified***`, then each tick send the sensors and apply the client's reply.

#include "mapg/core/error.hpp"
#include "mapg/core/settings.hpp"
#include "torcs/scr_protocol.hpp"
#include "torcs/simulation.hpp"
#include "torcs/udp_socket.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace mapg::torcs {

/// Settings of an ScrServer. Described with the simulation's and the car's settings as groups (`simulation.substep`,
/// `car.mass`); the rangefinders' angles are not settings of a server: each client's init sets them.
struct ScrServerConfig {
  std::string address = "127.0.0.1";  ///< where to bind: loopback only by default; "0.0.0.0" for every interface
  std::uint16_t port = 3001;        ///< SCR's base port (vtorcs/gym_torcs use 3101); 0 picks a free one
  double tick = 0.02;               ///< s of simulation per message (stock TORCS robots: 0.02)
  std::int64_t timeout_us = 100000; ///< how long to wait for the client's reply before reusing its last action (-t)
  std::int64_t max_ticks = 0;       ///< ticks per race before ***shutdown*** (0: no limit)
  int laps = 0;                     ///< laps per race before ***shutdown*** (0: no limit)
  double idle_timeout = 0.0;        ///< s to wait for a client's identification before run() returns (0: forever)
  int races = 0;                    ///< races to serve before returning (0: no limit)
  SimulationConfig simulation{};    ///< track_angles are replaced by the client's init
  CarParams car{};

  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(Setting("address", self.address, "where to bind: loopback only by default; 0.0.0.0 for every interface")
              .not_empty());
    visit(Setting("port", self.port, "UDP port (SCR's base port; gym_torcs uses 3101); 0 picks a free one"));
    visit(Setting("tick", self.tick, "s of simulation per sensor message (TORCS robots: 0.02)").above(0).at_most(1));
    visit(Setting("timeout_us", self.timeout_us, "us to wait for a reply before reusing the last action").at_least(0));
    visit(Setting("max_ticks", self.max_ticks, "ticks per race before ***shutdown*** (0: no limit)").at_least(0));
    visit(Setting("laps", self.laps, "laps per race before ***shutdown*** (0: no limit)").at_least(0));
    visit(Setting("idle_timeout", self.idle_timeout, "s to wait for a client before returning (0: forever)")
              .at_least(0));
    visit(Setting("races", self.races, "races to serve before returning (0: no limit)").at_least(0));
    visit(group("simulation", self.simulation, "the physics loop and the sensors"));
    visit(group("car", self.car, "the car (TORCS car1-trb1)"));
  }

  void validate(std::string_view name = "torcs.ScrServerConfig") const {
    check_settings(*this, name);
    car.validate(std::string(name) + ".car");
  }
};

/// What ScrServer::run did.
struct ScrServerReport {
  int races = 0;                  ///< races started (identifications accepted)
  std::int64_t ticks = 0;         ///< sensor messages sent, all races
  std::int64_t timeouts = 0;      ///< ticks where no reply came in time (the last action was reused)
  std::int64_t malformed = 0;     ///< replies that did not parse (the last action was reused)
  bool shutdown = false;          ///< a race ran to its end and ***shutdown*** was sent
  bool idle = false;              ///< returned because no client identified within idle_timeout
};

/// The SCR server. Construct (it binds at once, so `port()` is known), then `run()` — typically on a
/// thread of its own — until a race ends, the idle time-out passes or `stop` is set.
class ScrServer {
public:
  ScrServer(Track track, ScrServerConfig config = {})
      : config_(detail::validated(config)), sim_(std::move(track), config.simulation, config.car) {
    socket_.bind(config_.address, config_.port);
  }

  [[nodiscard]] std::uint16_t port() const { return socket_.local_port(); }
  [[nodiscard]] const Simulation& simulation() const noexcept { return sim_; }

  /// Serves races. A client's meta = 1 restarts the race (***restart***, then a fresh identification);
  /// the end of a race sends ***shutdown*** and returns, as TORCS does.
  ScrServerReport run(const std::atomic<bool>* stop = nullptr) {
    ScrServerReport report;
    using clock = std::chrono::steady_clock;
    const auto stopped = [&] { return stop != nullptr && stop->load(); };
    for (;;) {
      // Identification.
      UdpEndpoint client;
      const auto idle_since = clock::now();
      bool identified = false;
      while (!identified) {
        if (stopped()) return report;
        if (config_.idle_timeout > 0.0 &&
            std::chrono::duration<double>(clock::now() - idle_since).count() > config_.idle_timeout) {
          report.idle = true;
          return report;
        }
        auto d = socket_.receive(std::chrono::milliseconds(50));
        if (!d) continue;
        if (auto angles = parse_scr_init(d->data)) {
          sim_.set_track_angles(*angles);
          client = d->from;
          identified = true;
        }
      }
      socket_.send_to(with_nul(scr_identified), client);
      ++report.races;
      sim_.place(0.0, 0.0);
      ScrAction action;
      bool restart = false;
      for (std::int64_t tick = 0;; ++tick) {
        if (stopped()) return report;
        if ((config_.max_ticks > 0 && tick >= config_.max_ticks) || (config_.laps > 0 && sim_.laps() >= config_.laps)) {
          socket_.send_to(with_nul(scr_shutdown), client);
          report.shutdown = true;
          return report;
        }
        socket_.send_to(with_nul(format_scr_sensors(sim_.sensors(action.focus))), client);
        ++report.ticks;
        const auto deadline = clock::now() + std::chrono::microseconds(config_.timeout_us);
        bool replied = false;
        while (!replied) {
          const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - clock::now());
          if (left.count() <= 0) break;
          auto d = socket_.receive(left);
          if (!d) break;
          if (!(d->from == client) || parse_scr_init(d->data)) continue;  // strangers and late init retries
          try {
            action = parse_scr_action(parse_scr_message(d->data));
          } catch (const Error&) {
            ++report.malformed;
          }
          replied = true;
        }
        if (!replied) ++report.timeouts;
        if (action.meta == 1) {
          socket_.send_to(with_nul(scr_restart), client);
          restart = true;
          break;
        }
        sim_.advance({action.steer, action.accel, action.brake, action.gear}, config_.tick, false);
      }
      if (restart && config_.races > 0 && report.races >= config_.races) return report;
    }
  }

private:
  ScrServerConfig config_;
  Simulation sim_;
  UdpSocket socket_;

  // Every server datagram ends with a NUL byte (the server sends strlen + 1).
  static std::string with_nul(std::string_view text) {
    std::string s(text);
    s.push_back('\0');
    return s;
  }
};

}  // namespace mapg::torcs
