#pragma once

#include "command_line.hpp"

namespace mrs::app {

/// `mrs nets check`: the reachability report of a PNML net or a YAML task net; the exit code.
[[nodiscard]] int nets_check(const NetsCheckArgs& args);
/// `mrs nets export`: the net as strict standard PNML or Graphviz DOT; the exit code.
[[nodiscard]] int nets_export(const NetsExportArgs& args);

}  // namespace mrs::app
