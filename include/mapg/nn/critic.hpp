#pragma once
// The action-value network Q(s, a) of thesis §5.2.1: the state passes one dense layer, the action is
// concatenated to that layer's output, then one more hidden layer and a linear output. One flat buffer.
// Options: layer norm in both hidden layers, Glorot initialisation, and L2 weight decay of the hidden weights.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/activation.hpp"
#include "mapg/nn/dense.hpp"
#include "mapg/nn/gemm.hpp"
#include "mapg/nn/initialization.hpp"
#include "mapg/nn/layer_norm.hpp"

#include <array>
#include <string>

namespace mapg {

/// Q(s, a) = w3ᵀ relu(W2 [relu(W1 s + b1); a] + b2) + b3, over batches (columns are samples).
/// W2 is stored as one `hidden2 x (hidden1 + act)` matrix whose first hidden1 columns act on the state
/// features and whose last act columns act on the action, so the concatenation is never materialised.
/// With HiddenNormalization::layer_norm both hidden layers are relu(LN(·)), the second normalising the whole
/// W2 [f; a] + b2 of each column (baselines' DDPG critic).
template <Scalar S>
class Critic {
public:
  using Scalar = S;

  /// Buffers of one inference pass (no backward), reusable across calls of the same batch size.
  struct Workspace {
    Matrix<S> features, base, hidden;
    Matrix<S> q;
    detail::GemmScratch<S> scratch;  ///< packing memory of the products (nn/gemm.hpp)
  };

  Critic() = default;
  Critic(Index observation_size, Index action_size, std::array<Index, 2> hidden = {64, 64},
         HiddenNormalization normalization = HiddenNormalization::none)
      : observation_size_(observation_size), action_size_(action_size), normalization_(normalization) {
    require(observation_size > 0, "Critic", "observation size must be positive", observation_size);
    require(action_size > 0, "Critic", "action size must be positive", action_size);
    require(hidden[0] > 0 && hidden[1] > 0, "Critic", "hidden widths must be positive",
            std::to_string(hidden[0]) + "," + std::to_string(hidden[1]));
    const bool norm = normalization == HiddenNormalization::layer_norm;
    first_ = DenseLayer{observation_size, hidden[0], 0, Activation::relu, norm};
    second_ = DenseLayer{hidden[0] + action_size, hidden[1], first_.parameter_count(), Activation::relu, norm};
    output_ = DenseLayer{hidden[1], 1, second_.offset + second_.parameter_count(), Activation::linear};
    const Index count = output_.offset + output_.parameter_count();
    parameters_ = Vector<S>::Zero(count);
    gradients_ = Vector<S>::Zero(count);
    detail::reset_layer_norm(first_, parameters_.data());
    detail::reset_layer_norm(second_, parameters_.data());
  }

