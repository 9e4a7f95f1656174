// train's runs on the MuJoCo tasks (see train/train_on.hpp).
#include "common/envs/mujoco.hpp"
#include "train/train_main.hpp"

namespace mapg::examples {

template int train_on<MujocoEnv<mujoco::Hopper>>(int, char**, const RunChoice&);
template int train_on<MujocoEnv<mujoco::Walker2d>>(int, char**, const RunChoice&);
template int train_on<MujocoEnv<mujoco::HalfCheetah>>(int, char**, const RunChoice&);
template int train_on<MujocoEnv<mujoco::Swimmer>>(int, char**, const RunChoice&);
template int train_on<MujocoEnv<mujoco::Humanoid>>(int, char**, const RunChoice&);

}  // namespace mapg::examples
