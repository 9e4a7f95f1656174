// train's runs on the racing simulator (see train/train_on.hpp).
#include "common/envs/torcs.hpp"
#include "train/train_main.hpp"

template int mapg::examples::train_on<mapg::examples::RacingEnv>(int, char**, const mapg::examples::RunChoice&,
                                                                          mapg::examples::Ranks&);
