#pragma once
// A small, strict JSON reader for experiment files and run records (config.json): every value keeps
// where it came from, so a bad field is reported as `table.json:7:16: agents[1].heads: must be ...`.

#include "mapg/core/error.hpp"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace mapg {

namespace detail {
class JsonParser;
}  // namespace detail

/// One parsed JSON value (null, bool, number, string, array or object) with its origin: source name,
/// line, column and path in the document. Read it with `as_*()`, `at(key)` and `find(key)`; a wrong
/// type, a missing field or a caller's `fail_here(...)` throws mapg::Error prefixed with that origin.
///
/// Objects keep their members in document order; duplicate keys are rejected by the parser.
/// Numbers keep their literal text: `as_int64()`/`as_uint64()` read integer literals exactly (all 64
/// bits), and accept a fraction or exponent (`2.0`, `1e6`) only when its value is an integer of
/// magnitude at most 2^53, where a double is exact; `2.5` and out-of-range values are errors.
class JsonValue {
public:
  enum class Kind { null, boolean, number, string, array, object };
  using Member = std::pair<std::string, JsonValue>;

  /// A null with no origin; the parser builds the others.
  JsonValue() = default;

  [[nodiscard]] Kind kind() const noexcept { return kind_; }
  [[nodiscard]] bool is_null() const noexcept { return kind_ == Kind::null; }
  [[nodiscard]] bool is_bool() const noexcept { return kind_ == Kind::boolean; }
  [[nodiscard]] bool is_number() const noexcept { return kind_ == Kind::number; }
  [[nodiscard]] bool is_string() const noexcept { return kind_ == Kind::string; }
  [[nodiscard]] bool is_array() const noexcept { return kind_ == Kind::array; }
  [[nodiscard]] bool is_object() const noexcept { return kind_ == Kind::object; }
  /// A number written without fraction or exponent.
  [[nodiscard]] bool is_integer_literal() const noexcept { return is_number() && integer_literal_; }

  [[nodiscard]] bool as_bool() const {
    if (!is_bool()) fail_here("must be true or false, got ", describe());
    return bool_;
  }

  [[nodiscard]] double as_double() const {
    if (!is_number()) fail_here("must be a number, got ", describe());
    return number_;
  }

  [[nodiscard]] std::int64_t as_int64() const { return as_integer<std::int64_t>(); }
  [[nodiscard]] std::uint64_t as_uint64() const { return as_integer<std::uint64_t>(); }

  [[nodiscard]] const std::string& as_string() const {
    if (!is_string()) fail_here("must be a string, got ", describe());
    return text_;
  }

  [[nodiscard]] const std::vector<JsonValue>& as_array() const {
    if (!is_array()) fail_here("must be an array, got ", describe());
    return items_;
  }

  /// The members of an object, in document order: `for (const auto& [key, value] : v.members())`.
  [[nodiscard]] const std::vector<Member>& members() const {
    if (!is_object()) fail_here("must be an object, got ", describe());
    return members_;
  }

  /// The member `key` of this object, or nullptr if it has none (an error if this is not an object).
  [[nodiscard]] const JsonValue* find(std::string_view key) const {
    for (const auto& [name, value] : members()) {
      if (name == key) return &value;
    }
    return nullptr;
  }

  /// The member `key` of this object; an error naming this object's location if it is missing.
  [[nodiscard]] const JsonValue& at(std::string_view key) const {
    const JsonValue* value = find(key);
    if (value == nullptr) fail_here("missing required field '", key, "'");
    return *value;
  }

  /// Rejects members not in `allowed` (typos in experiment files): the error names the first unknown
  /// key at its location and lists the allowed ones.
  void check_keys(std::initializer_list<std::string_view> allowed) const {
    for (const auto& [name, value] : members()) {
      bool known = false;
      for (std::string_view candidate : allowed) known = known || candidate == name;
      if (known) continue;
      std::string list;
      for (std::string_view candidate : allowed) list += (list.empty() ? "'" : ", '") + std::string(candidate) + "'";
      value.fail_here("unknown field '", name, "' (allowed: ", list.empty() ? "none" : list, ")");
    }
  }

  /// Throws mapg::Error with this value's location prefix and a message assembled from `parts`,
  /// e.g. `heads.fail_here("must be >= 1, got ", n)`.
  template <class... Parts>
  [[noreturn]] void fail_here(const Parts&... parts) const {
    fail(where(), parts...);
  }

