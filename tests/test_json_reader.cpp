// Tests of the JSON reader (include/mapg/train/json_reader.hpp): values of every kind, origins and paths
// in error messages, each syntax error, integer demands, check_keys, a round trip through JsonWriter,
// and random input that must parse or throw mapg::Error.

#include "mapg/train/json_reader.hpp"
#include "mapg/train/json_writer.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// The message of the mapg::Error that `action` throws; a test failure if it throws nothing.
template <class Action>
std::string error_of(Action&& action) {
  try {
    action();
  } catch (const mapg::Error& error) {
    return error.what();
  }
  FAIL("no mapg::Error was thrown");
  return {};
}

std::string parse_error(std::string_view text) {
  return error_of([&] { (void)mapg::parse_json(text, "doc.json"); });
}

}  // namespace

TEST_CASE("json: values of every kind parse to their kinds and values", "[json]") {
  const mapg::JsonValue doc = mapg::parse_json(
      R"({"n": null, "t": true, "f": false, "i": -42, "x": 2.5e-1, "s": "a\"b\\c\/\b\f\n\r\t",
          "u": "\u00e9\u20ac\ud83d\ude00", "raw": "é", "a": [1, [], {}], "o": {"k": "v"}, "z": 0, "neg0": -0.0})",
      "doc.json");
  REQUIRE(doc.is_object());
  CHECK(doc.at("n").is_null());
  CHECK(doc.at("t").as_bool());
  CHECK_FALSE(doc.at("f").as_bool());
  CHECK(doc.at("i").as_int64() == -42);
  CHECK(doc.at("i").is_integer_literal());
  CHECK(doc.at("x").as_double() == 0.25);
  CHECK_FALSE(doc.at("x").is_integer_literal());
  CHECK(doc.at("s").as_string() == "a\"b\\c/\b\f\n\r\t");
  CHECK(doc.at("u").as_string() == "\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
  CHECK(doc.at("raw").as_string() == "\xC3\xA9");
  const auto& array = doc.at("a").as_array();
  REQUIRE(array.size() == 3);
  CHECK(array[0].as_uint64() == 1);
  CHECK(array[1].as_array().empty());
  CHECK(array[2].members().empty());
  CHECK(doc.at("o").at("k").as_string() == "v");
  CHECK(doc.at("z").as_int64() == 0);
  CHECK(doc.at("neg0").as_double() == 0.0);
  CHECK(doc.find("missing") == nullptr);
  CHECK(doc.find("t") == &doc.at("t"));

  CHECK(mapg::parse_json("  17 ").as_int64() == 17);
  CHECK(mapg::parse_json("\"x\"").as_string() == "x");
  CHECK(mapg::parse_json("null").is_null());
  CHECK(mapg::parse_json("[]").as_array().empty());
  CHECK(mapg::parse_json("\xEF\xBB\xBF{}").is_object());  // a byte-order mark is skipped
  // Invalid UTF-8 passes through as bytes.
  CHECK(mapg::parse_json("\"\xFF\xFE\"").as_string() == "\xFF\xFE");
}

TEST_CASE("json: objects keep their member order", "[json]") {
  const mapg::JsonValue doc = mapg::parse_json(R"({"zeta": 1, "alpha": 2, "mid": 3})");
  std::vector<std::string> keys;
  std::vector<std::int64_t> values;
  for (const auto& [key, value] : doc.members()) {
    keys.push_back(key);
    values.push_back(value.as_int64());
  }
  CHECK(keys == std::vector<std::string>{"zeta", "alpha", "mid"});
  CHECK(values == std::vector<std::int64_t>{1, 2, 3});
}

