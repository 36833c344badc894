#pragma once

// What every benchmark program shares: the RESULT line format and a stopwatch.

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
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

}  // namespace mrs::bench
