#pragma once
// Where an experiment's runs run: RunPool is what the runner (experiment/runner.hpp) asks of it; LocalPool runs
// them as this machine's processes, `jobs` at a time; MpiPool (experiment/mpi_pool.hpp) hands them to the other
// ranks of an MPI launch.

#include "common/process.hpp"

#include <mapg/core/error.hpp>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <signal.h>

namespace mapg::experiment {

/// One run that ended: its index in the grid and how its train process ended.
struct EndedRun {
  std::size_t run = 0;
  examples::ProcessResult result{};
};

/// The runs' processes. The runner starts runs while `can_start` says so, then waits for one to end.
class RunPool {
public:
  virtual ~RunPool() = default;

  /// How many runs can run at once, for the runner's first lines ("2 at a time", "on 3 ranks").
  [[nodiscard]] virtual std::string capacity_text() const = 0;
  /// Whether a run of `slots` slots (an A3C run takes one per worker thread) can start now.
  [[nodiscard]] virtual bool can_start(int slots) const = 0;
  /// Starts run `run`: the train command `argv`, its output appended to `log`. Returns where it runs, for the
  /// runner's line ("" on this machine, " on rank 2 (node17)").
  virtual std::string start(std::size_t run, int slots, const std::vector<std::string>& argv,
                            const std::filesystem::path& log) = 0;
  /// Whether no run is running.
  [[nodiscard]] virtual bool idle() const = 0;
  /// Waits until a run ends; std::nullopt when a stop signal interrupted the wait (the runner acts on it).
  virtual std::optional<EndedRun> wait() = 0;
  /// Sends `signal` (SIGTERM: stop at the end of the episode with a checkpoint; SIGKILL) to every running run.
  virtual void signal_all(int signal) = 0;
  /// Where each running run runs, one line each, for a runner that is stopped.
  [[nodiscard]] virtual std::vector<std::string> running() const { return {}; }

protected:
  RunPool() = default;
  RunPool(const RunPool&) = default;
  RunPool& operator=(const RunPool&) = default;
};

/// The runs as child processes of this one, at most `jobs` slots at a time. Each leads its own process group, so
/// that a terminal's Ctrl-C reaches the runner only, and gets SIGTERM if the runner dies.
class LocalPool final : public RunPool {
public:
  explicit LocalPool(int jobs) : free_slots_(jobs), jobs_(jobs) {
    require(jobs >= 1, "--jobs", "must be at least 1", jobs);
  }

  [[nodiscard]] std::string capacity_text() const override { return std::to_string(jobs_) + " at a time"; }
  [[nodiscard]] bool can_start(int slots) const override { return slots <= free_slots_; }

  std::string start(std::size_t run, int slots, const std::vector<std::string>& argv,
                    const std::filesystem::path& log) override {
    const pid_t pid =
        examples::spawn_process(argv, {.output = log, .die_with_parent = true, .own_process_group = true});
    children_.push_back({.pid = pid, .run = run, .slots = slots});
    free_slots_ -= slots;
    return "";
  }

  [[nodiscard]] bool idle() const override { return children_.empty(); }

  std::optional<EndedRun> wait() override {
    for (;;) {
      const auto ended = examples::wait_any_process();
      if (!ended) return std::nullopt;
      const auto child = std::find_if(children_.begin(), children_.end(),
                                      [&](const Child& c) { return c.pid == ended->first; });
      if (child == children_.end()) continue;  // not a run's process
      const EndedRun run{.run = child->run, .result = ended->second};
      free_slots_ += child->slots;
      children_.erase(child);
      return run;
    }
  }

  void signal_all(int signal) override {
    for (const auto& child : children_) ::kill(child.pid, signal);
  }

private:
  struct Child {
    pid_t pid = 0;
    std::size_t run = 0;
    int slots = 1;
  };

  std::vector<Child> children_;
  int free_slots_;
  int jobs_;
};

}  // namespace mapg::experiment
