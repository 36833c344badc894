#include "mrs/session/report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "mrs/actors/trace.hpp"
#include "mrs/deduction/dot.hpp"
#include "mrs/planner/plan_json.hpp"

namespace mrs::session {

void write_dot(const config::Scenario& s, const RunResult& r, const std::string& dir,
               std::vector<std::string>& files) {
  std::filesystem::create_directories(dir);
  auto put = [&](const std::string& name, const std::string& text) {
    const auto path = (std::filesystem::path(dir) / name).string();
    std::ofstream(path) << text;
    files.push_back(path);
  };
  for (const auto& net : s.task_nets) put("net_" + net.name + ".dot", deduction::task_net_dot(net));
  for (const auto& name : s.patterns->names())
    put("pattern_" + name + ".dot", planner::pattern_dot(*s.patterns->find(name)));
  for (const auto& t : r.tasks) {
    if (t.plan.status == planner::Plan::Status::kPlanned) {
      put(fmt::format("plan_task{}.dot", t.task.seq), planner::plan_dot(t.plan));
    }
  }
}

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

/// A JSON array of `f(x)` for each `x` of `range`.
template <typename Range, typename F>
json array_of(const Range& range, F&& f) {
  json out = json::array();
  for (const auto& x : range) out.push_back(f(x));
  return out;
}

json deduced_json(const RunResult& r) {
  return array_of(r.deduced, [&](const core::TaskDescription& t) {
    auto st = r.task_states.find(t.seq);
    return json{{"seq", t.seq},
                {"action", t.action},
                {"objects", t.objects},
                {"time_s", t.time_s},
                {"operator", t.operator_id},
                {"state", st == r.task_states.end() ? "unknown" : to_string(st->second)}};
  });
}

json reload_json(const Reload& l) {
  return {{"id", l.id},
          {"requested_by", l.requested_by},
          {"requested_at_s", l.requested_at_s},
          {"applied", l.applied},
          {"from_task", l.from_task}};
}

json rejected_json(const core::RejectedEvent& e) {
  return {{"time_s", e.time_s},
          {"operator", e.operator_id},
          {"event", e.event},
          {"object", e.object},
          {"reason", e.reason}};
}

/// A task's plan with, next to each step's planned times, its executed ones; and how the
/// execution ended.
json plan_json(const TaskRun& t) {
  json p = planner::to_json(t.plan);
  p["task_seq"] = t.task.seq;
  p["planned_at_s"] = t.planned_at_s;
  p["attempt"] = t.attempt;
  if (!t.repairs.empty()) p["repairs"] = t.repairs;
  if (!t.origin.empty()) p["origin"] = t.origin;
  std::map<std::string, const sim::ExecutionReport::Step*> done;
  if (t.execution) {
    for (const auto& s : t.execution->steps) done[s.id] = &s;
  }
  for (auto& s : p["steps"]) {
    auto it = done.find(s["id"].get<std::string>());
    if (it == done.end()) {
      s["start_s"] = nullptr;
      s["end_s"] = nullptr;
      s["ok"] = nullptr;
      continue;
    }
    s["start_s"] = it->second->outcome.start_s;
    s["end_s"] = it->second->outcome.end_s;
    s["ok"] = it->second->outcome.ok;
    if (!it->second->outcome.ok) s["reason"] = it->second->outcome.reason;
  }
  if (t.execution) {
    json made = json::array();
    for (const auto& c : t.execution->composites)
      made.push_back({{"id", c.id}, {"parts", c.parts}});
    p["execution"] = {{"ok", t.execution->ok},
                      {"makespan_s", t.execution->makespan_s},
                      {"sequential_s", t.execution->sequential_s},
                      {"failure", t.execution->failure},
                      {"interrupted", t.execution->interrupted},
                      {"composites", made}};
  }
  return p;
}

json execution_json(const RunResult& r) {
  json objects = json::object();
  for (const auto& o : r.objects) {
    objects[o.id] = {{"solid", vec(o.solid)}, {"wireframe", vec(o.wireframe)}, {"state", o.state}};
  }
  json composites = json::array();
  for (const auto& [id, parts] : r.composites) composites.push_back({{"id", id}, {"parts", parts}});
  return {{"makespan_s", r.makespan_s},
          {"sequential_s", r.sequential_s},
          {"objects", objects},
          {"composites", composites},
          {"sim_time_s", r.sim_time_s}};
}

json metrics_json(const RunResult& r) {
  json metrics = json::object();
  for (const auto& m : r.metrics) {
    metrics[m.name] = {{"handled", m.handled},
                       {"mailbox_high_water", m.mailbox_high_water},
                       {"failures", m.failures},
                       {"restarts", m.restarts}};
  }
  return metrics;
}

/// How the tasks ended, into `j` (the report's balance and the end message share them).
void put_task_ends(json& j, const Balance& b) {
  j["tasks_done"] = b.tasks_done;
  j["tasks_cancelled"] = b.tasks_cancelled;
  j["tasks_needing_operator"] = b.tasks_needing_operator;
  j["tasks_failed"] = b.tasks_failed;
  j["tasks_merged"] = b.tasks_merged;
  j["tasks_stopped"] = b.tasks_stopped;
}

json balance_json(const RunResult& r) {
  const auto b = balance(r);
  json j = {{"events_in", b.events_in},
            {"events_refused", r.events_refused},
            {"events_handled", b.events_handled},
            {"events_rejected", b.events_rejected},
            {"events_unaccounted", b.events_unaccounted},
            {"tasks_deduced", b.tasks_deduced}};
  put_task_ends(j, b);
  j["tasks_unaccounted"] = b.tasks_unaccounted;
  j["requests_opened"] = b.requests_opened;
  j["requests_open"] = b.requests_open;
  return j;
}

}  // namespace

