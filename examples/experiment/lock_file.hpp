#pragma once
// The lock of an experiment's output directory, DIR/.lock: one runner at a time, and none while the runs of a
// killed runner still live (they inherit the lock and are saving their checkpoints).

#include <mapg/core/error.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace mapg::experiment {

/// Locks `dir`/.lock (flock) for the rest of this process's life. The descriptor is deliberately left open and
/// inheritable: the runs started afterwards hold the lock too, so that it is free only when the runner and all of
/// its runs have ended. When another holds it: mapg::Error, or with `wait` block until it is free (giving up with
/// mapg::Error once `stopped()` says a stop was asked for while waiting).
inline void lock_directory(const std::filesystem::path& dir, bool wait, const std::function<bool()>& stopped) {
  const std::filesystem::path path = dir / ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) fail(path.string(), "cannot open: ", std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return;
  if (!wait) {
    ::close(fd);
    fail(dir.string(), "is in use by another mapg-experiment, or by the runs of one that was killed and are still ",
         "saving their checkpoints; try again, or pass --wait");
  }
  std::printf("waiting for the other runner of %s to finish\n", dir.string().c_str());
  std::fflush(stdout);
  while (::flock(fd, LOCK_EX) != 0) {  // a stop signal interrupts it (EINTR)
    if (errno != EINTR) fail(path.string(), "cannot lock: ", std::strerror(errno));
    if (stopped()) fail(path.string(), "stopped while waiting for the lock");
  }
}

}  // namespace mapg::experiment
