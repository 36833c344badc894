#pragma once

// The command line's side of the cell for ROS 2 tools (docs/ros2.md): `--ros2` and `--record`
// of `run` and `serve`, and `mrs replay`.

#include <memory>
#include <string>

#include "command_line.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/ros2/cell_publisher.hpp"
#include "mrs/session/session.hpp"

namespace mrs::app {

/// Why `a.record` cannot take a bag ("" if it can, or none is asked for): checked before
/// anything starts.
[[nodiscard]] std::string record_problem(const Ros2Args& a);

/// The publisher `a` asks for (none if it asks for nothing), observing `o.world` (made if
/// unset) and taking the session's messages (`o.output` then goes to it too). Null with `why`
/// set when it cannot start (a --record folder that is not new and empty, no DDS).
[[nodiscard]] std::unique_ptr<ros2::CellPublisher> start_cell(const Ros2Args& a,
                                                              const RobotsArgs& robots,
                                                              const config::Scenario& s,
                                                              session::RunOptions& o,
                                                              std::string& why);

/// After the session: the `end` message, the bag closed. `ok` false (the session could not
/// run): the bag's folder is removed again. An exit code to use instead of the session's, or 0.
[[nodiscard]] int finish_cell(std::unique_ptr<ros2::CellPublisher> cell, const Ros2Args& a,
                              const nlohmann::json* end);

/// `mrs replay`: serves the page and plays the bag into it; the exit code.
int replay(const ReplayArgs& a);

}  // namespace mrs::app
