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

/// grad = [output > 0] ? grad : 0, element-wise. Eigen 3.4's select() has no vectorised path: at -O2 (CMake's
/// RelWithDebInfo) GCC 12 leaves it a scalar loop with a branch per element, which a ReLU layer's half-active
/// outputs mispredict — 18 % of a 256-wide update in a profile. Over contiguous storage a plain conditional
/// loop becomes a vector blend at -O2 as at -O3, with the same result bit for bit (a masked element is +0, an
/// active one keeps its value, NaN included).
template <class DerivedGrad, class DerivedOut>
void relu_mask(Eigen::MatrixBase<DerivedGrad>& grad, const Eigen::MatrixBase<DerivedOut>& output) {
  using S = typename DerivedGrad::Scalar;
  constexpr auto direct = Eigen::LinearAccessBit | Eigen::DirectAccessBit;
  constexpr bool contiguous = (DerivedGrad::Flags & direct) == direct && (DerivedOut::Flags & direct) == direct &&
                              DerivedGrad::InnerStrideAtCompileTime == 1 && DerivedOut::InnerStrideAtCompileTime == 1;
  if constexpr (contiguous) {
    const auto packed = [](const auto& m) { return m.cols() <= 1 || m.derived().outerStride() == m.rows(); };
    if (grad.rows() == output.rows() && grad.cols() == output.cols() && packed(grad) && packed(output)) {
      S* g = grad.derived().data();
      const S* y = output.derived().data();
      const Index size = grad.size();
      for (Index i = 0; i < size; ++i) g[i] = y[i] > S(0) ? g[i] : S(0);
      return;
    }
  }
  grad = (output.array() > S(0)).select(grad.array(), S(0)).matrix();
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
      relu_mask(grad, output);
      break;
    case Activation::tanh:
      grad.array() *= (S(1) - output.array().square());
      break;
  }
}

}  // namespace detail
}  // namespace mapg