  /// `SOURCE:LINE:COL: PATH`, or `SOURCE:LINE:COL` for an unnamed root: the prefix of this value's errors.
  [[nodiscard]] std::string where() const {
    std::string prefix = source() + ":" + std::to_string(line_) + ":" + std::to_string(column_);
    return path_.empty() ? prefix : prefix + ": " + path_;
  }

  [[nodiscard]] const std::string& source() const noexcept {
    static const std::string unnamed = "<json>";
    return source_ ? *source_ : unnamed;
  }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] std::size_t column() const noexcept { return column_; }
  /// e.g. `agents[1].heads`; the root has the name given to the parser ("" by default).
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

  /// The value as it reads in an error message: `"ten"` (quoted, long strings cut), the number as
  /// written, `true`, `null`, `an array`, `an object`.
  [[nodiscard]] std::string describe() const {
    switch (kind_) {
      case Kind::null: return "null";
      case Kind::boolean: return bool_ ? "true" : "false";
      case Kind::number: return text_;
      case Kind::string: return quote_for_message(text_);
      case Kind::array: return "an array";
      case Kind::object: return "an object";
    }
    return "?";
  }

  /// Equal content (kind, values, member order); origins are ignored.
  friend bool operator==(const JsonValue& a, const JsonValue& b) {
    if (a.kind_ != b.kind_) return false;
    switch (a.kind_) {
      case Kind::null: return true;
      case Kind::boolean: return a.bool_ == b.bool_;
      // Two integer literals compare by text, so 64-bit integers beyond 2^53 are not merged.
      case Kind::number:
        return a.number_ == b.number_ && (!a.integer_literal_ || !b.integer_literal_ || a.text_ == b.text_);
      case Kind::string: return a.text_ == b.text_;
      case Kind::array: return a.items_ == b.items_;
      case Kind::object: return a.members_ == b.members_;
    }
    return false;
  }

private:
  friend class detail::JsonParser;

  template <class Int>
  Int as_integer() const {
    constexpr Int lowest = std::numeric_limits<Int>::min();
    constexpr Int highest = std::numeric_limits<Int>::max();
    if (!is_number()) fail_here("must be an integer, got ", describe());
    const auto out_of_range = [&] { fail_here("must be an integer in [", lowest, ", ", highest, "], got ", text_); };
    if (integer_literal_) {
      Int result{};
      const auto [end, error] = std::from_chars(text_.data(), text_.data() + text_.size(), result);
      if (error == std::errc{} && end == text_.data() + text_.size()) return result;
      if (text_ == "-0") return 0;  // from_chars has no sign for unsigned types
      out_of_range();               // the parser checked the grammar: only the range can fail here
    }
    constexpr double exact_limit = 9007199254740992.0;  // 2^53: beyond it a double is not an exact integer
    if (std::floor(number_) != number_ || std::fabs(number_) > exact_limit) {
      fail_here("must be an integer, got ", text_);
    }
    if (number_ < static_cast<double>(lowest)) out_of_range();
    return static_cast<Int>(number_);
  }

  static std::string quote_for_message(std::string_view text) {
    constexpr std::size_t shown = 60;
    std::string out = "\"";
    for (char c : text.substr(0, shown)) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        out += c == '\n' ? "\\n" : c == '\t' ? "\\t" : "\\u00" + hex_byte(static_cast<unsigned char>(c));
      } else {
        out += c;
      }
    }
    return out + (text.size() > shown ? "\"..." : "\"");
  }

  static std::string hex_byte(unsigned char byte) {
    constexpr char digits[] = "0123456789abcdef";
    return {digits[byte >> 4], digits[byte & 0xF]};
  }

  Kind kind_ = Kind::null;
  bool bool_ = false;
  bool integer_literal_ = false;
  double number_ = 0.0;
  std::string text_;  // a string's content, or a number's literal as written
  std::vector<JsonValue> items_;
  std::vector<Member> members_;
  std::shared_ptr<const std::string> source_;  // shared by every value of one document
  std::size_t line_ = 0;
  std::size_t column_ = 0;
  std::string path_;
};

namespace detail {

/// Recursive-descent parser over one document; builds JsonValues with their origins.
class JsonParser {
public:
  static constexpr int max_depth = 256;  // nested arrays/objects; deeper input is an error, not a stack overflow

  JsonParser(std::string_view text, std::string source)
      : text_(text), source_(std::make_shared<const std::string>(std::move(source))) {}

  JsonValue parse_document(std::string root_path) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") advance(3);  // a UTF-8 byte-order mark carries no content
    skip_whitespace();
    if (at_end()) error_here("empty document, expected a JSON value");
    JsonValue root = parse_value(std::move(root_path), 0);
    skip_whitespace();
    if (!at_end()) error_here("unexpected ", shown(peek()), " after the end of the document");
    return root;
  }

private:
  struct Position {
    std::size_t line;
    std::size_t column;  // in bytes, from 1
  };

