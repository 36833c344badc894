#include "mrs/session/policy.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>

namespace mrs::session {
namespace {

const planner::PlanStep* step_of(const planner::Plan& p, const std::string& id) {
  auto it = std::find_if(p.steps.begin(), p.steps.end(),
                         [&](const planner::PlanStep& s) { return s.id.str() == id; });
  return it == p.steps.end() ? nullptr : &*it;
}

std::set<core::StepId> done_ok(const sim::ExecutionReport& e) {
  std::set<core::StepId> out;
  for (const auto& s : e.steps) {
    if (s.outcome.ok) out.emplace(s.id);
  }
  return out;
}

/// The steps whose completion is the task's goal: its welds, or else the last release of each
/// of the task's objects (where the object was put).
std::vector<core::StepId> goal_steps(const planner::Plan& p, const core::TaskDescription& t) {
  std::vector<core::StepId> welds;
  for (const auto& s : p.steps) {
    if (s.primitive.kind == planner::StepKind::kWeld) welds.push_back(s.id);
  }
  if (!welds.empty()) return welds;
  std::vector<core::StepId> out;
  for (const auto& o : t.objects) {
    const planner::PlanStep* last = nullptr;
    for (const auto& s : p.steps) {
      if (s.primitive.kind == planner::StepKind::kRelease && s.primitive.object.str() == o)
        last = &s;
    }
    if (!last) return {};  // the plan never puts the object down: no goal step to know
    out.push_back(last->id);
  }
  return out;
}

bool goal_reached(const planner::Plan& p, const core::TaskDescription& t,
                  const sim::ExecutionReport& e) {
  const auto goal = goal_steps(p, t);
  const auto ok = done_ok(e);
  return !goal.empty() &&
         std::all_of(goal.begin(), goal.end(), [&](const auto& id) { return ok.count(id) > 0; });
}

/// The steps of `p` that did not complete, in their order, waiting only for each other.
planner::Plan remainder_of(const planner::Plan& p, const sim::ExecutionReport& e) {
  const auto ok = done_ok(e);
  planner::Plan r = p;
  r.alternatives.clear();
  r.steps.clear();
  for (const auto& s : p.steps) {
    if (ok.count(s.id)) continue;
    planner::PlanStep k = s;
    k.after.erase(std::remove_if(k.after.begin(), k.after.end(),
                                 [&](const core::StepId& d) { return ok.count(d) > 0; }),
                  k.after.end());
    r.steps.push_back(std::move(k));
  }
  return r;
}

/// What failed, independent of when: the failed step's robot, primitive and object and the
/// reason without its numbers (times, distances).
std::string failure_key(const planner::Plan& p, const sim::ExecutionReport& e) {
  for (const auto& s : e.steps) {
    if (s.outcome.ok) continue;
    const auto* step = step_of(p, s.id);
    std::string reason;
    for (char c : s.outcome.reason) {
      if (!std::isdigit(static_cast<unsigned char>(c))) reason += c;
    }
    return fmt::format("{} {} {}: {}", s.robot, s.primitive,
                       step ? step->primitive.object.str() : "", reason);
  }
  return e.interrupted ? "interrupted" : e.failure;
}

std::string failed_step_text(const planner::Plan& p, const sim::ExecutionReport& e) {
  for (const auto& s : e.steps) {
    if (s.outcome.ok) continue;
    const auto* step = step_of(p, s.id);
    return fmt::format("step {} ({} {}{}{}): {}", s.id, s.robot, s.primitive,
                       step && !step->primitive.object.empty() ? " " : "",
                       step ? step->primitive.object.str() : "", s.outcome.reason);
  }
  return e.failure;
}

std::vector<std::string> robots_of(const planner::Plan& p) {
  std::set<std::string> r;
  for (const auto& s : p.steps) r.insert(s.robot.str());
  return {r.begin(), r.end()};
}

std::vector<Proposal> proposals_of(const planner::Plan& best) {
  // What each robot does to each object, by (primitive, object): the differences a person
  // reads ("grasp metal_part_1: robot_2 -> robot_1"); moves are implied by them.
  auto roles = [](const planner::Plan& p) {
    std::map<std::string, std::string> out;
    for (const auto& s : p.steps) {
      const auto& prim = s.primitive;
      if (prim.kind == planner::StepKind::kMoveTo || prim.object.empty()) continue;
      auto& who = out[fmt::format("{} {}", core::to_string(prim.kind), prim.object)];
      const auto role =
          s.grip_point.empty() ? s.robot.str() : s.robot.str() + " at " + s.grip_point;
      if (who.find(role) == std::string::npos) who += (who.empty() ? "" : ", ") + role;
    }
    return out;
  };
  const auto base = roles(best);
  std::vector<Proposal> out;
  out.push_back({1, best.makespan_s, robots_of(best), best.steps.size(), {}});
  for (std::size_t i = 0; i < best.alternatives.size(); ++i) {
    const auto& a = best.alternatives[i];
    Proposal pr{static_cast<int>(i) + 2, a.makespan_s, robots_of(a), a.steps.size(), {}};
    const auto mine = roles(a);
    for (const auto& [what, who] : mine) {
      auto it = base.find(what);
      if (it == base.end()) {
        pr.differences.push_back(fmt::format("{}: {} (not in plan 1)", what, who));
      } else if (it->second != who) {
        pr.differences.push_back(fmt::format("{}: {} -> {}", what, it->second, who));
      }
    }
    for (const auto& [what, who] : base) {
      if (!mine.count(what)) pr.differences.push_back(fmt::format("{}: not done ({})", what, who));
    }
    pr.differences.push_back(
        fmt::format("estimated makespan {:+.1f} s", a.makespan_s - best.makespan_s));
    out.push_back(std::move(pr));
  }
  return out;
}

void take(std::map<std::string, int>& c, const std::string& k) { ++c[k]; }
void give(std::map<std::string, int>& c, const std::string& k) {
  if (auto it = c.find(k); it != c.end() && --it->second == 0) c.erase(it);
}

/// What executing a plan takes: its robots, the task's objects and every object it moves.
std::pair<std::set<std::string>, std::set<std::string>> takes(const planner::Plan& p,
                                                              const core::TaskDescription& t) {
  std::set<std::string> robots, objects(t.objects.begin(), t.objects.end());
  for (const auto& s : p.steps) {
    robots.insert(s.robot.str());
    for (const auto* o : {&s.primitive.object, &s.primitive.other}) {
      if (!o->empty()) objects.insert(o->str());
    }
  }
  return {std::move(robots), std::move(objects)};
}

std::string joined(const std::vector<std::string>& v) {
  return fmt::format("{}", fmt::join(v, ", "));
}

}  // namespace

Policy::Policy(Options options) : options_(std::move(options)) {}

void Policy::set_approval(const std::string& operator_id, bool on) {
  approval_by_operator_[operator_id] = on;
}

bool Policy::wants_approval(const Task& t) const { return approval_for(t.desc.operator_id); }

bool Policy::approval_for(const std::string& operator_id) const {
  auto it = approval_by_operator_.find(operator_id);
  return it != approval_by_operator_.end() ? it->second : options_.approval;
}

std::map<std::uint64_t, TaskState> Policy::states() const {
  std::map<std::uint64_t, TaskState> out;
  // A task that waits behind one awaiting the operator (it names one of its objects) awaits
  // the operator too: nothing but an answer moves it.
  std::set<std::string> behind;
  std::vector<const Task*> by_order;
  for (const auto& [seq, t] : tasks_) by_order.push_back(&t);
  std::sort(by_order.begin(), by_order.end(),
            [](const Task* a, const Task* b) { return a->order < b->order; });
  for (const Task* t : by_order) {
    auto state = t->state;
    const auto& objs = t->desc.objects;
    const bool blocked = std::any_of(objs.begin(), objs.end(),
                                     [&](const std::string& o) { return behind.count(o) > 0; });
    if (state == TaskState::kWaiting && blocked) state = TaskState::kAwaitingOperator;
    if (state == TaskState::kAwaitingOperator) behind.insert(objs.begin(), objs.end());
    out[t->desc.seq] = state;
  }
  return out;
}

bool Policy::idle() const noexcept {
  // A waiting task behind one that waits on the operator (the same objects) waits for the
  // operator too: nothing the cell does will start it.
  std::set<std::string> behind;
  for (const auto& [seq, t] : tasks_) {
    if (t.state == TaskState::kAwaitingOperator || t.state == TaskState::kAwaitingApproval)
      behind.insert(t.desc.objects.begin(), t.desc.objects.end());
  }
  return std::none_of(tasks_.begin(), tasks_.end(), [&](const auto& kv) {
    const auto& t = kv.second;
    if (t.state == TaskState::kWaiting) {
      return std::none_of(t.desc.objects.begin(), t.desc.objects.end(),
                          [&](const std::string& o) { return behind.count(o) > 0; });
    }
    return t.state == TaskState::kPlanning || t.state == TaskState::kExecuting;
  });
}

std::size_t Policy::open_requests() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(requests_.begin(), requests_.end(), [](const Request& r) { return r.open; }));
}

