// TD3 and SVG(0) on the shared off-policy core: TD3's target (twin minimum, smoothing within its clip) and
// its delayed actor; SVG(0)'s reparameterised policy gradient against finite differences; both with M heads.

#include <mapg/agents/mapg.hpp>
#include <mapg/agents/svg0.hpp>
#include <mapg/agents/td3.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/loop.hpp>
#include <mapg/noise/no_noise.hpp>

#include <catch2/catch.hpp>

#include "bounds_only_env.hpp"
#include "learning_state.hpp"

#include <cmath>
#include <limits>
#include <string_view>
#include <type_traits>
#include <vector>

namespace {

using Vec = mapg::Vector<double>;
using Mat = mapg::Matrix<double>;

// A three-dimensional observation, two actions in [−1, 3]; only its sizes and bounds matter here.
struct BoxEnv : BoundsOnlyEnv {
  BoxEnv() : BoundsOnlyEnv{"box", 3, Vec::Constant(2, -1.0), Vec::Constant(2, 3.0)} {}
};

mapg::MapgConfig small(mapg::MapgConfig config) {
  config.actor_hidden = {8};
  config.critic_hidden = {8, 8};
  config.batch_size = 6;
  config.replay_capacity = 50;
  config.output_init_scale = 0.5;
  return config;
}

template <class Agent>
void fill(Agent& agent, mapg::Rng& rng, int transitions) {
  for (int t = 0; t < transitions; ++t) {
    Vec s(3), s2(3), a(2);
    for (int i = 0; i < 3; ++i) s[i] = mapg::uniform(rng, -1, 1), s2[i] = mapg::uniform(rng, -1, 1);
    for (int i = 0; i < 2; ++i) a[i] = mapg::uniform(rng, -1, 3);
    agent.remember(s, a, static_cast<int>(mapg::uniform_index(rng, static_cast<std::uint64_t>(agent.heads()))),
                   mapg::uniform(rng, -1, 1), s2, t % 5 == 0);
  }
}

}  // namespace

TEST_CASE("TD3's target: minimum of the twin target critics over smoothed, clipped head actions", "[agent][td3]") {
  BoxEnv env;
  mapg::Rng rng(4);
  mapg::Td3Config config{.actor_critic = small(mapg::td3_actor_critic_defaults()), .target_noise = 0.4,
                         .target_noise_clip = 0.3};
  mapg::Td3<BoxEnv, 3, mapg::NoNoise> agent(env, config, rng);
  // Make the twins disagree so that the minimum matters.
  agent.target_critic(1).parameters() *= -1.0;
  fill(agent, rng, 40);
  agent.update(rng);

  const auto& batch = agent.last_batch();
  mapg::Mlp<double>::Workspace ws;
  const Mat unsmoothed = agent.target_actor().predict(batch.next_observation, ws);
  const Mat& smoothed = agent.last_smoothed_actions();
  REQUIRE(smoothed.rows() == 3 * 2);
  CHECK((smoothed - unsmoothed).cwiseAbs().maxCoeff() <= 0.3 + 1e-12);  // within the clip
  CHECK((smoothed - unsmoothed).cwiseAbs().maxCoeff() > 0.0);           // and really perturbed
  CHECK(smoothed.cwiseAbs().maxCoeff() <= 1.0);                          // inside the normalised box

  bool minimum_matters = false;
  for (mapg::Index i = 0; i < batch.observation.cols(); ++i) {
    double mean = 0;
    for (int m = 0; m < 3; ++m) {
      const Mat s = batch.next_observation.col(i);
      const Mat a = smoothed.col(i).segment(m * 2, 2);
      mapg::Critic<double>::Workspace w1, w2;
      const double q1 = agent.target_critic(0).predict(s, a, w1)(0, 0);
      const double q2 = agent.target_critic(1).predict(s, a, w2)(0, 0);
      minimum_matters |= q2 < q1;
      mean += std::min(q1, q2) / 3;
    }
    const double expected = batch.reward[i] + 0.99 * batch.continuation[i] * mean;
    CHECK(agent.last_targets()(0, i) == Approx(expected).epsilon(1e-12));
  }
  CHECK(minimum_matters);
}

TEST_CASE("TD3 updates the actor and the targets every policy_delay critic updates", "[agent][td3]") {
  BoxEnv env;
  mapg::Rng rng(5);
  mapg::Td3Config config{.actor_critic = small(mapg::td3_actor_critic_defaults()), .policy_delay = 3};
  mapg::Td3<BoxEnv> agent(env, config, rng);
  fill(agent, rng, 30);
  for (int u = 1; u <= 6; ++u) {
    const Vec actor_before = agent.actor().parameters();
    const Vec target_before = agent.target_critic(0).parameters();
    const Vec critic_before = agent.critic(1).parameters();
    const mapg::UpdateStats stats = agent.update(rng);
    const bool actor_turn = u % 3 == 0;
    INFO("update " << u);
    CHECK((Vec(agent.actor().parameters()) != actor_before) == actor_turn);
    CHECK((Vec(agent.target_critic(0).parameters()) != target_before) == actor_turn);
    CHECK(std::isnan(stats.mean_q) == !actor_turn);
    CHECK(Vec(agent.critic(1).parameters()) != critic_before);  // both twins learn every update
  }
}

