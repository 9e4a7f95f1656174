// libFuzzer target: SCR datagrams (examples/torcs/scr_protocol.hpp), from bytes, read both ways: as the server
// reads a client's datagram (an identification, else an action message) and as the client reads the server's (a
// sensor message). Each reading either succeeds or is refused with mapg::Error, and an action that is read lies
// in the ranges the server clamps it to. Any other exception, a crash or a sanitizer report is a defect.

#include "torcs/scr_protocol.hpp"

#include <mapg/core/error.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace {

bool in(double v, double low, double high) { return v >= low && v <= high; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  using namespace mapg::torcs;
  // The server: an identification (scr_server.hpp tries this first), else an action message.
  try {
    if (const auto angles = parse_scr_init(text)) {
      for (const double a : *angles) {
        if (!in(a, -180.0, 180.0)) std::abort();
      }
    }
    const ScrAction a = parse_scr_action(parse_scr_message(text));
    if (!in(a.accel, 0, 1) || !in(a.brake, 0, 1) || !in(a.clutch, 0, 1) || !in(a.steer, -1, 1) || a.gear < -1 ||
        a.gear > 6 || (a.focus != 360 && (a.focus < -90 || a.focus > 90)) || (a.meta != 0 && a.meta != 1)) {
      std::abort();
    }
  } catch (const mapg::Error&) {
    // refused: what the contract allows
  }
  // The client: the special strings, else a sensor message.
  try {
    const std::string_view m = scr_trim(text);
    if (m != scr_identified && m != scr_shutdown && m != scr_restart) (void)parse_scr_sensors(parse_scr_message(m));
  } catch (const mapg::Error&) {
  }
  return 0;
}
