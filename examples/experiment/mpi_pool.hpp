#pragma once
// An experiment's grid over the ranks of an MPI launch (`mpirun -np N mapg-experiment FILE`, docs/distributed.md):
// rank 0 runs the runner with an MpiPool, which hands each run to an idle rank as it frees up (a dynamic queue);
// every other rank serves runs (serve_runs): it starts the train command it is given, with the runner's own
// arguments, so each run's records are what the local runner writes, and reports how it ended. The ranks need a
// file system they share for the experiment's directory. Needs MPI (this file is compiled only with it).

#include "common/mpi_launch.hpp"
#include "common/process.hpp"
#include "experiment/run_pool.hpp"

#include <mapg/core/error.hpp>
#include <mapg/distributed/communicator.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace mapg::experiment {

namespace mpi_detail {

/// The messages between rank 0 and the serving ranks, each one JSON text.
enum Tag : int {
  hello_tag = 1,   ///< serving rank → 0, once: {"host", "pid"}
  start_tag = 2,   ///< 0 → serving rank: {"run", "argv", "log"}
  ended_tag = 3,   ///< serving rank → 0: {"run", "exit_code", "signal"}
  signal_tag = 4,  ///< 0 → serving rank: {"signal"}, for its running run
  finish_tag = 5,  ///< 0 → serving rank: no more runs; it ends once its run (if any) has ended
};

inline void send(const mpi::Communicator& comm, int to, Tag tag, const nlohmann::json& message) {
  const std::string text = message.dump();
  mpi::detail::check(MPI_Send(text.data(), mpi::detail::count(text.size(), "MPI_Send"), MPI_CHAR, to, tag,
                              comm.handle()),
                     "MPI_Send");
}

/// A message waiting from `from` (MPI_ANY_SOURCE: anyone) with `tag` (MPI_ANY_TAG: any), received; else nothing.
struct Message {
  int from = 0;
  int tag = 0;
  nlohmann::json body;
};

inline std::optional<Message> poll(const mpi::Communicator& comm, int from = MPI_ANY_SOURCE, int tag = MPI_ANY_TAG) {
  int waiting = 0;
  MPI_Status status;
  mpi::detail::check(MPI_Iprobe(from, tag, comm.handle(), &waiting, &status), "MPI_Iprobe");
  if (waiting == 0) return std::nullopt;
  int length = 0;
  mpi::detail::check(MPI_Get_count(&status, MPI_CHAR, &length), "MPI_Get_count");
  std::string text(static_cast<std::size_t>(length), '\0');
  mpi::detail::check(MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, comm.handle(),
                              MPI_STATUS_IGNORE),
                     "MPI_Recv");
  return Message{.from = status.MPI_SOURCE, .tag = status.MPI_TAG, .body = nlohmann::json::parse(text)};
}

