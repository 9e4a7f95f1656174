// The racing film (torcs/film.hpp): a frame centred on the car, its windscreen towards its heading, the line
// driven this episode behind it, the track map in a corner and the caption in the font of torcs/pixel_font.hpp.
#include "torcs/film.hpp"
#include "torcs/torcs_env.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

using namespace mapg::torcs;

namespace {

struct Pixel {
  int r, g, b;
  bool operator==(const Pixel&) const = default;
};

Pixel at(const std::vector<std::uint8_t>& rgb, int width, int x, int y) {
  const std::size_t k = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[k], rgb[k + 1], rgb[k + 2]};
}

constexpr Pixel car_red{220, 30, 30}, windscreen{40, 40, 60}, asphalt{119, 119, 119}, grass{0x3b, 0x6e, 0x2e};

// The mean position of the pixels of colour `c` in the rectangle [x0, x1) × [y0, y1); count 0 if none.
struct Blob {
  double x = 0, y = 0;
  int count = 0;
};
Blob find(const std::vector<std::uint8_t>& rgb, int width, Pixel c, int x0, int y0, int x1, int y1) {
  Blob b;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      if (at(rgb, width, x, y) == c) {
        b.x += x;
        b.y += y;
        ++b.count;
      }
    }
  }
  if (b.count > 0) b.x /= b.count, b.y /= b.count;
  return b;
}

CarState car_at(double x, double y, double yaw) {
  CarState s;
  s.x = x;
  s.y = y;
  s.yaw = yaw;
  return s;
}

}  // namespace

TEST_CASE("a film frame is centred on the car, windscreen forward, on the track", "[torcs][film]") {
  const Track oval = load_track("oval", shipped_track_dir());
  const CarParams car;
  RaceFilm film(oval, car, {.map_side = 0});
  REQUIRE(film.width() == 640);
  REQUIRE(film.height() == 480);

  // On the first straight, heading east (+x): 4 px/m, so the car is 4.52 × 4 by 1.94 × 4 pixels.
  const auto& east = film.draw(car_at(100.0, 0.0, 0.0), 100.0, "");
  REQUIRE(east.size() == 640u * 480u * 3u);
  const Blob body = find(east, 640, car_red, 280, 200, 360, 280);
  CHECK(body.count > 80);  // of its 18 × 8 pixels, less the windscreen
  CHECK(std::abs(body.x - 320) < 3);
  CHECK(std::abs(body.y - 240) < 3);
  const Blob screen = find(east, 640, windscreen, 280, 200, 360, 280);
  REQUIRE(screen.count > 0);
  CHECK(screen.x > 321);              // ahead of the middle: east is to the right
  CHECK(std::abs(screen.y - 240) < 2);
  CHECK(at(east, 640, 320, 240 - 16) == asphalt);  // 4 m to the car's left: still on the 15 m wide track
  CHECK(at(east, 640, 320, 240 - 100) == grass);   // 25 m away: grass

  // Heading north: the windscreen is above the middle (north up).
  const auto& north = film.draw(car_at(100.0, 0.0, std::numbers::pi / 2), 100.0, "");
  const Blob up = find(north, 640, windscreen, 280, 200, 360, 280);
  REQUIRE(up.count > 0);
  CHECK(up.y < 239);
  CHECK(std::abs(up.x - 320) < 2);
}

TEST_CASE("a film draws the line driven this episode, and forgets it at a new episode", "[torcs][film]") {
  const Track oval = load_track("oval", shipped_track_dir());
  RaceFilm film(oval, CarParams{}, {.map_side = 0});
  for (int i = 0; i <= 20; ++i) (void)film.draw(car_at(60.0 + 2.0 * i, 0.0, 0.0), 240.0, "");
  // 40 m driven east: the line lies behind the car (to its left in the picture), red at 240 km/h.
  const auto& frame = film.draw(car_at(101.0, 0.0, 0.0), 240.0, "");
  const Pixel behind = at(frame, 640, 320 - 4 * 20, 240);
  CHECK(behind.r > 200);
  CHECK(behind.b < 60);
  CHECK(behind != asphalt);
  film.new_episode();
  const auto& fresh = film.draw(car_at(101.0, 0.0, 0.0), 240.0, "");
  CHECK(at(fresh, 640, 320 - 4 * 20, 240) == asphalt);
}

