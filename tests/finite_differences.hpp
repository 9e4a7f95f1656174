#pragma once
// The tests' gradient check: central differences of a loss in each entry of a buffer (which the check perturbs
// in place and restores), compared with the gradient that backpropagation computed.

#include <Eigen/Core>
#include <catch2/catch.hpp>

/// CHECKs gradients[i] ≈ (loss(θ + h·e_i) − loss(θ − h·e_i)) / 2h for every entry i of `buffer` (θ), within a
/// relative 1e-5 or an absolute 1e-8. `buffer` is a view (an Eigen::Map, a network's parameters()).
template <class Buffer, class Gradients, class Loss>
void check_gradients(Buffer&& buffer, const Gradients& gradients, Loss&& loss, double h = 1e-6) {
  REQUIRE(buffer.size() == gradients.size());
  for (Eigen::Index i = 0; i < buffer.size(); ++i) {
    const double saved = buffer[i];
    buffer[i] = saved + h;
    const double plus = loss();
    buffer[i] = saved - h;
    const double minus = loss();
    buffer[i] = saved;
    INFO("entry " << i);
    CHECK(gradients[i] == Approx((plus - minus) / (2 * h)).epsilon(1e-5).margin(1e-8));
  }
}
