#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <string>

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

}  // namespace mrs::core

template <typename Tag, typename Rep>
struct std::hash<mrs::core::Id<Tag, Rep>> {
  std::size_t operator()(mrs::core::Id<Tag, Rep> id) const noexcept {
    return std::hash<Rep>{}(id.value());
  }
};
