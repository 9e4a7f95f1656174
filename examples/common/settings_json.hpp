#pragma once
// Settings in JSON (nlohmann-json): a described config as a nested object whose key paths are the settings'
// dotted paths (`{"adam": {"beta1": 0.9}}` for `adam.beta1`), and read back all or nothing.

#include "common/nearest_name.hpp"

#include <mapg/core/error.hpp>
#include <mapg/core/settings.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace mapg::examples {

using Json = nlohmann::ordered_json;

namespace detail {

// One value: numbers as JSON numbers (±∞, which JSON lacks, as the strings "inf" and "-inf"), enums by name.
template <class T>
Json scalar_to_json(const T& value) {
  if constexpr (std::floating_point<T>) {
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    return static_cast<double>(value);
  } else if constexpr (NamedEnum<T>) {
    return to_text(value);
  } else {
    return value;
  }
}

template <class T>
bool scalar_from_json(const Json& json, T& out) {
  if constexpr (std::same_as<T, bool>) {
    if (!json.is_boolean()) return false;
    out = json.get<bool>();
    return true;
  } else if constexpr (std::integral<T>) {
    if (!json.is_number_integer()) return false;
    // Through the text form, so that a value out of T's range is refused rather than wrapped.
    return from_text(json.dump(), out);
  } else if constexpr (std::floating_point<T>) {
    if (json.is_string()) {
      const auto& text = json.get_ref<const std::string&>();
      return (text == "inf" || text == "-inf") && from_text(text, out);
    }
    if (!json.is_number()) return false;
    out = static_cast<T>(json.get<double>());
    return true;
  } else {
    return json.is_string() && from_text(json.get<std::string>(), out);
  }
}

inline std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t end = std::min(path.find('.', begin), path.size());
    parts.push_back(path.substr(begin, end - begin));
    if (end == path.size()) return parts;
    begin = end + 1;
  }
}

// The member at `path` below `object`, or null when any step is missing.
inline const Json* find_path(const Json& object, const std::string& path) {
  const Json* at = &object;
  for (const auto& part : split_path(path)) {
    if (!at->is_object()) return nullptr;
    const auto it = at->find(part);
    if (it == at->end()) return nullptr;
    at = &*it;
  }
  return at;
}

inline void collect_leaves(const Json& object, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [key, value] : object.items()) {
    const std::string path = prefix + key;
    if (value.is_object()) collect_leaves(value, path + ".", out);
    else out.push_back(path);
  }
}

}  // namespace detail

namespace detail {

/// Throws mapg::Error naming `file`, and the line and column of the byte before `position` in `text`.
[[noreturn]] inline void fail_at_position(std::size_t position, const std::string& text, const std::string& file,
                                          const std::string& message) {
  std::size_t line = 1;
  std::size_t column = 1;
  const std::size_t end = std::min<std::size_t>(position == 0 ? 0 : position - 1, text.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  fail(file + ":" + std::to_string(line) + ":" + std::to_string(column), message);
}

/// nlohmann's message without its `[json.exception...]` prefix and its own position (`... column 5: `).
inline std::string json_message(const std::string& what) {
  std::string message = what;
  if (const auto column_at = message.find("column "); column_at != std::string::npos) {
    if (const auto colon = message.find(": ", column_at); colon != std::string::npos) return message.substr(colon + 2);
  }
  if (message.starts_with("[json.exception.")) {
    if (const auto close = message.find("] "); close != std::string::npos) return message.substr(close + 2);
  }
  return message;
}

}  // namespace detail

/// Throws mapg::Error for a syntax error in the JSON `text` of `file`, at its line and column
/// (`grid.json:3:17: syntax error ...`), with nlohmann's message without its own position prefix.
[[noreturn]] inline void fail_on_syntax_error(const Json::parse_error& error, const std::string& text,
                                              const std::string& file) {
  detail::fail_at_position(error.byte, text, file, detail::json_message(error.what()));
}

/// The deepest nesting of arrays and objects that parse_json reads. Settings files nest a few levels; the
/// readers of a document (merging, copying, printing) recurse once a level, so a bound keeps them off the stack's end.
inline constexpr std::size_t json_max_depth = 64;

namespace detail {

// The checks of parse_json, made as nlohmann's parser reads the text (its SAX interface), before any value is
// built: nesting, keys given twice in one object, and every error with its position.
class JsonChecks final : public nlohmann::json_sax<Json> {
public:
  JsonChecks(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    open();
    keys_.emplace_back();
    return true;
  }
  bool key(string_t& key) override {
    if (!keys_.back().insert(key).second) fail(file_, "the key '", key, "' appears twice in one object");
    return true;
  }
  bool end_object() override {
    keys_.pop_back();
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    open();
    return true;
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& error) override {
    // 406: a number beyond double's range, which nlohmann refuses with an out_of_range error of no position.
    if (error.id == 406) {
      fail_at_position(position, text_, file_, "the number " + last_token + " is beyond the range of a double");
    }
    fail_at_position(position, text_, file_, json_message(error.what()));
  }

private:
  void open() {
    if (++depth_ > json_max_depth) {
      fail(file_, "arrays and objects nest deeper than ", json_max_depth, " levels");
    }
  }

