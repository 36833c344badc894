#pragma once

/// The session's policy: who decides when a deduced task is planned, executed, repaired,
/// handed to the operator, or ended (docs/architecture.md section 2.2). Plain C++, no actors:
/// inputs are values (a task deduced, a description of the workcell, a plan, execution reports,
/// an operator's command), outputs are commands for whoever runs it (`SessionActor` in a live
/// cell, a test with fake planner and executor).
///
/// Tasks run side by side when they can. A task is planned once no task before it that names
/// one of its objects is still waiting, and no plan under way holds one of them; the robots
/// that execute other plans are described to the planner as unavailable. A plan that comes
/// back without a way while robots were taken, or one that needs a robot another plan took
/// meanwhile, waits for the next plan to end and is made again. So each object's tasks keep the
/// order they were deduced in, and a task waits only for robots or for the operator.
///
/// When no plan exists (`needs_user`), when a repair would repeat a failure, or when the
/// operator interrupts a plan, the task waits on an open `Request`; other tasks go on.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "mrs/core/events.hpp"
#include "mrs/core/workcell_model.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/execution.hpp"

namespace mrs::session {

enum class TaskState {
  kWaiting,           ///< to be planned (first time, again after a retry, or a repair)
  kPlanning,          ///< a plan is being made
  kAwaitingApproval,  ///< a plan waits for the operator's approval (a request is open)
  kExecuting,         ///< the robots execute its plan
  kAwaitingOperator,  ///< no plan, or a failure the session cannot repair (a request is open)
  kDone,              ///< executed: its goal holds
  kCancelled,         ///< the operator cancelled it (or rejected its plan)
  kFailed,            ///< it cannot be planned at all (no pattern for it, no such object)
  /// A drag that corrected another task's goal (its objects are that task's, which had not yet
  /// begun executing), or whose object another task welded into a composite before its turn:
  /// folded into that task (docs/operator-protocol.md, "Wireframes of a task's parts").
  kMerged,
};
[[nodiscard]] const char* to_string(TaskState s) noexcept;
[[nodiscard]] bool is_final(TaskState s) noexcept;

/// One plan of a task, as made (or, for a repair that finishes a plan whose goal was reached,
/// the rest of the plan that failed), and what became of it.
struct TaskRun {
  core::TaskDescription task;
  planner::Plan plan;
  std::optional<sim::ExecutionReport> execution;
  double planned_at_s = 0;  ///< simulated time of the description it was planned against
  int attempt = 1;          ///< 2, 3, ...: planned again after a failure or an answer
  std::string repairs;      ///< the failure this attempt repairs ("" for the first)
  /// "" (the planner's plan), "remainder" (the steps of the failed plan that were left, once
  /// its goal held), "approved N" (the operator approved the N-th ranked plan), "proposed"
  /// (offered for approval), or "dry run N" (RunOptions::execute_rank).
  std::string origin;
  double ready_wall_s = 0;  ///< wall time since the session began when the plan was ready
};

/// A ranked plan offered for approval.
struct Proposal {
  int rank = 1;  ///< 1: the planner's best
  double makespan_s = 0;
  std::vector<std::string> robots;
  std::size_t steps = 0;
  /// How it differs from rank 1: "grasp metal_part_1: robot_2 -> robot_1", ...
  std::vector<std::string> differences;
};

/// An open question to the operator. The task waits until it is answered or the session ends.
struct Request {
  enum class Kind {
    kNeedsUser,    ///< the planner found no way: a constraint no rule repairs
    kExecution,    ///< a step failed and repairing would repeat the failure, or attempts ran out
    kInterrupted,  ///< the operator interrupted the plan
    kApproval,     ///< a plan waits for approval
  };
  std::uint64_t id = 0;
  std::uint64_t task = 0;
  Kind kind = Kind::kNeedsUser;
  std::string action;
  std::string pattern;
  std::string constraint;  ///< needs_user: the constraint that failed
  std::string variable;
  std::vector<std::string> objects;  ///< the task's objects and what the constraint names
  std::string message;
  std::vector<std::string> chain;  ///< needs_user: the repairs that led there
  bool bypassable = false;
  std::vector<std::string> accepts;  ///< the commands it accepts, by protocol name
  std::vector<Proposal> proposals;   ///< approval: best first
  double opened_at_s = 0;
  bool open = true;
  double closed_at_s = 0;
  std::string closed_by;  ///< "retry by operator_1", "the session ended", ...
};
[[nodiscard]] const char* to_string(Request::Kind k) noexcept;

/// Task nets and patterns read again, waiting to take effect between plans.
struct Reload {
  std::uint64_t id = 0;
  std::string requested_by;
  double requested_at_s = 0;
  bool applied = false;
  double applied_at_s = 0;
  std::uint64_t from_task = 0;  ///< the first task planned with it (0: none yet)
};

// ---- commands (outputs)

/// Take a planning pause, describe the workcell and plan `task` (see `Policy::described`).
struct PlanCmd {
  core::TaskDescription task;
  std::set<std::string> bypass;
  std::string bypassed_by;
  /// Robots whose arms touched while executing this task: their motions are planned apart.
  std::set<std::pair<std::string, std::string>> keep_apart;
};
/// Execute `plan` as plan `id`. `ends_planning`: it gives the planning pause of its PlanCmd
/// back. The simulation always pauses time for the report.
struct ExecuteCmd {
  std::uint64_t id = 0;
  planner::Plan plan;
  bool ends_planning = false;
};
/// The planning pause of a PlanCmd whose plan is not executed (now) is given back.
struct EndPlanningCmd {};
/// Tell deduction a composite exists.
struct AnnounceCmd {
  core::ObjectCreated created;
};
struct SetAvailableCmd {
  std::string robot;
  bool available = true;
  bool driver = false;  ///< the robot's driver went or came back (sim::SetAvailable::driver)
};
struct InterruptCmd {
  std::uint64_t plan = 0;
};
/// Put the reload in force now (no plan is being made).
struct ApplyReloadCmd {
  std::uint64_t reload = 0;
};

// ---- notices for the operators (docs/operator-protocol.md)

struct TaskNotice {
  std::uint64_t task = 0;
  std::string action;
  std::vector<std::string> objects;
  TaskState state = TaskState::kWaiting;
  std::string detail;
};
/// A plan is ready (`Policy::runs()[run]`), to execute or to approve.
struct PlanNotice {
  std::uint64_t task = 0;
  std::size_t run = 0;
};
/// A plan's execution ended (`Policy::runs()[run].execution`).
struct ExecutionNotice {
  std::uint64_t task = 0;
  std::size_t run = 0;
};
/// Request `id` opened (`Policy::request(id)`).
struct RequestOpened {
  std::uint64_t id = 0;
};
struct RequestClosed {
  std::uint64_t id = 0;
  std::uint64_t task = 0;
  std::string how;
};
/// The answer to one operator command.
struct CommandReply {
  std::string ref;  ///< the command's `ref`
  std::string command;
  bool ok = true;
  std::string error;
  std::string detail;
};

using Command = std::variant<PlanCmd, ExecuteCmd, EndPlanningCmd, AnnounceCmd, SetAvailableCmd,
                             InterruptCmd, ApplyReloadCmd, TaskNotice, PlanNotice, ExecutionNotice,
                             RequestOpened, RequestClosed, CommandReply>;
using Commands = std::vector<Command>;

class Policy {
 public:
  struct Options {
    int max_attempts = 3;          ///< plans per task before a failure goes to the operator
    bool approval = false;         ///< every plan waits for approval (per operator: set_approval)
    std::set<std::string> robots;  ///< the cell's robots, to check commands that name one
    /// Task seq -> rank: the task's first plan executes its rank-N plan instead of the best
    /// (origin "dry run N"; a rank it does not offer: the best). Seq 0: every task. The dry run
    /// of alternatives.
    std::map<std::uint64_t, int> execute_rank;
  };
  explicit Policy(Options options);

