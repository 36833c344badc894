#pragma once

#include <string>

#include "mrs/deduction/pt_net.hpp"
#include "mrs/deduction/task_net.hpp"

namespace mrs::deduction {

/// Graphviz DOT of a P/T net: places as circles (with their initial tokens), transitions as boxes,
/// arcs with their weights.
[[nodiscard]] std::string pt_net_dot(const PtNet& net);

/// Graphviz DOT of a task net as the thesis draws it: states as circles (the initial one bold),
/// one box per quadruple labelled with its condition, actions in bold.
[[nodiscard]] std::string task_net_dot(const TaskNet& net);

}  // namespace mrs::deduction