TEST_CASE("json: values know their source, line, column and path", "[json]") {
  const std::string text =
      "{\n"
      "  \"agents\": [\n"
      "    {\"heads\": 5},\n"
      "    {\"name\": \"b\",\n"
      "     \"heads\": \"ten\"}\n"
      "  ],\n"
      "  \"odd key\": {\"x\": [true]}\n"
      "}\n";
  const mapg::JsonValue doc = mapg::parse_json(text, "table.json");
  const mapg::JsonValue& heads = doc.at("agents").as_array()[1].at("heads");
  CHECK(heads.source() == "table.json");
  CHECK(heads.line() == 5);
  CHECK(heads.column() == 15);
  CHECK(heads.path() == "agents[1].heads");
  CHECK(doc.path().empty());
  CHECK(doc.at("odd key").at("x").as_array()[0].path() == "[\"odd key\"].x[0]");

  CHECK_THAT(error_of([&] { (void)heads.as_int64(); }),
             Contains("table.json:5:15: agents[1].heads: must be an integer, got \"ten\""));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").as_string(); }),
             Contains("table.json:2:13: agents: must be a string, got an array"));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").as_array()[0].as_array(); }),
             Contains("table.json:3:5: agents[0]: must be an array, got an object"));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").as_array()[0].at("heads").as_bool(); }),
             Contains("agents[0].heads: must be true or false, got 5"));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").as_array()[1].at("gamma"); }),
             Contains("table.json:4:5: agents[1]: missing required field 'gamma'"));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").members(); }), Contains("agents: must be an object, got an array"));
  CHECK_THAT(error_of([&] { (void)doc.at("agents").find("x"); }), Contains("must be an object"));
  // The root is unnamed unless the caller names it.
  CHECK_THAT(error_of([&] { (void)doc.at("seed"); }), Contains("table.json:1:1: missing required field 'seed'"));
  const mapg::JsonValue named = mapg::parse_json("{\"a\": null}", "run.json", "config");
  CHECK(named.at("a").path() == "config.a");
  CHECK_THAT(error_of([&] { (void)named.at("a").as_double(); }),
             Contains("run.json:1:7: config.a: must be a number, got null"));
  // Long strings are cut in messages; control characters are shown escaped.
  const std::string long_message =
      error_of([&] { (void)mapg::parse_json("\"" + std::string(500, 'y') + "\\n\"").as_int64(); });
  CHECK_THAT(long_message, Contains("\"..."));
  CHECK(long_message.size() < 200);
}

TEST_CASE("json: fail_here raises the caller's own error at the value", "[json]") {
  const mapg::JsonValue doc = mapg::parse_json("{\n  \"heads\": 0\n}", "table.json");
  const mapg::JsonValue& heads = doc.at("heads");
  const std::int64_t n = heads.as_int64();
  const std::string message = error_of([&] { heads.fail_here("must be >= 1, got ", n); });
  CHECK_THAT(message, Contains("table.json:2:12: heads: must be >= 1, got 0"));
  CHECK(heads.where() == "table.json:2:12: heads");
}

TEST_CASE("json: integer demands are exact and range-checked", "[json]") {
  const auto value = [](std::string_view text) { return mapg::parse_json(text, "n.json"); };
  CHECK(value("9223372036854775807").as_int64() == std::numeric_limits<std::int64_t>::max());
  CHECK(value("-9223372036854775808").as_int64() == std::numeric_limits<std::int64_t>::min());
  CHECK(value("18446744073709551615").as_uint64() == std::numeric_limits<std::uint64_t>::max());
  CHECK(value("9007199254740993").as_int64() == 9007199254740993);  // not representable as a double
  CHECK(value("1e3").as_int64() == 1000);
  CHECK(value("2.0").as_uint64() == 2);
  CHECK(value("-0").as_uint64() == 0);
  CHECK(value("-1.5e1").as_double() == -15.0);

  CHECK_THAT(error_of([&] { (void)value("2.5").as_int64(); }), Contains("n.json:1:1: must be an integer, got 2.5"));
  CHECK_THAT(error_of([&] { (void)value("1e300").as_int64(); }), Contains("must be an integer, got 1e300"));
  CHECK_THAT(error_of([&] { (void)value("9223372036854775808").as_int64(); }),
             Contains("must be an integer in [-9223372036854775808, 9223372036854775807], got 9223372036854775808"));
  CHECK_THAT(error_of([&] { (void)value("-1").as_uint64(); }),
             Contains("must be an integer in [0, 18446744073709551615], got -1"));
  CHECK_THAT(error_of([&] { (void)value("-1e0").as_uint64(); }), Contains("in [0, 18446744073709551615], got -1e0"));
  CHECK_THAT(error_of([&] { (void)value("true").as_int64(); }), Contains("must be an integer, got true"));
  CHECK_THAT(error_of([&] { (void)value("\"3\"").as_uint64(); }), Contains("must be an integer, got \"3\""));
}

