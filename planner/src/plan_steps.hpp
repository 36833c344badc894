#pragma once

// Turning an answer of the constraint net into steps (docs/patterns.md, "Steps"): a frame whose
// constraints all hold emits its pattern's step templates, instantiated with its values, ordered
// after what they wait for, timed, and applied to the projection. Both search strategies emit
// through here. Private to the planner.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "causal.hpp"
#include "mrs/core/kinematics.hpp"
#include "mrs/planner/pattern.hpp"
#include "mrs/planner/projection.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// What a search has built so far: the projection with the effects of the steps planned, the
/// steps, and the last step of each robot and object (what a new step waits for).
/// A search branches by copying it: the steps are shared, and the maps are flat (a handful of
/// short ids).
struct Trace {
  /// A robot's or an object's id -> its last step, in the order they first acted.
  template <typename Id>
  class Last {
   public:
    [[nodiscard]] const core::StepId* find(const Id& id) const {
      for (const auto& [k, v] : entries_) {
        if (k == id) return &v;
      }
      return nullptr;
    }
    void set(const Id& id, const core::StepId& step) {
      for (auto& [k, v] : entries_) {
        if (k == id) {
          v = step;
          return;
        }
      }
      entries_.emplace_back(id, step);
    }

   private:
    std::vector<std::pair<Id, core::StepId>> entries_;
  };
  Projection world;
  std::vector<std::shared_ptr<const PlanStep>> steps;
  std::vector<std::shared_ptr<const causal::Effect>> effects;
  Last<core::RobotId> last_of_robot;
  Last<core::ObjectId> last_of_object;

  [[nodiscard]] const PlanStep& step(std::size_t i) const { return *steps[i]; }
  [[nodiscard]] std::vector<PlanStep> copy_steps() const {
    std::vector<PlanStep> out;
    out.reserve(steps.size());
    for (const auto& x : steps) out.push_back(*x);
    return out;
  }
};

/// The steps a repair (a child pattern invoked for constraint `cause`) emitted.
struct ChildRange {
  std::string cause;
  std::size_t begin, end;
};

/// Instantiates the step templates of `p` with `values` (all expressions against the world
/// before any step), then applies them to the projection of `tr` in order; the ids of the steps
/// are appended to `emitted`. Why not, when a template cannot be made or a move not reached.
[[nodiscard]] std::optional<std::string> emit_steps(const Pattern& p, int level,
                                                    const std::vector<Value>& values,
                                                    const std::vector<ChildRange>& ranges,
                                                    const core::Kinematics& kin,
                                                    const TaskView& task, bool explain, Trace& tr,
                                                    std::vector<core::StepId>& emitted);

/// What makes two plans the same plan: each step's robot, kind, object and target (to the mm),
/// appended to `out`.
void sign(std::string& out, const PlanStep& s);
[[nodiscard]] std::string signature(const std::vector<PlanStep>& steps);

/// Sequential and critical-path times of the estimated schedule.
void finish_times(Plan& p);

}  // namespace mrs::planner