void Policy::notify(const Task& t, std::string detail, Commands& out) const {
  out.push_back(TaskNotice{t.desc.seq, t.desc.action, t.desc.objects, t.state, std::move(detail)});
}

void Policy::claim_objects(const Task& t, int delta) {
  for (const auto& o : t.desc.objects) {
    if (delta > 0) {
      take(objects_, o);
    } else {
      give(objects_, o);
    }
  }
}

bool Policy::clashes(const planner::Plan& p, const Task& t) const {
  const auto [robots, objects] = takes(p, t.desc);
  return std::any_of(robots.begin(), robots.end(),
                     [&](const auto& x) { return robots_.count(x) > 0; }) ||
         std::any_of(objects.begin(), objects.end(),
                     [&](const auto& x) { return objects_.count(x) > 0; });
}

Commands Policy::task_deduced(core::TaskDescription t, double now_s) {
  Commands out;
  spdlog::info("t={:.1f}s deduced {} of {} (task {})", t.time_s, t.action,
               fmt::join(t.objects, ", "), t.seq);
  deduced_.push_back(t);
  Task task;
  task.desc = std::move(t);
  task.order = next_order_++;
  const auto seq = task.desc.seq;
  auto& stored = tasks_.insert_or_assign(seq, std::move(task)).first->second;
  // A drag of a part of a task that has not begun executing corrects that task's goal: the
  // wireframes are its goal, read again when it is planned.
  if (Task* owner = corrected_by(stored)) {
    const auto owner_seq = owner->desc.seq;
    std::string how;
    switch (owner->state) {
      case TaskState::kPlanning:
        owner->goal_changed = true;  // the plan under way is made again
        how = "its plan under way is made again with it";
        break;
      case TaskState::kAwaitingApproval:
        claim_objects(*owner, -1);
        close_request(*owner, fmt::format("the goal changed (task {})", seq), now_s, out);
        owner->proposal.reset();
        owner->deferred_at = kNever;
        requeue(*owner);
        how = "its plan is made again for approval";
        break;
      case TaskState::kAwaitingOperator:
        how = "its request's retry plans with it";
        break;
      default:
        how = "it is planned with it";
        break;
    }
    spdlog::info("task {} corrects the goal of task {}: {}", seq, owner_seq, how);
    finish(stored, TaskState::kMerged,
           fmt::format("a correction of task {}'s goal: {}", owner_seq, how), out);
    notify(tasks_.at(owner_seq), fmt::format("goal corrected by a drag (task {})", seq), out);
    pump(out);
    return out;
  }
  waiting_.push_back(seq);
  notify(stored, "deduced", out);
  pump(out);
  return out;
}

