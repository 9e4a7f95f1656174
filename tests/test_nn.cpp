// Networks: finite-difference gradient checks (double) for every layer kind, the MLP, the critic's parameter and
// action gradients at every depth and action layer, its weight decay and the multi-head mask; the initialisation
// schemes against the engine's draws; Adam and the soft target update by hand. Layer norm: test_layer_norm.cpp.

#include <mapg/nn/adam.hpp>
#include <mapg/nn/critic.hpp>
#include <mapg/nn/initialization.hpp>
#include <mapg/nn/mlp.hpp>
#include <mapg/nn/multi_head.hpp>

#include <catch2/catch.hpp>

#include "finite_differences.hpp"
#include "random_matrix.hpp"

#include <cmath>
#include <functional>
#include <span>
#include <vector>

namespace {

using Mat = mapg::Matrix<double>;
using Vec = mapg::Vector<double>;

// Central differences of `loss` with respect to every entry of `x` (changed in place and restored).
template <class Derived>
Vec numeric_gradient(Eigen::MatrixBase<Derived>& x, const std::function<double()>& loss, double h = 1e-6) {
  Vec grad(x.size());
  for (mapg::Index i = 0; i < x.size(); ++i) {
    const double saved = x.derived().data()[i];
    x.derived().data()[i] = saved + h;
    const double plus = loss();
    x.derived().data()[i] = saved - h;
    const double minus = loss();
    x.derived().data()[i] = saved;
    grad[i] = (plus - minus) / (2 * h);
  }
  return grad;
}

double relative_error(const Vec& a, const Vec& b) {
  return (a - b).norm() / std::max(1e-12, a.norm() + b.norm());
}

// Checks the MLP's parameter and input gradients of L = Σ weights ⊙ net(x) against central differences, within
// `tolerance`, from zeroed gradient buffers; returns the parameter gradient for the checks that build on it.
Vec check_mlp_gradients(mapg::Mlp<double>& net, Mat& x, const Mat& weights, double tolerance) {
  auto loss = [&] {
    mapg::Mlp<double>::Workspace ws;
    return net.predict(x, ws).cwiseProduct(weights).sum();
  };

  net.zero_gradients();
  net.forward(x);
  const Vec input_grad = Eigen::Map<const Vec>(net.backward(weights).data(), x.size());
  const Vec param_grad = net.gradients();
  auto params = net.parameters();
  CHECK(relative_error(param_grad, numeric_gradient(params, loss)) < tolerance);
  CHECK(relative_error(input_grad, numeric_gradient(x, loss)) < tolerance);
  return param_grad;
}

// The DDPG paper's initialisation drawn straight from the engine: per layer, W in storage order then b, each
// U(±1/√fan_in) in hidden layers and U(±output_scale) in the last; layer norms at gain 1, shift 0.
Vec expected_fan_in(std::span<const mapg::DenseLayer> layers, mapg::Index count, double output_scale, mapg::Rng rng) {
  Vec expected(count);
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const mapg::DenseLayer& layer = layers[l];
    const double scale = l + 1 == layers.size() ? output_scale : 1 / std::sqrt(static_cast<double>(layer.inputs));
    auto w = layer.weights(expected.data());
    for (mapg::Index i = 0; i < w.size(); ++i) w.data()[i] = mapg::uniform(rng, -scale, scale);
    auto b = layer.bias(expected.data());
    for (mapg::Index i = 0; i < b.size(); ++i) b[i] = mapg::uniform(rng, -scale, scale);
    if (layer.layer_norm) {
      layer.gain(expected.data()).setOnes();
      layer.shift(expected.data()).setZero();
    }
  }
  return expected;
}

