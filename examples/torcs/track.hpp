#pragma once
// A closed racing circuit made of straights and circular arcs, as TORCS describes its tracks (track.h:
// TR_STR / TR_LFT / TR_RGT segments), read from a small text format and validated on load.

#include "mapg/core/error.hpp"
#include "mapg/train/atomic_file.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace mapg::torcs {

/// What a track segment is: TORCS's TR_STR, TR_LFT and TR_RGT.
enum class SegmentKind { straight, left, right };

/// One segment of a track: a straight of `length`, or an arc of centre-line `radius` turning `arc` radians.
/// Built by `Track`, which also fills in where the segment starts (position, heading, distance).
struct Segment {
  SegmentKind kind = SegmentKind::straight;
  double length = 0.0;    ///< m along the centre line (for arcs radius·arc)
  double radius = 0.0;    ///< m, centre line; 0 for straights
  double arc = 0.0;       ///< rad, > 0; 0 for straights
  double friction = 1.2;  ///< surface kFriction, multiplies the tyre mu (asphalt 1.2)
  double x0 = 0.0, y0 = 0.0;  ///< m, start point of the centre line
  double heading0 = 0.0;      ///< rad, direction of the centre line at the start (CCW from +x)
  double start = 0.0;         ///< m, distance from the start line to this segment's start

  /// Signed curvature (1/m): + for left turns, − for right turns, 0 on straights.
  [[nodiscard]] double curvature() const noexcept {
    if (kind == SegmentKind::straight) return 0.0;
    return (kind == SegmentKind::left ? 1.0 : -1.0) / radius;
  }
};

/// A point on the centre line: where it is and which way the track runs.
struct CentrePoint {
  double x = 0.0, y = 0.0, heading = 0.0;
};

/// Where a car stands relative to the track (TORCS's tTrkLocPos).
struct TrackPosition {
  int segment = 0;           ///< index into Track::segments()
  double distance = 0.0;     ///< m from the start line along the centre line, in [0, length)
  double to_middle = 0.0;    ///< m from the centre line, + to the left (TORCS toMiddle)
  double axis_heading = 0.0; ///< rad, direction of the track axis at that point
  double friction = 1.2;     ///< surface friction of the segment
};

namespace detail {

inline double wrap_angle(double a) {  // to [−π, π)
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a < 0.0) a += two_pi;
  return a - std::numbers::pi;
}

}  // namespace detail

/// A validated closed circuit of constant width. Load with `Track::load(path)` or `Track::parse(text)`;
/// ask `locate(x, y)` where a point is and `edge_distance(x, y, direction, range)` for a rangefinder.
///
/// The start line is at the origin, the track starting along +x. Validation (mapg::Error naming the file,
/// the line and the bad value): positive lengths, radii and friction, arcs in (0°, 360°], the inner edge
/// of every arc outside its centre (radius > width/2), a total turn of ±360°, the end meeting the start
/// (within `closure_tolerance` m and 0.05°), and no two parts of the track overlapping. The size is bounded,
/// so that no file can exhaust memory or time (the overlap check samples the centre line every 2 m): a width
/// in [`min_width`, `max_width`], at most `max_segments` segments and `max_length` m of track (radii included).
class Track {
public:
  static constexpr double closure_tolerance = 0.1;  ///< m
  static constexpr double min_width = 1.0;          ///< m
  static constexpr double max_width = 100.0;        ///< m
  static constexpr double max_length = 100'000.0;   ///< m of centre line, and of any radius
  static constexpr std::size_t max_segments = 10'000;

