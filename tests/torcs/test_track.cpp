// Track geometry: the text format and its validation, lengths, closure, curvature, locating a point, and
// the rangefinder distances against hand-computed cases.
#include "torcs/torcs_env.hpp"
#include "torcs/track.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using mapg::torcs::SegmentKind;
using mapg::torcs::Track;
using Catch::Matchers::Contains;

namespace {
constexpr double pi = std::numbers::pi;
const char* const square = "track 1\nname square\nwidth 10\nstraight 100\nleft 20 90\nstraight 100\nleft 20 90\n"
                           "straight 100\nleft 20 90\nstraight 100\nleft 20 90\n";
}  // namespace

TEST_CASE("shipped tracks load, close and have the lengths docs/torcs.md states", "[torcs][track]") {
  const auto dir = mapg::torcs::shipped_track_dir();
  const Track oval = mapg::torcs::load_track("oval", dir);
  CHECK(oval.length() == Approx(800.0 + 200.0 * pi).epsilon(1e-12));  // 1428.3 m
  CHECK(oval.width() == 15.0);
  const Track ridge = mapg::torcs::load_track("ridge", dir);
  // 2 × (300 + 100 + 80 + 60·π/2 + 40·π/3 + 50·2π/3 + 120·π/6)
  CHECK(ridge.length() == Approx(2 * (480 + 30 * pi + 40 * pi / 3 + 100 * pi / 3 + 20 * pi)).epsilon(1e-12));
  const Track canyon = mapg::torcs::load_track("canyon", dir);
  CHECK(canyon.length() == Approx(2 * (410 + 15 * pi + 25 * 5 * pi / 6 + 35 * pi / 3 + 30 * pi + 80 * pi / 3)).epsilon(1e-12));
  for (const Track* t : {&oval, &ridge, &canyon}) {
    const auto end = t->point_at(t->length() - 1e-9);
    CHECK(std::hypot(end.x, end.y) < 1e-6);
  }
}

TEST_CASE("segments are laid end to end with the stated curvature", "[torcs][track]") {
  const Track t = Track::parse(square, "square");
  REQUIRE(t.segments().size() == 8);
  CHECK(t.length() == Approx(400 + 40 * pi));
  CHECK(t.segments()[0].curvature() == 0.0);
  CHECK(t.segments()[1].curvature() == Approx(1.0 / 20));
  CHECK(t.segments()[1].kind == SegmentKind::left);
  // The first corner starts at (100, 0) heading +x and ends at (120, 20) heading +y.
  CHECK(t.segments()[2].x0 == Approx(120.0));
  CHECK(t.segments()[2].y0 == Approx(20.0));
  CHECK(t.segments()[2].heading0 == Approx(pi / 2));
  // Halfway round the corner: centre (100, 20), radius 20, 45°.
  const auto mid = t.point_at(100 + 5 * pi);
  CHECK(mid.x == Approx(100 + 20 * std::sin(pi / 4)));
  CHECK(mid.y == Approx(20 - 20 * std::cos(pi / 4)));
  CHECK(mid.heading == Approx(pi / 4));
  const Track right = Track::parse("track 1\nwidth 10\nstraight 50\nright 30 180\nstraight 50\nright 30 180\n");
  CHECK(right.segments()[1].curvature() == Approx(-1.0 / 30));
  CHECK(right.point_at(50 + 30 * pi).y == Approx(-60.0));
}

TEST_CASE("locate finds the distance and the signed offset from the centre line", "[torcs][track]") {
  const Track t = Track::parse(square);
  auto p = t.locate(40.0, 3.0);
  CHECK(p.distance == Approx(40.0));
  CHECK(p.to_middle == Approx(3.0));
  CHECK(p.segment == 0);
  p = t.locate(40.0, -2.0);
  CHECK(p.to_middle == Approx(-2.0));
  // In the first corner, 4 m inside (towards the centre (100, 20)) at 30°.
  const double a = pi / 6;
  p = t.locate(100 + 16 * std::sin(a), 20 - 16 * std::cos(a));
  CHECK(p.segment == 1);
  CHECK(p.distance == Approx(100 + 20 * a));
  CHECK(p.to_middle == Approx(4.0));  // left of the axis in a left turn
  CHECK(p.axis_heading == Approx(a));
  // 1 m before the line, in the last corner: the distance wraps to the end of the lap.
  const auto before = t.point_at(t.length() - 1.0);
  p = t.locate(before.x, before.y);
  CHECK(p.distance == Approx(t.length() - 1.0));
  CHECK(p.to_middle == Approx(0.0).margin(1e-9));
}

