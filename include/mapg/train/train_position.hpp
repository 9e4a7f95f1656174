#pragma once
// TrainPosition: where a training run stands between two episodes, the counts a checkpoint stores and a resumed
// run starts from. Its own header, so that checkpoints need not include the training loop.

#include <cstdint>

namespace mapg {

/// Where a run stands between two episodes: what a checkpoint stores so that `train` can go on from there
/// (TrainHooks::resume) exactly as the uninterrupted run would have. `TrainSummary::position()` gives it.
struct TrainPosition {
  std::int64_t steps = 0;     ///< env steps done
  std::int64_t episodes = 0;  ///< episodes finished
  std::int64_t updates = 0;   ///< gradient updates run
};

}  // namespace mapg