  /// Per operator: plans of the tasks this operator's events deduced wait for approval.
  void set_approval(const std::string& operator_id, bool on);
  /// Whether this operator's plans wait for approval now.
  [[nodiscard]] bool approval_for(const std::string& operator_id) const;

  Commands task_deduced(core::TaskDescription t, double now_s);
  /// The workcell described for task `seq`'s PlanCmd: robots other plans execute are marked
  /// unavailable in `model`. False if the task no longer needs it (send no PlanTask then, and
  /// feed a failed plan to `plan_ready` instead, so the pause is given back).
  bool described(std::uint64_t seq, core::WorkcellModel& model, double now_s);
  /// The plan for a PlanCmd (each PlanCmd gets exactly one, possibly a failed plan).
  Commands plan_ready(core::TaskDescription task, planner::Plan plan, double now_s, double wall_s);
  /// Reports of plans that ended at one instant, in plan-id order.
  Commands reports(std::vector<sim::ExecutionReport> batch, double now_s);
  Commands command(const core::OperatorCommand& c, double now_s);
  /// A robot's driver went (`alive` false: the robot is unavailable) or came back (available
  /// again); tasks that wait for robots may find a way now.
  Commands driver_changed(const std::string& robot, bool alive, double now_s);
  /// A reload was read and checked (by whoever reads files): it takes effect between plans.
  Commands reload_checked(std::string requested_by, std::string ref, double now_s);
  [[nodiscard]] const std::vector<TaskRun>& runs() const noexcept { return runs_; }
  [[nodiscard]] const std::vector<Request>& requests() const noexcept { return requests_; }
  /// Request `id` (ids are 1, 2, 3, ...); nullptr if there is none.
  [[nodiscard]] const Request* request(std::uint64_t id) const noexcept {
    return id >= 1 && id <= requests_.size() ? &requests_[id - 1] : nullptr;
  }
  [[nodiscard]] const std::vector<Reload>& reloads() const noexcept { return reloads_; }
  [[nodiscard]] const std::vector<core::TaskDescription>& deduced() const noexcept {
    return deduced_;
  }
  /// The state of each deduced task, by seq.
  [[nodiscard]] std::map<std::uint64_t, TaskState> states() const;
  /// The task executing plan `id` (0: none).
  [[nodiscard]] std::uint64_t task_of_plan(std::uint64_t id) const {
    auto it = executing_.find(id);
    return it == executing_.end() ? 0 : it->second;
  }
  /// No task waiting, being planned or executing (requests may be open).
  [[nodiscard]] bool idle() const noexcept;
  [[nodiscard]] std::size_t open_requests() const noexcept;

