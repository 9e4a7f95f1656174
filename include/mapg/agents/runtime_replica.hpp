#pragma once
// RuntimeReplica: a ReplicaSync chosen when the program runs instead of when it is compiled. Alone it trains as a
// single process does; given a ReplicaTransport (mapg::mpi::Transport, in distributed/) it trains data-parallel.
// For programs that decide at start whether they are one replica of many, such as train under mpirun, without
// compiling every agent twice.

#include "mapg/concepts.hpp"

#include <cstdint>
#include <span>

namespace mapg {

/// How the replicas of a RuntimeReplica exchange buffers: the three collective calls of ReplicaSync
/// (concepts.hpp), for both scalar types, behind virtual functions. mapg::mpi::Transport is the MPI one.
class ReplicaTransport {
public:
  virtual ~ReplicaTransport() = default;

  /// The number of replicas (≥ 1).
  [[nodiscard]] virtual int replicas() const = 0;
  /// Afterwards every replica holds the first replica's `values`.
  virtual void share(std::span<float> values) = 0;
  virtual void share(std::span<double> values) = 0;
  /// Afterwards every replica holds the mean over the replicas, bit for bit the same everywhere; a mean that is
  /// not finite throws mapg::Error on every replica.
  virtual void average(std::span<float> values) = 0;
  virtual void average(std::span<double> values) = 0;
  /// `all` (replicas() · mine.size() entries) receives every replica's `mine`, in replica order.
  virtual void gather(std::span<const float> mine, std::span<float> all) = 0;
  virtual void gather(std::span<const double> mine, std::span<double> all) = 0;

protected:
  ReplicaTransport() = default;
  ReplicaTransport(const ReplicaTransport&) = default;
  ReplicaTransport& operator=(const ReplicaTransport&) = default;
};

/// The ReplicaSync of an agent that learns alone or data-parallel, as the program decides at run time.
///
/// Default-constructed it is alone: share and average leave their buffers as they are, and gather copies `mine`,
/// so the agent computes exactly what it computes with LocalReplica (it only makes the calls that LocalReplica's
/// agent compiles out). Constructed from a transport, which must outlive every agent made with it, it hands every
/// call to the transport.
class RuntimeReplica {
public:
  static constexpr bool local = false;

  RuntimeReplica() = default;
  explicit RuntimeReplica(ReplicaTransport& transport) noexcept : transport_(&transport) {}

  /// Whether it trains alone (no transport).
  [[nodiscard]] bool alone() const noexcept { return transport_ == nullptr; }
  [[nodiscard]] int replicas() const { return alone() ? 1 : transport_->replicas(); }

  template <Scalar S>
  void share(std::span<S> values) {
    if (!alone()) transport_->share(values);
  }
  template <Scalar S>
  void average(std::span<S> values) {
    if (!alone()) transport_->average(values);
  }
  template <Scalar S>
  void gather(std::span<const S> mine, std::span<S> all) {
    if (!alone()) {
      transport_->gather(mine, all);
      return;
    }
    for (std::size_t i = 0; i < mine.size(); ++i) all[i] = mine[i];
  }

private:
  ReplicaTransport* transport_ = nullptr;
};

static_assert(ReplicaSync<RuntimeReplica, float>);
static_assert(ReplicaSync<RuntimeReplica, double>);

/// The seed of replica `replica` (≥ 0) of a data-parallel run seeded `seed`, as baselines gave its MPI workers:
/// seed + 1000000 · replica. Replica 0 keeps the run's seed, so a one-replica run is the single-process run.
[[nodiscard]] constexpr std::uint64_t replica_seed(std::uint64_t seed, int replica) noexcept {
  return seed + 1'000'000ull * static_cast<std::uint64_t>(replica);
}

}  // namespace mapg
