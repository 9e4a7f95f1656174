#pragma once
// Checkpoints: an agent's complete learning state (networks, targets, optimiser moments, counters, noise state,
// the caller's engine and, optionally, the replay) in a versioned binary file with a checksum.
// `save_checkpoint(path, agent, rng)` writes it atomically; `load_checkpoint(path, agent, rng)` restores it, or
// refuses a file that does not fit or holds an unusable value, and then has changed nothing. `checkpoint_bytes` and
// a CheckpointReader made from bytes do the same without a file.

#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/archive.hpp"
#include "mapg/train/atomic_file.hpp"
#include "mapg/train/train_position.hpp"

#include <array>
#include <bit>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace mapg {

/// Checkpoint file layout (all numbers little-endian, IEEE 754 floats):
///   "MAPGCKPT" · u32 version · u32 header bytes · header (`key=value\n` lines: agent, env, scalar, heads,
///   observation_size, action_size, noise (off-policy agents), replay) · u32 field count · fields · u64 FNV-1a of
///   everything before.
/// A field is u32 name length · name · u8 kind (1 = float, 2 = double, 3 = int64, 4 = uint64) · u64 rows ·
/// u64 cols · the values, column-major. Version 2 added the off-policy agents' observation statistics; version 3
/// the noise type. This mapg reads versions 2 and 3 (a version 2 file is read without a noise type to compare).
inline constexpr std::uint32_t checkpoint_version = 3;
inline constexpr std::uint32_t oldest_checkpoint_version = 2;

// Files are written and read in host byte order, which the layout above fixes as little-endian.
static_assert(std::endian::native == std::endian::little,
              "mapg checkpoints are little-endian and mapg writes them in host byte order: big-endian hosts are not "
              "supported (train/checkpoint.hpp)");

struct CheckpointOptions {
  bool include_replay = false;  ///< the replay can be large (obs·capacity); without it, training resumes empty
  const TrainPosition* position = nullptr;  ///< where the train loop stands (TrainSummary::position()), if any
  /// The caller's name for the run the checkpoint belongs to, written to the header as `label` if not empty
  /// (CheckpointReader::header("label") reads it back). The train program writes its run's settings there, as
  /// one line of JSON, and resumes only a checkpoint of its own settings.
  std::string_view label{};
};

namespace detail {

inline constexpr char checkpoint_magic[8] = {'M', 'A', 'P', 'G', 'C', 'K', 'P', 'T'};

inline constexpr std::uint64_t fnv1a_offset_basis = 0xcbf29ce484222325ull;

/// FNV-1a (64 bit) of `bytes`; pass the hash of what came before as `hash` to go on over several buffers.
inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = fnv1a_offset_basis) {
  for (const unsigned char c : bytes) hash = (hash ^ c) * 0x100000001b3ull;
  return hash;
}

template <class T>
constexpr std::uint8_t field_kind() {
  if constexpr (std::is_same_v<T, float>) return 1;
  else if constexpr (std::is_same_v<T, double>) return 2;
  else if constexpr (std::is_same_v<T, std::int64_t>) return 3;
  else return 4;
}

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace detail

/// Collects the header and the fields of a checkpoint, then writes them atomically.
class CheckpointWriter {
public:
  static constexpr bool reading = false;

  /// Adds the header line `key=value`; mapg::Error if the key is empty or either holds what would break the line
  /// (a newline; '=' in the key).
  void header(std::string_view key, std::string_view value) {
    constexpr auto npos = std::string_view::npos;
    if (key.empty() || key.find_first_of("=\n") != npos || value.find('\n') != npos) {
      fail("CheckpointWriter::header", "needs a key without '=' or a newline and a value without a newline (got key '",
           key, "', value '", value, "')");
    }
    header_ += std::string(key) + "=" + std::string(value) + "\n";
  }

