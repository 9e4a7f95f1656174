// The five locomotion tasks against the fact sheet (Gymnasium v4 semantics, our own MJCF models): sizes,
// masses, timing, observation layout, reward terms by hand from qpos/qvel, termination and truncation.

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/swimmer.hpp"
#include "mujoco/walker2d.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mj = mapg::mujoco;
using Catch::Matchers::Contains;

namespace {

// The reference numbers of the tasks (envs.md §1.1–1.6: MuJoCo 2.2.2 loads of the Gymnasium models).
struct Facts {
  int nq, nv, nu;
  mapg::Index observation;
  double timestep;
  int frame_skip;
  double low, high;           // action range
  std::vector<double> masses;  // bodies 1..nbody-1, kg
  int integrator;
};

template <class E>
void check_facts(const Facts& facts) {
  E env;
  const mj::Model& model = env.model();
  CHECK(model.nq() == facts.nq);
  CHECK(model.nv() == facts.nv);
  CHECK(model.nu() == facts.nu);
  CHECK(env.observation_size() == facts.observation);
  CHECK(env.action_size() == facts.nu);
  CHECK(model.timestep() == Approx(facts.timestep));
  CHECK(E::TaskType::frame_skip == facts.frame_skip);
  CHECK(env.dt() == Approx(facts.timestep * facts.frame_skip));
  CHECK(model.get()->opt.integrator == facts.integrator);
  CHECK((env.action_low().array() == static_cast<float>(facts.low)).all());
  CHECK((env.action_high().array() == static_cast<float>(facts.high)).all());
  REQUIRE(model.nbody() == static_cast<int>(facts.masses.size()) + 1);
  double total = 0.0;
  for (int b = 1; b < model.nbody(); ++b) {
    INFO("body " << b);
    CHECK(model.body_mass()[b] == Approx(facts.masses[static_cast<std::size_t>(b - 1)]).epsilon(0.01));
    total += facts.masses[static_cast<std::size_t>(b - 1)];
  }
  CHECK(model.total_mass() == Approx(total).epsilon(0.01));
  mapg::Rng rng(1);
  const auto obs = env.reset(rng);
  CHECK(obs.size() == facts.observation);
  CHECK(obs.allFinite());
}

}  // namespace

TEST_CASE("mujoco tasks: models match the fact sheet (sizes, masses within 1%, dt, observation)", "[mujoco][task]") {
  SECTION("hopper") {
    check_facts<mj::HopperEnv<>>({6, 6, 3, 11, 0.002, 4, -1, 1, {3.6652, 4.0579, 2.7814, 5.3156}, mjINT_RK4});
  }
  SECTION("walker2d") {
    check_facts<mj::Walker2dEnv<>>(
        {9, 9, 6, 17, 0.002, 4, -1, 1, {3.6652, 4.0579, 2.7814, 3.1667, 4.0579, 2.7814, 3.1667}, mjINT_RK4});
  }
  SECTION("halfcheetah") {
    check_facts<mj::HalfCheetahEnv<>>(
        {9, 9, 6, 17, 0.01, 5, -1, 1, {6.2502, 1.5435, 1.5874, 1.0954, 1.4381, 1.2008, 0.8845}, mjINT_EULER});
  }
  SECTION("swimmer") {
    check_facts<mj::SwimmerEnv<>>({5, 5, 2, 8, 0.01, 4, -1, 1, {35.6047, 35.6047, 35.6047}, mjINT_RK4});
  }
  SECTION("humanoid") {
    check_facts<mj::HumanoidEnv<>>({24, 23, 17, 376, 0.003, 5, -0.4, 0.4,
                                    {8.9075, 2.2619, 6.6162, 4.7518, 2.7557, 1.7671, 4.7518, 2.7557, 1.7671,
                                     1.6611, 1.2295, 1.6611, 1.2295},
                                    mjINT_RK4});
    mj::HumanoidEnv<> env;
    CHECK(env.model().get()->opt.solver == mjSOL_PGS);
    CHECK(env.model().get()->opt.iterations == 50);
  }
  SECTION("swimmer fluid and hopper reference height") {
    mj::SwimmerEnv<> swimmer;
    CHECK(swimmer.model().get()->opt.density == 4000.0);
    CHECK(swimmer.model().get()->opt.viscosity == 0.1);
    mj::HopperEnv<> hopper;
    CHECK(hopper.model().qpos0()[1] == 1.25);  // rootz has ref 1.25: qpos[1] is the torso height
  }
}

