#pragma once
// Layer normalisation of a dense layer's pre-activations (Ba et al. 2016), as the hidden layers of OpenAI
// baselines' DDPG (2018) use it: dense → LayerNorm with a learned gain and shift → activation.

#include "mapg/core/types.hpp"

#include <array>
#include <cmath>
#include <string_view>
#include <utility>

namespace mapg {

/// What the hidden layers of a network do between their dense product and their activation.
enum class HiddenNormalization {
  none,        ///< y = f(W x + b), the DDPG paper's networks (the default)
  layer_norm,  ///< y = f(LN(W x + b)) in every hidden layer, with a learned gain and shift; never the output layer
};

/// The names of HiddenNormalization's values, as settings, flags and records spell them.
constexpr std::array<std::pair<HiddenNormalization, std::string_view>, 2> setting_choices(HiddenNormalization) {
  return {{{HiddenNormalization::none, "none"}, {HiddenNormalization::layer_norm, "layer_norm"}}};
}

[[nodiscard]] constexpr std::string_view to_string(HiddenNormalization normalization) noexcept {
  return normalization == HiddenNormalization::layer_norm ? "layer_norm" : "none";
}

namespace detail {

/// ε of 1/√(σ² + ε): TensorFlow's tf.contrib.layers.layer_norm (which baselines' DDPG calls) uses 1e-12.
inline constexpr double layer_norm_epsilon = 1e-12;

/// What backward needs of one layer-norm pass over a `features x batch` matrix.
template <class S>
struct LayerNormTape {
  Matrix<S> normalized;   ///< ẑ = (z − μ)/√(σ² + ε) (`features x batch`)
  Vector<S> inverse_std;  ///< 1/√(σ² + ε) of each column (`batch`)
};

/// Columns that the layer-norm loops take together. Their sums are independent, so the processor works on them at
/// once instead of waiting on one column's chain of additions; each column's own sums still run over its features
/// in order, as a loop over that column alone would, so a column's result depends on nothing but its own values
/// (not on its batch, its position or its neighbours), and training and inference passes agree bit for bit.
inline constexpr Index layer_norm_columns = 8;

/// The forward pass of layer_norm_forward on the `Width` columns from `first`.
template <Index Width, class DerivedV, class DerivedG, class DerivedB, class S>
void layer_norm_forward_columns(Eigen::MatrixBase<DerivedV>& values, const Eigen::MatrixBase<DerivedG>& gain,
                                const Eigen::MatrixBase<DerivedB>& shift, LayerNormTape<S>* tape, Index first) {
  const Index features = values.rows();
  const S count = static_cast<S>(features);
  const S epsilon = static_cast<S>(layer_norm_epsilon);
  std::array<S, Width> mean{}, squares{}, inverse_std{};
  for (Index i = 0; i < features; ++i) {
    for (Index k = 0; k < Width; ++k) mean[k] += values(i, first + k);
  }
  for (Index k = 0; k < Width; ++k) mean[k] /= count;
  for (Index i = 0; i < features; ++i) {
    for (Index k = 0; k < Width; ++k) {
      const S centred = values(i, first + k) - mean[k];
      squares[k] += centred * centred;
    }
  }
  for (Index k = 0; k < Width; ++k) inverse_std[k] = S(1) / std::sqrt(squares[k] / count + epsilon);
  for (Index k = 0; k < Width; ++k) {
    const Index j = first + k;
    if (tape != nullptr) {
      tape->inverse_std(j) = inverse_std[k];
      for (Index i = 0; i < features; ++i) {
        const S normalized = (values(i, j) - mean[k]) * inverse_std[k];
        tape->normalized(i, j) = normalized;
        values(i, j) = gain(i) * normalized + shift(i);
      }
    } else {
      for (Index i = 0; i < features; ++i) {
        values(i, j) = gain(i) * ((values(i, j) - mean[k]) * inverse_std[k]) + shift(i);
      }
    }
  }
}

/// values ← gain ⊙ ẑ + shift for each column z of `values` (`features x batch`), with μ and σ² (biased) taken
/// over that column's features. With a `tape` (resized to the batch), keeps ẑ and 1/√(σ² + ε) for backward.
/// The columns go layer_norm_columns at a time, the rest one by one; each column's result is that of the column
/// alone.
template <class DerivedV, class DerivedG, class DerivedB, class S = typename DerivedV::Scalar>
void layer_norm_forward(Eigen::MatrixBase<DerivedV>& values, const Eigen::MatrixBase<DerivedG>& gain,
                        const Eigen::MatrixBase<DerivedB>& shift, LayerNormTape<S>* tape = nullptr) {
  const Index batch = values.cols();
  if (tape != nullptr) {
    tape->normalized.resize(values.rows(), batch);
    tape->inverse_std.resize(batch);
  }
  Index j = 0;
  for (; j + layer_norm_columns <= batch; j += layer_norm_columns) {
    layer_norm_forward_columns<layer_norm_columns>(values, gain, shift, tape, j);
  }
  for (; j < batch; ++j) layer_norm_forward_columns<1>(values, gain, shift, tape, j);
}

/// Adds the gain and shift gradients of the pass on `tape` for dy = dL/dy (`features x batch`):
/// d shift += Σ_columns dy, d gain += Σ_columns dy ⊙ ẑ.
/// The gradients are views (maps into a gradient buffer, or vectors).
template <class DerivedY, class S, class GainGradient, class ShiftGradient>
void layer_norm_parameter_gradients(const Eigen::MatrixBase<DerivedY>& dy, const LayerNormTape<S>& tape,
                                    GainGradient&& gain_gradient, ShiftGradient&& shift_gradient) {
  for (Index j = 0; j < dy.cols(); ++j) {
    for (Index i = 0; i < dy.rows(); ++i) {
      shift_gradient(i) += dy(i, j);
      gain_gradient(i) += dy(i, j) * tape.normalized(i, j);
    }
  }
}

/// layer_norm_input_gradient on the `Width` columns from `first`.
template <Index Width, class DerivedY, class DerivedG, class S>
void layer_norm_input_gradient_columns(Eigen::MatrixBase<DerivedY>& gradient, const LayerNormTape<S>& tape,
                                       const Eigen::MatrixBase<DerivedG>& gain, Index first) {
  const Index features = gradient.rows();
  const S count = static_cast<S>(features);
  std::array<S, Width> mean{}, mean_normalized{};
  for (Index i = 0; i < features; ++i) {
    for (Index k = 0; k < Width; ++k) {
      const S g = gradient(i, first + k) * gain(i);
      mean[k] += g;
      mean_normalized[k] += g * tape.normalized(i, first + k);
    }
  }
  for (Index k = 0; k < Width; ++k) {
    mean[k] /= count;
    mean_normalized[k] /= count;
  }
  for (Index k = 0; k < Width; ++k) {
    const Index j = first + k;
    const S inverse_std = tape.inverse_std(j);
    for (Index i = 0; i < features; ++i) {
      const S g = gradient(i, j) * gain(i);
      gradient(i, j) = inverse_std * (g - mean[k] - tape.normalized(i, j) * mean_normalized[k]);
    }
  }
}

/// gradient ← dL/dz in place, from dL/dy (`features x batch`) of the pass on `tape`: with g = dy ⊙ gain,
/// dz = (1/√(σ² + ε)) · (g − mean(g) − ẑ · mean(g ⊙ ẑ)), the means over each column's features. The columns go as
/// in layer_norm_forward, each with the result of the column alone.
template <class DerivedY, class DerivedG, class S = typename DerivedY::Scalar>
void layer_norm_input_gradient(Eigen::MatrixBase<DerivedY>& gradient, const LayerNormTape<S>& tape,
                               const Eigen::MatrixBase<DerivedG>& gain) {
  const Index batch = gradient.cols();
  Index j = 0;
  for (; j + layer_norm_columns <= batch; j += layer_norm_columns) {
    layer_norm_input_gradient_columns<layer_norm_columns>(gradient, tape, gain, j);
  }
  for (; j < batch; ++j) layer_norm_input_gradient_columns<1>(gradient, tape, gain, j);
}

}  // namespace detail
}  // namespace mapg
