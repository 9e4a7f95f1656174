// The MAPG/DDPG agent: one update checked against a hand computation, the Eq. 4.2 target, the head mask,
// M = 1 ≡ DDPG, configuration errors, the order of an update's steps and determinism.

#include <mapg/agents/a3c.hpp>
#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/noise/no_noise.hpp>
#include <mapg/samplers/greedy_head.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/evaluate.hpp>
#include <mapg/train/loop.hpp>

#include <catch2/catch.hpp>

#include "bounds_only_env.hpp"
#include "learning_state.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

namespace {

using Vec = mapg::Vector<double>;
using Mat = mapg::Matrix<double>;

// A two-dimensional observation, one action in [−2, 2]; only its sizes and bounds matter here.
struct TinyEnv : BoundsOnlyEnv {
  TinyEnv() : BoundsOnlyEnv{"tiny", 2, Vec::Constant(1, -2.0), Vec::Constant(1, 2.0)} {}
};
static_assert(mapg::Env<TinyEnv>);

mapg::MapgConfig tiny_config() {
  mapg::MapgConfig config;
  config.actor_hidden = {2};
  config.critic_hidden = {2, 2};
  config.actor_lr = 0.01;
  config.critic_lr = 0.02;
  config.gamma = 0.9;
  config.tau = 0.1;
  config.batch_size = 1;
  config.replay_capacity = 1;
  return config;
}

// For the tests that run two agents side by side on the same data: batches of 8 from a replay of 64.
mapg::MapgConfig lockstep_config() {
  auto config = tiny_config();
  config.batch_size = 8;
  config.replay_capacity = 64;
  return config;
}

Vec fill(mapg::Index n, double start, double step) {
  Vec v(n);
  for (mapg::Index i = 0; i < n; ++i) v[i] = start + step * static_cast<double>(i) * (i % 2 ? -1.0 : 1.0);
  return v;
}

double relu(double x) { return x > 0 ? x : 0; }

// The hand computation: networks of the layouts documented in dense.hpp/critic.hpp, written as scalar loops.
// Actor (obs 2 → 2 relu → M tanh):   W1 (2x2) b1 (2) W2 (Mx2) b2 (M)
// Critic (obs 2 → 2 relu, + action → 2 relu → 1): V1 (2x2) c1 (2) V2 (2x3; columns 0,1 state, 2 action) c2 (2) v3 (1x2) c3
struct HandActor {
  Vec p;
  int heads;
  double w1(int o, int i) const { return p[o + 2 * i]; }
  double b1(int o) const { return p[4 + o]; }
  double w2(int o, int i) const { return p[6 + o + heads * i]; }
  double b2(int o) const { return p[6 + 2 * heads + o]; }
  double hidden(const Vec& s, int o) const { return relu(w1(o, 0) * s[0] + w1(o, 1) * s[1] + b1(o)); }
  double out(const Vec& s, int m) const { return std::tanh(w2(m, 0) * hidden(s, 0) + w2(m, 1) * hidden(s, 1) + b2(m)); }
};
struct HandCritic {
  Vec p;
  double v1(int o, int i) const { return p[o + 2 * i]; }
  double c1(int o) const { return p[4 + o]; }
  double v2(int o, int i) const { return p[6 + o + 2 * i]; }
  double c2(int o) const { return p[12 + o]; }
  double v3(int i) const { return p[14 + i]; }
  double c3() const { return p[16]; }
  double f(const Vec& s, int o) const { return relu(v1(o, 0) * s[0] + v1(o, 1) * s[1] + c1(o)); }
  double g_pre(const Vec& s, double a, int o) const { return v2(o, 0) * f(s, 0) + v2(o, 1) * f(s, 1) + v2(o, 2) * a + c2(o); }
  double q(const Vec& s, double a) const { return v3(0) * relu(g_pre(s, a, 0)) + v3(1) * relu(g_pre(s, a, 1)) + c3(); }
  // dQ/dθ in the buffer's order, and dQ/da.
  Vec grad(const Vec& s, double a) const {
    Vec d = Vec::Zero(17);
    double dg[2];
    for (int o = 0; o < 2; ++o) {
      const double pre = g_pre(s, a, o);
      d[14 + o] = relu(pre);
      dg[o] = pre > 0 ? v3(o) : 0.0;
    }
    d[16] = 1;
    for (int o = 0; o < 2; ++o) {
      d[6 + o + 0] = dg[o] * f(s, 0);
      d[6 + o + 2] = dg[o] * f(s, 1);
      d[6 + o + 4] = dg[o] * a;
      d[12 + o] = dg[o];
    }
    for (int k = 0; k < 2; ++k) {  // first layer unit k
      const double pre = v1(k, 0) * s[0] + v1(k, 1) * s[1] + c1(k);
      const double df = pre > 0 ? dg[0] * v2(0, k) + dg[1] * v2(1, k) : 0.0;
      d[k + 0] = df * s[0];
      d[k + 2] = df * s[1];
      d[4 + k] = df;
    }
    return d;
  }
  double action_grad(const Vec& s, double a) const {
    double d = 0;
    for (int o = 0; o < 2; ++o) d += g_pre(s, a, o) > 0 ? v3(o) * v2(o, 2) : 0.0;
    return d;
  }
};

// Adam's first step from zero moments: θ − lr · g / (|g| + ε).
Vec first_adam_step(const Vec& theta, const Vec& g, double lr) {
  return theta.array() - lr * g.array() / (g.array().abs() + 1e-8);
}

template <class Agent>
void set_parameters(Agent& agent, const Vec& actor, const Vec& critic, const Vec& target_actor, const Vec& target_critic) {
  agent.actor().parameters() = actor;
  agent.critic().parameters() = critic;
  agent.target_actor().parameters() = target_actor;
  agent.target_critic().parameters() = target_critic;
}

}  // namespace

