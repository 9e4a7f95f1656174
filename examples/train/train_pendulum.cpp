// train's runs on the pendulum (see train/train_on.hpp).
#include "common/envs/pendulum.hpp"
#include "train/train_main.hpp"

template int mapg::examples::train_on<mapg::examples::PendulumEnv>(int, char**, const mapg::examples::RunChoice&,
                                                                             mapg::examples::Ranks&);
