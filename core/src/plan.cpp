#include "mrs/core/plan.hpp"

#include <algorithm>

namespace mrs::core {

const std::vector<std::string>& step_kind_names() {
  static const std::vector<std::string> names = {"move_to", "grasp", "release", "hold", "weld"};
  return names;
}

const char* to_string(StepKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < kStepKinds ? step_kind_names()[i].c_str() : "?";
}

std::optional<StepKind> step_kind(std::string_view name) noexcept {
  const auto& names = step_kind_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<StepKind>(it - names.begin());
}

std::optional<StepKind> step_kind_at(std::uint64_t n) noexcept {
  if (n >= kStepKinds) return std::nullopt;
  return static_cast<StepKind>(n);
}

}  // namespace mrs::core
