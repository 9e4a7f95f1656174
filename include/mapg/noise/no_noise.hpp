#pragma once
// The absence of exploration noise, for agents that explore through their M heads alone (thesis §5.6)
// and for evaluation.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <string_view>

namespace mapg {

/// A Noise that is always zero and draws nothing from the engine.
/// Use it as the agent's noise type, e.g. `Mapg<Env, 10, NoNoise>`; `reset`/`sample` as for any Noise.
class NoNoise {
public:
  static constexpr std::string_view checkpoint_kind = "none";  ///< recorded and checked in checkpoints

  /// Sets the action size of the zero vector.
  void reset(Index size) {
    require(size > 0, "NoNoise::reset", "size must be > 0", size);
    zero_.setZero(size);
  }

  /// The zero vector of size from the last reset.
  const Vector<double>& sample(Rng& /*rng*/) {
    if (zero_.size() == 0) fail("NoNoise::sample", "called before reset(size)");
    return zero_;
  }

private:
  Vector<double> zero_;
};

static_assert(Noise<NoNoise>, "NoNoise must model mapg::Noise");

}  // namespace mapg
