#pragma once

// What each primitive of a plan needs of the cell and what it changes (docs/patterns.md,
// "Order"): the one model the search orders steps by and the plan validator checks them against.

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner::causal {

/// Read off the projection as it stands just before the step.
struct Touch {
  int robot = -1;
  /// Objects that must stand where the projection has them: a grasp's object, a weld's parts,
  /// the object whose grip point or welding spot a move goes to.
  std::vector<int> needs_at;
  /// Objects whose state the step changes: where they are, who holds them, whether they exist.
  std::vector<int> changes;
  /// A move's carried object and where it ends: every other object must stand clear of it there.
  int carried = -1;
  Eigen::Isometry3d carried_to = Eigen::Isometry3d::Identity();
  /// The composite a weld makes (after `apply`); its first state is the weld's.
  int made = -1;
};

/// What `s` needs and changes, in `before` (the projection just before it). Objects `s` names
/// that `before` does not know are left out (the plan then fails elsewhere).
[[nodiscard]] Touch touch(const PlanStep& s, const Projection& before);

/// The step's effects on the projection: the planner's and `Solver::apply`'s. Returns the index
/// of the composite a weld makes, or -1.
int apply(const PlanStep& s, Projection& world);

/// One object's state between two steps, as far as order matters.
struct State {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  bool exists = false;
  std::vector<int> holders;
};
[[nodiscard]] State state_of(const Projection& w, int object);
/// Whether the two states stand at the same place (poses equal to 1e-9) and both exist.
[[nodiscard]] bool same_place(const State& a, const State& b);

/// What a step needed and changed, kept beside it while a plan is built.
struct Effect {
  Touch touch;
  struct Change {
    int object;
    State before, after;
  };
  std::vector<Change> changes;  // the composite a weld makes among them (before: none)
  [[nodiscard]] const Change* change_of(int object) const;
  [[nodiscard]] bool needs(int object) const;
};
using Effects = std::vector<std::shared_ptr<const Effect>>;

/// The causal rule (docs/patterns.md, "Order"): calls `wait(i)` for each earlier step `i` (an
/// index into `effects`) the new step `s` must wait for so that every order the plan allows
/// gives it what it needs. `t` is `touch(s, world)`, `world` the projection just before `s`.
void waits(const Effects& effects, const Projection& world, const PlanStep& s, const Touch& t,
           const std::function<void(std::size_t)>& wait);

/// The index of step `id` ("s<n>", numbered from 1 in order), or npos.
[[nodiscard]] std::size_t step_index(const core::StepId& id);

/// Whether step `i` comes before any step that waits for `after` (directly or not); `after_of`
/// gives the wait list of steps 0..n-1 (steps wait only for steps before them). `seen`: scratch.
[[nodiscard]] bool precedes(
    std::size_t i, const std::vector<core::StepId>& after, std::size_t n,
    const std::function<const std::vector<core::StepId>&(std::size_t)>& after_of,
    std::vector<char>& seen);

/// Steps made apart and put together (ids s1.. in order, each waiting only for earlier ones),
/// replayed on `start`: adds the waits the causal rule gives, as the search does for the steps it
/// emits, and returns the projection after them.
Projection order(std::vector<PlanStep>& steps, const Projection& start);

}  // namespace mrs::planner::causal
