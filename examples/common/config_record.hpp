#pragma once
// A train config.json as a record of a run's settings: its format and version, the members that describe the
// record rather than the run, its settings part, and where two settings documents differ. train reads records
// with it (--config, --resume); the experiment runner tells with it whether a run directory holds the run it
// expects.

#include "common/settings_json.hpp"

#include <mapg/core/error.hpp>

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace mapg::examples {

inline constexpr std::string_view config_format = "mapg.train.config";
inline constexpr int config_version = 2;

/// The members of config.json that describe the record rather than the run's settings.
inline constexpr std::array<std::string_view, 8> config_metadata{
    "format", "version", "program", "mapg_version", "git_commit", "scalar", "preset", "env_info"};

/// The settings part of a config.json document (its metadata left out), after checking its format and version.
inline Json config_settings(const Json& record, const std::string& where) {
  if (!record.is_object()) fail(where, "must be a JSON object (a run's config.json)");
  const auto format = record.find("format");
  if (format == record.end() || *format != config_format) {
    fail(where, "is not a train config.json (its \"format\" must be \"", config_format, "\")");
  }
  const auto version = record.find("version");
  if (version == record.end() || *version != config_version) {
    fail(where, "is a config.json of version ", version == record.end() ? Json(nullptr).dump() : version->dump(),
         "; this train reads version ", config_version,
         " (version 1 records did not hold every setting and cannot be run again)");
  }
  Json settings = record;
  for (const auto key : config_metadata) settings.erase(std::string(key));
  return settings;
}

/// `settings` (a settings document) without the schedule settings `keys`, which a comparison leaves out.
inline Json without_train_settings(Json settings, std::initializer_list<std::string_view> keys) {
  if (const auto train = settings.find("train"); train != settings.end() && train->is_object()) {
    for (const auto key : keys) train->erase(std::string(key));
  }
  return settings;
}

/// Where two settings documents first differ: the key path and the value in each (null where one has no such key;
/// a setting is never null).
struct SettingsDifference {
  std::string path;
  Json first;
  Json second;
};

/// The first key path, in the first document's order and then the second's, at which `first` and `second` differ,
/// or nothing if they are equal.
inline std::optional<SettingsDifference> first_difference(const Json& first, const Json& second,
                                                          const std::string& path = "") {
  if (!first.is_object() || !second.is_object()) {
    if (first == second) return std::nullopt;
    return SettingsDifference{path, first, second};
  }
  const auto child = [&](const std::string& key) { return path.empty() ? key : path + "." + key; };
  for (const auto& [key, value] : first.items()) {
    const auto other = second.find(key);
    if (other == second.end()) return SettingsDifference{child(key), value, nullptr};
    if (auto difference = first_difference(value, *other, child(key))) return difference;
  }
  for (const auto& [key, value] : second.items()) {
    if (!first.contains(key)) return SettingsDifference{child(key), nullptr, value};
  }
  return std::nullopt;
}

}  // namespace mapg::examples
