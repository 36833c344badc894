#pragma once

#include <string>
#include <vector>

#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// A precondition of a step that some order of the plan's steps does not give it.
struct PlanFault {
  core::StepId step;         ///< the step whose precondition can fail
  std::string precondition;  ///< what it needs, in words
  /// The step that makes it true and that `step` does not wait for ("" when the precondition
  /// holds at the start, or when the fault is a threat).
  core::StepId producer;
  core::StepId threat;  ///< a step that undoes it and may come between (empty when none)
  /// An order of all the steps that the plan allows and in which the precondition fails (empty
  /// when the plan's own order already fails it, or for two steps that must be ordered).
  std::vector<core::StepId> witness;
  std::string message;  ///< all of it in one sentence
};

struct PlanValidation {
  std::vector<PlanFault> faults;
  long preconditions = 0;  ///< checked
  [[nodiscard]] bool ok() const noexcept { return faults.empty(); }
};

/// The standard check of a partial-order plan (docs/patterns.md, "Order"), against `start`, the
/// projection the plan was made on, with the same model of what each primitive needs and does
/// as the planner's: replaying the steps in their listed order gives, for each step, the state
/// of the cell it was planned against. Then for each precondition (a robot's previous step, an
/// object where the step expects it, a carried object's goal clear of every other object, the
/// steps that change an object one after another) every order the `after` lists allow must give
/// the step that state: its producer is ordered before it, and no step that undoes it can come
/// between. When every precondition passes, every execution order the plan allows is safe.
/// No runtime, no simulation: plain data in, plain data out.
[[nodiscard]] PlanValidation validate(const Plan& plan, const Projection& start);

/// Plays `order` (step ids, each once) from `start` and returns the first step whose
/// precondition differs from what it was planned against, with why; "" when none does. The
/// validator's independent check in the tests: it simulates one total order instead of
/// reasoning over the partial order.
[[nodiscard]] std::string replay_fault(const Plan& plan, const Projection& start,
                                       const std::vector<core::StepId>& order);

}  // namespace mrs::planner
