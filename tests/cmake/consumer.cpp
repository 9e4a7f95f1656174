// A program outside mapg that uses it as a dependency, obtained the way MAPG_CONSUMER names (find_package,
// add_subdirectory or fetch_content); it must build against mapg::mapg alone and run. Driven by
// tests/cmake/run_consumer.cmake, which checks the last line it prints.

#include <mapg/mapg.hpp>

#include <cmath>
#include <cstdio>
#include <string>

int main() {
  static_assert(mapg::Scalar<float> && mapg::Scalar<double> && !mapg::Scalar<int>);
  int failures = 0;
  const auto check = [&failures](bool ok, const char* what) {
    if (!ok) {
      std::printf("FAILED: %s\n", what);
      ++failures;
    }
  };

  // The engine is deterministic per seed, and its uniform draws lie in [0, 1) with mean near 1/2
  // (4000 draws: the standard error of the mean is 0.0046, so 0.03 is over six of them).
  mapg::Rng a(7), b(7);
  double sum = 0.0;
  bool in_range = true;
  for (int i = 0; i < 4000; ++i) {
    const double x = mapg::uniform01(a);
    in_range = in_range && x >= 0.0 && x < 1.0;
    sum += x;
  }
  for (int i = 0; i < 4000; ++i) (void)mapg::uniform01(b);
  check(a == b, "two engines with one seed give one stream");
  check(in_range, "uniform01 stays in [0, 1)");
  check(sum / 4000.0 > 0.47 && sum / 4000.0 < 0.53, "uniform01 has mean near 1/2");

  // Eigen comes through mapg::mapg's usage requirements.
  mapg::Matrix<float> m = mapg::Matrix<float>::Identity(3, 3) * 2.0f;
  const mapg::Vector<float> v = mapg::Vector<float>::Ones(3);
  check((m * v).sum() == 6.0f, "an Eigen product through mapg's aliases");

  // The bundled environment, used through the Env concept: one episode start and one step.
  static_assert(mapg::Env<mapg::Pendulum<>>);
  mapg::Pendulum<> env;
  const mapg::Vector<float> first = env.reset(a);
  const mapg::Step<float> step = env.step(mapg::Vector<float>::Zero(env.action_size()));
  check(first.size() == env.observation_size() && step.observation.size() == env.observation_size(),
        "observations have the env's observation size");
  check(step.observation.allFinite() && std::isfinite(step.reward) && !step.done(),
        "a first step gives a finite observation and reward and does not end the episode");

  // Errors say where they happened.
  try {
    mapg::require(false, "consumer.value", "must be positive", -1);
    check(false, "mapg::require throws");
  } catch (const mapg::Error& error) {
    check(error.where() == "consumer.value", "mapg::Error names the field");
    check(std::string(error.what()).find("-1") != std::string::npos, "mapg::Error names the value");
  }

  // An agent trains a few hundred steps and its evaluation is finite.
  {
    mapg::MapgConfig config;
    config.replay_capacity = 1000;
    mapg::Mapg<mapg::Pendulum<>, 3> agent(env, config, a);
    mapg::TrainConfig schedule{.steps = 400, .warmup_steps = 100};
    const mapg::TrainSummary summary = mapg::train(env, agent, schedule, a);
    check(summary.steps == 400 && summary.updates == 300, "train runs its schedule");
    mapg::UniformHead sampler;
    const mapg::Evaluation evaluation = mapg::evaluate(env, agent, sampler, 2, a);
    check(std::isfinite(evaluation.mean), "evaluation gives a finite mean return");
  }

  if (failures != 0) return 1;
  std::printf("mapg consumer (%s): ok\n", MAPG_CONSUMER);
  return 0;
}
