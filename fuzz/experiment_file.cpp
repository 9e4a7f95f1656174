// libFuzzer target: experiment files (examples/experiment/experiment_file.hpp), from bytes. An input is read as the
// file it would be, in its own settings and in every size it offers, and its grid expanded into runs; it either
// loads or is refused with mapg::Error. Any other exception, a crash or a sanitizer report is a defect.

#include "experiment/experiment_file.hpp"

#include <mapg/core/error.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto full = mapg::experiment::parse_experiment_text(text, "fuzz.json");
    (void)mapg::experiment::expand(full);
    for (const auto& name : full.size_names) {
      (void)mapg::experiment::expand(mapg::experiment::parse_experiment_text(text, "fuzz.json", name));
    }
  } catch (const mapg::Error&) {
    // refused: what the contract allows
  }
  return 0;
}
