#pragma once
// Writing a whole file so that a crash never leaves a half-written one in its place: write a temporary
// file next to it, flush it to disk, then rename it over the target (DESIGN §6).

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