TEST_CASE("mujoco tasks: reset noise has the task's scale and draws", "[mujoco][task]") {
  mapg::Rng rng(11);
  mj::HopperEnv<double> hopper;
  hopper.reset(rng);
  const Eigen::VectorXd hop_dev = hopper.data().qpos() - hopper.model().qpos0();
  CHECK(hop_dev.cwiseAbs().maxCoeff() <= 5e-3);
  CHECK(hop_dev.cwiseAbs().maxCoeff() > 0.0);
  CHECK(hopper.data().qvel().cwiseAbs().maxCoeff() <= 5e-3);
  // The first qpos noise is the first uniform draw of the engine: the draw order is qpos then qvel.
  mapg::Rng replay(11);
  CHECK(hop_dev[0] == Approx(mapg::uniform(replay, -5e-3, 5e-3)).margin(1e-15));

  mj::HalfCheetahEnv<double> cheetah;
  double max_vel = 0.0;
  for (int e = 0; e < 20; ++e) {
    cheetah.reset(rng);
    max_vel = std::max(max_vel, cheetah.data().qvel().cwiseAbs().maxCoeff());
  }
  // Normal draws with σ = 0.1: over 180 of them some exceed the uniform bound 0.1.
  CHECK(max_vel > 0.1);
  CHECK(max_vel < 0.6);
}

namespace {

// One scripted step from a seeded reset; the expected reward is rebuilt by hand from the raw mjData.
template <class E>
void check_scripted_step(E& env, const Eigen::VectorXd& action, double forward_weight, double ctrl_weight,
                         double alive, bool com_x) {
  mapg::Rng rng(21);
  env.reset(rng);
  const auto x_of = [&](const E& e) {
    const mjData* d = e.data().get();
    const mjModel* m = e.model().get();
    if (!com_x) return d->qpos[0];
    double mass = 0.0;
    double moment = 0.0;
    for (int b = 0; b < m->nbody; ++b) {
      mass += m->body_mass[b];
      moment += m->body_mass[b] * d->xipos[3 * b];
    }
    return moment / mass;
  };
  const double before = x_of(env);
  const auto result = env.step(action.cast<typename E::Scalar>());
  const double after = x_of(env);
  const double dt = env.model().get()->opt.timestep * E::TaskType::frame_skip;
  const double forward = forward_weight * (after - before) / dt;
  const double ctrl = ctrl_weight * action.squaredNorm();
  const auto& terms = env.last_reward();
  CHECK(terms.forward == Approx(forward).epsilon(1e-9));
  CHECK(terms.ctrl_cost == Approx(ctrl).epsilon(1e-12));
  CHECK(terms.healthy == alive);
  CHECK(terms.contact_cost == 0.0);
  CHECK(static_cast<double>(result.reward) == Approx(forward - ctrl + alive).epsilon(1e-6));
  CHECK(std::abs(after - before) > 0.0);  // the step moved the body, so the forward term is tested
}

}  // namespace

// The observation of the tasks that observe qpos from entry `skipped` on, then qvel: clipped to ±`velocity_clip`
// (Hopper, Walker2d) or as it is (`velocity_clip` = 0), rebuilt entry by entry from the raw mjData.
template <class E>
void check_position_velocity_observation(const E& env, int skipped, double velocity_clip) {
  const mjData* d = env.data().get();
  const mjModel* m = env.model().get();
  const auto obs = env.observation();
  const int positions = m->nq - skipped;
  REQUIRE(obs.size() == positions + m->nv);
  for (int i = 0; i < positions; ++i) CHECK(obs[i] == d->qpos[i + skipped]);
  for (int i = 0; i < m->nv; ++i) {
    const double v = d->qvel[i];
    CHECK(obs[positions + i] == (velocity_clip > 0 ? std::clamp(v, -velocity_clip, velocity_clip) : v));
  }
}

