#pragma once

// What every benchmark program shares: the RESULT line format, a stopwatch, and the arithmetic
// of its figures (tests/bench/bench_arithmetic_test.cpp checks it).

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace mrs::bench {

using Clock = std::chrono::steady_clock;

/// Prints `RESULT <name> <value> <unit>`, the line docs/PERFORMANCE.md figures come from.
inline void result(const std::string& name, double value, const char* unit) {
  fmt::print("RESULT {} {:.4g} {}\n", name, value, unit);
  std::fflush(stdout);
}

/// The nearest-rank percentile (`p` in [0, 1]) of `v`: the smallest value with at least p of
/// the values at or below it; NaN for no values.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto rank = std::max<std::size_t>(
      1,
      static_cast<std::size_t>(std::ceil(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size()))));
  return v[std::min(rank, v.size()) - 1];
}

/// What a stream lost, in percent of what was offered; NaN when nothing was offered.
inline double lost_percent(std::uint64_t offered, std::uint64_t received) {
  if (offered == 0) return NAN;
  return 100.0 * (static_cast<double>(offered) - static_cast<double>(received)) /
         static_cast<double>(offered);
}

/// Why a stream's counts cannot be true, if they cannot: more received than offered (samples
/// of another writer were counted), or samples stamped before the stream began.
inline std::optional<std::string> implausible(std::uint64_t offered, std::uint64_t received,
                                              std::uint64_t stamped_before_start) {
  if (received > offered)
    return fmt::format("{} samples received of {} offered: another writer's were counted", received,
                       offered);
  if (stamped_before_start > 0)
    return fmt::format("{} samples stamped before the stream began: not this stream's",
                       stamped_before_start);
  return std::nullopt;
}

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A line of /proc/self/status in MiB ("VmRSS:", "VmHWM:"); NaN where there is none.
inline double status_mb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::strtod(line.c_str() + key.size(), nullptr) / 1024.0;
  }
  return NAN;
}
inline double rss_mb() { return status_mb("VmRSS:"); }
/// Peak resident memory since the last `reset_peak_rss()` (Linux: VmHWM).
inline double peak_rss_mb() { return status_mb("VmHWM:"); }
inline void reset_peak_rss() { std::ofstream("/proc/self/clear_refs") << "5"; }

}  // namespace mrs::bench
