#include "mrs/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <memory>

namespace mrs::core {

void setup_logging(Verbosity verbosity) {
  auto logger = spdlog::stderr_color_mt("mrs");
  logger->set_pattern("%^[%l]%$ %v");
  switch (verbosity) {
    case Verbosity::kQuiet:
      logger->set_level(spdlog::level::warn);
      break;
    case Verbosity::kNormal:
      logger->set_level(spdlog::level::info);
      break;
    case Verbosity::kVerbose:
      logger->set_level(spdlog::level::debug);
      break;
    case Verbosity::kTrace:
      logger->set_level(spdlog::level::trace);
      break;
  }
  spdlog::set_default_logger(std::move(logger));
}

}  // namespace mrs::core
