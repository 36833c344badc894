#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mrs/core/kinematics.hpp"
#include "mrs/core/plan.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/pattern.hpp"
#include "mrs/planner/projection.hpp"

namespace mrs::planner {

/// One step of a plan: the step as it is executed (core::PlanStep: its id, robot, primitive
/// and the steps it waits for; the simulation executes it unchanged) and what the search knows
/// about it besides. Step ids are s1, s2, ... in the order the search emitted them. For a
/// move_to, `primitive.object` is what the robot carries, if anything. `start_s`/`end_s` are
/// the planner's estimate (joint-space travel within velocity limits).
struct PlanStep : core::PlanStep {
  std::string grip_point;  ///< grasp: where
  /// move_to: the objects the target was computed from (a grip point's object, the two parts of
  /// a welding spot); they must stand where the plan has them when the move starts.
  std::vector<std::string> target_of;
  std::string pattern;  ///< the pattern that emitted it
  int level = 1;
  double start_s = 0;
  double end_s = 0;
};

/// The steps of a plan as the simulation executes them: each step itself, without what the
/// search knows about it.
[[nodiscard]] inline std::vector<core::PlanStep> executable(const std::vector<PlanStep>& steps) {
  return {steps.begin(), steps.end()};
}

/// The plan tree (thesis figure 5-6): which pattern ran at which level, in which order, with
/// which bindings, and the constraint of the parent whose repair invoked it.
struct PlanNode {
  std::string pattern;
  int level = 1;
  int order = 1;      ///< order of invocation over the whole search, from 1
  std::string cause;  ///< the parent's constraint; "" for the root
  std::vector<std::pair<std::string, std::string>> bindings;  ///< ?variable -> value
  std::vector<PlanNode> children;
  std::vector<core::StepId> steps;  ///< the steps this pattern emitted itself
};

/// One constraint check, in the order the search made them.
struct ExplanationEntry {
  std::string pattern;
  int level = 1;
  std::string constraint;  ///< with its arguments, e.g. IsAgentAvailable(robot_3)
  bool holds = false;
  std::string detail;
  std::string rule;      ///< "" when it held; "reassign ?agent", "invoke move_object", "ask_user"
  std::string solution;  ///< what the rule did
};

/// What the operator must decide when no rule can repair a constraint.
struct UserRequest {
  std::string pattern;
  int level = 1;
  std::string constraint;
  std::string variable;  ///< the variable that ran out of candidates, if that was it
  std::vector<std::string> objects;
  std::string message;
  bool bypassable = false;
  /// The constraints whose repairs led here, top first: "weld_objects.IsObj_1_InPosition", ...
  std::vector<std::string> chain;
};

/// How far the search for a plan got (docs/patterns.md, "Backtracking and the best plans").
struct SearchReport {
  long nodes = 0;         ///< constraint checks and choices of the branch-and-bound search
  long plans = 0;         ///< complete plans it found (the same plan found twice counts twice)
  bool exhausted = true;  ///< it went through the whole space (false: the budget ended it)
  /// Checks that failed on an answer that is not a proof (a pose the numerical inverse
  /// kinematics found no configuration for): with any, "no plan" is not a proof either.
  long unproven = 0;
  /// No plan, and that is a proof: the whole space searched, every rejection proven.
  [[nodiscard]] bool proof() const noexcept { return exhausted && unproven == 0; }
  std::string stopped_by;    ///< when not exhausted: "the node budget (N)" or "the time cap (S s)"
  bool first_answer = true;  ///< the plan is the first answer of the thesis's search
  /// When no plan exists: the constraint that failed furthest into a plan, and how many branches
  /// ended at each constraint ("move_object.AgentGoalPos_Clear" -> 12).
  std::string decided;
  std::map<std::string, long> dead_ends;
  long arm_checks = 0;  ///< pairs of arm motions checked for collisions (docs/patterns.md)
  /// Plans the validator refused (a planner bug: they are dropped, never offered or executed),
  /// and the first one's fault.
  long invalid = 0;
  std::string invalid_fault;
};

struct Plan {
  enum class Status { kPlanned, kNeedsUser, kFailed };
  Status status = Status::kFailed;
  std::uint64_t task_seq = 0;
  std::string action;
  std::string pattern;
  PlanNode tree;
  std::vector<ExplanationEntry> explanation;
  std::vector<PlanStep> steps;
  std::optional<UserRequest> user_request;
  std::string failure;      ///< kFailed: why (e.g. no pattern for the task)
  double makespan_s = 0;    ///< estimated
  double sequential_s = 0;  ///< estimated: sum of step durations
  /// Other valid plans, cheapest first (each without alternatives or explanation of its own).
  std::vector<Plan> alternatives;
  /// How many patterns the thesis's search invoked (the root included).
  int invocations = 0;
  SearchReport search;
  /// The plan validator passed it (planner/validate.hpp): every order its steps allow is safe.
  bool validated = false;
};

[[nodiscard]] const char* to_string(Plan::Status s) noexcept;

/// Choices fixed in advance: frame key -> variable -> value (as `Value::to_string` writes it).
/// A frame's key is its pattern's path from the root: "weld_objects",
/// "weld_objects/IsObj_1_InPosition>move_object", ...
using Pins = std::map<std::string, std::map<std::string, std::string>>;

struct SolverOptions {
  int max_depth = 6;           ///< deepest level a repair may invoke
  int max_invocations = 1000;  ///< patterns the thesis's search may invoke before giving up
  int alternatives = 3;        ///< how many other plans to keep
  /// Search nodes (constraint checks and choices) the branch-and-bound search may visit per
  /// plan; the best plan found by then is returned. Deterministic.
  long max_nodes = 20000;
  /// A wall-clock cap on that search, seconds (0: none). For live sessions; not deterministic.
  double max_seconds = 0;
  /// Search beyond the thesis's first answer (backtracking, the best plans). Off: the first
  /// answer only, as the thesis's solver gives it.
  bool backtrack = true;
  /// Check the arms' links along the plan's motions against each other (docs/patterns.md, "Arms
  /// that do not collide"); off, only the tools are kept apart, by the patterns' constraints.
  bool check_arms = true;
  /// Called every `progress_every` nodes of a long search (the planner actors log it).
  std::function<void(const TaskView&, const SearchReport&)> progress;
  long progress_every = 10000;
  Pins pins;                     ///< choices fixed in advance (tests, and a plan to rebuild)
  std::set<std::string> bypass;  ///< constraints the operator chose to bypass (if bypassable)
};

/// A pattern and its inputs, as the dispatcher chose them for a task.
struct Invocation {
  std::string pattern;
  /// Each input's value, or the set of values it chooses from (e.g. `free_places(...)`).
  std::vector<std::pair<std::string, std::vector<Value>>> inputs;
};

/// The ActionDispatcher's logic: the first dispatch rule matching the task's action, its first
/// object's kind, and the location kind its goal (the wireframe) lies in.
[[nodiscard]] core::Result<Invocation> dispatch(const PatternSet& patterns, const TaskView& task,
                                                const Projection& world,
                                                const core::Kinematics& kin);

/// The ConstraintSolver and the pattern planners' search (thesis 4.3, docs/architecture.md
/// section 2.3): assign each variable its first candidate, check the unary constraints in order,
/// then the binary groups; a constraint that does not hold gets its rule (reassign: next candidate
/// and check again from the top; invoke: plan the sub-pattern on the projection, keep its effects,
/// check again; ask_user: stop). A sub-plan's steps come before the steps that need them.
/// Always terminates: a rule cycle, the depth limit or the invocation budget ends in
/// `needs_user` with the chain of constraints.
/// Orders the motions of each pair of robots in `keep_apart` (robot ids, in name order) so that
/// no two of theirs overlap in time: the repair of a plan whose arms touched in execution, for
/// steps no search made again (the rest of a plan whose goal held). The cheapest set of
/// orderings is kept; each is an `ArmsClear` entry of the explanation, and the estimated times
/// are made again. Returns why not when no order keeps them apart (the plan is then unchanged).
[[nodiscard]] std::optional<std::string> keep_motions_apart(
    Plan& plan, const std::set<std::pair<std::string, std::string>>& keep_apart);

class Solver {
 public:
  /// The constraint library is the one `patterns` were loaded with (their uses are resolved).
  Solver(const PatternSet& patterns, const core::Kinematics& kinematics,
         SolverOptions options = {});

  /// Plans `call` for `task` against `world` (which is not changed): the best plan by
  /// estimated makespan, with up to `alternatives` others. A robot that holds an object the
  /// task does not need puts it down first (dispatch's `Put_Down` rule, if the patterns have
  /// one; docs/patterns.md): its steps come before the task's in every plan offered.
  [[nodiscard]] Plan plan(const Invocation& call, const TaskView& task,
                          const Projection& world) const;
  /// Dispatches and plans.
  [[nodiscard]] Plan plan(const TaskView& task, const Projection& world) const;
  /// The projection after executing `plan` (for the next task's planning).
  [[nodiscard]] Projection apply(const Plan& plan, const Projection& world) const;

  [[nodiscard]] const SolverOptions& options() const noexcept { return options_; }

 private:
  /// The search for `call` itself (no put-downs).
  [[nodiscard]] Plan plan_call(const Invocation& call, const TaskView& task,
                               const Projection& world) const;

  const PatternSet& patterns_;
  const core::Kinematics& kinematics_;
  SolverOptions options_;
};

}  // namespace mrs::planner
