#include "mrs/core/events.hpp"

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

}  // namespace mrs::core