TEST_CASE("TD3 and SVG(0) reject bad settings with the field name", "[agent][td3][svg0][errors]") {
  BoxEnv env;
  mapg::Rng rng(1);
  mapg::Td3Config td3{.actor_critic = small(mapg::td3_actor_critic_defaults())};
  td3.policy_delay = 0;
  CHECK_THROWS_WITH((mapg::Td3<BoxEnv>(env, td3, rng)), Catch::Contains("Td3Config.policy_delay"));
  td3.policy_delay = 2;
  td3.target_noise = -1;
  CHECK_THROWS_WITH((mapg::Td3<BoxEnv>(env, td3, rng)), Catch::Contains("Td3Config.target_noise"));
  td3.target_noise = 0.2;
  td3.actor_critic.gamma = 2;
  CHECK_THROWS_WITH((mapg::Td3<BoxEnv>(env, td3, rng)), Catch::Contains("Td3Config.gamma"));
  mapg::Svg0Config svg{.actor_critic = small({})};
  svg.epsilon_scale = std::nan("");
  CHECK_THROWS_WITH((mapg::Svg0<BoxEnv>(env, svg, rng)), Catch::Contains("Svg0Config.epsilon_scale"));
}

TEST_CASE("every agent's config() returns its own config type, as it was given", "[agent][td3][svg0]") {
  BoxEnv env;
  mapg::Rng rng(1);
  mapg::Td3Config td3_config{.actor_critic = small(mapg::td3_actor_critic_defaults()), .policy_delay = 3};
  const mapg::Td3<BoxEnv> td3(env, td3_config, rng);
  STATIC_REQUIRE(std::is_same_v<decltype(td3.config()), const mapg::Td3Config&>);
  CHECK(td3.config().policy_delay == 3);
  CHECK(td3.config().actor_critic.batch_size == 6);
  CHECK(td3.actor_critic_config().tau == td3_config.actor_critic.tau);
  CHECK(td3.batch_size() == 6);

  mapg::Svg0Config svg0_config{.actor_critic = small({}), .epsilon_scale = 0.25};
  const mapg::Svg0<BoxEnv> svg0(env, svg0_config, rng);
  STATIC_REQUIRE(std::is_same_v<decltype(svg0.config()), const mapg::Svg0Config&>);
  CHECK(svg0.config().epsilon_scale == 0.25);
  CHECK(svg0.actor_critic_config().replay_capacity == 50);

  const mapg::Mapg<BoxEnv, 2> mapg_agent(env, small({}), rng);
  STATIC_REQUIRE(std::is_same_v<decltype(mapg_agent.config()), const mapg::MapgConfig&>);
  CHECK(mapg_agent.config().batch_size == 6);
  CHECK(&mapg_agent.config() == &mapg_agent.actor_critic_config());
}

TEST_CASE("SVG(0)'s policy gradient is the reparameterised gradient of Q(s, pi(s, eps))", "[agent][svg0]") {
  BoxEnv env;
  mapg::Rng rng(6);
  mapg::Svg0Config config{.actor_critic = small({})};
  config.actor_critic.batch_size = 3;
  mapg::Svg0<BoxEnv, 2> agent(env, config, rng);
  REQUIRE(agent.actor().input_size() == 3 + 2);  // [s; ε]
  fill(agent, rng, 20);
  mapg::Mlp<double> actor_before = agent.actor();
  agent.update(rng);

  const Mat input = agent.last_actor_input();
  const Mat observations = agent.last_batch().observation;
  const std::vector<int> heads = agent.last_batch().head;
  REQUIRE((input.topRows(3) - observations).norm() == 0.0);
  REQUIRE(input.bottomRows(2).cwiseAbs().maxCoeff() > 0.0);  // ε was drawn
  mapg::Critic<double>& critic = agent.critic();              // the critic after its step, as the actor used it
  mapg::MultiHead layout(2, 2);
  auto loss = [&] {  // −(1/B) Σ Q(s_i, π_{j_i}(s_i, ε_i))
    mapg::Mlp<double>::Workspace ws;
    mapg::Critic<double>::Workspace cws;
    Mat selected(2, 3);
    layout.select(actor_before.predict(input, ws), heads, selected);
    return -critic.predict(observations, selected, cws).mean();
  };
  auto params = actor_before.parameters();
  Vec numeric(params.size());
  for (mapg::Index i = 0; i < params.size(); ++i) {
    const double saved = params[i];
    params[i] = saved + 1e-6;
    const double plus = loss();
    params[i] = saved - 1e-6;
    const double minus = loss();
    params[i] = saved;
    numeric[i] = (plus - minus) / 2e-6;
  }
  const Vec analytic = agent.actor().gradients();
  CHECK((analytic - numeric).norm() / (analytic.norm() + numeric.norm()) < 1e-6);
  CHECK(analytic.norm() > 0.0);
}

