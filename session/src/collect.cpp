// Ending a session's run and collecting its result (cell.hpp).

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "cell.hpp"
#include "mrs/session/report.hpp"

namespace mrs::session {
namespace {

using namespace std::chrono_literals;

std::string state_of(const sim::Workcell& w, const std::string& id,
                     const std::vector<core::LocationSpec>& locations, bool fixed) {
  if (fixed) return "fixed";
  for (const auto& r : w.robots()) {
    if (w.held_by(r) == id) return "held by " + r;
  }
  const Eigen::Vector3d p = w.solid_pose(id).translation();
  for (const auto& l : locations) {
    if (l.contains(p)) return "on " + l.name;
  }
  return "free";
}

/// The robot steps of the run as spans on a track per robot (simulated time, a process of
/// their own), after the actors' deliveries.
void add_robot_tracks(nlohmann::json& events, const RunResult& r) {
  constexpr int kRobotsPid = 2;
  events.push_back({{"ph", "M"},
                    {"pid", kRobotsPid},
                    {"name", "process_name"},
                    {"args", {{"name", "robots (simulated time)"}}}});
  std::map<std::string, int> tid;
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    for (const auto& s : t.execution->steps) {
      auto [it, fresh] = tid.emplace(s.robot, static_cast<int>(tid.size()) + 1);
      if (fresh) {
        events.push_back({{"ph", "M"},
                          {"pid", kRobotsPid},
                          {"tid", it->second},
                          {"name", "thread_name"},
                          {"args", {{"name", s.robot}}}});
      }
      events.push_back({{"ph", "X"},
                        {"pid", kRobotsPid},
                        {"tid", it->second},
                        {"name", s.primitive},
                        {"ts", s.outcome.start_s * 1e6},
                        {"dur", std::max(1.0, (s.outcome.end_s - s.outcome.start_s) * 1e6)},
                        {"args",
                         {{"step", s.id},
                          {"task", t.task.seq},
                          {"ok", s.outcome.ok},
                          {"reason", s.outcome.reason}}}});
    }
  }
}

void write_trace(const std::string& path, const actors::ChromeTraceRecorder& rec,
                 const std::vector<actors::ActorMetrics>& metrics, const RunResult& r) {
  std::ostringstream actors_json;
  rec.write(actors_json, metrics);
  auto j = nlohmann::json::parse(actors_json.str());
  add_robot_tracks(j.is_array() ? j : j["traceEvents"], r);
  std::ofstream(path) << j.dump();
}

/// Stopped (Ctrl-C) during a live session: the work in hand gets the grace period, then the
/// runtime stops where it is; what is not finished is counted as stopped.
void stop_with_grace(Cell& c, RunResult& r) {
  const auto deadline = std::chrono::steady_clock::now() + c.o.stop_grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.state->idle.load() && c.waiting_for_drivers->load() == 0 &&
        c.pool->wait_idle(std::chrono::milliseconds(0)))
      break;
    std::this_thread::sleep_for(5ms);
  }
  if (!(c.state->idle.load() && c.pool->wait_idle(std::chrono::milliseconds(0)))) {
    spdlog::warn("stopped: the work in hand was not finished within {} ms", c.o.stop_grace.count());
    r.stopped = true;
    c.pool->shutdown({false, std::chrono::milliseconds(1000)});
  }
}

/// What the session, deduction and the workcell hold at the end.
void collect(Cell& c, RunResult& r) {
  const auto counts = c.deduction.accounting();
  r.events_dragged = counts.drags;
  r.events_traced = counts.traced;
  const auto& pol = c.state->policy;
  r.deduced = pol.deduced();
  r.rejected = c.state->rejected;
  r.tasks = pol.runs();
  r.task_states = pol.states();
  r.requests = pol.requests();
  r.reloads = pol.reloads();
  r.operator_errors = c.state->operator_errors + c.state_errors;
  r.events_sent = c.state->events_sent;
  r.events_refused = c.state->events_refused;
  r.event_sent_wall_s = c.state->event_sent_wall_s;
  const auto& w = *c.workcell;
  r.sim_time_s = w.time_s();
  for (const auto& id : w.objects()) {
    const auto box = w.bounding_box(id);
    const auto* spec = c.s.model.object(id);
    r.objects.push_back({id, w.solid_pose(id) * box.center, w.wireframe_pose(id) * box.center,
                         state_of(w, id, c.s.model.locations, spec && spec->fixed)});
    if (const auto parts = w.parts_of(id); !parts.empty()) r.composites.emplace_back(id, parts);
  }
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    r.makespan_s += t.execution->makespan_s;
    r.sequential_s += t.execution->sequential_s;
  }
  r.metrics = c.rt->metrics();
  if (c.det) {
    r.trace_digest = c.det->trace_digest();
  } else {
    const std::lock_guard lock(c.digest_mu);
    r.trace_digest = c.thread_digest.value();
  }
}

}  // namespace

void finish(Cell& c, RunResult& r) {
  constexpr double kEnd = std::numeric_limits<double>::infinity();
  c.wiring->sim.send(sim::RunUntil{kEnd});
  if (c.o.live && c.o.stop && c.o.stop->load() && c.pool) stop_with_grace(c, r);
  if (!r.stopped) {
    c.settle(kEnd);
    // A driver that goes or comes back from now on changes nothing of this session.
    for (const auto& robot : c.o.remote_robots) c.link->attach(robot, {});
    c.settle(kEnd);
  }
  collect(c, r);
  if (c.pool) c.pool->shutdown();
  if (!c.o.dot_dir.empty()) write_dot(c.s, r, c.o.dot_dir, r.files_written);
  if (!c.o.trace_file.empty()) {
    write_trace(c.o.trace_file, c.recorder, r.metrics, r);
    r.files_written.push_back(c.o.trace_file);
  }
}

}  // namespace mrs::session
