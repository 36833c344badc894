#include "runner.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/actors/trace.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/deduction/dot.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/planner/planner_actors.hpp"
#include "mrs/sim/world_model.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::app {
namespace {

using namespace std::chrono_literals;

sim::Primitive::Kind primitive_kind(planner::StepKind k) {
  switch (k) {
    case planner::StepKind::kMoveTo:
      return sim::Primitive::Kind::kMoveTo;
    case planner::StepKind::kGrasp:
      return sim::Primitive::Kind::kGrasp;
    case planner::StepKind::kRelease:
      return sim::Primitive::Kind::kRelease;
    case planner::StepKind::kHold:
      return sim::Primitive::Kind::kHold;
    case planner::StepKind::kWeld:
      return sim::Primitive::Kind::kWeld;
  }
  return sim::Primitive::Kind::kHold;
}

std::vector<sim::PlanStep> to_sim(const planner::Plan& plan) {
  std::vector<sim::PlanStep> out;
  for (const auto& s : plan.steps) {
    sim::Primitive p;
    p.kind = primitive_kind(s.kind);
    p.object = s.object;
    p.target = s.target;
    p.other = s.other;
    p.composite = s.composite;
    p.duration_s = s.duration_s;
    out.push_back({s.id, s.robot, std::move(p), s.after});
  }
  return out;
}

/// What the run collects; written by the coordinator, read by the driver when the runtime is idle.
struct Log {
  std::vector<core::TaskDescription> deduced;
  std::vector<core::RejectedEvent> rejected;
  std::vector<TaskRun> tasks;
  /// No task waiting, none being planned or executed (read by the driver while pacing).
  std::atomic<bool> idle{true};
  std::chrono::steady_clock::time_point wall0;
};

using CoordinatorProtocol = std::variant<core::TaskDescription, core::RejectedEvent,
                                         planner::PlanReady, sim::ExecutionReport>;

/// Glue between the components: plans each deduced task against a description of the physical
/// workcell, executes each plan, and announces the composites a weld made to deduction.
///
/// Tasks run side by side when they can: a task is planned once no task before it that names
/// one of its objects is still waiting, and no plan under way holds one of them; the robots
/// that execute other plans are described to the planner as unavailable. A plan that comes
/// back without a way (or one that needs a robot another plan took meanwhile) waits for the
/// next plan to end and is made again; one made while no robot was taken is final. So each
/// object's tasks keep the order they were deduced in, and a task waits only for robots.
class Coordinator : public actors::Actor<CoordinatorProtocol> {
 public:
  struct Wiring {
    actors::Address<sim::SimulationProtocol> sim;
    actors::Address<sim::ExecutiveProtocol> executive;
    actors::Address<planner::ControllerProtocol> planner;
    actors::Address<deduction::DetectorProtocol> detector;
    std::shared_ptr<const sim::PublishedWorld> world;  ///< for the simulated time of a description
  };
  Coordinator(std::shared_ptr<Log> log, std::shared_ptr<Wiring> wiring)
      : log_(std::move(log)), wiring_(std::move(wiring)) {}

  void on(core::TaskDescription t) {
    spdlog::info("t={:.1f}s deduced {} of {} (task {})", t.time_s, t.action,
                 fmt::join(t.objects, ", "), t.seq);
    log_->deduced.push_back(t);
    waiting_.push_back(Pending{std::move(t), 1, "", next_order_++, kNever, {}});
    pump();
  }
  void on(core::RejectedEvent r) {
    spdlog::debug("rejection recorded: {} of {} at t={:.1f}s", r.event, r.object, r.time_s);
    log_->rejected.push_back(std::move(r));
  }
  /// Plans are applied in the order of their tasks, not as they arrive (planners run side by
  /// side): the same cell gives the same plans on any runtime and seed.
  void on(planner::PlanReady r) {
    if (!planning_.count(r.task.seq))
      return;  // not asked for (the planner answers each request once)
    const auto seq = r.task.seq;
    ready_.emplace(seq, std::move(r));
    for (;;) {
      const auto first = std::min_element(
          planning_.begin(), planning_.end(),
          [](const auto& a, const auto& b) { return a.second.order < b.second.order; });
      if (first == planning_.end()) return;
      auto it = ready_.find(first->first);
      if (it == ready_.end()) return;  // the earliest task's plan is still being made
      auto next = std::move(it->second);
      ready_.erase(it);
      apply(std::move(next));
    }
  }
  /// Reports are gathered until the simulation is quiescent (every report of this instant
  /// has come), then handled in plan order.
  void on(sim::ExecutionReport e) {
    reports_.push_back(std::move(e));
    if (syncing_) return;
    syncing_ = true;
    request(wiring_->sim, sim::Quiescent{}, actors::Duration{10min}, [this](actors::Reply<double>) {
      syncing_ = false;
      auto batch = std::exchange(reports_, {});
      std::sort(batch.begin(), batch.end(),
                [](const auto& a, const auto& b) { return a.plan < b.plan; });
      for (auto& report : batch) handle(std::move(report));
      pump();
      // The holds the executive took when those plans ended (after pump's own: same sender).
      for (std::size_t i = 0; i < batch.size(); ++i) wiring_->sim.send(sim::Hold{false});
    });
  }

