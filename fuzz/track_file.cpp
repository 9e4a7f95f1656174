// libFuzzer target: `.trk` track files (examples/torcs/track.hpp, Track::parse), from bytes. A track that parses
// is also asked what the simulator asks of it: centre points, where a point lies, and rangefinder distances. Any
// input either parses or is refused with mapg::Error; any other exception, a crash, a sanitizer report, a hang or
// huge memory is a defect.

#include "torcs/track.hpp"

#include <mapg/core/error.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto track = mapg::torcs::Track::parse(text, "fuzz.trk");
    for (int i = 0; i < 8; ++i) {
      const auto p = track.point_at(track.length() * i / 8.0);
      const auto at = track.locate(p.x, p.y);
      (void)track.edge_distance(p.x, p.y, at.axis_heading + 0.3 * i, 200.0);
    }
  } catch (const mapg::Error&) {
    // refused: what the contract allows
  }
  return 0;
}