  /// Records a matrix, vector or scalar field. (Non-const reference: the reader shares this signature.)
  template <class Derived>
  void field(std::string_view name, Eigen::PlainObjectBase<Derived>& values) {
    using T = typename Derived::Scalar;
    begin_field(name, detail::field_kind<T>(), values.rows(), values.cols());
    fields_.append(reinterpret_cast<const char*>(values.data()), sizeof(T) * static_cast<std::size_t>(values.size()));
  }
  template <class T>
    requires std::is_integral_v<T>
  void field(std::string_view name, T& value) {
    begin_field(name, std::is_signed_v<T> ? 3 : 4, 1, 1);
    if constexpr (std::is_signed_v<T>) detail::put(fields_, static_cast<std::int64_t>(value));
    else detail::put(fields_, static_cast<std::uint64_t>(value));
  }

  /// The checkpoint as the bytes of its file: signature, version, header, fields and checksum.
  [[nodiscard]] std::string bytes() const {
    std::string out(detail::checkpoint_magic, sizeof detail::checkpoint_magic);
    detail::put(out, checkpoint_version);
    detail::put(out, static_cast<std::uint32_t>(header_.size()));
    out += header_;
    detail::put(out, count_);
    out += fields_;
    detail::put(out, detail::fnv1a(out));
    return out;
  }

  void save(const std::filesystem::path& path) const { write_file_atomically(path, bytes(), "save_checkpoint"); }

private:
  void begin_field(std::string_view name, std::uint8_t kind, Index rows, Index cols) {
    detail::put(fields_, static_cast<std::uint32_t>(name.size()));
    fields_ += name;
    detail::put(fields_, kind);
    detail::put(fields_, static_cast<std::uint64_t>(rows));
    detail::put(fields_, static_cast<std::uint64_t>(cols));
    ++count_;
  }

  std::string header_;
  std::string fields_;
  std::uint32_t count_ = 0;
};

/// Reads and verifies a checkpoint (magic, version, checksum, structure), from a file or from its bytes, on
/// construction. Structure: every header key and field name once, each field's values within the file, and no
/// dimension of a field (an empty field's included) larger than the file has bytes. Then the agent's
/// fields are visited twice, each time read into the visitor's copies: `checking`, in which every field must be
/// present, of the right kind and shape, and every value usable (the visitor refuses one that is not, through
/// `refuse`), then applying, in which the visitor stores its copies. A checkpoint that does not fit is refused in
/// the first pass and leaves the agent untouched.
class CheckpointReader {
public:
  static constexpr bool reading = true;

  explicit CheckpointReader(std::filesystem::path path)
      : source_(path.string()), bytes_(read_file(path, "checkpoint")) {
    parse();
  }
  /// The checkpoint whose file holds `bytes`; `source` names it in messages (as a path would).
  CheckpointReader(std::string bytes, std::string source) : source_(std::move(source)), bytes_(std::move(bytes)) {
    parse();
  }

