#pragma once
// Child processes for the example programs: start a program with its arguments (no shell), optionally with its
// output sent to a file or captured, optionally tied to the life of its parent, and wait for it with its exit
// decoded into a sentence. The one place the programs fork and exec.
//
//   const auto result = run_process({"/usr/bin/python3", script, dir});          // waits
//   if (!result.ok()) fail("train", "the plot script ", result.describe());       // "exited with status 1"
//
//   const pid_t pid = spawn_process({train, "--seed=1"}, {.output = log, .die_with_parent = true});
//   ... wait_any_process() ...                                                   // a pool of children
//
// POSIX (fork, execv, waitpid); `die_with_parent` uses Linux's PR_SET_PDEATHSIG.

#include <mapg/core/error.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

namespace mapg::examples {

/// How a child is started. The defaults: it shares the parent's terminal, output and process group.
struct ProcessOptions {
  /// When not empty, the child's stdout and stderr are appended to this file (created if missing).
  std::filesystem::path output{};
  /// The child gets SIGTERM when the parent dies, even by SIGKILL (Linux's PR_SET_PDEATHSIG), so that a killed
  /// parent leaves no orphans running on.
  bool die_with_parent = false;
  /// The child leads a process group of its own: a terminal's Ctrl-C then reaches the parent only, which stops
  /// its children itself (e.g. one by one, each saving its state).
  bool own_process_group = false;
  /// The environment variables whose names start with one of these are left out of the child's environment (e.g.
  /// "OMPI_": the child of an MPI rank that must not take itself for one). Empty: the parent's whole environment.
  std::vector<std::string> unset_environment_prefixes{};
};

/// How a child ended, and (from `run_captured`) what it wrote.
struct ProcessResult {
  int exit_code = 0;  ///< its exit status, when it exited
  int signal = 0;     ///< the signal that killed it, or 0 when it exited
  std::string out{};  ///< its stdout, when captured
  std::string err{};  ///< its stderr, when captured

  /// Exited with status 0.
  [[nodiscard]] bool ok() const noexcept { return signal == 0 && exit_code == 0; }

  /// "exited with status 2", "was killed by signal 9 (Killed)".
  [[nodiscard]] std::string describe() const {
    if (signal == 0) return "exited with status " + std::to_string(exit_code);
    const char* name = ::strsignal(signal);
    return "was killed by signal " + std::to_string(signal) + (name != nullptr ? " (" + std::string(name) + ")" : "");
  }

  /// The status a shell would report: the exit status, or 128 + the signal.
  [[nodiscard]] int shell_status() const noexcept { return signal == 0 ? exit_code : 128 + signal; }

  /// From a status of waitpid.
  [[nodiscard]] static ProcessResult from_wait_status(int status) {
    ProcessResult result;
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
    else result.exit_code = WEXITSTATUS(status);
    return result;
  }
};

/// `argv` as one line, for messages and listings.
inline std::string command_text(const std::vector<std::string>& argv) {
  std::string text;
  for (const auto& arg : argv) text += (text.empty() ? "" : " ") + arg;
  return text;
}

namespace detail {

inline void close_quietly(int fd) {
  if (fd >= 0) ::close(fd);
}

// Writes all of `size` bytes, as far as the pipe takes them (used in the child between fork and exec).
inline void write_all(int fd, const void* data, std::size_t size) {
  const char* at = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, at, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    at += n;
    size -= static_cast<std::size_t>(n);
  }
}

/// The child's stdout and stderr: these descriptors, or -1 to keep the parent's.
struct Redirection {
  int out = -1;
  int err = -1;
};

// fork + exec with a close-on-exec pipe that carries the errno of a failed exec (or setup) back, so that a
// program that cannot be run is the parent's mapg::Error, not a child's status 127.
inline pid_t spawn(const std::vector<std::string>& argv, const ProcessOptions& options, Redirection redirect) {
  if (argv.empty()) fail("spawn_process", "no program given");
  std::vector<char*> args;  // built before fork: the child may only make async-signal-safe calls
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  std::vector<char*> environment;  // the child's, when some variables are left out
  const bool filtered = !options.unset_environment_prefixes.empty();
  if (filtered) {
    for (char** entry = environ; *entry != nullptr; ++entry) {
      const std::string_view variable(*entry);
      const auto& prefixes = options.unset_environment_prefixes;
      const bool left_out = std::any_of(prefixes.begin(), prefixes.end(),
                                        [&](const std::string& prefix) { return variable.starts_with(prefix); });
      if (!left_out) environment.push_back(*entry);
    }
    environment.push_back(nullptr);
  }

  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) fail("spawn_process", "pipe failed: ", std::strerror(errno));
  const pid_t parent = ::getpid();
  std::fflush(stdout);  // or the child would write the parent's buffered output a second time
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    close_quietly(report[0]), close_quietly(report[1]);
    fail("spawn_process", "cannot start '", argv[0], "': fork failed: ", std::strerror(error));
  }
  if (pid == 0) {
    const auto give_up = [&](int error) {
      write_all(report[1], &error, sizeof error);
      ::_exit(127);
    };
    if (options.own_process_group && ::setpgid(0, 0) != 0) give_up(errno);
#ifdef __linux__
    if (options.die_with_parent) {
      if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0) give_up(errno);
      if (::getppid() != parent) ::_exit(1);  // the parent died before prctl took effect
    }
