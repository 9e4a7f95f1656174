#pragma once
// What a user most likely meant by a name that does not exist, a flag or a setting's key: the programs add it to
// their refusal ("--agent.tua: no such flag; did you mean --agent.tau?").

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace mapg::examples {

namespace detail {

// The edits (insertions, deletions, substitutions, swaps of neighbours) that turn `a` into `b`.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace detail

/// The name of `names` that `given` most likely means: the first whose last dotted parts are `given` (a setting's
/// key without its part: `critic_l2` for `agent.critic_l2`), else the nearest within a few edits (`agent.tua` for
/// `agent.tau`: one edit, or a fifth of the length for long names). Empty when none is near.
inline std::string nearest_name(std::string_view given, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (!given.empty() && name.size() > given.size() && name.ends_with(given) &&
        name[name.size() - given.size() - 1] == '.') {
      return name;
    }
  }
  std::string nearest;
  std::size_t best = std::max<std::size_t>(1, given.size() / 5) + 1;
  for (const std::string& name : names) {
    if (const std::size_t distance = detail::edit_distance(given, name); distance < best) {
      best = distance;
      nearest = name;
    }
  }
  return nearest;
}

}  // namespace mapg::examples
