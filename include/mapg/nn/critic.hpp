#pragma once
// The action-value network Q(s, a): dense ReLU layers over the state, the action joining one of them, and a linear
// output, in one flat buffer. The thesis's critic (§5.2.1) joins the action to the first layer's output; TD3's
// and CleanRL's join it at the input. Options: layer norm in every hidden layer, Glorot initialisation, and L2
// weight decay of the hidden weights.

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

/// Q(s, a) over batches (columns are samples): hidden layers h_l = relu(W_l x_l + b_l), l = 0 … H−1, where x_0 = s
/// and x_l = h_{l−1}, except that the layer `action_layer` takes [x_l; a]; then Q = wᵀ h_{H−1} + b. The joining
/// layer's W is one `width x (inputs + act)` matrix whose first columns act on x_l and whose last act columns act
/// on the action, so the concatenation is never materialised. `hidden = {64, 64}` with `action_layer = 1` is the
/// thesis's critic; `action_layer = 0` is Q([s; a]). With HiddenNormalization::layer_norm every hidden layer is
/// relu(LN(·)), the joining one normalising its whole W [x; a] + b (baselines' DDPG critic).
template <Scalar S>
class Critic {
public:
  using Scalar = S;

  /// Buffers of one inference pass (no backward), reusable across calls of the same batch size.
  struct Workspace {
    std::vector<Matrix<S>> hidden;   ///< each hidden layer's output
    Matrix<S> state_part;            ///< W_state x + b of the joining layer, once per state
    Matrix<S> q;
    detail::GemmScratch<S> scratch;  ///< packing memory of the products (nn/gemm.hpp)
  };

  Critic() = default;
  Critic(Index observation_size, Index action_size, std::span<const Index> hidden,
         HiddenNormalization normalization = HiddenNormalization::none, Index action_layer = 1)
      : observation_size_(observation_size),
        action_size_(action_size),
        action_layer_(action_layer),
        normalization_(normalization) {
    require(observation_size > 0, "Critic", "observation size must be positive", observation_size);
    require(action_size > 0, "Critic", "action size must be positive", action_size);
    require(!hidden.empty(), "Critic", "needs at least one hidden layer; widths given", hidden.size());
    for (const Index width : hidden) require(width > 0, "Critic", "every hidden width must be positive", width);
    const auto count = static_cast<Index>(hidden.size());
    if (action_layer < 0 || action_layer >= count) {
      fail("Critic", "the action joins hidden layer ", action_layer, ", but the critic has ", count,
           " hidden layers (0 to ", count - 1, ")");
    }
    const bool norm = normalization == HiddenNormalization::layer_norm;
    Index offset = 0;
    Index previous = observation_size;
    for (Index l = 0; l < count; ++l) {
      const Index inputs = previous + (l == action_layer ? action_size : 0);
      const Index width = hidden[static_cast<std::size_t>(l)];
      layers_.push_back(DenseLayer{inputs, width, offset, Activation::relu, norm});
      offset += layers_.back().parameter_count();
      previous = width;
    }
    layers_.push_back(DenseLayer{previous, 1, offset, Activation::linear});
    offset += layers_.back().parameter_count();
    parameters_ = Vector<S>::Zero(offset);
    gradients_ = Vector<S>::Zero(offset);
    for (const DenseLayer& layer : layers_) detail::reset_layer_norm(layer, parameters_.data());
    hidden_.resize(hidden.size());
    deltas_.resize(hidden.size());
    norms_.resize(hidden.size());
  }

  Critic(Index observation_size, Index action_size, std::initializer_list<Index> hidden = {64, 64},
         HiddenNormalization normalization = HiddenNormalization::none, Index action_layer = 1)
      : Critic(observation_size, action_size, std::span<const Index>(hidden.begin(), hidden.size()), normalization,
               action_layer) {}

