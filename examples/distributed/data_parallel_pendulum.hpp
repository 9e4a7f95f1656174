// Data-parallel MAPG over MPI (docs/distributed.md): every rank runs this with its own env, replay, noise and
// seed; the networks start as rank 0's and every update averages the gradients over the ranks, so all ranks end
// with the same networks. tests/mpi/ runs it on 1 and 2 ranks.
#pragma once

#include <mapg/distributed/data_parallel.hpp>
#include <mapg/envs/pendulum.hpp>
#include <mapg/train/loop.hpp>

#include <cstdint>
#include <cstdio>
#include <vector>

namespace distributed {

/// The single-process agent type; mapg::mpi::DataParallel<Agent> is the same agent, synchronised over MPI.
using Agent = mapg::Mapg<mapg::Pendulum<float>, 2>;

/// Trains this rank's replica on its own pendulum and returns it. Every rank of `comm` calls it together.
inline mapg::mpi::DataParallel<Agent> train_pendulum(const mapg::mpi::Communicator& comm,
                                                     const mapg::MapgConfig& config,
                                                     const mapg::TrainConfig& schedule, std::uint64_t seed) {
  mapg::Rng rng(mapg::mpi::rank_seed(seed, comm.rank()));  // seed + 1000000 · rank, as baselines did
  mapg::Pendulum<float> env;
  auto agent = mapg::mpi::make_data_parallel<Agent>(comm, env, config, rng);
  mapg::train(env, agent, schedule, rng);
  return agent;
}

/// A program's whole main: `mpirun -np 4 program` trains four replicas, and rank 0 prints their parameter hashes
/// (all equal). `int main(int argc, char** argv) { return distributed::run(argc, argv); }`
inline int run(int argc, char** argv) {
  const mapg::mpi::Communicator comm(&argc, &argv);  // starts MPI unless it runs already, and ends it
  auto agent = train_pendulum(comm, mapg::MapgConfig{}, {.steps = 30'000}, 1);
  const std::vector<std::uint64_t> hashes = mapg::mpi::parameter_hashes(comm, agent);
  for (std::size_t r = 0; comm.rank() == 0 && r < hashes.size(); ++r) {
    std::printf("rank %zu: %016llx\n", r, static_cast<unsigned long long>(hashes[r]));
  }
  return 0;
}

}  // namespace distributed