nlohmann::json report_json(const RunResult& r) {
  json j;
  j["scenario"] = r.scenario;
  j["file"] = r.file;
  j["seed"] = r.seed;
  j["runtime"] = r.runtime;
  j["threads"] = r.threads;
  j["remote_robots"] = r.remote_robots;
  if (!r.remote_robots.empty()) j["drivers_over"] = r.drivers_over;
  j["trace_digest"] = actors::digest_hex(r.trace_digest);
  j["locations"] = json::object();
  for (const auto& l : r.locations) j["locations"][l.name] = vec(l.center.translation());
  j["deduced_tasks"] = deduced_json(r);
  j["requests"] = array_of(r.requests, request_json);
  j["reloads"] = array_of(r.reloads, reload_json);
  j["operator_errors"] = r.operator_errors;
  j["rejected_events"] = array_of(r.rejected, rejected_json);
  j["plans"] = array_of(r.tasks, plan_json);
  j["execution"] = execution_json(r);
  j["metrics"] = metrics_json(r);
  j["events_sent"] = r.events_sent;
  j["stopped"] = r.stopped;
  j["balance"] = balance_json(r);
  j["wall_s"] = r.wall_s;
  return j;
}

nlohmann::json end_message(const RunResult& r) {
  const auto b = balance(r);
  json j = {{"type", "end"}, {"exit_code", exit_code(r)}};
  put_task_ends(j, b);
  j["stopped"] = r.stopped;
  j["requests_open"] = b.requests_open;
  j["operator_errors"] = r.operator_errors;
  return j;
}

