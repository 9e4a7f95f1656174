#pragma once
// Top-down pictures of a track with the line a car drove, coloured by speed: SVG written as text, PNG
// rasterised here and encoded with uncompressed ("stored") deflate blocks, so neither needs a library.

#include "mapg/core/error.hpp"
#include "mapg/train/atomic_file.hpp"
#include "torcs/track.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace mapg::torcs {

/// One sample of a driven line: position (m) and speed (km/h).
struct LinePoint {
  double x = 0.0, y = 0.0, speed = 0.0;
};

namespace detail {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// Blue (slow) → cyan → green → yellow → red (fast), for t in [0, 1].
inline Rgb speed_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  constexpr std::array<std::array<double, 3>, 5> stops{{{0, 0, 255}, {0, 200, 255}, {0, 200, 0}, {240, 220, 0}, {230, 0, 0}}};
  const double f = t * 4.0;
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(f), 3);
  const double u = f - static_cast<double>(i);
  const auto mix = [&](int c) {
    return static_cast<std::uint8_t>(std::lround(stops[i][static_cast<std::size_t>(c)] * (1 - u) +
                                                 stops[i + 1][static_cast<std::size_t>(c)] * u));
  };
  return {mix(0), mix(1), mix(2)};
}

struct Bounds {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  void add(double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
};

inline std::vector<CentrePoint> centre_samples(const Track& track, double spacing) {
  const int n = std::max(16, static_cast<int>(track.length() / spacing));
  std::vector<CentrePoint> out;
  out.reserve(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) out.push_back(track.point_at(track.length() * i / n));
  return out;
}

inline Bounds picture_bounds(const Track& track, const std::vector<LinePoint>& line) {
  Bounds b;
  for (const auto& c : centre_samples(track, 2.0)) {
    b.add(c.x - track.width(), c.y - track.width());
    b.add(c.x + track.width(), c.y + track.width());
  }
  for (const auto& p : line) b.add(p.x, p.y);
  return b;
}

inline std::pair<double, double> speed_range(const std::vector<LinePoint>& line) {
  double lo = 1e300, hi = -1e300;
  for (const auto& p : line) {
    lo = std::min(lo, p.speed);
    hi = std::max(hi, p.speed);
  }
  if (line.empty()) return {0.0, 1.0};
  if (hi - lo < 1e-9) hi = lo + 1.0;
  return {lo, hi};
}

inline std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0xFFFFFFFFu) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return crc;
}

inline void put32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xFFu));
}

inline void png_chunk(std::string& out, const char* type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  put32(out, crc32(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()) ^ 0xFFFFFFFFu);
}

}  // namespace detail

/// An RGB image encoded as PNG (8-bit truecolour, zlib stream of stored blocks: valid, uncompressed).
inline std::string encode_png(int width, int height, const std::vector<std::uint8_t>& rgb) {
  require(width > 0 && height > 0, "torcs.encode_png", "needs a positive size; width", width);
  if (rgb.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
    fail("torcs.encode_png", "pixel buffer has ", rgb.size(), " bytes, expected ", width * height * 3);
  }
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  detail::put32(header, static_cast<std::uint32_t>(width));
  detail::put32(header, static_cast<std::uint32_t>(height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no filter, no interlace
  detail::png_chunk(out, "IHDR", header);

  std::string raw;  // each row: filter byte 0, then the pixels
  raw.reserve(static_cast<std::size_t>(height) * (static_cast<std::size_t>(width) * 3 + 1));
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(rgb.data()) + static_cast<std::size_t>(y) * width * 3,
               static_cast<std::size_t>(width) * 3);
  }
  std::string z("\x78\x01", 2);
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? '\x01' : '\x00');
    z.push_back(static_cast<char>(n & 0xFF));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xFF));
    z.push_back(static_cast<char>((~n >> 8) & 0xFF));
    z.append(raw, pos, n);
    pos += n;
  } while (pos < raw.size());
  std::uint32_t a = 1, b = 0;  // Adler-32 of the uncompressed data
  for (const char c : raw) {
    a = (a + static_cast<std::uint8_t>(c)) % 65521u;
    b = (b + a) % 65521u;
  }
  detail::put32(z, (b << 16) | a);
  detail::png_chunk(out, "IDAT", z);
  detail::png_chunk(out, "IEND", "");
  return out;
}

