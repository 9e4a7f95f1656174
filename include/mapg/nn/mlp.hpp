#pragma once
// A multilayer perceptron over batches (`features x batch`) with all parameters in one contiguous buffer.
// Build it from layer widths, `initialize(rng)`, then forward/backward (training) or predict (inference).

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/dense.hpp"
#include "mapg/nn/gemm.hpp"
#include "mapg/nn/initialization.hpp"
#include "mapg/nn/layer_norm.hpp"

#include <span>
#include <vector>

namespace mapg {

/// Dense layers `input → widths[0] → … → widths.back()`; hidden layers use `hidden`, the last `output`. With
/// HiddenNormalization::layer_norm each hidden layer normalises its pre-activations (dense → LN → `hidden`).
/// Satisfies mapg::Network. `forward` keeps the activations for `backward`; `predict` writes into a caller's
/// Workspace and keeps nothing, so a network can act on single observations between batched updates
/// without resizing its training buffers (no allocation once each buffer has seen its batch size).
template <Scalar S>
class Mlp {
public:
  using Scalar = S;

  /// Per-layer outputs of one inference pass; reusable across calls of the same batch size.
  struct Workspace {
    std::vector<Matrix<S>> outputs;
    detail::GemmScratch<S> scratch;  ///< packing memory of the products (nn/gemm.hpp)
  };

  Mlp() = default;

  Mlp(Index input, std::span<const Index> widths, Activation hidden, Activation output,
      HiddenNormalization normalization = HiddenNormalization::none)
      : input_(input), normalization_(normalization) {
    require(input > 0, "Mlp", "input size must be positive", input);
    require(!widths.empty(), "Mlp", "needs at least one layer; widths given", widths.size());
    Index offset = 0;
    Index previous = input;
    for (std::size_t l = 0; l < widths.size(); ++l) {
      require(widths[l] > 0, "Mlp", "every layer width must be positive", widths[l]);
      const bool last = l + 1 == widths.size();
      const bool norm = !last && normalization == HiddenNormalization::layer_norm;
      layers_.push_back(DenseLayer{previous, widths[l], offset, last ? output : hidden, norm});
      offset += layers_.back().parameter_count();
      previous = widths[l];
    }
    parameters_ = Vector<S>::Zero(offset);
    gradients_ = Vector<S>::Zero(offset);
    for (const DenseLayer& layer : layers_) detail::reset_layer_norm(layer, parameters_.data());
    outputs_.resize(layers_.size());
    deltas_.resize(layers_.size());
    norms_.resize(layers_.size());
  }

  Mlp(Index input, std::initializer_list<Index> widths, Activation hidden, Activation output,
      HiddenNormalization normalization = HiddenNormalization::none)
      : Mlp(input, std::span<const Index>(widths.begin(), widths.size()), hidden, output, normalization) {}

  /// Draws the parameters under `scheme` (nn/initialization.hpp); the default is the DDPG paper's: hidden layers
  /// U(±1/√fan_in), the output layer U(±output_scale). Layer norms start at gain 1, shift 0.
  void initialize(Rng& rng, double output_scale = 3e-3, Initialization scheme = Initialization::fan_in) {
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      detail::initialize_layer(layers_[l], parameters_.data(), l + 1 == layers_.size(), output_scale, scheme, rng);
    }
  }

  [[nodiscard]] Index input_size() const noexcept { return input_; }
  [[nodiscard]] Index output_size() const noexcept { return layers_.empty() ? 0 : layers_.back().outputs; }
  [[nodiscard]] Index parameter_count() const noexcept { return parameters_.size(); }
  [[nodiscard]] std::span<const DenseLayer> layers() const noexcept { return layers_; }
  [[nodiscard]] HiddenNormalization normalization() const noexcept { return normalization_; }

