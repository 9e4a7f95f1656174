#pragma once
// Running an experiment: its settings checked by train itself (`train --dry-run` once per env and agent), then
// its runs started by train in a RunPool (experiment/run_pool.hpp: `jobs` at a time here, or on the other ranks of
// an MPI launch), stopped cleanly on Ctrl-C or SIGTERM and resumed on the next start, and the report written at the
// end.

#include "common/command_line.hpp"  // UsageError
#include "common/process.hpp"
#include "experiment/experiment_file.hpp"
#include "experiment/lock_file.hpp"
#include "experiment/run_pool.hpp"
#include "experiment/run_records.hpp"

#include <mapg/core/error.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <signal.h>
#include <unistd.h>

namespace mapg::experiment {

/// What mapg-experiment was asked to do (its command line, experiment/command_line.hpp).
struct RunnerOptions {
  std::string file;
  std::string size = "full";
  std::string out;  ///< default runs/<name>-<size>
  int jobs = 1;
  bool jobs_given = false;  ///< --jobs was on the command line
  std::string train;  ///< the train program
  bool dry_run = false;
  bool wait = false;
  bool report = true;
  /// Output directories of other experiments: a run that has not started here and is complete there, with the same
  /// train arguments, is copied from there instead of trained again (--reuse).
  std::vector<std::string> reuse;
  std::string python = "/usr/bin/python3";
  std::string report_script = "scripts/experiment_report.py";
  /// How every child (train, the report script) is started: under MPI, without the launch's variables, so that
  /// train runs alone.
  examples::ProcessOptions child{};
};

/// What train said about one run's arguments: the message of `train ARGS --dry-run` when it refused them
/// (without the "train: " it starts with), empty when it took them; and its config.json.
struct TrainVerdict {
  std::string refusal;
  Json config;
};

/// The message of a program that failed, in its output `text`: the last line that starts with "PROGRAM: ", without
/// that prefix (a usage text or other output may come before or after it; warnings come before). Empty if none.
inline std::string message_of(const std::string& text, const std::string& program) {
  const std::string prefix = program + ": ";
  std::istringstream lines(text);
  std::string message;
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with(prefix)) message = line.substr(prefix.size());
  }
  return message;
}

/// Asks `train` whether it takes `args` as a real run would (`train ARGS --dry-run`, which prints the resolved
/// config.json and exits 0, or exits non-zero with a message naming the flag and value).
inline TrainVerdict ask_train(const std::string& train, std::vector<std::string> args,
                             const examples::ProcessOptions& child = {}) {
  args.insert(args.begin(), train);
  args.emplace_back("--dry-run");
  const examples::ProcessResult result = examples::run_captured(args, child);
  TrainVerdict verdict;
  if (!result.ok()) {
    // Its message is its last line that starts with its name, or else its first line.
    verdict.refusal = message_of(result.err, fs::path(train).filename().string());
    if (verdict.refusal.empty()) verdict.refusal = result.err.substr(0, result.err.find('\n'));
    if (verdict.refusal.empty()) verdict.refusal = "train " + result.describe() + " and said nothing";
    return verdict;
  }
  try {
    verdict.config = Json::parse(result.out);
  } catch (const Json::parse_error& error) {
    fail(examples::command_text(args), "printed no config.json: ", error.what());
  }
  return verdict;
}

/// Train's config.json for each run, after asking train once for each env and agent of the grid (the seed is the
/// only difference between the runs of a cell). mapg::Error when train refuses one, naming the file, the agent and
/// the env and giving train's own message:
/// `tiny.json: agents[1] ('M = 0') on env 'pendulum': --agent.heads: must be in [1, 1000] (got 0)`; and when the
/// agents' first samplers differ, so that the report could not compare them.
inline std::vector<Json> check_with_train(const std::string& train, const Experiment& experiment,
                                          const std::vector<Run>& runs, const examples::ProcessOptions& child = {}) {
  std::map<std::pair<std::string, std::size_t>, Json> cells;
  std::vector<Json> configs;
  for (const auto& run : runs) {
    const auto cell = cells.find({run.env, run.agent});
    if (cell != cells.end()) {
      configs.push_back(cell->second);
      continue;
    }
    TrainVerdict verdict = ask_train(train, run.args, child);
    if (!verdict.refusal.empty()) {
      fail(experiment.file, "agents[", run.agent, "] ('", experiment.agents[run.agent].label, "') on env '", run.env,
           "': ", verdict.refusal);
    }
    cells.emplace(std::pair{run.env, run.agent}, verdict.config);
    configs.push_back(std::move(verdict.config));
  }
  // The report compares the agents on their first sampler, the primary evaluation; an agent may add samplers of
  // its own (MAPG's greedy and fixed heads beside DDPG), each on the same episodes.
  const Json primary = samplers_of(configs.front(), experiment.file).front();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Json samplers = samplers_of(configs[i], experiment.file);
    if (samplers.front() == primary) continue;
    fail(experiment.file, "agents[", runs[i].agent, "] ('", experiment.agents[runs[i].agent].label,
         "') is evaluated first with the sampler ", samplers.front().dump(), ", agents[", runs.front().agent,
         "] with ", primary.dump(), "; the report compares the agents on their first sampler, so give every agent the ",
         "same first entry of evaluation.samplers");
  }
  return configs;
}

