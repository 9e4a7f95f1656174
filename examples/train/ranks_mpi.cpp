// train's ranks when it is built with MPI: MPI is started only when the environment shows an MPI launch, so that
// a plain `train` never touches it.
#include "train/ranks.hpp"

#include <mapg/distributed/data_parallel.hpp>

#include <span>

namespace mapg::examples {

namespace {

class MpiRanks final : public Ranks {
public:
  MpiRanks(int* argc, char*** argv) : comm_(argc, argv), transport_(comm_) {}

  [[nodiscard]] int rank() const override { return comm_.rank(); }
  [[nodiscard]] int size() const override { return comm_.size(); }
  [[nodiscard]] RuntimeReplica replica() override {
    return comm_.size() == 1 ? RuntimeReplica() : RuntimeReplica(transport_);
  }
  [[nodiscard]] std::vector<std::uint64_t> gather(std::uint64_t mine) override {
    std::vector<std::uint64_t> all(static_cast<std::size_t>(comm_.size()));
    comm_.gather(std::span<const std::uint64_t>(&mine, 1), std::span<std::uint64_t>(all));
    return all;
  }
  [[noreturn]] void abort(int status) override {
    MPI_Abort(comm_.handle(), status);
    std::exit(status);  // MPI_Abort does not return; should it, the process still ends
  }

private:
  mpi::Communicator comm_;
  mpi::Transport transport_;
};

}  // namespace

std::unique_ptr<Ranks> join_ranks(int* argc, char*** argv) {
  if (mpi_launch_from_environment().variable.empty()) return std::make_unique<AloneRank>();
  return std::make_unique<MpiRanks>(argc, argv);
}

}  // namespace mapg::examples
