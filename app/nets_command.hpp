#pragma once

#include <CLI/CLI.hpp>

namespace mrs::app {

/// Adds `mrs nets check` and `mrs nets export` to the command line; the callbacks set `exit_code`.
void add_nets_commands(CLI::App& app, int& exit_code);

}  // namespace mrs::app
