// The bodies of the standard library's constraints and functions (Library::standard() names
// them in its table), and what they share for reading their arguments and writing their answers.
// Internal to mrs_planner.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "mrs/planner/library.hpp"

namespace mrs::planner::builtin {

/// `v` with `digits` decimals.
inline std::string fmt(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// The id an argument names, or "" when it is not an id.
inline const std::string& id_of(const Value& v) {
  static const std::string none;
  return v.is_id() ? v.id() : none;
}

/// The object, the robot an argument names, or -1.
inline int object_arg(const Value& v, const EvalContext& c) {
  return c.world.object_index(id_of(v));
}
inline int robot_arg(const Value& v, const EvalContext& c) { return c.world.robot_index(id_of(v)); }

/// The answer of a check whose arguments do not name what it needs.
inline Check bad_args(const std::string& what) { return {false, "cannot check: " + what, {}}; }

/// The answer, with its explanation written only when the search keeps one (formatting the
/// detail is most of a check's cost).
template <typename Detail>
Check result(const EvalContext& c, bool holds, Detail&& detail, std::vector<std::string> objects) {
  if (!c.explain) return {holds, {}, std::move(objects)};
  return {holds, detail(), std::move(objects)};
}

/// The location an argument names, or null.
inline const core::LocationSpec* location_arg(const Value& v, const EvalContext& c) {
  return v.is_id() ? c.world.model().location(v.id()) : nullptr;
}

/// The tool that `tool` names of the robot that `robot` names, or null.
inline const core::ToolSpec* tool_arg(const Value& robot, const Value& tool, const EvalContext& c) {
  const int r = robot_arg(robot, c);
  return r < 0 || !tool.is_id() ? nullptr : c.world.robot(r).spec->tool(tool.id());
}

/// Objects in the way of grasping `o` where it is: overlapping it or resting on its top.
std::vector<int> on_top_of(const Projection& w, int o);

// ---- Constraints (cell_checks.cpp, reach_checks.cpp, weld_checks.cpp)

Check agent_available(const Args& a, const EvalContext& c);
Check actual_position_free(const Args& a, const EvalContext& c);
Check goal_position_free(const Args& a, const EvalContext& c);
Check object_movable(const Args& a, const EvalContext& c);
Check obj_in_position(const Args& a, const EvalContext& c);
Check compound_safe(const Args& a, const EvalContext& c);
Check pallet_in_position(const Args& a, const EvalContext& c);
Check pallet_free(const Args& a, const EvalContext& c);
Check can_carry(const Args& a, const EvalContext& c);
Check compound_fits_tool(const Args& a, const EvalContext& c);
Check has_tool_kind(const Args& a, const EvalContext& c);
Check tool_mounted(const Args& a, const EvalContext& c);
Check tool_free(const Args& a, const EvalContext& c);
Check keeps_grip(const Args& a, const EvalContext& c);
Check tool_suits_grip(const Args& a, const EvalContext& c);
Check grip_point_unused(const Args& a, const EvalContext& c);
Check grip_point_of(const Args& a, const EvalContext& c);
Check reach_actual(const Args& a, const EvalContext& c);
Check reach_goal(const Args& a, const EvalContext& c);
Check goal_clear(const Args& a, const EvalContext& c);
Check reach_spots(const Args& a, const EvalContext& c);
Check spots_suitable(const Args& a, const EvalContext& c);
Check spots_aligned(const Args& a, const EvalContext& c);
Check has_spots(const Args& a, const EvalContext& c);
Check objects_match(const Args& a, const EvalContext& c);

// ---- Functions (library_functions.cpp)

core::Result<std::vector<Value>> robots_with(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> tools_of(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> grip_points(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> free_places(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> welding_spots(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> solid_pose(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> wireframe_pose(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> blocker_on(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> blocker_at(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> blocker_in(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> location_of_kind(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> location_at(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> holder(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> holder_grip(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> other_holder(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> held_grip(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> is_held(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> not_held_by(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> composite_of(const Args& a, const EvalContext& c);
core::Result<std::vector<Value>> task_object(const Args& a, const EvalContext& c);

}  // namespace mrs::planner::builtin
