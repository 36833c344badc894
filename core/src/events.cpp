#include "mrs/core/events.hpp"

#include <utility>

namespace mrs::core {

const char* to_string(PhysicalEvent::Kind k) noexcept {
  switch (k) {
    case PhysicalEvent::Kind::kSelect:
      return "select";
    case PhysicalEvent::Kind::kDrag:
      return "drag";
    case PhysicalEvent::Kind::kRelease:
      return "release";
  }
  return "?";
}

const std::vector<std::string>& operator_command_names() {
  static const std::vector<std::string> names = {"retry",     "robot_available", "bypass",
                                                 "cancel",    "approve",         "reject",
                                                 "interrupt", "reload",          "approval"};
  return names;
}

const char* to_string(OperatorCommand::Kind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  const auto& names = operator_command_names();
  return i < names.size() ? names[i].c_str() : "?";
}

CommandAction OperatorCommand::action_of(Kind k) {
  // Every alternative is default-constructible: the one at the kind's index.
  return [k]<std::size_t... I>(std::index_sequence<I...>) {
    CommandAction out;
    ((static_cast<std::size_t>(k) == I ? (out.emplace<I>(), 0) : 0), ...);
    return out;
  }
  (std::make_index_sequence<std::variant_size_v<CommandAction>>{});
}

std::optional<OperatorCommand::Kind> operator_command_kind(const std::string& name) noexcept {
  const auto& names = operator_command_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<OperatorCommand::Kind>(i);
  }
  return std::nullopt;
}

}  // namespace mrs::core
