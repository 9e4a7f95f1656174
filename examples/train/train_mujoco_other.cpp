// train's runs on the MuJoCo tasks HalfCheetah, Swimmer and Humanoid (see train/train_on.hpp and
// train_mujoco_legged.cpp).
#include "common/envs/mujoco.hpp"
#include "train/train_main.hpp"

namespace mapg::examples {

template int train_on<MujocoEnv<mujoco::HalfCheetah>>(int, char**, const RunChoice&, Ranks&);
template int train_on<MujocoEnv<mujoco::Swimmer>>(int, char**, const RunChoice&, Ranks&);
template int train_on<MujocoEnv<mujoco::Humanoid>>(int, char**, const RunChoice&, Ranks&);

}  // namespace mapg::examples
