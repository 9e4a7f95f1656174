// mapg-experiment: runs an experiment file's grid of training runs (envs × agents × seeds) with the `train`
// program, several at a time, resumes it where it stopped, and writes the report (tables and figures).
//
//   mapg-experiment examples/experiments/pendulum-analysis.json --size quick
//   mapg-experiment examples/experiments/table-5.2.json --jobs 2 --out runs/table-5.2
//   mpirun -np 9 mapg-experiment examples/experiments/table-5.2.json     # 8 runs at a time over MPI ranks
//
// Before anything runs, train checks every env and agent's settings (`train ... --dry-run`), so that a bad
// setting stops the experiment at once with train's own message; the report script checks the reports
// (`experiment_report.py --check`), and runs whose ids come out alike are refused. Each run gets its own directory
// DIR/runs/<env>-<agent>-s<seed>/ with train's records, its output (log.txt), the runner's record of its
// arguments (run.json) and, while it is unfinished, a checkpoint saved every `checkpoint_every` steps. Ctrl-C or
// SIGTERM stops every run at the end of its episode with a checkpoint; the same command then continues each from
// there (bit for bit, as train --resume does), and skips the complete ones. When the grid has run (every run
// complete, or some failed), scripts/experiment_report.py writes DIR/report.md and DIR/figures/. The file format
// is in docs/experiments.md.
//
// The pieces: experiment/experiment_file.hpp (the file), experiment/cli.hpp (this command line),
// experiment/runner.hpp (train's checks, the loop over the runs, signals), experiment/run_pool.hpp (where the runs
// run: here, `--jobs` at a time), experiment/mpi_pool.hpp (or on the other ranks of an MPI launch),
// experiment/run_records.hpp (what is on disk), experiment/lock_file.hpp, and common/process.hpp (starting the
// children).

#include "common/command_line.hpp"
#include "common/mpi_launch.hpp"
#include "experiment/cli.hpp"
#include "experiment/run_pool.hpp"
#include "experiment/runner.hpp"
#ifdef MAPG_WITH_MPI
#include "experiment/mpi_pool.hpp"
#endif

#include <cstdio>
#include <optional>
#include <string>

#ifndef MAPG_REPORT_SCRIPT
#define MAPG_REPORT_SCRIPT "scripts/experiment_report.py"
#endif
#ifndef MAPG_PYTHON
#define MAPG_PYTHON "/usr/bin/python3"
#endif

namespace {

#ifdef MAPG_WITH_MPI
// Under mpirun: rank 0 runs the runner over an MpiPool of the other ranks, which serve runs. Every child (train, the
// report script) starts without the launch's variables, so that train runs alone.
int run_over_mpi(int* argc, char*** argv, mapg::experiment::RunnerOptions options, void (*usage)(std::FILE*)) {
  using namespace mapg::experiment;
  const mapg::mpi::Communicator comm(argc, argv);
  options.child.unset_environment_prefixes = mapg::examples::mpi_launch_variable_prefixes();
  if (comm.size() == 1) {
    LocalPool pool(options.jobs);
    return mapg::examples::exit_status_of("mapg-experiment", usage, [&] { return run_experiment(options, pool); });
  }
  if (comm.rank() != 0) return serve_runs(comm);
  // The pool first: whatever rank 0 does next, its destructor lets the serving ranks finish with it.
  MpiPool pool(comm, [] { return static_cast<long>(detail::stop_requests); });
  return mapg::examples::exit_status_of("mapg-experiment", usage, [&] {
    if (options.jobs_given && options.jobs != 1) {
      throw mapg::examples::UsageError{"--jobs " + std::to_string(options.jobs) + ": under mpirun each of the " +
                                       std::to_string(comm.size() - 1) +
                                       " ranks after rank 0 runs one run at a time; start more ranks instead"};
    }
    return run_experiment(options, pool);
  });
}
#endif

}  // namespace

int main(int argc, char** argv) {
  using namespace mapg::experiment;
  const auto usage = [](std::FILE* out) {
    std::fprintf(out, "usage: mapg-experiment FILE [options]; --help lists them\n");
  };
  std::optional<RunnerOptions> options;
  const int parsed = mapg::examples::exit_status_of("mapg-experiment", usage, [&] {
    options = parse_command_line(argc, argv);
    return 0;
  });
  if (parsed != 0 || !options) return parsed;  // a bad command line, or --help
  options->python = MAPG_PYTHON;
  options->report_script = MAPG_REPORT_SCRIPT;
  const mapg::examples::MpiLaunch launch = mapg::examples::mpi_launch_from_environment();
#ifdef MAPG_WITH_MPI
  if (!launch.variable.empty()) return run_over_mpi(&argc, &argv, *options, usage);
#endif
  return mapg::examples::exit_status_of("mapg-experiment", usage, [&] {
#ifndef MAPG_WITH_MPI
    if (!launch.variable.empty() && launch.ranks != 1) {
      mapg::fail("mapg-experiment", "was started as one of several MPI ranks (", launch.variable,
                 " is set) but built without MPI; install libopenmpi-dev and openmpi-bin and build it again");
    }
#endif
    LocalPool pool(options->jobs);
    return run_experiment(*options, pool);
  });
}