namespace {

void line(std::string& out, const std::string& s) { out += s + "\n"; }

void summary_deduced(std::string& out, const RunResult& r) {
  line(out, "Deduced:");
  if (r.deduced.empty()) line(out, "  nothing");
  for (const auto& t : r.deduced) {
    line(out, fmt::format("  t={:>6.1f}s  task {}  {} of {}", t.time_s, t.seq, t.action,
                          fmt::join(t.objects, ", ")));
  }
  if (!r.rejected.empty()) {
    line(out, "Rejected operator events:");
    for (const auto& e : r.rejected) {
      line(out, fmt::format("  t={:>6.1f}s  {} {} of {}: {}", e.time_s, e.operator_id, e.event,
                            e.object, e.reason));
    }
  }
}

/// A task's plan: its tree, or what it needs of the operator, or why there is none.
void summary_plan(std::string& out, const TaskRun& t) {
  if (t.plan.status == planner::Plan::Status::kPlanned) {
    std::string tree = planner::tree_text(t.plan.tree);
    for (std::size_t p = 0; (p = tree.find('\n', p)) != std::string::npos && p + 1 < tree.size();
         p += 3) {
      tree.insert(p + 1, "  ");
    }
    out += "  " + tree;
    if (!t.plan.alternatives.empty()) {
      line(out,
           fmt::format("  estimated makespan {:.1f} s; {} alternative(s), the next at {:.1f} s",
                       t.plan.makespan_s, t.plan.alternatives.size(),
                       t.plan.alternatives.front().makespan_s));
    }
  } else if (t.plan.user_request) {
    const auto& u = *t.plan.user_request;
    line(out, fmt::format("  NEEDS THE OPERATOR: {} ({} in {}, level {})", u.message, u.constraint,
                          u.pattern, u.level));
  } else {
    line(out, "  " + t.plan.failure);
  }
}

/// A task's execution: how it ended, and each robot's steps on a line in time order.
void summary_execution(std::string& out, const sim::ExecutionReport& e) {
  line(out, fmt::format("  executed: {}, makespan {:.2f} s (steps one after another: {:.2f} s)",
                        e.ok ? "ok" : "FAILED: " + e.failure, e.makespan_s, e.sequential_s));
  std::map<std::string, std::vector<const sim::ExecutionReport::Step*>> by_robot;
  for (const auto& s : e.steps) by_robot[s.robot].push_back(&s);
  for (auto& [robot, steps] : by_robot) {
    std::sort(steps.begin(), steps.end(),
              [](auto* a, auto* b) { return a->outcome.start_s < b->outcome.start_s; });
    std::string tl;
    for (const auto* s : steps) {
      tl += fmt::format(" {}[{:.1f}-{:.1f}]{}", s->primitive, s->outcome.start_s, s->outcome.end_s,
                        s->outcome.ok ? "" : "!");
    }
    line(out, fmt::format("    {:<8}{}", robot, tl));
  }
}

void summary_requests(std::string& out, const RunResult& r) {
  if (!r.requests.empty()) {
    line(out, "");
    line(out, "Operator requests:");
    for (const auto& q : r.requests) {
      line(out, fmt::format("  {} task {} {} at t={:.1f}s: {}", q.id, q.task, to_string(q.kind),
                            q.opened_at_s, q.message));
      line(out, q.open ? fmt::format("      OPEN; it accepts: {}", fmt::join(q.accepts, ", "))
                       : fmt::format("      closed at t={:.1f}s: {}", q.closed_at_s, q.closed_by));
    }
  }
  for (const auto& l : r.reloads) {
    line(out,
         fmt::format("Reload {} by {} at t={:.1f}s: {}", l.id, l.requested_by, l.requested_at_s,
                     !l.applied    ? std::string("not yet in force")
                     : l.from_task ? fmt::format("in force from task {} on", l.from_task)
                                   : std::string("in force (no task planned since)")));
  }
}

/// The final state, the balance and the time taken.
void summary_end(std::string& out, const RunResult& r) {
  line(out, "");
  line(out, "Final state:");
  for (const auto& o : r.objects) {
    line(out, fmt::format("  {:<28} solid [{:.3f}, {:.3f}, {:.3f}]  {}", o.id, o.solid.x(),
                          o.solid.y(), o.solid.z(), o.state));
  }
  const auto b = balance(r);
  line(out,
       fmt::format(
           "Events: {} taken{}: {} handled, {} rejected, {} unaccounted. Tasks: {} deduced: {} "
           "done, {} cancelled, {} wait for the operator, {} failed to plan{}, {} unaccounted.",
           b.events_in,
           r.events_refused ? fmt::format(" ({} refused, mailbox full)", r.events_refused) : "",
           b.events_handled, b.events_rejected, b.events_unaccounted, b.tasks_deduced, b.tasks_done,
           b.tasks_cancelled, b.tasks_needing_operator, b.tasks_failed,
           (b.tasks_merged ? fmt::format(", {} merged into other tasks", b.tasks_merged) : "") +
               (r.stopped ? fmt::format(", {} stopped unfinished (the session was stopped)",
                                        b.tasks_stopped)
                          : ""),
           b.tasks_unaccounted));
  if (b.requests_opened) {
    line(out, fmt::format("Operator requests: {} opened, {} still open.", b.requests_opened,
                          b.requests_open));
  }
  line(out, fmt::format("Simulated {:.1f} s in {:.2f} s of wall time; robots busy {:.1f} s (one "
                        "after another: {:.1f} s).",
                        r.sim_time_s, r.wall_s, r.makespan_s, r.sequential_s));
  for (const auto& f : r.files_written) line(out, "wrote " + f);
}

}  // namespace

std::string summary_text(const RunResult& r) {
  std::string out;
  line(out, fmt::format("scenario {} (seed {}, {} runtime{})", r.scenario, r.seed, r.runtime,
                        r.runtime == "threads" ? fmt::format(", {} threads", r.threads) : ""));
  if (!r.remote_robots.empty()) {
    line(out,
         fmt::format("robots {} driven by their drivers over {}", fmt::join(r.remote_robots, ", "),
                     r.drivers_over == "dds" ? "DDS" : "memory"));
  }
  line(out, "");
  summary_deduced(out, r);
  for (const auto& t : r.tasks) {
    line(out, "");
    line(out, fmt::format("Task {} {}: {}{}", t.task.seq, t.plan.action,
                          planner::to_string(t.plan.status),
                          t.origin.empty() ? "" : " (" + t.origin + ")"));
    if (t.attempt > 1)
      line(out, fmt::format("  attempt {}{}", t.attempt,
                            t.repairs.empty() ? "" : ", after: " + t.repairs));
    summary_plan(out, t);
    if (t.execution) summary_execution(out, *t.execution);
  }
  summary_requests(out, r);
  summary_end(out, r);
  return out;
}

}  // namespace mrs::session
