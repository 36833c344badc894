#pragma once

// The planner's constraint-net engine (thesis 2.3 and chapter 5; docs/patterns.md): the rules of
// an action pattern's constraint net, kept once for the two strategies that search it, the first
// answer (first_answer.hpp, the thesis's search) and branch and bound (branch_and_bound.hpp).
// What a variable's candidates are, what a constraint is checked on, when a constraint that does
// not hold is bypassed, what a repair invokes its pattern with and when it may not (a rule cycle,
// the depth limit), which robots a pattern reserves, and how a frame is keyed and recorded.
// Private to the planner.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mrs/core/kinematics.hpp"
#include "mrs/core/result.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/pattern.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner::engine {

/// A pattern's inputs: each input's value, or the set of values it chooses from.
using Inputs = std::vector<std::pair<std::string, std::vector<Value>>>;

/// The rules of the constraint nets of one search: its patterns, kinematics, task and options.
/// Holds references only; it lives as long as the search.
class Net {
 public:
  Net(const PatternSet& patterns, const core::Kinematics& kin, const TaskView& task,
      const SolverOptions& options)
      : patterns_(patterns), kin_(kin), task_(task), options_(options) {}

  [[nodiscard]] const PatternSet& patterns() const noexcept { return patterns_; }
  [[nodiscard]] const core::Kinematics& kinematics() const noexcept { return kin_; }
  [[nodiscard]] const TaskView& task() const noexcept { return task_; }
  [[nodiscard]] const SolverOptions& options() const noexcept { return options_; }
  [[nodiscard]] EvalContext context(const Projection& world, bool explain) const {
    return EvalContext{world, kin_, task_, explain};
  }

  /// The candidates of variable `i` of `p`: its input (or the input's default), or its
  /// expression on `values` in `ctx`; of those, only the value `pins` fixes for it in frame
  /// `key`, if any. Never empty: no candidate is a failure that says why.
  [[nodiscard]] core::Result<std::vector<Value>> candidates(
      const Pattern& p, std::size_t i, const Inputs& inputs, const std::vector<Value>& values,
      const EvalContext& ctx, const Pins* pins, const std::string& key) const;

  /// The arguments constraint `c` is checked on, written into `out` (cleared first); why not,
  /// when one cannot be evaluated or is a set.
  [[nodiscard]] static std::optional<std::string> arguments(const ConstraintUse& c,
                                                            const std::vector<Value>& values,
                                                            const EvalContext& ctx, Args& out);

  /// Whether `c`, which does not hold, counts as holding: it is bypassable and the operator
  /// bypassed it (in the options or in the task).
  [[nodiscard]] bool bypassed(const ConstraintUse& c) const {
    return c.bypassable && (options_.bypass.count(c.name) || task_.bypass.count(c.name));
  }

  /// The inputs `c`'s repair invokes its pattern with (its rule's bindings on `values`).
  [[nodiscard]] static core::Result<Inputs> bindings(const ConstraintUse& c,
                                                     const std::vector<Value>& values,
                                                     const EvalContext& ctx);

  /// Why `c`'s repair, from a frame at `level`, may not invoke the invocation `signature`
  /// (`invocation_hash`): a rule cycle (the same invocation is still being planned: `active`)
  /// or the depth limit. Nothing when it may.
  [[nodiscard]] std::optional<std::string> refusal(const ConstraintUse& c, std::size_t signature,
                                                   const std::vector<std::size_t>& active,
                                                   int level) const;

  /// The pattern `c`'s repair invokes (the library resolved it at load time).
  [[nodiscard]] const Pattern& target(const ConstraintUse& c) const {
    return *patterns_.find(c.rule.pattern);
  }

 private:
  const PatternSet& patterns_;
  const core::Kinematics& kin_;
  const TaskView& task_;
  const SolverOptions& options_;
};

/// The value of an expression that must give one: a variable's value, a literal, or a call
/// that returns one value.
[[nodiscard]] core::Result<Value> single(const Expr& e, const std::vector<Value>& values,
                                         const EvalContext& ctx);

/// A pattern with its inputs, to tell a rule cycle (the same invocation while it is still being
/// planned): ids as they are, poses and numbers to the micrometre; hashed.
[[nodiscard]] std::size_t invocation_hash(const std::string& pattern, const Inputs& inputs);

/// The key of the frame `c`'s repair invokes from frame `key`: "weld_objects",
/// "weld_objects/IsObj_1_InPosition>move_object", ... (the keys of `Pins`).
[[nodiscard]] inline std::string child_key(const std::string& key, const ConstraintUse& c) {
  return key + "/" + c.name + ">" + c.rule.pattern;
}

/// Whether a variable is a choice (an input or candidates; not a `value`): a plan's choices are
/// its pins.
[[nodiscard]] inline bool is_choice(const VariableDecl& v) {
  return v.source != VariableDecl::Source::kValue;
}

/// The robot a pattern reserves while its repairs are planned, for a value of one of its
/// `reserve` variables: its index, or -1 (not a robot, or reserved already).
[[nodiscard]] int reservable(const Value& v, const Projection& world);

/// A frame that finished, as a node of the plan tree (without its children).
[[nodiscard]] PlanNode node_of(const Pattern& p, int level, int order, std::string cause,
                               const std::vector<Value>& values, std::vector<core::StepId> steps);

}  // namespace mrs::planner::engine