TEST_CASE("shipped agent types satisfy the concepts they are built on", "[agent][concepts]") {
  STATIC_REQUIRE(mapg::Env<TinyEnv>);
  STATIC_REQUIRE(mapg::Noise<mapg::OrnsteinUhlenbeck>);
  STATIC_REQUIRE(mapg::Noise<mapg::NoNoise>);
  STATIC_REQUIRE(mapg::Sampler<mapg::UniformHead>);
  STATIC_REQUIRE(mapg::Sampler<mapg::GreedyHead>);
  STATIC_REQUIRE(mapg::Sampler<mapg::FixedHead>);
  STATIC_REQUIRE(mapg::Network<mapg::Mlp<double>>);
  STATIC_REQUIRE_FALSE(mapg::Env<int>);
  STATIC_REQUIRE_FALSE(mapg::Noise<mapg::UniformHead>);
  STATIC_REQUIRE_FALSE(mapg::Sampler<mapg::OrnsteinUhlenbeck>);
  STATIC_REQUIRE_FALSE(mapg::Network<mapg::Critic<double>>);  // two inputs: not a Network
  STATIC_REQUIRE(std::is_same_v<mapg::Ddpg<TinyEnv>, mapg::Mapg<TinyEnv, 1, mapg::OrnsteinUhlenbeck, mapg::FixedHead>>);
}

TEST_CASE("one DDPG update equals the hand-computed update", "[agent]") {
  TinyEnv env;
  mapg::Rng rng(1);
  mapg::Ddpg<TinyEnv, mapg::NoNoise> agent(env, tiny_config(), rng);
  REQUIRE(agent.actor().parameter_count() == 9);
  REQUIRE(agent.critic().parameter_count() == 17);

  const Vec actor = fill(9, 0.3, 0.11), critic = fill(17, 0.4, 0.07);
  const Vec target_actor = fill(9, 0.25, 0.13), target_critic = fill(17, 0.35, 0.09);
  set_parameters(agent, actor, critic, target_actor, target_critic);

  Vec s(2), s_next(2);
  s << 0.5, -0.25;
  s_next << -0.3, 0.8;
  const double action = 1.2, reward = -0.7;  // env-scale action; the critic sees 1.2 / 2 = 0.6
  const bool terminated = GENERATE(false, true);
  agent.remember(s, Vec::Constant(1, action), 0, reward, s_next, terminated);
  const mapg::UpdateStats stats = agent.update(rng);

  // Target (Algorithm 1): y = r + γ (1 − terminated) Q'(s', π'(s')).
  const HandActor pi_t{target_actor, 1};
  const HandCritic q_t{target_critic};
  const double y = reward + (terminated ? 0.0 : 0.9 * q_t.q(s_next, pi_t.out(s_next, 0)));
  CHECK(agent.last_targets()(0, 0) == Approx(y).epsilon(1e-12));

  // Critic: L = (Q(s, a) − y)², so dL/dθ = 2 (Q − y) dQ/dθ; then one Adam step.
  const HandCritic q0{critic};
  const double residual = q0.q(s, 0.6) - y;
  CHECK(stats.critic_loss == Approx(residual * residual).epsilon(1e-12));
  const Vec critic_grad = 2 * residual * q0.grad(s, 0.6);
  CHECK((Vec(agent.critic().gradients()) - critic_grad).norm() < 1e-12);
  const Vec critic_after = first_adam_step(critic, critic_grad, 0.02);
  CHECK((Vec(agent.critic().parameters()) - critic_after).norm() < 1e-12);

  // Actor: maximise Q(s, π(s)) under the updated critic: dL/dθ = −dQ/da · dπ/dθ.
  const HandActor pi{actor, 1};
  const HandCritic q1{critic_after};
  const double a_pi = pi.out(s, 0);
  const double dq_da = q1.action_grad(s, a_pi);
  const double dz = -dq_da * (1 - a_pi * a_pi);  // through tanh
  Vec actor_grad = Vec::Zero(9);
  for (int i = 0; i < 2; ++i) actor_grad[6 + i] = dz * pi.hidden(s, i);
  actor_grad[8] = dz;
  for (int k = 0; k < 2; ++k) {
    const double pre = pi.w1(k, 0) * s[0] + pi.w1(k, 1) * s[1] + pi.b1(k);
    const double dh = pre > 0 ? dz * pi.w2(0, k) : 0.0;
    actor_grad[k] = dh * s[0];
    actor_grad[k + 2] = dh * s[1];
    actor_grad[4 + k] = dh;
  }
  CHECK(stats.mean_q == Approx(q1.q(s, a_pi)).epsilon(1e-12));
  CHECK((Vec(agent.actor().gradients()) - actor_grad).norm() < 1e-12);
  const Vec actor_after = first_adam_step(actor, actor_grad, 0.01);
  CHECK((Vec(agent.actor().parameters()) - actor_after).norm() < 1e-12);

  // Targets: θ' ← (1 − τ) θ' + τ θ (Eq. 2.10), with τ = 0.1.
  CHECK((Vec(agent.target_actor().parameters()) - (0.9 * target_actor + 0.1 * actor_after)).norm() < 1e-12);
  CHECK((Vec(agent.target_critic().parameters()) - (0.9 * target_critic + 0.1 * critic_after)).norm() < 1e-12);
}

