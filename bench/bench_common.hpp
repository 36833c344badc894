#pragma once

// What every benchmark program shares: the RESULT line format and a stopwatch.

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace mrs::bench {

using Clock = std::chrono::steady_clock;

/// Prints `RESULT <name> <value> <unit>`, the line docs/PERFORMANCE.md figures come from.
inline void result(const std::string& name, double value, const char* unit) {
  fmt::print("RESULT {} {:.4g} {}\n", name, value, unit);
  std::fflush(stdout);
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
