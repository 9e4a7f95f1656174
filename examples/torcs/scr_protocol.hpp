#pragma once
// The text of TORCS's SCR protocol (SCR manual §4–7): messages made of `(tag v1 v2 …)` groups, the
// sensor message the server sends, the action message the client answers, and the `SCR(init …)` handshake.

#include "mapg/core/error.hpp"
#include "torcs/simulation.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::torcs {

/// The special strings of the protocol.
inline constexpr std::string_view scr_identified = "***identified***";
inline constexpr std::string_view scr_shutdown = "***shutdown***";
inline constexpr std::string_view scr_restart = "***restart***";

/// Limits that keep a hostile datagram from costing much: a UDP datagram is at most 64 KiB anyway.
inline constexpr std::size_t scr_max_message = 65536;
inline constexpr std::size_t scr_max_groups = 64;
inline constexpr std::size_t scr_max_values = 16384;  ///< per group (vtorcs's 64·64·3 image fits)

/// One `(tag v1 v2 …)` group.
struct ScrGroup {
  std::string tag;
  std::vector<double> values;
};

/// A parsed message: its groups in order. `find(tag)` returns the first group with that tag or nullptr.
struct ScrMessage {
  std::vector<ScrGroup> groups;

  [[nodiscard]] const ScrGroup* find(std::string_view tag) const {
    for (const auto& g : groups) {
      if (g.tag == tag) return &g;
    }
    return nullptr;
  }
};

/// Strips the trailing NUL bytes the server appends (it sends strlen + 1 bytes).
[[nodiscard]] inline std::string_view scr_trim(std::string_view text) {
  while (!text.empty() && text.back() == '\0') text.remove_suffix(1);
  return text;
}

/// Parses a message. Groups may be separated by white space; anything else outside a group, an empty or
/// non-alphanumeric tag, a value that is not a finite number, a nested or unclosed group, or more than
/// the limits above throws mapg::Error naming the byte offset. Indices never leave `text`.
inline ScrMessage parse_scr_message(std::string_view text) {
  text = scr_trim(text);
  const auto bad = [&](std::size_t at, const auto&... parts) {
    fail("torcs.parse_scr_message", "at byte ", at, ": ", parts...);
  };
  if (text.size() > scr_max_message) bad(0, "message of ", text.size(), " bytes exceeds ", scr_max_message);
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  const auto tag_char = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  };
  ScrMessage message;
  std::size_t i = 0;
  while (i < text.size()) {
    if (space(text[i])) {
      ++i;
      continue;
    }
    if (text[i] != '(') bad(i, "expected '(' to open a group");
    if (message.groups.size() >= scr_max_groups) bad(i, "more than ", scr_max_groups, " groups");
    ++i;
    ScrGroup group;
    const std::size_t tag_start = i;
    while (i < text.size() && tag_char(text[i])) ++i;
    if (i == tag_start) bad(i, "a group needs a tag of letters, digits or '_'");
    group.tag.assign(text.substr(tag_start, i - tag_start));
    for (;;) {
      while (i < text.size() && space(text[i])) ++i;
      if (i >= text.size()) bad(i, "group '", group.tag, "' is not closed with ')'");
      if (text[i] == ')') {
        ++i;
        break;
      }
      if (text[i] == '(') bad(i, "groups cannot nest (in '", group.tag, "')");
      std::size_t end = i;
      while (end < text.size() && !space(text[end]) && text[end] != ')' && text[end] != '(') ++end;
      const std::string_view token = text.substr(i, end - i);
      double v = 0.0;
      const char* first = token.data();
      const char* last = token.data() + token.size();
      if (!token.empty() && *first == '+') ++first;  // from_chars does not take a leading '+'
      const auto [ptr, ec] = std::from_chars(first, last, v);
      if (ec != std::errc{} || ptr != last || !std::isfinite(v)) {
        bad(i, "value '", std::string(token), "' of '", group.tag, "' is not a finite number");
      }
      if (group.values.size() >= scr_max_values) bad(i, "group '", group.tag, "' has more than ", scr_max_values, " values");
      group.values.push_back(v);
      i = end;
    }
    message.groups.push_back(std::move(group));
  }
  return message;
}

