#pragma once

#include <string_view>

namespace mrs::core {

/// The MRS version, as in the top-level CMakeLists.txt (`major.minor.patch`).
[[nodiscard]] std::string_view version() noexcept;

}  // namespace mrs::core