  /// Draws the parameters under `scheme` (nn/initialization.hpp); the default is the DDPG paper's: hidden layers
  /// U(±1/√fan_in), the output layer U(±output_scale). The joining layer's fan-in counts the action.
  void initialize(Rng& rng, double output_scale = 3e-3, Initialization scheme = Initialization::fan_in) {
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      detail::initialize_layer(layers_[l], parameters_.data(), l + 1 == layers_.size(), output_scale, scheme, rng);
    }
  }

  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] Index parameter_count() const noexcept { return parameters_.size(); }
  /// The hidden layer the action joins (0: the input, Q([s; a])).
  [[nodiscard]] Index action_layer() const noexcept { return action_layer_; }
  [[nodiscard]] HiddenNormalization normalization() const noexcept { return normalization_; }
  /// The layers in buffer order: the hidden layers (the joining one's W acting on [x; action]), then the output.
  [[nodiscard]] std::span<const DenseLayer> layers() const noexcept { return layers_; }
  [[nodiscard]] VectorMap<S> parameters() noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] ConstVectorMap<S> parameters() const noexcept { return {parameters_.data(), parameters_.size()}; }
  [[nodiscard]] VectorMap<S> gradients() noexcept { return {gradients_.data(), gradients_.size()}; }
  [[nodiscard]] ConstVectorMap<S> gradients() const noexcept { return {gradients_.data(), gradients_.size()}; }
  void zero_gradients() noexcept { gradients_.setZero(); }

  /// L2 weight decay (baselines' critic_l2_reg): adds coefficient · W to the gradients of every hidden layer's
  /// weights (the joining layer's state and action columns alike), and with `include_output` of the output
  /// layer's weights too; biases and layer norms are not decayed. It is the gradient of
  /// coefficient · weight_penalty(include_output).
  void add_weight_decay(S coefficient, bool include_output = false) {
    for (std::size_t l = 0; l < decayed(include_output); ++l) {
      layers_[l].weights(g()) += coefficient * layers_[l].weights(p());
    }
  }

  /// ½ Σ ‖W_l‖² over the hidden layers (and the output layer with `include_output`), the penalty whose gradient
  /// add_weight_decay adds.
  [[nodiscard]] double weight_penalty(bool include_output = false) const {
    double penalty = 0;
    for (std::size_t l = 0; l < decayed(include_output); ++l) {
      penalty += layers_[l].weights(p()).template cast<double>().squaredNorm();
    }
    return 0.5 * penalty;
  }

  /// Training forward pass: Q for each column of (observations, actions), as a `1 x batch` matrix.
  template <class DerivedS, class DerivedA>
  const Matrix<S>& forward(const Eigen::MatrixBase<DerivedS>& observations,
                           const Eigen::MatrixBase<DerivedA>& actions) {
    check(observations.rows(), actions.rows(), observations.cols(), actions.cols(), "Critic::forward");
    observations_ = observations;
    actions_ = actions;
    const Index batch = observations.cols();
    for (std::size_t l = 0; l < hidden_.size(); ++l) {
      const DenseLayer& layer = layers_[l];
      const Matrix<S>& input = l == 0 ? observations_ : hidden_[l - 1];
      Matrix<S>& h = hidden_[l];
      h.resize(layer.outputs, batch);
      detail::LayerNormTape<S>* tape = layer.layer_norm ? &norms_[l] : nullptr;
      if (joins(l)) {
        detail::multiply(h, state_weights(), input, scratch_);
        detail::multiply_add(h, action_weights(), actions_, scratch_);
        h.colwise() += layer.bias(p());
        if (layer.layer_norm) detail::layer_norm_forward(h, layer.gain(p()), layer.shift(p()), tape);
        detail::activate(Activation::relu, h);
      } else {
        detail::dense_forward(layer, p(), input, h, scratch_, tape);
      }
    }
    q_.resize(1, batch);
    detail::dense_forward(output(), p(), hidden_.back(), q_, scratch_);
    return q_;
  }

  /// Backward for the last forward with dq = dL/dQ (`1 x batch`): adds dL/dθ to gradients().
  template <class Derived>
  void backward(const Eigen::MatrixBase<Derived>& dq) {
    propagate(dq, 0, true);
    detail::multiply_add(output().weights(g()), dq, hidden_.back().transpose(), scratch_);
    output().bias(g())(0) += dq.sum();
    for (std::size_t l = hidden_.size(); l-- > 0;) {
      const DenseLayer& layer = layers_[l];
      const Matrix<S>& delta = deltas_[l];
      const Matrix<S>& input = l == 0 ? observations_ : hidden_[l - 1];
      auto w = layer.weights(g());
      if (joins(l)) {
        detail::multiply_add(w.leftCols(layer.inputs - action_size_), delta, input.transpose(), scratch_);
        detail::multiply_add(w.rightCols(action_size_), delta, actions_.transpose(), scratch_);
      } else {
        detail::multiply_add(w, delta, input.transpose(), scratch_);
      }
      layer.bias(g()).noalias() += delta.rowwise().sum();
    }
  }

  /// dL/d(action) for the last forward with dq = dL/dQ, without touching the parameter gradients:
  /// the actor update needs only this (thesis Algorithm 1: ∇_a Q(s, a)).
  template <class Derived>
  const Matrix<S>& action_gradient(const Eigen::MatrixBase<Derived>& dq) {
    propagate(dq, action_layer_, false);
    action_gradient_.resize(action_size_, q_.cols());
    detail::multiply(action_gradient_, action_weights().transpose(), deltas_[joining()], scratch_);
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
  /// state i. Returns a `heads x batch` matrix. The state's path (the layers before the action joins, and the
  /// joining layer's state part) is computed once per state, not once per action, which makes the Eq. 4.2 mean
  /// over heads cheap.
  template <class DerivedS, class DerivedA>
  const Matrix<S>& predict_heads(const Eigen::MatrixBase<DerivedS>& observations,
                                 const Eigen::MatrixBase<DerivedA>& actions, int heads,
                                 Workspace& workspace) const {
    const Index batch = observations.cols();
    check(observations.rows(), actions.rows(), batch * heads, actions.cols(), "Critic::predict_heads");
    workspace.hidden.resize(hidden_.size());
    const std::size_t join = joining();
    for (std::size_t l = 0; l < join; ++l) {
      Matrix<S>& h = workspace.hidden[l];
      h.resize(layers_[l].outputs, batch);
      if (l == 0) {
        detail::dense_forward(layers_[l], p(), observations, h, workspace.scratch);
      } else {
        detail::dense_forward(layers_[l], p(), workspace.hidden[l - 1], h, workspace.scratch);
      }
    }
    const DenseLayer& joint = layers_[join];
    workspace.state_part.resize(joint.outputs, batch);
    if (join == 0) {
      detail::multiply(workspace.state_part, state_weights(), observations, workspace.scratch);
    } else {
      detail::multiply(workspace.state_part, state_weights(), workspace.hidden[join - 1], workspace.scratch);
    }
    workspace.state_part.colwise() += joint.bias(p());
    Matrix<S>& h = workspace.hidden[join];
    h.resize(joint.outputs, batch * heads);
    detail::multiply(h, action_weights(), actions, workspace.scratch);
    for (Index i = 0; i < batch; ++i) h.middleCols(i * heads, heads).colwise() += workspace.state_part.col(i);
    // Each column of h is now the whole W [x_i; a] + b of one (state, head) pair: normalise it as forward does.
    if (joint.layer_norm) detail::layer_norm_forward(h, joint.gain(p()), joint.shift(p()));
    detail::activate(Activation::relu, h);
    for (std::size_t l = join + 1; l < hidden_.size(); ++l) {
      workspace.hidden[l].resize(layers_[l].outputs, batch * heads);
      detail::dense_forward(layers_[l], p(), workspace.hidden[l - 1], workspace.hidden[l], workspace.scratch);
    }
    workspace.q.resize(1, batch * heads);
    detail::dense_forward(output(), p(), workspace.hidden.back(), workspace.q, workspace.scratch);
    workspace.q.resize(heads, batch);  // same storage: column-major (1, i·heads + m) is (m, i)
    return workspace.q;
  }

private:
  [[nodiscard]] const S* p() const noexcept { return parameters_.data(); }
  [[nodiscard]] S* g() noexcept { return gradients_.data(); }
  [[nodiscard]] const DenseLayer& output() const noexcept { return layers_.back(); }
  [[nodiscard]] std::size_t joining() const noexcept { return static_cast<std::size_t>(action_layer_); }
  [[nodiscard]] bool joins(std::size_t l) const noexcept { return l == joining(); }
  [[nodiscard]] std::size_t decayed(bool include_output) const noexcept {
    return include_output ? layers_.size() : hidden_.size();
  }
  // The joining layer's weights on its state-path input and on the action.
  [[nodiscard]] auto state_weights() const {
    const DenseLayer& joint = layers_[joining()];
    return joint.weights(p()).leftCols(joint.inputs - action_size_);
  }
  [[nodiscard]] auto action_weights() const { return layers_[joining()].weights(p()).rightCols(action_size_); }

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

  // deltas_[l] ← dL/d(W_l x_l + b_l) for dq, for the hidden layers from the last down to `lowest`; with
  // `parameters`, also adds their layer norms' gradients.
  template <class Derived>
  void propagate(const Eigen::MatrixBase<Derived>& dq, Index lowest, bool parameters) {
    if (dq.rows() != 1 || dq.cols() != q_.cols()) {
      fail("Critic::backward", "dq is ", dq.rows(), "x", dq.cols(), ", the last forward gave 1x", q_.cols());
    }
    const Index batch = q_.cols();
    for (std::size_t l = hidden_.size(); l-- > static_cast<std::size_t>(lowest);) {
      const DenseLayer& layer = layers_[l];
      Matrix<S>& delta = deltas_[l];
      delta.resize(layer.outputs, batch);
      if (l + 1 == hidden_.size()) {
        detail::multiply(delta, output().weights(p()).transpose(), dq, scratch_);
      } else {
        const DenseLayer& above = layers_[l + 1];
        const Index state_inputs = above.inputs - (joins(l + 1) ? action_size_ : 0);
        detail::multiply(delta, above.weights(p()).leftCols(state_inputs).transpose(), deltas_[l + 1], scratch_);
      }
      detail::multiply_derivative(Activation::relu, delta, hidden_[l]);
      if (layer.layer_norm) {
        if (parameters) detail::layer_norm_parameter_gradients(delta, norms_[l], layer.gain(g()), layer.shift(g()));
        detail::layer_norm_input_gradient(delta, norms_[l], layer.gain(p()));
      }
    }
  }

  Index observation_size_ = 0;
  Index action_size_ = 0;
  Index action_layer_ = 1;
  HiddenNormalization normalization_ = HiddenNormalization::none;
  std::vector<DenseLayer> layers_;  // the hidden layers, then the output layer
  Vector<S> parameters_;
  Vector<S> gradients_;
  // Training tape of the last forward.
  Matrix<S> observations_, actions_, q_;
  std::vector<Matrix<S>> hidden_, deltas_;       // per hidden layer: its output, and dL/d(its W x + b)
  std::vector<detail::LayerNormTape<S>> norms_;  // ẑ and 1/σ of each hidden layer norm (when on)
  Matrix<S> action_gradient_;
  detail::GemmScratch<S> scratch_;  // packing memory of the training products (nn/gemm.hpp)
};

}  // namespace mapg
