#pragma once
// The pieces of a network's learning state as checkpoint fields (train/checkpoint.hpp): a parameter buffer and an
// Adam optimiser, saved by a CheckpointWriter or checked and then restored by a CheckpointReader.

#include "mapg/core/types.hpp"
#include "mapg/nn/adam.hpp"

#include <string>

namespace mapg::detail {

/// True when `archive` is a reader past the pass that checks every field: the pass that restores them.
template <class Archive>
bool archive_applies(const Archive& archive) {
  if constexpr (Archive::reading) return !archive.checking();
  return false;
}

/// One buffer (`view`, e.g. an Mlp's parameters()) as field `name`. It is read into a copy, so the checking
/// pass compares its shape, and copied back only in the restoring pass.
template <class S, class Archive, class View>
void archive_buffer(Archive& archive, const std::string& name, View&& view) {
  Vector<S> copy = view;
  archive.field(name, copy);
  if (archive_applies(archive)) view = copy;
}

/// An Adam optimiser's moments and step count as fields `name.m`, `name.v`, `name.steps`.
template <class S, class Archive>
void archive_adam(Archive& archive, const std::string& name, Adam<S>& adam) {
  Vector<S> m = adam.first_moment(), v = adam.second_moment();
  long long steps = adam.steps();
  archive.field(name + ".m", m);
  archive.field(name + ".v", v);
  archive.field(name + ".steps", steps);
  if (archive_applies(archive)) adam.restore(m, v, steps);
}

}  // namespace mapg::detail