Policy::Task* Policy::corrected_by(const Task& t) {
  if (t.desc.objects.empty()) return nullptr;
  for (auto& [seq, other] : tasks_) {
    if (seq == t.desc.seq || is_final(other.state) || other.state == TaskState::kExecuting)
      continue;
    if (other.remainder) continue;  // its goal holds: what is left is getting clear
    const auto& mine = other.desc.objects;
    const bool within = std::all_of(t.desc.objects.begin(), t.desc.objects.end(), [&](auto& o) {
      return std::find(mine.begin(), mine.end(), o) != mine.end();
    });
    if (within) return &other;
  }
  return nullptr;
}

void Policy::requeue(Task& t) {
  t.state = TaskState::kWaiting;
  const auto at = std::upper_bound(
      waiting_.begin(), waiting_.end(), t.order,
      [&](std::uint64_t order, std::uint64_t seq) { return order < tasks_.at(seq).order; });
  waiting_.insert(at, t.desc.seq);
}

void Policy::pump(Commands& out) {
  const bool planning = std::any_of(tasks_.begin(), tasks_.end(), [](const auto& kv) {
    return kv.second.state == TaskState::kPlanning;
  });
  if (!planning) {
    for (auto& r : reloads_) {
      if (r.applied) continue;
      r.applied = true;  // between plans: none is being made
      out.push_back(ApplyReloadCmd{r.id});
    }
  }
  // Objects of tasks that wait (to be planned, or on the operator): later tasks of them wait.
  std::set<std::string> behind;
  for (const auto& [seq, t] : tasks_) {
    if (t.state == TaskState::kAwaitingOperator)
      behind.insert(t.desc.objects.begin(), t.desc.objects.end());
  }
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    Task& t = tasks_.at(*it);
    const auto& objs = t.desc.objects;
    bool blocked = t.deferred_at == generation_ ||
                   std::any_of(objs.begin(), objs.end(), [&](const std::string& o) {
                     return objects_.count(o) || behind.count(o);
                   });
    // The rest of a plan whose goal holds is executed as it is, once its robots are free.
    if (!blocked && t.remainder && clashes(*t.remainder, t)) {
      t.deferred_at = generation_;
      blocked = true;
    }
    if (blocked) {
      behind.insert(objs.begin(), objs.end());
      ++it;
      continue;
    }
    it = waiting_.erase(it);
    if (t.remainder) {
      TaskRun run{t.desc, *t.remainder, std::nullopt, 0, ++t.attempts, t.repairs, "remainder", 0};
      t.remainder.reset();
      execute(t, std::move(run), false, out);
      continue;
    }
    start_planning(t, out);
  }
}

