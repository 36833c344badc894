#pragma once

/// Plans as partial orders of robot steps, and the schedule that releases them.
///
/// The schedule is plain C++: it says which steps may start (those whose predecessors are
/// done), takes each step's outcome, and writes a plan's report when its last step has ended.
/// The simulation's actor owns one (execution.hpp) and performs the steps it releases, at the
/// simulated time they are released: independent steps of different robots run side by side.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/plan.hpp"

namespace mrs::sim {

using core::Primitive;
using core::StepKind;

/// A composite object the simulation made (a weld): its id and the parts it joined.
struct Composite {
  std::string id;
  std::vector<std::string> parts;
};

/// How a step ended, in simulated time.
struct StepOutcome {
  bool ok = true;
  std::string reason;  ///< why it failed
  double start_s = 0;
  double end_s = 0;
  std::optional<Composite> made;  ///< a weld that was made
  /// A move stopped by a collision with another robot's arm: that robot (the repair keeps the
  /// two arms' motions apart in time).
  std::string touched_robot;
};

using core::PlanStep;

/// A step of plan `plan` ended.
struct StepDone {
  std::string step_id;
  std::string robot;
  StepOutcome outcome;
  std::uint64_t plan = 0;  ///< the executing plan the step belongs to
};

struct ExecutionReport {
  std::uint64_t plan = 0;  ///< the ExecutePlan's id
  struct Step {
    std::string id;
    std::string robot;
    std::string primitive;
    StepOutcome outcome;
  };
  std::vector<Step> steps;  ///< in completion order
  double makespan_s = 0;
  double sequential_s = 0;  ///< sum of step durations
  bool ok = true;
  std::string failure;       ///< the first failed step and why
  bool interrupted = false;  ///< stopped by `Interrupt` (then not ok)
  /// The composites the plan's welds made, as the simulation reported them.
  std::vector<Composite> composites;
  /// The ids of the steps that were not started (a failure or an interrupt stopped the plan).
  std::vector<std::string> not_started;
};

/// Execute a plan (to the simulation, execution.hpp).
struct ExecutePlan {
  std::vector<PlanStep> steps;
  /// Names the plan in its report. Plans run side by side; their robots must differ (the
  /// sender's business: two plans' steps for one robot would interleave).
  std::uint64_t id = 0;
  /// The plan was made under the planning pause its sender took with `Describe`: the pause is
  /// given back as the plan's first steps start (or as it is refused).
  bool ends_planning = false;
  /// The sender acts on the report before time goes on: the report takes a
  /// `Pause::kReportUnread` (time_gate.hpp), which the sender gives back once it has read it.
  bool report_pause = false;
};

/// Stop plan `plan`: the steps under way finish, nothing new starts; the report (marked
/// `interrupted`) comes when the last running step has ended. Robots keep what they hold.
struct Interrupt {
  std::uint64_t plan = 0;
};

/// The plans under way and the state of each of their steps. Deterministic: steps are released
/// in the order of the plan's step list.
class Schedule {
 public:
  /// A step to start now.
  struct Start {
    std::uint64_t plan = 0;
    const PlanStep* step = nullptr;  ///< valid until the plan's report is written
  };

  /// Adds plan `id`. Returns its report at once when it ends before it starts: refused (an id
  /// under way, a step waiting for an unknown step, for itself or in a cycle, a duplicate step
  /// id, a robot `known_robot` does not know; every step is then not started), or empty.
  [[nodiscard]] std::optional<ExecutionReport> add(
      std::uint64_t id, std::vector<PlanStep> steps,
      const std::function<bool(const core::RobotId&)>& known_robot);
  /// The steps of plan `plan` whose predecessors are all done and that have not started; they
  /// are running from now on. None for an interrupted plan. (After a failure the steps that do
  /// not depend on the failed one go on.)
  [[nodiscard]] std::vector<Start> take_ready(std::uint64_t plan);
  /// A step ended. Returns the plan's report when nothing of it runs or can start any more (its
  /// last step, or the last step not stopped by a failure or an interrupt). An outcome for no
  /// running step is ignored.
  [[nodiscard]] std::optional<ExecutionReport> ended(const StepDone& d);
  /// Stops plan `plan` (see `Interrupt`); its report if none of its steps is running.
  [[nodiscard]] std::optional<ExecutionReport> interrupt(std::uint64_t plan);
  /// Plans under way.
  [[nodiscard]] std::size_t size() const noexcept { return runs_.size(); }

 private:
  enum class State { kWaiting, kRunning, kDone, kFailed };
  struct Run {
    std::vector<PlanStep> steps;
    std::map<core::StepId, State> state;
    ExecutionReport report;
    bool interrupted = false;  // nothing new starts
  };
  /// The report, if none of the run's steps is running and none can start.
  std::optional<ExecutionReport> finish_if_done(std::uint64_t id);

  std::map<std::uint64_t, Run> runs_;
};

}  // namespace mrs::sim