// Glorot initialisation's shape: hidden weights within ±√(6/(fan_in + fan_out)) and spreading over most of it,
// output weights within ±output_scale likewise, every bias 0, layer norms at gain 1, shift 0.
void check_glorot(std::span<const mapg::DenseLayer> layers, const double* params, double output_scale) {
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const mapg::DenseLayer& layer = layers[l];
    INFO("layer " << l);
    const bool output = l + 1 == layers.size();
    const double bound = output ? output_scale : std::sqrt(6.0 / static_cast<double>(layer.inputs + layer.outputs));
    const double largest = layer.weights(params).cwiseAbs().maxCoeff();
    CHECK(largest <= bound);
    CHECK(largest > 0.8 * bound);
    CHECK(layer.bias(params).cwiseAbs().maxCoeff() == 0.0);
    if (layer.layer_norm) {
      CHECK(layer.gain(params) == Vec::Ones(layer.outputs));
      CHECK(layer.shift(params) == Vec::Zero(layer.outputs));
    }
  }
}

}  // namespace

TEST_CASE("Initialization's setting names", "[nn]") {
  constexpr auto choices = setting_choices(mapg::Initialization{});
  STATIC_REQUIRE(choices[0].first == mapg::Initialization::fan_in);
  STATIC_REQUIRE(choices[0].second == "fan_in");
  STATIC_REQUIRE(choices[1].first == mapg::Initialization::glorot);
  STATIC_REQUIRE(choices[1].second == "glorot");
  STATIC_REQUIRE(mapg::NamedEnum<mapg::Initialization>);
  CHECK(mapg::to_string(mapg::Initialization::glorot) == "glorot");
}

TEST_CASE("the default initialisation is the DDPG paper's, drawn as before", "[nn]") {
  const auto normalization = GENERATE(mapg::HiddenNormalization::none, mapg::HiddenNormalization::layer_norm);
  INFO("normalization " << mapg::to_string(normalization));
  SECTION("MLP") {
    mapg::Mlp<double> net(5, {8, 7, 3}, mapg::Activation::relu, mapg::Activation::tanh, normalization);
    mapg::Rng rng(31);
    const Vec expected = expected_fan_in(net.layers(), net.parameter_count(), 0.25, rng);
    net.initialize(rng, 0.25);
    CHECK(Vec(net.parameters()) == expected);
    // The same draws as a network built and initialised without the new arguments, engine state included.
    mapg::Mlp<double> plain(5, {8, 7, 3}, mapg::Activation::relu, mapg::Activation::tanh);
    mapg::Rng plain_rng(31);
    plain.initialize(plain_rng, 0.25);
    CHECK(plain_rng == rng);
    for (std::size_t l = 0; l < 3; ++l) {
      CHECK(net.weights(l) == plain.weights(l));
      CHECK(net.bias(l) == plain.bias(l));
    }
    if (normalization == mapg::HiddenNormalization::none) {
      CHECK(Vec(net.parameters()) == Vec(plain.parameters()));
    }
  }
  SECTION("critic: the second layer's fan-in counts the action") {
    mapg::Critic<double> critic(4, 2, {6, 5}, normalization);
    mapg::Rng rng(32);
    const Vec expected = expected_fan_in(critic.layers(), critic.parameter_count(), 0.25, rng);
    critic.initialize(rng, 0.25, mapg::Initialization::fan_in);
    CHECK(Vec(critic.parameters()) == expected);
    CHECK(critic.layers()[1].inputs == 6 + 2);
    mapg::Critic<double> plain(4, 2, {6, 5});
    mapg::Rng plain_rng(32);
    plain.initialize(plain_rng, 0.25);
    CHECK(plain_rng == rng);
    const auto layers = critic.layers(), old = plain.layers();
    for (std::size_t l = 0; l < layers.size(); ++l) {
      CHECK(layers[l].weights(critic.parameters().data()) == old[l].weights(plain.parameters().data()));
      CHECK(layers[l].bias(critic.parameters().data()) == old[l].bias(plain.parameters().data()));
    }
  }
}