#endif
    if (redirect.out >= 0 && ::dup2(redirect.out, STDOUT_FILENO) < 0) give_up(errno);
    if (redirect.err >= 0 && ::dup2(redirect.err, STDERR_FILENO) < 0) give_up(errno);
    if (filtered) {
      ::execve(args[0], args.data(), environment.data());
    } else {
      ::execv(args[0], args.data());
    }
    give_up(errno);
  }
  (void)parent;
  close_quietly(report[1]);
  int error = 0;
  ssize_t n = 0;
  while ((n = ::read(report[0], &error, sizeof error)) < 0 && errno == EINTR) {
  }
  close_quietly(report[0]);
  if (n > 0) {  // the child could not exec: collect it, then say why
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    fail("spawn_process", "cannot run '", argv[0], "': ", std::strerror(error));
  }
  return pid;
}

}  // namespace detail

/// Starts `argv[0]` (a path; no PATH search, no shell) with the arguments `argv[1...]` and returns its pid, to
/// be waited for with `wait_process` or `wait_any_process`. Throws mapg::Error naming the program when it cannot
/// be started (missing, not executable) or `options.output` cannot be opened.
inline pid_t spawn_process(const std::vector<std::string>& argv, const ProcessOptions& options = {}) {
  if (options.output.empty()) return detail::spawn(argv, options, {});
  const int fd = ::open(options.output.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) fail("spawn_process", "cannot open '", options.output.string(), "' for the output of ", argv.at(0), ": ",
                   std::strerror(errno));
  try {
    const pid_t pid = detail::spawn(argv, options, {fd, fd});
    ::close(fd);
    return pid;
  } catch (...) {
    ::close(fd);
    throw;
  }
}

/// Waits for the child `pid` to end, through interruptions by signals.
inline ProcessResult wait_process(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) fail("wait_process", "waitpid(", pid, ") failed: ", std::strerror(errno));
  }
  return ProcessResult::from_wait_status(status);
}

/// Waits for any child to end and returns its pid and result; std::nullopt when a signal interrupted the wait
/// (so that a pool can act on it: a handler installed without SA_RESTART wakes it). mapg::Error when there is
/// no child to wait for.
inline std::optional<std::pair<pid_t, ProcessResult>> wait_any_process() {
  int status = 0;
  const pid_t pid = ::waitpid(-1, &status, 0);
  if (pid < 0) {
    if (errno == EINTR) return std::nullopt;
    fail("wait_any_process", "waitpid failed: ", std::strerror(errno));
  }
  return std::pair{pid, ProcessResult::from_wait_status(status)};
}

/// Runs `argv` to its end (see spawn_process) and returns how it ended.
inline ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {}) {
  return wait_process(spawn_process(argv, options));
}

/// Runs `argv` to its end with its stdout and stderr captured, each whole, in the result's `out` and `err`.
/// `options.output` must be empty (the output is captured instead).
inline ProcessResult run_captured(const std::vector<std::string>& argv, const ProcessOptions& options = {}) {
  if (!options.output.empty()) fail("run_captured", "captures the output; ProcessOptions::output must be empty");
  int out[2];
  int err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) fail("run_captured", "pipe failed: ", std::strerror(errno));
  if (::pipe2(err, O_CLOEXEC) != 0) {
    const int error = errno;
    detail::close_quietly(out[0]), detail::close_quietly(out[1]);
    fail("run_captured", "pipe failed: ", std::strerror(error));
  }
  pid_t pid = 0;
  try {
    pid = detail::spawn(argv, options, {out[1], err[1]});
  } catch (...) {
    for (const int fd : {out[0], out[1], err[0], err[1]}) detail::close_quietly(fd);
    throw;
  }
  ::close(out[1]);
  ::close(err[1]);
  // Both pipes at once, so that a child filling one while the parent waits on the other cannot deadlock.
  std::string texts[2];
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  int open = 2;
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buffer[4096];
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      if (n > 0) {
        texts[i].append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open;
      }
    }
  }
  for (const auto& fd : fds) detail::close_quietly(fd.fd);
  ProcessResult result = wait_process(pid);
  result.out = std::move(texts[0]);
  result.err = std::move(texts[1]);
  return result;
}

}  // namespace mapg::examples