  // --- values ------------------------------------------------------------------------------------------

  JsonValue parse_value(std::string path, int depth) {
    JsonValue value = start_value(std::move(path));
    if (at_end()) error_here("unexpected end of input, expected a value");
    const char c = peek();
    if (c == '{' || c == '[') {
      if (depth >= max_depth) error_here("nesting deeper than ", max_depth, " arrays/objects");
      if (c == '{') parse_object(value, depth + 1);
      else parse_array(value, depth + 1);
    } else if (c == '"') {
      value.kind_ = JsonValue::Kind::string;
      value.text_ = parse_string();
    } else if (c == '-' || is_digit(c)) {
      parse_number(value);
    } else if (is_letter(c)) {
      parse_literal(value);
    } else {
      error_here("unexpected ", shown(c), ", expected a value");
    }
    return value;
  }

  void parse_object(JsonValue& object, int depth) {
    object.kind_ = JsonValue::Kind::object;
    advance(1);  // '{'
    skip_whitespace();
    if (consume('}')) return;
    while (true) {
      if (at_end() || peek() != '"') {
        error_here("expected a member name in double quotes, got ", at_end() ? "end of input" : shown(peek()));
      }
      const Position key_position = position();
      std::string key = parse_string();
      for (const auto& [name, existing] : object.members_) {
        if (name == key) {
          error_at(key_position, "duplicate key '", key, "' in ", describe_path(object.path_),
                   " (its first value is at line ", existing.line_, ", column ", existing.column_, ")");
        }
      }
      skip_whitespace();
      if (!consume(':')) error_here("expected ':' after member name '", key, "', got ", shown_or_end());
      skip_whitespace();
      JsonValue member = parse_value(member_path(object.path_, key), depth);
      object.members_.emplace_back(std::move(key), std::move(member));
      skip_whitespace();
      if (consume('}')) return;
      if (!consume(',')) error_here("expected ',' or '}' after a member of ", describe_path(object.path_),
                                    ", got ", shown_or_end());
      skip_whitespace();
      if (!at_end() && peek() == '}') error_here("trailing comma before '}'");
    }
  }

  void parse_array(JsonValue& array, int depth) {
    array.kind_ = JsonValue::Kind::array;
    advance(1);  // '['
    skip_whitespace();
    if (consume(']')) return;
    while (true) {
      const std::string path = array.path_ + "[" + std::to_string(array.items_.size()) + "]";
      array.items_.push_back(parse_value(path, depth));
      skip_whitespace();
      if (consume(']')) return;
      if (!consume(',')) error_here("expected ',' or ']' after an element of ", describe_path(array.path_),
                                    ", got ", shown_or_end());
      skip_whitespace();
      if (!at_end() && peek() == ']') error_here("trailing comma before ']'");
    }
  }

  // true, false, null; any other word (NaN, Infinity, True, ...) is an error naming it.
  void parse_literal(JsonValue& value) {
    std::size_t end = pos_;
    while (end < text_.size() && (is_letter(text_[end]) || is_digit(text_[end]))) ++end;
    const std::string_view word = text_.substr(pos_, end - pos_);
    if (word == "true" || word == "false") {
      value.kind_ = JsonValue::Kind::boolean;
      value.bool_ = word == "true";
    } else if (word != "null") {
      const bool non_finite = word == "NaN" || word == "nan" || word == "Infinity" || word == "inf";
      error_here("invalid literal '", word, "'", non_finite ? " (JSON has no NaN or Infinity)" : "",
                 "; expected a value (true, false, null, a number, a string, an array or an object)");
    }
    advance(end - pos_);
  }

