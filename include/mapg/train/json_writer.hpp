#pragma once
// A minimal JSON writer for run records (config.json): objects, arrays, strings with escapes, numbers
// at full precision, bools and null. Written as a stream of calls; misuse is a mapg::Error, not bad JSON.

#include "mapg/core/error.hpp"
#include "mapg/train/atomic_file.hpp"

#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mapg {

/// `text` as a JSON string literal, quotes included: `"` and `\` escaped, control characters as
/// \n, \t, ... or \u00XX; other bytes (UTF-8) unchanged.
inline std::string json_quote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

/// Builds one JSON document, pretty-printed with two-space indents:
/// `JsonWriter json; json.begin_object().field("seed", 1).key("agent").begin_object()...end_object().end_object();`
/// then `json.save(path)` (atomic) or `json.str()`. Keys only inside objects, a value after each key,
/// balanced begin/end and one top-level value are checked; a non-finite number is an error (JSON has none).
class JsonWriter {
public:
  JsonWriter& begin_object() { return open('{', true); }
  JsonWriter& end_object() { return close('}', true); }
  JsonWriter& begin_array() { return open('[', false); }
  JsonWriter& end_array() { return close(']', false); }

  /// The key of the next value; only directly inside an object.
  JsonWriter& key(std::string_view name) {
    if (frames_.empty() || !frames_.back().object) fail("JsonWriter", "key \"", name, "\" outside an object");
    if (frames_.back().key_pending) fail("JsonWriter", "key \"", name, "\" follows a key that has no value");
    separate();
    text_ += json_quote(name);
    text_ += ": ";
    frames_.back().key_pending = true;
    last_key_ = name;
    return *this;
  }

  JsonWriter& value(std::string_view text) { return scalar(json_quote(text)); }
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(const std::string& text) { return value(std::string_view(text)); }
  JsonWriter& value(bool flag) { return scalar(flag ? "true" : "false"); }
  JsonWriter& value(char) = delete;  // a character is neither a number nor a string here: say which

  template <std::integral T>
    requires(!std::same_as<T, bool> && !std::same_as<T, char>)
  JsonWriter& value(T number) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, number);
    return scalar(std::string(buffer, result.ptr));
  }

  /// The shortest decimal that reads back to exactly `number`.
  template <std::floating_point T>
  JsonWriter& value(T number) {
    if (!std::isfinite(number)) {
      fail("JsonWriter", "value", last_key_.empty() ? "" : " of \"" + last_key_ + "\"",
           " is not finite (got ", number, "); JSON has no representation for it");
    }
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, number);
    return scalar(std::string(buffer, result.ptr));
  }

  JsonWriter& null() { return scalar("null"); }

  /// `key(name).value(v)`.
  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

  /// True once one top-level value is finished.
  [[nodiscard]] bool complete() const noexcept { return done_ && frames_.empty(); }

  /// The document, with a final newline; mapg::Error if it is not complete.
  [[nodiscard]] std::string str() const {
    if (!complete()) fail("JsonWriter", "the document is incomplete (", frames_.size(), " open objects/arrays)");
    return text_ + "\n";
  }

  /// Writes the document to `path` atomically; mapg::Error with the path on failure.
  void save(const std::filesystem::path& path) const { write_file_atomically(path, str(), "JsonWriter.save"); }

private:
  struct Frame {
    bool object;
    std::size_t count = 0;
    bool key_pending = false;
  };

  // Before a value: in an object it must follow a key, in an array it gets its separator and indent.
  void before_value() {
    if (frames_.empty()) {
      if (done_) fail("JsonWriter", "a JSON document has one top-level value");
      return;
    }
    Frame& frame = frames_.back();
    if (frame.object) {
      if (!frame.key_pending) fail("JsonWriter", "a value inside an object needs a key first");
      frame.key_pending = false;
    } else {
      separate();
    }
  }

  void separate() {
    Frame& frame = frames_.back();
    if (frame.count++ > 0) text_ += ',';
    newline(frames_.size());
  }

  void newline(std::size_t depth) {
    text_ += '\n';
    text_.append(2 * depth, ' ');
  }

  JsonWriter& scalar(const std::string& literal) {
    before_value();
    text_ += literal;
    if (frames_.empty()) done_ = true;
    return *this;
  }

  JsonWriter& open(char bracket, bool object) {
    before_value();
    text_ += bracket;
    frames_.push_back(Frame{object});
    return *this;
  }

  JsonWriter& close(char bracket, bool object) {
    if (frames_.empty() || frames_.back().object != object) {
      const char* open = frames_.empty() ? "nothing (no object or array is open)"
                         : frames_.back().object ? "object" : "array";
      fail("JsonWriter", "'", bracket, "' does not match the innermost open ", open);
    }
    if (frames_.back().key_pending) fail("JsonWriter", "key \"", last_key_, "\" has no value before '", bracket, "'");
    const bool empty = frames_.back().count == 0;
    frames_.pop_back();
    if (!empty) newline(frames_.size());
    text_ += bracket;
    if (frames_.empty()) done_ = true;
    return *this;
  }

  std::string text_;
  std::vector<Frame> frames_;
  std::string last_key_;
  bool done_ = false;
};

}  // namespace mapg
