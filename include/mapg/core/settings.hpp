#pragma once
// Settings: every config aggregate describes its fields once — name, one-line doc and the bounds that
// validation checks — and validation, the programs' flags, run records and the docs' tables derive from it.
//
// A config takes part through a static member template `describe(self, visit)` that calls `visit` once per
// field, with a `Setting` (a value with its name, doc and bounds) or a `Group` (a nested config):
//
//   struct MyConfig {
//     double rate = 1e-3;
//     AdamConfig adam{};
//     template <class Self, class Visit>
//     static void describe(Self& self, Visit&& visit) {
//       visit(Setting("rate", self.rate, "step size").above(0));
//       visit(group("adam", self.adam, "Adam's moments"));
//     }
//     void validate(std::string_view name = "MyConfig") const { check_settings(*this, name); }
//   };
//
// `Self` is the config or a const config, so one description serves reading and writing alike.
// `for_each_setting` walks the description depth first with dotted paths ("adam.beta1").

#include "mapg/core/error.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace mapg {

/// An enum is a setting when `setting_choices(E{})` (found by ADL) returns its values with their names, e.g.
/// `constexpr std::array<std::pair<CriticTarget, std::string_view>, 2> setting_choices(CriticTarget)`.
template <class T>
concept NamedEnum = std::is_enum_v<T> && requires {
  { setting_choices(T{}).begin()->first } -> std::convertible_to<T>;
  { setting_choices(T{}).begin()->second } -> std::convertible_to<std::string_view>;
};

/// The single values a setting can hold: bool, integers, floating point, text and named enums.
template <class T>
concept SettingScalar = std::same_as<T, bool> || std::integral<T> || std::floating_point<T> ||
                        std::same_as<T, std::string> || NamedEnum<T>;

namespace detail {

template <class T>
struct SettingList : std::false_type {};
template <SettingScalar T>
struct SettingList<std::vector<T>> : std::true_type {
  using Element = T;
};
template <SettingScalar T, std::size_t N>
struct SettingList<std::array<T, N>> : std::true_type {
  using Element = T;
};

}  // namespace detail

/// Lists of single values: `std::vector<T>` (any length) and `std::array<T, N>` (exactly N), written "64,64".
template <class T>
concept SettingList = detail::SettingList<T>::value;

/// What a Setting may hold.
template <class T>
concept SettingType = SettingScalar<T> || SettingList<T>;

// ---------------------------------------------------------------------------------------------------------
// Text: how a value is written on a command line, in a doc table and in error messages, and read back.

namespace detail {

template <class T>
constexpr std::string_view scalar_kind() {
  if constexpr (std::same_as<T, bool>) return "true or false";
  else if constexpr (std::integral<T>) return "an integer";
  else if constexpr (std::floating_point<T>) return "a number";
  else if constexpr (std::same_as<T, std::string>) return "a text";
  else return "a name";
}

template <NamedEnum E>
std::string choice_list() {
  std::string list;
  for (const auto& [value, name] : setting_choices(E{})) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

/// Moves `items` into the list `out`: any length for a vector, exactly N for an array (else false, `out` unchanged).
template <class T>
bool assign_list(std::vector<typename SettingList<T>::Element>&& items, T& out) {
  if constexpr (requires { std::tuple_size<T>::value; }) {
    if (items.size() != std::tuple_size<T>::value) return false;
    std::move(items.begin(), items.end(), out.begin());
  } else {
    out = std::move(items);
  }
  return true;
}

}  // namespace detail

/// `value` as text: `true`, `64`, `0.001` (the shortest text that reads back to the same number), `inf`,
/// a name, or a comma list `64,64`.
template <SettingType T>
std::string to_text(const T& value) {
  if constexpr (SettingList<T>) {
    std::string out;
    for (const auto& item : value) {
      if (!out.empty()) out += ',';
      out += to_text(item);
    }
    return out;
  } else if constexpr (std::same_as<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::integral<T>) {
    return std::to_string(value);
  } else if constexpr (std::floating_point<T>) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    std::array<char, 64> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    return std::string(buffer.data(), result.ptr);
  } else if constexpr (std::same_as<T, std::string>) {
    return value;
  } else {
    for (const auto& [choice, name] : setting_choices(T{})) {
      if (choice == value) return std::string(name);
    }
    return "(unnamed " + std::to_string(static_cast<long long>(value)) + ")";
  }
}