 private:
  void apply(planner::PlanReady r) {
    auto node = planning_.extract(r.task.seq);
    Pending pending = std::move(node.mapped());
    for (const auto& o : pending.task.objects) release(objects_, o);
    const auto& p = r.plan;
    const bool planned = p.status == planner::Plan::Status::kPlanned;
    // What executing the plan takes: its robots, the task's objects and every object it moves.
    std::set<std::string> robots, objects(pending.task.objects.begin(), pending.task.objects.end());
    for (const auto& s : p.steps) {
      robots.insert(s.robot);
      for (const auto* o : {&s.object, &s.other}) {
        if (!o->empty()) objects.insert(*o);
      }
    }
    // Robots or objects taken by plans that started while this one was made.
    const bool clash =
        planned && (std::any_of(robots.begin(), robots.end(),
                                [&](const auto& x) { return robots_.count(x) > 0; }) ||
                    std::any_of(objects.begin(), objects.end(),
                                [&](const auto& x) { return objects_.count(x) > 0; }));
    if (clash || (!planned && !pending.robots_taken.empty())) {
      spdlog::debug("task {} waits: {}", pending.task.seq,
                    clash ? "another plan took its robots"
                          : "planned while robots were taken: " +
                                fmt::format("{}", fmt::join(pending.robots_taken, ", ")));
      pending.deferred_at = clash ? kNever : pending.generation;
      pending.robots_taken.clear();
      requeue(std::move(pending));
      pump();
      wiring_->sim.send(
          sim::Hold{false});  // this plan's hold (after pump's own holds: same sender)
      return;
    }
    TaskRun run{r.task,          std::move(r.plan), std::nullopt, pending.described_at_s,
                pending.attempt, pending.repairs};
    run.ready_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - log_->wall0).count();
    const auto& plan = run.plan;
    if (planned) {
      spdlog::info("planned {} (task {}) with {}: {} steps, estimated makespan {:.1f} s",
                   plan.action, plan.task_seq, plan.pattern, plan.steps.size(), plan.makespan_s);
      const std::uint64_t id = next_plan_++;
      Executing e{log_->tasks.size(), std::move(pending), std::move(robots), std::move(objects)};
      for (const auto& rb : e.robots) take(robots_, rb);
      for (const auto& o : e.objects) take(objects_, o);
      wiring_->executive.send(sim::ExecutePlan{to_sim(plan), true, id});  // it gives the hold back
      executing_.emplace(id, std::move(e));
      log_->tasks.push_back(std::move(run));
      update_idle();
      return;
    }
    if (plan.user_request) {
      spdlog::warn("{} (task {}) needs the operator: {} [{}]", plan.action, plan.task_seq,
                   plan.user_request->message, plan.user_request->constraint);
    } else {
      spdlog::warn("{} (task {}) cannot be planned: {}", plan.action, plan.task_seq, plan.failure);
    }
    log_->tasks.push_back(std::move(run));
    pump();
    wiring_->sim.send(sim::Hold{false});
  }
  void handle(sim::ExecutionReport e) {
    auto node = executing_.extract(e.plan);
    if (node.empty()) return;
    Executing done = std::move(node.mapped());
    for (const auto& rb : done.robots) release(robots_, rb);
    for (const auto& o : done.objects) release(objects_, o);
    ++generation_;  // robots were given back: waiting tasks may now find a way
    auto& run = log_->tasks[done.task_index];
    if (e.ok) {
      spdlog::info("executed task {}: makespan {:.2f} s, {} steps", run.task.seq, e.makespan_s,
                   e.steps.size());
    } else {
      spdlog::warn("execution of task {} failed: {}", run.task.seq, e.failure);
      // Repair: plan the task again from the state the failure left, with the same rules (a
      // part already in place is not moved again, an unavailable robot is not chosen). It
      // keeps its place among the tasks of its objects.
      if (run.attempt < kMaxAttempts) {
        spdlog::info("repairing task {} (attempt {})", run.task.seq, run.attempt + 1);
        requeue(Pending{run.task, run.attempt + 1, e.failure, done.pending.order, kNever, {}});
      }
    }
    // A weld made a composite: deduction starts tracking it.
    for (const auto& s : e.steps) {
      if (!s.outcome.ok) continue;
      for (const auto& ps : run.plan.steps) {
        if (ps.id == s.id && ps.kind == planner::StepKind::kWeld) {
          wiring_->detector.send(
              core::ObjectCreated{ps.composite, "composite", true, {ps.object, ps.other}});
        }
      }
    }
    run.execution = std::move(e);
  }

