#include "mrs/core/version.hpp"

namespace mrs::core {

std::string_view version() noexcept { return MRS_VERSION_STRING; }

}  // namespace mrs::core
