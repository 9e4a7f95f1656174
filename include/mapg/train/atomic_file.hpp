#pragma once
// Whole files: reading one, with errors that name it, and writing one so that a crash never leaves a
// half-written one in its place: write a temporary file next to it, flush it to disk, then rename it over the
// target (DESIGN §6).

#include "mapg/core/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#if __has_include(<unistd.h>)
#include <unistd.h>
#define MAPG_DETAIL_HAS_FSYNC 1
#endif

namespace mapg {

namespace detail {

/// "cannot <what> '<path>': <reason of errno>".
inline std::string file_error(std::string_view what, const std::filesystem::path& path, int error) {
  std::string text = "cannot ";
  text += what;
  text += " '";
  text += path.string();
  text += "'";
  if (error != 0) {
    text += ": ";
    text += std::strerror(error);
  }
  return text;
}

}  // namespace detail

/// The whole contents of the file at `path`. Throws mapg::Error naming `where` (the caller) and the path when
/// it cannot be read: missing, a directory, unreadable, or a read error.
inline std::string read_file(const std::filesystem::path& path, const std::string& where = "read_file") {
  std::error_code status_error;
  if (std::filesystem::is_directory(path, status_error)) {
    fail(where, "cannot read '", path.string(), "': it is a directory, not a file");
  }
  std::FILE* file = std::fopen(path.string().c_str(), "rb");
  if (file == nullptr) fail(where, detail::file_error("open", path, errno));
  std::string contents;
  char buffer[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, file)) > 0) contents.append(buffer, got);
  const int error = std::ferror(file) != 0 ? errno : 0;
  std::fclose(file);
  if (error != 0) fail(where, detail::file_error("read", path, error));
  return contents;
}

/// Replaces the file at `path` with `contents`, all or nothing: the bytes go to `<path>.tmp` in the same
/// directory, are flushed (and fsync'ed where POSIX offers it), then renamed over `path`.
/// Throws mapg::Error naming `where` (the caller) and the path on any failure; the temporary is removed.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view contents,
                                  const std::string& where = "write_file_atomically") {
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  std::FILE* file = std::fopen(temporary.string().c_str(), "wb");
  if (file == nullptr) fail(where, detail::file_error("open for writing", temporary, errno));

  bool ok = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  int error = ok ? 0 : errno;
  if (ok && std::fflush(file) != 0) {
    ok = false;
    error = errno;
  }
#ifdef MAPG_DETAIL_HAS_FSYNC
  if (ok && ::fsync(::fileno(file)) != 0 && errno != EINVAL) {  // EINVAL: a special file that cannot sync
    ok = false;
    error = errno;
  }
#endif
  if (std::fclose(file) != 0 && ok) {
    ok = false;
    error = errno;
  }
  std::error_code ignored;
  if (!ok) {
    std::filesystem::remove(temporary, ignored);
    fail(where, detail::file_error("write", temporary, error));
  }
  std::error_code renamed;
  std::filesystem::rename(temporary, path, renamed);
  if (renamed) {
    std::filesystem::remove(temporary, ignored);
    fail(where, detail::file_error("rename the temporary file onto", path, 0), ": ", renamed.message());
  }
}

}  // namespace mapg
