#pragma once
// A registry: a compile-time list of entries (agents or envs), each a type with a `name`, looked up by name at
// run time. `with_entry(name, f)` calls `f(Entry{})` for the entry of that name.

#include <mapg/core/error.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

namespace mapg::examples {

template <class... Entries>
struct Registry {
  /// The entries' names, in registry order.
  static std::vector<std::string_view> names() { return {Entries::name...}; }

  /// "a, b, c": the names as messages list them.
  static std::string name_list() {
    std::string list;
    for (const auto name : names()) list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
  }

  static bool contains(std::string_view name) { return ((Entries::name == name) || ...); }

  /// Returns `f(Entry{})` for the entry called `name`, or throws mapg::Error for `where` (the setting that named
  /// it, e.g. "agent.name") listing the names.
  template <class F>
  static auto with_entry(std::string_view name, std::string_view where, F&& f) {
    using Result = decltype(f(std::declval<std::tuple_element_t<0, std::tuple<Entries...>>>()));
    std::optional<Result> result;
    ((Entries::name == name && (result.emplace(f(Entries{})), true)) || ...);
    if (!result) fail(std::string(where), "must be one of ", name_list(), " (got ", name, ")");
    return std::move(*result);
  }

  /// Calls `f(Entry{})` for every entry, in order.
  template <class F>
  static void for_each(F&& f) {
    (f(Entries{}), ...);
  }
};

}  // namespace mapg::examples
