// libFuzzer target: checkpoint files (include/mapg/train/checkpoint.hpp), from bytes, loaded into a MAPG agent and
// an A3C agent (checkpoint_agents.hpp). An input is a checkpoint without its last 8 bytes: the target appends the
// FNV-1a checksum of what it got, so that a mutated file passes the checksum and reaches the parser and the agents'
// checks. Each load either succeeds or is refused with mapg::Error, and a refused load leaves the agent's whole
// learning state and the engine as they were (compared as the checkpoint they would save). A loaded MAPG agent
// acts and, with a batch in its replay, updates once. Then both agents go back to their state before the input.

#include "checkpoint_agents.hpp"

#include <mapg/core/error.hpp>
#include <mapg/train/checkpoint.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

namespace {

using namespace mapg::fuzz;

constexpr bool has_replay(const MapgUnderTest&) { return true; }
constexpr bool has_replay(const A3cUnderTest&) { return false; }

void use(MapgUnderTest& agent, Env& env, mapg::Rng& rng) {
  const mapg::Vector<float> observation = env.reset(rng);
  (void)agent.explore(observation, rng);
  if (agent.replay_size() >= mapg_config().batch_size) agent.update(rng);
}
void use(A3cUnderTest&, Env&, mapg::Rng&) {}

// One agent, the state it starts each input from, and the load of an input into it.
template <class Agent>
struct Target {
  Env env;
  mapg::Rng rng{7};
  Agent agent;
  std::string start;  // its checkpoint before any input

  template <class Config>
  explicit Target(const Config& config) : agent(env, config, rng) {
    start = mapg::checkpoint_bytes(agent, rng, env.name(), {.include_replay = has_replay(agent)});
  }

  [[nodiscard]] std::string state() {
    return mapg::checkpoint_bytes(agent, rng, env.name(), {.include_replay = has_replay(agent)});
  }

  void load(mapg::CheckpointReader& reader) {
    mapg::TrainPosition position;
    const bool with_position = reader.has_field("train.steps");
    const std::string before = state();
    try {
      mapg::load_checkpoint(reader, agent, rng, env.name(), with_position ? &position : nullptr);
    } catch (const mapg::Error&) {
      if (state() != before) {
        std::fprintf(stderr, "a refused checkpoint load changed the %s agent\n", std::string(Agent::checkpoint_kind).c_str());
        std::abort();
      }
      return;
    }
    try {
      use(agent, env, rng);
    } catch (const mapg::Error&) {
      // an update may refuse what it computes (a value that is not finite)
    }
    mapg::CheckpointReader again(start, "start");
    mapg::load_checkpoint(again, agent, rng, env.name());
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Target<MapgUnderTest> mapg_target(mapg_config());
  static Target<A3cUnderTest> a3c_target(a3c_config());
  std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::uint64_t checksum = mapg::detail::fnv1a(bytes);
  bytes.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  std::optional<mapg::CheckpointReader> reader;
  try {
    reader.emplace(std::move(bytes), "fuzz.ckpt");
  } catch (const mapg::Error&) {
    return 0;  // refused by the reader itself
  }
  mapg_target.load(*reader);
  a3c_target.load(*reader);
  return 0;
}
