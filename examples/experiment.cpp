// mapg-experiment: runs an experiment file's grid of training runs (envs × agents × seeds) with the `train`
// program, several at a time, resumes it where it stopped, and writes the report (tables and figures).
//
//   mapg-experiment examples/experiments/pendulum-analysis.json --size quick
//   mapg-experiment examples/experiments/table-5.2.json --jobs 2 --out runs/table-5.2
//
// Before anything runs, train checks every env and agent's settings (`train ... --dry-run`), so that a bad
// setting stops the experiment at once with train's own message; the report script checks the reports
// (`experiment_report.py --check`), and runs whose ids come out alike are refused. Each run gets its own directory
// DIR/runs/<env>-<agent>-s<seed>/ with train's records, its output (log.txt), the runner's record of its
// arguments (run.json) and, while it is unfinished, a checkpoint saved every `checkpoint_every` steps. Ctrl-C or
// SIGTERM stops every run at the end of its episode with a checkpoint; the same command then continues each from
// there (bit for bit, as train --resume does), and skips the complete ones. When all are complete,
// scripts/experiment_report.py writes DIR/report.md and DIR/figures/. The file format is in docs/experiments.md.
//
// The pieces: experiment/experiment_file.hpp (the file), experiment/cli.hpp (this command line),
// experiment/runner.hpp (train's checks, the pool of runs, signals), experiment/run_records.hpp (what is on disk),
// experiment/lock_file.hpp, and common/process.hpp (starting the children).

#include "common/command_line.hpp"
#include "experiment/cli.hpp"
#include "experiment/runner.hpp"

#include <cstdio>

#ifndef MAPG_REPORT_SCRIPT
#define MAPG_REPORT_SCRIPT "scripts/experiment_report.py"
#endif
#ifndef MAPG_PYTHON
#define MAPG_PYTHON "/usr/bin/python3"
#endif

int main(int argc, char** argv) {
  const auto usage = [](std::FILE* out) {
    std::fprintf(out, "usage: mapg-experiment FILE [options]; --help lists them\n");
  };
  return mapg::examples::exit_status_of("mapg-experiment", usage, [&] {
    auto options = mapg::experiment::parse_command_line(argc, argv);
    if (!options) return 0;  // --help
    options->python = MAPG_PYTHON;
    options->report_script = MAPG_REPORT_SCRIPT;
    return mapg::experiment::run_experiment(*options);
  });
}
