#pragma once

#include <fmt/format.h>

#include <compare>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrs::core {

/// A typed integer identifier: an `Id<RobotTag>` cannot be passed where an `Id<ObjectTag>` is
/// expected, and neither converts silently to or from a plain integer.
///
/// Value 0 is reserved for "no id" (a default-constructed id is invalid). Ids are cheap to copy,
/// totally ordered and hashable, so they can key maps and be compared in deterministic traces.
template <typename Tag, typename Rep = std::uint32_t>
class Id {
 public:
  using rep_type = Rep;

  constexpr Id() noexcept = default;
  constexpr explicit Id(Rep value) noexcept : value_(value) {}

  [[nodiscard]] constexpr Rep value() const noexcept { return value_; }
  [[nodiscard]] constexpr bool valid() const noexcept { return value_ != 0; }
  constexpr explicit operator bool() const noexcept { return valid(); }

  constexpr auto operator<=>(const Id&) const noexcept = default;

 private:
  Rep value_ = 0;
};

template <typename Tag, typename Rep>
[[nodiscard]] std::string to_string(Id<Tag, Rep> id) {
  return std::to_string(id.value());
}

/// A typed name: the id of a thing the scenario names (a robot, an object, a plan step). A
/// `Name<RobotTag>` is not a `Name<ObjectTag>`, and neither is a plain string: a name is made
/// explicitly (`RobotId{"robot_1"}`) and read as `str()`. Ordered and hashable like its string.
template <typename Tag>
class Name {
 public:
  Name() = default;
  explicit Name(std::string value) : value_(std::move(value)) {}
  explicit Name(const char* value) : value_(value) {}

  [[nodiscard]] const std::string& str() const noexcept { return value_; }
  [[nodiscard]] bool empty() const noexcept { return value_.empty(); }

  auto operator<=>(const Name&) const = default;
  bool operator==(const Name&) const = default;
  /// Whether it is this text: a name is compared with what a person or a file wrote.
  bool operator==(std::string_view text) const noexcept { return value_ == text; }

 private:
  std::string value_;
};

template <typename Tag>
[[nodiscard]] const std::string& to_string(const Name<Tag>& name) noexcept {
  return name.str();
}
template <typename Tag>
std::ostream& operator<<(std::ostream& out, const Name<Tag>& name) {
  return out << name.str();
}

/// The names a plan speaks of (core/plan.hpp).
using StepId = Name<struct StepTag>;
using RobotId = Name<struct RobotTag>;
using ObjectId = Name<struct ObjectTag>;

/// The names as their strings, for the interfaces that take strings (a world query, a message).
template <typename Tag>
[[nodiscard]] std::vector<std::string> strings_of(const std::vector<Name<Tag>>& names) {
  std::vector<std::string> out;
  out.reserve(names.size());
  for (const auto& n : names) out.push_back(n.str());
  return out;
}

}  // namespace mrs::core

template <typename Tag>
struct std::hash<mrs::core::Name<Tag>> {
  std::size_t operator()(const mrs::core::Name<Tag>& n) const noexcept {
    return std::hash<std::string>{}(n.str());
  }
};

template <typename Tag>
struct fmt::formatter<mrs::core::Name<Tag>> : fmt::formatter<std::string_view> {
  template <typename Context>
  auto format(const mrs::core::Name<Tag>& n, Context& ctx) const {
    return fmt::formatter<std::string_view>::format(n.str(), ctx);
  }
};

template <typename Tag, typename Rep>
struct std::hash<mrs::core::Id<Tag, Rep>> {
  std::size_t operator()(mrs::core::Id<Tag, Rep> id) const noexcept {
    return std::hash<Rep>{}(id.value());
  }
};
