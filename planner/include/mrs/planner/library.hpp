#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mrs/core/kinematics.hpp"
#include "mrs/core/result.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/value.hpp"

namespace mrs::planner {

/// The task being planned, as the dispatcher's bindings see it.
struct TaskView {
  std::string action;
  std::vector<std::string> objects;
  /// Constraints the operator chose to bypass for this task (each only if its pattern marks it
  /// bypassable), and who did, for the explanation.
  std::set<std::string> bypass;
  std::string bypassed_by;
  /// Pairs of robots (in name order) whose arms touched while executing this task: the plan
  /// lets no motion of the one overlap in time with a motion of the other (docs/patterns.md).
  std::set<std::pair<std::string, std::string>> keep_apart;
};

/// What a constraint or a function may look at: the projected workcell, the robots'
/// kinematics, the task (the thesis's ActionPlanUtil, the Utility unit: docs/architecture.md
/// section 4).
struct EvalContext {
  const Projection& world;
  const core::Kinematics& kinematics;
  const TaskView& task;
  /// Whether checks write their detail (the explanation); searches for alternatives do not.
  bool explain = true;
};

/// The answer of one constraint: whether the condition the pattern needs holds, why (for the
/// explanation), and the objects it is about (for the operator when it cannot be repaired).
struct Check {
  bool holds = false;
  std::string detail;
  std::vector<std::string> objects;
  /// False when `holds` is false on an answer that is not a proof (a pose the numerical
  /// inverse kinematics found no solution for): a search it ends is not proven empty.
  bool proven = true;
};

using Args = std::vector<Value>;

/// A named predicate over the world (thesis tables 5-5, 5-6, 5-9 and the unary constraints of
/// 5.3-5.5). `holds` is true when the pattern can go on: `IsGoalPositionFree` holds when
/// the goal is free (the thesis calls it IsGoalPositionBlocked and means the same: "(3) is
/// false, since we placed the obstacle there").
struct ConstraintDef {
  std::string name;
  std::vector<std::string> params;  ///< names, for documentation and arity
  std::string doc;
  std::function<Check(const Args&, const EvalContext&)> check;
  /// What the operator can do when it does not hold, best first in a request
  /// (docs/patterns.md, "Requests lead with what the operator can fix").
  enum class Fix { kRobotAvailable, kByHand, kNone };
  Fix fix = Fix::kNone;
};

/// A utility function for variable values and rule bindings: one value, or (`set`) a candidate
/// set, e.g. `robots_with(grasp)` or `free_places(?object)`.
struct FunctionDef {
  std::string name;
  std::vector<std::string> params;
  std::string doc;
  bool set = false;
  std::function<core::Result<std::vector<Value>>(const Args&, const EvalContext&)> eval;
};

/// The constraints and functions patterns may name. A new pattern that needs a new predicate
/// adds one `ConstraintDef`; the solver does not change.
class Library {
 public:
  /// Every constraint and function MRS ships (docs/patterns.md lists them).
  static const Library& standard();

  void add(ConstraintDef c);
  void add(FunctionDef f);
  /// `old_name` names constraint `name` too: a pattern written with it loads, and reads as
  /// `name` (the thesis's names whose sense MRS's names turn around, docs/patterns.md).
  void alias(std::string old_name, std::string name);
  /// By its name or an alias.
  [[nodiscard]] const ConstraintDef* constraint(const std::string& name) const;
  [[nodiscard]] const FunctionDef* function(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> constraint_names() const;
  [[nodiscard]] std::vector<std::string> function_names() const;

 private:
  std::map<std::string, ConstraintDef> constraints_;
  std::map<std::string, std::string> aliases_;  // old name -> name
  std::map<std::string, FunctionDef> functions_;
};

/// How far a gripper backs off along its approach axis before grasping and after releasing, and
/// a torch above a welding spot: both the reach constraints and the steps use it.
inline constexpr double kApproachM = 0.10;
/// How close two welding spots must be to be welded (the scenario format's 1 cm; the
/// simulation's weld checks the same).
inline constexpr double kWeldContactM = 0.01;

/// The tool pose that takes grip point `grip` of an object at `at` (backed off by
/// `kApproachM` along the approach axis when `approach`).
[[nodiscard]] Pose grip_tool_pose(const Pose& at, const core::GripPointSpec& grip, bool approach);
/// The torch pose over a welding spot at `spot` (world), pointing down.
[[nodiscard]] Pose torch_pose(const Eigen::Vector3d& spot, bool approach);
/// Where object `i`'s welding spots meet another's: the midpoint of the closest pair, if within
/// 1 cm.
[[nodiscard]] std::optional<Eigen::Vector3d> weld_point(const Projection& w, int a, int b);

}  // namespace mrs::planner
