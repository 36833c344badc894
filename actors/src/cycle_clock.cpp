#include "mrs/actors/detail/cycle_clock.hpp"

#include <atomic>
#include <mutex>

namespace mrs::actors::detail {
namespace {

struct Origin {
  std::uint64_t cycles;
  std::chrono::steady_clock::time_point time;
};

Origin& origin() {
  static Origin o{cycle_now(), std::chrono::steady_clock::now()};
  return o;
}

}  // namespace

void start_cycle_calibration() noexcept { (void)origin(); }

std::chrono::nanoseconds cycles_to_duration(std::uint64_t cycles) {
#if defined(__x86_64__)
  static std::once_flag once;
  static double ns_per_cycle = 1.0;
  std::call_once(once, [] {
    const Origin& o = origin();
    auto now = std::chrono::steady_clock::now();
    while (now - o.time < std::chrono::milliseconds(10)) now = std::chrono::steady_clock::now();
    const auto c = cycle_now();
    const double ns = std::chrono::duration<double, std::nano>(now - o.time).count();
    ns_per_cycle = c > o.cycles ? ns / static_cast<double>(c - o.cycles) : 1.0;
  });
  return std::chrono::nanoseconds(
      static_cast<std::int64_t>(static_cast<double>(cycles) * ns_per_cycle));
#else
  return std::chrono::nanoseconds(static_cast<std::int64_t>(cycles));
#endif
}

}  // namespace mrs::actors::detail