  /// The path read, or the source name given with the bytes.
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] std::uint32_t version() const noexcept { return version_; }
  [[nodiscard]] bool checking() const noexcept { return checking_; }
  void set_checking(bool checking) noexcept { checking_ = checking; }

  /// The header value for `key`; throws if absent.
  [[nodiscard]] const std::string& header(const std::string& key) const {
    const auto it = header_.find(key);
    if (it == header_.end()) fail(where(), "the header has no '", key, "'");
    return it->second;
  }
  [[nodiscard]] bool has_header(const std::string& key) const { return header_.count(key) != 0; }
  [[nodiscard]] bool has_field(const std::string& name) const { return fields_.count(name) != 0; }

  /// Refuses a checkpoint made for another agent, env, scalar or head count, naming what differs.
  void expect(const std::string& key, std::string_view value) const {
    const std::string& found = header(key);
    if (found != value) fail(where(), "it was saved with ", key, " = ", found, ", this agent has ", key, " = ", value);
  }

  /// Throws mapg::Error: field `name` of this checkpoint cannot be used, for the reason `parts` give.
  template <class... Parts>
  [[noreturn]] void refuse(std::string_view name, const Parts&... parts) const {
    fail(where(), "field '", name, "' ", parts...);
  }

  /// Reads field `name` into `values`, which it resizes; refuses another number type, and another shape than
  /// `values` has unless `values` is empty.
  template <class Derived>
  void field(std::string_view name, Eigen::PlainObjectBase<Derived>& values) {
    using T = typename Derived::Scalar;
    const Field& f = lookup(name, detail::field_kind<T>());
    constexpr bool fixed_rows = Derived::RowsAtCompileTime != Eigen::Dynamic;
    constexpr bool fixed_cols = Derived::ColsAtCompileTime != Eigen::Dynamic;
    if ((fixed_rows && f.rows != static_cast<std::uint64_t>(Derived::RowsAtCompileTime)) ||
        (fixed_cols && f.cols != static_cast<std::uint64_t>(Derived::ColsAtCompileTime))) {
      refuse(name, "has shape ", f.rows, "x", f.cols, ", which does not fit");
    }
    if (values.size() != 0 &&
        (static_cast<std::uint64_t>(values.rows()) != f.rows || static_cast<std::uint64_t>(values.cols()) != f.cols)) {
      refuse(name, "is ", f.rows, "x", f.cols, ", the agent's is ", values.rows(), "x", values.cols());
    }
    values.resize(static_cast<Index>(f.rows), static_cast<Index>(f.cols));
    // An empty array has no data pointer, which memcpy must not be given even for no bytes.
    if (values.size() != 0) {
      std::memcpy(values.data(), bytes_.data() + f.offset, sizeof(T) * static_cast<std::size_t>(values.size()));
    }
  }
  /// Reads the single number of field `name` into `value` (std::int64_t or std::uint64_t, the stored kinds).
  template <class T>
    requires std::same_as<T, std::int64_t> || std::same_as<T, std::uint64_t>
  void field(std::string_view name, T& value) {
    const Field& f = lookup(name, std::is_signed_v<T> ? 3 : 4);
    if (f.rows != 1 || f.cols != 1) refuse(name, "is not a single number");
    std::uint64_t raw = 0;
    std::memcpy(&raw, bytes_.data() + f.offset, sizeof raw);
    value = static_cast<T>(raw);
  }