/// What a client sends each tick (SCR Table 3). Missing tags take these defaults on the server.
struct ScrAction {
  double accel = 0.0;   ///< [0, 1]
  double brake = 0.0;   ///< [0, 1]
  double clutch = 0.0;  ///< [0, 1] (the simulator's clutch is automatic; accepted and ignored)
  int gear = 1;         ///< −1..6
  double steer = 0.0;   ///< [−1, 1], +1 full left
  int focus = 360;      ///< degrees in [−90, 90], anything else: no focus request
  int meta = 0;         ///< 1 asks the server to restart the race
};

namespace detail {

inline void put_group(std::ostringstream& out, const char* tag, double v) { out << '(' << tag << ' ' << v << ')'; }

template <std::size_t N>
void put_group(std::ostringstream& out, const char* tag, const std::array<double, N>& v) {
  out << '(' << tag;
  for (const double x : v) out << ' ' << x;
  out << ')';
}

inline double scalar_of(const ScrGroup& g) {
  if (g.values.size() != 1) fail("torcs.scr", "tag '", g.tag, "' needs 1 value (got ", g.values.size(), ")");
  return g.values[0];
}

inline int int_of(const ScrGroup& g) {
  const double v = scalar_of(g);
  if (!(v >= -1e6 && v <= 1e6)) fail("torcs.scr", "tag '", g.tag, "' is out of range (got ", v, ")");
  return static_cast<int>(std::lround(v));
}

}  // namespace detail

/// The action message, e.g. `(accel 0.5)(brake 0)(gear 2)(steer -0.1)(clutch 0)(focus 360)(meta 0)`.
/// Values are written with 9 significant digits (snakeoil writes 3 decimals; the server reads either).
inline std::string format_scr_action(const ScrAction& a) {
  std::ostringstream out;
  out.precision(9);
  detail::put_group(out, "accel", a.accel);
  detail::put_group(out, "brake", a.brake);
  out << "(gear " << a.gear << ")";
  detail::put_group(out, "steer", a.steer);
  detail::put_group(out, "clutch", a.clutch);
  out << "(focus " << a.focus << ")(meta " << a.meta << ")";
  return out.str();
}

/// Reads an action message on the server: unknown tags are ignored, missing ones take the defaults, values
/// are clamped to their ranges as the server does (steer to [−1, 1], pedals to [0, 1], gear to −1..6).
inline ScrAction parse_scr_action(const ScrMessage& m) {
  ScrAction a;
  const auto clamp01 = [](double v) { return std::clamp(v, 0.0, 1.0); };
  if (const auto* g = m.find("accel")) a.accel = clamp01(detail::scalar_of(*g));
  if (const auto* g = m.find("brake")) a.brake = clamp01(detail::scalar_of(*g));
  if (const auto* g = m.find("clutch")) a.clutch = clamp01(detail::scalar_of(*g));
  if (const auto* g = m.find("gear")) a.gear = std::clamp(detail::int_of(*g), -1, 6);
  if (const auto* g = m.find("steer")) a.steer = std::clamp(detail::scalar_of(*g), -1.0, 1.0);
  if (const auto* g = m.find("focus")) {
    a.focus = g->values.empty() ? 360 : static_cast<int>(std::lround(std::clamp(g->values[0], -1e6, 1e6)));
    if (a.focus < -90 || a.focus > 90) a.focus = 360;
  }
  if (const auto* g = m.find("meta")) a.meta = detail::int_of(*g) == 1 ? 1 : 0;
  return a;
}

/// The sensor message the server sends, in the server's order, with the C++ stream's default 6 digits.
inline std::string format_scr_sensors(const Sensors& s) {
  std::ostringstream out;
  detail::put_group(out, "angle", s.angle);
  detail::put_group(out, "curLapTime", s.cur_lap_time);
  detail::put_group(out, "damage", s.damage);
  detail::put_group(out, "distFromStart", s.dist_from_start);
  detail::put_group(out, "distRaced", s.dist_raced);
  detail::put_group(out, "fuel", s.fuel);
  out << "(gear " << s.gear << ")";
  detail::put_group(out, "lastLapTime", s.last_lap_time);
  detail::put_group(out, "opponents", s.opponents);
  out << "(racePos " << s.race_pos << ")";
  detail::put_group(out, "rpm", s.rpm);
  detail::put_group(out, "speedX", s.speed_x);
  detail::put_group(out, "speedY", s.speed_y);
  detail::put_group(out, "speedZ", s.speed_z);
  detail::put_group(out, "track", s.track);
  detail::put_group(out, "trackPos", s.track_pos);
  detail::put_group(out, "wheelSpinVel", s.wheel_spin_vel);
  detail::put_group(out, "z", s.z);
  detail::put_group(out, "focus", s.focus);
  return out.str();
}