TEST_CASE("SVG(0) explores stochastically and evaluates at eps = 0", "[agent][svg0]") {
  BoxEnv env;
  mapg::Rng rng(7);
  mapg::Svg0Config config{.actor_critic = small({})};
  mapg::Svg0<BoxEnv> agent(env, config, rng);
  const Vec s = Vec::Constant(3, 0.2);
  const Vec a1 = agent.explore(s, rng);
  const Vec a2 = agent.explore(s, rng);
  CHECK(a1 != a2);
  mapg::UniformHead sampler;
  const Vec e1 = agent.act(s, sampler, rng);
  const Vec e2 = agent.act(s, sampler, rng);
  CHECK(e1 == e2);
  CHECK(e1 == agent.proposals(s).col(0));
  for (int t = 0; t < 100; ++t) {
    const Vec& a = agent.explore(s, rng);
    REQUIRE((a.array() >= -1.0).all());
    REQUIRE((a.array() <= 3.0).all());
  }
}

TEST_CASE("TD3 and SVG(0) are deterministic per seed", "[agent][td3][svg0]") {
  BoxEnv env;
  auto run_td3 = [&](std::uint64_t seed) {
    mapg::Rng rng(seed);
    mapg::Td3<BoxEnv, 2> agent(env, {.actor_critic = small(mapg::td3_actor_critic_defaults())}, rng);
    fill(agent, rng, 30);
    for (int u = 0; u < 10; ++u) agent.update(rng);
    return Vec(agent.actor().parameters());
  };
  auto run_svg = [&](std::uint64_t seed) {
    mapg::Rng rng(seed);
    mapg::Svg0<BoxEnv, 2> agent(env, {.actor_critic = small({})}, rng);
    fill(agent, rng, 30);
    for (int u = 0; u < 10; ++u) agent.update(rng);
    return Vec(agent.actor().parameters());
  };
  CHECK(run_td3(3) == run_td3(3));
  CHECK(run_svg(3) == run_svg(3));
  CHECK(run_svg(3) != run_svg(4));
}

TEST_CASE("TD3's episode records average Q over the updates that measured it", "[agent][td3][train]") {
  mapg::Pendulum<float> env;
  mapg::Rng rng(8);
  mapg::Td3Config config{};
  config.actor_critic.replay_capacity = 1000;
  mapg::Td3<mapg::Pendulum<float>> agent(env, config, rng);
  mapg::TrainConfig schedule{.steps = 600, .warmup_steps = 100};
  std::vector<mapg::EpisodeRecord> records;
  mapg::train(env, agent, schedule, rng, {.on_episode = [&](const mapg::EpisodeRecord& r) { records.push_back(r); }});
  REQUIRE(records.size() == 3);
  for (const auto& record : records) {
    CHECK(record.updates > 0);
    CHECK(std::isfinite(record.mean_q));  // half of TD3's updates have no actor step (mean_q NaN): skipped
    CHECK(std::isfinite(record.mean_critic_loss));
  }
}

TEST_CASE("TD3 with heads refuses a non-finite twin or policy value before any step is applied",
          "[agent][td3][errors]") {
  BoxEnv env;
  mapg::Rng rng(31);
  mapg::Td3Config config{.actor_critic = small(mapg::td3_actor_critic_defaults())};
  mapg::Td3<BoxEnv, 3> agent(env, config, rng);
  fill(agent, rng, 40);
  agent.update(rng);  // a critic-only update: the next one steps the actor as well
  REQUIRE((agent.updates() + 1) % config.policy_delay == 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("the second twin's loss, computed after the first twin's") {
    agent.critic(1).parameters().setConstant(nan);
    check_refused(agent, rng, [&] { agent.update(rng); }, Catch::Contains("critic loss is not finite"));
  }
  SECTION("the policy value, computed after both twins'") {
    agent.actor().parameters().setConstant(nan);
    check_refused(agent, rng, [&] { agent.update(rng); }, Catch::Contains("policy value is not finite"));
  }
}

TEST_CASE("SVG(0) refuses a non-finite policy value before the critic's step is applied", "[agent][svg0][errors]") {
  BoxEnv env;
  mapg::Rng rng(32);
  mapg::Svg0<BoxEnv, 2> agent(env, {.actor_critic = small({})}, rng);
  fill(agent, rng, 40);
  agent.update(rng);
  agent.actor().parameters().setConstant(std::numeric_limits<double>::quiet_NaN());
  check_refused(agent, rng, [&] { agent.update(rng); }, Catch::Contains("policy value is not finite"));
}
