// Your own network (docs/guide.md §10): a residual actor, and the network factory that plugs it into the agents.
// tests/test_custom_network.cpp checks it and tests/test_learning.cpp trains DDPG with it.
#pragma once

#include <mapg/mapg.hpp>

#include <array>
#include <cmath>

namespace guide {

/// h = relu(W0 x + b0), r = h + relu(W1 h + b1), y = tanh(W2 r + b2): an actor with one residual block.
/// Models mapg::Network: all parameters in one flat buffer, the gradients in another.
template <mapg::Scalar S>
class ResidualActor {
public:
  using Scalar = S;
  struct Workspace {  // one pass's activations
    mapg::Matrix<S> h, u, r, y;
  };

  /// Initialised as the DDPG paper does: hidden layers U(±1/√fan_in), the output layer U(±output_scale).
  ResidualActor(mapg::Index input, mapg::Index width, mapg::Index output, double output_scale, mapg::Rng& rng)
      : sizes_{{{width, input}, {width, width}, {output, width}}},
        parameters_(mapg::Vector<S>::Zero(offset(3))),
        gradients_(mapg::Vector<S>::Zero(offset(3))) {
    for (int l = 0; l < 3; ++l) {
      const double scale = l == 2 ? output_scale : 1.0 / std::sqrt(static_cast<double>(sizes_[l][1]));
      for (mapg::Index i = offset(l); i < offset(l + 1); ++i) {
        parameters_[i] = static_cast<S>(mapg::uniform(rng, -scale, scale));
      }
    }
  }

  mapg::Index input_size() const { return sizes_[0][1]; }
  mapg::Index output_size() const { return sizes_[2][0]; }
  mapg::Index parameter_count() const { return parameters_.size(); }
  mapg::VectorMap<S> parameters() { return {parameters_.data(), parameters_.size()}; }
  mapg::VectorMap<S> gradients() { return {gradients_.data(), gradients_.size()}; }
  void zero_gradients() { gradients_.setZero(); }

  template <class D>
  const mapg::Matrix<S>& predict(const Eigen::MatrixBase<D>& x, Workspace& ws) const {
    ws.h.noalias() = weights(parameters_, 0) * x;
    ws.h = (ws.h.colwise() + bias(parameters_, 0)).cwiseMax(S(0));
    ws.u.noalias() = weights(parameters_, 1) * ws.h;
    ws.u = (ws.u.colwise() + bias(parameters_, 1)).cwiseMax(S(0));
    ws.r = ws.h + ws.u;
    ws.y.noalias() = weights(parameters_, 2) * ws.r;
    ws.y = (ws.y.colwise() + bias(parameters_, 2)).array().tanh().matrix();
    return ws.y;
  }

  template <class D>
  const mapg::Matrix<S>& forward(const Eigen::MatrixBase<D>& x) {
    x_ = x;  // backward needs the input
    return predict(x_, tape_);
  }

  /// Adds dL/dθ to gradients() for dy = dL/dy of the last forward and returns dL/dx.
  template <class D>
  const mapg::Matrix<S>& backward(const Eigen::MatrixBase<D>& dy) {
    dy_ = dy.cwiseProduct((S(1) - tape_.y.array().square()).matrix());  // through tanh
    accumulate(2, dy_, tape_.r);
    dr_.noalias() = weights(parameters_, 2).transpose() * dy_;
    du_ = (tape_.u.array() > S(0)).select(dr_.array(), S(0)).matrix();  // through the block's relu
    accumulate(1, du_, tape_.h);
    dr_.noalias() += weights(parameters_, 1).transpose() * du_;  // the skip path adds the block's input gradient
    dh_ = (tape_.h.array() > S(0)).select(dr_.array(), S(0)).matrix();
    accumulate(0, dh_, x_);
    dx_.noalias() = weights(parameters_, 0).transpose() * dh_;
    return dx_;
  }

private:
  // Layer l's W (sizes_[l][0] x sizes_[l][1]) and then b (sizes_[l][0]) start at offset(l) of a buffer.
  mapg::Index offset(int l) const {
    mapg::Index at = 0;
    for (int k = 0; k < l; ++k) at += sizes_[k][0] * (sizes_[k][1] + 1);
    return at;
  }
  mapg::ConstMatrixMap<S> weights(const mapg::Vector<S>& buffer, int l) const {
    return {buffer.data() + offset(l), sizes_[l][0], sizes_[l][1]};
  }
  mapg::ConstVectorMap<S> bias(const mapg::Vector<S>& buffer, int l) const {
    return {buffer.data() + offset(l) + sizes_[l][0] * sizes_[l][1], sizes_[l][0]};
  }
  void accumulate(int l, const mapg::Matrix<S>& delta, const mapg::Matrix<S>& input) {
    mapg::MatrixMap<S>(gradients_.data() + offset(l), sizes_[l][0], sizes_[l][1]).noalias() +=
        delta * input.transpose();
    mapg::VectorMap<S>(gradients_.data() + offset(l) + sizes_[l][0] * sizes_[l][1], sizes_[l][0]) +=
        delta.rowwise().sum();
  }

  std::array<std::array<mapg::Index, 2>, 3> sizes_;  // {outputs, inputs} of each layer
  mapg::Vector<S> parameters_, gradients_;
  mapg::Matrix<S> x_, dy_, dr_, du_, dh_, dx_;
  Workspace tape_;
};

/// The agents' network factory with the residual actor and mapg's default critic: its width is the config's
/// first actor_hidden width. `mapg::Ddpg<Env, mapg::OrnsteinUhlenbeck, guide::ResidualNetworks<float>>` uses it.
template <mapg::Scalar S>
struct ResidualNetworks : mapg::MapgNetworks<S> {
  using Actor = ResidualActor<S>;

  Actor actor(const mapg::ActorShape& shape, const mapg::MapgConfig& config, mapg::Rng& rng) const {
    return Actor(shape.input, config.actor_hidden.front(), shape.output(), config.output_init_scale, rng);
  }
};

}  // namespace guide