/// Reads a sensor message on the client. The 29 observation sensors (angle, track ×19, trackPos,
/// speedX/Y/Z, wheelSpinVel ×4, rpm) are required; the rest default. A missing tag or a wrong count
/// throws mapg::Error naming the tag.
inline Sensors parse_scr_sensors(const ScrMessage& m) {
  Sensors s;
  const auto need = [&](std::string_view tag, std::size_t count) -> const ScrGroup& {
    const ScrGroup* g = m.find(tag);
    if (g == nullptr) fail("torcs.parse_scr_sensors", "the message has no '", tag, "'");
    if (g->values.size() != count) {
      fail("torcs.parse_scr_sensors", "'", tag, "' needs ", count, " values (got ", g->values.size(), ")");
    }
    return *g;
  };
  const auto copy = [](const ScrGroup& g, auto& array) {
    for (std::size_t i = 0; i < array.size(); ++i) array[i] = g.values[i];
  };
  s.angle = need("angle", 1).values[0];
  copy(need("track", 19), s.track);
  s.track_pos = need("trackPos", 1).values[0];
  s.speed_x = need("speedX", 1).values[0];
  s.speed_y = need("speedY", 1).values[0];
  s.speed_z = need("speedZ", 1).values[0];
  copy(need("wheelSpinVel", 4), s.wheel_spin_vel);
  s.rpm = need("rpm", 1).values[0];
  const auto optional = [&](std::string_view tag, double& into) {
    if (m.find(tag) != nullptr) into = need(tag, 1).values[0];
  };
  optional("curLapTime", s.cur_lap_time);
  optional("damage", s.damage);
  optional("distFromStart", s.dist_from_start);
  optional("distRaced", s.dist_raced);
  optional("fuel", s.fuel);
  optional("lastLapTime", s.last_lap_time);
  optional("z", s.z);
  if (m.find("gear") != nullptr) s.gear = detail::int_of(need("gear", 1));
  if (m.find("racePos") != nullptr) s.race_pos = detail::int_of(need("racePos", 1));
  if (m.find("opponents") != nullptr) copy(need("opponents", 36), s.opponents);
  if (m.find("focus") != nullptr) copy(need("focus", 5), s.focus);
  return s;
}

/// The client's identification: `<id>(init a1 … a19)` with the rangefinder angles in degrees.
inline std::string format_scr_init(std::string_view id, const std::array<double, 19>& angles) {
  std::ostringstream out;
  out << id;
  detail::put_group(out, "init", angles);
  return out.str();
}

/// The server's reading of an identification datagram: nullopt unless its first 3 characters are "SCR"
/// (vtorcs compares 3 characters); otherwise the 19 angles of its `(init …)`, or the server's default
/// angles when that part does not parse, as the server does.
inline std::optional<std::array<double, 19>> parse_scr_init(std::string_view text) {
  text = scr_trim(text);
  if (text.size() < 3 || text.substr(0, 3) != "SCR") return std::nullopt;
  const auto open = text.find('(');
  if (open == std::string_view::npos) return scr_default_track_angles;
  try {
    const ScrMessage m = parse_scr_message(text.substr(open));
    const ScrGroup* g = m.find("init");
    if (g == nullptr || g->values.size() != 19) return scr_default_track_angles;
    std::array<double, 19> angles{};
    for (std::size_t i = 0; i < 19; ++i) {
      if (!(g->values[i] >= -180.0 && g->values[i] <= 180.0)) return scr_default_track_angles;
      angles[i] = g->values[i];
    }
    return angles;
  } catch (const Error&) {
    return scr_default_track_angles;
  }
}

}  // namespace mapg::torcs