void Policy::start_planning(Task& t, Commands& out) {
  claim_objects(t, +1);
  t.robots_taken.clear();
  for (const auto& [rb, n] : robots_) t.robots_taken.push_back(rb);
  t.generation = generation_;
  t.state = TaskState::kPlanning;
  for (auto& r : reloads_) {
    if (r.applied && r.from_task == 0) r.from_task = t.desc.seq;
  }
  out.push_back(PlanCmd{t.desc, t.bypass, t.bypassed_by, t.keep_apart});
  notify(t, t.attempts ? fmt::format("planning again (attempt {})", t.attempts + 1) : "planning",
         out);
}

bool Policy::described(std::uint64_t seq, core::WorkcellModel& model, double now_s) {
  auto it = tasks_.find(seq);
  if (it == tasks_.end() || it->second.state != TaskState::kPlanning) return false;
  Task& t = it->second;
  t.robots_taken.clear();
  // An object of it that a weld made part of a composite before its turn.
  t.absorbed.clear();
  t.absorbed_into.clear();
  for (const auto& o : t.desc.objects) {
    if (std::any_of(model.objects.begin(), model.objects.end(),
                    [&](const core::ObjectSpec& x) { return x.id == o; }))
      continue;
    for (const auto& x : model.objects) {
      if (std::find(x.parts.begin(), x.parts.end(), o) != x.parts.end()) {
        t.absorbed = o;
        t.absorbed_into = x.id;
      }
    }
  }
  for (auto& r : model.robots) {
    if (robots_.count(r.id)) {
      r.available = false;  // executing another plan
      t.robots_taken.push_back(r.id);
    }
  }
  t.described_at_s = now_s;
  return true;
}

Commands Policy::plan_ready(core::TaskDescription task, planner::Plan plan, double now_s,
                            double wall_s) {
  Commands out;
  const auto seq = task.seq;
  auto found = tasks_.find(seq);
  if (found == tasks_.end() || found->second.state != TaskState::kPlanning || ready_.count(seq))
    return out;  // not asked for
  ready_.emplace(seq, std::pair{std::move(task), std::move(plan)});
  // Plans are applied in the order of their tasks, not as they arrive (planners run side by
  // side): the same cell gives the same plans on any runtime and seed.
  for (;;) {
    const Task* first = nullptr;
    for (const auto& [s, t] : tasks_) {
      if (t.state == TaskState::kPlanning && (!first || t.order < first->order)) first = &t;
    }
    if (!first) break;
    auto it = ready_.find(first->desc.seq);
    if (it == ready_.end()) break;  // the earliest task's plan is still being made
    auto next = std::move(it->second.second);
    ready_.erase(it);
    apply(tasks_.at(first->desc.seq), std::move(next), now_s, wall_s, out);
  }
  return out;
}

