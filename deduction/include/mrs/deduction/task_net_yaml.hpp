#pragma once

#include <string>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/result.hpp"
#include "mrs/deduction/task_net.hpp"

namespace mrs::deduction {

/// Reads a task net from YAML (the format is in docs/task-nets.md). Every problem is
/// reported as `file:line:column: message`; unknown keys get a "did you mean".
[[nodiscard]] core::Result<TaskNet, core::Diagnostics> load_task_net_file(const std::string& path);
[[nodiscard]] core::Result<TaskNet, core::Diagnostics> load_task_net(const std::string& text,
                                                                     const std::string& file);

}  // namespace mrs::deduction