  // -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?, read into a double; the text is kept for integers.
  void parse_number(JsonValue& value) {
    const std::size_t start = pos_;
    std::size_t end = pos_;
    const auto digits = [&] {
      const std::size_t first = end;
      while (end < text_.size() && is_digit(text_[end])) ++end;
      return end - first;
    };
    const auto bad = [&](std::string_view why) {
      std::size_t word_end = end;
      while (word_end < text_.size() && (is_letter(text_[word_end]) || is_digit(text_[word_end]) ||
                                         text_[word_end] == '.' || text_[word_end] == '-' || text_[word_end] == '+')) {
        ++word_end;
      }
      error_here("invalid number '", text_.substr(start, word_end - start), "': ", why);
    };
    if (text_[end] == '-') ++end;
    if (end < text_.size() && text_[end] == '0') {
      ++end;
      if (end < text_.size() && is_digit(text_[end])) bad("leading zeros are not allowed");
    } else if (digits() == 0) {
      bad(end < text_.size() && is_letter(text_[end]) ? "JSON has no NaN or Infinity" : "expected a digit");
    }
    bool integer = true;
    if (end < text_.size() && text_[end] == '.') {
      integer = false;
      ++end;
      if (digits() == 0) bad("expected a digit after '.'");
    }
    bool negative_exponent = false;
    if (end < text_.size() && (text_[end] == 'e' || text_[end] == 'E')) {
      integer = false;
      ++end;
      if (end < text_.size() && (text_[end] == '+' || text_[end] == '-')) negative_exponent = text_[end++] == '-';
      if (digits() == 0) bad("expected a digit in the exponent");
    }
    if (end < text_.size() && (is_letter(text_[end]) || text_[end] == '.')) bad("unexpected character in a number");

    const std::string_view literal = text_.substr(start, end - start);
    double number = 0.0;
    const auto [ptr, error] = std::from_chars(literal.data(), literal.data() + literal.size(), number);
    if (error == std::errc::result_out_of_range) {
      // Too small rounds to zero; too large has no double (and JSON has no infinity).
      if (!negative_exponent) bad("out of range for a double");
      number = literal.front() == '-' ? -0.0 : 0.0;
    } else if (error != std::errc{} || ptr != literal.data() + literal.size()) {
      bad("not a number");
    }
    value.kind_ = JsonValue::Kind::number;
    value.number_ = number;
    value.integer_literal_ = integer;
    value.text_ = std::string(literal);
    advance(end - pos_);
  }