/// Waits for a message, polling (MPI has no wait that a signal interrupts); std::nullopt once `interrupted()`.
template <class Interrupted>
std::optional<Message> wait(const mpi::Communicator& comm, int from, int tag, Interrupted&& interrupted) {
  for (;;) {
    if (auto message = poll(comm, from, tag)) return message;
    if (interrupted()) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace mpi_detail

/// Rank 0's pool: every other rank of `comm` runs one run at a time. Built first on rank 0 (it waits for every
/// serving rank's hello), it tells them all to finish when destroyed, so that they end with rank 0 whatever
/// happened. `stop_requests()` counts the runner's stop signals: a new one ends a wait.
class MpiPool final : public RunPool {
public:
  MpiPool(const mpi::Communicator& comm, std::function<long()> stop_requests)
      : comm_(comm), stop_requests_(std::move(stop_requests)), ranks_(static_cast<std::size_t>(comm.size())) {
    for (int served = 1; served < comm.size(); ++served) {
      const auto message = mpi_detail::wait(comm_, MPI_ANY_SOURCE, mpi_detail::hello_tag, [] { return false; });
      Rank& rank = ranks_[static_cast<std::size_t>(message->from)];
      rank.host = message->body.at("host").get<std::string>();
      rank.pid = message->body.at("pid").get<long>();
    }
  }
  MpiPool(const MpiPool&) = delete;
  MpiPool& operator=(const MpiPool&) = delete;

  ~MpiPool() override {
    try {
      for (int r = 1; r < comm_.size(); ++r) {
        mpi_detail::send(comm_, r, mpi_detail::finish_tag, nlohmann::json::object());
      }
    } catch (const Error&) {
      // MPI failed: mpirun ends the job when this rank exits
    }
  }

  [[nodiscard]] std::string capacity_text() const override {
    return "one at a time on each of " + std::to_string(comm_.size() - 1) + " MPI ranks";
  }

  /// "rank 2 (node17, pid 4242)".
  [[nodiscard]] std::string rank_name(int r) const {
    const Rank& rank = ranks_[static_cast<std::size_t>(r)];
    return "rank " + std::to_string(r) + " (" + rank.host + ", pid " + std::to_string(rank.pid) + ")";
  }

  [[nodiscard]] bool can_start(int /*slots*/) const override { return idle_rank() > 0; }

  std::string start(std::size_t run, int /*slots*/, const std::vector<std::string>& argv,
                    const std::filesystem::path& log) override {
    const int r = idle_rank();
    if (r <= 0) fail("MpiPool::start", "no rank is free");
    mpi_detail::send(comm_, r, mpi_detail::start_tag, {{"run", run}, {"argv", argv}, {"log", log.string()}});
    ranks_[static_cast<std::size_t>(r)].run = run;
    return " on " + rank_name(r);
  }

  [[nodiscard]] bool idle() const override {
    for (const Rank& rank : ranks_) {
      if (rank.run) return false;
    }
    return true;
  }

  std::optional<EndedRun> wait() override {
    const long requests_at_start = stop_requests_();
    const auto message = mpi_detail::wait(comm_, MPI_ANY_SOURCE, mpi_detail::ended_tag,
                                          [&] { return stop_requests_() != requests_at_start; });
    if (!message) return std::nullopt;
    Rank& rank = ranks_[static_cast<std::size_t>(message->from)];
    rank.run.reset();
    EndedRun ended;
    ended.run = message->body.at("run").get<std::size_t>();
    ended.result.exit_code = message->body.at("exit_code").get<int>();
    ended.result.signal = message->body.at("signal").get<int>();
    return ended;
  }

  void signal_all(int signal) override {
    for (int r = 1; r < comm_.size(); ++r) {
      if (ranks_[static_cast<std::size_t>(r)].run) {
        mpi_detail::send(comm_, r, mpi_detail::signal_tag, {{"signal", signal}});
      }
    }
  }

  /// "rank 1 (node3, pid 812): run 4" for each busy rank: if the stop is mpirun's, because a rank died, mpirun
  /// names that rank, and these lines say which run it had.
  [[nodiscard]] std::vector<std::string> running() const override {
    std::vector<std::string> lines;
    for (int r = 1; r < comm_.size(); ++r) {
      const auto& run = ranks_[static_cast<std::size_t>(r)].run;
      if (run) lines.push_back(rank_name(r) + " is running run " + std::to_string(*run + 1) + " of the grid");
    }
    return lines;
  }

private:
  struct Rank {
    std::string host;
    long pid = 0;
    std::optional<std::size_t> run;
  };

  [[nodiscard]] int idle_rank() const {
    for (int r = 1; r < comm_.size(); ++r) {
      if (!ranks_[static_cast<std::size_t>(r)].run) return r;
    }
    return 0;
  }

  const mpi::Communicator& comm_;
  std::function<long()> stop_requests_;
  std::vector<Rank> ranks_;  // [0] is this rank, unused
};

/// A serving rank's whole life: it says hello, then starts each run rank 0 sends (its output appended to the
/// run's log, without the MPI launch's variables in its environment), passes rank 0's signals on to it, reports how
/// it ended, and returns 0 when rank 0 says finish. Its runs get SIGTERM if it dies, and so save a checkpoint.
inline int serve_runs(const mpi::Communicator& comm) {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  mpi_detail::send(comm, 0, mpi_detail::hello_tag,
                   {{"host", std::string(host)}, {"pid", static_cast<long>(::getpid())}});

  const examples::ProcessOptions child_options{.output = {}, .die_with_parent = true, .own_process_group = true,
                                               .unset_environment_prefixes = examples::mpi_launch_variable_prefixes()};
  struct Running {
    pid_t pid;
    std::size_t run;
  };
  std::optional<Running> running;
  bool finishing = false;
  const auto report = [&](std::size_t run, const examples::ProcessResult& result) {
    mpi_detail::send(comm, 0, mpi_detail::ended_tag,
                     {{"run", run}, {"exit_code", result.exit_code}, {"signal", result.signal}});
  };
  for (;;) {
    bool busy = false;
    if (running) {
      int status = 0;
      const pid_t pid = ::waitpid(running->pid, &status, WNOHANG);
      if (pid == running->pid) {
        report(running->run, examples::ProcessResult::from_wait_status(status));
        running.reset();
        busy = true;
      }
    }
    if (finishing && !running) return 0;
    if (const auto message = mpi_detail::poll(comm, 0)) {
      busy = true;
      if (message->tag == mpi_detail::start_tag) {
        const auto run = message->body.at("run").get<std::size_t>();
        auto options = child_options;
        options.output = message->body.at("log").get<std::string>();
        try {
          running = Running{examples::spawn_process(message->body.at("argv").get<std::vector<std::string>>(), options),
                            run};
        } catch (const Error& e) {
          // Told in the run's log, which the runner shows for a failed run.
          if (std::FILE* log = std::fopen(options.output.c_str(), "a")) {
            std::fprintf(log, "mapg-experiment (rank %d): %s\n", comm.rank(), e.what());
            std::fclose(log);
          }
          report(run, {.exit_code = 127, .signal = 0});
        }
      } else if (message->tag == mpi_detail::signal_tag) {
        if (running) ::kill(running->pid, message->body.at("signal").get<int>());
      } else if (message->tag == mpi_detail::finish_tag) {
        finishing = true;
        if (running) ::kill(running->pid, SIGTERM);  // rank 0 ended with runs running: they stop with a checkpoint
      }
    }
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace mapg::experiment
