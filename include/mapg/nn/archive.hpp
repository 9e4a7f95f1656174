#pragma once
// Learning state as checkpoint fields (train/checkpoint.hpp): a parameter buffer, an Adam optimiser, an integer,
// saved by a CheckpointWriter or read, checked and then restored by a CheckpointReader, and the checks a reader
// makes of what it read. A reader visits the fields twice, reading them into copies both times: in the first pass
// every check runs, and only the second pass (`archive_applies`) stores the copies, so a refused file changes
// nothing.

#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"

#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace mapg::detail {

/// True when `archive` is a reader past the pass that checks every field: the pass that restores them.
template <class Archive>
bool archive_applies(const Archive& archive) {
  if constexpr (Archive::reading) return !archive.checking();
  return false;
}

/// Refuses field `name` of a checkpoint being read unless `valid`: mapg::Error naming the file and the field,
/// then `parts`, what is wrong with it. A writer checks nothing (its values are the agent's own).
template <class Archive, class... Parts>
void check_field(const Archive& archive, bool valid, std::string_view name, const Parts&... parts) {
  if constexpr (Archive::reading) {
    if (!valid) archive.refuse(name, parts...);
  }
}

/// Refuses field `name` unless `values` is `rows x cols`; `why` says where that shape comes from.
template <class Archive, class Derived, class... Why>
void check_shape(const Archive& archive, std::string_view name, const Eigen::EigenBase<Derived>& values, Index rows,
                 Index cols, const Why&... why) {
  check_field(archive, values.rows() == rows && values.cols() == cols, name, "is ", values.rows(), "x",
              values.cols(), ", ", why..., " ", rows, "x", cols);
}

/// Refuses field `name` at its first entry for which `usable` is false, naming the entry, its value and
/// `requirement` (what the entry should have been).
template <class Archive, class Derived, class Usable>
void check_entries(const Archive& archive, std::string_view name, const Eigen::DenseBase<Derived>& values,
                   Usable usable, std::string_view requirement) {
  if constexpr (Archive::reading) {
    for (Index c = 0; c < values.cols(); ++c) {
      for (Index r = 0; r < values.rows(); ++r) {
        if (!usable(values(r, c))) {
          archive.refuse(name, "holds ", values(r, c), " at [", r, ", ", c, "], ", requirement);
        }
      }
    }
  }
}

/// Refuses field `name` unless every entry of `values` is finite.
template <class Archive, class Derived>
void check_finite(const Archive& archive, std::string_view name, const Eigen::DenseBase<Derived>& values) {
  check_entries(archive, name, values, [](auto x) { return std::isfinite(static_cast<double>(x)); },
                "which is not finite");
}

/// The largest count a checkpoint may hold (2^62): more steps, episodes or updates than any run makes, and far
/// enough below the int64 limit that counting on from it cannot overflow.
inline constexpr std::int64_t max_checkpoint_count = std::int64_t{1} << 62;

/// Field `name` as an integer, refused outside [low, high].
template <class Archive>
void integer_field(Archive& archive, const std::string& name, std::int64_t& value, std::int64_t low,
                   std::int64_t high = max_checkpoint_count) {
  archive.field(name, value);
  check_field(archive, value >= low, name, "is ", value, "; it must be at least ", low);
  check_field(archive, value <= high, name, "is ", value, "; it must be at most ", high);
}

/// An integer member as field `name`, refused outside [low, high]: read into a copy, stored in the applying pass.
template <class Archive, std::integral T>
void archive_integer(Archive& archive, const std::string& name, T& member, std::int64_t low,
                     std::int64_t high = max_checkpoint_count) {
  std::int64_t value = member;
  integer_field(archive, name, value, low, high);
  if (archive_applies(archive)) member = static_cast<T>(value);
}

/// One buffer (`view`, e.g. an Mlp's parameters()) as field `name`, of the buffer's size and finite. It is read
/// into a copy, so the checking pass compares its shape, and copied back only in the restoring pass.
template <class S, class Archive, class View>
void archive_buffer(Archive& archive, const std::string& name, View&& view) {
  Vector<S> copy = view;
  archive.field(name, copy);
  check_finite(archive, name, copy);
  if (archive_applies(archive)) view = copy;
}

/// An Adam optimiser's moments and step count as fields `name.m`, `name.v`, `name.steps` (finite moments, a
/// second moment and a step count that are not negative).
template <class S, class Archive>
void archive_adam(Archive& archive, const std::string& name, Adam<S>& adam) {
  Vector<S> m = adam.first_moment(), v = adam.second_moment();
  std::int64_t steps = adam.steps();
  archive.field(name + ".m", m);
  archive.field(name + ".v", v);
  integer_field(archive, name + ".steps", steps, 0);
  check_finite(archive, name + ".m", m);
  check_finite(archive, name + ".v", v);
  check_entries(archive, name + ".v", v, [](S x) { return x >= S(0); }, "but a second moment is never negative");
  if (archive_applies(archive)) adam.restore(m, v, steps);
}

}  // namespace mapg::detail