bool Policy::set_aside(Task& t, const planner::Plan& plan, Commands& out) {
  if (t.goal_changed) {
    // A drag corrected its goal while this plan was made: made again, from the new goal.
    t.goal_changed = false;
    spdlog::info("task {}: its goal changed while it was planned; planning again", t.desc.seq);
    t.deferred_at = kNever;
    requeue(t);
    pump(out);
    out.push_back(EndPlanningCmd{});
    return true;
  }
  const bool planned = plan.status == planner::Plan::Status::kPlanned;
  const bool clash = planned && clashes(plan, t);
  if (clash || (!planned && !t.robots_taken.empty())) {
    spdlog::debug("task {} waits: {}", t.desc.seq,
                  clash ? "another plan took its robots"
                        : "planned while robots were taken: " + joined(t.robots_taken));
    t.deferred_at = clash ? kNever : t.generation;
    t.robots_taken.clear();
    requeue(t);
    pump(out);
    out.push_back(EndPlanningCmd{});  // after pump's own pauses: the same sender
    return true;
  }
  return false;
}

void Policy::choose_dry_run(const Task& t, TaskRun& run) const {
  const bool planned = run.plan.status == planner::Plan::Status::kPlanned;
  auto it = options_.execute_rank.find(t.desc.seq);
  if (it == options_.execute_rank.end()) it = options_.execute_rank.find(0);
  if (planned && t.attempts == 1 && it != options_.execute_rank.end() && it->second >= 2 &&
      it->second <= 1 + static_cast<int>(run.plan.alternatives.size())) {
    // The dry run of an alternative: it executes instead of the best, from the same state.
    auto& best = run.plan;
    planner::Plan chosen = best.alternatives[static_cast<std::size_t>(it->second - 2)];
    if (chosen.tree.pattern.empty()) chosen.tree = best.tree;
    chosen.task_seq = best.task_seq;
    run.plan = std::move(chosen);
    run.origin = fmt::format("dry run {}", it->second);
  }
}

void Policy::apply(Task& t, planner::Plan plan, double now_s, double wall_s, Commands& out) {
  claim_objects(t, -1);
  if (set_aside(t, plan, out)) return;
  TaskRun run{t.desc,       std::move(plan), std::nullopt, t.described_at_s,
              ++t.attempts, t.repairs,       "",           wall_s};
  choose_dry_run(t, run);
  const auto& p = run.plan;
  if (p.status != planner::Plan::Status::kPlanned) {
    not_planned(t, std::move(run), now_s, out);
    return;
  }
  spdlog::info("planned {} (task {}) with {}: {} steps, estimated makespan {:.1f} s", p.action,
               t.desc.seq, p.pattern, p.steps.size(), p.makespan_s);
  if (wants_approval(t)) {
    propose(t, std::move(run), now_s, out);
    return;
  }
  execute(t, std::move(run), true, out);
  pump(out);  // a reload waiting for this plan takes effect now
}

void Policy::propose(Task& t, TaskRun run, double now_s, Commands& out) {
  t.proposal = run.plan;
  run.origin = "proposed";
  runs_.push_back(std::move(run));
  out.push_back(PlanNotice{t.desc.seq, runs_.size() - 1});
  claim_objects(t, +1);  // its objects stay its own while the operator decides
  Request r;
  r.kind = Request::Kind::kApproval;
  r.pattern = t.proposal->pattern;
  r.objects = t.desc.objects;
  r.message = fmt::format("approve a plan for {} of {}: {} ranked plan(s)", t.desc.action,
                          joined(t.desc.objects), 1 + t.proposal->alternatives.size());
  r.accepts = {"approve", "reject", "cancel"};
  r.proposals = proposals_of(*t.proposal);
  open_request(t, std::move(r), now_s, out);
  pump(out);
  out.push_back(EndPlanningCmd{});
}

