// train's runs on the MuJoCo tasks that walk or hop (see train/train_on.hpp); the other tasks are in
// train_mujoco_other.cpp, so that the two compile in parallel.
#include "common/envs/mujoco.hpp"
#include "train/train_main.hpp"

namespace mapg::examples {

template int train_on<MujocoEnv<mujoco::Hopper>>(int, char**, const RunChoice&, Ranks&);
template int train_on<MujocoEnv<mujoco::Walker2d>>(int, char**, const RunChoice&, Ranks&);

}  // namespace mapg::examples
