// Building the cell's actors for a session, and waiting for them (cell.hpp).

#include "cell.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "mrs/dds/driver.hpp"
#include "mrs/planner/planner_actors.hpp"
#include "mrs/sim/world_model.hpp"

namespace mrs::session {
namespace {

using namespace std::chrono_literals;

/// What the options ask that cannot be done, before anything is built.
core::Status check_options(const config::Scenario& s, const RunOptions& o) {
  for (const auto& robot : o.remote_robots) {
    if (!s.model.robot(robot)) {
      return core::Failure{
          core::Error{"there is no robot '" + robot + "' in " + s.file + " for a driver to run"}};
    }
  }
  const bool has_link = o.memory_drivers || o.drivers;
  if (!o.remote_robots.empty() && !has_link)
    return core::Failure{core::Error{"remote robots need a link to their drivers"}};
  if (o.deterministic && o.drivers && !o.remote_robots.empty()) {
    return core::Failure{core::Error{
        "robots driven over DDS need the thread-pool runtime: the deterministic runtime cannot "
        "replay what comes over a network (drop --deterministic)"}};
  }
  return core::ok();
}

/// The workcell, the planner's kinematics and deduction's task database of `s`.
core::Status build_models(Cell& c, std::uint64_t seed) {
  c.workcell = std::make_shared<sim::Workcell>(seed);
  if (auto st = sim::populate(*c.workcell, c.s.model, c.s.robot_models, c.s.home); !st) {
    return core::Failure{core::Error{"the workcell cannot be built: " + st.error().message}};
  }
  c.kinematics = config::make_kinematics(c.s, seed);
  for (const auto& [id, model] : c.s.robot_models) {
    spdlog::debug("{}: inverse kinematics {}", id, model->ik_solver_note());
  }
  std::vector<std::shared_ptr<const deduction::CompiledTaskNet>> nets;
  for (const auto& n : c.s.task_nets) {
    auto compiled = deduction::CompiledTaskNet::build(n);
    if (!compiled)
      return core::Failure{core::Error{"task net " + n.name + ": " + compiled.error().to_string()}};
    nets.push_back(*compiled);
  }
  auto db = deduction::TaskDBase::build(nets);
  if (!db) return core::Failure{core::Error{db.error().to_string()}};
  c.db = *db;
  return core::ok();
}

/// The runtime: deterministic, or a thread pool; with the trace hook the options ask for (the
/// thread pool always digests its deliveries).
void make_runtime(Cell& c, std::uint64_t seed) {
  if (c.o.deterministic) {
    c.det = std::make_unique<actors::DeterministicRuntime>(seed);
    c.rt = c.det.get();
  } else {
    c.pool = std::make_unique<actors::ThreadPoolRuntime>(
        static_cast<std::size_t>(std::max(1, c.o.threads)));
    c.rt = c.pool.get();
  }
  if (!c.o.trace_file.empty() || c.o.on_delivery || !c.det) {
    c.rt->set_trace_hook([&c](const actors::TraceEvent& e) {
      if (!c.o.trace_file.empty()) c.recorder.add(e);
      if (c.o.on_delivery) c.o.on_delivery(e);
      if (!c.det) {
        const std::lock_guard lock(c.digest_mu);
        c.thread_digest.add(e);
      }
    });
  }
}

/// The session's actor, with its state and what it is wired to.
void spawn_session(Cell& c, std::chrono::steady_clock::time_point wall0) {
  Policy::Options policy;
  policy.approval = c.o.approval;
  policy.max_attempts = std::max(1, c.o.max_attempts);
  policy.execute_rank = c.o.execute_rank;
  for (const auto& robot : c.s.model.robots) policy.robots.insert(robot.id);
  c.state = std::make_shared<SessionState>(policy);
  c.state->wall0 = wall0;
  if (!c.o.live) {
    for (const auto& cmd : c.s.commands) {
      if (!cmd.time_s) c.state->on_request.emplace(cmd.when_request, cmd.command);
    }
  }
  c.wiring = std::make_shared<SessionWiring>();
  c.wiring->scenario = &c.s;
  c.wiring->world = c.published;
  c.wiring->output = c.o.output;
  // A handler of the session that throws: a fresh instance carries on from `state` and gets the
  // message again.
  c.session = c.rt->spawn<SessionActor>(
      {.name = "session", .supervision = {.redeliver_failed = true}}, c.state, c.wiring);
}

/// The simulation, with a proxy for each robot whose driver runs elsewhere (and, over memory,
/// that driver).
void spawn_simulation(Cell& c, std::uint64_t seed) {
  sim::SimulationActor::Options so;
  so.step_s = c.s.step_s;
  so.ik_seed = seed;
  so.publish_to = c.published;
  so.realtime = c.o.realtime;
  so.speed = c.o.speed > 0 ? c.o.speed : 1.0;
  so.model = std::make_shared<const core::WorkcellModel>(c.s.model);
  std::vector<actors::Address<dds::ProxyProtocol>> proxies;
  for (const auto& robot : c.o.remote_robots) {
    proxies.push_back(c.rt->spawn<dds::DriverProxy>(
        {.name = robot + "_proxy"}, robot, c.link, actors::Sink<dds::DriverLiveliness>(c.session)));
    if (c.o.memory_drivers) {
      c.rt->spawn<dds::DriverActor>({.name = robot + "_driver"}, robot, c.s.robot_models.at(robot),
                                    c.o.memory_drivers->driver(robot));
    }
    so.drivers.emplace(robot, actors::Sink<sim::ToDriver>(proxies.back()));
  }
  so.waiting_for_drivers = c.waiting_for_drivers;
  so.reports = actors::Sink<sim::ExecutionReport>(c.session);
  so.progress = actors::Sink<sim::StepDone>(c.session);
  c.wiring->sim = c.rt->spawn<sim::SimulationActor>({.name = "simulation"}, c.workcell, so);
  for (const auto& p : proxies) p.send(dds::ConnectTwin{c.wiring->sim});
}

/// The crashes the options inject, armed on the deterministic runtime.
core::Status arm_crashes(Cell& c) {
  if (c.o.crashes.empty()) return core::ok();
  if (!c.det)
    return core::Failure{core::Error{"crashes are injected on the deterministic runtime only"}};
  const auto actors = c.rt->metrics();
  for (const auto& crash : c.o.crashes) {
    auto it = std::find_if(actors.begin(), actors.end(),
                           [&](const auto& m) { return m.name == crash.actor; });
    if (it == actors.end()) {
      std::string names;
      for (const auto& m : actors) names += (names.empty() ? "" : ", ") + m.name;
      return core::Failure{core::Error{std::string(kNoSuchActor) + " '" + crash.actor +
                                       "' to crash; the actors are: " + names}};
    }
    c.det->crash_actor(it->id, crash.nth_message);
  }
  return core::ok();
}

/// Waits for a driver of each remote robot, up to the options' wait.
core::Status wait_for_drivers(Cell& c) {
  if (c.o.remote_robots.empty()) return core::ok();
  const std::vector<std::string> remote(c.o.remote_robots.begin(), c.o.remote_robots.end());
  spdlog::info("waiting for the drivers of {}", fmt::join(remote, ", "));
  if (const auto missing = c.link->wait_for(remote, c.o.driver_wait); !missing.empty()) {
    if (c.pool) c.pool->shutdown();
    return core::Failure{core::Error{fmt::format(
        "no driver for {} within {:g} s (start one per robot, on the session's --domain: mrs "
        "robot {} --robot ROBOT)",
        fmt::join(missing, ", "), std::chrono::duration<double>(c.o.driver_wait).count(),
        c.s.file)}};
  }
  return core::ok();
}

}  // namespace

core::Result<std::unique_ptr<Cell>> build_cell(const config::Scenario& s, const RunOptions& o,
                                               std::chrono::steady_clock::time_point wall0,
                                               RunResult& r) {
  r.scenario = s.name;
  r.file = s.file;
  r.seed = o.seed.value_or(s.seed);
  r.runtime = o.deterministic ? "deterministic" : "threads";
  r.threads = o.deterministic ? 1 : o.threads;
  r.locations = s.model.locations;
  r.remote_robots = {o.remote_robots.begin(), o.remote_robots.end()};
  if (!r.remote_robots.empty()) r.drivers_over = o.memory_drivers ? "memory" : "dds";
  if (auto st = check_options(s, o); !st) return core::Failure{st.error()};

  auto c = std::make_unique<Cell>(s, o);
  c->link = o.memory_drivers ? o.memory_drivers->session() : o.drivers;
  if (auto st = build_models(*c, r.seed); !st) return core::Failure{st.error()};
  make_runtime(*c, r.seed);
  c->published = o.world ? o.world : std::make_shared<sim::PublishedWorld>();
  c->waiting_for_drivers = std::make_shared<std::atomic<int>>(0);
  spawn_session(*c, wall0);
  spawn_simulation(*c, r.seed);
  auto planner = spawn_planner(*c->rt, s.patterns, *c->kinematics, o.solver, c->session);
  c->wiring->planner = planner.controller;
  c->wiring->patterns = planner.patterns;
  c->deduction = deduction::spawn_deduction(*c->rt, c->db, c->published, c->session, c->session,
                                            o.detector_mailbox, o.max_in_flight, c->session);
  c->wiring->detector = c->deduction.detector;
  c->wiring->manager = c->deduction.manager;
  c->wiring->admission = c->deduction.admission;
  if (auto st = arm_crashes(*c); !st) return core::Failure{st.error()};
  if (auto st = wait_for_drivers(*c); !st) return core::Failure{st.error()};
  for (const auto& obj : s.model.objects)
    c->deduction.detector.send(core::ObjectCreated{obj.id, obj.kind, false, {}});
  c->settle(0);
  return c;
}

void Cell::settle(double until) {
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
    if (std::isfinite(until) ? published->current()->time_s() >= until - 1e-6 : state->idle.load())
      return;
    std::this_thread::sleep_for(1ms);
  }
}

void Cell::to_session(OperatorMessage m) {
  // Physical events enter deduction's admission control here, at the edge, as they come.
  if (auto* e = std::get_if<OperatorEvent>(&m)) {
    if (!deduction.admission->try_enter()) {
      if (state->events_refused++ == 0) {
        spdlog::warn("t={:.1f}s deduction is full (admission limit): events are refused",
                     published->current()->time_s());
      }
      if (o.output) {
        o.output(error_message(ProtocolError{"deduction is full: the event was refused", e->ref}));
      }
      return;
    }
    e->admitted = true;
  }
  session.send(FromOperator{std::move(m)});
}

void Cell::run_until(double until) {
  wiring->sim.send(sim::RunUntil{until});
  settle(until);
}

}  // namespace mrs::session