/// The SVG text of `track` seen from above (north up), with `line` drawn over it coloured by speed.
inline std::string track_svg(const Track& track, const std::vector<LinePoint>& line, const std::string& title = "") {
  const auto b = detail::picture_bounds(track, line);
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  char buf[256];
  std::string svg;
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %.1f %.1f\" width=\"%d\" height=\"%d\">\n", w,
                h + 30, static_cast<int>(std::min(1200.0, w * 1200.0 / std::max(w, h))),
                static_cast<int>(std::min(1200.0, w * 1200.0 / std::max(w, h)) * (h + 30) / w));
  svg += buf;
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#3b6e2e\"/>\n";
  const auto px = [&](double x) { return x - b.x0; };
  const auto py = [&](double y) { return b.y1 - y; };
  std::string centre;
  for (const auto& c : detail::centre_samples(track, 2.0)) {
    std::snprintf(buf, sizeof buf, "%.2f,%.2f ", px(c.x), py(c.y));
    centre += buf;
  }
  svg += "<polyline points=\"" + centre + "\" fill=\"none\" stroke=\"#f0f0f0\" stroke-width=\"" +
         std::to_string(track.width() + 1.0) + "\" stroke-linejoin=\"round\"/>\n";
  svg += "<polyline points=\"" + centre + "\" fill=\"none\" stroke=\"#777777\" stroke-width=\"" +
         std::to_string(track.width()) + "\" stroke-linejoin=\"round\"/>\n";
  const CentrePoint start = track.point_at(0.0);
  const double hw = track.width() / 2.0;
  std::snprintf(buf, sizeof buf,
                "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"white\" stroke-width=\"2\"/>\n",
                px(start.x - std::sin(start.heading) * hw), py(start.y + std::cos(start.heading) * hw),
                px(start.x + std::sin(start.heading) * hw), py(start.y - std::cos(start.heading) * hw));
  svg += buf;
  const auto [lo, hi] = detail::speed_range(line);
  for (std::size_t i = 1; i < line.size(); ++i) {
    const auto c = detail::speed_colour((line[i].speed - lo) / (hi - lo));
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"rgb(%d,%d,%d)\" stroke-width=\"1.5\"/>\n",
                  px(line[i - 1].x), py(line[i - 1].y), px(line[i].x), py(line[i].y), c.r, c.g, c.b);
    svg += buf;
  }
  std::snprintf(buf, sizeof buf,
                "<text x=\"4\" y=\"%.1f\" font-family=\"sans-serif\" font-size=\"14\" fill=\"white\">%s %s (%.0f m): "
                "speed %.0f (blue) to %.0f km/h (red)</text>\n",
                h + 22, title.c_str(), track.name().c_str(), track.length(), lo, hi);
  svg += buf;
  svg += "</svg>\n";
  return svg;
}

/// An RGB picture of a part of the plane seen from above, north up: pixel (column, row)'s centre is the point
/// (left + (column + 0.5) / scale, top − (row + 0.5) / scale), scale in pixels per metre.
struct Raster {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  double left = 0.0, top = 0.0, scale = 1.0;
};

