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

/// values ← gain ⊙ ẑ + shift for each column z of `values` (`features x batch`), with μ and σ² (biased) taken
/// over that column's features. With a `tape` (resized to the batch), keeps ẑ and 1/√(σ² + ε) for backward.
/// Plain loops, column by column: a column's result depends on nothing but its own values (not on its
/// alignment or its neighbours), so training and inference passes agree bit for bit.
template <class DerivedV, class DerivedG, class DerivedB, class S = typename DerivedV::Scalar>
void layer_norm_forward(Eigen::MatrixBase<DerivedV>& values, const Eigen::MatrixBase<DerivedG>& gain,
                        const Eigen::MatrixBase<DerivedB>& shift, LayerNormTape<S>* tape = nullptr) {
  const Index features = values.rows();
  const Index batch = values.cols();
  const S count = static_cast<S>(features);
  const S epsilon = static_cast<S>(layer_norm_epsilon);
  if (tape != nullptr) {
    tape->normalized.resize(features, batch);
    tape->inverse_std.resize(batch);
  }
  for (Index j = 0; j < batch; ++j) {
    S sum = 0;
    for (Index i = 0; i < features; ++i) sum += values(i, j);
    const S mean = sum / count;
    S squares = 0;
    for (Index i = 0; i < features; ++i) {
      const S centred = values(i, j) - mean;
      squares += centred * centred;
    }
    const S inverse_std = S(1) / std::sqrt(squares / count + epsilon);
    if (tape != nullptr) tape->inverse_std(j) = inverse_std;
    for (Index i = 0; i < features; ++i) {
      const S normalized = (values(i, j) - mean) * inverse_std;
      if (tape != nullptr) tape->normalized(i, j) = normalized;
      values(i, j) = gain(i) * normalized + shift(i);
    }
  }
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

/// gradient ← dL/dz in place, from dL/dy (`features x batch`) of the pass on `tape`: with g = dy ⊙ gain,
/// dz = (1/√(σ² + ε)) · (g − mean(g) − ẑ · mean(g ⊙ ẑ)), the means over each column's features.
template <class DerivedY, class DerivedG, class S = typename DerivedY::Scalar>
void layer_norm_input_gradient(Eigen::MatrixBase<DerivedY>& gradient, const LayerNormTape<S>& tape,
                               const Eigen::MatrixBase<DerivedG>& gain) {
  const Index features = gradient.rows();
  const S count = static_cast<S>(features);
  for (Index j = 0; j < gradient.cols(); ++j) {
    S sum = 0;
    S sum_normalized = 0;
    for (Index i = 0; i < features; ++i) {
      const S g = gradient(i, j) * gain(i);
      sum += g;
      sum_normalized += g * tape.normalized(i, j);
    }
    const S mean = sum / count;
    const S mean_normalized = sum_normalized / count;
    const S inverse_std = tape.inverse_std(j);
    for (Index i = 0; i < features; ++i) {
      gradient(i, j) = inverse_std * (gradient(i, j) * gain(i) - mean - tape.normalized(i, j) * mean_normalized);
    }
  }
}

}  // namespace detail
}  // namespace mapg
