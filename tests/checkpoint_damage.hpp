#pragma once
// What the checkpoint tests (test_checkpoint.cpp, test_a3c_checkpoint.cpp) share: a good checkpoint's bytes
// damaged the two ways files are damaged in practice, each of which the reader must refuse with its own message.
// Catch2 assertions.

#include <catch2/catch.hpp>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

/// Writes `content` to `path` as it is (binary) and returns the path.
inline std::filesystem::path write_bytes(const std::filesystem::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

/// Writes two damaged copies of the checkpoint `bytes` into `dir`: one with a bit of its middle byte flipped, which
/// the checksum must catch, and one cut to its first `kept_when_truncated` bytes. In a section for each, checks that
/// `load(path)` refuses it with its message and then calls `unchanged()`, the caller's checks that a refused load
/// touched nothing.
template <class Load, class Unchanged>
void check_damaged_copies_refused(const std::filesystem::path& dir, const std::string& bytes,
                                  std::size_t kept_when_truncated, Load load, Unchanged unchanged) {
  SECTION("one flipped byte") {
    std::string corrupt = bytes;
    corrupt[corrupt.size() / 2] ^= 0x10;
    CHECK_THROWS_WITH(load(write_bytes(dir / "corrupt.ckpt", corrupt)), Catch::Contains("checksum"));
    unchanged();
  }
  SECTION("truncated") {
    CHECK_THROWS_WITH(load(write_bytes(dir / "short.ckpt", bytes.substr(0, kept_when_truncated))),
                      Catch::Contains("corrupt or truncated"));
    unchanged();
  }
}