TEST_CASE("the critic target averages the target critic over all heads (Eq. 4.2)", "[agent]") {
  TinyEnv env;
  mapg::Rng rng(2);
  auto config = tiny_config();
  mapg::Mapg<TinyEnv, 3, mapg::NoNoise> agent(env, config, rng);
  REQUIRE(agent.actor().parameter_count() == 6 + 3 * 2 + 3);
  Vec target_actor(15);  // W1, b1, then three clearly different heads
  target_actor << 0.5, 0.2, -0.3, 0.4, 0.1, 0.2, 0.3, -0.5, 0.9, -0.2, 0.6, 0.1, 0.05, -0.1, 0.2;
  const Vec target_critic = fill(17, 0.3, 0.08);
  set_parameters(agent, fill(15, 0.1, 0.1), fill(17, 0.1, 0.1), target_actor, target_critic);

  Vec s(2), s_next(2);
  s << 0.1, 0.2;
  s_next << 0.7, -0.4;
  const bool terminated = GENERATE(false, true);
  agent.remember(s, Vec::Constant(1, -0.5), 1, 2.0, s_next, terminated);
  agent.update(rng);

  const HandActor pi_t{target_actor, 3};
  const HandCritic q_t{target_critic};
  double mean = 0;
  for (int m = 0; m < 3; ++m) mean += q_t.q(s_next, pi_t.out(s_next, m)) / 3;
  // The three heads really differ, so the mean is not any single head's value.
  REQUIRE(std::abs(pi_t.out(s_next, 0) - pi_t.out(s_next, 2)) > 0.05);
  CHECK(agent.last_targets()(0, 0) == Approx(2.0 + (terminated ? 0.0 : 0.9 * mean)).epsilon(1e-12));

  SECTION("the sampled-head option bootstraps from one of the heads") {
    config.target = mapg::CriticTarget::sampled_head;
    mapg::Mapg<TinyEnv, 3, mapg::NoNoise> sampled(env, config, rng);
    set_parameters(sampled, fill(15, 0.1, 0.1), fill(17, 0.1, 0.1), target_actor, target_critic);
    sampled.remember(s, Vec::Constant(1, -0.5), 1, 2.0, s_next, false);
    sampled.update(rng);
    const double y = sampled.last_targets()(0, 0);
    bool matches_a_head = false;
    for (int m = 0; m < 3; ++m) matches_a_head |= std::abs(y - (2.0 + 0.9 * q_t.q(s_next, pi_t.out(s_next, m)))) < 1e-12;
    CHECK(matches_a_head);
  }
}

TEST_CASE("the policy gradient reaches only the stored head's branch", "[agent]") {
  TinyEnv env;
  mapg::Rng rng(3);
  auto config = tiny_config();
  config.batch_size = 4;
  config.replay_capacity = 4;
  mapg::Mapg<TinyEnv, 3, mapg::NoNoise> agent(env, config, rng);
  set_parameters(agent, fill(15, 0.2, 0.1), fill(17, 0.3, 0.1), fill(15, 0.2, 0.1), fill(17, 0.3, 0.1));
  for (int i = 0; i < 4; ++i) agent.remember(Vec::Constant(2, 0.1 * i + 0.3), Vec::Constant(1, 0.5), 2, 1.0, Vec::Constant(2, 0.2), false);
  agent.update(rng);
  const auto w = agent.actor().weight_gradients(1);  // last layer: 3 heads x 2 hidden
  const auto b = agent.actor().bias_gradients(1);
  CHECK(w.row(0).cwiseAbs().maxCoeff() == 0.0);
  CHECK(w.row(1).cwiseAbs().maxCoeff() == 0.0);
  CHECK(b[0] == 0.0);
  CHECK(b[1] == 0.0);
  CHECK(std::abs(b[2]) > 0.0);
  CHECK(agent.actor().weight_gradients(0).cwiseAbs().maxCoeff() > 0.0);  // the shared layer learns every update
}

