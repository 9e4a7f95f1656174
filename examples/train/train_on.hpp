#pragma once
// The one entry point per env of train's translation units: `train_on<EnvKind>(argc, argv, choice, ranks)` trains
// the agent the command line names on that env, as this process's rank of `ranks` (defined in train/train_main.hpp,
// compiled in train_<family>.cpp).

#include "train/command_line.hpp"
#include "train/ranks.hpp"

namespace mapg::examples {

template <class EnvKind>
int train_on(int argc, char** argv, const RunChoice& choice, Ranks& ranks);

}  // namespace mapg::examples
