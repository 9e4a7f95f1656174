// Layer norm in the hidden layers (nn/layer_norm.hpp): the kernels against their definition and finite
// differences, the MLP's and the critic's gradients with it against finite differences, inference against the
// training pass, and checkpoints of agents whose networks have it.

#include "finite_differences.hpp"
#include "random_matrix.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/nn/critic.hpp>
#include <mapg/nn/layer_norm.hpp>
#include <mapg/nn/mlp.hpp>
#include <mapg/train/checkpoint.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <unistd.h>

namespace {

using Mat = mapg::Matrix<double>;
using Vec = mapg::Vector<double>;
using mapg::HiddenNormalization;

// Central differences of `loss` in every entry of `x` (perturbed in place and restored).
template <class Buffer, class Loss>
Vec numeric_gradient(Buffer&& x, Loss&& loss, double h = 1e-6) {
  Vec grad(x.size());
  for (mapg::Index i = 0; i < x.size(); ++i) {
    const double saved = x.data()[i];
    x.data()[i] = saved + h;
    const double plus = loss();
    x.data()[i] = saved - h;
    const double minus = loss();
    x.data()[i] = saved;
    grad[i] = (plus - minus) / (2 * h);
  }
  return grad;
}

// A matrix's entries as a vector view (the gradient checks index a buffer).
Eigen::Map<Vec> flat(Mat& m) { return {m.data(), m.size()}; }

double relative_error(const Vec& a, const Vec& b) { return (a - b).norm() / std::max(1e-12, a.norm() + b.norm()); }

// Both checks of a gradient: the whole vector within a relative 1e-6 (as test_nn.cpp) and every entry on its own
// (finite_differences.hpp), so that small entries such as a layer norm's shift are checked too.
template <class Buffer, class Loss>
void check_against_differences(Buffer&& buffer, const Vec& gradient, Loss&& loss) {
  CHECK(relative_error(gradient, numeric_gradient(buffer, loss)) < 1e-6);
  check_gradients(buffer, gradient, loss);
}

// Gains around 1 and shifts around 0 that differ per feature, so that the checks do not start at the identity.
void perturb_layer_norms(std::span<const mapg::DenseLayer> layers, double* params, mapg::Rng& rng) {
  for (const mapg::DenseLayer& layer : layers) {
    if (!layer.layer_norm) continue;
    layer.gain(params) = Vec::Ones(layer.outputs) + random_matrix(layer.outputs, 1, rng, 0.5);
    layer.shift(params) = random_matrix(layer.outputs, 1, rng, 0.3);
  }
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_layer_norm_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST_CASE("HiddenNormalization's setting names", "[nn][layer_norm]") {
  constexpr auto choices = setting_choices(HiddenNormalization{});
  STATIC_REQUIRE(choices[0].first == HiddenNormalization::none);
  STATIC_REQUIRE(choices[0].second == "none");
  STATIC_REQUIRE(choices[1].first == HiddenNormalization::layer_norm);
  STATIC_REQUIRE(choices[1].second == "layer_norm");
  STATIC_REQUIRE(mapg::NamedEnum<HiddenNormalization>);
  CHECK(mapg::to_string(HiddenNormalization::layer_norm) == "layer_norm");
}

TEST_CASE("layer norm forward: each column normalised over its features, then scaled and shifted", "[nn][layer_norm]") {
  SECTION("a column worked by hand") {
    Mat z(4, 1);
    z << 1, 2, 3, 4;  // μ = 2.5, σ² = 1.25
    Vec gain(4), shift(4);
    gain << 1, 2, -1, 0.5;
    shift << 0, 1, 2, 3;
    mapg::detail::LayerNormTape<double> tape;
    mapg::detail::layer_norm_forward(z, gain, shift, &tape);
    const double inverse_std = 1 / std::sqrt(1.25 + 1e-12);
    const double zhat[4] = {-1.5 * inverse_std, -0.5 * inverse_std, 0.5 * inverse_std, 1.5 * inverse_std};
    for (int i = 0; i < 4; ++i) {
      CHECK(tape.normalized(i, 0) == Approx(zhat[i]).epsilon(1e-15));
      CHECK(z(i, 0) == Approx(gain(i) * zhat[i] + shift(i)).epsilon(1e-15));
    }
    CHECK(tape.inverse_std(0) == Approx(inverse_std).epsilon(1e-15));
    CHECK(mapg::detail::layer_norm_epsilon == 1e-12);
  }
  SECTION("with one gain and one shift for all features, every column has mean shift and std gain") {
    mapg::Rng rng(21);
    Mat z = random_matrix(9, 6, rng, 1.0);
    z.col(1) *= 1000.0;  // scale and offset change nothing
    z.col(2).array() += 50.0;
    const Vec gain = Vec::Constant(9, 1.7), shift = Vec::Constant(9, -0.4);
    mapg::detail::layer_norm_forward(z, gain, shift);
    for (mapg::Index j = 0; j < z.cols(); ++j) {
      const double mean = z.col(j).mean();
      const double std = std::sqrt((z.col(j).array() - mean).square().mean());
      CHECK(mean == Approx(-0.4).margin(1e-12));
      CHECK(std == Approx(1.7).epsilon(1e-10));
    }
  }
  SECTION("invariant to an affine change of a column (a > 0), with or without a tape") {
    mapg::Rng rng(22);
    const Mat z = random_matrix(7, 3, rng, 1.0);
    const Vec gain = Vec::Ones(7) + random_matrix(7, 1, rng, 0.5), shift = random_matrix(7, 1, rng, 0.5);
    Mat plain = z, moved = (3.0 * z).array() + 2.0;
    mapg::detail::LayerNormTape<double> tape;
    mapg::detail::layer_norm_forward(plain, gain, shift, &tape);
    mapg::detail::layer_norm_forward(moved, gain, shift);
    CHECK((plain - moved).cwiseAbs().maxCoeff() < 1e-10);  // not exactly: ε does not scale with the column
    Mat again = z;
    mapg::detail::layer_norm_forward(again, gain, shift);
    CHECK((again - plain).norm() == 0.0);
  }
}

TEMPLATE_TEST_CASE("a column's layer norm, forward and backward, is the same in a batch of any size, bit for bit",
                   "[nn][layer_norm]", float, double) {
  using M = mapg::Matrix<TestType>;
  using V = mapg::Vector<TestType>;
  mapg::Rng rng(24);
  // 19 columns: two blocks of layer_norm_columns, then three one by one.
  STATIC_REQUIRE(mapg::detail::layer_norm_columns == 8);
  const M z = random_matrix(13, 19, rng, 2.0).cast<TestType>();
  const M dy = random_matrix(13, 19, rng, 1.0).cast<TestType>();
  const V gain = (Vec::Ones(13) + random_matrix(13, 1, rng, 0.5)).cast<TestType>();
  const V shift = random_matrix(13, 1, rng, 0.5).cast<TestType>();
  M batch = z, batch_gradient = dy, untaped = z;
  mapg::detail::LayerNormTape<TestType> tape;
  mapg::detail::layer_norm_forward(batch, gain, shift, &tape);
  mapg::detail::layer_norm_forward(untaped, gain, shift);
  mapg::detail::layer_norm_input_gradient(batch_gradient, tape, gain);
  CHECK(untaped == batch);
  for (mapg::Index j = 0; j < z.cols(); ++j) {
    M column = z.col(j), column_gradient = dy.col(j);
    mapg::detail::LayerNormTape<TestType> alone;
    mapg::detail::layer_norm_forward(column, gain, shift, &alone);
    mapg::detail::layer_norm_input_gradient(column_gradient, alone, gain);
    CHECK(column.col(0) == batch.col(j));
    CHECK(alone.normalized.col(0) == tape.normalized.col(j));
    CHECK(alone.inverse_std(0) == tape.inverse_std(j));
    CHECK(column_gradient.col(0) == batch_gradient.col(j));
  }
}

TEST_CASE("layer norm backward matches finite differences in input, gain and shift", "[nn][layer_norm]") {
  mapg::Rng rng(23);
  // 11 columns: one block of layer_norm_columns and three one by one.
  Mat z = random_matrix(6, 11, rng, 1.0);
  Vec gain = Vec::Ones(6) + random_matrix(6, 1, rng, 0.5);
  Vec shift = random_matrix(6, 1, rng, 0.5);
  const Mat weights = random_matrix(6, 11, rng, 1.0);  // L = Σ weights ⊙ LN(z)
  auto loss = [&] {
    Mat y = z;
    mapg::detail::layer_norm_forward(y, gain, shift);
    return y.cwiseProduct(weights).sum();
  };

  Mat y = z;
  mapg::detail::LayerNormTape<double> tape;
  mapg::detail::layer_norm_forward(y, gain, shift, &tape);
  Vec gain_gradient = Vec::Zero(6), shift_gradient = Vec::Zero(6);
  mapg::detail::layer_norm_parameter_gradients(weights, tape, gain_gradient, shift_gradient);
  Mat input_gradient = weights;
  mapg::detail::layer_norm_input_gradient(input_gradient, tape, gain);

  check_against_differences(flat(z), Eigen::Map<const Vec>(input_gradient.data(), z.size()), loss);
  check_against_differences(gain, gain_gradient, loss);
  check_against_differences(shift, shift_gradient, loss);
  // A column's gradient is orthogonal to the constant and (up to ε) to ẑ: LN ignores its mean and its scale.
  for (mapg::Index j = 0; j < z.cols(); ++j) {
    CHECK(std::abs(input_gradient.col(j).sum()) < 1e-12);
    CHECK(std::abs(input_gradient.col(j).dot(tape.normalized.col(j))) < 1e-10 * input_gradient.col(j).norm());
  }
}

TEST_CASE("MLP with layer norm: parameter and input gradients match finite differences", "[nn][layer_norm]") {
  mapg::Rng rng(24);
  mapg::Mlp<double> net(5, {8, 7, 3}, mapg::Activation::relu, mapg::Activation::tanh, HiddenNormalization::layer_norm);
  REQUIRE(net.normalization() == HiddenNormalization::layer_norm);
  // Gain and shift of each hidden layer follow its bias; the output layer has none.
  REQUIRE(net.parameter_count() == (5 * 8 + 8 + 2 * 8) + (8 * 7 + 7 + 2 * 7) + (7 * 3 + 3));
  REQUIRE(net.layers()[0].layer_norm);
  REQUIRE(net.layers()[1].layer_norm);
  REQUIRE_FALSE(net.layers()[2].layer_norm);
  CHECK(net.layers()[1].offset == 5 * 8 + 8 + 2 * 8);
  CHECK(net.gain(0) == Vec::Ones(8));  // identity from construction on
  CHECK(net.shift(1) == Vec::Zero(7));
  CHECK_THROWS_WITH(net.gain(2), Catch::Contains("Mlp::gain") && Catch::Contains("layer 2 has no layer norm"));
  mapg::Mlp<double> plain(5, {8, 3}, mapg::Activation::relu, mapg::Activation::tanh);
  CHECK(plain.normalization() == HiddenNormalization::none);
  CHECK(plain.parameter_count() == (5 * 8 + 8) + (8 * 3 + 3));
  CHECK_THROWS_WITH(plain.shift(0), Catch::Contains("layer 0 has no layer norm"));

  net.initialize(rng, 0.5);
  CHECK(net.gain(0) == Vec::Ones(8));
  CHECK(net.shift(0) == Vec::Zero(8));
  perturb_layer_norms(net.layers(), net.parameters().data(), rng);
  Mat x = random_matrix(5, 6, rng, 1.0);
  const Mat weights = random_matrix(3, 6, rng, 1.0);  // L = Σ weights ⊙ net(x)
  auto loss = [&] {
    mapg::Mlp<double>::Workspace ws;
    return net.predict(x, ws).cwiseProduct(weights).sum();
  };

  net.zero_gradients();
  net.forward(x);
  const Vec input_gradient = Eigen::Map<const Vec>(net.backward(weights).data(), x.size());
  const Vec parameter_gradient = net.gradients();
  check_against_differences(net.parameters(), parameter_gradient, loss);
  check_against_differences(flat(x), input_gradient, loss);
  CHECK(net.layers()[0].gain(parameter_gradient.data()).norm() > 0.0);
  CHECK(net.layers()[1].shift(parameter_gradient.data()).norm() > 0.0);

  SECTION("backward_parameters gives the same parameter gradient") {
    net.zero_gradients();
    net.forward(x);
    net.backward_parameters(weights);
    CHECK(Vec(net.gradients()) == parameter_gradient);
  }
  SECTION("predict equals forward bit for bit, from another batch size in between") {
    mapg::Mlp<double>::Workspace ws;
    net.predict(random_matrix(5, 1, rng, 1.0), ws);
    const Mat predicted = net.predict(x, ws);
    CHECK((net.forward(x) - predicted).norm() == 0.0);
  }
}

TEST_CASE("critic with layer norm: backward and action_gradient match finite differences", "[nn][layer_norm]") {
  mapg::Rng rng(25);
  mapg::Critic<double> critic(4, 2, {6, 5}, HiddenNormalization::layer_norm);
  REQUIRE(critic.normalization() == HiddenNormalization::layer_norm);
  REQUIRE(critic.parameter_count() == (4 * 6 + 6 + 2 * 6) + ((6 + 2) * 5 + 5 + 2 * 5) + (5 + 1));
  const auto layers = critic.layers();
  REQUIRE(layers[0].layer_norm);
  REQUIRE(layers[1].layer_norm);
  REQUIRE_FALSE(layers[2].layer_norm);
  critic.initialize(rng, 0.7);
  CHECK(layers[1].gain(critic.parameters().data()) == Vec::Ones(5));
  CHECK(layers[1].shift(critic.parameters().data()) == Vec::Zero(5));
  perturb_layer_norms(layers, critic.parameters().data(), rng);

  Mat s = random_matrix(4, 7, rng, 1.0);
  Mat a = random_matrix(2, 7, rng, 1.0);
  const Mat weights = random_matrix(1, 7, rng, 1.0);
  auto loss = [&] {
    mapg::Critic<double>::Workspace ws;
    return critic.predict(s, a, ws).cwiseProduct(weights).sum();
  };

  critic.zero_gradients();
  critic.forward(s, a);
  critic.backward(weights);
  const Vec parameter_gradient = critic.gradients();
  const Vec action_gradient = Eigen::Map<const Vec>(critic.action_gradient(weights).data(), a.size());
  check_against_differences(critic.parameters(), parameter_gradient, loss);
  check_against_differences(flat(a), action_gradient, loss);
  CHECK(layers[0].gain(parameter_gradient.data()).norm() > 0.0);
  CHECK(layers[1].shift(parameter_gradient.data()).norm() > 0.0);

  SECTION("action_gradient leaves the parameter gradients alone") {
    critic.forward(s, a);
    critic.action_gradient(weights);
    CHECK(Vec(critic.gradients()) == parameter_gradient);
  }
  SECTION("predict equals forward") {
    mapg::Critic<double>::Workspace ws;
    const Mat predicted = critic.predict(s, a, ws);
    const Mat trained = critic.forward(s, a);
    CHECK((trained - predicted).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("critic with layer norm evaluates M actions per state exactly as M separate passes", "[nn][layer_norm]") {
  mapg::Rng rng(26);
  mapg::Critic<double> critic(3, 2, {8, 8}, HiddenNormalization::layer_norm);
  critic.initialize(rng, 0.5);
  perturb_layer_norms(critic.layers(), critic.parameters().data(), rng);
  const int heads = 4;
  const Mat s = random_matrix(3, 5, rng, 1.0);
  const Mat actions = random_matrix(2, 5 * heads, rng, 1.0);  // column i·heads + m: action m of state i
  mapg::Critic<double>::Workspace ws;
  const Mat q = critic.predict_heads(s, actions, heads, ws);
  REQUIRE(q.rows() == heads);
  REQUIRE(q.cols() == 5);
  for (int m = 0; m < heads; ++m) {
    Mat a(2, 5);
    for (int i = 0; i < 5; ++i) a.col(i) = actions.col(i * heads + m);
    mapg::Critic<double>::Workspace single;
    const Mat expected = critic.predict(s, a, single);
    CHECK((q.row(m) - expected).cwiseAbs().maxCoeff() < 1e-12);
    const Mat trained = critic.forward(s, a);
    CHECK((q.row(m) - trained).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("a checkpoint keeps the layer norms' gains and shifts", "[nn][layer_norm][checkpoint]") {
  using Env = mapg::Pendulum<float>;
  using Agent = mapg::Ddpg<Env>;
  const auto path = scratch("layer_norm.ckpt");
  Env env;
  mapg::Rng rng(27);
  mapg::MapgConfig config;
  config.replay_capacity = 1000;
  config.batch_size = 32;
  config.layer_norm = true;
  config.initialization = mapg::Initialization::glorot;
  Agent agent(env, config, rng);
  mapg::Vector<float> observation = env.reset(rng);
  for (int t = 0; t < 120; ++t) {
    const mapg::Vector<float> action = agent.explore(observation, rng);
    const mapg::Step<float> step = env.step(action);
    agent.remember(observation, action, agent.last_head(), step.reward, step.observation, step.terminated);
    observation = step.observation;
    if (agent.replay_size() >= 64) agent.update(rng);
  }
  // Training moved the gains off 1, so the round trip below carries them.
  const mapg::DenseLayer first = agent.critic().layers()[0];
  CHECK(mapg::Vector<float>(first.gain(agent.critic().parameters().data())) != mapg::Vector<float>::Ones(64));
  mapg::save_checkpoint(path, agent, rng, env.name());

  mapg::Rng other(28);
  Agent restored(env, config, other);
  mapg::load_checkpoint(path, restored, other, env.name());
  CHECK(mapg::Vector<float>(restored.actor().parameters()) == mapg::Vector<float>(agent.actor().parameters()));
  CHECK(mapg::Vector<float>(restored.critic().parameters()) == mapg::Vector<float>(agent.critic().parameters()));
  CHECK(mapg::Vector<float>(restored.target_critic().parameters()) ==
        mapg::Vector<float>(agent.target_critic().parameters()));
  CHECK(other == rng);

  SECTION("an agent without layer norm refuses the file") {
    auto without = config;
    without.layer_norm = false;
    mapg::Ddpg<Env> plain(env, without, other);
    CHECK_THROWS_WITH(mapg::load_checkpoint(path, plain, other, env.name()), Catch::Contains("field 'actor'"));
  }
  std::filesystem::remove_all(path.parent_path());
}
