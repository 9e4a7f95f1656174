// mapg-experiment: runs an experiment file's grid of training runs (envs × agents × seeds) with the `train`
// program, several at a time, resumes it where it stopped, and writes the report (tables and figures).
//
//   mapg-experiment examples/experiments/pendulum-analysis.json --size quick
//   mapg-experiment examples/experiments/table-5.2.json --jobs 2 --out runs/table-5.2
//
// Each run gets its own directory DIR/runs/<env>-<agent>-s<seed>/ with train's records, its output (log.txt), the
// runner's record of its arguments (run.json) and, while it is unfinished, a checkpoint saved every
// `checkpoint_every` steps. Ctrl-C or SIGTERM stops every run at the end of its episode with a checkpoint; the same
// command then continues each from there (bit for bit, as train --resume does), and skips the complete ones.
// When all are complete, scripts/experiment_report.py writes DIR/report.md and DIR/figures/.
// The file format is in docs/experiments.md.

#include "command_line.hpp"
#include "experiment/experiment_file.hpp"

#include <mapg/core/error.hpp>
#include <mapg/train/atomic_file.hpp>
#include <mapg/train/json_reader.hpp>
#include <mapg/train/json_writer.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef MAPG_REPORT_SCRIPT
#define MAPG_REPORT_SCRIPT "scripts/experiment_report.py"
#endif
#ifndef MAPG_PYTHON
#define MAPG_PYTHON "/usr/bin/python3"
#endif

namespace {

namespace fs = std::filesystem;
using mapg::examples::parse_integer;
using mapg::examples::UsageError;
using mapg::experiment::Experiment;
using mapg::experiment::Run;
using mapg::experiment::TrainSettings;

struct Options {
  std::string file;
  std::string size = "full";
  std::string out;  // default runs/<name>-<size>
  int jobs = 0;     // 0: the machine's cores
  std::string train;
  bool dry_run = false;
  bool wait = false;
  bool report = true;
  bool help = false;
};

void print_usage(std::FILE* out) {
  std::fprintf(out,
               "usage: mapg-experiment FILE [options]\n"
               "\n"
               "Runs the grid of an experiment file (envs x agents x seeds, docs/experiments.md) with the train\n"
               "program, --jobs at a time, and writes DIR/report.md with the tables and DIR/figures/. Run it again\n"
               "after a stop (Ctrl-C, SIGTERM, a kill) and it resumes: complete runs are skipped, unfinished ones\n"
               "continue from their last checkpoint.\n"
               "\n"
               "  --size NAME     the file's size to run: full (its own settings, default) or one of its \"sizes\",\n"
               "                  e.g. quick\n"
               "  --out DIR       where the runs and the report go (default runs/<name>-<size>)\n"
               "  --jobs N        runs at a time (default: the number of cores); an a3c run counts as its threads\n"
               "  --train PATH    the train program (default: the one beside this program)\n"
               "  --dry-run       list the runs, their state and their command lines; run nothing\n"
               "  --wait          if DIR is in use by another runner (or the runs of a killed one), wait for it\n"
               "  --no-report     do not write the report at the end\n"
               "  --help          this text\n"
               "\n"
               "Shipped experiments (examples/experiments/): table-5.2, table-5.3, torcs, pendulum-analysis,\n"
               "exploration; each has a quick size that finishes in minutes on 2 cores.\n");
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError{std::string(arg) + " needs a value"};
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      return o;
    } else if (arg == "--size") {
      o.size = value();
    } else if (arg == "--out") {
      o.out = value();
      if (o.out.empty()) throw UsageError{"--out needs a non-empty directory"};
    } else if (arg == "--jobs") {
      o.jobs = parse_integer<int>(arg, value());
      if (o.jobs < 1) throw UsageError{"--jobs must be at least 1, got " + std::to_string(o.jobs)};
    } else if (arg == "--train") {
      o.train = value();
    } else if (arg == "--dry-run") {
      o.dry_run = true;
    } else if (arg == "--wait") {
      o.wait = true;
    } else if (arg == "--no-report") {
      o.report = false;
    } else if (arg.starts_with("-")) {
      throw UsageError{"unknown option '" + std::string(arg) + "'"};
    } else if (o.file.empty()) {
      o.file = arg;
    } else {
      throw UsageError{"one experiment file at a time (got '" + o.file + "' and '" + std::string(arg) + "')"};
    }
  }
  if (o.file.empty()) throw UsageError{"no experiment file given"};
  if (o.jobs == 0) o.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return o;
}

