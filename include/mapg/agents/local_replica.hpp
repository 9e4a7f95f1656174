#pragma once
// LocalReplica: the ReplicaSync of an agent that trains alone in one process, the default of Mapg, Td3 and Svg0.
// The agents test `local` at compile time and make no sync calls, so the single-process build pays nothing.

#include "mapg/concepts.hpp"

#include <span>

namespace mapg {

/// The one replica of a single-process run: nothing to share, average or gather. Models ReplicaSync for float
/// and double; its members exist for the concept only (the agents skip them because `local` is true).
struct LocalReplica {
  static constexpr bool local = true;
  [[nodiscard]] static constexpr int replicas() noexcept { return 1; }
  template <Scalar S>
  static constexpr void share(std::span<S>) noexcept {}
  template <Scalar S>
  static constexpr void average(std::span<S>) noexcept {}
  /// One replica: `values` is `mine`.
  template <Scalar S>
  static constexpr void gather(std::span<const S> mine, std::span<S> values) noexcept {
    for (std::size_t i = 0; i < mine.size(); ++i) values[i] = mine[i];
  }
};

static_assert(ReplicaSync<LocalReplica, float>);
static_assert(ReplicaSync<LocalReplica, double>);

}  // namespace mapg