  // A string literal at the current '"'; escapes decoded, \uXXXX (with surrogate pairs) as UTF-8.
  // Other bytes, valid UTF-8 or not, pass through; raw control characters are rejected.
  std::string parse_string() {
    const Position start = position();
    advance(1);  // '"'
    std::string out;
    while (true) {
      if (at_end()) error_at(start, "unterminated string");
      const char c = peek();
      if (c == '"') {
        advance(1);
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) {
        if (c == '\n') error_at(start, "unterminated string (a line break inside a string must be written \\n)");
        error_here("control character ", shown(c), " in a string (write it as an escape, e.g. \\u00",
                   hex(static_cast<unsigned char>(c), 2), ")");
      }
      if (c != '\\') {
        out += c;
        advance(1);
        continue;
      }
      const Position escape = position();
      advance(1);  // '\'
      if (at_end()) error_at(start, "unterminated string");
      const char e = peek();
      advance(1);
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': append_utf8(out, parse_code_point(escape)); break;
        default:
          error_at(escape, "invalid escape '\\",
                   printable(e) ? std::string(1, e) : "x" + hex(static_cast<unsigned char>(e), 2),
                   "' in a string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)");
      }
    }
  }

  // After "\u": four hex digits, and for a high surrogate the "\uXXXX" of its low half.
  std::uint32_t parse_code_point(const Position& escape) {
    const std::uint32_t first = parse_hex4(escape);
    if (first >= 0xDC00 && first <= 0xDFFF) error_at(escape, "unpaired low surrogate \\u", hex(first, 4));
    if (first < 0xD800 || first > 0xDBFF) return first;
    if (text_.substr(pos_, 2) != "\\u") {
      error_at(escape, "unpaired high surrogate \\u", hex(first, 4), " (expected \\uDC00-\\uDFFF next)");
    }
    const Position second_escape = position();
    advance(2);
    const std::uint32_t second = parse_hex4(second_escape);
    if (second < 0xDC00 || second > 0xDFFF) {
      error_at(escape, "high surrogate \\u", hex(first, 4), " followed by \\u", hex(second, 4),
               ", not a low surrogate");
    }
    return 0x10000 + ((first - 0xD800) << 10) + (second - 0xDC00);
  }

  std::uint32_t parse_hex4(const Position& escape) {
    std::uint32_t code = 0;
    for (int i = 0; i < 4; ++i) {
      if (at_end() || !is_hex(peek())) error_at(escape, "\\u must be followed by four hex digits");
      const char c = peek();
      const std::uint32_t digit = is_digit(c) ? static_cast<std::uint32_t>(c - '0')
                                              : static_cast<std::uint32_t>((c | 0x20) - 'a' + 10);
      code = code * 16 + digit;
      advance(1);
    }
    return code;
  }

  static void append_utf8(std::string& out, std::uint32_t code) {
    const auto byte = [&](std::uint32_t bits) { out += static_cast<char>(static_cast<unsigned char>(bits)); };
    if (code < 0x80) {
      byte(code);
    } else if (code < 0x800) {
      byte(0xC0 | (code >> 6));
      byte(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      byte(0xE0 | (code >> 12));
      byte(0x80 | ((code >> 6) & 0x3F));
      byte(0x80 | (code & 0x3F));
    } else {
      byte(0xF0 | (code >> 18));
      byte(0x80 | ((code >> 12) & 0x3F));
      byte(0x80 | ((code >> 6) & 0x3F));
      byte(0x80 | (code & 0x3F));
    }
  }

  // --- positions and errors ----------------------------------------------------------------------------

  [[nodiscard]] Position position() const { return {line_, pos_ - line_start_ + 1}; }

  JsonValue start_value(std::string path) const {
    JsonValue value;
    value.source_ = source_;
    const Position here = position();
    value.line_ = here.line;
    value.column_ = here.column;
    value.path_ = std::move(path);
    return value;
  }

  template <class... Parts>
  [[noreturn]] void error_at(const Position& where, const Parts&... parts) const {
    fail(*source_ + ":" + std::to_string(where.line) + ":" + std::to_string(where.column), parts...);
  }

  template <class... Parts>
  [[noreturn]] void error_here(const Parts&... parts) const {
    error_at(position(), parts...);
  }

  // --- characters --------------------------------------------------------------------------------------

  [[nodiscard]] bool at_end() const noexcept { return pos_ >= text_.size(); }
  [[nodiscard]] char peek() const noexcept { return text_[pos_]; }

  void advance(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      if (text_[pos_++] == '\n') {
        ++line_;
        line_start_ = pos_;
      }
    }
  }

  bool consume(char expected) {
    if (at_end() || peek() != expected) return false;
    advance(1);
    return true;
  }

  void skip_whitespace() {
    while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) advance(1);
  }

  [[nodiscard]] std::string shown_or_end() const { return at_end() ? "end of input" : shown(peek()); }

  static bool is_digit(char c) { return c >= '0' && c <= '9'; }
  static bool is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
  static bool is_hex(char c) { return is_digit(c) || ((c | 0x20) >= 'a' && (c | 0x20) <= 'f'); }
  static bool printable(char c) { return c >= 0x20 && c < 0x7F; }

  static std::string hex(std::uint32_t value, int width) {
    constexpr char digits[] = "0123456789ABCDEF";
    std::string out(static_cast<std::size_t>(width), '0');
    for (int i = width - 1; i >= 0; --i, value >>= 4) out[static_cast<std::size_t>(i)] = digits[value & 0xF];
    return out;
  }

  // A character for a message: 'x' if printable, else its byte value.
  static std::string shown(char c) {
    if (printable(c)) return std::string("'") + c + "'";
    return "byte 0x" + hex(static_cast<unsigned char>(c), 2);
  }

  static std::string describe_path(const std::string& path) { return path.empty() ? "the document" : path; }

  // `parent.key`, or `parent["odd key"]` when the key is not a plain identifier.
  static std::string member_path(const std::string& parent, const std::string& key) {
    bool plain = !key.empty() && !is_digit(key.front());
    for (char c : key) plain = plain && (is_letter(c) || is_digit(c) || c == '_' || c == '-');
    if (!plain) return parent + "[" + JsonValue::quote_for_message(key) + "]";
    return parent.empty() ? key : parent + "." + key;
  }

  std::string_view text_;
  std::shared_ptr<const std::string> source_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t line_start_ = 0;
};

}  // namespace detail

/// Parses one JSON document. `source` names it in errors (a file name); `root_path` is the path of the
/// root value in messages ("" leaves it out). Syntax errors are mapg::Error `SOURCE:LINE:COL: ...`.
[[nodiscard]] inline JsonValue parse_json(std::string_view text, std::string source = "<json>",
                                          std::string root_path = "") {
  return detail::JsonParser(text, std::move(source)).parse_document(std::move(root_path));
}

/// Reads and parses the file at `path` (its name is the source in errors); mapg::Error naming the
/// path if it cannot be read.
[[nodiscard]] inline JsonValue read_json_file(const std::filesystem::path& path, std::string root_path = "") {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) fail("read_json_file", "'", path.string(), "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("read_json_file", "cannot open '", path.string(), "' for reading");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) fail("read_json_file", "failed while reading '", path.string(), "'");
  return parse_json(content.str(), path.string(), std::move(root_path));
}

}  // namespace mapg
