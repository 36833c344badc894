#pragma once

// The arms along a plan (docs/patterns.md, "Arms that do not collide"): private to the planner.

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mrs/core/kinematics.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// What clearing the arms of a plan did.
struct ArmsCleared {
  /// One ordering the check added: `step` now waits for `waits_for`, and why.
  struct Ordering {
    core::StepId step;
    core::StepId waits_for;
    std::string why;
  };
  std::vector<Ordering> added;
  /// Set when no ordering of the motions keeps the arms apart: what meets where.
  std::optional<std::string> failure;
  long checks = 0;  ///< pairs of stretches looked at
};

/// Checks every robot's links along the plan's motions (and where it stands between them)
/// against every other robot's that can be there at the same time under the plan's partial
/// order; robots the plan does not move stand where they are. Where two would meet, one waits
/// for the other: the ordering is added to `steps` (their `after` lists and estimated times), the
/// cheaper order first, until none meet or no order helps (then `failure` says which meet).
/// Steps are in the order they were emitted; a robot's steps are already in order.
/// `keep_apart`: pairs of robots (in name order) whose arms touched executing the task: no two
/// of their motions may overlap in time, whatever the geometry says.
/// `geometry` false: only those pairs are checked.
ArmsCleared clear_arms(std::vector<PlanStep>& steps, const Projection& world,
                       const core::Kinematics& kin,
                       const std::set<std::pair<std::string, std::string>>& keep_apart,
                       bool geometry = true);

/// The estimated times again (start = the latest end of what a step waits for), after orderings
/// were added; the steps' durations are kept.
void reschedule(std::vector<PlanStep>& steps);

}  // namespace mrs::planner
