#pragma once

#include <chrono>
#include <cstdint>

namespace mrs::actors::detail {

/// A cheap monotonic tick counter for timing handlers: the time-stamp counter on x86-64 (about
/// 10 ns to read here, against 25 ns for `steady_clock::now()` under kvm-clock, and it is read
/// twice per message), the steady clock in nanoseconds elsewhere.
inline std::uint64_t cycle_now() noexcept {
#if defined(__x86_64__)
  return __builtin_ia32_rdtsc();
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

/// Converts ticks of `cycle_now` to nanoseconds, calibrated against the steady clock over the
/// process's lifetime so far (at least 10 ms; it waits out the rest on the first call if needed).
std::chrono::nanoseconds cycles_to_duration(std::uint64_t cycles);

/// Marks the start of the calibration interval; called when the first runtime is created.
void start_cycle_calibration() noexcept;

}  // namespace mrs::actors::detail
