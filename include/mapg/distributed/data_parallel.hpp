#pragma once
// Data-parallel training of the off-policy agents over MPI, as OpenAI baselines ran DDPG under mpirun: every rank
// has its own env, replay, noise and seed; the parameters start as rank 0's; every update averages each network's
// flat gradient over the ranks before its Adam step (one MPI_Allreduce per network), so the replicas stay equal;
// the observation statistics take every rank's observations. Optional: needs MPI (CMake target mapg::mpi).

// Without MPI's headers this says so, and nothing else: the whole header stands under the check.
#if !__has_include(<mpi.h>) && !__has_include(<mpi/mpi.h>)  // as communicator.hpp looks for them
#error "mapg/distributed/data_parallel.hpp needs MPI's headers: link the target mapg::mpi (find_package(mapg COMPONENTS mpi)), or compile with mpicxx"
#else

// First: communicator.hpp includes MPI's header, for its C API only.
#include "mapg/distributed/communicator.hpp"

#include "mapg/agents/mapg.hpp"
#include "mapg/agents/runtime_replica.hpp"
#include "mapg/agents/svg0.hpp"
#include "mapg/agents/td3.hpp"
#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"
#include "mapg/train/checkpoint.hpp"
#include "mapg/train/parameter_hash.hpp"


#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace mapg::mpi {

/// The ReplicaSync (concepts.hpp) of a data-parallel run: one replica per rank of a Communicator, which must
/// outlive every agent made with it. Pass it as the last constructor argument of a DataParallel<Agent>.
class DataParallelSync {
public:
  static constexpr bool local = false;

  explicit DataParallelSync(const Communicator& comm) : comm_(&comm) {}

  [[nodiscard]] int replicas() const noexcept { return comm_->size(); }
  [[nodiscard]] const Communicator& communicator() const noexcept { return *comm_; }

  /// Every rank's parameters become rank 0's (MPI_Bcast).
  template <Scalar S>
  void share(std::span<S> parameters) const {
    comm_->broadcast(parameters, 0);
  }

  /// The mean of the gradients over the ranks, in place: one MPI_Allreduce, then a division by the rank count.
  /// Throws mapg::Error on every rank if the mean is not finite (a rank whose update failed its check hands in
  /// NaNs; see OffPolicyCore), so that no rank trains on it and none is left waiting.
  template <Scalar S>
  void average(std::span<S> gradients) const {
    comm_->sum(gradients);
    VectorMap<S> mean(gradients.data(), static_cast<Index>(gradients.size()));
    if (comm_->size() > 1) mean /= static_cast<S>(comm_->size());
    if (!mean.allFinite()) {
      mapg::fail("mapg::mpi::DataParallelSync", "the gradient averaged over ", comm_->size(),
                 " ranks is not finite (a rank's update failed its check); no rank applied it");
    }
  }

  /// Every rank's `mine`, rank 0's first (MPI_Allgather).
  template <Scalar S>
  void gather(std::span<const S> mine, std::span<S> all) const {
    comm_->gather(mine, all);
  }

private:
  const Communicator* comm_;
};

static_assert(ReplicaSync<DataParallelSync, float>);
static_assert(ReplicaSync<DataParallelSync, double>);

/// DataParallelSync behind ReplicaTransport's virtual interface: the MPI transport of a RuntimeReplica, for agents
/// whose sync is chosen when the program runs (train under mpirun, docs/distributed.md). The Communicator must
/// outlive it, and it must outlive every agent made with it.
class Transport final : public ReplicaTransport {
public:
  explicit Transport(const Communicator& comm) : sync_(comm) {}

  [[nodiscard]] int replicas() const override { return sync_.replicas(); }
  void share(std::span<float> values) override { sync_.share(values); }
  void share(std::span<double> values) override { sync_.share(values); }
  void average(std::span<float> values) override { sync_.average(values); }
  void average(std::span<double> values) override { sync_.average(values); }
  void gather(std::span<const float> mine, std::span<float> all) override { sync_.gather(mine, all); }
  void gather(std::span<const double> mine, std::span<double> all) override { sync_.gather(mine, all); }

private:
  DataParallelSync sync_;
};

/// `DataParallel<Agent>`: the off-policy agent type `Agent` (Mapg, Ddpg, Td3, Svg0, with any template arguments)
/// training data-parallel over MPI, e.g. `mpi::DataParallel<Mapg<Pendulum<float>, 10>>`. Construct it as Agent,
/// with DataParallelSync(comm) as the last argument.
template <class Agent>
struct DataParallelOf;

template <Env E, int M, Noise N, Sampler Smp, class Networks, class Sync>
struct DataParallelOf<Mapg<E, M, N, Smp, Networks, Sync>> {
  using type = Mapg<E, M, N, Smp, Networks, DataParallelSync>;
  using TrainSampler = Smp;
};
template <Env E, int M, Noise N, Sampler Smp, class Networks, class Sync>
struct DataParallelOf<Td3<E, M, N, Smp, Networks, Sync>> {
  using type = Td3<E, M, N, Smp, Networks, DataParallelSync>;
  using TrainSampler = Smp;
};
template <Env E, int M, Noise N, Sampler Smp, class Networks, class Sync>
struct DataParallelOf<Svg0<E, M, N, Smp, Networks, Sync>> {
  using type = Svg0<E, M, N, Smp, Networks, DataParallelSync>;
  using TrainSampler = Smp;
};

template <class Agent>
using DataParallel = typename DataParallelOf<Agent>::type;

/// A DataParallel<Agent> over `comm` with the default noise, sampler and networks of its type, e.g.
/// `auto agent = mpi::make_data_parallel<Mapg<Pendulum<float>, 10>>(comm, env, config, rng);`.
template <class Agent, class E, class Config>
[[nodiscard]] DataParallel<Agent> make_data_parallel(const Communicator& comm, const E& env, Config config,
                                                     Rng& rng) {
  using A = DataParallel<Agent>;
  return A(env, std::move(config), rng, typename A::NoiseType{}, typename DataParallelOf<Agent>::TrainSampler{},
           typename A::NetworksType{}, DataParallelSync(comm));
}

/// The seed of rank `rank` in a run seeded `seed`, as baselines gave it: seed + 1000000 · rank (rank 0 keeps the
/// run's seed, so a one-rank run is the single-process run).
[[nodiscard]] inline std::uint64_t rank_seed(std::uint64_t seed, int rank) {
  require(rank >= 0, "mapg::mpi::rank_seed", "a rank is not negative", rank);
  return replica_seed(seed, rank);
}

/// parameter_hash(agent) (train/parameter_hash.hpp): equal hashes on every rank show equal replicas.
using mapg::parameter_hash;

/// parameter_hash of every rank's agent, rank 0's first, on every rank (MPI_Allgather).
template <class Agent>
[[nodiscard]] std::vector<std::uint64_t> parameter_hashes(const Communicator& comm, Agent& agent) {
  const std::uint64_t mine = parameter_hash(agent);
  std::vector<std::uint64_t> all(static_cast<std::size_t>(comm.size()));
  comm.gather(std::span<const std::uint64_t>(&mine, 1), std::span<std::uint64_t>(all));
  return all;
}

}  // namespace mapg::mpi

#endif  // MPI's headers
