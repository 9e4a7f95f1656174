// The pictures: a PNG that decodes to the pixels it was given (stored deflate blocks, CRCs, Adler-32),
// and the track picture showing asphalt, grass and the driven line.
#include "torcs/picture.hpp"
#include "torcs/torcs_env.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

using namespace mapg::torcs;

namespace {
std::uint32_t be32(const std::string& s, std::size_t at) {
  return (std::uint32_t(std::uint8_t(s[at])) << 24) | (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
         (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

// Decodes our PNGs: one IDAT of stored blocks, RGB, filter 0. Independent of the encoder's helpers.
std::vector<std::uint8_t> decode(const std::string& png, int& width, int& height) {
  REQUIRE(png.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t at = 8;
  std::string idat;
  while (at + 8 <= png.size()) {
    const auto length = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    const std::string data = png.substr(at + 8, length);
    if (type == "IHDR") {
      width = static_cast<int>(be32(data, 0));
      height = static_cast<int>(be32(data, 4));
      CHECK(data[8] == 8);
      CHECK(data[9] == 2);
    }
    if (type == "IDAT") idat += data;
    at += 12 + length;
  }
  CHECK(at == png.size());
  CHECK(std::uint8_t(idat[0]) == 0x78);
  std::string raw;
  std::size_t p = 2;
  for (;;) {
    const bool last = idat[p] & 1;
    const std::size_t n = std::uint8_t(idat[p + 1]) | (std::size_t(std::uint8_t(idat[p + 2])) << 8);
    const std::size_t check = std::uint8_t(idat[p + 3]) | (std::size_t(std::uint8_t(idat[p + 4])) << 8);
    CHECK((n ^ check) == 0xFFFF);
    raw += idat.substr(p + 5, n);
    p += 5 + n;
    if (last) break;
  }
  std::uint32_t a = 1, b = 0;
  for (const char c : raw) {
    a = (a + std::uint8_t(c)) % 65521;
    b = (b + a) % 65521;
  }
  CHECK(be32(idat, p) == ((b << 16) | a));
  std::vector<std::uint8_t> rgb;
  const std::size_t row = static_cast<std::size_t>(width) * 3 + 1;
  REQUIRE(raw.size() == row * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    CHECK(raw[y * row] == 0);
    for (std::size_t k = 1; k < row; ++k) rgb.push_back(std::uint8_t(raw[y * row + k]));
  }
  return rgb;
}
}  // namespace

TEST_CASE("encode_png writes a valid PNG of the given pixels", "[torcs][picture]") {
  std::vector<std::uint8_t> pixels;
  for (int i = 0; i < 3 * 2 * 3; ++i) pixels.push_back(static_cast<std::uint8_t>(i * 13));
  const std::string png = encode_png(3, 2, pixels);
  // The IEND chunk's CRC is the well-known AE 42 60 82.
  CHECK(png.substr(png.size() - 12) == std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12));
  int w = 0, h = 0;
  CHECK(decode(png, w, h) == pixels);
  CHECK(w == 3);
  CHECK(h == 2);
  // More than one 65535-byte stored block.
  std::vector<std::uint8_t> big(300 * 100 * 3, 7);
  CHECK(decode(encode_png(300, 100, big), w, h) == big);
  CHECK_THROWS(encode_png(2, 2, pixels));
}

TEST_CASE("the track picture shows asphalt, grass and the driven line", "[torcs][picture]") {
  const Track oval = load_track("oval", shipped_track_dir());
  std::vector<LinePoint> line;
  for (int i = 0; i <= 100; ++i) line.push_back({4.0 * i, 0.0, 50.0 + i});  // along the first straight
  const Raster r = track_raster(oval, line, 400);
  const auto pixel = [&](double x, double y) {
    // The same mapping as track_raster: bounds of the track ± one width.
    double x0 = 1e300, y1 = -1e300, x1 = -1e300, y0 = 1e300;
    for (int i = 0; i < 1000; ++i) {
      const auto c = oval.point_at(oval.length() * i / 1000);
      x0 = std::min(x0, c.x - oval.width());
      x1 = std::max(x1, c.x + oval.width());
      y0 = std::min(y0, c.y - oval.width());
      y1 = std::max(y1, c.y + oval.width());
    }
    const double scale = 400 / std::max(x1 - x0, y1 - y0);
    const auto px = static_cast<std::size_t>((x - x0) * scale), py = static_cast<std::size_t>((y1 - y) * scale);
    const std::size_t k = (py * static_cast<std::size_t>(r.width) + px) * 3;
    return std::vector<int>{r.rgb[k], r.rgb[k + 1], r.rgb[k + 2]};
  };
  CHECK(pixel(200, 5) == std::vector<int>{119, 119, 119});   // asphalt beside the line
  CHECK(pixel(200, 100) == std::vector<int>{0x3b, 0x6e, 0x2e});  // grass inside the oval
  CHECK(pixel(0.5, 0) != pixel(399.5, 0));                   // slow and fast ends of the line differ
  CHECK(pixel(399.5, 0)[0] > 200);                           // fast is red
  CHECK(pixel(0.5, 0)[2] > 200);                             // slow is blue

  const std::string svg = track_svg(oval, line, "test");
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(svg.find("oval (1428 m)") != std::string::npos);
  std::size_t lines = 0;
  for (std::size_t at = svg.find("<line"); at != std::string::npos; at = svg.find("<line", at + 1)) ++lines;
  CHECK(lines == line.size());  // 100 pieces of the driven line and the start line
}
