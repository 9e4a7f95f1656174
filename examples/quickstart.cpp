// Quickstart: MAPG with M = 10 action heads learns the pendulum swing-up, then is evaluated as in the thesis.
#include <mapg/mapg.hpp>

#include <cstdio>

int main() {
  using Env = mapg::Pendulum<float>;  // Pendulum-v1: 3 observations, 1 torque in [-2, 2], 200-step episodes
  Env env;
  mapg::Rng rng(1);  // every random draw comes from an engine you pass in

  // The defaults: the thesis's 64-64 ReLU networks and OU noise (§5.2.1), the DDPG paper's lr 1e-4 / 1e-3, τ 0.001.
  mapg::Mapg<Env, 10> agent(env, mapg::MapgConfig{}, rng);

  // The library prints nothing unless asked: here, the progress display on stderr.
  mapg::TrainConfig schedule{.steps = 30000, .warmup_steps = 1000, .progress = {.stream = stderr}};
  mapg::train(env, agent, schedule, rng);

  // Mean return ± 3σ over 100 noise-free episodes, executing a uniformly sampled head (thesis §5.3).
  const mapg::Evaluation result = mapg::evaluate(env, agent, mapg::UniformHead{}, 100, rng);
  std::printf("%s\n", mapg::format_evaluation(result, "uniform").c_str());
}