 private:
  struct Task {
    core::TaskDescription desc;
    TaskState state = TaskState::kWaiting;
    std::uint64_t order = 0;
    int attempts = 0;  // plans made or executed so far
    /// Executions that failed since the operator last answered (an interrupt, or a plan that
    /// needs the operator, is none): `max_attempts` counts these.
    int failures = 0;
    std::string repairs;  // what the next attempt repairs
    std::set<std::string> bypass;
    std::string bypassed_by;
    std::set<std::pair<std::string, std::string>> keep_apart;  // arms that touched executing it
    bool goal_held = false;                  // an execution reached the task's goal
    std::optional<planner::Plan> remainder;  // the goal holds: what is left of the failed plan
    std::string last_failure;                // failure key of the last execution
    std::string after_interrupt = "ask";     // ask, replan, cancel
    std::uint64_t request = 0;               // open request
    std::optional<planner::Plan> proposal;   // awaiting approval
    std::size_t run_index = 0;               // into runs_, of the plan executing
    std::uint64_t plan_id = 0;               // executing
    std::set<std::string> robots, objects;   // taken while executing
    // planning bookkeeping
    std::uint64_t generation = 0;
    std::uint64_t deferred_at = kNever;
    std::vector<std::string> robots_taken;
    /// Its goal changed while its plan was being made: the plan is made again when it comes.
    bool goal_changed = false;
    /// An object of it that is now part of a composite (seen when it was described), and which.
    std::string absorbed, absorbed_into;
    double described_at_s = 0;
    bool approved = false;  // the plan in hand was approved (replanned after a clash)
  };
  static constexpr std::uint64_t kNever = ~std::uint64_t{0};
  using Counts = std::map<std::string, int>;