// The train program beside this one (both are built into the same directory).
std::string default_train_program() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) mapg::fail("mapg-experiment", "cannot find its own location (", error.message(), "); give --train PATH");
  return (self.parent_path() / "train").string();
}

// Runs `argv` to completion with its output captured; returns its exit status and output.
std::pair<int, std::string> capture(const std::vector<std::string>& argv) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) mapg::fail("mapg-experiment", "pipe failed: ", std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) mapg::fail("mapg-experiment", "fork failed: ", std::strerror(errno));
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  std::string output;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) output.append(buffer, static_cast<std::size_t>(n));
    else if (n == 0 || errno != EINTR) break;
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), output};
}

// The envs `train` was built with (train --list-envs), to refuse a grid it cannot run before running any of it.
void check_envs(const std::string& train, const Experiment& experiment, const std::string& file) {
  const auto [status, output] = capture({train, "--list-envs"});
  if (status != 0) mapg::fail("mapg-experiment", "cannot run '", train, " --list-envs': ", output);
  std::vector<std::string> known;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) known.push_back(line);
  }
  for (const auto& env : experiment.envs) {
    const bool torcs_track = env.starts_with("torcs:") &&
                             std::find(known.begin(), known.end(), "torcs") != known.end();
    if (!torcs_track && std::find(known.begin(), known.end(), env) == known.end()) {
      std::string list;
      for (const auto& name : known) list += (list.empty() ? "" : ", ") + name;
      mapg::fail(file, "env '", env, "' is not built into ", train, " (it has: ", list, ")");
    }
  }
}

// --- The state of a run on disk ------------------------------------------------------------------------------

enum class RunState { fresh, resumable, complete };

struct RunFiles {
  fs::path dir, summary, checkpoint, record, log;

  explicit RunFiles(const fs::path& run_dir)
      : dir(run_dir),
        summary(run_dir / "summary.json"),
        checkpoint(run_dir / "checkpoint.bin"),
        record(run_dir / "run.json"),
        log(run_dir / "log.txt") {}
};

std::string run_record(const Run& run, const Experiment& experiment) {
  mapg::JsonWriter json;
  json.begin_object().field("format", "mapg.experiment.run").field("version", 1);
  json.field("id", run.id).field("env", run.env).field("agent", experiment.agents[run.agent].label);
  json.field("seed", run.seed);
  json.key("args").begin_array();
  for (const auto& arg : run.args) json.value(arg);
  json.end_array();
  json.end_object();
  return json.str();
}

// Where `run` stands, after checking that its directory belongs to it (the same train arguments).
RunState inspect(const Run& run, const Experiment& experiment, const RunFiles& files) {
  if (fs::exists(files.record)) {
    const mapg::JsonValue recorded = mapg::read_json_file(files.record);
    const mapg::JsonValue expected = mapg::parse_json(run_record(run, experiment));
    if (!(recorded.at("args") == expected.at("args"))) {
      mapg::fail("mapg-experiment", files.dir.string(), " holds a run with other settings than the experiment's (",
                 files.record.string(), "); use another --out, or delete that directory to run it anew");
    }
  }
  if (fs::exists(files.summary)) {
    const mapg::JsonValue summary = mapg::read_json_file(files.summary);
    if (summary.at("status").as_string() == "complete") return RunState::complete;
  }
  if (fs::exists(files.checkpoint)) return RunState::resumable;
  return RunState::fresh;
}

// --- Running ---------------------------------------------------------------------------------------------------

volatile std::sig_atomic_t stop_requests = 0;