TEST_CASE("rangefinders measure the distance to the edge as hand-computed", "[torcs][track]") {
  const Track t = Track::parse(square);
  // On the first straight at (50, 1): to the left edge (y = 5) 4 m, to the right edge (y = −5) 6 m.
  CHECK(t.edge_distance(50, 1, pi / 2, 200) == Approx(4.0));
  CHECK(t.edge_distance(50, 1, -pi / 2, 200) == Approx(6.0));
  // 30° to the left of the axis: the left edge is 4 / sin 30° = 8 m away.
  CHECK(t.edge_distance(50, 1, pi / 6, 200) == Approx(8.0));
  // Straight ahead: the outer edge of the first corner (centre (100, 20), radius 25) at y = 1:
  // x = 100 + sqrt(25² − 19²).
  CHECK(t.edge_distance(50, 1, 0.0, 200) == Approx(50 + std::sqrt(625.0 - 361.0)));
  // The range caps the reading.
  CHECK(t.edge_distance(50, 1, 0.0, 30.0) == 30.0);
  // Backwards along the straight: the outer edge of the last corner (centre (0, 20), radius 25).
  CHECK(t.edge_distance(50, 1, pi, 200) == Approx(50 + std::sqrt(625.0 - 361.0)));
}

TEST_CASE("track files with bad values or that do not close are rejected with the reason", "[torcs][track]") {
  CHECK_THROWS_WITH(Track::parse("width 10\n"), Contains("first line must be 'track 1'"));
  CHECK_THROWS_WITH(Track::parse("track 2\n"), Contains("unsupported track format version 2"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\n"), Contains("has no segments"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth -3\n"), Contains("width must be > 0"));
  CHECK_THROWS_WITH(Track::parse("track 1\nstraight 10\n"), Contains("'width' must come before"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 0\n"), Contains("line 3: straight length must be > 0"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nleft 4 90\n"), Contains("radius must exceed half the width"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nleft 40 400\n"), Contains("arc must be in (0, 360]"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight ten\n"), Contains("is not a number (got 'ten')"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nbend 4 9\n"), Contains("unknown key 'bend'"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 10 grip 2\n"), Contains("unknown segment option 'grip'"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 10 friction 0\n"), Contains("friction must be > 0"));
  // Turns 270° only.
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 100\nleft 20 90\nstraight 100\nleft 20 90\nleft 20 90\n"),
                    Contains("turn 270"));
  // Turns 360° but the last straight is 1 m short.
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 100\nleft 20 180\nstraight 99\nleft 20 180\n"),
                    Contains("does not close"));
  // Closes, but the two straights are 10.2 m apart on a 10 m wide track.
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 100\nleft 5.1 180\nstraight 100\nleft 5.1 180\n"),
                    Contains("overlaps itself"));
  CHECK_THROWS_WITH(Track::load("no/such/file.trk"), Contains("torcs.Track: cannot open 'no/such/file.trk'"));
  CHECK_THROWS_WITH(Track::load(mapg::torcs::shipped_track_dir().string()), Contains("it is a directory"));
  CHECK_THROWS_WITH(mapg::torcs::load_track("nosuch", mapg::torcs::shipped_track_dir()),
                    Contains("no shipped track named 'nosuch'"));
}

TEST_CASE("track files that would exhaust memory or time are refused with the value and the bound",
          "[torcs][track]") {
  // A circle of radius 1e8 m: its 6e8 m of centre line, sampled every 2 m, took 7.5 GB.
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nleft 1e8 360\n"),
                    Contains("line 3: radius must be at most 100000 m (got 100000000)"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nleft 20000 360\n"),
                    Contains("line 3: the track is 125663") && Contains("more than the longest allowed (100000 m)"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 10\nstraight 1e9\n"), Contains("at most 100000 m (got 1000000000)"));
  // A width of 1e-300 overflowed the overlap check's grid cells (float to int64: undefined) and compared every
  // pair of points; a wide one puts the whole track in a few cells.
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 1e-300\nstraight 100\nleft 20 180\nstraight 100\nleft 20 180\n"),
                    Contains("line 2: width must be in [1, 100] m (got 1e-300)"));
  CHECK_THROWS_WITH(Track::parse("track 1\nwidth 1e5\n"), Contains("width must be in [1, 100] m (got 100000)"));
  std::string many = "track 1\nwidth 10\n";
  for (int i = 0; i <= 10'000; ++i) many += "straight 1\n";
  CHECK_THROWS_WITH(Track::parse(many), Contains("line 10003: a track has at most 10000 segments"));
  // Within the bounds: the widest track, and the test strip of 81.6 km (tests/torcs/test_car.cpp).
  CHECK_NOTHROW(Track::parse("track 1\nwidth 100\nstraight 500\nleft 60 180\nstraight 500\nleft 60 180\n"));
  CHECK_NOTHROW(Track::parse("track 1\nwidth 20\nstraight 40000\nleft 500 180\nstraight 40000\nleft 500 180\n"));
}
