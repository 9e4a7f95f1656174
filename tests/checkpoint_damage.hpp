#pragma once
// What the checkpoint tests (test_checkpoint.cpp, test_a3c_checkpoint.cpp) share: a good checkpoint's bytes
// damaged the ways files are damaged in practice, each of which the reader must refuse with its own message, and
// a checkpoint taken apart so that one field can be rewritten as a crafted file would, behind a checksum that
// matches. Catch2 assertions.

#include <mapg/train/checkpoint.hpp>

#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

/// Writes `content` to `path` as it is (binary) and returns the path.
inline std::filesystem::path write_bytes(const std::filesystem::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

/// The bytes of the file at `path`.
inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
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

/// A checkpoint file taken apart along the layout of mapg/train/checkpoint.hpp: its version, header lines and
/// fields, each editable; `bytes()` puts them together again with a checksum that matches, as a crafted file has.
class CheckpointFile {
public:
  /// One field: its name, kind (1 float, 2 double, 3 int64, 4 uint64), shape and stored values (column-major).
  struct Field {
    std::string name;
    std::uint8_t kind = 0;
    std::uint64_t rows = 0, cols = 0;
    std::string values;

    [[nodiscard]] std::size_t width() const { return kind == 1 ? 4 : 8; }

    /// Value `i` (column-major) as T, which must be the field's stored type.
    template <class T>
    [[nodiscard]] T get(std::size_t i) const {
      REQUIRE(sizeof(T) == width());
      REQUIRE((i + 1) * sizeof(T) <= values.size());
      T value;
      std::memcpy(&value, values.data() + i * sizeof(T), sizeof(T));
      return value;
    }
    template <class T>
    void set(std::size_t i, T value) {
      REQUIRE(sizeof(T) == width());
      REQUIRE((i + 1) * sizeof(T) <= values.size());
      std::memcpy(values.data() + i * sizeof(T), &value, sizeof(T));
    }

    /// One row fewer, or for a field of one row one column fewer: the values that are left, in their places.
    void shrink() {
      if (rows > 1) {
        std::string kept;
        const std::size_t column = rows * width();
        for (std::uint64_t c = 0; c < cols; ++c) kept += values.substr(c * column, column - width());
        values = kept;
        --rows;
      } else if (cols > 0) {
        values.resize(values.size() - rows * width());
        --cols;
      } else {
        rows = 0;
      }
    }
  };

  explicit CheckpointFile(std::string_view bytes) : source_(bytes) {
    REQUIRE(source_.size() > sizeof(std::uint64_t));
    REQUIRE(source_.substr(0, 8) == "MAPGCKPT");
    at_ = 8;
    version = take<std::uint32_t>();
    std::string_view text = take_text(take<std::uint32_t>());
    while (!text.empty()) {
      const std::size_t newline = text.find('\n');
      const std::string_view line = text.substr(0, newline);
      const std::size_t eq = line.find('=');
      header.emplace_back(std::string(line.substr(0, eq)), std::string(line.substr(eq + 1)));
      text = newline == std::string_view::npos ? std::string_view() : text.substr(newline + 1);
    }
    const auto count = take<std::uint32_t>();
    for (std::uint32_t i = 0; i < count; ++i) {
      Field f;
      f.name = std::string(take_text(take<std::uint32_t>()));
      f.kind = take<std::uint8_t>();
      f.rows = take<std::uint64_t>();
      f.cols = take<std::uint64_t>();
      f.values = std::string(take_text(f.rows * f.cols * f.width()));
      fields.push_back(std::move(f));
    }
    REQUIRE(at_ + sizeof(std::uint64_t) == source_.size());
    source_ = {};
  }

  /// The field called `name`; the test fails if there is none.
  Field& field(std::string_view name) { return find(fields, name); }
  [[nodiscard]] const Field& field(std::string_view name) const { return find(fields, name); }

  /// Removes header line `key`.
  void erase_header(std::string_view key) {
    std::erase_if(header, [&](const auto& line) { return line.first == key; });
  }

  /// The file again, with a checksum over what it now holds.
  [[nodiscard]] std::string bytes() const {
    std::string out = "MAPGCKPT";
    put(out, version);
    std::string text;
    for (const auto& [key, value] : header) text += key + "=" + value + "\n";
    put(out, static_cast<std::uint32_t>(text.size()));
    out += text;
    put(out, static_cast<std::uint32_t>(fields.size()));
    for (const Field& f : fields) {
      put(out, static_cast<std::uint32_t>(f.name.size()));
      out += f.name;
      put(out, f.kind);
      put(out, f.rows);
      put(out, f.cols);
      out += f.values;
    }
    put(out, mapg::detail::fnv1a(out));
    return out;
  }

  std::uint32_t version = 0;
  std::vector<std::pair<std::string, std::string>> header;
  std::vector<Field> fields;

private:
  template <class Fields>
  static auto find(Fields& all, std::string_view name) -> decltype(all.front()) {
    for (auto& f : all) {
      if (f.name == name) return f;
    }
    FAIL("the checkpoint has no field '" << name << "'");
    throw;
  }

  template <class T>
  T take() {
    REQUIRE(at_ + sizeof(T) <= source_.size());
    T value;
    std::memcpy(&value, source_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string_view take_text(std::size_t size) {
    REQUIRE(at_ + size <= source_.size());
    const std::string_view text = source_.substr(at_, size);
    at_ += size;
    return text;
  }
  template <class T>
  static void put(std::string& out, T value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }

  std::string_view source_;  // the bytes being taken apart, while the constructor runs
  std::size_t at_ = 0;
};
