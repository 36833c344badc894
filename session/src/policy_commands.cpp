// The policy's answers to the operator's commands (policy.hpp): each command finds its
// request, if it names one, and changes the task it is about.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "mrs/session/policy.hpp"

namespace mrs::session {

Commands Policy::reload_checked(std::string requested_by, std::string ref, double now_s) {
  Commands out;
  Reload r;
  r.id = reloads_.size() + 1;
  r.requested_by = std::move(requested_by);
  r.requested_at_s = now_s;
  reloads_.push_back(r);
  out.push_back(CommandReply{std::move(ref), "reload", true, "",
                             "task nets and patterns read; in force from the next plan made"});
  pump(out);
  return out;
}

void Policy::Answer::fail(std::string why) {
  reply.ok = false;
  reply.error = std::move(why);
  spdlog::warn("{} from {} refused: {}", reply.command, c.operator_id, reply.error);
}

bool Policy::Answer::needs_request(const char* what) {
  if (req) return true;
  fail(fmt::format("{} answers a request: give its id (\"request\")", what));
  return false;
}

Commands Policy::command(const core::OperatorCommand& c, double now_s) {
  const std::string who = c.operator_id.empty() ? "the operator" : c.operator_id;
  const std::string name = core::to_string(c.kind());
  Answer a{c, now_s, who, fmt::format("{} by {}", name, who)};
  a.reply = CommandReply{c.ref, name, true, "", ""};
  if (find_request(a)) std::visit([&](const auto& command) { on(a, command); }, c.action);
  if (a.failed()) return {a.reply};
  a.out.insert(a.out.begin(), a.reply);
  pump(a.out);
  return std::move(a.out);
}

bool Policy::find_request(Answer& a) {
  const auto& c = a.c;
  if (c.request == 0) return true;
  if (c.request > requests_.size()) {
    a.fail(fmt::format("there is no request {}", c.request));
    return false;
  }
  Request* req = &requests_[c.request - 1];
  if (!req->open) {
    a.fail(fmt::format("request {} is closed ({} at t={:.1f}s)", c.request, req->closed_by,
                       req->closed_at_s));
    return false;
  }
  const auto* bypass = std::get_if<core::command::Bypass>(&c.action);
  if (bypass && req->kind == Request::Kind::kNeedsUser && !req->bypassable &&
      bypass->constraint == req->constraint) {
    a.fail(fmt::format(
        "{} cannot be bypassed: pattern {} marks it safety-critical (no 'bypass: true'); "
        "request {} stays open",
        req->constraint, req->pattern, req->id));
    return false;
  }
  if (std::find(req->accepts.begin(), req->accepts.end(), a.reply.command) == req->accepts.end()) {
    a.fail(fmt::format("request {} ({}) does not accept '{}'; it accepts: {}", c.request,
                       to_string(req->kind), a.reply.command, fmt::join(req->accepts, ", ")));
    return false;
  }
  a.req = req;
  a.task = &tasks_.at(req->task);
  return true;
}

void Policy::on(Answer& a, const core::command::Retry&) {
  if (!a.needs_request("retry")) return;
  close_request(*a.task, a.how, a.now_s, a.out);
  a.task->failures = 0;  // the operator's answer: the attempts start again
  retry(*a.task, "the operator changed the cell (retry)", a.out);
}

void Policy::on(Answer& a, const core::command::RobotAvailable& c) {
  if (!options_.robots.count(c.robot)) {
    a.fail(fmt::format("there is no robot '{}'; the robots are: {}", c.robot,
                       fmt::join(options_.robots, ", ")));
    return;
  }
  const char* state = c.available ? "available" : "unavailable";
  a.out.push_back(SetAvailableCmd{c.robot, c.available});
  ++generation_;  // waiting tasks may find a way with it (or must plan without it)
  a.reply.detail = fmt::format("{} is {}", c.robot, state);
  if (!a.req) return;
  close_request(*a.task, fmt::format("robot_available {} {} by {}", c.robot, c.available, a.who),
                a.now_s, a.out);
  a.task->failures = 0;
  retry(*a.task, fmt::format("{} is {} again", c.robot, state), a.out);
}

void Policy::on(Answer& a, const core::command::Bypass& c) {
  if (!a.needs_request("bypass")) return;
  if (c.constraint.empty()) return a.fail("bypass names the constraint (\"constraint\")");
  Request& req = *a.req;
  if (c.constraint != req.constraint) {
    return a.fail(
        fmt::format("request {} is about {}, not {}", req.id, req.constraint, c.constraint));
  }
  if (!req.bypassable) {
    return a.fail(fmt::format(
        "{} cannot be bypassed: pattern {} marks it safety-critical (no 'bypass: true')",
        req.constraint, req.pattern));
  }
  a.task->bypass.insert(c.constraint);
  a.task->bypassed_by = fmt::format("{} (request {})", a.who, req.id);
  close_request(*a.task, fmt::format("bypass {} by {}", c.constraint, a.who), a.now_s, a.out);
  retry(*a.task, "the operator bypassed " + c.constraint, a.out);
}

void Policy::on(Answer& a, const core::command::Cancel& c) {
  if (!a.req) {
    auto it = tasks_.find(c.task);
    if (c.task == 0 || it == tasks_.end()) {
      return a.fail(c.task ? fmt::format("there is no task {}", c.task)
                           : "cancel names a request (\"request\") or a task (\"task\")");
    }
    a.task = &it->second;
    switch (a.task->state) {
      case TaskState::kWaiting:
        waiting_.erase(std::find(waiting_.begin(), waiting_.end(), a.task->desc.seq));
        break;
      case TaskState::kAwaitingOperator:
      case TaskState::kAwaitingApproval:
        a.req = &requests_[a.task->request - 1];
        break;
      case TaskState::kExecuting:
        return a.fail(fmt::format("task {} is executing: interrupt it first", c.task));
      case TaskState::kPlanning:
        return a.fail(
            fmt::format("task {} is being planned: cancel it when its plan is ready", c.task));
      default:
        return a.fail(fmt::format("task {} has ended ({})", c.task, to_string(a.task->state)));
    }
  }
  if (a.task->state == TaskState::kAwaitingApproval) claim_objects(*a.task, -1);
  close_request(*a.task, a.how, a.now_s, a.out);
  finish(*a.task, TaskState::kCancelled, "cancelled by " + a.who, a.out);
}

void Policy::on(Answer& a, const core::command::Approve& c) {
  if (!a.needs_request("approve")) return;
  Task& task = *a.task;
  const auto& best = *task.proposal;
  const int n = 1 + static_cast<int>(best.alternatives.size());
  if (c.alternative < 1 || c.alternative > n) {
    return a.fail(
        fmt::format("request {} offers plans 1 to {}, not {}", a.req->id, n, c.alternative));
  }
  planner::Plan chosen =
      c.alternative == 1 ? best : best.alternatives[static_cast<std::size_t>(c.alternative - 2)];
  claim_objects(task, -1);
  if (clashes(chosen, task)) {
    claim_objects(task, +1);
    return a.fail(fmt::format(
        "plan {} needs a robot or object another plan is using now: approve it when that "
        "plan ends, or reject with replan",
        c.alternative));
  }
  // An alternative carries no explanation or tree of its own: the best one's, for the record.
  if (c.alternative != 1 && chosen.tree.pattern.empty()) chosen.tree = best.tree;
  close_request(task, fmt::format("approve {} by {}", c.alternative, a.who), a.now_s, a.out);
  TaskRun run{task.desc,
              std::move(chosen),
              std::nullopt,
              task.described_at_s,
              task.attempts,
              task.repairs,
              fmt::format("approved {}", c.alternative),
              0};
  task.proposal.reset();
  execute(task, std::move(run), false, a.out);
}

void Policy::on(Answer& a, const core::command::Reject& c) {
  if (!a.needs_request("reject")) return;
  claim_objects(*a.task, -1);
  close_request(*a.task, a.how, a.now_s, a.out);
  a.task->proposal.reset();
  if (c.replan) {
    retry(*a.task, "the operator rejected the plan", a.out);
  } else {
    finish(*a.task, TaskState::kCancelled, "plan rejected by " + a.who, a.out);
  }
}

void Policy::on(Answer& a, const core::command::Interrupt& c) {
  auto it = tasks_.find(c.task);
  if (c.task == 0 || it == tasks_.end()) {
    return a.fail(c.task ? fmt::format("there is no task {}", c.task)
                         : "interrupt names the task (\"task\")");
  }
  if (it->second.state != TaskState::kExecuting) {
    return a.fail(
        fmt::format("task {} is not executing (it is {})", c.task, to_string(it->second.state)));
  }
  if (c.then != "ask" && c.then != "replan" && c.then != "cancel")
    return a.fail(fmt::format("interrupt's \"then\" is ask, replan or cancel, not '{}'", c.then));
  it->second.after_interrupt = c.then;
  a.out.push_back(InterruptCmd{it->second.plan_id});
}

void Policy::on(Answer& a, const core::command::Approval& c) {
  set_approval(a.c.operator_id, c.wait);
  a.reply.detail = fmt::format("plans of {}'s tasks {}", a.who,
                               c.wait ? "wait for approval" : "execute at once");
}

void Policy::on(Answer& a, const core::command::Reload&) {
  a.fail("reload is read by the session, not by its policy");
}

}  // namespace mrs::session