  /// Reads the text format (docs/torcs.md): first line `track 1`, then `name`, `width`, `friction` and
  /// one line per segment: `straight L`, `left R A`, `right R A` (A in degrees), each optionally followed
  /// by `friction F`. `#` starts a comment. `source` names the text in error messages.
  static Track parse(std::string_view text, std::string_view source = "track") {
    Track track;
    const std::string where = "torcs.Track(" + std::string(source) + ")";
    std::istringstream lines{std::string(text)};
    std::string line;
    int number = 0;
    bool have_header = false, have_width = false;
    double default_friction = 1.2;
    double length = 0.0;  // of the segments so far
    while (std::getline(lines, line)) {
      ++number;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      std::istringstream words(line);
      std::string key;
      if (!(words >> key)) continue;
      const auto at = [&](const auto&... parts) { fail(where, "line ", number, ": ", parts...); };
      const auto number_after = [&](std::string_view what) {
        double v = 0.0;
        std::string token;
        if (!(words >> token)) at("'", key, "' needs ", what);
        std::size_t used = 0;
        try {
          v = std::stod(token, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != token.size() || !std::isfinite(v)) at(what, " of '", key, "' is not a number (got '", token, "')");
        return v;
      };
      if (!have_header) {
        if (key != "track") at("the first line must be 'track 1' (got '", key, "')");
        const double version = number_after("a format version");
        if (version != 1.0) at("unsupported track format version ", version, " (this reader knows 1)");
        have_header = true;
        continue;
      }
      if (key == "name") {
        if (!(words >> track.name_)) at("'name' needs a value");
      } else if (key == "width") {
        track.width_ = number_after("a width in m");
        if (!(track.width_ > 0.0)) at("width must be > 0 (got ", track.width_, ")");
        if (track.width_ < min_width || track.width_ > max_width) {
          at("width must be in [", min_width, ", ", max_width, "] m (got ", track.width_, ")");
        }
        have_width = true;
      } else if (key == "friction") {
        default_friction = number_after("a friction factor");
        if (!(default_friction > 0.0)) at("friction must be > 0 (got ", default_friction, ")");
      } else if (key == "straight" || key == "left" || key == "right") {
        if (!have_width) at("'width' must come before the first segment");
        Segment s;
        s.friction = default_friction;
        if (key == "straight") {
          s.kind = SegmentKind::straight;
          s.length = number_after("a length in m");
          if (!(s.length > 0.0)) at("straight length must be > 0 (got ", s.length, ")");
          if (s.length > max_length) at("straight length must be at most ", max_length, " m (got ", s.length, ")");
        } else {
          s.kind = key == "left" ? SegmentKind::left : SegmentKind::right;
          s.radius = number_after("a radius in m");
          const double degrees = number_after("an arc in degrees");
          if (!(s.radius > track.width_ / 2.0)) {
            at("radius must exceed half the width (", track.width_ / 2.0, " m) so the inner edge exists (got ",
               s.radius, ")");
          }
          if (s.radius > max_length) at("radius must be at most ", max_length, " m (got ", s.radius, ")");
          if (!(degrees > 0.0 && degrees <= 360.0)) at("arc must be in (0, 360] degrees (got ", degrees, ")");
          s.arc = degrees * std::numbers::pi / 180.0;
          s.length = s.radius * s.arc;
        }
        std::string option;
        while (words >> option) {
          if (option != "friction") at("unknown segment option '", option, "' (known: friction)");
          s.friction = number_after("a friction factor");
          if (!(s.friction > 0.0)) at("friction must be > 0 (got ", s.friction, ")");
        }
        if (track.segments_.size() == max_segments) at("a track has at most ", max_segments, " segments");
        length += s.length;
        if (length > max_length) {
          at("the track is ", length, " m long up to here, more than the longest allowed (", max_length, " m)");
        }
        track.segments_.push_back(s);
      } else {
        at("unknown key '", key, "' (known: name, width, friction, straight, left, right)");
      }
      std::string extra;
      if (key != "straight" && key != "left" && key != "right" && (words >> extra)) {
        at("unexpected '", extra, "' after '", key, "'");
      }
    }
    if (!have_header) fail(where, "empty: the first line must be 'track 1'");
    if (track.segments_.empty()) fail(where, "has no segments");
    track.layout(where);
    return track;
  }

  /// Reads and parses a track file.
  static Track load(const std::string& path) {
    return parse(read_file(path, "torcs.Track"), path);
  }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] double width() const noexcept { return width_; }
  [[nodiscard]] double length() const noexcept { return length_; }
  [[nodiscard]] const std::vector<Segment>& segments() const noexcept { return segments_; }

  /// The centre line at distance `s` from the start (wrapped into [0, length)).
  [[nodiscard]] CentrePoint point_at(double s) const {
    s = wrap_distance(s);
    const Segment& seg = segments_[segment_at(s)];
    return point_in(seg, s - seg.start);
  }

