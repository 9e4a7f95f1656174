// The MuJoCo adapter (examples/mujoco/mujoco_env.hpp): model loading and its errors, the error handler,
// state maps, bad input and MuJoCo's silent internal reset, determinism and explicit copies.

#include "mujoco/half_cheetah.hpp"
#include "mujoco/hopper.hpp"
#include "mujoco/humanoid.hpp"
#include "mujoco/walker2d.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace mj = mapg::mujoco;
using Catch::Matchers::Contains;

namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

mapg::Vector<float> random_action(mapg::Rng& rng, mapg::Index size) {
  mapg::Vector<float> a(size);
  for (mapg::Index i = 0; i < size; ++i) a[i] = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
  return a;
}

}  // namespace

TEST_CASE("mujoco: a missing model file is a mapg::Error naming the path", "[mujoco][adapter]") {
  const auto path = std::filesystem::temp_directory_path() / "mapg_no_such_model.xml";
  std::filesystem::remove(path);
  CHECK_THROWS_WITH(mj::Model::load(path), Contains("mapg_no_such_model.xml") && Contains("does not exist"));
  CHECK_THROWS_AS(mj::HopperEnv<>(mj::Hopper{}, {.model_dir = std::filesystem::temp_directory_path() / "none"}),
                  mapg::Error);
}

TEST_CASE("mujoco: a malformed model gives MuJoCo's message and the process survives", "[mujoco][adapter]") {
  const auto broken = write_temp("mapg_broken_model.xml", "<mujoco><worldbody><body><geom type=\"capsule\"");
  CHECK_THROWS_WITH(mj::Model::load(broken), Contains("mapg_broken_model.xml") && Contains("XML"));
  // MuJoCo 2.2.2 without autolimits: a range needs limited="true"; the compiler's own text comes through.
  const auto unlimited = write_temp("mapg_unlimited_model.xml",
                                    "<mujoco><worldbody><body><joint type=\"hinge\" range=\"-1 1\"/>"
                                    "<geom type=\"sphere\" size=\"0.1\"/></body></worldbody></mujoco>");
  CHECK_THROWS_WITH(mj::Model::load(unlimited), Contains("mapg_unlimited_model.xml") && Contains("limited"));
  // ... and MuJoCo still works afterwards.
  mj::HopperEnv<> env;
  mapg::Rng rng(3);
  CHECK(env.reset(rng).size() == 11);
  std::filesystem::remove(broken);
  std::filesystem::remove(unlimited);
}

TEST_CASE("mujoco: a model whose sizes differ from the task's is rejected", "[mujoco][adapter]") {
  const auto hopper = mj::Model::load(mj::default_model_dir() / "hopper.xml");
  CHECK_THROWS_WITH(mj::Walker2dEnv<>(hopper), Contains("walker2d") && Contains("nq = 6") && Contains("expects 9"));
  const auto no_ctrlrange = write_temp("mapg_no_ctrlrange.xml",
                                       "<mujoco><worldbody><body><joint name=\"j\" type=\"hinge\"/>"
                                       "<geom type=\"sphere\" size=\"0.1\"/></body></worldbody>"
                                       "<actuator><motor joint=\"j\"/></actuator></mujoco>");
  const auto model = mj::Model::load(no_ctrlrange);
  CHECK_THROWS_WITH(model->check_shape({.nq = 1, .nv = 1, .nu = 1}, "test"), Contains("ctrllimited"));
  std::filesystem::remove(no_ctrlrange);
}

TEST_CASE("mujoco: MuJoCo's error handler throws instead of exiting", "[mujoco][adapter]") {
  mj::install_handlers();
  CHECK_THROWS_WITH(mju_error("a test error"), Contains("MuJoCo error: a test error"));
  CHECK_THROWS_AS(mju_error_i("a test error %d", 7), mapg::Error);
  const long before = mj::warning_count();
  mju_warning("a test warning");
  CHECK(mj::warning_count() == before + 1);
  CHECK(mj::last_warning() == "a test warning");
}

TEST_CASE("mujoco: the state maps have MuJoCo's shapes and view mjData in place", "[mujoco][adapter]") {
  mj::HumanoidEnv<> env;
  mapg::Rng rng(5);
  env.reset(rng);
  const mj::Data& data = env.data();
  CHECK(data.qpos().size() == 24);
  CHECK(data.qvel().size() == 23);
  CHECK(data.ctrl().size() == 17);
  CHECK(data.qfrc_actuator().size() == 23);
  CHECK(data.xipos().rows() == 14);
  CHECK(data.xipos().cols() == 3);
  CHECK(data.cinert().cols() == 10);
  CHECK(data.cvel().cols() == 6);
  CHECK(data.cfrc_ext().rows() == 14);
  CHECK(data.qpos().data() == data.get()->qpos);
  // Row-major: row b of xipos is body b's COM, as MuJoCo lays it out.
  const int torso = env.model().body_id("torso");
  REQUIRE(torso == 1);
  CHECK(data.xipos()(torso, 2) == data.get()->xipos[3 * torso + 2]);
  CHECK(env.model().body_id("no_such_body") == -1);
}