TEST_CASE("mujoco tasks: reward terms and observation rebuilt by hand on a scripted step", "[mujoco][task]") {
  SECTION("hopper") {
    mj::HopperEnv<double> env;
    Eigen::VectorXd a(3);
    a << 0.5, -0.7, 0.9;
    check_scripted_step(env, a, 1.0, 1e-3, 1.0, false);
    check_position_velocity_observation(env, 1, 10.0);  // qpos[1:] (5), clip(qvel, ±10) (6)
  }
  SECTION("walker2d") {
    mj::Walker2dEnv<double> env;
    Eigen::VectorXd a(6);
    a << 0.3, -0.2, 0.8, -1.0, 0.1, 0.6;
    check_scripted_step(env, a, 1.0, 1e-3, 1.0, false);
    check_position_velocity_observation(env, 1, 10.0);  // qpos[1:] (8), clip(qvel, ±10) (9)
  }
  SECTION("halfcheetah") {
    mj::HalfCheetahEnv<double> env;
    Eigen::VectorXd a(6);
    a << 1.0, -0.5, 0.25, 0.75, -1.0, 0.5;
    check_scripted_step(env, a, 1.0, 0.1, 0.0, false);
    check_position_velocity_observation(env, 1, 0.0);  // qpos[1:] (8), qvel (9), not clipped
  }
  SECTION("swimmer") {
    mj::SwimmerEnv<double> env;
    Eigen::VectorXd a(2);
    a << 1.0, -1.0;
    check_scripted_step(env, a, 1.0, 1e-4, 0.0, false);
    check_position_velocity_observation(env, 2, 0.0);  // qpos[2:] (3), qvel (5)
  }
  SECTION("humanoid") {
    mj::HumanoidEnv<double> env;
    Eigen::VectorXd a(17);
    for (int i = 0; i < 17; ++i) a[i] = 0.4 * std::sin(1.0 + i);
    check_scripted_step(env, a, 1.25, 0.1, 5.0, true);
    const mjData* d = env.data().get();
    const auto obs = env.observation();
    int at = 0;
    for (int i = 2; i < 24; ++i) CHECK(obs[at++] == d->qpos[i]);
    for (int i = 0; i < 23; ++i) CHECK(obs[at++] == d->qvel[i]);
    for (int i = 0; i < 140; ++i) CHECK(obs[at++] == d->cinert[i]);
    for (int i = 0; i < 84; ++i) CHECK(obs[at++] == d->cvel[i]);
    for (int i = 0; i < 23; ++i) CHECK(obs[at++] == d->qfrc_actuator[i]);
    for (int i = 0; i < 84; ++i) CHECK(obs[at++] == d->cfrc_ext[i]);
    CHECK(at == 376);
  }
}

TEST_CASE("mujoco tasks: humanoid contact forces appear once the feet touch (mj_rnePostConstraint)",
          "[mujoco][task]") {
  mj::HumanoidEnv<double> env;
  mapg::Rng rng(4);
  env.reset(rng);
  CHECK(env.data().cfrc_ext().squaredNorm() == 0.0);  // in the air at reset
  double largest = 0.0;
  int steps = 0;
  for (bool done = false; !done && steps < 200; ++steps) {
    done = env.step(Eigen::VectorXd::Zero(17)).done();
    largest = std::max(largest, env.data().cfrc_ext().squaredNorm());
  }
  CHECK(largest > 1e3);
  // A passive humanoid collapses: z < 1.0 after roughly 40 env steps (0.6 s).
  CHECK(steps > 20);
  CHECK(steps < 80);
}

// Resets `env`, sets qpos[index] = value (the rest as the reset left it) and takes one step with a zero action.
template <class E>
auto step_from_qpos(E& env, mapg::Rng& rng, int index, double value) {
  env.reset(rng);
  Eigen::VectorXd qpos = env.data().qpos();
  qpos[index] = value;
  env.set_state(qpos, env.data().qvel());
  return env.step(Eigen::VectorXd::Zero(env.action_size()));
}

