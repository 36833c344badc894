#pragma once

/// The Task Planning Component as actors (thesis chapter 4, docs/architecture.md sections 2.3 and
/// 4):
///
///   task --PlanTask--> ActionController --Dispatch--> ActionDispatcher --PlanPattern--> planner
///                            ^                                                   (one per pattern)
///                            '-------------------- Planned ---------------------------'
///
/// Each actor is a thin adapter: the controller's validity checks and usage log, the
/// dispatcher's `dispatch()`, a pattern planner's `Solver::plan` (which holds the rule table and
/// plans the sub-patterns a repair invokes on the same projection, synchronously, so the
/// search stays one deterministic computation).

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/sink.hpp"
#include "mrs/core/events.hpp"
#include "mrs/core/kinematics.hpp"
#include "mrs/core/workcell_model.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {

/// The action patterns in force and the solver over them. Shared by the planner's actors; the
/// session replaces it (`reload`) only between plans, so that a plan is made with one set.
class PatternSlot {
 public:
  struct Set {
    Set(std::shared_ptr<const PatternSet> p, const core::Kinematics& kinematics,
        SolverOptions options)
        : patterns(std::move(p)), solver(*patterns, kinematics, std::move(options)) {}
    std::shared_ptr<const PatternSet> patterns;
    Solver solver;  ///< refers to *patterns
  };
  PatternSlot(std::shared_ptr<const PatternSet> patterns, const core::Kinematics& kinematics,
              SolverOptions options)
      : kinematics_(kinematics),
        options_(std::move(options)),
        current_(std::make_shared<const Set>(std::move(patterns), kinematics_, options_)) {}
  [[nodiscard]] std::shared_ptr<const Set> current() const {
    std::lock_guard lock(mu_);
    return current_;
  }
  /// From now on, plans are made with `patterns`.
  void replace(std::shared_ptr<const PatternSet> patterns) {
    auto next = std::make_shared<const Set>(std::move(patterns), kinematics_, options_);
    std::lock_guard lock(mu_);
    current_ = std::move(next);
  }

 private:
  const core::Kinematics& kinematics_;
  SolverOptions options_;
  mutable std::mutex mu_;
  std::shared_ptr<const Set> current_;
};

/// A task description to plan, against a snapshot of the workcell.
struct PlanTask {
  core::TaskDescription task;
  std::shared_ptr<const core::WorkcellModel> world;
  /// Constraints the operator bypassed for this task, and who (see TaskView).
  std::set<std::string> bypass;
  std::string bypassed_by;
  /// Robots whose arms touched while executing this task (see TaskView).
  std::set<std::pair<std::string, std::string>> keep_apart;
};

/// A finished planning request: a plan (planned, needs_user) or a rejection (failed, with the
/// reason in `plan.failure`).
struct PlanReady {
  core::TaskDescription task;
  Plan plan;
};

/// Who used which pattern when (the ActionController's log, thesis 4.3.1).
struct PatternUse {
  std::uint64_t task_seq = 0;
  std::string operator_id;
  double time_s = 0;
  std::string pattern;
  int level = 1;
  int order = 1;
};
struct GetUsageLog {
  using Reply = std::vector<PatternUse>;
};

struct Planned {
  PlanTask request;
  Plan plan;
};
using ControllerProtocol = std::variant<PlanTask, Planned, GetUsageLog>;

struct Dispatch {
  PlanTask request;
  actors::Address<ControllerProtocol> reply_to;
};
using DispatcherProtocol = std::variant<Dispatch>;

struct PlanPattern {
  Invocation call;
  PlanTask request;
  actors::Address<ControllerProtocol> reply_to;
};
using PatternPlannerProtocol = std::variant<PlanPattern>;

class ActionControllerActor : public actors::Actor<ControllerProtocol> {
 public:
  /// Kept by the spawner, so that an instance restarted after a failure carries on.
  struct State {
    std::vector<PatternUse> log;
  };
  ActionControllerActor(std::shared_ptr<const PatternSlot> patterns,
                        actors::Address<DispatcherProtocol> dispatcher, actors::Sink<PlanReady> out,
                        std::shared_ptr<State> state = std::make_shared<State>());
  /// Rejects at once a task no dispatch rule names and a task about objects the workcell does
  /// not have. Which objects a plan may be made for is the session's policy's to say (it owns
  /// the robots and objects taken).
  void on(PlanTask t);
  void on(Planned p);
  GetUsageLog::Reply on(GetUsageLog) const { return log_; }

 private:
  void reject(const PlanTask& t, std::string reason);

  std::shared_ptr<const PatternSlot> patterns_;
  actors::Address<DispatcherProtocol> dispatcher_;
  actors::Sink<PlanReady> out_;
  std::shared_ptr<State> state_;
  std::vector<PatternUse>& log_ = state_->log;
};

class ActionDispatcherActor : public actors::Actor<DispatcherProtocol> {
 public:
  /// A pattern without a planner (one a reload added) gets one, spawned as a child.
  ActionDispatcherActor(std::shared_ptr<const PatternSlot> patterns,
                        const core::Kinematics& kinematics,
                        std::map<std::string, actors::Address<PatternPlannerProtocol>> planners);
  void on(Dispatch d);

 private:
  std::shared_ptr<const PatternSlot> patterns_;
  const core::Kinematics& kinematics_;
  std::map<std::string, actors::Address<PatternPlannerProtocol>> planners_;
};

class PatternPlannerActor : public actors::Actor<PatternPlannerProtocol> {
 public:
  explicit PatternPlannerActor(std::shared_ptr<const PatternSlot> patterns);
  void on(PlanPattern p);

 private:
  std::shared_ptr<const PatternSlot> patterns_;
};

struct PlannerPipeline {
  actors::Address<ControllerProtocol> controller;
  actors::Address<DispatcherProtocol> dispatcher;
  std::map<std::string, actors::Address<PatternPlannerProtocol>> planners;
  std::shared_ptr<PatternSlot> patterns;  ///< replace() to reload, between plans
};

/// Spawns the controller, the dispatcher and one planner per pattern. `kinematics` must
/// outlive the actors. A message whose handler throws is handed again to the
/// instance the supervisor restarts (the controller's state survives it).
PlannerPipeline spawn_planner(actors::Runtime& rt, std::shared_ptr<const PatternSet> patterns,
                              const core::Kinematics& kinematics, SolverOptions options,
                              actors::Sink<PlanReady> out);

}  // namespace mrs::planner
