// libFuzzer target: a run's config.json as `train --config` reads it (examples/common/run_records.hpp and
// examples/train/command_line.hpp), from bytes: the record's format, version and names, then its settings into the
// pendulum's settings for the agent it names, checked as train checks them, and written back as config.json. Any
// input either reads or is refused with mapg::Error; any other exception, a crash or a sanitizer report is a defect.

#include "common/agents/a3c.hpp"
#include "common/agents/mapg.hpp"
#include "common/agents/svg0.hpp"
#include "common/agents/td3.hpp"
#include "common/envs/pendulum.hpp"
#include "common/run_records.hpp"
#include "common/run_settings.hpp"
#include "train/command_line.hpp"

#include <mapg/core/error.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

using namespace mapg::examples;

template <class AgentKind>
void read_into(const ConfigRecord& record) {
  RunSettings<PendulumEnv, AgentKind> settings;
  GivenSettings given;
  read_recorded_settings(record.settings, settings, "config.json", given);
  settings.validate();
  (void)config_json(settings, PendulumEnv::info(settings.env.config), "").dump(2);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ConfigRecord record = parse_config_record(text, "config.json");
    if (record.env != "pendulum") return 0;  // the other envs' settings are read by the same functions
    if (record.agent == "mapg") read_into<MapgAgent>(record);
    else if (record.agent == "ddpg") read_into<DdpgAgent>(record);
    else if (record.agent == "td3") read_into<Td3Agent>(record);
    else if (record.agent == "svg0") read_into<Svg0Agent>(record);
    else if (record.agent == "a3c") read_into<A3cAgent>(record);
  } catch (const mapg::Error&) {
    // refused: what the contract allows
  }
  return 0;
}