private:
  struct Field {
    std::uint8_t kind;
    std::uint64_t rows, cols;
    std::size_t offset;
  };

  [[nodiscard]] std::string where() const { return "checkpoint " + source_; }

  const Field& lookup(std::string_view name, std::uint8_t kind) const {
    const auto it = fields_.find(std::string(name));
    if (it == fields_.end()) fail(where(), "has no field '", name, "'");
    if (it->second.kind != kind) {
      refuse(name, "holds another number type (kind ", int{it->second.kind}, ", expected ", int{kind},
             "): saved with another scalar?");
    }
    return it->second;
  }

  template <class T>
  T take(std::size_t& at, std::size_t end, const char* what) const {
    if (end - at < sizeof(T)) fail(where(), "is truncated (in ", what, ")");
    T value;
    std::memcpy(&value, bytes_.data() + at, sizeof(T));
    at += sizeof(T);
    return value;
  }

  void parse() {
    constexpr std::size_t trailer = sizeof(std::uint64_t);
    if (bytes_.size() < sizeof detail::checkpoint_magic + trailer ||
        std::memcmp(bytes_.data(), detail::checkpoint_magic, sizeof detail::checkpoint_magic) != 0) {
      fail(where(), "is not a mapg checkpoint (no MAPGCKPT signature)");
    }
    const std::size_t end = bytes_.size() - trailer;
    std::uint64_t stored = 0;
    std::memcpy(&stored, bytes_.data() + end, trailer);
    if (stored != detail::fnv1a(std::string_view(bytes_.data(), end))) {
      fail(where(), "is corrupt or truncated: its checksum does not match");
    }
    std::size_t at = sizeof detail::checkpoint_magic;
    version_ = take<std::uint32_t>(at, end, "version");
    if (version_ < oldest_checkpoint_version || version_ > checkpoint_version) {
      fail(where(), "has format version ", version_, "; this mapg reads versions ", oldest_checkpoint_version, " to ",
           checkpoint_version);
    }
    const auto header_size = take<std::uint32_t>(at, end, "header");
    if (end - at < header_size) fail(where(), "is truncated (in the header)");
    std::string_view text(bytes_.data() + at, header_size);
    at += header_size;
    while (!text.empty()) {
      const std::size_t newline = text.find('\n');
      const std::string_view line = text.substr(0, newline);
      const std::size_t eq = line.find('=');
      if (eq == std::string_view::npos) fail(where(), "has a malformed header line '", line, "'");
      // A key given twice would be read as one of its values, silently: refused (a writer never repeats one).
      if (!header_.emplace(std::string(line.substr(0, eq)), std::string(line.substr(eq + 1))).second) {
        fail(where(), "has the header key '", line.substr(0, eq), "' twice");
      }
      text = newline == std::string_view::npos ? std::string_view() : text.substr(newline + 1);
    }
    const auto count = take<std::uint32_t>(at, end, "field count");
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto name_size = take<std::uint32_t>(at, end, "a field name");
      if (end - at < name_size) fail(where(), "is truncated (in a field name)");
      std::string name(bytes_.data() + at, name_size);
      at += name_size;
      Field f{};
      f.kind = take<std::uint8_t>(at, end, name.c_str());
      f.rows = take<std::uint64_t>(at, end, name.c_str());
      f.cols = take<std::uint64_t>(at, end, name.c_str());
      const std::size_t width = f.kind <= 1 ? 4 : 8;
      if (f.kind < 1 || f.kind > 4) fail(where(), "field '", name, "' has an unknown kind ", int{f.kind});
      // Each dimension bounded by the file's size: then rows * cols cannot overflow, every dimension fits Eigen's
      // Index, and an empty field (0 x n) cannot ask for n of anything (a loop over its columns, a resize).
      if (f.rows > bytes_.size() || f.cols > bytes_.size()) {
        fail(where(), "field '", name, "' is ", f.rows, "x", f.cols, ", larger than the whole file (", bytes_.size(),
             " bytes) can hold");
      }
      if (f.rows != 0 && f.cols > (end - at) / width / f.rows) fail(where(), "is truncated (in field '", name, "')");
      f.offset = at;
      at += static_cast<std::size_t>(f.rows * f.cols) * width;
      if (!fields_.emplace(name, f).second) fail(where(), "has the field '", name, "' twice");
    }
    if (at != end) fail(where(), "has ", end - at, " unexpected bytes after its fields");
  }

  std::string source_;
  std::string bytes_;
  std::map<std::string, std::string> header_;
  std::map<std::string, Field> fields_;
  std::uint32_t version_ = 0;
  bool checking_ = true;
};

namespace detail {

/// The name a checkpoint records for the noise type N: its `checkpoint_kind`, or "custom" for a noise without one.
template <class N>
constexpr std::string_view noise_kind() {
  if constexpr (requires { N::checkpoint_kind; }) {
    return N::checkpoint_kind;
  } else {
    return "custom";
  }
}

/// The headers that say what a checkpoint is for (agent kind, env, scalar, head count, sizes and, for an agent
/// with exploration noise, its type), as key and value in file order: save_checkpoint writes them, and
/// load_checkpoint refuses a file in which one differs.
template <class Agent>
std::vector<std::pair<std::string, std::string>> checkpoint_identity(const Agent& agent, std::string_view env_name) {
  std::vector<std::pair<std::string, std::string>> identity{
      {"agent", std::string(Agent::checkpoint_kind)},
      {"env", std::string(env_name)},
      {"scalar", std::is_same_v<typename Agent::Scalar, float> ? "float" : "double"},
      {"heads", std::to_string(agent.heads())},
      {"observation_size", std::to_string(agent.observation_size())},
      {"action_size", std::to_string(agent.action_size())}};
  if constexpr (requires { typename Agent::NoiseType; }) {
    identity.emplace_back("noise", std::string(noise_kind<typename Agent::NoiseType>()));
  }
  return identity;
}

template <class Agent>
void write_checkpoint_header(CheckpointWriter& writer, const Agent& agent, std::string_view env_name,
                             const CheckpointOptions& options) {
  for (const auto& [key, value] : checkpoint_identity(agent, env_name)) writer.header(key, value);
  writer.header("replay", options.include_replay ? "1" : "0");
  if (!options.label.empty()) writer.header("label", options.label);
}

}  // namespace detail

