#pragma once
// Where a train process stands in an MPI launch (docs/distributed.md): alone, or rank r of the n ranks that
// mpirun, mpiexec or srun started, which train one agent data-parallel. train/ranks_mpi.cpp joins MPI when the
// environment shows such a launch; without MPI, train/ranks_alone.cpp refuses a launch of several ranks.

#include "common/mpi_launch.hpp"

#include <mapg/agents/runtime_replica.hpp>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace mapg::examples {

/// This process among the ranks that train one agent together. Every call but abort() is collective when there
/// are several ranks: every rank makes it, in the same order.
class Ranks {
public:
  virtual ~Ranks() = default;

  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// The ReplicaSync of this rank's agent: alone with one rank, over the ranks with several.
  [[nodiscard]] virtual RuntimeReplica replica() = 0;
  /// Every rank's `mine`, rank 0's first.
  [[nodiscard]] virtual std::vector<std::uint64_t> gather(std::uint64_t mine) = 0;
  /// Ends the whole launch with `status`, after a failure on this rank that the others would otherwise wait for
  /// in their next collective call.
  [[noreturn]] virtual void abort(int status) = 0;

protected:
  Ranks() = default;
  Ranks(const Ranks&) = default;
  Ranks& operator=(const Ranks&) = default;
};

/// One process on its own: rank 0 of 1.
class AloneRank final : public Ranks {
public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] RuntimeReplica replica() override { return {}; }
  [[nodiscard]] std::vector<std::uint64_t> gather(std::uint64_t mine) override { return {mine}; }
  [[noreturn]] void abort(int status) override { std::exit(status); }
};

/// This process's ranks: MPI's, when the environment shows an MPI launch (MPI is started here, with `argc` and
/// `argv` as MPI_Init takes them, and ended when the object is destroyed), else one rank alone. mapg::Error when
/// the launch has several ranks and train was built without MPI.
std::unique_ptr<Ranks> join_ranks(int* argc, char*** argv);

}  // namespace mapg::examples
