#pragma once

// `mrs robot` (one robot's driver over DDS) and the session's side of `--robots dds`.

#include <string>

#include "command_line.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/session/session.hpp"

namespace mrs::app {

/// Runs the driver until SIGINT or SIGTERM; the exit code.
int robot_driver(const RobotArgs& a);

/// Sets `o` up for `--robots`: the remote robots and the DDS link to their drivers. "" or why
/// it cannot (an unknown robot, no DDS).
[[nodiscard]] std::string connect_drivers(const RobotsArgs& a, const config::Scenario& s,
                                          session::RunOptions& o);

}  // namespace mrs::app
