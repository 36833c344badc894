#pragma once

// The command line's options of the cell for ROS 2 tools (docs/ros2.md): `--ros2` and
// `--record` of `run` and `serve`, and the `replay` subcommand.

#include <CLI/CLI.hpp>

#include <string>

#include "command_line.hpp"

namespace mrs::app {

/// `--ros2` and `--record DIR` on `cmd` (`run` or `serve`).
void add_ros2_options(CLI::App& cmd, Ros2Args& a);

/// `mrs replay DIR [--listen HOST:PORT] [--speed X] [--web-root DIR]`; the listen address is
/// read into `listen` (parsed once the command line is).
void add_replay(CLI::App& app, CommandLine& cl, std::string& listen, bool& listen_given);

}  // namespace mrs::app