  /// Index of the segment containing distance `s` (wrapped).
  [[nodiscard]] std::size_t segment_at(double s) const {
    s = wrap_distance(s);
    const auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                                     [](double v, const Segment& seg) { return v < seg.start; });
    return static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - segments_.begin()) - 1));
  }

  [[nodiscard]] double wrap_distance(double s) const {
    s = std::fmod(s, length_);
    if (s < 0.0) s += length_;
    return s >= length_ ? 0.0 : s;
  }

  /// Where the point (x, y) is relative to the track: the segment whose centre line is nearest.
  [[nodiscard]] TrackPosition locate(double x, double y) const {
    TrackPosition best;
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < segments_.size(); ++i) {
      const Segment& seg = segments_[i];
      double along = 0.0, lateral = 0.0;
      local(seg, x, y, along, lateral);
      const double over = along < 0.0 ? -along : (along > seg.length ? along - seg.length : 0.0);
      const double d = std::hypot(lateral, over);
      if (d < best_distance) {
        best_distance = d;
        const double clamped = std::clamp(along, 0.0, seg.length);
        best.segment = static_cast<int>(i);
        best.distance = wrap_distance(seg.start + clamped);
        best.to_middle = lateral;
        best.axis_heading = point_in(seg, clamped).heading;
        best.friction = seg.friction;
      }
    }
    return best;
  }

  /// Distance from (x, y) along the ray of direction `direction` (rad, world frame) to the first track
  /// edge, or `range` if no edge is nearer. Meant for points on the track (the SCR rangefinders).
  [[nodiscard]] double edge_distance(double x, double y, double direction, double range) const {
    const double dx = std::cos(direction), dy = std::sin(direction);
    double best = range;
    const double half = width_ / 2.0;
    for (const Segment& seg : segments_) {
      if (seg.kind == SegmentKind::straight) {
        const double tx = std::cos(seg.heading0), ty = std::sin(seg.heading0);
        for (const double side : {half, -half}) {
          const double ax = seg.x0 - ty * side, ay = seg.y0 + tx * side;  // edge start, offset to the left by side
          // Solve (x, y) + t d = a + u tangent, t > 0, u in [0, L].
          const double det = dx * (-ty) - dy * (-tx);
          if (std::abs(det) < 1e-12) continue;
          const double rx = ax - x, ry = ay - y;
          const double t = (rx * (-ty) - ry * (-tx)) / det;
          const double u = (dx * ry - dy * rx) / det;
          if (t > 1e-9 && t < best && u >= -1e-9 && u <= seg.length + 1e-9) best = t;
        }
      } else {
        const double sign = seg.kind == SegmentKind::left ? 1.0 : -1.0;
        const double cx = seg.x0 - std::sin(seg.heading0) * seg.radius * sign;
        const double cy = seg.y0 + std::cos(seg.heading0) * seg.radius * sign;
        const double start_angle = std::atan2(seg.y0 - cy, seg.x0 - cx);
        for (const double r : {seg.radius - half, seg.radius + half}) {
          // |p + t d − c|² = r²: t² + 2 b t + k = 0.
          const double px = x - cx, py = y - cy;
          const double b = px * dx + py * dy;
          const double k = px * px + py * py - r * r;
          const double disc = b * b - k;
          if (disc < 0.0) continue;
          const double root = std::sqrt(disc);
          for (const double t : {-b - root, -b + root}) {
            if (!(t > 1e-9 && t < best)) continue;
            const double hx = px + t * dx, hy = py + t * dy;
            const double phi = sign * (std::atan2(hy, hx) - start_angle);
            double wrapped = std::fmod(phi, 2.0 * std::numbers::pi);
            if (wrapped < -1e-9) wrapped += 2.0 * std::numbers::pi;
            if (wrapped <= seg.arc + 1e-9) best = t;
          }
        }
      }
    }
    return best;
  }