void Policy::not_planned(Task& t, TaskRun run, double now_s, Commands& out) {
  const auto user = run.plan.user_request;
  const auto failure = run.plan.failure;
  runs_.push_back(std::move(run));
  out.push_back(PlanNotice{t.desc.seq, runs_.size() - 1});
  if (user) {
    spdlog::warn("{} (task {}) needs the operator: {} [{}]", t.desc.action, t.desc.seq,
                 user->message, user->constraint);
    Request r;
    r.kind = Request::Kind::kNeedsUser;
    r.pattern = user->pattern;
    r.constraint = user->constraint;
    r.variable = user->variable;
    r.objects = t.desc.objects;
    for (const auto& o : user->objects) {
      if (std::find(r.objects.begin(), r.objects.end(), o) == r.objects.end())
        r.objects.push_back(o);
    }
    r.message = user->message;
    r.chain = user->chain;
    r.bypassable = user->bypassable;
    r.accepts = {"retry", "robot_available", "cancel"};
    if (r.bypassable) r.accepts.insert(r.accepts.begin() + 2, "bypass");
    open_request(t, std::move(r), now_s, out);
  } else if (!t.absorbed.empty()) {
    // Dragged while another task was welding it: that weld overtook the drag.
    spdlog::info("task {} ({} of {}) is merged: {} is now part of {}", t.desc.seq, t.desc.action,
                 joined(t.desc.objects), t.absorbed, t.absorbed_into);
    finish(t, TaskState::kMerged,
           fmt::format("{} is now part of {}, welded before this drag's turn; drag {} to move it",
                       t.absorbed, t.absorbed_into, t.absorbed_into),
           out);
  } else {
    spdlog::warn("{} (task {}) cannot be planned: {}", t.desc.action, t.desc.seq, failure);
    finish(t, TaskState::kFailed, failure, out);
  }
  pump(out);
  out.push_back(EndPlanningCmd{});
}

void Policy::execute(Task& t, TaskRun run, bool ends_planning, Commands& out) {
  auto [robots, objects] = takes(run.plan, t.desc);
  for (const auto& r : robots) take(robots_, r);
  for (const auto& o : objects) take(objects_, o);
  t.robots = std::move(robots);
  t.objects = std::move(objects);
  const auto id = next_plan_++;
  executing_[id] = t.desc.seq;
  t.plan_id = id;
  t.state = TaskState::kExecuting;
  t.run_index = runs_.size();
  auto plan = run.plan;
  runs_.push_back(std::move(run));
  out.push_back(PlanNotice{t.desc.seq, t.run_index});
  out.push_back(ExecuteCmd{id, std::move(plan), ends_planning});
  notify(t, fmt::format("executing plan {}", id), out);
}

Commands Policy::driver_changed(const std::string& robot, bool alive, double /*now_s*/) {
  Commands out;
  out.push_back(SetAvailableCmd{robot, alive, true});
  ++generation_;
  pump(out);
  return out;
}

Commands Policy::reports(std::vector<sim::ExecutionReport> batch, double now_s) {
  Commands out;
  std::sort(batch.begin(), batch.end(),
            [](const auto& a, const auto& b) { return a.plan < b.plan; });
  for (auto& e : batch) handle(std::move(e), now_s, out);
  pump(out);
  return out;
}

void Policy::handle(sim::ExecutionReport e, double now_s, Commands& out) {
  auto node = executing_.extract(e.plan);
  if (node.empty()) return;
  Task& t = tasks_.at(node.mapped());
  for (const auto& rb : t.robots) give(robots_, rb);
  for (const auto& o : t.objects) give(objects_, o);
  t.robots.clear();
  t.objects.clear();
  ++generation_;  // robots were given back: waiting tasks may now find a way
  auto& run = runs_[t.run_index];
  run.execution = e;
  out.push_back(ExecutionNotice{t.desc.seq, t.run_index});
  // The composites the simulation made, whatever else happened.
  for (const auto& c : e.composites) {
    out.push_back(AnnounceCmd{core::ObjectCreated{c.id, core::kCompositeKind, true, c.parts}});
  }
  if (e.ok) {
    spdlog::info("executed task {}: makespan {:.2f} s, {} steps", t.desc.seq, e.makespan_s,
                 e.steps.size());
    finish(t, TaskState::kDone, "executed", out);
    return;
  }
  const auto& plan = run.plan;
  // Once the goal held (the weld was made), what follows only finishes the plan.
  const bool goal = t.goal_held = t.goal_held || goal_reached(plan, t.desc, e);
  if (goal) {
    t.remainder = remainder_of(plan, e);
  } else {
    t.remainder.reset();
  }
  if (e.interrupted) {
    interrupted(t, goal, now_s, out);
    return;
  }
  failed(t, e, goal, now_s, out);
}