TEST_CASE("MAPG with one head is DDPG, step for step", "[agent]") {
  TinyEnv env;
  auto config = lockstep_config();
  mapg::Rng init_a(5), init_b(5);
  mapg::Mapg<TinyEnv, 1, mapg::OrnsteinUhlenbeck, mapg::UniformHead> mapg1(env, config, init_a);
  mapg::Ddpg<TinyEnv> ddpg(env, config, init_b);
  mapg::Rng rng_a(6), rng_b(6), data(7);
  for (int t = 0; t < 50; ++t) {
    Vec s(2);
    s << mapg::uniform(data, -1, 1), mapg::uniform(data, -1, 1);
    const Vec& a1 = mapg1.explore(s, rng_a);
    const Vec& a2 = ddpg.explore(s, rng_b);
    REQUIRE(a1 == a2);
    mapg1.remember(s, a1, mapg1.last_head(), s[0] - s[1], s * 0.5, t % 7 == 0);
    ddpg.remember(s, a2, ddpg.last_head(), s[0] - s[1], s * 0.5, t % 7 == 0);
    mapg1.update(rng_a);
    ddpg.update(rng_b);
  }
  CHECK(Vec(mapg1.actor().parameters()) == Vec(ddpg.actor().parameters()));
  CHECK(Vec(mapg1.critic().parameters()) == Vec(ddpg.critic().parameters()));
}

TEST_CASE("a run-time head count runs the same code as a compile-time one", "[agent]") {
  TinyEnv env;
  auto config = lockstep_config();
  mapg::Rng init_a(5), init_b(5);
  mapg::Mapg<TinyEnv, 4> fixed(env, config, init_a);
  config.heads = 4;
  mapg::Mapg<TinyEnv, mapg::dynamic_heads> dynamic(env, config, init_b);
  REQUIRE(dynamic.heads() == 4);
  mapg::Rng rng_a(6), rng_b(6);
  for (int t = 0; t < 30; ++t) {
    const Vec s = Vec::Constant(2, std::sin(t));
    const Vec a = fixed.explore(s, rng_a);
    REQUIRE(a == dynamic.explore(s, rng_b));
    REQUIRE(fixed.last_head() == dynamic.last_head());
    fixed.remember(s, a, fixed.last_head(), std::cos(t), s * 0.5, false);
    dynamic.remember(s, a, dynamic.last_head(), std::cos(t), s * 0.5, false);
    fixed.update(rng_a);
    dynamic.update(rng_b);
  }
  CHECK(Vec(fixed.actor().parameters()) == Vec(dynamic.actor().parameters()));

  SECTION("the head count must be given, and must agree with a compile-time M") {
    config.heads = 0;
    CHECK_THROWS_WITH((mapg::Mapg<TinyEnv, mapg::dynamic_heads>(env, config, rng_a)), Catch::Contains("MapgConfig.heads"));
    config.heads = 3;
    CHECK_THROWS_WITH((mapg::Mapg<TinyEnv, 4>(env, config, rng_a)), Catch::Contains("fixes M = 4"));
  }
}

TEST_CASE("explore stays within bounds and act follows the sampler", "[agent]") {
  TinyEnv env;
  mapg::Rng rng(8);
  auto config = tiny_config();
  config.output_init_scale = 1.0;  // make the heads differ
  mapg::Mapg<TinyEnv, 4> agent(env, config, rng, mapg::OrnsteinUhlenbeck({.sigma = 3.0}));
  for (int t = 0; t < 200; ++t) {
    const Vec& a = agent.explore(Vec::Constant(2, 0.3), rng);
    REQUIRE(a[0] >= -2.0);
    REQUIRE(a[0] <= 2.0);
  }
  const Vec s = Vec::Constant(2, 0.3);
  mapg::FixedHead fixed{2};
  const Vec a_fixed = agent.act(s, fixed, rng);
  CHECK(agent.last_head() == 2);
  CHECK(a_fixed == agent.proposals(s).col(2));
  mapg::GreedyHead greedy;
  agent.act(s, greedy, rng);
  const Vec& q = agent.head_values(s);
  Eigen::Index best = 0;
  q.maxCoeff(&best);
  CHECK(agent.last_head() == static_cast<int>(best));
}

