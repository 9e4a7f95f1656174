#pragma once
// Element-wise activations of the dense layers and their derivatives, written in terms of the layer's
// output so that backward needs only what forward kept.

#include "mapg/core/types.hpp"

#include <string_view>

namespace mapg {

/// The non-linearity applied after a dense layer.
enum class Activation { linear, relu, tanh };

[[nodiscard]] constexpr std::string_view to_string(Activation activation) noexcept {
  switch (activation) {
    case Activation::linear: return "linear";
    case Activation::relu: return "relu";
    case Activation::tanh: return "tanh";
  }
  return "unknown";
}

namespace detail {

/// Applies `activation` to the pre-activations in `values`, in place.
template <class Derived>
void activate(Activation activation, Eigen::MatrixBase<Derived>& values) {
  using S = typename Derived::Scalar;
  switch (activation) {
    case Activation::linear: break;
    case Activation::relu: values = values.cwiseMax(S(0)); break;
    case Activation::tanh: values = values.array().tanh().matrix(); break;
  }
}

/// Multiplies the upstream gradient `grad` (dL/d output) in place by f'(z), expressed through the output y = f(z):
/// relu' = [y > 0], tanh' = 1 − y², linear' = 1.
template <class DerivedGrad, class DerivedOut>
void multiply_derivative(Activation activation, Eigen::MatrixBase<DerivedGrad>& grad,
                         const Eigen::MatrixBase<DerivedOut>& output) {
  using S = typename DerivedGrad::Scalar;
  switch (activation) {
    case Activation::linear: break;
    case Activation::relu:
      grad = (output.array() > S(0)).select(grad.array(), S(0)).matrix();
      break;
    case Activation::tanh:
      grad.array() *= (S(1) - output.array().square());
      break;
  }
}

}  // namespace detail
}  // namespace mapg
