#pragma once
// mapg::Error, the one exception type of the library, and the helpers that throw it with context.
// Every run-time failure says where it happened, what is wrong and which value was seen.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace mapg {

/// The exception mapg throws for bad input, bad state and failed I/O.
/// `where()` names the component or field (e.g. "MapgConfig.gamma"), `what()` is the full sentence.
class Error : public std::runtime_error {
public:
  Error(std::string where, const std::string& message)
      : std::runtime_error("mapg: " + where + ": " + message), where_(std::move(where)) {}

  [[nodiscard]] const std::string& where() const noexcept { return where_; }

private:
  std::string where_;
};

namespace detail {

template <class... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(10);
  (out << ... << parts);
  return out.str();
}

}  // namespace detail

/// Throws mapg::Error for `where` with a message assembled from `parts` (streamed in order).
template <class... Parts>
[[noreturn]] void fail(std::string where, const Parts&... parts) {
  throw Error(std::move(where), detail::concat(parts...));
}

/// Throws mapg::Error unless `condition` holds; the message names the value that was seen.
template <class T>
void require(bool condition, std::string_view where, std::string_view expectation, const T& value) {
  if (!condition) fail(std::string(where), expectation, " (got ", value, ")");
}

}  // namespace mapg