TEST_CASE("json: check_keys names the first unknown key and the allowed ones", "[json]") {
  const mapg::JsonValue doc = mapg::parse_json("{\"agents\": [{\"heads\": 2, \"haeds\": 3, \"x\": 1}]}", "exp.json");
  const mapg::JsonValue& agent = doc.at("agents").as_array()[0];
  CHECK_NOTHROW(agent.check_keys({"heads", "haeds", "x"}));
  CHECK_NOTHROW(doc.check_keys({"agents", "seed"}));
  const std::string message = error_of([&] { agent.check_keys({"heads", "gamma", "x"}); });
  CHECK_THAT(message, Contains("exp.json:1:35: agents[0].haeds: unknown field 'haeds'") &&
                          Contains("allowed: 'heads', 'gamma', 'x'"));
  CHECK_THAT(error_of([&] { doc.check_keys({}); }), Contains("unknown field 'agents' (allowed: none)"));
  CHECK_THAT(error_of([&] { doc.at("agents").check_keys({"a"}); }),
             Contains("agents: must be an object, got an array"));
}

TEST_CASE("json: each syntax error names its place and cause", "[json]") {
  CHECK_THAT(parse_error(""), Contains("doc.json:1:1: empty document"));
  CHECK_THAT(parse_error("  \n "), Contains("doc.json:2:2: empty document"));
  CHECK_THAT(parse_error("{\"a\": @}"), Contains("doc.json:1:7: unexpected '@', expected a value"));
  CHECK_THAT(parse_error("[\x01]"), Contains("doc.json:1:2: unexpected byte 0x01"));
  CHECK_THAT(parse_error("{\"a\": 1 \"b\": 2}"),
             Contains("1:9: expected ',' or '}' after a member of the document, got '\"'"));
  CHECK_THAT(parse_error("{\"a\": [1 2]}"), Contains("1:10: expected ',' or ']' after an element of a, got '2'"));
  CHECK_THAT(parse_error("{a: 1}"), Contains("1:2: expected a member name in double quotes, got 'a'"));
  CHECK_THAT(parse_error("{\"a\" 1}"), Contains("1:6: expected ':' after member name 'a', got '1'"));
  CHECK_THAT(parse_error("[1, 2"), Contains("1:6: expected ',' or ']'") && Contains("got end of input"));
  CHECK_THAT(parse_error("{\"a\":"), Contains("1:6: unexpected end of input"));

  // Strings.
  CHECK_THAT(parse_error("{\n  \"name\": \"abc"), Contains("doc.json:2:11: unterminated string"));
  CHECK_THAT(parse_error("\"ab\\"), Contains("1:1: unterminated string"));
  CHECK_THAT(parse_error("\"a\nb\""), Contains("1:1: unterminated string"));
  CHECK_THAT(parse_error("\"a\\qb\""), Contains("1:3: invalid escape '\\q'"));
  CHECK_THAT(parse_error("\"a\tb\""), Contains("1:3: control character byte 0x09 in a string"));
  CHECK_THAT(parse_error("\"\\u12G4\""), Contains("1:2: \\u must be followed by four hex digits"));
  CHECK_THAT(parse_error("\"\\uD800\""), Contains("unpaired high surrogate \\uD800"));
  CHECK_THAT(parse_error("\"\\uD800\\u0041\""), Contains("not a low surrogate"));
  CHECK_THAT(parse_error("\"\\uDC00\""), Contains("unpaired low surrogate \\uDC00"));

  // Commas, trailing garbage, duplicates.
  CHECK_THAT(parse_error("[1, 2,]"), Contains("1:7: trailing comma before ']'"));
  CHECK_THAT(parse_error("{\"a\": 1,\n}"), Contains("2:1: trailing comma before '}'"));
  CHECK_THAT(parse_error("[,]"), Contains("1:2: unexpected ','"));
  CHECK_THAT(parse_error("{} x"), Contains("1:4: unexpected 'x' after the end of the document"));
  CHECK_THAT(parse_error("1 2"), Contains("after the end of the document"));
  CHECK_THAT(parse_error("{\"a\": 1, \"b\": {\"c\": 1, \"c\": 2}}"),
             Contains("1:24: duplicate key 'c' in b") && Contains("line 1, column 21"));

  // Numbers and literals.
  CHECK_THAT(parse_error("NaN"), Contains("1:1: invalid literal 'NaN' (JSON has no NaN or Infinity)"));
  CHECK_THAT(parse_error("[Infinity]"), Contains("1:2: invalid literal 'Infinity'"));
  CHECK_THAT(parse_error("-Infinity"), Contains("invalid number '-Infinity'") && Contains("no NaN or Infinity"));
  CHECK_THAT(parse_error("True"), Contains("invalid literal 'True'"));
  CHECK_THAT(parse_error("nul"), Contains("invalid literal 'nul'"));
  CHECK_THAT(parse_error("012"), Contains("invalid number '012': leading zeros"));
  CHECK_THAT(parse_error("1."), Contains("invalid number '1.': expected a digit after '.'"));
  CHECK_THAT(parse_error(".5"), Contains("unexpected '.'"));
  CHECK_THAT(parse_error("1e"), Contains("expected a digit in the exponent"));
  CHECK_THAT(parse_error("+1"), Contains("unexpected '+'"));
  CHECK_THAT(parse_error("-"), Contains("invalid number '-': expected a digit"));
  CHECK_THAT(parse_error("1.5x"), Contains("invalid number '1.5x'"));
  CHECK_THAT(parse_error("1e400"), Contains("invalid number '1e400': out of range for a double"));
  CHECK(mapg::parse_json("1e-400").as_double() == 0.0);  // underflow rounds to zero, as in any reader

  // Nesting: deep input is an error, not a stack overflow.
  const auto nested = [](int depth) { return std::string(static_cast<std::size_t>(depth), '[') +
                                             std::string(static_cast<std::size_t>(depth), ']'); };
  CHECK_NOTHROW(mapg::parse_json(nested(mapg::detail::JsonParser::max_depth)));
  CHECK_THAT(parse_error(nested(mapg::detail::JsonParser::max_depth + 1)), Contains("nesting deeper than 256"));
  CHECK_THAT(parse_error(std::string(1000000, '[')), Contains("nesting deeper than 256"));
  CHECK_THAT(parse_error(std::string(100000, '{')), Contains("expected a member name"));
}

