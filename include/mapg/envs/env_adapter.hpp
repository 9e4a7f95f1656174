#pragma once
// EnvAdapter<E>: the base of the env adapters (CheckedEnv, TimeLimit). It holds the inner env and passes on
// what an adapter leaves alone, so that each adapter states only what it changes.

#include "mapg/concepts.hpp"
#include "mapg/core/types.hpp"

#include <string_view>
#include <utility>

namespace mapg {

/// Holds an inner env by value and forwards its name, sizes and action bounds. Derive an adapter from it and
/// define `reset` and `step`: `class MyAdapter : public EnvAdapter<E> { ... };` (CheckedEnv is the example).
template <Env E>
class EnvAdapter {
public:
  using Scalar = typename E::Scalar;
  using Inner = E;

  [[nodiscard]] std::string_view name() const noexcept { return env_.name(); }
  [[nodiscard]] Index observation_size() const noexcept { return env_.observation_size(); }
  [[nodiscard]] Index action_size() const noexcept { return env_.action_size(); }
  [[nodiscard]] const Vector<Scalar>& action_low() const noexcept { return env_.action_low(); }
  [[nodiscard]] const Vector<Scalar>& action_high() const noexcept { return env_.action_high(); }

  /// The inner env. Stepping it directly bypasses the adapter; use it to read the env's own state (or set it,
  /// where the env allows that between steps).
  [[nodiscard]] E& inner() noexcept { return env_; }
  [[nodiscard]] const E& inner() const noexcept { return env_; }

protected:
  template <class... Args>
  explicit EnvAdapter(Args&&... args) : env_(std::forward<Args>(args)...) {}

  E env_;
};

}  // namespace mapg
