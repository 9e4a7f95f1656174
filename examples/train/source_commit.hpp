#pragma once
// The git commit train was built from, for config.json.

#include <string_view>

namespace mapg::examples {

/// The commit of the sources ("…-dirty" when the work tree differed from it), or "" outside a git checkout.
/// Defined in source_commit.cpp, the one translation unit that a new commit recompiles.
[[nodiscard]] std::string_view source_commit() noexcept;

}  // namespace mapg::examples
