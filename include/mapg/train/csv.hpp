#pragma once
// CSV records (RFC 4180): a header row, strings quoted when they need it, numbers at full precision.
// CsvWriter grows a file row by row (flushed each row); CsvTable builds a whole file and saves it atomically.

#include "mapg/core/error.hpp"
#include "mapg/train/atomic_file.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace mapg {

/// A value a CSV field can hold: text, a bool (written `true`/`false`), an integer or a floating-point number.
template <class T>
concept CsvField = std::convertible_to<const T&, std::string_view> || std::is_arithmetic_v<T>;

namespace detail {

/// Appends the shortest text that reads back to exactly `value` (std::to_chars); non-finite values as
/// `nan`, `inf`, `-inf` (what Python's float() and most CSV readers accept).
template <class T>
  requires std::is_arithmetic_v<T>
void append_number(std::string& out, T value) {
  if constexpr (std::is_same_v<T, bool>) {
    out += value ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(value)) {
      out += "nan";
      return;
    }
    if (std::isinf(value)) {
      out += value > 0 ? "inf" : "-inf";
      return;
    }
    char buffer[64];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    (void)error;  // 64 characters hold any float, double or long double in shortest form
    out.append(buffer, end);
  } else {
    char buffer[32];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    (void)error;
    out.append(buffer, end);
  }
}

inline void append_csv_text(std::string& out, std::string_view text) {
  // RFC 4180: a field with a comma, a quote or a line break is enclosed in quotes, its quotes doubled.
  // Leading or trailing spaces are quoted too, since some readers strip them.
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) {
    out += text;
    return;
  }
  out += '"';
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

template <CsvField T>
void append_csv_field(std::string& out, const T& value) {
  if constexpr (std::convertible_to<const T&, std::string_view>) {
    append_csv_text(out, std::string_view(value));
  } else {
    append_number(out, value);
  }
}

/// Appends one row (fields separated by commas, ended by CRLF as RFC 4180 says).
template <CsvField... T>
void append_csv_row(std::string& out, const T&... fields) {
  std::size_t index = 0;
  const auto field = [&](const auto& value) {
    if (index++ > 0) out += ',';
    append_csv_field(out, value);
  };
  (field(fields), ...);
  out += "\r\n";
}

inline std::string csv_header_row(const std::vector<std::string>& header, const std::string& where) {
  if (header.empty()) fail(where, "needs at least one column");
  std::string row;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i > 0) row += ',';
    append_csv_text(row, header[i]);
  }
  row += "\r\n";
  return row;
}

}  // namespace detail

/// `text` as one CSV field: unchanged, or quoted with inner quotes doubled when it holds a comma, a
/// quote, a line break or leading/trailing spaces.
inline std::string csv_quote(std::string_view text) {
  std::string out;
  detail::append_csv_text(out, text);
  return out;
}

/// A CSV file written row by row, each row flushed, so a run that is cut short keeps every finished row.
/// Create it with the header (the file is created or truncated), then `write_row(fields...)` per row.
class CsvWriter {
public:
  /// Creates (or truncates) `path` and writes the header; with `append`, adds rows to an existing file
  /// instead (writing the header only if the file is empty or new).
  CsvWriter(std::filesystem::path path, std::vector<std::string> header, bool append = false)
      : path_(std::move(path)), columns_(header.size()) {
    const std::string head = detail::csv_header_row(header, "CsvWriter '" + path_.string() + "'");
    std::error_code ignored;
    const bool has_rows = append && std::filesystem::file_size(path_, ignored) > 0 && !ignored;
    file_ = std::fopen(path_.string().c_str(), append ? "ab" : "wb");
    if (file_ == nullptr) fail("CsvWriter", detail::file_error("open for writing", path_, errno));
    if (!has_rows) write(head);
  }

  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  CsvWriter(CsvWriter&& other) noexcept
      : path_(std::move(other.path_)), columns_(other.columns_), file_(std::exchange(other.file_, nullptr)) {}
  CsvWriter& operator=(CsvWriter&& other) noexcept {
    if (this != &other) {
      close_quietly();
      path_ = std::move(other.path_);
      columns_ = other.columns_;
      file_ = std::exchange(other.file_, nullptr);
    }
    return *this;
  }
  ~CsvWriter() { close_quietly(); }

  /// Appends one row (one field per header column) and flushes it; throws mapg::Error with the path
  /// if the count is wrong or the write fails.
  template <CsvField... T>
  void write_row(const T&... fields) {
    if (sizeof...(T) != columns_) {
      fail("CsvWriter", "'", path_.string(), "' has ", columns_, " columns, the row has ", sizeof...(T), " fields");
    }
    row_.clear();
    detail::append_csv_row(row_, fields...);
    write(row_);
  }

