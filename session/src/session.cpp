#include "mrs/session/session.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/actors/trace.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/planner/planner_actors.hpp"
#include "mrs/session/report.hpp"
#include "mrs/sim/world_model.hpp"
#include "mrs/sim/world_snapshot.hpp"
#include "session_actor.hpp"

namespace mrs::session {
namespace {

using namespace std::chrono_literals;

void apply_fault(const config::FaultEvent& fault,
                 const actors::Address<sim::SimulationProtocol>& sim, double t) {
  if (fault.kind == "moved_by_hand") {
    spdlog::warn("t={:.1f}s fault: {} is moved by hand", t, fault.object);
    sim.send(sim::MoveByHand{fault.object, fault.to});
  } else if (fault.kind == "grasp_fails") {
    spdlog::info("t={:.1f}s fault armed: the next grasp of {} fails", t, fault.object);
    sim.send(sim::InjectFault{"", 0, fault.object});
  } else if (fault.after_steps > 0) {
    spdlog::info("fault armed: {} becomes unavailable after {} completed steps", fault.robot,
                 fault.after_steps);
    sim.send(sim::InjectFault{fault.robot, fault.after_steps, ""});
  } else {
    spdlog::warn("t={:.1f}s fault: {} becomes unavailable", t, fault.robot);
    sim.send(sim::SetAvailable{fault.robot, false});
  }
}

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

void write_trace(const std::string& path, const actors::ChromeTraceRecorder& rec,
                 const std::vector<actors::ActorMetrics>& metrics, const RunResult& r) {
  // Actor deliveries from the recorder, then robot steps as spans on a track per robot (in
  // simulated time, as a process of their own).
  std::ostringstream actors_json;
  rec.write(actors_json, metrics);
  auto j = nlohmann::json::parse(actors_json.str());
  auto& events = j.is_array() ? j : j["traceEvents"];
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
  std::ofstream(path) << j.dump();
}

}  // namespace

core::Result<RunResult> run(const config::Scenario& s, const RunOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunResult r;
  r.scenario = s.name;
  r.file = s.file;
  r.seed = o.seed.value_or(s.seed);
  r.runtime = o.deterministic ? "deterministic" : "threads";
  r.threads = o.deterministic ? 1 : o.threads;
  r.locations = s.model.locations;

  for (const auto& robot : o.remote_robots) {
    if (!s.model.robot(robot)) {
      return core::Failure{
          core::Error{"there is no robot '" + robot + "' in " + s.file + " for a driver to run"}};
    }
  }
  auto link = o.memory_drivers ? o.memory_drivers->session() : o.drivers;
  r.remote_robots = {o.remote_robots.begin(), o.remote_robots.end()};
  if (!r.remote_robots.empty()) r.drivers_over = o.memory_drivers ? "memory" : "dds";
  if (!o.remote_robots.empty() && !link)
    return core::Failure{core::Error{"remote robots need a link to their drivers"}};
  if (o.deterministic && o.drivers && !o.remote_robots.empty()) {
    return core::Failure{core::Error{
        "robots driven over DDS need the thread-pool runtime: the deterministic runtime cannot "
        "replay what comes over a network (drop --deterministic)"}};
  }
  auto workcell = std::make_shared<sim::Workcell>(r.seed);
  if (auto st = sim::populate(*workcell, s.model, s.robot_models, s.home); !st) {
    return core::Failure{core::Error{"the workcell cannot be built: " + st.error().message}};
  }
  auto kinematics = config::make_kinematics(s, r.seed);
  for (const auto& [id, model] : s.robot_models) {
    spdlog::debug("{}: inverse kinematics {}", id, model->ik_solver_note());
  }
  std::vector<std::shared_ptr<const deduction::CompiledTaskNet>> nets;
  for (const auto& n : s.task_nets) {
    auto c = deduction::CompiledTaskNet::build(n);
    if (!c) return core::Failure{core::Error{"task net " + n.name + ": " + c.error().to_string()}};
    nets.push_back(*c);
  }
  auto db = deduction::TaskDBase::build(nets);
  if (!db) return core::Failure{core::Error{db.error().to_string()}};

  // Declared before the runtimes: their destructors still deliver (stop messages) to the hook.
  actors::ChromeTraceRecorder recorder;
  std::mutex digest_mu;
  actors::TraceDigest thread_digest;
  std::unique_ptr<actors::DeterministicRuntime> det;
  std::unique_ptr<actors::ThreadPoolRuntime> pool;
  actors::Runtime* rt = nullptr;
  if (o.deterministic) {
    det = std::make_unique<actors::DeterministicRuntime>(r.seed);
    rt = det.get();
  } else {
    pool = std::make_unique<actors::ThreadPoolRuntime>(
        static_cast<std::size_t>(std::max(1, o.threads)));
    rt = pool.get();
  }
  if (!o.trace_file.empty() || o.on_delivery || !det) {
    rt->set_trace_hook([&](const actors::TraceEvent& e) {
      if (!o.trace_file.empty()) recorder.add(e);
      if (o.on_delivery) o.on_delivery(e);
      if (!det) {
        std::lock_guard lock(digest_mu);
        thread_digest.add(e);
      }
    });
  }

  auto published = o.world ? o.world : std::make_shared<sim::PublishedWorld>();
  auto waiting_for_drivers = std::make_shared<std::atomic<int>>(0);
  sim::SimulationActor::Options sim_options;
  sim_options.step_s = s.step_s;
  sim_options.ik_seed = r.seed;
  sim_options.publish_to = published;
  sim_options.realtime = o.realtime;
  sim_options.speed = o.speed > 0 ? o.speed : 1.0;
  sim_options.model = std::make_shared<const core::WorkcellModel>(s.model);
  Policy::Options policy;
  policy.approval = o.approval;
  policy.max_attempts = std::max(1, o.max_attempts);
  policy.execute_rank = o.execute_rank;
  for (const auto& robot : s.model.robots) policy.robots.insert(robot.id);
  auto state = std::make_shared<SessionState>(policy);
  state->wall0 = wall0;
  if (!o.live) {
    for (const auto& c : s.commands) {
      if (!c.time_s) state->on_request.emplace(c.when_request, c.command);
    }
  }
  auto wiring = std::make_shared<SessionWiring>();
  wiring->scenario = &s;
  wiring->world = published;
  wiring->output = o.output;
  // A handler of the session that throws: a fresh instance carries on from `state` and gets the
  // message again.
  auto session = rt->spawn<SessionActor>(
      {.name = "session", .supervision = {.redeliver_failed = true}}, state, wiring);
  // Robots whose drivers run elsewhere: a proxy each, through which the simulation drives them.
  std::vector<actors::Address<dds::ProxyProtocol>> proxies;
  for (const auto& robot : o.remote_robots) {
    proxies.push_back(rt->spawn<dds::DriverProxy>({.name = robot + "_proxy"}, robot, link,
                                                  actors::Sink<dds::DriverLiveliness>(session)));
    if (o.memory_drivers) {
      rt->spawn<dds::DriverActor>({.name = robot + "_driver"}, robot, s.robot_models.at(robot),
                                  o.memory_drivers->driver(robot));
    }
    sim_options.drivers.emplace(robot, actors::Sink<sim::ToDriver>(proxies.back()));
  }
  sim_options.waiting_for_drivers = waiting_for_drivers;
  sim_options.reports = actors::Sink<sim::ExecutionReport>(session);
  sim_options.progress = actors::Sink<sim::StepDone>(session);
  wiring->sim = rt->spawn<sim::SimulationActor>({.name = "simulation"}, workcell, sim_options);
  for (const auto& p : proxies) p.send(dds::ConnectTwin{wiring->sim});
  auto planner = spawn_planner(*rt, s.patterns, *kinematics, o.solver, session);
  wiring->planner = planner.controller;
  wiring->patterns = planner.patterns;
  const auto deduction = deduction::spawn_deduction(*rt, *db, published, session, session,
                                                    o.detector_mailbox, o.max_in_flight);
  wiring->detector = deduction.detector;
  wiring->manager = deduction.manager;
  wiring->admission = deduction.admission;
  if (!o.crashes.empty()) {
    if (!det)
      return core::Failure{core::Error{"crashes are injected on the deterministic runtime only"}};
    const auto actors = rt->metrics();
    for (const auto& c : o.crashes) {
      auto it = std::find_if(actors.begin(), actors.end(),
                             [&](const auto& m) { return m.name == c.actor; });
      if (it == actors.end()) {
        std::string names;
        for (const auto& m : actors) names += (names.empty() ? "" : ", ") + m.name;
        return core::Failure{core::Error{std::string(kNoSuchActor) + " '" + c.actor +
                                         "' to crash; the actors are: " + names}};
      }
      det->crash_actor(it->id, c.nth_message);
    }
  }

  auto settle = [&](double until) {
    if (det) {
      det->run_until_idle();
      return;
    }
    // Paced simulation waits on timers, which do not count as work: wait for the clock (an
    // event's time) or for the robots to finish (the end).
    for (;;) {
      pool->wait_idle(std::chrono::milliseconds(600'000));
      // The actors are idle while the world waits for a driver's report over the network. A
      // report that came meanwhile makes the runtime busy before it clears the flag: the
      // flag read clear and the runtime idle after it mean the world waits for nothing.
      if (waiting_for_drivers->load() != 0 ||
          (link && !pool->wait_idle(std::chrono::milliseconds(0)))) {
        std::this_thread::sleep_for(100us);
        continue;
      }
      if (!o.realtime) return;
      if (std::isfinite(until) ? published->current()->time_s() >= until - 1e-6
                               : state->idle.load())
        return;
      std::this_thread::sleep_for(1ms);
    }
  };
  if (!o.remote_robots.empty()) {
    const std::vector<std::string> remote(o.remote_robots.begin(), o.remote_robots.end());
    spdlog::info("waiting for the drivers of {}", fmt::join(remote, ", "));
    if (const auto missing = link->wait_for(remote, o.driver_wait); !missing.empty()) {
      if (pool) pool->shutdown();
      return core::Failure{core::Error{fmt::format(
          "no driver for {} within {:g} s (start one per robot, on the session's --domain: mrs "
          "robot {} --robot ROBOT)",
          fmt::join(missing, ", "), std::chrono::duration<double>(o.driver_wait).count(), s.file)}};
    }
  }
  for (const auto& obj : s.model.objects)
    deduction.detector.send(core::ObjectCreated{obj.id, obj.kind, false, {}});
  settle(0);

  std::uint64_t state_errors = 0;  // messages the live source could not read
  // Physical events enter deduction's admission control here, at the edge, as they come.
  auto to_session = [&](OperatorMessage m) {
    if (auto* e = std::get_if<OperatorEvent>(&m)) {
      if (!deduction.admission->try_enter()) {
        if (state->events_refused++ == 0) {
          spdlog::warn("t={:.1f}s deduction is full (admission limit): events are refused",
                       published->current()->time_s());
        }
        if (o.output) {
          o.output(
              error_message(ProtocolError{"deduction is full: the event was refused", e->ref}));
        }
        return;
      }
      e->admitted = true;
    }
    session.send(FromOperator{std::move(m)});
  };
  if (o.live) {
    // A live operator: time runs while anything moves; each message is taken as it comes (on
    // the deterministic runtime, with the runtime idle after each, so a recorded session
    // replays the same). At the end of the input the work in hand is finished.
    std::size_t timed_faults = 0;
    for (const auto& fault : s.faults) {
      if (fault.time_s == 0) {
        apply_fault(fault, wiring->sim, 0);
      } else {
        ++timed_faults;
      }
    }
    if (!s.script.empty() || !s.commands.empty() || timed_faults > 0) {
      spdlog::warn(
          "a live operator: the scenario's {} script event(s), {} command(s) and {} timed "
          "fault(s) are not played",
          s.script.size(), s.commands.size(), timed_faults);
    }
    wiring->sim.send(sim::RunUntil{std::numeric_limits<double>::infinity()});
    settle(0);
    while (auto item = o.live->next()) {
      if (item->error) {
        ++state_errors;
        if (o.output) o.output(error_message(*item->error, item->line));
        continue;
      }
      to_session(std::move(*item->message));
      if (det) det->run_until_idle();
    }
  } else {
    // The script: its physical events, commands and faults, each at its time.
    const auto& script = s.script;
    std::vector<const config::ScriptCommand*> timed;
    for (const auto& c : s.commands) {
      if (c.time_s) timed.push_back(&c);
    }
    std::size_t i = 0, f = 0, k = 0;
    constexpr double kNone = std::numeric_limits<double>::infinity();
    while (i < script.size() || f < s.faults.size() || k < timed.size()) {
      const double t = std::min({i < script.size() ? script[i].time_s : kNone,
                                 f < s.faults.size() ? s.faults[f].time_s : kNone,
                                 k < timed.size() ? *timed[k]->time_s : kNone});
      wiring->sim.send(sim::RunUntil{t});
      settle(t);
      for (; f < s.faults.size() && s.faults[f].time_s == t; ++f) {
        apply_fault(s.faults[f], wiring->sim, t);
        settle(t);
      }
      for (; k < timed.size() && *timed[k]->time_s == t; ++k) {
        spdlog::info("t={:.1f}s {}: {}", t, timed[k]->command.operator_id,
                     core::to_string(timed[k]->command.kind()));
        to_session(timed[k]->command);
        if (!o.bursts) settle(t);
      }
      for (; i < script.size() && script[i].time_s == t; ++i) {
        to_session(OperatorEvent{script[i], "", false});
        if (!o.bursts) settle(t);
      }
      settle(t);
    }
  }
  wiring->sim.send(sim::RunUntil{std::numeric_limits<double>::infinity()});
  if (o.live && o.stop && o.stop->load() && pool) {
    // Stopped (Ctrl-C): the work in hand gets the grace period, then the runtime stops where
    // it is; what is not finished is counted as stopped.
    const auto deadline = std::chrono::steady_clock::now() + o.stop_grace;
    while (std::chrono::steady_clock::now() < deadline) {
      if (state->idle.load() && waiting_for_drivers->load() == 0 &&
          pool->wait_idle(std::chrono::milliseconds(0)))
        break;
      std::this_thread::sleep_for(5ms);
    }
    if (!(state->idle.load() && pool->wait_idle(std::chrono::milliseconds(0)))) {
      spdlog::warn("stopped: the work in hand was not finished within {} ms", o.stop_grace.count());
      r.stopped = true;
      pool->shutdown({false, std::chrono::milliseconds(1000)});
    }
  }
  if (!r.stopped) {
    settle(std::numeric_limits<double>::infinity());
    // A driver that goes or comes back from now on changes nothing of this session.
    for (const auto& robot : o.remote_robots) link->attach(robot, {});
    settle(std::numeric_limits<double>::infinity());
  }

  // Everything has stopped: collect.
  const auto counts = deduction.accounting();
  r.events_dragged = counts.drags;
  r.events_traced = counts.traced;
  const auto& pol = state->policy;
  r.deduced = pol.deduced();
  r.rejected = state->rejected;
  r.tasks = pol.runs();
  r.task_states = pol.states();
  r.requests = pol.requests();
  r.reloads = pol.reloads();
  r.operator_errors = state->operator_errors + state_errors;
  r.events_sent = state->events_sent;
  r.events_refused = state->events_refused;
  r.event_sent_wall_s = state->event_sent_wall_s;
  r.sim_time_s = workcell->time_s();
  for (const auto& id : workcell->objects()) {
    const auto box = workcell->bounding_box(id);
    r.objects.push_back({id, workcell->solid_pose(id) * box.center,
                         workcell->wireframe_pose(id) * box.center,
                         state_of(*workcell, id, s.model.locations,
                                  s.model.object(id) && s.model.object(id)->fixed)});
    if (const auto parts = workcell->parts_of(id); !parts.empty())
      r.composites.emplace_back(id, parts);
  }
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    r.makespan_s += t.execution->makespan_s;
    r.sequential_s += t.execution->sequential_s;
  }
  r.metrics = rt->metrics();
  if (det) {
    r.trace_digest = det->trace_digest();
  } else {
    std::lock_guard lock(digest_mu);
    r.trace_digest = thread_digest.value();
  }
  if (pool) pool->shutdown();
  if (!o.dot_dir.empty()) write_dot(s, r, o.dot_dir, r.files_written);
  if (!o.trace_file.empty()) {
    write_trace(o.trace_file, recorder, r.metrics, r);
    r.files_written.push_back(o.trace_file);
  }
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