  void pump(Commands& out);
  void start_planning(Task& t, Commands& out);
  void requeue(Task& t);
  void apply(Task& t, planner::Plan plan, double now_s, double wall_s, Commands& out);
  // The steps of `apply`.
  /// A plan that comes too late (its goal changed meanwhile, its robots were taken): the task
  /// is planned again. True if so.
  bool set_aside(Task& t, const planner::Plan& plan, Commands& out);
  /// The dry run of an alternative (`Options::execute_rank`): it executes instead of the best.
  void choose_dry_run(const Task& t, TaskRun& run) const;
  /// A plan that waits for its operator's approval: a request with the ranked plans.
  void propose(Task& t, TaskRun run, double now_s, Commands& out);
  /// No plan: a request to the operator, a task merged into a weld, or a failure.
  void not_planned(Task& t, TaskRun run, double now_s, Commands& out);
  void execute(Task& t, TaskRun run, bool ends_planning, Commands& out);
  void handle(sim::ExecutionReport e, double now_s, Commands& out);
  /// An execution the operator interrupted: then asked, planned again or cancelled.
  void interrupted(Task& t, bool goal, double now_s, Commands& out);
  /// A failed execution: planned again, or (failed the same way again, or too often) a
  /// request to the operator.
  void failed(Task& t, const sim::ExecutionReport& e, bool goal, double now_s, Commands& out);
  void open_request(Task& t, Request r, double now_s, Commands& out);
  void close_request(Task& t, const std::string& how, double now_s, Commands& out);
  void finish(Task& t, TaskState s, std::string detail, Commands& out);
  /// The task whose goal a newly deduced `t` corrects: one not yet executing whose objects
  /// include all of `t`'s (docs/operator-protocol.md); nullptr if none.
  Task* corrected_by(const Task& t);
  void notify(const Task& t, std::string detail, Commands& out) const;
  void retry(Task& t, std::string why, Commands& out);
  /// One operator command being handled: the request it answers and that request's task (or
  /// none), the reply so far, and what it leads to. `fail` refuses it: nothing it did stays.
  struct Answer {
    const core::OperatorCommand& c;
    double now_s;
    std::string who;  ///< the operator, for the record
    std::string how;  ///< "retry by op", how a request it answers is closed
    Request* req = nullptr;
    Task* task = nullptr;
    CommandReply reply;
    Commands out;
    void fail(std::string why);
    [[nodiscard]] bool failed() const noexcept { return !reply.ok; }
    /// False, and refused, if no request is answered.
    bool needs_request(const char* what);
  };
  /// Finds and checks the request `a.c` answers, if any; false if refused.
  bool find_request(Answer& a);
  // One handler per command (core::command): a command without one does not compile.
  void on(Answer& a, const core::command::Retry& c);
  void on(Answer& a, const core::command::RobotAvailable& c);
  void on(Answer& a, const core::command::Bypass& c);
  void on(Answer& a, const core::command::Cancel& c);
  void on(Answer& a, const core::command::Approve& c);
  void on(Answer& a, const core::command::Reject& c);
  void on(Answer& a, const core::command::Interrupt& c);
  void on(Answer& a, const core::command::Reload& c);
  void on(Answer& a, const core::command::Approval& c);
  bool wants_approval(const Task& t) const;
  bool clashes(const planner::Plan& p, const Task& t) const;
  void claim_objects(const Task& t, int delta);

  Options options_;
  std::map<std::string, bool> approval_by_operator_;
  std::map<std::uint64_t, Task> tasks_;  // by seq
  std::deque<std::uint64_t> waiting_;    // seqs, by order
  std::map<std::uint64_t, std::pair<core::TaskDescription, planner::Plan>>
      ready_;  // plans arrived before an earlier task's, by seq
  std::map<std::uint64_t, std::uint64_t> executing_;  // plan id -> task seq
  Counts robots_, objects_;  // taken by plans being made, awaiting approval or executing
  std::vector<TaskRun> runs_;
  std::vector<Request> requests_;
  std::vector<Reload> reloads_;
  std::vector<core::TaskDescription> deduced_;
  std::uint64_t next_order_ = 0, next_plan_ = 1, generation_ = 0;
};

}  // namespace mrs::session
