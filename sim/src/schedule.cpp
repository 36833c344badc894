#include "mrs/sim/schedule.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <set>

namespace mrs::sim {

namespace {

/// Why `steps` cannot run as a partial order, or nothing.
std::optional<std::string> refusal(const std::vector<PlanStep>& steps,
                                   const std::function<bool(const core::RobotId&)>& known_robot) {
  std::map<core::StepId, const PlanStep*> by_id;
  for (const auto& s : steps) {
    if (!by_id.emplace(s.id, &s).second) return "two steps are named " + s.id.str();
  }
  for (const auto& s : steps) {
    if (!known_robot(s.robot)) return fmt::format("step {} is for unknown robot {}", s.id, s.robot);
    for (const auto& d : s.after) {
      if (!by_id.count(d)) return fmt::format("step {} waits for unknown step {}", s.id, d);
    }
  }
  // Kahn's algorithm: what is left when no step can be taken waits in a cycle.
  std::set<core::StepId> taken;
  for (bool progress = true; progress;) {
    progress = false;
    for (const auto& s : steps) {
      if (taken.count(s.id)) continue;
      if (std::all_of(s.after.begin(), s.after.end(),
                      [&](const core::StepId& d) { return taken.count(d) > 0; })) {
        taken.insert(s.id);
        progress = true;
      }
    }
  }
  for (const auto& s : steps) {
    if (!taken.count(s.id))
      return "step " + s.id.str() + " waits for itself through a cycle of steps";
  }
  return std::nullopt;
}

}  // namespace

std::optional<ExecutionReport> Schedule::add(
    std::uint64_t id, std::vector<PlanStep> steps,
    const std::function<bool(const core::RobotId&)>& known_robot) {
  std::optional<std::string> why;
  if (runs_.count(id)) {
    why = "plan " + std::to_string(id) + " is already executing";
  } else {
    why = refusal(steps, known_robot);
  }
  if (why) {
    ExecutionReport r;
    r.plan = id;
    r.ok = false;
    r.failure = std::move(*why);
    for (const auto& s : steps) r.not_started.push_back(s.id.str());
    return r;
  }
  Run run;
  run.steps = std::move(steps);
  run.report.plan = id;
  for (const auto& s : run.steps) run.state[s.id] = State::kWaiting;
  runs_.emplace(id, std::move(run));
  if (runs_.at(id).steps.empty()) return finish_if_done(id);
  return std::nullopt;
}

std::vector<Schedule::Start> Schedule::take_ready(std::uint64_t plan) {
  std::vector<Start> out;
  const auto found = runs_.find(plan);
  if (found == runs_.end() || found->second.interrupted) return out;
  Run& run = found->second;
  // Readiness is judged before any of them starts (a step released now is not done).
  for (const auto& s : run.steps) {
    if (run.state[s.id] != State::kWaiting) continue;
    if (std::all_of(s.after.begin(), s.after.end(),
                    [&](const core::StepId& d) { return run.state[d] == State::kDone; }))
      out.push_back({plan, &s});
  }
  for (const auto& s : out) run.state[s.step->id] = State::kRunning;
  return out;
}

std::optional<ExecutionReport> Schedule::ended(const StepDone& d) {
  const auto found = runs_.find(d.plan);
  if (found == runs_.end()) return std::nullopt;
  Run& run = found->second;
  const core::StepId id{d.step_id};
  const auto st = run.state.find(id);
  if (st == run.state.end() || st->second != State::kRunning) return std::nullopt;
  st->second = d.outcome.ok ? State::kDone : State::kFailed;
  const auto step = std::find_if(run.steps.begin(), run.steps.end(),
                                 [&](const PlanStep& s) { return s.id == id; });
  if (d.outcome.made) run.report.composites.push_back(*d.outcome.made);
  run.report.steps.push_back({d.step_id, d.robot, to_string(step->primitive.kind), d.outcome});
  if (!d.outcome.ok && run.report.ok) {
    run.report.ok = false;
    run.report.failure = "step " + d.step_id + " failed: " + d.outcome.reason;
    spdlog::warn("plan {}: {}", d.plan, run.report.failure);
  }
  return finish_if_done(d.plan);
}

std::optional<ExecutionReport> Schedule::interrupt(std::uint64_t plan) {
  const auto found = runs_.find(plan);
  if (found == runs_.end() || found->second.interrupted) return std::nullopt;
  Run& run = found->second;
  run.interrupted = true;
  run.report.ok = false;
  run.report.interrupted = true;
  if (run.report.failure.empty()) run.report.failure = "interrupted by the operator";
  return finish_if_done(plan);
}

std::optional<ExecutionReport> Schedule::finish_if_done(std::uint64_t id) {
  Run& run = runs_.at(id);
  bool can_start = false;
  for (const auto& s : run.steps) {
    const State st = run.state[s.id];
    if (st == State::kRunning) return std::nullopt;
    can_start = can_start || (st == State::kWaiting && !run.interrupted &&
                              std::all_of(s.after.begin(), s.after.end(), [&](const auto& d) {
                                return run.state[d] == State::kDone;
                              }));
  }
  if (can_start) return std::nullopt;  // released by the next take_ready
  ExecutionReport report = std::move(run.report);
  double first = 0;
  double last = 0;
  bool any = false;
  for (const auto& s : report.steps) {
    report.sequential_s += s.outcome.end_s - s.outcome.start_s;
    first = any ? std::min(first, s.outcome.start_s) : s.outcome.start_s;
    last = any ? std::max(last, s.outcome.end_s) : s.outcome.end_s;
    any = true;
  }
  report.makespan_s = last - first;
  for (const auto& s : run.steps) {
    if (run.state[s.id] == State::kWaiting) report.not_started.push_back(s.id.str());
  }
  runs_.erase(id);
  return report;
}

}  // namespace mrs::sim
