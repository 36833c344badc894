#pragma once

#include <optional>
#include <string>
#include <vector>

namespace mrs::core {

/// The candidate closest to `word` by edit distance, if it is close enough to be a likely typo
/// (at most a third of the word's length, and at least one edit): for "did you mean" hints.
[[nodiscard]] std::optional<std::string> closest_match(const std::string& word,
                                                       const std::vector<std::string>& candidates);

}  // namespace mrs::core