TEST_CASE("Glorot initialisation: hidden weights within sqrt(6/(fan_in+fan_out)), every bias zero",
          "[nn]") {
  const auto normalization = GENERATE(mapg::HiddenNormalization::none, mapg::HiddenNormalization::layer_norm);
  INFO("normalization " << mapg::to_string(normalization));
  mapg::Rng rng(33);
  SECTION("MLP") {
    mapg::Mlp<double> net(10, {40, 30, 6}, mapg::Activation::relu, mapg::Activation::tanh, normalization);
    net.initialize(rng, 3e-3, mapg::Initialization::glorot);
    check_glorot(net.layers(), net.parameters().data(), 3e-3);
  }
  SECTION("critic: the second layer's fan-in counts the action") {
    mapg::Critic<double> critic(10, 4, {40, 30}, normalization);
    critic.initialize(rng, 3e-3, mapg::Initialization::glorot);
    const auto layers = critic.layers();
    check_glorot(layers, critic.parameters().data(), 3e-3);
    // W2 acts on [features; action]: its bound is √(6/(40 + 4 + 30)).
    const double largest = layers[1].weights(critic.parameters().data()).cwiseAbs().maxCoeff();
    CHECK(largest <= std::sqrt(6.0 / 74));
  }
}

TEST_CASE("critic weight decay is the gradient of coefficient times weight_penalty", "[nn]") {
  const auto normalization = GENERATE(mapg::HiddenNormalization::none, mapg::HiddenNormalization::layer_norm);
  INFO("normalization " << mapg::to_string(normalization));
  mapg::Rng rng(34);
  mapg::Critic<double> critic(4, 2, {6, 5}, normalization);
  critic.initialize(rng, 0.7);
  const auto layers = critic.layers();
  const double* params = critic.parameters().data();
  const double by_hand = 0.5 * (layers[0].weights(params).squaredNorm() + layers[1].weights(params).squaredNorm());
  CHECK(critic.weight_penalty() == Approx(by_hand).epsilon(1e-15));
  CHECK(by_hand > 0.0);

  const double coefficient = 0.01;
  critic.zero_gradients();
  critic.add_weight_decay(coefficient);
  const Vec decay = critic.gradients();
  check_gradients(critic.parameters(), decay, [&] { return coefficient * critic.weight_penalty(); });
  // Only W1 and both blocks of W2: the biases, the layer norms and the output layer get nothing.
  double* gradients = critic.gradients().data();
  for (const mapg::DenseLayer& layer : layers) {
    CHECK(layer.bias(gradients).cwiseAbs().maxCoeff() == 0.0);
    if (layer.layer_norm) {
      CHECK(layer.gain(gradients).cwiseAbs().maxCoeff() == 0.0);
      CHECK(layer.shift(gradients).cwiseAbs().maxCoeff() == 0.0);
    }
  }
  CHECK(layers[2].weights(gradients).cwiseAbs().maxCoeff() == 0.0);
  CHECK(layers[1].weights(gradients).rightCols(2) == coefficient * layers[1].weights(params).rightCols(2));

  SECTION("it adds to what backward left") {
    Mat s = random_matrix(4, 3, rng, 1.0), a = random_matrix(2, 3, rng, 1.0);
    critic.zero_gradients();
    critic.forward(s, a);
    critic.backward(Mat::Ones(1, 3));
    const Vec backward = critic.gradients();
    critic.add_weight_decay(coefficient);
    CHECK(relative_error(Vec(critic.gradients()), backward + decay) < 1e-15);
  }
  SECTION("with include_output, the output layer's weights too (not its bias)") {
    const double with_output = by_hand + 0.5 * layers[2].weights(params).squaredNorm();
    CHECK(critic.weight_penalty(true) == Approx(with_output).epsilon(1e-15));
    critic.zero_gradients();
    critic.add_weight_decay(coefficient, true);
    const Vec all = critic.gradients();
    check_gradients(critic.parameters(), all, [&] { return coefficient * critic.weight_penalty(true); });
    CHECK(layers[2].weights(critic.gradients().data()) == coefficient * layers[2].weights(params));
    CHECK(layers[2].bias(critic.gradients().data()).cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("each dense layer kind matches finite differences", "[nn]") {
  const auto activation = GENERATE(mapg::Activation::linear, mapg::Activation::relu, mapg::Activation::tanh);
  INFO("activation " << mapg::to_string(activation));
  mapg::Rng rng(7);
  mapg::Mlp<double> layer(4, {3}, activation, activation);
  layer.initialize(rng, 0.8);
  Mat x = random_matrix(4, 5, rng, 1.0);
  const Mat weights = random_matrix(3, 5, rng, 1.0);  // L = Σ weights ⊙ y
  check_mlp_gradients(layer, x, weights, 1e-7);
}

TEST_CASE("MLP gradients match finite differences and accumulate", "[nn]") {
  mapg::Rng rng(11);
  mapg::Mlp<double> net(5, {8, 7, 3}, mapg::Activation::relu, mapg::Activation::tanh);
  net.initialize(rng, 0.5);
  REQUIRE(net.parameter_count() == (5 * 8 + 8) + (8 * 7 + 7) + (7 * 3 + 3));
  Mat x = random_matrix(5, 6, rng, 1.0);
  const Mat weights = random_matrix(3, 6, rng, 1.0);
  const Vec param_grad = check_mlp_gradients(net, x, weights, 1e-6);

  SECTION("backward adds to the gradient buffer; backward_parameters gives the same parameter gradient") {
    net.forward(x);
    net.backward_parameters(weights);
    CHECK(relative_error(Vec(net.gradients()), 2 * param_grad) < 1e-12);
  }
  SECTION("predict and forward agree") {
    mapg::Mlp<double>::Workspace ws;
    const Mat predicted = net.predict(x, ws);
    CHECK((net.forward(x) - predicted).norm() == 0.0);
  }
  SECTION("a wrong input size is an error naming both sizes") {
    CHECK_THROWS_WITH(net.forward(Mat::Zero(4, 2)), Catch::Contains("4 rows") && Catch::Contains("takes 5"));
  }
}

TEST_CASE("critic parameter and action gradients match finite differences, at every depth and action layer",
          "[nn]") {
  struct Shape {
    std::vector<mapg::Index> hidden;
    mapg::Index action_layer;
  };
  // The first is the thesis's critic; the others join the action elsewhere or have other depths.
  const std::vector<Shape> shapes{{{6, 5}, 1}, {{6}, 0}, {{6, 5}, 0}, {{6, 5, 4}, 0}, {{6, 5, 4}, 1}, {{6, 5, 4}, 2}};
  const auto index = GENERATE(range(std::size_t{0}, std::size_t{6}));
  const auto normalization = GENERATE(mapg::HiddenNormalization::none, mapg::HiddenNormalization::layer_norm);
  const Shape& shape = shapes[index];
  INFO(shape.hidden.size() << " hidden layers, the action joining layer " << shape.action_layer << ", normalization "
                           << mapg::to_string(normalization));
  mapg::Rng rng(41);
  mapg::Critic<double> critic(4, 2, shape.hidden, normalization, shape.action_layer);
  REQUIRE(critic.action_layer() == shape.action_layer);
  const auto layers = critic.layers();
  REQUIRE(layers.size() == shape.hidden.size() + 1);
  for (std::size_t l = 0; l < shape.hidden.size(); ++l) {
    const mapg::Index previous = l == 0 ? 4 : shape.hidden[l - 1];
    CHECK(layers[l].inputs == previous + (static_cast<mapg::Index>(l) == shape.action_layer ? 2 : 0));
    CHECK(layers[l].outputs == shape.hidden[l]);
  }
  CHECK(layers.back().inputs == shape.hidden.back());
  CHECK(layers.back().outputs == 1);
  if (index == 0 && normalization == mapg::HiddenNormalization::none) {
    REQUIRE(critic.parameter_count() == (4 * 6 + 6) + ((6 + 2) * 5 + 5) + (5 + 1));
  }
  critic.initialize(rng, 0.7);
  Mat s = random_matrix(4, 7, rng, 1.0);
  Mat a = random_matrix(2, 7, rng, 1.0);
  const Mat weights = random_matrix(1, 7, rng, 1.0);
  auto loss = [&] {
    mapg::Critic<double>::Workspace ws;
    return critic.predict(s, a, ws).cwiseProduct(weights).sum();
  };

  mapg::Critic<double>::Workspace inference;
  const Mat predicted = critic.predict(s, a, inference);
  critic.zero_gradients();
  CHECK((critic.forward(s, a) - predicted).norm() < 1e-12);
  critic.backward(weights);
  const Vec param_grad = critic.gradients();
  const Vec action_grad = Eigen::Map<const Vec>(critic.action_gradient(weights).data(), a.size());
  auto params = critic.parameters();
  CHECK(relative_error(param_grad, numeric_gradient(params, loss)) < 1e-6);
  CHECK(relative_error(action_grad, numeric_gradient(a, loss)) < 1e-6);
  CHECK(relative_error(Vec(critic.gradients()), param_grad) < 1e-15);  // action_gradient left them alone

  // M actions per state in one pass are M separate passes: the state's path is shared, not changed.
  const int heads = 3;
  const Mat actions = random_matrix(2, 7 * heads, rng, 1.0);  // column i·heads + m: action m of state i
  mapg::Critic<double>::Workspace ws;
  const Mat q = critic.predict_heads(s, actions, heads, ws);
  REQUIRE(q.rows() == heads);
  REQUIRE(q.cols() == 7);
  for (int m = 0; m < heads; ++m) {
    Mat head(2, 7);
    for (int i = 0; i < 7; ++i) head.col(i) = actions.col(i * heads + m);
    mapg::Critic<double>::Workspace single;
    CHECK((q.row(m) - critic.predict(s, head, single)).norm() < 1e-12);
  }
}

TEST_CASE("a critic whose action joins at the input is an MLP over [s; a]", "[nn]") {
  mapg::Rng rng(42);
  mapg::Critic<double> critic(4, 2, {6, 5}, mapg::HiddenNormalization::none, 0);
  critic.initialize(rng, 0.5);
  mapg::Mlp<double> mlp(6, {6, 5, 1}, mapg::Activation::relu, mapg::Activation::linear);
  REQUIRE(mlp.parameter_count() == critic.parameter_count());
  mlp.parameters() = critic.parameters();  // the same layout: W0's first 4 columns act on s, its last 2 on a
  const Mat s = random_matrix(4, 7, rng, 1.0);
  const Mat a = random_matrix(2, 7, rng, 1.0);
  Mat joined(6, 7);
  joined << s, a;
  const Mat weights = random_matrix(1, 7, rng, 1.0);
  CHECK((critic.forward(s, a) - mlp.forward(joined)).norm() < 1e-12);
  critic.zero_gradients();
  mlp.zero_gradients();
  critic.backward(weights);
  const Mat input_gradient = mlp.backward(weights);
  CHECK(relative_error(Vec(critic.gradients()), Vec(mlp.gradients())) < 1e-12);
  const Mat action_gradient = critic.action_gradient(weights);
  CHECK((action_gradient - input_gradient.bottomRows(2)).norm() < 1e-12);
}

TEST_CASE("a critic's shape is checked when it is built", "[nn]") {
  CHECK_THROWS_WITH((mapg::Critic<double>(4, 2, {6, 5}, mapg::HiddenNormalization::none, 2)),
                    "mapg: Critic: the action joins hidden layer 2, but the critic has 2 hidden layers (0 to 1)");
  CHECK_THROWS_WITH((mapg::Critic<double>(4, 2, {6}, mapg::HiddenNormalization::none, -1)),
                    Catch::Contains("the action joins hidden layer -1"));
  CHECK_THROWS_WITH((mapg::Critic<double>(4, 2, std::vector<mapg::Index>{})),
                    Catch::Contains("needs at least one hidden layer"));
  CHECK_THROWS_WITH((mapg::Critic<double>(4, 2, {6, 0})), Catch::Contains("every hidden width must be positive"));
}

TEST_CASE("multi-head mask: gradient reaches only the executed head's branch", "[nn]") {
  const int heads = 3;
  const mapg::Index act = 2;
  mapg::Rng rng(9);
  mapg::MultiHead layout(heads, act);
  mapg::Mlp<double> actor(4, {6, heads * act}, mapg::Activation::relu, mapg::Activation::tanh);
  actor.initialize(rng, 0.5);
  Mat x = random_matrix(4, 5, rng, 1.0);
  const Mat weights = random_matrix(act, 5, rng, 1.0);  // L = Σ_i weights_i · ρ_{j_i}(x_i)
  const std::vector<int> head{2, 0, 2, 2, 0};      // head 1 is never executed

  auto loss = [&] {
    mapg::Mlp<double>::Workspace ws;
    Mat selected(act, 5);
    layout.select(actor.predict(x, ws), head, selected);
    return selected.cwiseProduct(weights).sum();
  };
  actor.zero_gradients();
  const Mat stacked = actor.forward(x);
  Mat selected(act, 5);
  layout.select(stacked, head, selected);
  for (int i = 0; i < 5; ++i) CHECK(selected.col(i) == stacked.col(i).segment(head[i] * act, act));
  Mat stacked_grad(heads * act, 5);
  layout.scatter(weights, head, stacked_grad);
  actor.backward_parameters(stacked_grad);
  auto params = actor.parameters();
  CHECK(relative_error(Vec(actor.gradients()), numeric_gradient(params, loss)) < 1e-6);

  // Head 1's rows of the last layer (weights and bias) got exactly zero; heads 0 and 2 did not.
  const auto w_grad = actor.weight_gradients(1);
  const auto b_grad = actor.bias_gradients(1);
  CHECK(w_grad.middleRows(1 * act, act).cwiseAbs().maxCoeff() == 0.0);
  CHECK(b_grad.segment(1 * act, act).cwiseAbs().maxCoeff() == 0.0);
  CHECK(w_grad.middleRows(0, act).cwiseAbs().maxCoeff() > 0.0);
  CHECK(w_grad.middleRows(2 * act, act).cwiseAbs().maxCoeff() > 0.0);

  SECTION("bad head indices are errors") {
    const std::vector<int> bad{0, 3, 0, 0, 0};
    CHECK_THROWS_WITH(layout.select(stacked, bad, selected), Catch::Contains("head index 3"));
  }
}

TEST_CASE("Adam matches the paper's update written out by hand", "[nn]") {
  mapg::AdamConfig config{.beta1 = 0.9, .beta2 = 0.999, .epsilon = 1e-8};
  mapg::Adam<double> adam(2, 0.1, config);
  Vec theta(2);
  theta << 1.0, -2.0;
  double m0 = 0, m1 = 0, v0 = 0, v1 = 0, t0 = 1.0, t1 = -2.0;
  for (int t = 1; t <= 3; ++t) {
    Vec g(2);
    g << 0.5 * t, -0.25;
    adam.step(theta, g);
    m0 = 0.9 * m0 + 0.1 * g[0];
    m1 = 0.9 * m1 + 0.1 * g[1];
    v0 = 0.999 * v0 + 0.001 * g[0] * g[0];
    v1 = 0.999 * v1 + 0.001 * g[1] * g[1];
    const double c1 = 1 - std::pow(0.9, t), c2 = 1 - std::pow(0.999, t);
    t0 -= 0.1 * (m0 / c1) / (std::sqrt(v0 / c2) + 1e-8);
    t1 -= 0.1 * (m1 / c1) / (std::sqrt(v1 / c2) + 1e-8);
  }
  CHECK(theta[0] == Approx(t0).epsilon(1e-12));
  CHECK(theta[1] == Approx(t1).epsilon(1e-12));
  CHECK(adam.steps() == 3);
}

TEST_CASE("bad Adam settings are rejected with the field name", "[nn]") {
  CHECK_THROWS_WITH((mapg::Adam<float>(3, -1.0)), Catch::Contains("Adam.learning_rate"));
  CHECK_THROWS_WITH((mapg::Adam<float>(3, 0.1, {.beta2 = 1.0})),
                    Catch::Contains("AdamConfig.beta2: must be in [0, 1) (got 1)"));
  CHECK_THROWS_WITH((mapg::Adam<float>(-3, 0.1)), Catch::Contains("Adam.size: must be >= 0 (got -3)"));
}

TEST_CASE("soft target update is Eq. 2.10", "[nn]") {
  Vec target(3), source(3);
  target << 1, 2, 3;
  source << 5, 6, 7;
  mapg::soft_update(Eigen::Map<Vec>(target.data(), 3), source, 0.25);
  CHECK(target[0] == Approx(0.75 * 1 + 0.25 * 5));
  CHECK(target[2] == Approx(0.75 * 3 + 0.25 * 7));
}