TEST_CASE("bad configurations and inputs are rejected with the field and value", "[agent][errors]") {
  TinyEnv env;
  mapg::Rng rng(1);
  auto config = tiny_config();
  SECTION("gamma") {
    config.gamma = 1.5;
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.gamma") && Catch::Contains("1.5"));
  }
  SECTION("tau") {
    config.tau = 0;
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.tau"));
  }
  SECTION("batch larger than the replay") {
    config.batch_size = 10;
    config.replay_capacity = 5;
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.replay_capacity") && Catch::Contains("5"));
  }
  SECTION("learning rate NaN") {
    config.actor_lr = std::nan("");
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.actor_lr"));
  }
  SECTION("empty hidden layers") {
    config.actor_hidden.clear();
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.actor_hidden"));
  }
  SECTION("bad env bounds") {
    TinyEnv inverted;
    inverted.low[0] = 3.0;
    CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(inverted, config, rng)), Catch::Contains("low < high"));
  }
  SECTION("update on an empty replay, out-of-bounds and NaN actions, a bad head") {
    mapg::Mapg<TinyEnv, 2> agent(env, config, rng);
    CHECK_THROWS_WITH(agent.update(rng), Catch::Contains("empty"));
    CHECK_THROWS_WITH(agent.remember(Vec::Zero(2), Vec::Constant(1, 2.5), 0, 0.0, Vec::Zero(2), false),
                      Catch::Contains("Mapg::remember: action is outside the env's bounds"));
    CHECK_THROWS_WITH(agent.remember(Vec::Zero(2), Vec::Constant(1, std::nan("")), 0, 0.0, Vec::Zero(2), false),
                      Catch::Contains("Mapg::remember: action is outside the env's bounds or not finite"));
    CHECK_THROWS_WITH(agent.remember(Vec::Zero(2), Vec::Constant(1, 0.0), 2, 0.0, Vec::Zero(2), false),
                      Catch::Contains("Mapg::remember: head 2 is outside [0, 2)"));
    CHECK(agent.replay_size() == 0);  // nothing was stored
  }
}

TEST_CASE("ActionBox maps the bounds and the agent's own actions back into [-1, 1], also for a narrow box far from 0",
          "[agent]") {
  using VecF = mapg::Vector<float>;
  // Bounds whose round trip (a − centre) / half_range is inexact in float: a narrow box far from 0, and one that
  // is not centred on a power of two.
  for (const auto& [low, high] : {std::pair{2.1f, 2.2f}, std::pair{-2.8f, -2.5f}, std::pair{-0.3f, 0.7f}}) {
    INFO("bounds [" << low << ", " << high << "]");
    const mapg::ActionBox<float> box(VecF::Constant(1, low), VecF::Constant(1, high), 1, "box");
    VecF out;
    box.to_normalized(VecF::Constant(1, low), out, "test");
    CHECK((out[0] >= -1.0f && out[0] <= -1.0f + 1e-5f));
    box.to_normalized(VecF::Constant(1, high), out, "test");
    CHECK((out[0] <= 1.0f && out[0] >= 1.0f - 1e-5f));
    mapg::Rng rng(3);
    for (int i = 0; i < 1000; ++i) {
      // What the agent hands out: to_env of a normalised action, saturated at the bounds half of the time.
      const float n = i % 2 == 0 ? (i % 4 == 0 ? 1.0f : -1.0f) : static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
      const VecF action = box.to_env(VecF::Constant(1, n));
      box.to_normalized(action, out, "test");
      REQUIRE(std::abs(out[0]) <= 1.0f);  // what the replay and a checkpoint of it require
      CHECK(std::abs(out[0] - n) <= 1e-4f);
    }
    // An action clearly outside is still refused.
    CHECK_THROWS_WITH(box.to_normalized(VecF::Constant(1, high + 1e-3f * (high - low)), out, "test"),
                      Catch::Contains("outside the env's bounds"));
  }
}

// An env whose observation size is chosen at run time, to hand an agent observations of another env's size.
struct SizedEnv {
  using Scalar = double;
  std::string label = "sized";
  mapg::Index observations = 2;
  Vec low = Vec::Constant(1, -2.0), high = Vec::Constant(1, 2.0);
  std::string_view name() const { return label; }
  mapg::Index observation_size() const { return observations; }
  mapg::Index action_size() const { return 1; }
  const Vec& action_low() const { return low; }
  const Vec& action_high() const { return high; }
  Vec reset(mapg::Rng&) { return Vec::Zero(observations); }
  mapg::Step<double> step(const Vec&) { return {Vec::Zero(observations), -1.0, false, true}; }
};
static_assert(mapg::Env<SizedEnv>);

