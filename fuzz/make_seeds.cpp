// Writes the generated part of the fuzz targets' seed corpora into corpus/ of the directory given (make_seeds.sh
// runs it; the rest of the corpora are shipped files):
// - checkpoint_file: checkpoints of the target's two agents (checkpoint_agents.hpp) without their last 8 bytes (the
//   checksum, which the target appends). The MAPG agent has acted and updated, and is saved with its replay and a
//   train position and with neither; the A3C agent with two workers' streams and a position and with neither.
// - config_json: the config.json train writes (and prints with --dry-run) for the pendulum with each agent, at the
//   defaults, with the agent's every noise type.
// - scr_datagram: each kind of SCR datagram, both ways: an identification, an action, a sensor message and the
//   server's special strings.

#include "checkpoint_agents.hpp"

#include "common/agents/a3c.hpp"
#include "common/agents/mapg.hpp"
#include "common/agents/svg0.hpp"
#include "common/agents/td3.hpp"
#include "common/envs/pendulum.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "torcs/scr_protocol.hpp"

#include <mapg/train/checkpoint.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace {

namespace fs = std::filesystem;
using namespace mapg::fuzz;

void write_seed(const fs::path& path, std::string_view content) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << content;
  std::printf("%s: %zu bytes\n", path.string().c_str(), content.size());
}

// Without the checksum, which the checkpoint target appends.
std::string body(const std::string& checkpoint) { return checkpoint.substr(0, checkpoint.size() - sizeof(std::uint64_t)); }

void checkpoint_seeds(const fs::path& dir) {
  Env env;
  mapg::Rng rng(3);
  MapgUnderTest mapg_agent(env, mapg_config(), rng);
  mapg::Vector<float> observation = env.reset(rng);
  for (int t = 0; t < 12; ++t) {
    const mapg::Vector<float> action = mapg_agent.explore(observation, rng);
    const mapg::Step<float> step = env.step(action);
    mapg_agent.remember(observation, action, mapg_agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (mapg_agent.replay_size() >= mapg_config().batch_size) mapg_agent.update(rng);
  }
  const mapg::TrainPosition position{.steps = 12, .episodes = 0, .updates = 9};
  write_seed(dir / "mapg-replay-position",
             body(mapg::checkpoint_bytes(mapg_agent, rng, env.name(), {.include_replay = true, .position = &position})));
  write_seed(dir / "mapg-plain", body(mapg::checkpoint_bytes(mapg_agent, rng, env.name())));

  A3cUnderTest a3c_agent(env, a3c_config(), rng);
  write_seed(dir / "a3c-plain", body(mapg::checkpoint_bytes(a3c_agent, rng, env.name())));
  a3c_agent.keep_worker_streams({mapg::Rng(5), mapg::Rng(6)});
  write_seed(dir / "a3c-streams-position", body(mapg::checkpoint_bytes(a3c_agent, rng, env.name(), {.position = &position})));
}

template <class AgentKind>
void config_seeds(const fs::path& dir) {
  using namespace mapg::examples;
  for (const auto type : AgentKind::noise_types) {
    RunSettings<PendulumEnv, AgentKind> settings;
    settings.noise.type = std::string(type);
    const Json config = config_json(settings, PendulumEnv::info(settings.env.config), "");
    write_seed(dir / ("pendulum-" + std::string(AgentKind::name) + "-" + std::string(type) + ".json"),
               config.dump(2) + "\n");
  }
}

void scr_seeds(const fs::path& dir) {
  using namespace mapg::torcs;
  write_seed(dir / "init", format_scr_init("SCR", scr_default_track_angles));
  write_seed(dir / "action", format_scr_action({.accel = 0.7, .brake = 0.0, .gear = 3, .steer = -0.12}));
  Sensors sensors;
  sensors.angle = 0.05;
  sensors.speed_x = 21.5;
  sensors.rpm = 5400;
  sensors.gear = 3;
  for (std::size_t i = 0; i < sensors.track.size(); ++i) sensors.track[i] = 5.0 + 3.0 * static_cast<double>(i);
  write_seed(dir / "sensors", format_scr_sensors(sensors));
  write_seed(dir / "identified", scr_identified);
  write_seed(dir / "restart", scr_restart);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path corpus = argv[1];
  checkpoint_seeds(corpus / "checkpoint_file");
  using namespace mapg::examples;
  config_seeds<MapgAgent>(corpus / "config_json");
  config_seeds<DdpgAgent>(corpus / "config_json");
  config_seeds<Td3Agent>(corpus / "config_json");
  config_seeds<Svg0Agent>(corpus / "config_json");
  config_seeds<A3cAgent>(corpus / "config_json");
  scr_seeds(corpus / "scr_datagram");
  return 0;
}