/// Asks the report script whether it takes the experiment's "reports" (`python3 script --check DIR` on a temporary
/// experiment.json), before any run starts: mapg::Error naming the file and the script's message when it refuses
/// them. A script that cannot be run is only warned about (the runs are still worth their time).
inline void check_reports(const std::string& python, const std::string& script, const Experiment& experiment,
                          const std::vector<Run>& runs, std::span<const Json> configs,
                          const examples::ProcessOptions& child = {}) {
  const fs::path dir = fs::temp_directory_path() / ("mapg-experiment-check-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  examples::ProcessResult result;
  try {
    write_json_file(dir / "experiment.json", experiment_record(experiment, runs, configs));
    result = examples::run_captured({python, script, "--check", dir.string()}, child);
  } catch (const Error& e) {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
    std::fprintf(stderr, "mapg-experiment: warning: the reports were not checked: %s\n", e.what());
    return;
  }
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  if (result.ok()) return;
  std::string message = message_of(result.err, "experiment_report");
  if (message.empty()) message = "the report script " + result.describe() + ": " + result.err;
  // The script names the temporary record; its key paths (reports[0].kind) are the file's own.
  const std::string record = (dir / "experiment.json").string();
  if (const auto at = message.find(record); at != std::string::npos) message.replace(at, record.size(), experiment.file);
  if (message.starts_with(experiment.file + ": ")) message.erase(0, experiment.file.size() + 2);
  fail(experiment.file, message);
}

namespace detail {

inline volatile std::sig_atomic_t stop_requests = 0;

extern "C" inline void on_stop_signal(int) { stop_requests = stop_requests + 1; }

// SIGINT and SIGTERM count stop requests. Without SA_RESTART, so that a signal wakes the runner's wait.
inline void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

inline const char* state_name(RunState state) {
  return state == RunState::complete ? "complete" : state == RunState::resumable ? "resume" : "start";
}

}  // namespace detail

/// The order in which the runner starts the runs of `experiment` (`runs`, in the grid's order, with their
/// `states`): the unfinished runs first, since their checkpoints hold work already done; then seed round by seed
/// round, so that a long grid stopped part-way has every cell at its first seeds rather than some cells at every
/// seed and others at none. Within a round, the grid's order (expand: env by env, then agent by agent).
inline std::vector<std::size_t> start_order(const Experiment& experiment, const std::vector<Run>& runs,
                                            const std::vector<RunState>& states) {
  const auto round = [&](std::size_t i) {
    return std::find(experiment.seeds.begin(), experiment.seeds.end(), runs[i].seed) - experiment.seeds.begin();
  };
  std::vector<std::size_t> order(runs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool a_resumes = states[a] == RunState::resumable, b_resumes = states[b] == RunState::resumable;
    if (a_resumes != b_resumes) return a_resumes;
    return round(a) < round(b);
  });
  return order;
}

