#pragma once

// The first-answer strategy over the constraint-net engine: the thesis's search (thesis 4.3 and
// chapter 5, docs/architecture.md section 2.3). Each variable takes its first candidate, the
// constraints are checked in order, and a constraint that does not hold gets its rule: reassign
// (the next candidate, checked again from the top), invoke (the sub-pattern planned on the
// projection, its effects kept, the constraint checked again) or ask_user (stop). Private to the
// planner.

#include "engine.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// The first answer for one invocation.
struct FirstAnswer {
  /// Planned (its tree and steps) or needing the operator (the request, with the chain of
  /// constraints); with its explanation, the invocations and the estimated times.
  Plan plan;
  /// The choices of every frame that finished, by frame key (what rebuilds this plan).
  Pins chosen;
};

/// The thesis's search for `call`, whose pattern is `root`, on `world` (which is not changed);
/// only the values `pins` fixes where it fixes one. `explain` false writes no details into the
/// explanation. Always terminates: a rule cycle, the depth limit or the invocation budget ends in
/// a request with the chain of constraints.
[[nodiscard]] FirstAnswer first_answer(const engine::Net& net, const Pattern& root,
                                       const Invocation& call, const Projection& world,
                                       const Pins& pins, bool explain);

}  // namespace mrs::planner
