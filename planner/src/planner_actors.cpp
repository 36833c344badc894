#include "mrs/planner/planner_actors.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>

namespace mrs::planner {

ActionControllerActor::ActionControllerActor(std::shared_ptr<const PatternSlot> patterns,
                                             actors::Address<DispatcherProtocol> dispatcher,
                                             actors::Sink<PlanReady> out,
                                             std::shared_ptr<State> state)
    : patterns_(std::move(patterns)),
      dispatcher_(std::move(dispatcher)),
      out_(std::move(out)),
      state_(std::move(state)) {}

void ActionControllerActor::reject(const PlanTask& t, std::string reason) {
  spdlog::warn("planner: task {} ({}) rejected: {}", t.task.seq, t.task.action, reason);
  Plan p;
  p.task_seq = t.task.seq;
  p.action = t.task.action;
  p.status = Plan::Status::kFailed;
  p.failure = std::move(reason);
  out_.send(PlanReady{t.task, std::move(p)});
}

void ActionControllerActor::on(PlanTask t) {
  const auto set = patterns_->current();
  const auto& rules = set->patterns->dispatch();
  if (std::none_of(rules.begin(), rules.end(),
                   [&](const DispatchRule& r) { return r.task == t.task.action; })) {
    return reject(t, "no action pattern plans " + t.task.action);
  }
  if (t.task.objects.empty()) return reject(t, t.task.action + " names no object");
  if (!t.world) return reject(t, "no snapshot of the workcell to plan against");
  for (const auto& o : t.task.objects) {
    if (!t.world->object(o)) return reject(t, "the workcell has no object '" + o + "'");
  }
  dispatcher_.send(Dispatch{std::move(t), self()});
}

void ActionControllerActor::on(Planned p) {
  std::function<void(const PlanNode&)> record = [&](const PlanNode& n) {
    if (n.pattern.empty()) return;
    log_.push_back({p.request.task.seq, p.request.task.operator_id, p.request.task.time_s,
                    n.pattern, n.level, n.order});
    for (const auto& c : n.children) record(c);
  };
  record(p.plan.tree);
  p.plan.task_seq = p.request.task.seq;
  out_.send(PlanReady{std::move(p.request.task), std::move(p.plan)});
}

ActionDispatcherActor::ActionDispatcherActor(
    std::shared_ptr<const PatternSlot> patterns, const core::Kinematics& kinematics,
    std::map<std::string, actors::Address<PatternPlannerProtocol>> planners)
    : patterns_(std::move(patterns)), kinematics_(kinematics), planners_(std::move(planners)) {}

void ActionDispatcherActor::on(Dispatch d) {
  const TaskView view{d.request.task.action, d.request.task.objects};
  const Projection world(d.request.world);
  auto call = dispatch(*patterns_->current()->patterns, view, world, kinematics_);
  if (!call) {
    Plan p;
    p.action = d.request.task.action;
    p.status = Plan::Status::kFailed;
    p.failure = call.error().message;
    d.reply_to.send(Planned{std::move(d.request), std::move(p)});
    return;
  }
  auto it = planners_.find(call->pattern);
  if (it == planners_.end()) {  // a pattern a reload added
    it = planners_
             .emplace(call->pattern,
                      spawn_child<PatternPlannerActor>(
                          {.name = "planner:" + call->pattern,
                           .supervision = actors::SupervisionOptions{.redeliver_failed = true}},
                          patterns_))
             .first;
  }
  it->second.send(PlanPattern{std::move(*call), std::move(d.request), std::move(d.reply_to)});
}

PatternPlannerActor::PatternPlannerActor(std::shared_ptr<const PatternSlot> patterns)
    : patterns_(std::move(patterns)) {}

void PatternPlannerActor::on(PlanPattern p) {
  const TaskView view{p.request.task.action, p.request.task.objects, p.request.bypass,
                      p.request.bypassed_by, p.request.keep_apart};
  const auto set = patterns_->current();
  Plan plan = set->solver.plan(p.call, view, Projection(p.request.world));
  p.reply_to.send(Planned{std::move(p.request), std::move(plan)});
}

PlannerPipeline spawn_planner(actors::Runtime& rt, std::shared_ptr<const PatternSet> patterns,
                              const core::Kinematics& kinematics, SolverOptions options,
                              actors::Sink<PlanReady> out) {
  PlannerPipeline p;
  const actors::SupervisionOptions restart{.redeliver_failed = true};
  if (!options.progress) {
    options.progress = [](const TaskView& t, const SearchReport& r) {
      std::string objects;
      for (const auto& o : t.objects) objects += (objects.empty() ? "" : ", ") + o;
      spdlog::info("planning {} of {}: {} search nodes so far, {} plans found", t.action, objects,
                   r.nodes, r.plans);
    };
  }
  p.patterns = std::make_shared<PatternSlot>(patterns, kinematics, std::move(options));
  std::shared_ptr<const PatternSlot> slot = p.patterns;
  for (const auto& name : patterns->names()) {
    p.planners[name] =
        rt.spawn<PatternPlannerActor>({.name = "planner:" + name, .supervision = restart}, slot);
  }
  p.dispatcher =
      rt.spawn<ActionDispatcherActor>({.name = "action_dispatcher", .supervision = restart}, slot,
                                      std::cref(kinematics), p.planners);
  p.controller = rt.spawn<ActionControllerActor>(
      {.name = "action_controller", .supervision = restart}, slot, p.dispatcher, std::move(out),
      std::make_shared<ActionControllerActor::State>());
  return p;
}

}  // namespace mrs::planner
