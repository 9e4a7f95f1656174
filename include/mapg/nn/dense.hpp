#pragma once
// A fully connected layer `y = f(W x + b)` (or `y = f(LN(W x + b))`) over a batch, as a view into a network's flat
// parameter buffer. Layers own no memory: the network that holds them hands in the base pointers of its parameters
// and gradients.

#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/gemm.hpp"
#include "mapg/nn/layer_norm.hpp"

#include <cmath>

namespace mapg {

/// Shape and place of one dense layer inside a flat buffer: W (`outputs x inputs`, column-major), then b, then,
/// with `layer_norm`, the layer norm's gain and shift (`outputs` each). Used by Mlp and Critic; the free
/// functions below do its forward pass and its initialisation.
struct DenseLayer {
  Index inputs = 0;
  Index outputs = 0;
  Index offset = 0;  ///< index of W's first element in the buffer; b follows W
  Activation activation = Activation::linear;
  bool layer_norm = false;  ///< y = f(gain ⊙ ẑ + shift) with ẑ the normalised W x + b (nn/layer_norm.hpp)

  [[nodiscard]] constexpr Index parameter_count() const noexcept {
    return outputs * inputs + outputs + (layer_norm ? 2 * outputs : 0);
  }

  template <class S>
  [[nodiscard]] MatrixMap<S> weights(S* buffer) const { return {buffer + offset, outputs, inputs}; }
  template <class S>
  [[nodiscard]] ConstMatrixMap<S> weights(const S* buffer) const { return {buffer + offset, outputs, inputs}; }
  template <class S>
  [[nodiscard]] VectorMap<S> bias(S* buffer) const { return {buffer + bias_offset(), outputs}; }
  template <class S>
  [[nodiscard]] ConstVectorMap<S> bias(const S* buffer) const { return {buffer + bias_offset(), outputs}; }
  /// The layer norm's gain and shift (only when `layer_norm`).
  template <class S>
  [[nodiscard]] VectorMap<S> gain(S* buffer) const { return {buffer + bias_offset() + outputs, outputs}; }
  template <class S>
  [[nodiscard]] ConstVectorMap<S> gain(const S* buffer) const { return {buffer + bias_offset() + outputs, outputs}; }
  template <class S>
  [[nodiscard]] VectorMap<S> shift(S* buffer) const { return {buffer + bias_offset() + 2 * outputs, outputs}; }
  template <class S>
  [[nodiscard]] ConstVectorMap<S> shift(const S* buffer) const {
    return {buffer + bias_offset() + 2 * outputs, outputs};
  }

private:
  [[nodiscard]] constexpr Index bias_offset() const noexcept { return offset + outputs * inputs; }
};

namespace detail {

/// y = f(W x + b) (with `layer_norm`, f(LN(W x + b))) for every column of x; y must already have the right shape.
/// The product packs into `scratch`. A training pass hands in `tape` for a layer-norm layer's backward.
template <class S, class DerivedX, class DerivedY>
void dense_forward(const DenseLayer& layer, const S* params, const Eigen::MatrixBase<DerivedX>& x,
                   Eigen::MatrixBase<DerivedY>& y, GemmScratch<S>& scratch, LayerNormTape<S>* tape = nullptr) {
  multiply(y, layer.weights(params), x, scratch);
  y.colwise() += layer.bias(params);
  if (layer.layer_norm) layer_norm_forward(y, layer.gain(params), layer.shift(params), tape);
  activate(layer.activation, y);
}

/// Sets a layer-norm layer's gain to 1 and shift to 0, the identity on ẑ (nothing for other layers).
template <class S>
void reset_layer_norm(const DenseLayer& layer, S* params) {
  if (!layer.layer_norm) return;
  layer.gain(params).setOnes();
  layer.shift(params).setZero();
}

/// Uniform initialisation in ±scale for W and b. The DDPG paper's choice (Lillicrap et al. 2016, §7):
/// hidden layers use scale 1/√fan_in, output layers a small fixed scale so initial outputs are near zero.
/// A layer norm starts as the identity on ẑ (gain 1, shift 0) and draws nothing from `rng`.
template <class S>
void dense_initialize(const DenseLayer& layer, S* params, double scale, Rng& rng) {
  auto w = layer.weights(params);
  auto b = layer.bias(params);
  for (Index i = 0; i < w.size(); ++i) w.data()[i] = static_cast<S>(uniform(rng, -scale, scale));
  for (Index i = 0; i < b.size(); ++i) b[i] = static_cast<S>(uniform(rng, -scale, scale));
  reset_layer_norm(layer, params);
}

[[nodiscard]] inline double fan_in_scale(const DenseLayer& layer) {
  return 1.0 / std::sqrt(static_cast<double>(layer.inputs));
}

}  // namespace detail
}  // namespace mapg
