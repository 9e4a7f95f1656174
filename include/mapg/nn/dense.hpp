#pragma once
// A fully connected layer `y = f(W x + b)` over a batch, as a view into a network's flat parameter buffer.
// Layers own no memory: the network that holds them hands in the base pointers of its parameters and gradients.

#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/gemm.hpp"

#include <cmath>

namespace mapg {

/// Shape and place of one dense layer inside a flat buffer: W (`outputs x inputs`, column-major) followed by b.
/// Used by Mlp and Critic; the free functions below do its forward and backward passes.
struct DenseLayer {
  Index inputs = 0;
  Index outputs = 0;
  Index offset = 0;  ///< index of W's first element in the buffer; b follows W
  Activation activation = Activation::linear;

  [[nodiscard]] constexpr Index parameter_count() const noexcept { return outputs * inputs + outputs; }

  template <class S>
  [[nodiscard]] MatrixMap<S> weights(S* buffer) const { return {buffer + offset, outputs, inputs}; }
  template <class S>
  [[nodiscard]] ConstMatrixMap<S> weights(const S* buffer) const { return {buffer + offset, outputs, inputs}; }
  template <class S>
  [[nodiscard]] VectorMap<S> bias(S* buffer) const { return {buffer + offset + outputs * inputs, outputs}; }
  template <class S>
  [[nodiscard]] ConstVectorMap<S> bias(const S* buffer) const {
    return {buffer + offset + outputs * inputs, outputs};
  }
};

namespace detail {

/// y = f(W x + b) for every column of x; y must already have the right shape. The product packs into `scratch`.
template <class S, class DerivedX, class DerivedY>
void dense_forward(const DenseLayer& layer, const S* params, const Eigen::MatrixBase<DerivedX>& x,
                   Eigen::MatrixBase<DerivedY>& y, GemmScratch<S>& scratch) {
  multiply(y, layer.weights(params), x, scratch);
  y.colwise() += layer.bias(params);
  activate(layer.activation, y);
}

/// Uniform initialisation in ±scale for W and b. The DDPG paper's choice (Lillicrap et al. 2016, §7):
/// hidden layers use scale 1/√fan_in, output layers a small fixed scale so initial outputs are near zero.
template <class S>
void dense_initialize(const DenseLayer& layer, S* params, double scale, Rng& rng) {
  auto w = layer.weights(params);
  auto b = layer.bias(params);
  for (Index i = 0; i < w.size(); ++i) w.data()[i] = static_cast<S>(uniform(rng, -scale, scale));
  for (Index i = 0; i < b.size(); ++i) b[i] = static_cast<S>(uniform(rng, -scale, scale));
}

[[nodiscard]] inline double fan_in_scale(const DenseLayer& layer) {
  return 1.0 / std::sqrt(static_cast<double>(layer.inputs));
}

}  // namespace detail
}  // namespace mapg