extern "C" void on_stop_signal(int) { stop_requests = stop_requests + 1; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a signal wakes the runner's waitpid
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

struct Child {
  pid_t pid = 0;
  std::size_t run = 0;
  int slots = 1;
  std::chrono::steady_clock::time_point started;
};

// Starts `train args` for one run, its output appended to log.txt. The child leads its own process group (a
// terminal's Ctrl-C reaches only the runner, which stops the runs one by one) and gets SIGTERM if the runner dies,
// so that even a killed runner leaves checkpoints behind.
pid_t launch(const std::string& train, const std::vector<std::string>& args, const RunFiles& files) {
  const pid_t parent = ::getpid();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) mapg::fail("mapg-experiment", "fork failed: ", std::strerror(errno));
  if (pid > 0) return pid;

  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);  // the runner died before prctl took effect
  const int log = ::open(files.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) {
    std::fprintf(stderr, "mapg-experiment: cannot open %s: %s\n", files.log.c_str(), std::strerror(errno));
    ::_exit(126);
  }
  ::dup2(log, STDOUT_FILENO);
  ::dup2(log, STDERR_FILENO);
  std::vector<char*> argv{const_cast<char*>(train.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(train.c_str(), argv.data());
  std::fprintf(stderr, "mapg-experiment: cannot run %s: %s\n", train.c_str(), std::strerror(errno));
  ::_exit(127);
}

// The last lines of a run's log, for its failure message.
std::string tail_of(const fs::path& path, int lines) {
  std::ifstream in(path);
  std::vector<std::string> last;
  for (std::string line; std::getline(in, line);) {
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.erase(last.begin());
  }
  std::string text;
  for (const auto& line : last) text += "      " + line + "\n";
  return text;
}

// "-150.2 ± 240.3" of a complete run's first evaluation.
std::string evaluation_text(const RunFiles& files) {
  const mapg::JsonValue summary = mapg::read_json_file(files.summary);
  const mapg::JsonValue& first = summary.at("evaluations").as_array().at(0);
  char text[96];
  std::snprintf(text, sizeof text, "%.1f \u00b1 %.1f", first.at("mean").as_double(),
                3.0 * first.at("stddev").as_double());
  return text;
}

// Holds DIR/.lock for as long as this runner and the runs it started live (they inherit the descriptor).
void lock_directory(const fs::path& dir, bool wait) {
  const fs::path path = dir / ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) mapg::fail("mapg-experiment", "cannot open ", path.string(), ": ", std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return;
  if (!wait) {
    mapg::fail("mapg-experiment", dir.string(), " is in use by another mapg-experiment, or by the runs of one that ",
               "was killed and are still saving their checkpoints; try again, or pass --wait");
  }
  std::printf("waiting for the other runner of %s to finish\n", dir.string().c_str());
  std::fflush(stdout);
  while (::flock(fd, LOCK_EX) != 0) {
    if (errno != EINTR) mapg::fail("mapg-experiment", "cannot lock ", path.string(), ": ", std::strerror(errno));
    if (stop_requests > 0) mapg::fail("mapg-experiment", "stopped while waiting for ", path.string());
  }
}

int run_report(const fs::path& dir) {
  std::printf("report: %s %s %s\n", MAPG_PYTHON, MAPG_REPORT_SCRIPT, dir.string().c_str());
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) mapg::fail("mapg-experiment", "fork failed: ", std::strerror(errno));
  if (pid == 0) {
    const std::string target = dir.string();
    ::execl(MAPG_PYTHON, MAPG_PYTHON, MAPG_REPORT_SCRIPT, target.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "mapg-experiment: cannot run %s: %s\n", MAPG_PYTHON, std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int execute(const Options& o) {
  const Experiment experiment = mapg::experiment::load_experiment(o.file, o.size);
  const std::vector<Run> runs = mapg::experiment::expand(experiment);
  const fs::path dir = o.out.empty() ? fs::path("runs") / (experiment.name + "-" + experiment.size) : fs::path(o.out);
  const std::string train = o.train.empty() ? default_train_program() : o.train;
  check_envs(train, experiment, o.file);

  std::vector<RunFiles> files;
  for (const auto& run : runs) files.emplace_back(dir / "runs" / run.id);
  std::vector<RunState> states;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    states.push_back(fs::exists(files[i].dir) ? inspect(runs[i], experiment, files[i]) : RunState::fresh);
  }
  const auto count = [&](RunState s) { return std::count(states.begin(), states.end(), s); };

  std::printf("experiment %s (size %s): %zu runs, %lld steps each, into %s\n", experiment.name.c_str(),
              experiment.size.c_str(), runs.size(), static_cast<long long>(experiment.steps), dir.string().c_str());
  std::printf("  %ld complete, %ld to resume, %ld to start; %d at a time\n", static_cast<long>(count(RunState::complete)),
              static_cast<long>(count(RunState::resumable)), static_cast<long>(count(RunState::fresh)), o.jobs);
  if (o.dry_run) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const char* state = states[i] == RunState::complete ? "complete" : states[i] == RunState::resumable ? "resume" : "start";
      std::printf("%-9s %s:\n  %s", state, runs[i].id.c_str(), train.c_str());
      for (const auto& arg : runs[i].args) std::printf(" %s", arg.c_str());
      std::printf(" --out %s\n", files[i].dir.string().c_str());
    }
    return 0;
  }

  fs::create_directories(dir / "runs");
  install_stop_handlers();
  lock_directory(dir, o.wait);
  mapg::experiment::write_resolved(dir / "experiment.json", experiment, runs);

  const auto slots_of = [&](const Run& run) {
    const auto& agent = experiment.agents[run.agent];
    if (agent.algo != "a3c") return 1;
    TrainSettings settings = experiment.train;
    settings.merge(agent.train);
    return std::min(o.jobs, static_cast<int>(settings.threads.value_or(4)));
  };

  std::vector<Child> children;
  std::vector<std::size_t> failed;
  int free_slots = o.jobs;
  std::size_t next = 0;
  std::size_t finished = static_cast<std::size_t>(count(RunState::complete));
  bool stopping = false;
  const auto progress = [&] { return "[" + std::to_string(finished) + "/" + std::to_string(runs.size()) + "]"; };

  for (;;) {
    if (stop_requests > 0 && !stopping) {
      stopping = true;
      std::printf("stopping: each running run saves a checkpoint at the end of its episode\n");
      for (const auto& child : children) ::kill(child.pid, SIGTERM);
    }
    if (stop_requests > 1) {  // a second Ctrl-C: stop at once, the periodic checkpoints stay
      for (const auto& child : children) ::kill(child.pid, SIGKILL);
    }
    while (!stopping && next < runs.size()) {
      if (states[next] == RunState::complete) {
        ++next;
        continue;
      }
      const int slots = slots_of(runs[next]);
      if (slots > free_slots) break;
      const Run& run = runs[next];
      const RunFiles& f = files[next];
      fs::create_directories(f.dir);
      mapg::write_file_atomically(f.record, run_record(run, experiment), "mapg-experiment");
      std::vector<std::string> args = run.args;
      args.insert(args.end(), {"--out", f.dir.string(), "--no-plot"});
      // A3C saves when stopped only (its workers' streams are complete only once train_a3c returns).
      args.insert(args.end(), {"--checkpoint", f.checkpoint.string()});
      if (experiment.checkpoint_every > 0 && experiment.agents[run.agent].algo != "a3c") {
        args.insert(args.end(), {"--checkpoint-every", std::to_string(experiment.checkpoint_every)});
      }
      const bool resuming = fs::exists(f.checkpoint);
      if (resuming) args.insert(args.end(), {"--resume", f.checkpoint.string()});
      children.push_back({.pid = launch(train, args, f), .run = next, .slots = slots,
                          .started = std::chrono::steady_clock::now()});
      free_slots -= slots;
      std::printf("%s %s %s\n", progress().c_str(), resuming ? "resuming" : "started ", run.id.c_str());
      std::fflush(stdout);
      ++next;
    }
    if (children.empty()) break;

    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      mapg::fail("mapg-experiment", "waitpid failed: ", std::strerror(errno));
    }
    const auto child = std::find_if(children.begin(), children.end(), [&](const Child& c) { return c.pid == pid; });
    if (child == children.end()) continue;
    const std::size_t index = child->run;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - child->started).count();
    free_slots += child->slots;
    children.erase(child);
    const RunFiles& f = files[index];
    const bool exited_cleanly = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (exited_cleanly && fs::exists(f.summary)) {
      ++finished;
      if (!experiment.keep_checkpoints) fs::remove(f.checkpoint);
      std::printf("%s done     %s in %.1f s: %s\n", progress().c_str(), runs[index].id.c_str(), seconds,
                  evaluation_text(f).c_str());
    } else if (stopping && (exited_cleanly || (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL))) {
      std::printf("%s stopped  %s\n", progress().c_str(), runs[index].id.c_str());
    } else {
      failed.push_back(index);
      const std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                                : "was killed by signal " + std::to_string(WTERMSIG(status));
      std::printf("%s FAILED   %s: train %s; the end of %s:\n%s", progress().c_str(), runs[index].id.c_str(),
                  how.c_str(), f.log.string().c_str(), tail_of(f.log, 5).c_str());
    }
    std::fflush(stdout);
  }

  if (stopping) {
    std::printf("stopped with %zu of %zu runs complete; run the same command again to continue\n", finished,
                runs.size());
    return 130;
  }
  int report_status = 0;
  if (o.report) report_status = run_report(dir);
  if (!failed.empty()) {
    std::printf("%zu of %zu runs failed:", failed.size(), runs.size());
    for (const auto index : failed) std::printf(" %s", runs[index].id.c_str());
    std::printf("\n(their logs are in log.txt of each run; run the same command again to retry them)\n");
    return 1;
  }
  std::printf("all %zu runs complete: %s\n", runs.size(), dir.string().c_str());
  if (report_status != 0) {
    std::fprintf(stderr, "mapg-experiment: the report script failed (status %d); the runs are complete\n",
                 report_status);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return mapg::examples::exit_status_of("mapg-experiment", print_usage, [&] {
    const Options options = parse(argc, argv);
    if (options.help) {
      print_usage(stdout);
      return 0;
    }
    return execute(options);
  });
}