  const std::string& text_;
  const std::string& file_;
  std::size_t depth_ = 0;
  std::vector<std::set<std::string>> keys_;  // of each object being read, innermost last
};

}  // namespace detail

/// Parses the JSON `text` read from `file`. mapg::Error naming the file for a syntax error (and its line and
/// column: `x.json:3:17: syntax error ...`), a number beyond double's range (also at its line and column), a key
/// given twice in one object (JSON readers keep one of the two silently) and nesting deeper than json_max_depth.
inline Json parse_json(const std::string& text, const std::string& file) {
  detail::JsonChecks checks(text, file);
  Json::sax_parse(text, &checks);
  try {
    return Json::parse(text);
  } catch (const Json::exception& error) {  // not reached: the checks above read the same text
    fail(file, detail::json_message(error.what()));
  }
}

/// A setting's value as JSON; lists as arrays.
template <SettingType T>
Json to_json_value(const T& value) {
  if constexpr (SettingList<T>) {
    Json list = Json::array();
    for (const auto& item : value) list.push_back(detail::scalar_to_json(item));
    return list;
  } else {
    return detail::scalar_to_json(value);
  }
}

/// Reads a setting's value from JSON; false (and `out` unchanged) when `json` is not a value of type T.
template <SettingType T>
bool from_json_value(const Json& json, T& out) {
  if constexpr (SettingList<T>) {
    if (!json.is_array()) return false;
    using E = typename mapg::detail::SettingList<T>::Element;
    std::vector<E> items(json.size());
    for (std::size_t i = 0; i < json.size(); ++i) {
      if (!detail::scalar_from_json(json[i], items[i])) return false;
    }
    return mapg::detail::assign_list(std::move(items), out);
  } else {
    return detail::scalar_from_json(json, out);
  }
}

/// Stores `value` at the dotted `path` below `object`, making the objects on the way.
inline void put_path(Json& object, const std::string& path, Json value) {
  Json* at = &object;
  const auto parts = detail::split_path(path);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) at = &(*at)[parts[i]];
  (*at)[parts.back()] = std::move(value);
}

namespace detail {

// The walks below pass named function objects, not lambdas: their types do not depend on the config's, so that
// all configs share the instantiations of the parts they nest (see for_each_setting).

struct PutJson {
  Json& object;

  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    put_path(object, path, to_json_value(setting.value()));
  }
};

struct CollectPaths {
  std::vector<std::string>& paths;

  template <class T>
  void operator()(const std::string& path, const Setting<T>&) const {
    paths.push_back(path);
  }
};

}  // namespace detail

/// `config` as a JSON object: every setting, nested by its dotted path.
template <Described C>
Json settings_to_json(const C& config) {
  Json object = Json::object();
  for_each_setting(config, detail::PutJson{object});
  return object;
}

/// The dotted paths of every setting of `config`.
template <Described C>
std::vector<std::string> setting_paths(const C& config) {
  std::vector<std::string> paths;
  for_each_setting(config, detail::CollectPaths{paths});
  return paths;
}

/// Reads one setting from `object`'s member at `path`, if there is one (see settings_from_json); true if it was
/// there. A function of the setting's type alone, so that every config shares its instantiations.
template <class T>
bool read_setting(const Json& object, const std::string& path, const Setting<T>& setting, const std::string& where,
                  const std::string& prefix) {
  const Json* value = detail::find_path(object, path);
  if (value == nullptr) return false;
  using Value = typename Setting<T>::Value;
  Value parsed{};
  if (!from_json_value(*value, parsed)) fail(where, prefix + path, ": expects ", text_kind<Value>(), ", got ", value->dump());
  if (const auto problem = setting.problem(parsed)) fail(where, prefix + path, ": ", *problem, " (got ", value->dump(), ")");
  setting.value() = std::move(parsed);
  return true;
}

namespace detail {

// Reads every setting `object` holds (read_setting), and collects the full paths it read.
struct ReadSettings {
  const Json& object;
  const std::string& where;
  const std::string& prefix;
  std::vector<std::string>& read;

  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    if (read_setting(object, path, setting, where, prefix)) read.push_back(prefix + path);
  }
};

}  // namespace detail

/// Throws mapg::Error naming `where` and the key path for a member of `object` that is no setting in `known`.
inline void refuse_unknown(const Json& object, const std::vector<std::string>& known, const std::string& where,
                           const std::string& prefix) {
  std::vector<std::string> present;
  detail::collect_leaves(object, "", present);
  for (const auto& path : present) {
    if (std::find(known.begin(), known.end(), path) != known.end()) continue;
    std::string list;
    for (const auto& name : known) list += (list.empty() ? "" : ", ") + prefix + name;
    const std::string nearest = nearest_name(path, known);
    fail(where, prefix + path, ": no such setting", nearest.empty() ? "" : " (did you mean " + prefix + nearest + "?)",
         "; the settings here are: ", list);
  }
}

/// Reads the settings `object` holds into `config`, all or nothing: a member that names no setting, a value of the
/// wrong type or one outside its bounds throws mapg::Error naming `where` and the key path
/// (`run/config.json: agent.tau: must be in (0, 1] (got 1.5)`), and leaves `config` as it was. Settings the
/// object does not mention keep their values. `given`, when not null, collects the paths read.
template <Described C>
void settings_from_json(const Json& object, C& config, const std::string& where, const std::string& prefix = {},
                        std::set<std::string>* given = nullptr) {
  if (!object.is_object()) fail(where, prefix.empty() ? "settings" : prefix, " must be an object, got ", object.dump());
  refuse_unknown(object, setting_paths(config), where, prefix);
  C result = config;
  std::vector<std::string> read;
  for_each_setting(result, detail::ReadSettings{object, where, prefix, read});
  config = std::move(result);
  if (given != nullptr) given->insert(read.begin(), read.end());
}

}  // namespace mapg::examples
