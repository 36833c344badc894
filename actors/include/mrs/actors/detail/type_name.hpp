#pragma once

#include <string_view>

namespace mrs::actors::detail {

/// The compiler's spelling of T (for example `mrs::deduction::TaskDeduced`), computed at compile
/// time from `__PRETTY_FUNCTION__`. The view points into static storage, so it is valid forever
/// and stable between runs of the same binary: deterministic traces hash it.
template <typename T>
constexpr std::string_view type_name() noexcept {
  constexpr std::string_view pretty = __PRETTY_FUNCTION__;
  constexpr std::string_view key = "T = ";
  constexpr auto start = pretty.find(key) + key.size();
  constexpr auto end = pretty.find_first_of(";]", start);
  return pretty.substr(start, end - start);
}

}  // namespace mrs::actors::detail