TEST_CASE("mujoco: step before reset, after the end, with a wrong size or a NaN action is an error",
          "[mujoco][adapter]") {
  mj::HopperEnv<> env;
  mapg::Rng rng(1);
  const mapg::Vector<float> zero = mapg::Vector<float>::Zero(3);
  CHECK_THROWS_WITH(env.step(zero), Contains("hopper") && Contains("before reset"));
  env.reset(rng);
  CHECK_THROWS_WITH(env.step(mapg::Vector<float>::Zero(2)), Contains("size 2") && Contains("expected 3"));
  mapg::Vector<float> nan_action = zero;
  nan_action[1] = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(env.step(nan_action), Contains("hopper") && Contains("step 1") && Contains("action[1]") &&
                                              Contains("not finite"));
  // The rejected action changed nothing: the episode goes on from step 1.
  CHECK(env.episode_step() == 0);
  env.step(zero);
  CHECK(env.episode_step() == 1);
  // Run the episode out (a passive hopper falls), then one more step is an error.
  while (!env.step(zero).done()) {
  }
  CHECK_THROWS_WITH(env.step(zero), Contains("after the episode ended"));
}

TEST_CASE("mujoco: MuJoCo's silent reset on a bad state is reported, never trained on", "[mujoco][adapter]") {
  mj::HalfCheetahEnv<> env;
  mapg::Rng rng(2);
  env.reset(rng);
  env.step(mapg::Vector<float>::Zero(6));
  Eigen::VectorXd qpos = env.data().qpos();
  Eigen::VectorXd qvel = env.data().qvel();
  qvel[3] = 1e12;  // finite, but beyond MuJoCo's 1e10 bound: mj_checkVel resets the state
  env.set_state(qpos, qvel);
  const double time_before = env.data().time();
  CHECK(time_before > 0.0);
  CHECK_THROWS_WITH(env.step(mapg::Vector<float>::Zero(6)),
                    Contains("halfcheetah") && Contains("step 2") && Contains("reset the state internally"));
  CHECK(env.data().broken());
  CHECK_THROWS_WITH(env.step(mapg::Vector<float>::Zero(6)), Contains("reset() first"));
  // reset() starts a clean episode.
  env.reset(rng);
  CHECK_FALSE(env.data().broken());
  CHECK(env.step(mapg::Vector<float>::Zero(6)).observation.allFinite());
}

TEST_CASE("mujoco: set_state rejects wrong sizes and non-finite values", "[mujoco][adapter]") {
  mj::HopperEnv<> env;
  mapg::Rng rng(1);
  env.reset(rng);
  CHECK_THROWS_WITH(env.set_state(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(6)), Contains("nq = 6"));
  Eigen::VectorXd qpos = env.data().qpos();
  qpos[2] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(env.set_state(qpos, Eigen::VectorXd::Zero(6)), Contains("finite"));
}

TEST_CASE("mujoco: the same seed gives the same trajectory, bit for bit", "[mujoco][adapter]") {
  const auto model = mj::Model::load(mj::default_model_dir() / "walker2d.xml");
  mj::Walker2dEnv<double> a(model);
  mj::Walker2dEnv<double> b(model);
  mj::Walker2dEnv<double> c(model);
  mapg::Rng rng_a(42);
  mapg::Rng rng_b(42);
  mapg::Rng rng_c(43);
  const auto first_a = a.reset(rng_a);
  CHECK(first_a == b.reset(rng_b));
  CHECK(first_a != c.reset(rng_c));
  mapg::Rng actions(7);
  for (int t = 0; t < 200; ++t) {
    Eigen::VectorXd action(6);
    for (auto& x : action) x = mapg::uniform(actions, -1.0, 1.0);
    const auto sa = a.step(action);
    const auto sb = b.step(action);
    REQUIRE(sa.observation == sb.observation);
    REQUIRE(sa.reward == sb.reward);
    REQUIRE(sa.terminated == sb.terminated);
    if (sa.done()) {
      CHECK(a.reset(rng_a) == b.reset(rng_b));
    }
  }
}

TEST_CASE("mujoco: clone() copies the whole state, and the copy evolves independently", "[mujoco][adapter]") {
  mj::HopperEnv<double> env;
  mapg::Rng rng(9);
  env.reset(rng);
  mapg::Rng actions(1);
  for (int t = 0; t < 5; ++t) env.step(random_action(actions, 3).cast<double>());
  mj::HopperEnv<double> copy = env.clone();
  CHECK(copy.episode_step() == 5);
  CHECK(copy.data().qpos() == env.data().qpos());
  CHECK(copy.data().get() != env.data().get());
  const Eigen::VectorXd action = random_action(actions, 3).cast<double>();
  const auto s1 = env.step(action);
  const auto s2 = copy.step(action);
  CHECK(s1.observation == s2.observation);
  CHECK(s1.reward == s2.reward);
  copy.step(Eigen::VectorXd::Ones(3));
  CHECK(copy.data().qpos() != env.data().qpos());
  // Moving keeps the state.
  mj::HopperEnv<double> moved = std::move(copy);
  CHECK(moved.episode_step() == 7);
}

TEST_CASE("mujoco: the task configs are validated with the field and its value", "[mujoco][adapter]") {
  CHECK_THROWS_WITH(mj::HopperEnv<>(mj::Hopper{.config = {.ctrl_cost_weight = -1.0}}),
                    Contains("HopperConfig.ctrl_cost_weight") && Contains("-1"));
  CHECK_THROWS_WITH(mj::Walker2dEnv<>(mj::Walker2d{.config = {.healthy_z_low = 2.0, .healthy_z_high = 0.8}}),
                    Contains("Walker2dConfig.healthy_z"));
  CHECK_THROWS_WITH(mj::HopperEnv<>(mj::Hopper{}, {.max_episode_steps = 0}), Contains("max_episode_steps"));
}