  static constexpr std::uint64_t kNever = ~std::uint64_t{0};
  struct Pending {
    core::TaskDescription task;
    int attempt = 1;
    std::string repairs;                    ///< the failure this attempt repairs
    std::uint64_t order = 0;                ///< place among the tasks (a repair keeps its task's)
    std::uint64_t deferred_at = kNever;     ///< waits until a plan ends after this generation
    std::vector<std::string> robots_taken;  ///< by other plans when it was described
    std::uint64_t generation = 0;           ///< of the description it was planned against
    double described_at_s = 0;              ///< simulated time of that description
  };
  struct Executing {
    std::size_t task_index;  ///< in log_->tasks
    Pending pending;
    std::set<std::string> robots, objects;
  };
  using Counts = std::map<std::string, int>;
  static void take(Counts& c, const std::string& k) { ++c[k]; }
  static void release(Counts& c, const std::string& k) {
    if (auto it = c.find(k); it != c.end() && --it->second == 0) c.erase(it);
  }

  /// Back among the waiting tasks, in its place.
  void requeue(Pending p) {
    const auto at =
        std::upper_bound(waiting_.begin(), waiting_.end(), p.order,
                         [](std::uint64_t order, const Pending& x) { return order < x.order; });
    waiting_.insert(at, std::move(p));
  }

  void update_idle() {
    log_->idle.store(waiting_.empty() && planning_.empty() && executing_.empty());
  }

