#include "mrs/session/session.hpp"

#include <fmt/format.h>

#include <chrono>

#include "cell.hpp"

namespace mrs::session {

core::Result<RunResult> run(const config::Scenario& s, const RunOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunResult r;
  auto cell = build_cell(s, o, wall0, r);
  if (!cell) return core::Failure{cell.error()};
  if (o.live) {
    play_live(**cell);
  } else {
    play_script(**cell);
  }
  finish(**cell, r);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

Balance balance(const RunResult& r) {
  Balance b;
  b.events_in = r.events_sent;
  b.events_handled = r.events_dragged + r.events_traced;
  b.events_rejected = r.rejected.size();
  b.events_unaccounted = static_cast<std::int64_t>(b.events_in) -
                         static_cast<std::int64_t>(b.events_handled) -
                         static_cast<std::int64_t>(b.events_rejected);
  b.tasks_deduced = r.deduced.size();
  for (const auto& t : r.deduced) {
    auto it = r.task_states.find(t.seq);
    if (it == r.task_states.end()) continue;
    switch (it->second) {
      case TaskState::kDone:
        ++b.tasks_done;
        break;
      case TaskState::kCancelled:
        ++b.tasks_cancelled;
        break;
      case TaskState::kAwaitingOperator:
      case TaskState::kAwaitingApproval:
        ++b.tasks_needing_operator;
        break;
      case TaskState::kFailed:
        ++b.tasks_failed;
        break;
      case TaskState::kMerged:
        ++b.tasks_merged;
        break;
      case TaskState::kWaiting:
        // At the end a waiting task is one behind a task that waits on the operator (Policy::
        // idle), unless the session was stopped.
        if (r.stopped) {
          ++b.tasks_stopped;
        } else {
          ++b.tasks_needing_operator;
        }
        break;
      default:  // planning or executing
        if (r.stopped) ++b.tasks_stopped;
        break;  // else unaccounted
    }
  }
  b.tasks_unaccounted =
      static_cast<std::int64_t>(b.tasks_deduced) -
      static_cast<std::int64_t>(b.tasks_done + b.tasks_cancelled + b.tasks_needing_operator +
                                b.tasks_failed + b.tasks_merged + b.tasks_stopped);
  b.requests_opened = r.requests.size();
  b.requests_open = static_cast<std::uint64_t>(
      std::count_if(r.requests.begin(), r.requests.end(), [](const Request& q) { return q.open; }));
  return b;
}

int exit_code(const RunResult& r) {
  if (r.stopped) return 130;
  const auto b = balance(r);
  if (b.tasks_failed > 0 || b.tasks_unaccounted != 0 || b.events_unaccounted != 0) return 1;
  if (b.tasks_needing_operator > 0 || b.requests_open > 0) return 4;
  return 0;
}

core::Result<std::vector<DryRun>> dry_run_alternatives(
    const config::Scenario& scenario, RunOptions options,
    const std::function<void(const DryRun&)>& progress, bool by_rank) {
  options.deterministic = true;
  options.realtime = false;
  options.live = nullptr;
  options.execute_rank.clear();
  auto base = run(scenario, options);
  if (!base) return core::Failure{base.error()};
  // The outcome of task `seq`'s run whose origin is `origin`.
  auto outcome = [](const RunResult& r, std::uint64_t seq, const std::string& origin, DryRun d) {
    for (const auto& t : r.tasks) {
      if (t.task.seq != seq || t.origin != origin || t.attempt != 1) continue;
      if (!t.execution) {
        d.failure = "not executed";
        return d;
      }
      d.executed = true;
      d.ok = t.execution->ok;
      d.makespan_s = t.execution->makespan_s;
      d.failure = t.execution->failure;
      return d;
    }
    d.failure = "the session did not execute it";
    return d;
  };
  std::vector<DryRun> out;
  auto first_plans = [](const RunResult& r) {
    std::vector<const TaskRun*> v;
    for (const auto& t : r.tasks) {
      if (t.attempt == 1 && t.plan.status == planner::Plan::Status::kPlanned &&
          (t.origin.empty() || t.origin.starts_with("dry run ")))
        v.push_back(&t);
    }
    return v;
  };
  std::size_t most = 0;
  for (const auto* t : first_plans(*base)) {
    DryRun first{t->task.seq, t->task.action, 1, t->plan.makespan_s, false, false, 0, ""};
    out.push_back(outcome(*base, t->task.seq, "", first));
    if (progress) progress(out.back());
    most = std::max(most, t->plan.alternatives.size());
  }
  if (by_rank) {
    for (std::size_t k = 0; k < most; ++k) {
      const int rank = static_cast<int>(k) + 2;
      RunOptions o = options;
      o.execute_rank = {{0, rank}};
      auto r = run(scenario, o);
      if (!r) return core::Failure{r.error()};
      for (const auto* t : first_plans(*r)) {
        if (t->origin != "dry run " + std::to_string(rank)) continue;
        DryRun d{t->task.seq, t->task.action, rank, t->plan.makespan_s, false, false, 0, ""};
        out.push_back(outcome(*r, t->task.seq, t->origin, d));
        if (progress) progress(out.back());
      }
    }
    return out;
  }
  for (const auto* tp : first_plans(*base)) {
    const auto& t = *tp;
    for (std::size_t k = 0; k < t.plan.alternatives.size(); ++k) {
      const int rank = static_cast<int>(k) + 2;
      RunOptions o = options;
      o.execute_rank = {{t.task.seq, rank}};
      DryRun d{t.task.seq, t.task.action, rank, t.plan.alternatives[k].makespan_s,
               false,      false,         0,    ""};
      auto r = run(scenario, o);
      if (!r) return core::Failure{r.error()};
      out.push_back(outcome(*r, t.task.seq, "dry run " + std::to_string(rank), d));
      if (progress) progress(out.back());
    }
  }
  return out;
}

}  // namespace mrs::session