  /// Flushes and closes the file, reporting an error (with the path) that a destructor would have to hide.
  void close() {
    if (file_ == nullptr) return;
    std::FILE* file = std::exchange(file_, nullptr);
    if (std::fclose(file) != 0) fail("CsvWriter", detail::file_error("close", path_, errno));
  }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] std::size_t columns() const noexcept { return columns_; }

private:
  void write(const std::string& text) {
    if (file_ == nullptr) fail("CsvWriter", "'", path_.string(), "' is closed");
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0) {
      fail("CsvWriter", detail::file_error("write to", path_, errno));
    }
  }

  void close_quietly() noexcept {
    if (file_ != nullptr) std::fclose(std::exchange(file_, nullptr));
  }

  std::filesystem::path path_;
  std::size_t columns_ = 0;
  std::FILE* file_ = nullptr;
  std::string row_;
};

/// A CSV file built in memory and written at once with `save(path)` (temporary file + rename).
/// Create it with the header, `add_row(fields...)` per row; `text()` is the file's content so far.
class CsvTable {
public:
  explicit CsvTable(std::vector<std::string> header)
      : columns_(header.size()), text_(detail::csv_header_row(header, "CsvTable")) {}

  /// Appends one row, one field per header column (else mapg::Error).
  template <CsvField... T>
  void add_row(const T&... fields) {
    if (sizeof...(T) != columns_) {
      fail("CsvTable", "has ", columns_, " columns, the row has ", sizeof...(T), " fields");
    }
    detail::append_csv_row(text_, fields...);
    ++rows_;
  }

  /// Appends one row of numbers, one per header column (else mapg::Error): for tables whose width is known
  /// only at run time (an observation's size, say).
  void add_numeric_row(std::span<const double> values) {
    if (values.size() != columns_) {
      fail("CsvTable", "has ", columns_, " columns, the row has ", values.size(), " values");
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) text_ += ',';
      detail::append_number(text_, values[i]);
    }
    text_ += "\r\n";
    ++rows_;
  }

  /// Writes the table to `path` atomically; mapg::Error with the path on failure.
  void save(const std::filesystem::path& path) const { write_file_atomically(path, text_, "CsvTable::save"); }

  [[nodiscard]] const std::string& text() const noexcept { return text_; }
  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t columns() const noexcept { return columns_; }

private:
  std::size_t columns_;
  std::string text_;
  std::size_t rows_ = 0;
};

namespace detail {

/// The bytes of CSV `text` up to the end of its header and its first `rows` rows, and how many of those rows it
/// has (fewer than `rows` if the text ends first; a row counts when its line break is there). Quoted fields may
/// hold line breaks.
struct CsvPrefix {
  std::size_t bytes = 0;
  std::size_t rows = 0;
};
inline CsvPrefix csv_prefix(std::string_view text, std::size_t rows) {
  std::size_t lines = 0;  // the header, then the rows
  std::size_t end = 0;
  bool quoted = false;
  while (lines <= rows && end < text.size()) {
    const char c = text[end++];
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) ++lines;
  }
  return {.bytes = end, .rows = lines == 0 ? 0 : lines - 1};
}

}  // namespace detail

/// The number of complete rows of the CSV file at `path`, its header aside: those whose line break is there (a
/// process killed while writing leaves a last row without one). mapg::Error with the path if it cannot be read.
inline std::size_t count_csv_rows(const std::filesystem::path& path) {
  return detail::csv_prefix(read_file(path, "count_csv_rows"), std::numeric_limits<std::size_t>::max()).rows;
}

/// Cuts the CSV file at `path` back to its header and its first `rows` rows, atomically: a run resumed from a
/// checkpoint taken after `rows` rows drops the rows a killed process wrote after it. Quoted fields may hold line
/// breaks. mapg::Error with the path if the file cannot be read or written, or has fewer rows than `rows`.
inline void truncate_csv_rows(const std::filesystem::path& path, std::size_t rows) {
  const std::string text = read_file(path, "truncate_csv_rows");
  const detail::CsvPrefix kept = detail::csv_prefix(text, rows);
  if (kept.rows < rows) {
    fail("truncate_csv_rows", "'", path.string(), "' has ", kept.rows, " complete rows, fewer than the ", rows,
         " to keep");
  }
  if (kept.bytes < text.size()) {
    write_file_atomically(path, std::string_view(text).substr(0, kept.bytes), "truncate_csv_rows");
  }
}

}  // namespace mapg