  /// Starts planning every waiting task that may be planned now.
  void pump() {
    std::set<std::string> behind;  // objects of tasks still waiting: later tasks of them wait too
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      const auto& objs = it->task.objects;
      const bool blocked = it->deferred_at == generation_ || planning_.count(it->task.seq) ||
                           std::any_of(objs.begin(), objs.end(), [&](const std::string& o) {
                             return objects_.count(o) || behind.count(o);
                           });
      if (blocked) {
        behind.insert(objs.begin(), objs.end());
        ++it;
        continue;
      }
      Pending p = std::move(*it);
      it = waiting_.erase(it);
      start_planning(std::move(p));
    }
    update_idle();
  }

  void start_planning(Pending p) {
    for (const auto& o : p.task.objects) take(objects_, o);
    for (const auto& [rb, n] : robots_) p.robots_taken.push_back(rb);
    p.generation = generation_;
    auto task = p.task;
    planning_.emplace(task.seq, std::move(p));
    // Simulated time stands still while the plan is made (before the Describe, same sender).
    wiring_->sim.send(sim::Hold{true});
    request(wiring_->sim, sim::Describe{}, actors::Duration{10min},
            [this, task](actors::Reply<core::WorkcellModel> m) mutable {
              auto it = planning_.find(task.seq);
              if (it == planning_.end()) return;
              if (!m) {
                planner::Plan failed;
                failed.action = task.action;
                failed.failure = "the workcell could not be described: " + m.error().message;
                it->second.robots_taken.clear();  // final: it would fail again
                on(planner::PlanReady{std::move(task), std::move(failed)});
                return;
              }
              // Robots executing other plans are not free for this one.
              for (auto& r : m->robots) {
                if (robots_.count(r.id)) r.available = false;
              }
              it->second.robots_taken.clear();
              for (const auto& r : m->robots) {
                if (robots_.count(r.id)) it->second.robots_taken.push_back(r.id);
              }
              // Time stands still (the hold), so the last published instant is the description's.
              it->second.described_at_s = wiring_->world->current()->time_s();
              wiring_->planner.send(planner::PlanTask{
                  std::move(task), std::make_shared<const core::WorkcellModel>(std::move(*m))});
            });
  }

  std::shared_ptr<Log> log_;
  std::shared_ptr<Wiring> wiring_;
  static constexpr int kMaxAttempts = 3;
  std::deque<Pending> waiting_;                        // by order
  std::map<std::uint64_t, Pending> planning_;          // by task seq
  std::map<std::uint64_t, Executing> executing_;       // by plan id
  std::map<std::uint64_t, planner::PlanReady> ready_;  // plans arrived before an earlier task's
  std::vector<sim::ExecutionReport> reports_;          // waiting for the simulation's quiescence
  bool syncing_ = false;
  Counts robots_, objects_;  // taken by plans being made or executed
  std::uint64_t next_order_ = 0, next_plan_ = 1, generation_ = 0;
};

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

  auto workcell = std::make_shared<sim::Workcell>(r.seed);
  if (auto st = sim::populate(*workcell, s.model, s.robot_models, s.home); !st) {
    return core::Failure{core::Error{"the workcell cannot be built: " + st.error().message}};
  }
  auto kinematics = config::make_kinematics(s);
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
  if (!o.trace_file.empty()) {
    rt->set_trace_hook([&](const actors::TraceEvent& e) {
      recorder.add(e);
      if (!det) {
        std::lock_guard lock(digest_mu);
        thread_digest.add(e);
      }
    });
  } else if (!det) {
    rt->set_trace_hook([&](const actors::TraceEvent& e) {
      std::lock_guard lock(digest_mu);
      thread_digest.add(e);
    });
  }

  auto published = std::make_shared<sim::PublishedWorld>();
  sim::SimulationActor::Options sim_options;
  sim_options.step_s = s.step_s;
  sim_options.ik_seed = r.seed;
  sim_options.publish_to = published;
  sim_options.realtime = o.realtime;
  sim_options.model = std::make_shared<const core::WorkcellModel>(s.model);
  auto log = std::make_shared<Log>();
  log->wall0 = wall0;
  auto wiring = std::make_shared<Coordinator::Wiring>();
  auto coordinator = rt->spawn<Coordinator>({.name = "coordinator"}, log, wiring);
  wiring->world = published;
  wiring->sim = rt->spawn<sim::SimulationActor>({.name = "simulation"}, workcell, sim_options);
  std::unordered_map<std::string, actors::Address<sim::RobotProtocol>> robots;
  for (const auto& robot : s.model.robots) {
    robots[robot.id] = rt->spawn<sim::RobotActor>({.name = robot.id}, robot.id, wiring->sim);
  }
  wiring->executive = rt->spawn<sim::ExecutiveActor>(
      {.name = "executive"}, robots, wiring->sim, actors::Sink<sim::ExecutionReport>(coordinator));
  wiring->planner = spawn_planner(*rt, s.patterns, *kinematics, o.solver, coordinator).controller;
  const auto deduction = deduction::spawn_deduction(*rt, *db, published, coordinator, coordinator,
                                                    o.detector_mailbox, o.max_in_flight);
  wiring->detector = deduction.detector;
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
      if (!o.realtime) return;
      if (std::isfinite(until) ? published->current()->time_s() >= until - 1e-6 : log->idle.load())
        return;
      std::this_thread::sleep_for(1ms);
    }
  };
  for (const auto& obj : s.model.objects)
    deduction.detector.send(core::ObjectCreated{obj.id, obj.kind, false, {}});
  settle(0);

  std::map<std::string, Eigen::Vector3d> wireframe;  // where the driver put each wireframe
  std::uint64_t seq = 0;
  const auto& script = s.script;
  std::size_t f = 0;
  for (std::size_t i = 0; i < script.size() || f < s.faults.size();) {
    const double t = std::min(i < script.size() ? script[i].time_s : INFINITY,
                              f < s.faults.size() ? s.faults[f].time_s : INFINITY);
    wiring->sim.send(sim::RunUntil{t});
    settle(t);
    spdlog::debug("t={:.2f}s: {} object(s) in the cell", workcell->time_s(),
                  workcell->objects().size());
    for (; f < s.faults.size() && s.faults[f].time_s == t; ++f) {
      const auto& fault = s.faults[f];
      if (fault.kind == "moved_by_hand") {
        spdlog::warn("t={:.1f}s fault: {} is moved by hand", t, fault.object);
        wiring->sim.send(sim::MoveByHand{fault.object, fault.to});
      } else if (fault.kind == "grasp_fails") {
        spdlog::info("t={:.1f}s fault armed: the next grasp of {} fails", t, fault.object);
        wiring->sim.send(sim::InjectFault{"", 0, fault.object});
      } else if (fault.after_steps > 0) {
        spdlog::info("fault armed: {} becomes unavailable after {} completed steps", fault.robot,
                     fault.after_steps);
        wiring->sim.send(sim::InjectFault{fault.robot, fault.after_steps, ""});
      } else {
        spdlog::warn("t={:.1f}s fault: {} becomes unavailable", t, fault.robot);
        wiring->sim.send(sim::SetAvailable{fault.robot, false});
      }
      settle(t);
    }
    for (; i < script.size() && script[i].time_s == t; ++i) {
      const auto& e = script[i];
      core::PhysicalEvent pe;
      pe.seq = ++seq;
      pe.time_s = e.time_s;
      pe.operator_id = e.operator_id;
      pe.kind = e.kind;
      pe.object = e.object;
      // The runtime is idle: reading the workcell from here races with nobody.
      if (workcell->has_object(e.object)) {
        if (e.kind == core::PhysicalEvent::Kind::kDrag) {
          const auto box = workcell->bounding_box(e.object);
          const double height =
              (workcell->solid_pose(e.object).linear().cwiseAbs() * box.size_m).z();
          wireframe[e.object] = s.drag_position(e, height);
          wiring->sim.send(sim::SetWireframe{e.object, wireframe[e.object]});
          if (!o.bursts) settle(t);
        } else if (!wireframe.count(e.object)) {
          wireframe[e.object] =
              workcell->wireframe_pose(e.object) * workcell->bounding_box(e.object).center;
        }
        pe.position = wireframe[e.object];
      }
      spdlog::info("t={:.1f}s {} {}s {}", e.time_s, e.operator_id, core::to_string(e.kind),
                   e.object);
      r.event_sent_wall_s.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
      bool taken = deduction.admission->try_enter();
      if (taken) {
        pe.admitted = true;
        taken = deduction.detector.send(std::move(pe)) == actors::SendStatus::kOk;
        if (!taken) deduction.admission->leave();
      }
      if (taken) {
        ++r.events_sent;
      } else if (r.events_refused++ == 0) {
        spdlog::warn("t={:.1f}s deduction is full (admission limit or mailbox): events are refused",
                     t);
      }
      if (!o.bursts) settle(t);
    }
    settle(t);
  }
  wiring->sim.send(sim::RunUntil{std::numeric_limits<double>::infinity()});
  settle(std::numeric_limits<double>::infinity());

  // Everything has stopped: collect.
  const auto counts = deduction.accounting();
  r.events_dragged = counts.drags;
  r.events_traced = counts.traced;
  r.deduced = log->deduced;
  r.rejected = log->rejected;
  r.tasks = log->tasks;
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
  // A task's last attempt decides: a repair that is planned again replaces the failed one.
  std::map<std::uint64_t, const TaskRun*> last;
  for (const auto& t : r.tasks) last[t.task.seq] = &t;
  for (const auto& t : r.deduced) {
    auto it = last.find(t.seq);
    if (it == last.end()) continue;
    const auto& plan = it->second->plan;
    if (plan.status == planner::Plan::Status::kPlanned) {
      ++b.tasks_planned;
    } else if (plan.user_request) {
      ++b.tasks_needing_operator;
    } else {
      ++b.tasks_failed;
    }
  }
  b.tasks_unaccounted =
      static_cast<std::int64_t>(b.tasks_deduced) -
      static_cast<std::int64_t>(b.tasks_planned + b.tasks_needing_operator + b.tasks_failed);
  return b;
}

