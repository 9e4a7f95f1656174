#pragma once
// What a run's record (config.json) says of a racing env beyond its settings: the facts of the track it drove.
// The settings themselves are `settings_to_json(TorcsSettings)` (examples/common/settings_json.hpp).

#include "common/settings_json.hpp"
#include "torcs/torcs_env.hpp"

namespace mapg::torcs {

/// The track's name, length and width, e.g. `{"track": "ridge", "track_length_m": 2380.5, "track_width_m": 15}`.
template <class S>
examples::Json torcs_env_facts(const TorcsEnv<S>& env) {
  const Track& track = env.simulation().track();
  return {{"track", track.name()}, {"track_length_m", track.length()}, {"track_width_m", track.width()}};
}

}  // namespace mapg::torcs