TEST_CASE("json: read_json_file names the file in errors", "[json]") {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_json_reader_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "table.json";
  {
    std::ofstream out(path);
    out << "{\n  \"heads\": \"ten\"\n}\n";
  }
  const mapg::JsonValue doc = mapg::read_json_file(path);
  CHECK(doc.source() == path.string());
  CHECK_THAT(error_of([&] { (void)doc.at("heads").as_uint64(); }),
             Contains(path.string() + ":2:12: heads: must be an integer, got \"ten\""));
  CHECK_THAT(error_of([&] { (void)mapg::read_json_file(dir / "missing.json"); }),
             Contains("cannot open '" + (dir / "missing.json").string() + "'"));
  CHECK_THAT(error_of([&] { (void)mapg::read_json_file(dir); }), Contains("is a directory"));
  {
    std::ofstream out(path);
    out << "[1,\n2,]";
  }
  CHECK_THAT(error_of([&] { (void)mapg::read_json_file(path); }),
             StartsWith("mapg: " + path.string() + ":2:3: trailing comma"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("json: a document written by JsonWriter reads back equal", "[json]") {
  mapg::JsonWriter json;
  json.begin_object()
      .field("name", "run \"one\"\n\ttab\x01")
      .field("seed", std::uint64_t{18446744073709551615ULL})
      .field("offset", std::int64_t{-9223372036854775807LL - 1})
      .field("gamma", 0.99)
      .field("tiny", 5e-324)
      .field("third", 1.0 / 3.0)
      .field("flag", true)
      .key("none").null()
      .key("heads").begin_array().value(1).value(2.5).value("x").begin_object().end_object().end_array()
      .key("empty").begin_array().end_array()
      .key("agent").begin_object().field("lr", 1e-3).key("layers").begin_array().value(64).value(64).end_array()
      .end_object()
      .end_object();
  const mapg::JsonValue doc = mapg::parse_json(json.str(), "config.json");

  CHECK(doc.at("name").as_string() == "run \"one\"\n\ttab\x01");
  CHECK(doc.at("seed").as_uint64() == 18446744073709551615ULL);
  CHECK(doc.at("offset").as_int64() == std::numeric_limits<std::int64_t>::min());
  CHECK(doc.at("gamma").as_double() == 0.99);
  CHECK(doc.at("tiny").as_double() == 5e-324);
  CHECK(doc.at("third").as_double() == 1.0 / 3.0);
  CHECK(doc.at("flag").as_bool());
  CHECK(doc.at("none").is_null());
  CHECK(doc.at("heads").as_array().size() == 4);
  CHECK(doc.at("agent").at("layers").as_array()[1].as_int64() == 64);
  CHECK(doc.at("agent").at("layers").as_array()[1].path() == "agent.layers[1]");

  // Content equality ignores origins: the same document, formatted differently, compares equal.
  const mapg::JsonValue compact = mapg::parse_json(
      R"({"name":"run \"one\"\n\ttab\u0001","seed":18446744073709551615,"offset":-9223372036854775808,)"
      R"("gamma":0.99,"tiny":5e-324,"third":0.3333333333333333,"flag":true,"none":null,)"
      R"("heads":[1,2.5,"x",{}],"empty":[],"agent":{"lr":0.001,"layers":[64,64]}})");
  CHECK(doc == compact);
  const mapg::JsonValue reordered = mapg::parse_json(R"({"seed":1,"name":"a"})");
  CHECK_FALSE(reordered == mapg::parse_json(R"({"name":"a","seed":1})"));
  CHECK_FALSE(mapg::parse_json("18446744073709551615") == mapg::parse_json("18446744073709551614"));
}

TEST_CASE("json: random bytes and truncated documents parse or throw mapg::Error", "[json]") {
  mapg::JsonWriter json;
  json.begin_object()
      .field("name", "caf\xC3\xA9 \"q\"")
      .key("agents").begin_array()
      .begin_object().field("heads", 5).field("lr", 1e-4).key("tags").begin_array().value("a").null().end_array()
      .end_object()
      .begin_object().field("heads", -2).field("flag", false).end_object()
      .end_array()
      .end_object();
  const std::string valid = json.str() + " [\"\\ud83d\\ude00\", 1.5e+3, -0]";  // trailing garbage on purpose
  const std::string alphabet = "{}[],:\"\\ntrufalse0123456789.-+eE \n\tu\x01\xFF";

  std::mt19937 rng(12345);
  int parsed = 0;
  int rejected = 0;
  const auto attempt = [&](const std::string& text) {
    try {
      const mapg::JsonValue value = mapg::parse_json(text, "fuzz.json");
      ++parsed;
      // Exercise the accessors too: they may throw mapg::Error, nothing else.
      try {
        if (value.is_object()) value.check_keys({"name"});
        (void)value.as_int64();
      } catch (const mapg::Error&) {
      }
    } catch (const mapg::Error& error) {
      ++rejected;
      CHECK_THAT(std::string(error.what()), StartsWith("mapg: fuzz.json:"));
    }
  };
  const auto random_below = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };

  for (std::size_t length = 0; length <= valid.size(); ++length) attempt(valid.substr(0, length));
  for (int i = 0; i < 2000; ++i) {
    std::string text(random_below(40), ' ');
    for (char& c : text) c = alphabet[random_below(alphabet.size())];
    attempt(text);
  }
  for (int i = 0; i < 2000; ++i) {
    std::string text(random_below(30), ' ');
    for (char& c : text) c = static_cast<char>(random_below(256));
    attempt(text);
  }
  for (int i = 0; i < 2000; ++i) {
    std::string text = valid;
    for (std::size_t edits = 1 + random_below(3); edits > 0; --edits) {
      text[random_below(text.size())] = alphabet[random_below(alphabet.size())];
    }
    attempt(text.substr(0, random_below(text.size() + 1)));
  }
  CHECK(parsed + rejected == static_cast<int>(valid.size()) + 1 + 6000);
  CHECK(rejected > 0);
  CHECK(parsed > 0);  // at least the prefix that ends with the first document
}