TEST_CASE("mujoco tasks: termination on an unhealthy state", "[mujoco][task]") {
  mapg::Rng rng(8);
  SECTION("hopper: too low, tilted, or a state entry out of range") {
    mj::HopperEnv<double> env;
    const auto check_state = [&](int index, double value, bool expect_terminated, bool velocity) {
      env.reset(rng);
      Eigen::VectorXd qpos = env.data().qpos();
      Eigen::VectorXd qvel = env.data().qvel();
      (velocity ? qvel : qpos)[index] = value;
      env.set_state(qpos, qvel);
      const auto step = env.step(Eigen::VectorXd::Zero(3));
      CHECK(step.terminated == expect_terminated);
      if (expect_terminated) {
        CHECK(env.last_reward().healthy == 1.0);  // v4 pays the bonus on the terminal step too
        CHECK_THROWS(env.step(Eigen::VectorXd::Zero(3)));
      }
    };
    check_state(1, 0.5, true, false);   // z ≤ 0.7
    check_state(2, 0.5, true, false);   // pitch ≥ 0.2
    check_state(2, -0.5, true, false);  // pitch ≤ −0.2
    check_state(3, -0.5, false, false); // a bent thigh alone is healthy
    check_state(0, 150.0, true, true);  // qvel[0] ≥ 100: the unclipped velocity counts
  }
  SECTION("walker2d: z outside (0.8, 2.0) or pitch outside (−1, 1)") {
    mj::Walker2dEnv<double> env;
    for (const auto& [index, value, expected] :
         std::vector<std::tuple<int, double, bool>>{{1, 0.5, true}, {1, 2.5, true}, {2, 1.2, true}, {2, 0.5, false}}) {
      INFO("qpos[" << index << "] = " << value);
      CHECK(step_from_qpos(env, rng, index, value).terminated == expected);
    }
  }
  SECTION("humanoid: z outside (1.0, 2.0)") {
    mj::HumanoidEnv<double> env;
    CHECK(step_from_qpos(env, rng, 2, 0.8).terminated);
    CHECK(env.last_reward().healthy == 5.0);
  }
  SECTION("terminate_when_unhealthy = false: no termination and no bonus when unhealthy") {
    mj::HopperEnv<double> env(mj::Hopper{.config = {.terminate_when_unhealthy = false}});
    CHECK_FALSE(step_from_qpos(env, rng, 1, 0.5).terminated);
    CHECK(env.last_reward().healthy == 0.0);
  }
}

TEST_CASE("mujoco tasks: the 1000-step time limit truncates, it does not terminate", "[mujoco][task]") {
  const auto run = [](auto& env, mapg::Index action_size) {
    mapg::Rng rng(13);
    env.reset(rng);
    int steps = 0;
    for (;;) {
      Eigen::VectorXf action(action_size);
      for (auto& x : action) x = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
      const auto step = env.step(action);
      ++steps;
      REQUIRE_FALSE(step.terminated);
      if (step.truncated) break;
      REQUIRE(steps < 1000);
    }
    CHECK(steps == 1000);
    CHECK_THROWS_WITH(env.step(Eigen::VectorXf::Zero(action_size)), Contains("after the episode ended at step 1000"));
  };
  mj::HalfCheetahEnv<> cheetah;
  run(cheetah, 6);
  mj::SwimmerEnv<> swimmer;
  run(swimmer, 2);
  mj::HopperEnv<> short_hopper(mj::Hopper{}, {.max_episode_steps = 3});
  mapg::Rng rng(1);
  short_hopper.reset(rng);
  CHECK_FALSE(short_hopper.step(Eigen::VectorXf::Zero(3)).truncated);
  CHECK_FALSE(short_hopper.step(Eigen::VectorXf::Zero(3)).truncated);
  CHECK(short_hopper.step(Eigen::VectorXf::Zero(3)).truncated);
}
