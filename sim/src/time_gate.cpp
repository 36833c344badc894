#include "mrs/sim/time_gate.hpp"

#include <fmt/format.h>

namespace mrs::sim {

const char* to_string(Pause p) noexcept {
  switch (p) {
    case Pause::kPlanning:
      return "planning";
    case Pause::kReportUnread:
      return "reports unread";
  }
  return "?";
}

std::string TimeGate::why() const {
  std::string out;
  for (std::size_t i = 0; i < kPauseReasons; ++i) {
    if (counts_[i] == 0) continue;
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", to_string(static_cast<Pause>(i)),
                       counts_[i]);
  }
  return out.empty() ? "open" : out;
}

}  // namespace mrs::sim
