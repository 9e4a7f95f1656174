// train's ranks when it is built without MPI: always one rank alone, and a launch of several refused (each rank
// would train the same run on its own and write the same records).
#include "train/ranks.hpp"

#include <mapg/core/error.hpp>

namespace mapg::examples {

std::unique_ptr<Ranks> join_ranks(int*, char***) {
  const MpiLaunch launch = mpi_launch_from_environment();
  if (!launch.variable.empty() && launch.ranks != 1) {
    fail("train", "was started as one of several MPI ranks (", launch.variable,
         " is set) but built without MPI; install libopenmpi-dev and openmpi-bin and build it again "
         "(docs/distributed.md)");
  }
  return std::make_unique<AloneRank>();
}

}  // namespace mapg::examples