/// The checkpoint of `agent`'s learning state and `rng`'s state, as the bytes save_checkpoint writes to its file
/// (a CheckpointReader made from them reads it back). `env_name` is checked again on load.
template <class Agent>
std::string checkpoint_bytes(Agent& agent, const Rng& rng, std::string_view env_name, CheckpointOptions options = {}) {
  CheckpointWriter writer;
  detail::write_checkpoint_header(writer, agent, env_name, options);
  agent.checkpoint_fields(writer, options.include_replay);
  auto words = rng.state();
  for (std::size_t i = 0; i < words.size(); ++i) writer.field("rng." + std::to_string(i), words[i]);
  if (options.position != nullptr) {
    TrainPosition position = *options.position;
    writer.field("train.steps", position.steps);
    writer.field("train.episodes", position.episodes);
    writer.field("train.updates", position.updates);
  }
  return writer.bytes();
}

/// Saves `agent`'s learning state and `rng`'s state to `path` (written to a temporary file, then renamed, so
/// a crash never leaves half a checkpoint in place of a good one). `env_name` is checked again on load.
template <class Agent>
void save_checkpoint(const std::filesystem::path& path, Agent& agent, const Rng& rng, std::string_view env_name,
                     CheckpointOptions options = {}) {
  write_file_atomically(path, checkpoint_bytes(agent, rng, env_name, options), "save_checkpoint");
}

/// Restores what save_checkpoint wrote into `agent` and `rng`. A file that is corrupt, truncated, of another
/// version, saved for another agent kind, env, scalar, head count, noise type or size, or holding a value the
/// agent cannot use (an array of another shape, a replay beyond the agent's capacity, an action outside the box, a
/// head outside [0, M), a value that is not finite, a negative count, an engine state of zeros) is refused with
/// mapg::Error naming the field, and then neither `agent` nor `rng` has changed. With `position`, the train
/// loop's position is read too (the file must have one). Returns whether the replay was restored.
/// `reader` has read the checkpoint, from a file or from bytes; see the overload that takes a path.
template <class Agent>
bool load_checkpoint(CheckpointReader& reader, Agent& agent, Rng& rng, std::string_view env_name,
                     TrainPosition* position = nullptr) {
  for (const auto& [key, value] : detail::checkpoint_identity(agent, env_name)) {
    if (key == "noise" && reader.version() < 3) continue;  // version 2 recorded no noise type
    reader.expect(key, value);
  }
  const bool with_replay = reader.header("replay") == "1";
  std::array<std::uint64_t, 4> words{};
  TrainPosition saved;
  for (const bool checking : {true, false}) {
    reader.set_checking(checking);
    agent.checkpoint_fields(reader, with_replay);
    for (std::size_t i = 0; i < words.size(); ++i) reader.field("rng." + std::to_string(i), words[i]);
    detail::check_field(reader, Rng::valid_state(words), "rng.0",
                        "and the three after it are all zero, a state the engine (xoshiro256++) never leaves");
    if (position != nullptr) {
      detail::integer_field(reader, "train.steps", saved.steps, 0);
      detail::integer_field(reader, "train.episodes", saved.episodes, 0);
      detail::integer_field(reader, "train.updates", saved.updates, 0);
    }
  }
  rng.set_state(words);
  if (position != nullptr) *position = saved;
  return with_replay;
}

/// Restores what save_checkpoint wrote to `path` into `agent` and `rng`: the overload above, on that file.
template <class Agent>
bool load_checkpoint(const std::filesystem::path& path, Agent& agent, Rng& rng, std::string_view env_name,
                     TrainPosition* position = nullptr) {
  CheckpointReader reader(path);
  return load_checkpoint(reader, agent, rng, env_name, position);
}

}  // namespace mapg
