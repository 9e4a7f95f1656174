#pragma once
// The few pieces of command-line handling the example programs share: a usage error, checked numbers, the
// directory a flag names, and the report of an error that ends a program.

#include <mapg/core/error.hpp>

#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace mapg::examples {

/// A bad command line: the program prints the message and its usage, and exits with status 2.
struct UsageError {
  std::string message;
};

/// `text` as an integer of type T, or a UsageError naming `flag`.
template <class T>
T parse_integer(std::string_view flag, std::string_view text) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) {
    throw UsageError{std::string(flag) + " expects an integer, got '" + std::string(text) + "'"};
  }
  return value;
}

/// `text` as a floating-point number, or a UsageError naming `flag`.
inline double parse_real(std::string_view flag, std::string_view text) {
  double value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) {
    throw UsageError{std::string(flag) + " expects a number, got '" + std::string(text) + "'"};
  }
  return value;
}

/// Creates `dir`, the directory that `flag` names, with its parents (nothing if it exists): mapg::Error naming the
/// flag, the directory and the reason if it cannot, e.g. a path under a file or a directory without write access.
inline void create_directory_of(std::string_view flag, const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) fail(std::string(flag), dir.string(), ": cannot create the directory (", error.message(), ")");
}

/// A program's main: runs `body()` and returns its exit status. A UsageError it throws prints "PROGRAM: message"
/// and the usage (`print_usage(stderr)`), status 2; a mapg::Error or another exception prints "PROGRAM: message",
/// status 1.
template <class Body>
int exit_status_of(const char* program, void (*print_usage)(std::FILE*), Body&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n\n", program, e.message.c_str());
    print_usage(stderr);
    return 2;
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
  }
  return 1;
}

}  // namespace mapg::examples
