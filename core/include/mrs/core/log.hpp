#pragma once

#include <spdlog/spdlog.h>

namespace mrs::core {

/// Verbosity chosen on the command line: -q gives kQuiet, -v gives kVerbose, -vv kTrace.
enum class Verbosity { kQuiet, kNormal, kVerbose, kTrace };

/// Sets up the process-wide logger: messages to stderr, with the level for `verbosity`.
/// Call once from `main`; libraries only log through spdlog and never configure it.
void setup_logging(Verbosity verbosity);

}  // namespace mrs::core