/// What text a setting of type T takes, for messages: "an integer", "a comma list of numbers", "one of a, b".
template <SettingType T>
std::string text_kind() {
  if constexpr (SettingList<T>) {
    using E = typename detail::SettingList<T>::Element;
    std::string kind(detail::scalar_kind<E>());
    if constexpr (NamedEnum<E>) kind = "a name (" + detail::choice_list<E>() + ")";
    if constexpr (requires { std::tuple_size<T>::value; }) {
      return "a comma list of " + std::to_string(std::tuple_size<T>::value) + " values, each " + kind;
    } else {
      return "a comma list, each " + kind;
    }
  } else if constexpr (NamedEnum<T>) {
    return "one of " + detail::choice_list<T>();
  } else {
    return std::string(detail::scalar_kind<T>());
  }
}

/// Reads `text` into `out`; false (and `out` unchanged) when it is not a value of type T.
template <SettingType T>
[[nodiscard]] bool from_text(std::string_view text, T& out) {
  if constexpr (SettingList<T>) {
    using E = typename detail::SettingList<T>::Element;
    std::vector<E> items;
    if (!text.empty()) {
      for (std::size_t begin = 0;;) {
        const std::size_t end = std::min(text.find(',', begin), text.size());
        E item{};
        if (!from_text(text.substr(begin, end - begin), item)) return false;
        items.push_back(std::move(item));
        if (end == text.size()) break;
        begin = end + 1;
      }
    }
    return detail::assign_list(std::move(items), out);
  } else if constexpr (std::same_as<T, bool>) {
    if (text != "true" && text != "false") return false;
    out = text == "true";
    return true;
  } else if constexpr (std::integral<T> || std::floating_point<T>) {
    T value{};
    const char* end = text.data() + text.size();
    const auto [ptr, error] = std::from_chars(text.data(), end, value);
    if (error != std::errc{} || ptr != end || text.empty()) return false;
    out = value;
    return true;
  } else if constexpr (std::same_as<T, std::string>) {
    out = std::string(text);
    return true;
  } else {
    for (const auto& [choice, name] : setting_choices(T{})) {
      if (name == text) {
        out = choice;
        return true;
      }
    }
    return false;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Setting: one described field.

/// One described field of a config: its name, a one-line doc, the value (a reference into the config) and the
/// bounds `validate` checks. Configs make them in `describe`: `Setting("tau", self.tau, "soft update").above(0)`.
/// Numeric bounds apply to every entry of a list; a floating value must be finite unless `infinite_allowed()`.
template <class T>
  requires SettingType<std::remove_const_t<T>>
class Setting {
public:
  using Value = std::remove_const_t<T>;

  Setting(std::string_view name, T& value, std::string_view doc) : name_(name), doc_(doc), value_(&value) {}

  Setting& at_least(double bound) { return low(bound, true); }
  Setting& above(double bound) { return low(bound, false); }
  Setting& at_most(double bound) { return high(bound, true); }
  Setting& below(double bound) { return high(bound, false); }
  /// ±∞ is a valid value (e.g. an open upper limit of a healthy range); NaN never is.
  Setting& infinite_allowed() {
    infinite_allowed_ = true;
    return *this;
  }
  /// A text or a list must not be empty.
  Setting& not_empty() {
    not_empty_ = true;
    return *this;
  }
  /// A text must be one of `choices` (which must outlive the Setting, e.g. a static array of names).
  template <class Range>
  Setting& one_of(const Range& choices) {
    choices_.assign(std::begin(choices), std::end(choices));
    return *this;
  }

  [[nodiscard]] std::string_view name() const noexcept { return name_; }
  [[nodiscard]] std::string_view doc() const noexcept { return doc_; }
  [[nodiscard]] T& value() const noexcept { return *value_; }
  [[nodiscard]] const std::vector<std::string_view>& choices() const noexcept { return choices_; }

  /// What the bounds ask for, as the message names it: "must be in (0, 1]", "must be >= 1", "each entry
  /// must be > 0"; empty when any value of the type will do.
  [[nodiscard]] std::string requirement() const {
    std::string range = range_text();
    if constexpr (SettingList<Value>) {
      std::string text = not_empty_ ? "must not be empty" : "";
      if (!range.empty()) text += (text.empty() ? "each entry " : "; each entry ") + range;
      return text;
    } else if constexpr (NamedEnum<Value>) {
      return "must be one of " + detail::choice_list<Value>();
    } else if constexpr (std::same_as<Value, std::string>) {
      if (!choices_.empty()) {
        std::string list;
        for (const auto choice : choices_) list += (list.empty() ? "" : ", ") + std::string(choice);
        return "must be one of " + list;
      }
      return not_empty_ ? "must not be empty" : "";
    } else {
      return range;
    }
  }

  /// Why `candidate` breaks the bounds ("must be in (0, 1]"), or nothing when it keeps them.
  [[nodiscard]] std::optional<std::string> problem(const Value& candidate) const {
    if constexpr (SettingList<Value>) {
      if (not_empty_ && std::begin(candidate) == std::end(candidate)) return requirement();
      for (const auto& item : candidate) {
        if (scalar_problem(item)) return requirement();
      }
      return std::nullopt;
    } else if constexpr (std::same_as<Value, std::string>) {
      if (not_empty_ && candidate.empty()) return requirement();
      if (!choices_.empty()) {
        for (const auto choice : choices_) {
          if (choice == candidate) return std::nullopt;
        }
        return requirement();
      }
      return std::nullopt;
    } else {
      if (const auto p = scalar_problem(candidate)) return p;
      return std::nullopt;
    }
  }

  /// Throws mapg::Error for `where` (e.g. "MapgConfig.tau") unless the value keeps the bounds.
  void check(std::string_view where) const {
    if (const auto p = problem(*value_)) fail(std::string(where), *p, " (got ", to_text(*value_), ")");
  }

private:
  struct Limit {
    double value;
    bool inclusive;
  };

  Setting& low(double bound, bool inclusive) {
    low_ = Limit{bound, inclusive};
    return *this;
  }
  Setting& high(double bound, bool inclusive) {
    high_ = Limit{bound, inclusive};
    return *this;
  }

  [[nodiscard]] std::string range_text() const {
    const auto number = [](double x) { return to_text(x); };
    if (low_ && high_ && low_->inclusive && high_->inclusive && low_->value == high_->value) {
      return "must be " + number(low_->value);
    }
    if (low_ && high_) {
      return "must be in " + std::string(low_->inclusive ? "[" : "(") + number(low_->value) + ", " +
             number(high_->value) + (high_->inclusive ? "]" : ")");
    }
    if (low_) return std::string(low_->inclusive ? "must be >= " : "must be > ") + number(low_->value);
    if (high_) return std::string(high_->inclusive ? "must be <= " : "must be < ") + number(high_->value);
    return "";
  }

  template <class Item>
  [[nodiscard]] std::optional<std::string> scalar_problem(const Item& item) const {
    if constexpr (std::floating_point<Item>) {
      if (std::isnan(item)) return std::string("must be a number, not NaN");
      if (std::isinf(item) && !infinite_allowed_) {
        const std::string range = range_text();
        return range.empty() ? std::string("must be finite") : range + " and finite";
      }
    }
    if constexpr ((std::integral<Item> || std::floating_point<Item>) && !std::same_as<Item, bool>) {
      const auto x = static_cast<double>(item);
      const bool too_low = low_ && (low_->inclusive ? x < low_->value : x <= low_->value);
      const bool too_high = high_ && (high_->inclusive ? x > high_->value : x >= high_->value);
      if (too_low || too_high) return range_text();
    }
    return std::nullopt;
  }

  std::string_view name_;
  std::string_view doc_;
  T* value_;
  std::optional<Limit> low_;
  std::optional<Limit> high_;
  std::vector<std::string_view> choices_;
  bool infinite_allowed_ = false;
  bool not_empty_ = false;
};

template <class T>
Setting(std::string_view, T&, std::string_view) -> Setting<T>;

/// A nested config inside a config: its settings appear under `name.` (or at the parent's level, for a config
/// that extends another: see `merged`).
template <class C>
struct Group {
  std::string_view name;  ///< empty: the members are the parent's own settings
  C& value;
  std::string_view doc;
};

/// The settings of `value` under `name.`: `visit(group("adam", self.adam, "Adam's moments"))`.
template <class C>
Group<C> group(std::string_view name, C& value, std::string_view doc) {
  return {name, value, doc};
}

/// The settings of `value` as the parent's own (TD3's config extends MAPG's: `agent.tau`, not
/// `agent.actor_critic.tau`).
template <class C>
Group<C> merged(C& value) {
  return {{}, value, {}};
}

namespace detail {

struct IgnoreVisit {
  template <class T>
  void operator()(const T&) const {}
};

}  // namespace detail

/// A config that describes its settings (see the top of this file).
template <class C>
concept Described = requires(C& config, detail::IgnoreVisit visit) {
  std::remove_const_t<C>::describe(config, visit);
};

namespace detail {

template <class Leaf>
struct FlatVisit {
  Leaf& leaf;
  std::string prefix;

  template <class T>
  void operator()(const Setting<T>& setting) const {
    leaf(prefix + std::string(setting.name()), setting);
  }
  template <class C>
  void operator()(const Group<C>& group) const {
    FlatVisit inner{leaf, group.name.empty() ? prefix : prefix + std::string(group.name) + "."};
    std::remove_const_t<C>::describe(group.value, inner);
  }
};

}  // namespace detail

/// Calls `leaf(path, setting)` for every setting of `config`, groups included, in declaration order; `path`
/// is the dotted name below `config` ("adam.beta1"), after `prefix`.
///
/// Every nested config's `describe` is instantiated once per leaf type. A leaf whose type does not depend on
/// `config`'s type (a named function object, as `check_settings` passes) shares those instantiations among all the
/// configs that nest the same parts; a lambda inside a function template is a new type for every config.
template <Described C, class Leaf>
void for_each_setting(C& config, Leaf&& leaf, std::string prefix = {}) {
  detail::FlatVisit<std::remove_reference_t<Leaf>> visit{leaf, std::move(prefix)};
  std::remove_const_t<C>::describe(config, visit);
}

namespace detail {

// check_settings' leaf, a named type (see for_each_setting).
struct CheckLeaf {
  const std::string& prefix;

  template <class T>
  void operator()(const std::string& path, const Setting<T>& setting) const {
    setting.check(prefix + path);
  }
};

}  // namespace detail

/// Throws mapg::Error naming the first setting of `config` outside its bounds as `name.path` (`path` when `name` is
/// empty), with its value: `MapgConfig.tau: must be in (0, 1] (got 1.5)`.
template <Described C>
void check_settings(const C& config, std::string_view name) {
  const std::string prefix = name.empty() ? std::string() : std::string(name) + ".";
  for_each_setting(config, detail::CheckLeaf{prefix});
}

}  // namespace mapg
