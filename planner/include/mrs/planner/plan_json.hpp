#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// A plan as JSON (docs/report-format.md, `plans[]`): status, tree, explanation, steps,
/// user_request, estimates and alternatives.
[[nodiscard]] nlohmann::json to_json(const Plan& plan);
[[nodiscard]] nlohmann::json to_json(const PlanNode& node);

/// The plan tree for a person, one pattern per line, indented by level:
/// `1 weld_objects (level 1) ?agent=robot_3 ...` and `  2 move_object (level 2) <-
/// IsObj_1_InPosition`.
[[nodiscard]] std::string tree_text(const PlanNode& node);

/// Graphviz DOT of a plan tree (thesis figure 5-6): one box per pattern invocation (order,
/// level, agent), edges labelled with the constraint that invoked it.
[[nodiscard]] std::string plan_dot(const Plan& plan);
/// Graphviz DOT of a pattern's constraint net: variables as ellipses, constraints as boxes
/// joined to the variables they read, labelled with their rule.
[[nodiscard]] std::string pattern_dot(const Pattern& pattern);

}  // namespace mrs::planner