void Policy::interrupted(Task& t, bool goal, double now_s, Commands& out) {
  const auto& plan = runs_[t.run_index].plan;
  const auto then = std::exchange(t.after_interrupt, "ask");
  spdlog::warn("task {} interrupted by the operator ({})", t.desc.seq, then);
  t.last_failure.clear();
  if (then == "cancel") {
    finish(t, TaskState::kCancelled, "interrupted and cancelled by the operator", out);
  } else if (then == "replan") {
    retry(t, "interrupted by the operator", out);
  } else {
    Request r;
    r.kind = Request::Kind::kInterrupted;
    r.pattern = plan.pattern;
    r.objects = t.desc.objects;
    r.message = fmt::format(
        "task {} ({}) was interrupted: the robots finished the primitives under way and keep "
        "what they hold{}",
        t.desc.seq, t.desc.action, goal ? "; its goal holds, what is left is getting clear" : "");
    r.accepts = {"retry", "robot_available", "cancel"};
    open_request(t, std::move(r), now_s, out);
  }
}

void Policy::failed(Task& t, const sim::ExecutionReport& e, bool goal, double now_s,
                    Commands& out) {
  const auto& plan = runs_[t.run_index].plan;
  spdlog::warn("execution of task {} failed: {}", t.desc.seq, e.failure);
  // Two arms that touched: the next plan keeps their motions apart in time.
  for (const auto& s : e.steps) {
    if (s.outcome.ok || s.outcome.touched_robot.empty()) continue;
    t.keep_apart.insert(std::minmax(s.robot, s.outcome.touched_robot));
  }
  // The rest of a plan whose goal holds is not planned again: its motions are ordered apart.
  if (t.remainder && !t.keep_apart.empty()) {
    if (auto why = planner::keep_motions_apart(*t.remainder, t.keep_apart))
      spdlog::warn("task {}: the rest of its plan keeps its order: {}", t.desc.seq, *why);
  }
  const auto key = failure_key(plan, e);
  const bool repeat = key == t.last_failure;
  t.last_failure = key;
  ++t.failures;
  if (repeat || t.failures >= options_.max_attempts) {
    Request r;
    r.kind = Request::Kind::kExecution;
    r.pattern = plan.pattern;
    r.objects = t.desc.objects;
    r.message =
        repeat ? fmt::format("{} failed again the same way; repairing would repeat it{}",
                             failed_step_text(plan, e),
                             goal ? " (the task's goal holds: what is left is getting clear)" : "")
               : fmt::format("{} executions failed; the last: {}", t.failures,
                             failed_step_text(plan, e));
    r.accepts = {"retry", "robot_available", "cancel"};
    t.repairs = e.failure;
    open_request(t, std::move(r), now_s, out);
    return;
  }
  retry(t, e.failure, out);
}

void Policy::retry(Task& t, std::string why, Commands& out) {
  spdlog::info("{} task {} (attempt {}): {}", t.remainder ? "finishing" : "repairing", t.desc.seq,
               t.attempts + 1, why);
  t.repairs = std::move(why);
  t.deferred_at = kNever;
  requeue(t);
  notify(t,
         t.remainder ? "waiting to finish what is left of its plan" : "waiting to be planned again",
         out);
}

void Policy::open_request(Task& t, Request r, double now_s, Commands& out) {
  r.id = requests_.size() + 1;
  r.task = t.desc.seq;
  r.action = t.desc.action;
  r.opened_at_s = now_s;
  t.state = r.kind == Request::Kind::kApproval ? TaskState::kAwaitingApproval
                                               : TaskState::kAwaitingOperator;
  t.request = r.id;
  spdlog::warn("request {} opened for task {}: {}", r.id, t.desc.seq, r.message);
  const auto message = r.message;
  requests_.push_back(std::move(r));
  out.push_back(RequestOpened{t.request});
  notify(t, fmt::format("request {}: {}", t.request, message), out);
}

void Policy::close_request(Task& t, const std::string& how, double now_s, Commands& out) {
  if (!t.request) return;
  auto& r = requests_[t.request - 1];
  r.open = false;
  r.closed_at_s = now_s;
  r.closed_by = how;
  out.push_back(RequestClosed{r.id, t.desc.seq, how});
  t.request = 0;
}

void Policy::finish(Task& t, TaskState s, std::string detail, Commands& out) {
  t.state = s;
  t.remainder.reset();
  t.proposal.reset();
  notify(t, std::move(detail), out);
}

}  // namespace mrs::session
