#pragma once
// The racing simulator filmed from above, one picture per step (drive --video, rollout --run on a racing run,
// train --video-every): a view north up, centred on the car, over the track picture of torcs/picture.hpp drawn
// once at the view's scale; the line the car drove this episode, coloured by speed; the car as a rectangle of its
// own length and width, windscreen forward; the whole track in a corner with the car on it; and a caption.

#include "mapg/core/error.hpp"
#include "torcs/car.hpp"
#include "torcs/picture.hpp"
#include "torcs/pixel_font.hpp"
#include "torcs/simulation.hpp"
#include "torcs/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::torcs {

struct FilmOptions {
  int width = 640;
  int height = 480;
  double pixels_per_metre = 4.0;     ///< the view's scale: 160 m across at the defaults
  int map_side = 160;                ///< the corner map's longer side, in pixels (0: no map)
  double trail_top_speed = 250.0;    ///< km/h drawn red on the driven line (0 km/h blue), the same in every frame
};

/// The caption's line of the car's state: its speed, the distance raced and the lap it is on.
inline std::string car_caption(const Simulation& sim) {
  char line[96];
  std::snprintf(line, sizeof line, "%.0f km/h  %.0f m raced  lap %d", sim.speed() * 3.6, sim.distance_raced(),
                sim.laps() + 1);
  return line;
}

/// Draws frames of one car on one track; `draw` returns width · height · 3 bytes, RGB, top row first.
class RaceFilm {
public:
  RaceFilm(const Track& track, const CarParams& car, FilmOptions options = {})
      : options_(checked(options)),
        car_length_(car.length),
        car_width_(car.width),
        ground_(track_raster_at(track, ground_scale(track, options.pixels_per_metre))) {
    if (options_.map_side > 0) map_ = track_raster(track, {}, std::max(16, options_.map_side));
    frame_.width = options_.width;
    frame_.height = options_.height;
    frame_.scale = options_.pixels_per_metre;
    frame_.rgb.resize(static_cast<std::size_t>(frame_.width) * frame_.height * 3);
  }

  [[nodiscard]] int width() const noexcept { return frame_.width; }
  [[nodiscard]] int height() const noexcept { return frame_.height; }

  /// Forgets the line driven so far: the next frame starts an episode.
  void new_episode() { trail_.clear(); }

  /// The frame of the car in `state` at `speed_kmh`, with `caption` (lines split at '\n') in the top left corner.
  /// mapg::Error, drawing nothing, for a position, yaw or speed that is not finite.
  const std::vector<std::uint8_t>& draw(const CarState& state, double speed_kmh, std::string_view caption) {
    for (const double value : {state.x, state.y, state.yaw, speed_kmh}) {
      require(std::isfinite(value), "torcs.RaceFilm.draw", "needs a finite position, yaw and speed", value);
    }
    trail_.push_back({state.x, state.y, speed_kmh});
    frame_.left = state.x - frame_.width / (2.0 * frame_.scale);
    frame_.top = state.y + frame_.height / (2.0 * frame_.scale);
    draw_ground();
    draw_trail();
    draw_car(state);
    draw_map(state);
    draw_caption(caption);
    return frame_.rgb;
  }

private:
  static FilmOptions checked(const FilmOptions& o) {
    require(o.width >= 16, "torcs.RaceFilm", "needs a frame of at least 16 × 16 pixels; width", o.width);
    require(o.height >= 16, "torcs.RaceFilm", "needs a frame of at least 16 × 16 pixels; height", o.height);
    require(o.pixels_per_metre > 0.0 && o.pixels_per_metre <= 64.0, "torcs.RaceFilm",
            "pixels_per_metre must be in (0, 64]", o.pixels_per_metre);
    require(o.trail_top_speed > 0.0, "torcs.RaceFilm", "trail_top_speed must be positive", o.trail_top_speed);
    return o;
  }

  void put(int x, int y, detail::Rgb c) {
    if (x < 0 || y < 0 || x >= frame_.width || y >= frame_.height) return;
    const std::size_t k = (static_cast<std::size_t>(y) * frame_.width + x) * 3;
    frame_.rgb[k] = c.r;
    frame_.rgb[k + 1] = c.g;
    frame_.rgb[k + 2] = c.b;
  }

  // The frame's pixel of world point (x, y), as a real position.
  [[nodiscard]] double column_of(double x) const { return (x - frame_.left) * frame_.scale; }
  [[nodiscard]] double row_of(double y) const { return (frame_.top - y) * frame_.scale; }

  // The track picture under the view, grass beyond it: each pixel takes the ground's pixel under its centre (at
  // the view's scale, a shifted copy).
  void draw_ground() {
    columns_.resize(static_cast<std::size_t>(frame_.width));
    for (int x = 0; x < frame_.width; ++x) {
      const double east = frame_.left + (x + 0.5) / frame_.scale;
      columns_[static_cast<std::size_t>(x)] = static_cast<int>(std::floor((east - ground_.left) * ground_.scale));
    }
    for (int y = 0; y < frame_.height; ++y) {
      const double north = frame_.top - (y + 0.5) / frame_.scale;
      const int gy = static_cast<int>(std::floor((ground_.top - north) * ground_.scale));
      for (int x = 0; x < frame_.width; ++x) {
        const int gx = columns_[static_cast<std::size_t>(x)];
        detail::Rgb c = detail::grass;
        if (gx >= 0 && gy >= 0 && gx < ground_.width && gy < ground_.height) {
          const std::size_t k = (static_cast<std::size_t>(gy) * ground_.width + gx) * 3;
          c = {ground_.rgb[k], ground_.rgb[k + 1], ground_.rgb[k + 2]};
        }
        put(x, y, c);
      }
    }
  }