template <class Agent>
void rejects_wrong_observations(Agent& agent, std::string_view name, mapg::Rng& rng) {
  using Catch::Contains;
  const Vec three = Vec::Zero(3);
  const Vec two = Vec::Zero(2);
  const std::string expected = "observation has 3 entries, the agent expects 2 (made for env 'pendulum-ish')";
  const auto call = [&](const char* method) { return std::string(name) + "::" + method + ": "; };
  mapg::UniformHead uniform;
  CHECK_THROWS_WITH(agent.act(three, uniform, rng), Contains(call("act") + expected));
  CHECK_THROWS_WITH(agent.explore(three, rng), Contains(call("explore") + expected));
  CHECK_THROWS_WITH(agent.proposals(three), Contains(call("proposals") + expected));
  CHECK_THROWS_WITH(agent.head_values(three), Contains(call("head_values") + expected));
  CHECK_THROWS_WITH(agent.remember(three, Vec::Zero(1), 0, 0.0, two, false), Contains(call("remember") + expected));
  CHECK_THROWS_WITH(agent.remember(two, Vec::Zero(1), 0, 0.0, three, false),
                    Contains(call("remember") + "next_observation has 3 entries"));
  CHECK(agent.replay_size() == 0);
  CHECK_NOTHROW(agent.act(two, uniform, rng));  // the right size passes
}

TEST_CASE("a wrong observation size is named at the agent's door, with the env, not inside a network",
          "[agent][errors]") {
  SizedEnv env{.label = "pendulum-ish"};
  mapg::Rng rng(1);
  SECTION("every off-policy agent, at every call that takes an observation") {
    mapg::Mapg<SizedEnv, 3> mapg_agent(env, tiny_config(), rng);
    rejects_wrong_observations(mapg_agent, "Mapg", rng);
    mapg::Td3<SizedEnv, 2> td3(env, {.actor_critic = tiny_config()}, rng);
    rejects_wrong_observations(td3, "Td3", rng);
    mapg::Svg0<SizedEnv, 2> svg0(env, {.actor_critic = tiny_config()}, rng);
    rejects_wrong_observations(svg0, "Svg0", rng);
  }
  SECTION("A3C's act") {
    mapg::A3c<SizedEnv> a3c(env, mapg::A3cConfig{.threads = 1}, rng);
    mapg::UniformHead uniform;
    CHECK_THROWS_WITH(a3c.act(Vec::Zero(3), uniform, rng),
                      Catch::Contains("A3c::act: observation has 3 entries, the agent expects 2 (made for env "
                                      "'pendulum-ish')"));
  }
  SECTION("train and evaluate on an env of other sizes name both") {
    mapg::Mapg<SizedEnv, 3> agent(env, tiny_config(), rng);
    SizedEnv wide{.label = "wide", .observations = 3};
    const std::string sizes = "env 'wide' has 3 observations and 1 actions, the agent was made for 2 and 1";
    CHECK_THROWS_WITH(mapg::evaluate(wide, agent, mapg::UniformHead{}, 1, rng), Catch::Contains("evaluate: " + sizes));
    CHECK_THROWS_WITH(mapg::train(wide, agent, {.steps = 10, .warmup_steps = 0}, rng),
                      Catch::Contains("train: " + sizes));
    CHECK(agent.replay_size() == 0);
  }
}

TEST_CASE("a diverged critic stops the update before training on it", "[agent][errors]") {
  TinyEnv env;
  mapg::Rng rng(1);
  mapg::Ddpg<TinyEnv> agent(env, tiny_config(), rng);
  agent.remember(Vec::Zero(2), Vec::Zero(1), 0, 1.0, Vec::Zero(2), false);
  agent.target_critic().parameters()[16] = std::numeric_limits<double>::infinity();  // Q' = +inf
  const Vec before = agent.critic().parameters();
  CHECK_THROWS_WITH(agent.update(rng), Catch::Contains("not finite"));
  CHECK(Vec(agent.critic().parameters()) == before);
}

// Fills the replay of a lockstep_config() agent with 64 transitions of reward `reward`.
template <class Agent>
void remember_transitions(Agent& agent, mapg::Rng& rng, double reward) {
  for (int t = 0; t < 64; ++t) {
    const Vec s = fill(2, mapg::uniform(rng, -1, 1), 0.1), s2 = fill(2, mapg::uniform(rng, -1, 1), 0.2);
    agent.remember(s, Vec::Constant(1, mapg::uniform(rng, -2, 2)), t % agent.heads(), reward, s2, t % 9 == 0);
  }
}

// An agent of lockstep_config() after one update, its replay then refilled with transitions of reward `reward`.
template <class Agent>
Agent updated_agent(mapg::Rng& rng, double reward = 1.0) {
  TinyEnv env;
  Agent agent(env, lockstep_config(), rng);
  remember_transitions(agent, rng, 1.0);
  agent.update(rng);
  remember_transitions(agent, rng, reward);
  return agent;
}

using ThreeHeads = mapg::Mapg<TinyEnv, 3>;

