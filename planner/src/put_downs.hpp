#pragma once

// A robot that holds an object the task does not need puts it down first (docs/patterns.md,
// "Put_Down"): which objects a task needs, and the put-downs' plans merged before the task's.
// Private to the planner.

#include <vector>

#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// Whether `object` is one of the task's or made of one (a composite of a task's part).
[[nodiscard]] bool belongs_to(const Projection& w, int object, const TaskView& task);

/// `plan` with the put-down plans' steps before its own: ids renumbered, the task's first steps
/// waiting for the put-downs' last (the task was planned on the cell as they leave it).
void after_put_downs(Plan& plan, const std::vector<Plan>& put_downs, const Projection& world);

}  // namespace mrs::planner