  // The view's scale, or less for a track so large that the ground would pass 16 million pixels.
  static double ground_scale(const Track& track, double pixels_per_metre) {
    const auto b = detail::picture_bounds(track, {});
    const double area = (b.x1 - b.x0) * (b.y1 - b.y0);
    return std::min(pixels_per_metre, std::sqrt(16e6 / std::max(area, 1.0)));
  }

  void disc(double cx, double cy, double radius, detail::Rgb c) {
    for (int y = static_cast<int>(cy - radius); y <= static_cast<int>(cy + radius) + 1; ++y) {
      for (int x = static_cast<int>(cx - radius); x <= static_cast<int>(cx + radius) + 1; ++x) {
        const double u = x + 0.5 - cx, v = y + 0.5 - cy;
        if (u * u + v * v <= radius * radius) put(x, y, c);
      }
    }
  }

  void draw_trail() {
    const double radius = std::max(1.0, 0.4 * frame_.scale);
    const double reach = std::hypot(frame_.width, frame_.height) / frame_.scale;  // metres: farther is off the view
    const LinePoint& car = trail_.back();
    for (std::size_t i = 1; i < trail_.size(); ++i) {
      const LinePoint& a = trail_[i - 1];
      const LinePoint& b = trail_[i];
      if (std::hypot(b.x - car.x, b.y - car.y) > reach) continue;
      const auto c = detail::speed_colour(b.speed / options_.trail_top_speed);
      const int n = std::max(1, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) * frame_.scale / radius));
      for (int k = 0; k <= n; ++k) {
        const double u = static_cast<double>(k) / n;
        disc(column_of(a.x + (b.x - a.x) * u), row_of(a.y + (b.y - a.y) * u), radius, c);
      }
    }
  }

  // A rectangle of the car's length and width along its yaw: red, with a dark windscreen ahead of the middle.
  void draw_car(const CarState& s) {
    const double cos_yaw = std::cos(s.yaw), sin_yaw = std::sin(s.yaw);
    const double half_length = car_length_ / 2.0, half_width = car_width_ / 2.0;
    const double reach = std::hypot(half_length, half_width) * frame_.scale + 1.0;
    const double cx = column_of(s.x), cy = row_of(s.y);
    for (int y = static_cast<int>(cy - reach); y <= static_cast<int>(cy + reach); ++y) {
      for (int x = static_cast<int>(cx - reach); x <= static_cast<int>(cx + reach); ++x) {
        const double east = (x + 0.5 - cx) / frame_.scale, north = (cy - y - 0.5) / frame_.scale;
        const double forward = east * cos_yaw + north * sin_yaw;
        const double left = -east * sin_yaw + north * cos_yaw;
        if (std::abs(forward) > half_length || std::abs(left) > half_width) continue;
        const bool windscreen = forward > 0.05 * car_length_ && forward < 0.25 * car_length_ &&
                                std::abs(left) < 0.8 * half_width;
        put(x, y, windscreen ? detail::Rgb{40, 40, 60} : detail::Rgb{220, 30, 30});
      }
    }
  }

  // The whole track in the bottom right corner, framed in white, with the car as a red dot.
  void draw_map(const CarState& s) {
    if (map_.width == 0 || map_.width + 12 > frame_.width || map_.height + 12 > frame_.height) return;
    const int x0 = frame_.width - map_.width - 8, y0 = frame_.height - map_.height - 8;
    for (int y = -1; y <= map_.height; ++y) {
      for (int x = -1; x <= map_.width; ++x) {
        const bool border = x < 0 || y < 0 || x == map_.width || y == map_.height;
        const std::size_t k = border ? 0 : (static_cast<std::size_t>(y) * map_.width + x) * 3;
        put(x0 + x, y0 + y, border ? detail::kerb : detail::Rgb{map_.rgb[k], map_.rgb[k + 1], map_.rgb[k + 2]});
      }
    }
    const double mx = x0 + (s.x - map_.left) * map_.scale, my = y0 + (map_.top - s.y) * map_.scale;
    disc(mx, my, 3.5, {220, 30, 30});
  }

  // The caption in white on a darkened box, at twice the font's size.
  void draw_caption(std::string_view caption) {
    if (caption.empty()) return;
    constexpr int size = 2;
    int lines = 1, longest = 0, run = 0;
    for (const char c : caption) {
      if (c == '\n') {
        ++lines;
        run = 0;
      } else {
        longest = std::max(longest, ++run);
      }
    }
    const int box_width = std::min(frame_.width, longest * text_advance(size) + 12);
    const int box_height = std::min(frame_.height, lines * text_line_height(size) + 10);
    for (int y = 0; y < box_height; ++y) {
      for (int x = 0; x < box_width; ++x) {
        const std::size_t k = (static_cast<std::size_t>(y) * frame_.width + x) * 3;
        for (int i = 0; i < 3; ++i) frame_.rgb[k + i] = static_cast<std::uint8_t>(frame_.rgb[k + i] * 2 / 5);
      }
    }
    draw_text(frame_, 6, 6, caption, size, {255, 255, 255});
  }

  FilmOptions options_;
  double car_length_;
  double car_width_;
  Raster ground_;  ///< the track at the view's scale (or less, for a very large track)
  Raster map_;     ///< the whole track, small
  Raster frame_;
  std::vector<LinePoint> trail_;
  std::vector<int> columns_;  ///< the ground's column under each of the frame's
};

}  // namespace mapg::torcs