nlohmann::json report_json(const RunResult& r) {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  j["scenario"] = r.scenario;
  j["file"] = r.file;
  j["seed"] = r.seed;
  j["runtime"] = r.runtime;
  j["threads"] = r.threads;
  j["trace_digest"] = actors::digest_hex(r.trace_digest);
  j["locations"] = json::object();
  for (const auto& l : r.locations) j["locations"][l.name] = vec(l.center.translation());
  auto& deduced = j["deduced_tasks"] = json::array();
  for (const auto& t : r.deduced) {
    deduced.push_back({{"seq", t.seq},
                       {"action", t.action},
                       {"objects", t.objects},
                       {"time_s", t.time_s},
                       {"operator", t.operator_id}});
  }
  auto& rejected = j["rejected_events"] = json::array();
  for (const auto& e : r.rejected) {
    rejected.push_back({{"time_s", e.time_s},
                        {"operator", e.operator_id},
                        {"event", e.event},
                        {"object", e.object},
                        {"reason", e.reason}});
  }
  auto& plans = j["plans"] = json::array();
  for (const auto& t : r.tasks) {
    json p = planner::to_json(t.plan);
    p["task_seq"] = t.task.seq;
    p["planned_at_s"] = t.planned_at_s;
    p["attempt"] = t.attempt;
    if (t.attempt > 1) p["repairs"] = t.repairs;
    // The executed times of each step, next to the plan's.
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
      p["execution"] = {{"ok", t.execution->ok},
                        {"makespan_s", t.execution->makespan_s},
                        {"sequential_s", t.execution->sequential_s},
                        {"failure", t.execution->failure}};
    }
    plans.push_back(std::move(p));
  }
  json objects = json::object();
  for (const auto& o : r.objects) {
    objects[o.id] = {{"solid", vec(o.solid)}, {"wireframe", vec(o.wireframe)}, {"state", o.state}};
  }
  json composites = json::array();
  for (const auto& [id, parts] : r.composites) composites.push_back({{"id", id}, {"parts", parts}});
  j["execution"] = {{"makespan_s", r.makespan_s},
                    {"sequential_s", r.sequential_s},
                    {"objects", objects},
                    {"composites", composites},
                    {"sim_time_s", r.sim_time_s}};
  json metrics = json::object();
  for (const auto& m : r.metrics) {
    metrics[m.name] = {{"handled", m.handled},
                       {"mailbox_high_water", m.mailbox_high_water},
                       {"failures", m.failures},
                       {"restarts", m.restarts}};
  }
  j["metrics"] = metrics;
  j["events_sent"] = r.events_sent;
  const auto b = balance(r);
  j["balance"] = {{"events_in", b.events_in},
                  {"events_refused", r.events_refused},
                  {"events_handled", b.events_handled},
                  {"events_rejected", b.events_rejected},
                  {"events_unaccounted", b.events_unaccounted},
                  {"tasks_deduced", b.tasks_deduced},
                  {"tasks_planned", b.tasks_planned},
                  {"tasks_needing_operator", b.tasks_needing_operator},
                  {"tasks_failed", b.tasks_failed},
                  {"tasks_unaccounted", b.tasks_unaccounted}};
  j["wall_s"] = r.wall_s;
  return j;
}