TEMPLATE_TEST_CASE("an update refused for a value that is not finite changes no learning state", "[agent][errors]",
                   mapg::Ddpg<TinyEnv>, ThreeHeads) {
  mapg::Rng rng(21);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("a reward so large that the critic's loss overflows") {
    auto agent = updated_agent<TestType>(rng, 1e300);
    check_refused(agent, rng, [&] { agent.update(rng); }, Catch::Contains("critic loss is not finite"));
  }
  SECTION("a policy value that is not finite, checked before the critic's step is applied") {
    auto agent = updated_agent<TestType>(rng);
    agent.actor().parameters().setConstant(nan);
    check_refused(agent, rng, [&] { agent.update(rng); }, Catch::Contains("policy value is not finite"));
  }
}

// A float env of one observation and one action in [-1, 1], for updates set up by hand.
struct OneFloatEnv {
  using Scalar = float;
  using VecF = mapg::Vector<float>;
  VecF low = VecF::Constant(1, -1.0f), high = VecF::Constant(1, 1.0f);
  std::string_view name() const { return "one"; }
  mapg::Index observation_size() const { return 1; }
  mapg::Index action_size() const { return 1; }
  const VecF& action_low() const { return low; }
  const VecF& action_high() const { return high; }
  VecF reset(mapg::Rng&) { return VecF::Zero(1); }
  mapg::Step<float> step(const VecF&) { return {VecF::Zero(1), 0.0f, false, false}; }
};
static_assert(mapg::Env<OneFloatEnv>);

TEST_CASE("an update whose gradient overflows while its loss and policy value are finite is refused",
          "[agent][errors]") {
  using VecF = mapg::Vector<float>;
  OneFloatEnv env;
  const VecF s = VecF::Ones(1), a = VecF::Zero(1);
  mapg::Rng rng(3);
  SECTION("the actor's gradient: Q = 1e37, dQ/da = 1e40") {
    const mapg::MapgConfig config{.critic_hidden = {1, 1}, .gamma = 1.0, .batch_size = 1, .replay_capacity = 4};
    mapg::Ddpg<OneFloatEnv> agent(env, config, rng);
    agent.actor().parameters().setZero();
    agent.target_actor().parameters().setZero();
    agent.remember(s, a, 0, 0.0f, s, false);
    for (auto* critic : {&agent.critic(), &agent.target_critic()}) {
      critic->parameters() << 0.0f, 0.0f, 0.0f, 1e20f, 1e17f, 1e20f, 0.0f;  // W1, b1, W2 (state, action), b2, w3, b3
    }
    const VecF actor = agent.actor().parameters(), critic = agent.critic().parameters();
    CHECK_THROWS_WITH(agent.update(rng), Catch::Contains("actor gradient is not finite"));
    CHECK(VecF(agent.actor().parameters()) == actor);
    CHECK(VecF(agent.critic().parameters()) == critic);
    CHECK(agent.updates() == 0);
  }
  SECTION("the second critic of TD3, whose loss is finite and whose values the actor does not use") {
    const mapg::Td3Config config{.actor_critic = {.critic_hidden = {1, 1}, .batch_size = 1, .replay_capacity = 4},
                                 .policy_delay = 1};
    mapg::Td3<OneFloatEnv> agent(env, config, rng);
    agent.remember(s, a, 0, 0.0f, s, false);
    for (auto* critic : {&agent.critic(1), &agent.target_critic(1)}) {
      critic->parameters() << 0.0f, 1e-20f, 1e18f, 0.0f, 0.0f, 1e18f, 0.0f;  // Q = 1e16: dL/dW1 ~ 1e50
    }
    const VecF twin = agent.critic(1).parameters(), actor = agent.actor().parameters();
    CHECK_THROWS_WITH(agent.update(rng), Catch::Contains("critic gradient is not finite"));
    CHECK(VecF(agent.critic(1).parameters()) == twin);
    CHECK(VecF(agent.actor().parameters()) == actor);
  }
}

TEST_CASE("the agent's critic has the hidden layers and the action layer its config names", "[agent]") {
  TinyEnv env;
  mapg::Rng rng(6);
  auto config = lockstep_config();
  config.critic_hidden = {3, 4, 5};
  config.critic_action_layer = 2;
  mapg::Ddpg<TinyEnv> agent(env, config, rng);
  const auto layers = agent.critic().layers();
  REQUIRE(layers.size() == 4);
  CHECK(layers[0].inputs == 2);
  CHECK(layers[1].inputs == 3);
  CHECK(layers[2].inputs == 4 + 1);  // the action joins here
  CHECK(layers[3].inputs == 5);
  CHECK(agent.target_critic().parameters().size() == agent.critic().parameter_count());
  for (int i = 0; i < 8; ++i) {
    agent.remember(fill(2, 0.1 * i, 0.2), Vec::Constant(1, 0.1 * i), 0, 1.0, fill(2, 0.3, 0.1), false);
  }
  CHECK(std::isfinite(agent.update(rng).critic_loss));
  config.critic_action_layer = 3;
  CHECK_THROWS_WITH((mapg::Ddpg<TinyEnv>(env, config, rng)), Catch::Contains("MapgConfig.critic_action_layer"));
}