  /// Draws the parameters under `scheme` (nn/initialization.hpp); the default is the DDPG paper's: hidden layers
  /// U(±1/√fan_in), the output layer U(±output_scale). The second layer's fan-in is hidden[0] + action size.
  void initialize(Rng& rng, double output_scale = 3e-3, Initialization scheme = Initialization::fan_in) {
    detail::initialize_layer(first_, parameters_.data(), false, output_scale, scheme, rng);
    detail::initialize_layer(second_, parameters_.data(), false, output_scale, scheme, rng);
    detail::initialize_layer(output_, parameters_.data(), true, output_scale, scheme, rng);
  }

  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] Index parameter_count() const noexcept { return parameters_.size(); }
  [[nodiscard]] HiddenNormalization normalization() const noexcept { return normalization_; }
  /// The layers in buffer order: the state's layer, the joint layer (W2 acting on [features; action]), the output.
  [[nodiscard]] std::array<DenseLayer, 3> layers() const noexcept { return {first_, second_, output_}; }
  [[nodiscard]] VectorMap<S> parameters() noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] ConstVectorMap<S> parameters() const noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] VectorMap<S> gradients() noexcept { return {gradients_.data(), gradients_.size()}; }
  [[nodiscard]] ConstVectorMap<S> gradients() const noexcept { return {gradients_.data(), gradients_.size()}; }
  void zero_gradients() noexcept { gradients_.setZero(); }

  /// L2 weight decay (baselines' critic_l2_reg): adds coefficient · W to the gradients of the two hidden
  /// layers' weights, W1 and all of W2 (state and action columns), and with `include_output` of the output
  /// layer's weights w3 too; biases and layer norms are not decayed. It is the gradient of
  /// coefficient · weight_penalty(include_output).
  void add_weight_decay(S coefficient, bool include_output = false) {
    first_.weights(g()) += coefficient * first_.weights(p());
    second_.weights(g()) += coefficient * second_.weights(p());
    if (include_output) output_.weights(g()) += coefficient * output_.weights(p());
  }

  /// ½ (‖W1‖² + ‖W2‖²) (+ ½‖w3‖² with `include_output`), the penalty whose gradient add_weight_decay adds.
  [[nodiscard]] double weight_penalty(bool include_output = false) const {
    double penalty = first_.weights(p()).template cast<double>().squaredNorm() +
                     second_.weights(p()).template cast<double>().squaredNorm();
    if (include_output) penalty += output_.weights(p()).template cast<double>().squaredNorm();
    return 0.5 * penalty;
  }

  /// Training forward pass: Q for each column of (observations, actions), as a `1 x batch` matrix.
  template <class DerivedS, class DerivedA>
  const Matrix<S>& forward(const Eigen::MatrixBase<DerivedS>& observations,
                           const Eigen::MatrixBase<DerivedA>& actions) {
    check(observations.rows(), actions.rows(), observations.cols(), actions.cols(), "Critic::forward");
    observations_ = observations;
    actions_ = actions;
    features_.resize(first_.outputs, observations.cols());
    detail::dense_forward(first_, p(), observations_, features_, scratch_, first_.layer_norm ? &first_norm_ : nullptr);
    hidden_.resize(second_.outputs, observations.cols());
    detail::multiply(hidden_, state_weights(), features_, scratch_);
    detail::multiply_add(hidden_, action_weights(), actions_, scratch_);
    hidden_.colwise() += second_.bias(p());
    if (second_.layer_norm) detail::layer_norm_forward(hidden_, second_.gain(p()), second_.shift(p()), &second_norm_);
    detail::activate(Activation::relu, hidden_);
    q_.resize(1, observations.cols());
    detail::dense_forward(output_, p(), hidden_, q_, scratch_);
    return q_;
  }

  /// Backward for the last forward with dq = dL/dQ (`1 x batch`): adds dL/dθ to gradients().
  template <class Derived>
  void backward(const Eigen::MatrixBase<Derived>& dq) {
    hidden_delta(dq, true);
    const Index batch = q_.cols();
    detail::multiply_add(output_.weights(g()), dq, hidden_.transpose(), scratch_);
    output_.bias(g())(0) += dq.sum();
    auto w2 = second_.weights(g());
    detail::multiply_add(w2.leftCols(first_.outputs), hidden_delta_, features_.transpose(), scratch_);
    detail::multiply_add(w2.rightCols(action_size_), hidden_delta_, actions_.transpose(), scratch_);
    second_.bias(g()).noalias() += hidden_delta_.rowwise().sum();
    features_delta_.resize(first_.outputs, batch);
    detail::multiply(features_delta_, state_weights().transpose(), hidden_delta_, scratch_);
    detail::multiply_derivative(Activation::relu, features_delta_, features_);
    if (first_.layer_norm) {
      detail::layer_norm_parameter_gradients(features_delta_, first_norm_, first_.gain(g()), first_.shift(g()));
      detail::layer_norm_input_gradient(features_delta_, first_norm_, first_.gain(p()));
    }
    detail::multiply_add(first_.weights(g()), features_delta_, observations_.transpose(), scratch_);
    first_.bias(g()).noalias() += features_delta_.rowwise().sum();
  }

  /// dL/d(action) for the last forward with dq = dL/dQ, without touching the parameter gradients:
  /// the actor update needs only this (thesis Algorithm 1: ∇_a Q(s, a)).
  template <class Derived>
  const Matrix<S>& action_gradient(const Eigen::MatrixBase<Derived>& dq) {
    hidden_delta(dq, false);
    action_gradient_.resize(action_size_, q_.cols());
    detail::multiply(action_gradient_, action_weights().transpose(), hidden_delta_, scratch_);
    return action_gradient_;
  }

  /// Inference: Q for each column of (observations, actions), `1 x batch`, computed in `workspace`.
  template <class DerivedS, class DerivedA>
  const Matrix<S>& predict(const Eigen::MatrixBase<DerivedS>& observations,
                           const Eigen::MatrixBase<DerivedA>& actions, Workspace& workspace) const {
    check(observations.rows(), actions.rows(), observations.cols(), actions.cols(), "Critic::predict");
    return predict_heads(observations, actions, 1, workspace);
  }

  /// Q for `heads` actions per state: `actions` is `act x (heads·batch)`, column i·heads + m being action m of
  /// state i. Returns a `heads x batch` matrix. The state's path (first layer and its share of the second) is
  /// computed once per state, not once per action, which makes the Eq. 4.2 mean over heads cheap.
  template <class DerivedS, class DerivedA>
  const Matrix<S>& predict_heads(const Eigen::MatrixBase<DerivedS>& observations,
                                 const Eigen::MatrixBase<DerivedA>& actions, int heads,
                                 Workspace& workspace) const {
    const Index batch = observations.cols();
    check(observations.rows(), actions.rows(), batch * heads, actions.cols(), "Critic::predict_heads");
    workspace.features.resize(first_.outputs, batch);
    detail::dense_forward(first_, p(), observations, workspace.features, workspace.scratch);
    workspace.base.resize(second_.outputs, batch);
    detail::multiply(workspace.base, state_weights(), workspace.features, workspace.scratch);
    workspace.base.colwise() += second_.bias(p());
    workspace.hidden.resize(second_.outputs, batch * heads);
    detail::multiply(workspace.hidden, action_weights(), actions, workspace.scratch);
    for (Index i = 0; i < batch; ++i) {
      workspace.hidden.middleCols(i * heads, heads).colwise() += workspace.base.col(i);
    }
    // Each column of hidden is now the whole W2 [f_i; a] + b2 of one (state, head) pair: normalise it as forward does.
    if (second_.layer_norm) detail::layer_norm_forward(workspace.hidden, second_.gain(p()), second_.shift(p()));
    detail::activate(Activation::relu, workspace.hidden);
    workspace.q.resize(1, batch * heads);
    detail::dense_forward(output_, p(), workspace.hidden, workspace.q, workspace.scratch);
    workspace.q.resize(heads, batch);  // same storage: column-major (1, i·heads + m) is (m, i)
    return workspace.q;
  }