std::string summary_text(const RunResult& r) {
  std::string out;
  auto line = [&](const std::string& s) { out += s + "\n"; };
  line(fmt::format("scenario {} (seed {}, {} runtime{})", r.scenario, r.seed, r.runtime,
                   r.runtime == "threads" ? fmt::format(", {} threads", r.threads) : ""));
  line("");
  line("Deduced:");
  if (r.deduced.empty()) line("  nothing");
  for (const auto& t : r.deduced) {
    line(fmt::format("  t={:>6.1f}s  task {}  {} of {}", t.time_s, t.seq, t.action,
                     fmt::join(t.objects, ", ")));
  }
  if (!r.rejected.empty()) {
    line("Rejected operator events:");
    for (const auto& e : r.rejected) {
      line(fmt::format("  t={:>6.1f}s  {} {} of {}: {}", e.time_s, e.operator_id, e.event, e.object,
                       e.reason));
    }
  }
  for (const auto& t : r.tasks) {
    line("");
    line(fmt::format("Task {} {}: {}", t.task.seq, t.plan.action,
                     planner::to_string(t.plan.status)));
    if (t.attempt > 1) line(fmt::format("  repair (attempt {}) after: {}", t.attempt, t.repairs));
    if (t.plan.status == planner::Plan::Status::kPlanned) {
      std::string tree = planner::tree_text(t.plan.tree);
      for (std::size_t p = 0; (p = tree.find('\n', p)) != std::string::npos && p + 1 < tree.size();
           p += 3) {
        tree.insert(p + 1, "  ");
      }
      out += "  " + tree;
      if (!t.plan.alternatives.empty()) {
        line(fmt::format("  estimated makespan {:.1f} s; {} alternative(s), the next at {:.1f} s",
                         t.plan.makespan_s, t.plan.alternatives.size(),
                         t.plan.alternatives.front().makespan_s));
      }
    } else if (t.plan.user_request) {
      const auto& u = *t.plan.user_request;
      line(fmt::format("  NEEDS THE OPERATOR: {} ({} in {}, level {})", u.message, u.constraint,
                       u.pattern, u.level));
    } else {
      line("  " + t.plan.failure);
    }
    if (t.execution) {
      line(fmt::format("  executed: {}, makespan {:.2f} s (steps one after another: {:.2f} s)",
                       t.execution->ok ? "ok" : "FAILED: " + t.execution->failure,
                       t.execution->makespan_s, t.execution->sequential_s));
      std::map<std::string, std::vector<const sim::ExecutionReport::Step*>> by_robot;
      for (const auto& s : t.execution->steps) by_robot[s.robot].push_back(&s);
      for (auto& [robot, steps] : by_robot) {
        std::sort(steps.begin(), steps.end(),
                  [](auto* a, auto* b) { return a->outcome.start_s < b->outcome.start_s; });
        std::string tl;
        for (const auto* s : steps) {
          tl += fmt::format(" {}[{:.1f}-{:.1f}]{}", s->primitive, s->outcome.start_s,
                            s->outcome.end_s, s->outcome.ok ? "" : "!");
        }
        line(fmt::format("    {:<8}{}", robot, tl));
      }
    }
  }
  line("");
  line("Final state:");
  for (const auto& o : r.objects) {
    line(fmt::format("  {:<28} solid [{:.3f}, {:.3f}, {:.3f}]  {}", o.id, o.solid.x(), o.solid.y(),
                     o.solid.z(), o.state));
  }
  const auto b = balance(r);
  line(fmt::format(
      "Events: {} taken{}: {} handled, {} rejected, {} unaccounted. Tasks: {} deduced: {} planned, "
      "{} "
      "need the operator, {} failed to plan, {} unaccounted.",
      b.events_in,
      r.events_refused ? fmt::format(" ({} refused, mailbox full)", r.events_refused) : "",
      b.events_handled, b.events_rejected, b.events_unaccounted, b.tasks_deduced, b.tasks_planned,
      b.tasks_needing_operator, b.tasks_failed, b.tasks_unaccounted));
  line(
      fmt::format("Simulated {:.1f} s in {:.2f} s of wall time; robots busy {:.1f} s (one after "
                  "another: {:.1f} s).",
                  r.sim_time_s, r.wall_s, r.makespan_s, r.sequential_s));
  for (const auto& f : r.files_written) line("wrote " + f);
  return out;
}

}  // namespace mrs::app
