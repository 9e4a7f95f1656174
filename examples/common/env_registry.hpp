#pragma once
// The environments the programs know, by name. Each entry is a type with:
//   static constexpr std::string_view name, description;
//   using Config = ...; using Env = ...;   a described config (core/settings.hpp) and the mapg::Env it makes
//   static Config defaults(); static void validate(const Config&, std::string_view name);
//   static Env make(const Config&);        a fresh env (the training and the evaluation env are two)
//   static Json info(const Config&);       facts that are not settings (a model file, a library version)
// Adding an env is one header under envs/ and one line below (docs/guide.md shows it). The MuJoCo tasks are
// compiled in when CMake finds MuJoCo (MAPG_WITH_MUJOCO), the racing simulator with MAPG_WITH_TORCS.

#include "common/envs/pendulum.hpp"
#include "common/registry.hpp"

#ifdef MAPG_WITH_MUJOCO
#include "common/envs/mujoco.hpp"
#endif
#ifdef MAPG_WITH_TORCS
#include "common/envs/torcs.hpp"
#endif

namespace mapg::examples {

using EnvRegistry = Registry<PendulumEnv
#ifdef MAPG_WITH_MUJOCO
                             ,
                             MujocoEnv<mujoco::Hopper>, MujocoEnv<mujoco::Walker2d>, MujocoEnv<mujoco::HalfCheetah>,
                             MujocoEnv<mujoco::Swimmer>, MujocoEnv<mujoco::Humanoid>
#endif
#ifdef MAPG_WITH_TORCS
                             ,
                             RacingEnv
#endif
                             >;

}  // namespace mapg::examples
