#pragma once
// The initialisation schemes of the networks' dense layers: the DDPG paper's fan-in uniform and Glorot uniform.
// Mlp::initialize and Critic::initialize take one; `initialize_layer` applies it to one layer.

#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/dense.hpp"

#include <array>
#include <cmath>
#include <string_view>
#include <utility>

namespace mapg {

/// How a network's parameters start. The output layer's weights are U(±output_scale) under both.
enum class Initialization {
  fan_in,  ///< hidden W and b U(±1/√fan_in), the output layer's b U(±output_scale): DDPG paper §7 (the default)
  glorot,  ///< hidden W U(±√(6/(fan_in + fan_out))), every b 0: TensorFlow 1.x's defaults, as baselines' DDPG
};

/// The names of Initialization's values, as settings, flags and records spell them.
constexpr std::array<std::pair<Initialization, std::string_view>, 2> setting_choices(Initialization) {
  return {{{Initialization::fan_in, "fan_in"}, {Initialization::glorot, "glorot"}}};
}

[[nodiscard]] constexpr std::string_view to_string(Initialization scheme) noexcept {
  return scheme == Initialization::glorot ? "glorot" : "fan_in";
}

namespace detail {

/// Glorot and Bengio's (2010) uniform bound √(6/(fan_in + fan_out)).
[[nodiscard]] inline double glorot_scale(const DenseLayer& layer) {
  return std::sqrt(6.0 / static_cast<double>(layer.inputs + layer.outputs));
}

/// Initialises one layer under `scheme`; `output` says whether it is the network's output layer. Draws the
/// weights in storage order, then (fan_in only) the bias; a layer norm starts at gain 1, shift 0.
template <class S>
void initialize_layer(const DenseLayer& layer, S* params, bool output, double output_scale, Initialization scheme,
                      Rng& rng) {
  if (scheme == Initialization::fan_in) {
    dense_initialize(layer, params, output ? output_scale : fan_in_scale(layer), rng);
    return;
  }
  const double scale = output ? output_scale : glorot_scale(layer);
  auto w = layer.weights(params);
  for (Index i = 0; i < w.size(); ++i) w.data()[i] = static_cast<S>(uniform(rng, -scale, scale));
  layer.bias(params).setZero();
  reset_layer_norm(layer, params);
}

}  // namespace detail
}  // namespace mapg