/// Runs the experiment `o.file` as docs/experiments.md describes, its runs in `pool`; returns the program's exit
/// status (0: every run complete and the report written; 1: some failed; 130: stopped, to be continued by the same
/// command).
inline int run_experiment(const RunnerOptions& o, RunPool& pool) {
  const Experiment experiment = load_experiment(o.file, o.size);
  const std::vector<Run> runs = expand(experiment);
  const fs::path dir = o.out.empty() ? fs::path("runs") / (experiment.name + "-" + experiment.size) : fs::path(o.out);
  for (const auto& other : o.reuse) {
    if (!fs::is_directory(fs::path(other) / "runs")) {
      throw examples::UsageError{"--reuse " + other + ": not an output directory of mapg-experiment (it has no runs/)"};
    }
    std::error_code error;
    if (fs::equivalent(other, dir, error)) throw examples::UsageError{"--reuse " + other + ": is the output directory"};
  }
  const std::vector<Json> configs = check_with_train(o.train, experiment, runs, o.child);
  if (o.report) check_reports(o.python, o.report_script, experiment, runs, configs, o.child);
  if (!o.dry_run) {
    // The runs' states are read under the lock: with --wait, another runner may have moved them on meanwhile.
    examples::create_directory_of("--out", dir / "runs");
    detail::install_stop_handlers();
    lock_directory(dir, o.wait, [] { return detail::stop_requests > 0; });
  }

  // A run's config.json, as train would run it again: a setting the record predates has its default.
  const ConfigReader read_config = [&](const fs::path& config_file) {
    TrainVerdict verdict = ask_train(o.train, {"--config", config_file.string()}, o.child);
    if (!verdict.refusal.empty()) fail(config_file.string(), "train cannot run this record again: ", verdict.refusal);
    return verdict.config;
  };
  std::vector<RunFiles> files;
  std::vector<RunState> states;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    files.emplace_back(dir / "runs" / runs[i].id);
    states.push_back(inspect(runs[i], experiment, files.back(), configs[i], read_config));
  }
  // Runs that have not started here but are complete in a --reuse directory with the same arguments and settings:
  // all found first (a record there that cannot be read stops the runner before anything is copied), then copied,
  // and complete here too (listed as "reuse" by --dry-run, which copies nothing).
  std::vector<fs::path> complete_elsewhere(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const auto& other : o.reuse) {
      const RunFiles source(fs::path(other) / "runs" / runs[i].id);
      if (states[i] == RunState::fresh && holds_complete(runs[i], experiment, source, configs[i], read_config)) {
        complete_elsewhere[i] = source.dir;
        break;
      }
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (o.dry_run || complete_elsewhere[i].empty()) continue;
    copy_complete_run(complete_elsewhere[i], files[i]);
    states[i] = RunState::complete;
    std::printf("reused   %s: the complete run of %s\n", runs[i].id.c_str(), complete_elsewhere[i].string().c_str());
  }
  const std::vector<std::size_t> order = start_order(experiment, runs, states);
  const auto count = [&](RunState s) { return static_cast<long>(std::count(states.begin(), states.end(), s)); };
  std::printf("experiment %s (size %s): %zu runs, %lld steps each, into %s\n", experiment.name.c_str(),
              experiment.size.c_str(), runs.size(),
              static_cast<long long>(config_value(configs.front(), "train.steps", o.file).get<std::int64_t>()),
              dir.string().c_str());
  std::printf("  %ld complete, %ld to resume, %ld to start; %s\n", count(RunState::complete),
              count(RunState::resumable), count(RunState::fresh), pool.capacity_text().c_str());

  // Train's own arguments for a run beyond its settings: where it writes, and its checkpoints. A3C saves when
  // stopped only (its workers' streams are complete only once train_a3c returns). A complete run's checkpoint is
  // deleted unless kept: then it is not saved at the end either, so that the run ends at train.steps, as
  // `train --config` of its config.json does (a final checkpoint finishes the last episode first).
  const auto train_args = [&](std::size_t i) {
    const RunFiles& f = files[i];
    std::vector<std::string> args{o.train};
    args.insert(args.end(), runs[i].args.begin(), runs[i].args.end());
    args.insert(args.end(), {"--out", f.dir.string(), "--no-plot", "--checkpoint", f.checkpoint.string()});
    if (!experiment.keep_checkpoints) args.emplace_back("--no-final-checkpoint");
    if (experiment.checkpoint_every > 0 && experiment.agents[runs[i].agent].name != "a3c") {
      args.insert(args.end(), {"--checkpoint-every", std::to_string(experiment.checkpoint_every)});
    }
    if (states[i] == RunState::resumable) args.insert(args.end(), {"--resume", f.checkpoint.string()});
    return args;
  };
  if (o.dry_run) {
    for (const std::size_t i : order) {
      if (!complete_elsewhere[i].empty()) {
        std::printf("reuse     %s:\n  copied from %s\n", runs[i].id.c_str(), complete_elsewhere[i].string().c_str());
        continue;
      }
      std::printf("%-9s %s:\n  %s\n", detail::state_name(states[i]), runs[i].id.c_str(),
                  examples::command_text(train_args(i)).c_str());
    }
    return 0;
  }

  write_json_file(dir / "experiment.json", experiment_record(experiment, runs, configs));

  // An A3C run occupies as many of the jobs as it has worker threads.
  const auto slots_of = [&](std::size_t i) {
    if (experiment.agents[runs[i].agent].name != "a3c") return 1;
    const Json* threads = examples::detail::find_path(configs[i], "agent.threads");
    const int wanted = threads != nullptr && threads->is_number_integer() ? threads->get<int>() : 1;
    return std::clamp(wanted, 1, o.jobs);
  };

  std::vector<std::chrono::steady_clock::time_point> started(runs.size());
  std::vector<std::size_t> failed;
  // The runs not started yet, in the start order. A run that needs more of the jobs than are free (an A3C run)
  // waits, and the runs after it that fit start meanwhile: no job idles while a waiting run could use it, and the
  // wide run starts once enough jobs are free, at the latest when the narrower runs have ended.
  std::vector<std::size_t> waiting;
  std::copy_if(order.begin(), order.end(), std::back_inserter(waiting),
               [&](std::size_t i) { return states[i] != RunState::complete; });
  auto finished = static_cast<std::size_t>(count(RunState::complete));
  bool stopping = false;
  const auto progress = [&] { return "[" + std::to_string(finished) + "/" + std::to_string(runs.size()) + "]"; };

  for (;;) {
    if (detail::stop_requests > 0 && !stopping) {
      stopping = true;
      std::printf("stopping: each running run saves a checkpoint at the end of its episode\n");
      for (const auto& line : pool.running()) std::printf("  %s\n", line.c_str());
      std::fflush(stdout);
      pool.signal_all(SIGTERM);
    }
    if (detail::stop_requests > 1) {  // a second Ctrl-C: stop at once, the periodic checkpoints stay
      pool.signal_all(SIGKILL);
    }
    for (auto it = waiting.begin(); !stopping && it != waiting.end();) {
      const std::size_t i = *it;
      const int slots = slots_of(i);
      if (!pool.can_start(slots)) {
        ++it;
        continue;
      }
      const RunFiles& f = files[i];
      fs::create_directories(f.dir);
      write_json_file(f.record, run_record(runs[i], experiment));
      // A killed runner still leaves checkpoints behind: its pool's runs get SIGTERM when it dies.
      const std::string where = pool.start(i, slots, train_args(i), f.log);
      started[i] = std::chrono::steady_clock::now();
      std::printf("%s %s %s%s\n", progress().c_str(), states[i] == RunState::resumable ? "resuming" : "started ",
                  runs[i].id.c_str(), where.c_str());
      std::fflush(stdout);
      it = waiting.erase(it);
    }
    if (pool.idle()) break;

    const std::optional<EndedRun> ended = pool.wait();
    if (!ended) continue;  // a stop signal: act on it above
    const std::size_t index = ended->run;
    const examples::ProcessResult& result = ended->result;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started[index]).count();
    const RunFiles& f = files[index];
    if (result.ok() && fs::exists(f.summary)) {
      ++finished;
      if (!experiment.keep_checkpoints) fs::remove(f.checkpoint);
      std::printf("%s done     %s in %.1f s: %s\n", progress().c_str(), runs[index].id.c_str(), seconds,
                  evaluation_text(f).c_str());
    } else if (stopping && (result.ok() || result.signal == SIGKILL)) {
      std::printf("%s stopped  %s\n", progress().c_str(), runs[index].id.c_str());
    } else {
      failed.push_back(index);
      // train's error line, wherever it is in the log (a usage text may follow it); else the log's end.
      const std::string message = message_of(read_text(f.log), "train");
      if (!message.empty()) {
        std::printf("%s FAILED   %s: train %s: %s\n      (its output: %s)\n", progress().c_str(),
                    runs[index].id.c_str(), result.describe().c_str(), message.c_str(), f.log.string().c_str());
      } else {
        std::printf("%s FAILED   %s: train %s; the end of %s:\n%s", progress().c_str(), runs[index].id.c_str(),
                    result.describe().c_str(), f.log.string().c_str(), tail_of(f.log, 5).c_str());
      }
    }
    std::fflush(stdout);
  }

  if (stopping) {
    std::printf("stopped with %zu of %zu runs complete; run the same command again to continue\n", finished,
                runs.size());
    return 130;
  }
  examples::ProcessResult report;
  if (o.report) {
    const std::vector<std::string> command{o.python, o.report_script, dir.string()};
    std::printf("report: %s\n", examples::command_text(command).c_str());
    report = examples::run_process(command, o.child);
  }
  if (!failed.empty()) {
    std::printf("%zu of %zu runs failed:", failed.size(), runs.size());
    for (const auto index : failed) std::printf(" %s", runs[index].id.c_str());
    std::printf("\n(their logs are in log.txt of each run; run the same command again to retry them)\n");
    return 1;
  }
  std::printf("all %zu runs complete: %s\n", runs.size(), dir.string().c_str());
  if (!report.ok()) {
    std::fprintf(stderr, "mapg-experiment: the report script %s; the runs are complete\n", report.describe().c_str());
    return 1;
  }
  return 0;
}

}  // namespace mapg::experiment
