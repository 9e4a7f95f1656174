// Your own Env (docs/guide.md §9): a point mass pushed towards the origin, written as a raw env that only
// computes, and made a complete mapg::Env by the adapters (checks, time limit). tests/test_guide.cpp runs it.
#pragma once

#include <mapg/mapg.hpp>

#include <cstdint>
#include <string_view>

namespace guide {

/// The raw env: physics and reward, nothing else. A unit mass on a plane, pushed by a force in [-1, 1]²; the
/// reward is minus the squared distance to the origin (and a little for the force). It needs no checks of its
/// own: CheckedEnv refuses bad actions before they reach `step`, and TimeLimit ends the episodes.
template <mapg::Scalar S = float>
class PointMassCore {
public:
  using Scalar = S;
  static constexpr double dt = 0.1;  ///< s per step

  [[nodiscard]] std::string_view name() const noexcept { return "point_mass"; }
  [[nodiscard]] mapg::Index observation_size() const noexcept { return 4; }  // position, velocity
  [[nodiscard]] mapg::Index action_size() const noexcept { return 2; }       // force
  [[nodiscard]] const mapg::Vector<S>& action_low() const noexcept { return low_; }
  [[nodiscard]] const mapg::Vector<S>& action_high() const noexcept { return high_; }

  /// Starts at rest, uniformly in [-1, 1]²; every random draw comes from the engine passed in.
  mapg::Vector<S> reset(mapg::Rng& rng) {
    position_ = {mapg::uniform(rng, -1.0, 1.0), mapg::uniform(rng, -1.0, 1.0)};  // a braced list draws x first
    velocity_.setZero();
    return observation();
  }

  mapg::Step<S> step(const Eigen::Ref<const mapg::Vector<S>>& action) {
    const Eigen::Vector2d force = action.template cast<double>().cwiseMax(-1.0).cwiseMin(1.0);
    velocity_ += force * dt;
    position_ += velocity_ * dt;
    mapg::Step<S> result;
    result.observation = observation();
    result.reward = static_cast<S>(-position_.squaredNorm() - 0.01 * force.squaredNorm());
    result.terminated = position_.norm() > 2.0;  // it left the arena: a true end, nothing to bootstrap from
    return result;
  }

private:
  [[nodiscard]] mapg::Vector<S> observation() const {
    mapg::Vector<S> obs(4);
    obs << position_.cast<S>(), velocity_.cast<S>();
    return obs;
  }

  mapg::Vector<S> low_ = mapg::Vector<S>::Constant(2, S(-1));
  mapg::Vector<S> high_ = mapg::Vector<S>::Constant(2, S(1));
  Eigen::Vector2d position_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
};

/// The env to train on: episodes truncated after 100 steps, every call checked (inner to outer).
template <mapg::Scalar S = float>
using PointMass = mapg::CheckedEnv<mapg::TimeLimit<PointMassCore<S>>>;

/// Any agent takes it like a shipped env: here MAPG with 4 heads, evaluated as in the thesis.
inline mapg::Evaluation train_point_mass(std::int64_t steps, std::uint64_t seed) {
  PointMass<float> env(std::in_place, PointMassCore<float>{}, 100);
  mapg::Rng rng(seed);
  mapg::Mapg<PointMass<float>, 4> agent(env, mapg::MapgConfig{}, rng);
  mapg::train(env, agent, {.steps = steps, .warmup_steps = steps / 10}, rng);
  return mapg::evaluate(env, agent, mapg::UniformHead{}, 10, rng);
}

}  // namespace guide