private:
  std::string name_ = "unnamed";
  double width_ = 0.0;
  double length_ = 0.0;
  std::vector<Segment> segments_;

  static CentrePoint point_in(const Segment& seg, double along) {
    if (seg.kind == SegmentKind::straight) {
      return {seg.x0 + std::cos(seg.heading0) * along, seg.y0 + std::sin(seg.heading0) * along, seg.heading0};
    }
    const double sign = seg.kind == SegmentKind::left ? 1.0 : -1.0;
    const double phi = along / seg.radius;
    const double cx = seg.x0 - std::sin(seg.heading0) * seg.radius * sign;
    const double cy = seg.y0 + std::cos(seg.heading0) * seg.radius * sign;
    const double heading = seg.heading0 + sign * phi;
    return {cx + std::sin(heading) * seg.radius * sign, cy - std::cos(heading) * seg.radius * sign,
            detail::wrap_angle(heading)};
  }

  // Coordinates of (x, y) in a segment's frame: distance along its centre line and lateral offset (+ left).
  static void local(const Segment& seg, double x, double y, double& along, double& lateral) {
    if (seg.kind == SegmentKind::straight) {
      const double tx = std::cos(seg.heading0), ty = std::sin(seg.heading0);
      const double rx = x - seg.x0, ry = y - seg.y0;
      along = rx * tx + ry * ty;
      lateral = tx * ry - ty * rx;
      return;
    }
    const double sign = seg.kind == SegmentKind::left ? 1.0 : -1.0;
    const double cx = seg.x0 - std::sin(seg.heading0) * seg.radius * sign;
    const double cy = seg.y0 + std::cos(seg.heading0) * seg.radius * sign;
    const double start_angle = std::atan2(seg.y0 - cy, seg.x0 - cx);
    const double phi = sign * detail::wrap_angle(std::atan2(y - cy, x - cx) - start_angle);
    // Angles of a long arc past π come out negative; keep the branch nearest the arc's span.
    double p = phi;
    if (p < -0.5 * (2.0 * std::numbers::pi - seg.arc)) p += 2.0 * std::numbers::pi;
    along = p * seg.radius;
    const double r = std::hypot(x - cx, y - cy);
    lateral = sign * (seg.radius - r);
  }

  void layout(const std::string& where) {
    double x = 0.0, y = 0.0, heading = 0.0, s = 0.0, turn = 0.0;
    for (Segment& seg : segments_) {
      seg.x0 = x;
      seg.y0 = y;
      seg.heading0 = heading;
      seg.start = s;
      const CentrePoint end = point_in(seg, seg.length);
      x = end.x;
      y = end.y;
      turn += seg.kind == SegmentKind::straight ? 0.0 : (seg.kind == SegmentKind::left ? seg.arc : -seg.arc);
      heading = detail::wrap_angle(seg.heading0 + (seg.kind == SegmentKind::straight ? 0.0 : seg.curvature() * seg.length));
      s += seg.length;
    }
    length_ = s;
    const double turn_degrees = turn * 180.0 / std::numbers::pi;
    if (std::abs(std::abs(turn_degrees) - 360.0) > 0.05) {
      fail(where, "does not close: the segments turn ", turn_degrees, " degrees in total, a circuit turns +-360");
    }
    const double gap = std::hypot(x, y);
    if (gap > closure_tolerance) {
      fail(where, "does not close: the last segment ends at (", x, ", ", y, "), ", gap,
           " m from the start line (tolerance ", closure_tolerance, " m)");
    }
    // No overlap: centre points further apart along the track than a width-wide arc must be more than a
    // width apart in the plane (else the asphalt of two parts would touch). The bounds of parse() keep n at most
    // max_length / 2 and every cell index (coordinates within max_length of the start, over >= min_width) small.
    const int n = std::max(8, static_cast<int>(length_ / 2.0));
    std::vector<CentrePoint> points;
    points.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) points.push_back(point_at(length_ * i / n));
    const double step = length_ / n;
    const double min_gap = width_ * 1.05;
    // Bucket the points on a grid of min_gap cells, so only neighbouring cells are compared.
    std::unordered_map<std::int64_t, std::vector<int>> cells;
    const auto cell_of = [&](double v) { return static_cast<std::int64_t>(std::floor(v / min_gap)); };
    const auto key = [](std::int64_t cx, std::int64_t cy) { return cx * 1'000'003 + cy; };
    for (int i = 0; i < n; ++i) cells[key(cell_of(points[i].x), cell_of(points[i].y))].push_back(i);
    for (int i = 0; i < n; ++i) {
      const std::int64_t cx = cell_of(points[i].x), cy = cell_of(points[i].y);
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const auto it = cells.find(key(cx + dx, cy + dy));
          if (it == cells.end()) continue;
          for (const int j : it->second) {
            if (j <= i) continue;
            const double along = std::min(j - i, n - (j - i)) * step;
            if (along < min_gap * std::numbers::pi) continue;  // neighbours along a tight arc may be close
            const double d = std::hypot(points[i].x - points[j].x, points[i].y - points[j].y);
            if (d < min_gap) {
              fail(where, "overlaps itself: the centre line at ", i * step, " m and at ", j * step, " m is ", d,
                   " m apart, less than 1.05 track widths (", min_gap, " m)");
            }
          }
        }
      }
    }
  }
};

}  // namespace mapg::torcs
