// The example programs' child processes (examples/common/process.hpp): exit statuses and signals decoded,
// output captured or sent to a file, a program that cannot run reported by the parent, a pool's wait.

#include "common/process.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace {

using Catch::Matchers::Contains;
using mapg::examples::run_captured;
using mapg::examples::run_process;

const std::string sh = "/bin/sh";

}  // namespace

TEST_CASE("process: the exit status, the killing signal and the captured output", "[process]") {
  const auto exited = run_captured({sh, "-c", "echo out; echo err >&2; printf more; exit 3"});
  CHECK(exited.exit_code == 3);
  CHECK(exited.signal == 0);
  CHECK_FALSE(exited.ok());
  CHECK(exited.out == "out\nmore");
  CHECK(exited.err == "err\n");
  CHECK(exited.describe() == "exited with status 3");
  CHECK(exited.shell_status() == 3);

  const auto killed = run_process({sh, "-c", "kill -9 $$"});
  CHECK(killed.signal == 9);
  CHECK_THAT(killed.describe(), Contains("was killed by signal 9"));
  CHECK(killed.shell_status() == 137);

  CHECK(run_process({sh, "-c", "exit 0"}).ok());
  // Much more output on both streams than a pipe holds: read together, neither blocks the child.
  const auto large = run_captured({sh, "-c", "i=0; while [ $i -lt 20000 ]; do echo 0123456789; echo abc >&2; "
                                             "i=$((i+1)); done"});
  CHECK(large.ok());
  CHECK(large.out.size() == 20000 * 11);
  CHECK(large.err.size() == 20000 * 4);
}

TEST_CASE("process: output appended to a file, and a program that cannot run is the parent's error", "[process]") {
  const auto dir = std::filesystem::temp_directory_path() / ("mapg_process_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto log = dir / "log.txt";
  std::filesystem::remove(log);
  CHECK(run_process({sh, "-c", "echo one; echo two >&2"}, {.output = log}).ok());
  CHECK(run_process({sh, "-c", "echo three"}, {.output = log, .die_with_parent = true, .own_process_group = true})
            .ok());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == "one\ntwo\nthree\n");

  const auto message = [](const auto& body) -> std::string {
    try {
      body();
    } catch (const mapg::Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  CHECK_THAT(message([&] { run_process({(dir / "absent").string()}); }),
             Contains("cannot run '" + (dir / "absent").string() + "': No such file or directory"));
  CHECK_THAT(message([&] { run_process({dir.string()}); }), Contains("Permission denied"));
  CHECK_THAT(message([&] { run_process({sh}, {.output = dir / "no" / "such" / "dir.txt"}); }),
             Contains("cannot open '" + (dir / "no" / "such" / "dir.txt").string() + "'"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("process: a pool waits for whichever child ends first", "[process]") {
  const pid_t slow = mapg::examples::spawn_process({sh, "-c", "sleep 0.3; exit 4"});
  const pid_t fast = mapg::examples::spawn_process({sh, "-c", "exit 5"});
  std::optional<std::pair<pid_t, mapg::examples::ProcessResult>> first;
  while (!(first = mapg::examples::wait_any_process())) {
  }
  CHECK(first->first == fast);
  CHECK(first->second.exit_code == 5);
  CHECK(mapg::examples::wait_process(slow).exit_code == 4);
}