  [[nodiscard]] VectorMap<S> parameters() noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] ConstVectorMap<S> parameters() const noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] VectorMap<S> gradients() noexcept { return {gradients_.data(), gradients_.size()}; }
  [[nodiscard]] ConstVectorMap<S> gradients() const noexcept { return {gradients_.data(), gradients_.size()}; }
  void zero_gradients() noexcept { gradients_.setZero(); }

  /// Views of layer l's weights and bias inside the parameter (or gradient) buffer.
  [[nodiscard]] MatrixMap<S> weights(std::size_t l) { return layers_[l].weights(parameters_.data()); }
  [[nodiscard]] VectorMap<S> bias(std::size_t l) { return layers_[l].bias(parameters_.data()); }
  /// Views of hidden layer l's layer-norm gain and shift; an error for a layer without layer norm.
  [[nodiscard]] VectorMap<S> gain(std::size_t l) { return normalized_layer(l, "Mlp::gain").gain(parameters_.data()); }
  [[nodiscard]] VectorMap<S> shift(std::size_t l) {
    return normalized_layer(l, "Mlp::shift").shift(parameters_.data());
  }
  [[nodiscard]] ConstMatrixMap<S> weight_gradients(std::size_t l) const {
    return layers_[l].weights(static_cast<const S*>(gradients_.data()));
  }
  [[nodiscard]] ConstVectorMap<S> bias_gradients(std::size_t l) const {
    return layers_[l].bias(static_cast<const S*>(gradients_.data()));
  }

  /// Training forward pass: returns the output (`output_size() x batch`) and keeps activations for backward.
  template <class Derived>
  const Matrix<S>& forward(const Eigen::MatrixBase<Derived>& x) {
    check_input(x.rows(), "Mlp::forward");
    input_copy_ = x;  // backward needs it for the first layer's weight gradient
    const Matrix<S>* previous = &input_copy_;
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      outputs_[l].resize(layers_[l].outputs, x.cols());
      detail::dense_forward(layers_[l], parameters_.data(), *previous, outputs_[l], scratch_,
                            layers_[l].layer_norm ? &norms_[l] : nullptr);
      previous = &outputs_[l];
    }
    return outputs_.back();
  }

  /// Backward pass for the last forward: adds dL/dθ to gradients() and returns dL/d(input).
  template <class Derived>
  const Matrix<S>& backward(const Eigen::MatrixBase<Derived>& output_gradient) {
    backpropagate(output_gradient, true);
    return input_gradient_;
  }

  /// As backward, but skips dL/d(input) (one GEMM less) when the caller does not need it.
  template <class Derived>
  void backward_parameters(const Eigen::MatrixBase<Derived>& output_gradient) {
    backpropagate(output_gradient, false);
  }

  /// Inference: the output for x, computed in `workspace`; the network's training state is untouched.
  template <class Derived>
  const Matrix<S>& predict(const Eigen::MatrixBase<Derived>& x, Workspace& workspace) const {
    check_input(x.rows(), "Mlp::predict");
    workspace.outputs.resize(layers_.size());
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      auto& y = workspace.outputs[l];
      y.resize(layers_[l].outputs, x.cols());
      if (l == 0) {
        detail::dense_forward(layers_[l], parameters_.data(), x, y, workspace.scratch);
      } else {
        detail::dense_forward(layers_[l], parameters_.data(), workspace.outputs[l - 1], y, workspace.scratch);
      }
    }
    return workspace.outputs.back();
  }

private:
  void check_input(Index rows, const char* where) const {
    if (rows != input_) fail(where, "input has ", rows, " rows, the network takes ", input_);
  }

  const DenseLayer& normalized_layer(std::size_t l, const char* where) const {
    if (l >= layers_.size() || !layers_[l].layer_norm) fail(where, "layer ", l, " has no layer norm");
    return layers_[l];
  }

  template <class Derived>
  void backpropagate(const Eigen::MatrixBase<Derived>& output_gradient, bool want_input_gradient) {
    const Index batch = input_copy_.cols();
    if (output_gradient.rows() != output_size() || output_gradient.cols() != batch) {
      fail("Mlp::backward", "output gradient is ", output_gradient.rows(), "x", output_gradient.cols(),
           ", the last forward produced ", output_size(), "x", batch);
    }
    const std::size_t last = layers_.size() - 1;
    deltas_[last] = output_gradient;
    for (std::size_t l = last + 1; l-- > 0;) {
      const DenseLayer& layer = layers_[l];
      Matrix<S>& delta = deltas_[l];
      detail::multiply_derivative(layer.activation, delta, outputs_[l]);
      if (layer.layer_norm) {  // delta is dL/d(LN output) here; make it dL/d(W x + b)
        detail::layer_norm_parameter_gradients(delta, norms_[l], layer.gain(gradients_.data()),
                                               layer.shift(gradients_.data()));
        detail::layer_norm_input_gradient(delta, norms_[l], layer.gain(static_cast<const S*>(parameters_.data())));
      }
      const Matrix<S>& layer_input = l == 0 ? input_copy_ : outputs_[l - 1];
      detail::multiply_add(layer.weights(gradients_.data()), delta, layer_input.transpose(), scratch_);
      layer.bias(gradients_.data()).noalias() += delta.rowwise().sum();
      if (l > 0) {
        deltas_[l - 1].resize(layers_[l - 1].outputs, batch);
        detail::multiply(deltas_[l - 1], layer.weights(static_cast<const S*>(parameters_.data())).transpose(), delta,
                         scratch_);
      } else if (want_input_gradient) {
        input_gradient_.resize(input_, batch);
        detail::multiply(input_gradient_, layer.weights(static_cast<const S*>(parameters_.data())).transpose(), delta,
                         scratch_);
      }
    }
  }

  Index input_ = 0;
  HiddenNormalization normalization_ = HiddenNormalization::none;
  std::vector<DenseLayer> layers_;
  Vector<S> parameters_;
  Vector<S> gradients_;
  // Training tape, sized to the last batch.
  Matrix<S> input_copy_;
  std::vector<Matrix<S>> outputs_;
  std::vector<Matrix<S>> deltas_;
  std::vector<detail::LayerNormTape<S>> norms_;  // ẑ and 1/σ of each layer-norm layer (others stay empty)
  Matrix<S> input_gradient_;
  detail::GemmScratch<S> scratch_;  // packing memory of the training products (nn/gemm.hpp)
};

static_assert(Network<Mlp<float>>);
static_assert(Network<Mlp<double>>);

}  // namespace mapg
