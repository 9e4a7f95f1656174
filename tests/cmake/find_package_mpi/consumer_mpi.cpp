// The find_package_mpi consumer: an installed mapg::mpi compiles, links and starts MPI as one process.
#include <mapg/distributed/communicator.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  try {
    const mapg::mpi::Communicator comm(&argc, &argv);
    std::printf("mapg consumer (find_package_mpi): ok, rank %d of %d\n", comm.rank(), comm.size());
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "consumer: %s\n", error.what());
    return 1;
  }
}