private:
  [[nodiscard]] const S* p() const noexcept { return parameters_.data(); }
  [[nodiscard]] S* g() noexcept { return gradients_.data(); }
  [[nodiscard]] auto state_weights() const { return second_.weights(p()).leftCols(first_.outputs); }
  [[nodiscard]] auto action_weights() const { return second_.weights(p()).rightCols(action_size_); }

  void check(Index observation_rows, Index action_rows, Index observation_cols, Index action_cols,
             const char* where) const {
    if (observation_rows != observation_size_) {
      fail(where, "observations have ", observation_rows, " rows, the critic takes ", observation_size_);
    }
    if (action_rows != action_size_) {
      fail(where, "actions have ", action_rows, " rows, the critic takes ", action_size_);
    }
    if (observation_cols != action_cols) {
      fail(where, "expected ", observation_cols, " action columns, got ", action_cols);
    }
  }

  // hidden_delta_ ← dL/d(W2 [f; a] + b2) for dq; with `parameters`, also adds the second layer norm's gradients.
  template <class Derived>
  void hidden_delta(const Eigen::MatrixBase<Derived>& dq, bool parameters) {
    if (dq.rows() != 1 || dq.cols() != q_.cols()) {
      fail("Critic::backward", "dq is ", dq.rows(), "x", dq.cols(), ", the last forward gave 1x", q_.cols());
    }
    hidden_delta_.resize(second_.outputs, q_.cols());
    detail::multiply(hidden_delta_, output_.weights(p()).transpose(), dq, scratch_);
    detail::multiply_derivative(Activation::relu, hidden_delta_, hidden_);
    if (second_.layer_norm) {
      if (parameters) {
        detail::layer_norm_parameter_gradients(hidden_delta_, second_norm_, second_.gain(g()), second_.shift(g()));
      }
      detail::layer_norm_input_gradient(hidden_delta_, second_norm_, second_.gain(p()));
    }
  }

  Index observation_size_ = 0;
  Index action_size_ = 0;
  HiddenNormalization normalization_ = HiddenNormalization::none;
  DenseLayer first_, second_, output_;
  Vector<S> parameters_;
  Vector<S> gradients_;
  // Training tape of the last forward.
  Matrix<S> observations_, actions_, features_, hidden_, q_;
  Matrix<S> hidden_delta_, features_delta_, action_gradient_;
  detail::LayerNormTape<S> first_norm_, second_norm_;  // ẑ and 1/σ of the hidden layer norms (when on)
  detail::GemmScratch<S> scratch_;  // packing memory of the training products (nn/gemm.hpp)
};

}  // namespace mapg