TEST_CASE("a film shows the whole track in a corner and the caption in the top left", "[torcs][film]") {
  const Track oval = load_track("oval", shipped_track_dir());
  RaceFilm film(oval, CarParams{});
  const auto& frame = film.draw(car_at(100.0, 0.0, 0.0), 100.0, "STEP 12\nLAP 1");
  // The map: 160 px on its longer side, in the bottom right corner, framed in white, the car a red dot on it.
  const Blob dot = find(frame, 640, car_red, 400, 300, 640, 480);
  CHECK(dot.count > 20);
  const Blob map_asphalt = find(frame, 640, asphalt, 400, 300, 640, 480);
  CHECK(map_asphalt.count > 100);
  // The caption: pure white letters on a darkened box; without one, nothing is pure white there.
  const Blob letters = find(frame, 640, {255, 255, 255}, 0, 0, 200, 40);
  CHECK(letters.count > 50);
  CHECK(letters.y < 30);
  const auto& plain = film.draw(car_at(100.0, 0.0, 0.0), 100.0, "");
  CHECK(find(plain, 640, {255, 255, 255}, 0, 0, 200, 40).count == 0);
}

TEST_CASE("draw_text lights the glyph's pixels, capitals for small letters, '?' for a missing glyph", "[torcs][film]") {
  Raster r;
  r.width = 40;
  r.height = 10;
  r.rgb.assign(40 * 10 * 3, 0);
  draw_text(r, 0, 0, "1", 1, {255, 255, 255});
  // '1': "..#.." ".##.." "..#.." "..#.." "..#.." "..#.." ".###."
  CHECK(at(r.rgb, 40, 2, 0) == Pixel{255, 255, 255});
  CHECK(at(r.rgb, 40, 0, 0) == Pixel{0, 0, 0});
  CHECK(at(r.rgb, 40, 1, 6) == Pixel{255, 255, 255});
  CHECK(at(r.rgb, 40, 0, 6) == Pixel{0, 0, 0});
  Raster small = r, capital = r, missing = r, question = r;
  small.rgb.assign(small.rgb.size(), 0);
  capital.rgb = small.rgb;
  missing.rgb = small.rgb;
  question.rgb = small.rgb;
  draw_text(small, 0, 0, "km/h", 1, {1, 2, 3});
  draw_text(capital, 0, 0, "KM/H", 1, {1, 2, 3});
  CHECK(small.rgb == capital.rgb);
  draw_text(missing, 0, 0, "~", 1, {1, 2, 3});
  draw_text(question, 0, 0, "?", 1, {1, 2, 3});
  CHECK(missing.rgb == question.rgb);
  draw_text(r, 38, 8, "WWW", 2, {9, 9, 9});  // off the edge: cut off, no write outside
  CHECK(r.rgb.size() == 40u * 10u * 3u);
}

TEST_CASE("a film refuses a frame too small, a scale out of bounds and a state not finite", "[torcs][film]") {
  const Track oval = load_track("oval", shipped_track_dir());
  CHECK_THROWS_WITH(RaceFilm(oval, CarParams{}, {.width = 8}), Catch::Contains("width") && Catch::Contains("8"));
  CHECK_THROWS_WITH(RaceFilm(oval, CarParams{}, {.height = 4}), Catch::Contains("height") && Catch::Contains("4"));
  CHECK_THROWS_WITH(RaceFilm(oval, CarParams{}, {.pixels_per_metre = 0.0}), Catch::Contains("pixels_per_metre"));
  CHECK_THROWS_WITH(RaceFilm(oval, CarParams{}, {.trail_top_speed = -1.0}), Catch::Contains("trail_top_speed"));
  RaceFilm film(oval, CarParams{});
  const std::vector<std::uint8_t> before = film.draw(car_at(100.0, 0.0, 0.0), 100.0, "");
  CHECK_THROWS_WITH(film.draw(car_at(std::nan(""), 0.0, 0.0), 100.0, ""), Catch::Contains("finite"));
  const double infinity = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(film.draw(car_at(100.0, 0.0, 0.0), infinity, ""), Catch::Contains("finite"));
  CHECK(film.draw(car_at(100.0, 0.0, 0.0), 100.0, "") == before);  // the refused frames left no line behind
}

TEST_CASE("track_raster says where its pixels lie", "[torcs][picture]") {
  const Track oval = load_track("oval", shipped_track_dir());
  const Raster r = track_raster(oval, {}, 400);
  CHECK(std::max(r.width, r.height) == 400);
  // The first straight's middle, (200, 0), is asphalt in the pixel the georeference names.
  const int x = static_cast<int>((200.0 - r.left) * r.scale), y = static_cast<int>((r.top - 0.0) * r.scale);
  CHECK(at(r.rgb, r.width, x, y) == asphalt);
  const Raster fine = track_raster_at(oval, 2.0);
  CHECK(fine.scale == 2.0);
  CHECK(fine.left == r.left);
  CHECK(fine.top == r.top);
  CHECK_THROWS_WITH(track_raster_at(oval, 0.0), Catch::Contains("scale"));
}