namespace detail {

inline constexpr Rgb grass{0x3b, 0x6e, 0x2e}, kerb{240, 240, 240}, asphalt{119, 119, 119};

// The track and `line` drawn at `scale` pixels per metre over the bounds `b`.
inline Raster draw_track(const Track& track, const std::vector<LinePoint>& line, const Bounds& b, double scale) {
  Raster r;
  r.width = std::max(1, static_cast<int>((b.x1 - b.x0) * scale));
  r.height = std::max(1, static_cast<int>((b.y1 - b.y0) * scale));
  r.left = b.x0;
  r.top = b.y1;
  r.scale = scale;
  r.rgb.resize(static_cast<std::size_t>(r.width) * r.height * 3);
  for (std::size_t i = 0; i < r.rgb.size(); i += 3) {
    r.rgb[i] = grass.r;
    r.rgb[i + 1] = grass.g;
    r.rgb[i + 2] = grass.b;
  }
  const auto disc = [&](double x, double y, double radius, Rgb c) {
    const double cx = (x - b.x0) * scale, cy = (b.y1 - y) * scale;
    const int x0 = std::max(0, static_cast<int>(cx - radius)), x1 = std::min(r.width - 1, static_cast<int>(cx + radius) + 1);
    const int y0 = std::max(0, static_cast<int>(cy - radius)), y1 = std::min(r.height - 1, static_cast<int>(cy + radius) + 1);
    for (int yy = y0; yy <= y1; ++yy) {
      for (int xx = x0; xx <= x1; ++xx) {
        const double dx = xx + 0.5 - cx, dy = yy + 0.5 - cy;
        if (dx * dx + dy * dy > radius * radius) continue;
        const std::size_t k = (static_cast<std::size_t>(yy) * r.width + xx) * 3;
        r.rgb[k] = c.r;
        r.rgb[k + 1] = c.g;
        r.rgb[k + 2] = c.b;
      }
    }
  };
  const double spacing = std::max(0.25, 0.5 / scale);
  const auto samples = centre_samples(track, spacing);
  for (const auto& c : samples) disc(c.x, c.y, (track.width() / 2.0 + 0.5) * scale, kerb);
  for (const auto& c : samples) disc(c.x, c.y, track.width() / 2.0 * scale, asphalt);
  const auto [lo, hi] = speed_range(line);
  const double line_radius = std::max(1.0, 0.8 * scale);
  for (std::size_t i = 1; i < line.size(); ++i) {
    const auto c = speed_colour((line[i].speed - lo) / (hi - lo));
    const double d = std::hypot(line[i].x - line[i - 1].x, line[i].y - line[i - 1].y) * scale;
    const int n = std::max(1, static_cast<int>(d / 0.5));
    for (int k = 0; k <= n; ++k) {
      const double u = static_cast<double>(k) / n;
      disc(line[i - 1].x + (line[i].x - line[i - 1].x) * u, line[i - 1].y + (line[i].y - line[i - 1].y) * u,
           line_radius, c);
    }
  }
  return r;
}

}  // namespace detail

/// The picture of `track_svg` as a raster, `max_side` pixels on its longer side.
inline Raster track_raster(const Track& track, const std::vector<LinePoint>& line, int max_side = 1000) {
  require(max_side >= 16, "torcs.track_raster", "max_side must be >= 16", max_side);
  const auto b = detail::picture_bounds(track, line);
  return detail::draw_track(track, line, b, max_side / std::max(b.x1 - b.x0, b.y1 - b.y0));
}

/// The track alone at `scale` pixels per metre (the film's map: torcs/film.hpp).
inline Raster track_raster_at(const Track& track, double scale) {
  require(scale > 0.0 && std::isfinite(scale), "torcs.track_raster_at", "needs a positive scale (pixels per metre)",
          scale);
  return detail::draw_track(track, {}, detail::picture_bounds(track, {}), scale);
}

/// Writes `<stem>.svg` and `<stem>.png` (atomically) for `track` and the driven `line`.
inline void write_track_pictures(const std::filesystem::path& stem, const Track& track,
                                 const std::vector<LinePoint>& line, const std::string& title = "") {
  auto svg = stem;
  svg += ".svg";
  write_file_atomically(svg, track_svg(track, line, title), "torcs.write_track_pictures");
  const Raster r = track_raster(track, line);
  auto png = stem;
  png += ".png";
  write_file_atomically(png, encode_png(r.width, r.height, r.rgb), "torcs.write_track_pictures");
}

}  // namespace mapg::torcs
