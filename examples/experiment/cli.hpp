#pragma once
// mapg-experiment's command line (CLI11): `mapg-experiment FILE [--size NAME] [--jobs N] [--out DIR] ...`, with
// `--flag value` or `--flag=value`, `--help`, and errors that name the flag and the value.

#include "common/command_line.hpp"  // UsageError
#include "common/parse_flags.hpp"  // unexpected_words_message
#include "experiment/runner.hpp"

#include <mapg/core/error.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

namespace mapg::experiment {

inline constexpr const char* runner_description =
    "Runs the grid of an experiment file (envs x agents x seeds, docs/experiments.md) with the train program,\n"
    "--jobs at a time, and writes DIR/report.md with the tables and DIR/figures/. Before any run starts, each run's\n"
    "settings are checked by train itself (train --dry-run), the reports by the report script, and no two runs may\n"
    "share a directory. Run it again after a stop (Ctrl-C, SIGTERM, a kill) and it resumes: complete runs are\n"
    "skipped, unfinished ones continue from their last checkpoint. Unfinished runs start first, then the grid seed\n"
    "by seed: every cell's first seed before any cell's second. A run that needs more jobs than are free (an a3c\n"
    "run counts its threads) waits, and the runs after it that fit start meanwhile.\n"
    "Under mpirun (mpirun -np N mapg-experiment FILE) rank 0 hands the runs to the other N-1 ranks, one run each at\n"
    "a time, on a file system they share (docs/distributed.md).\n"
    "\n"
    "Shipped experiments (examples/experiments/): table-5.2, table-5.3, torcs, pendulum-analysis, exploration,\n"
    "hopper-ablation, hopper-seeds, torcs-study, td3-modern;\n"
    "each has a quick size that finishes in minutes on 2 cores.";

/// The train program beside this one (both are built into the same directory).
inline std::string train_beside_this_program() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) fail("mapg-experiment", "cannot find its own location (", error.message(), "); give --train PATH");
  return (self.parent_path() / "train").string();
}

/// The options of `argv`, or std::nullopt after printing the help (--help). A bad command line throws
/// examples::UsageError with CLI11's message, which names the flag and the value (`--jobs: ...`).
inline std::optional<RunnerOptions> parse_command_line(int argc, char** argv) {
  RunnerOptions o;
  CLI::App app{runner_description, "mapg-experiment"};
  app.get_formatter()->column_width(24);
  app.add_option("FILE", o.file, "the experiment file (JSON, format mapg.experiment version 2)")
      ->required()
      ->type_name("");
  app.add_option("--size", o.size,
                 "the file's size to run: full (its own settings) or one of its \"sizes\", e.g. quick")
      ->type_name("NAME")
      ->default_str("full");
  app.add_option("--out", o.out, "where the runs and the report go (default runs/<name>-<size>)")
      ->type_name("DIR")
      ->check([](const std::string& dir) { return dir.empty() ? std::string("needs a non-empty directory") : ""; });
  const auto* jobs = app.add_option("--jobs", o.jobs,
                                    "runs at a time (default: the number of cores); an a3c run counts as its threads")
                         ->type_name("N")
                         ->check(CLI::Range(1, 4096).description(""));
  app.add_option("--train", o.train, "the train program (default: the one beside this program)")->type_name("PATH");
  app.add_flag("--dry-run", o.dry_run,
               "check every setting with train --dry-run, list the runs in the order they would start, their state and "
               "command lines; run nothing");
  app.add_flag("--wait", o.wait,
               "if DIR is in use by another runner (or the runs of a killed one), wait for it to finish");
  app.add_option("--reuse", o.reuse,
                 "another experiment's output directory: a run not started here that is complete there with the same "
                 "train arguments is copied instead of trained again (repeatable)")
      ->type_name("DIR");
  bool no_report = false;
  app.add_flag("--no-report", no_report, "do not write the report at the end");
  if (const std::string message = examples::empty_assignment_message(argc, argv); !message.empty()) {
    throw examples::UsageError{message};
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app.help().c_str());
    return std::nullopt;
  } catch (const CLI::ExtrasError& error) {
    throw examples::UsageError{examples::unexpected_words_message(app, error)};
  } catch (const CLI::ParseError& error) {
    throw examples::UsageError{error.what()};
  }
  o.report = !no_report;
  o.jobs_given = jobs->count() > 0;
  if (!o.jobs_given) o.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.train.empty()) o.train = train_beside_this_program();
  return o;
}

}  // namespace mapg::experiment