TEST_CASE("the off-policy core refuses an update's steps out of order, and a refused step changes nothing",
          "[agent][errors]") {
  TinyEnv env;
  mapg::Rng rng(5);
  auto config = lockstep_config();
  config.batch_size = 2;
  mapg::detail::OffPolicyCore<mapg::MapgNetworks<double>> core(env, config, 2, 2, 0, rng, {});
  for (int i = 0; i < 4; ++i) {
    core.remember(fill(2, 0.1 * i, 0.3), Vec::Constant(1, 0.5 - 0.25 * i), i % 2, 0.1 * i, fill(2, 0.2, 0.1), false,
                  "test");
  }
  const Vec actor = core.actor().parameters(), critic = core.critic(0).net.parameters();
  const auto out_of_order = [](std::string_view step) {
    return Catch::Contains(std::string(step) + ": called out of order");
  };
  const auto targets = [&] { core.set_targets(core.target_proposals(core.batch().next_observation), 2, rng); };

  CHECK_THROWS_WITH(core.apply_update(true), out_of_order("OffPolicyCore::apply_update"));
  CHECK_THROWS_WITH(core.set_targets(Mat(), 1, rng), out_of_order("OffPolicyCore::set_targets"));
  core.sample_batch(rng, "test");
  CHECK_THROWS_WITH(core.prepare_critic(0, "test"), out_of_order("OffPolicyCore::prepare_critic"));
  CHECK_THROWS_WITH(core.set_targets(Mat(), 3, rng), Catch::Contains("critics_used is 3; the agent has 2 critics"));
  targets();
  CHECK_THROWS_WITH(targets(), out_of_order("OffPolicyCore::set_targets"));
  CHECK_THROWS_WITH(core.prepare_critic(1, "test"), out_of_order("OffPolicyCore::prepare_critic"));
  CHECK_THROWS_WITH(core.prepare_actor(core.batch().observation, "test"),
                    out_of_order("OffPolicyCore::prepare_actor") && Catch::Contains("0 of 2 critics prepared"));
  core.prepare_critic(0, "test");
  CHECK_THROWS_WITH(core.apply_update(false), out_of_order("OffPolicyCore::apply_update"));
  core.prepare_critic(1, "test");
  CHECK_THROWS_WITH(core.prepare_critic(2, "test"), out_of_order("OffPolicyCore::prepare_critic"));
  CHECK_THROWS_WITH(core.apply_update(true), out_of_order("OffPolicyCore::apply_update"));
  CHECK(Vec(core.actor().parameters()) == actor);
  CHECK(Vec(core.critic(0).net.parameters()) == critic);
  CHECK(core.updates() == 0);

  core.prepare_actor(core.batch().observation, "test");
  CHECK_THROWS_WITH(core.prepare_actor(core.batch().observation, "test"), out_of_order("OffPolicyCore::prepare_actor"));
  CHECK_THROWS_WITH(core.apply_update(false), out_of_order("OffPolicyCore::apply_update"));
  core.apply_update(true);
  CHECK(core.updates() == 1);
  CHECK(Vec(core.actor().parameters()) != actor);
  CHECK(Vec(core.critic(0).net.parameters()) != critic);
  CHECK_THROWS_WITH(core.apply_update(true), out_of_order("OffPolicyCore::apply_update"));

  SECTION("sample_batch abandons an update in progress and starts anew") {
    core.sample_batch(rng, "test");
    targets();
    core.prepare_critic(0, "test");
    core.sample_batch(rng, "test");
    CHECK_THROWS_WITH(core.prepare_critic(1, "test"), out_of_order("OffPolicyCore::prepare_critic"));
    targets();
    CHECK_NOTHROW(core.prepare_critic(0, "test"));
  }
}

TEST_CASE("the same seed gives the same agent, bit for bit", "[agent]") {
  TinyEnv env;
  auto config = tiny_config();
  config.batch_size = 16;
  config.replay_capacity = 100;
  auto run = [&](std::uint64_t seed) {
    mapg::Rng rng(seed);
    mapg::Mapg<TinyEnv, 5> agent(env, config, rng);
    for (int t = 0; t < 100; ++t) {
      const Vec s = Vec::Constant(2, std::sin(t));
      const Vec a = agent.explore(s, rng);
      agent.remember(s, a, agent.last_head(), std::cos(t), s * 0.9, false);
      agent.update(rng);
    }
    return Vec(agent.actor().parameters());
  };
  CHECK(run(42) == run(42));
  CHECK(run(42) != run(43));
}
