#include "session_actor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mrs/deduction/task_net.hpp"

namespace mrs::session {

using namespace std::chrono_literals;

double SessionActor::now_s() const { return w_->world->current()->time_s(); }

double SessionActor::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - s_->wall0).count();
}

void SessionActor::emit(const nlohmann::json& j) const {
  if (w_->output) w_->output(j);
}

void SessionActor::update_idle() {
  s_->idle.store(s_->policy.idle() && s_->pending.empty() && !s_->busy && s_->todo.empty() &&
                 !s_->waiting);
}

void SessionActor::on(core::TaskDescription t) {
  const double now = t.time_s;
  perform(s_->policy.task_deduced(std::move(t), now));
}

void SessionActor::on(core::RejectedEvent r) {
  spdlog::debug("rejection recorded: {} of {} at t={:.1f}s", r.event, r.object, r.time_s);
  emit(rejected_message(r));
  s_->rejected.push_back(std::move(r));
}

void SessionActor::on(core::ObjectTaskState st) {
  for (const auto& part : st.gone) s_->task_states.erase(part);
  // The objects of the scenario start in their nets as the welcome says; a composite a weld
  // made, and every change, is told.
  if (st.time_s || !st.gone.empty()) emit(object_state_message(st));
  s_->task_states[st.object] = std::move(st);
}

void SessionActor::on(planner::PlanReady r) {
  // The planning pause holds time still: the last published instant is the description's.
  perform(s_->policy.plan_ready(std::move(r.task), std::move(r.plan), now_s(), wall_s()));
}

void SessionActor::on(dds::DriverLiveliness l) {
  if (l.alive) {
    spdlog::info("t={:.3f} s: {}'s driver is back: {} is available again", now_s(), l.robot,
                 l.robot);
  } else {
    spdlog::warn("t={:.3f} s: {} is unavailable: {}", now_s(), l.robot, l.why);
  }
  emit(driver_message(l.robot, l.alive, l.why, now_s()));
  perform(s_->policy.driver_changed(l.robot, l.alive, now_s()));
}

void SessionActor::on(sim::StepDone d) { emit(step_message(d, s_->policy.task_of_plan(d.plan))); }

void SessionActor::on(sim::ExecutionReport e) {
  // Reports are gathered until the simulation answers a Sync (every report it sent before has
  // come: those of this instant), then handled in plan order.
  s_->reports.push_back(std::move(e));
  if (s_->syncing) return;
  s_->syncing = true;
  ask_reports_synced();
}

void SessionActor::ask_reports_synced() {
  request(w_->sim, sim::Sync{}, actors::Duration{10min}, [this](actors::Reply<double>) {
    s_->syncing = false;
    auto batch = std::exchange(s_->reports, {});
    s_->give_back_reports += static_cast<int>(batch.size());
    perform(s_->policy.reports(std::move(batch), now_s()));
  });
}

void SessionActor::on_start() {
  if (s_->syncing) ask_reports_synced();
  if (s_->waiting) ask_available_synced();
  for (const auto& [seq, cmd] : s_->describing) ask_description(seq, false);
  if (s_->locating) ask_location();
  for (const auto& [look, what] : s_->looking) ask_snapshot(look);
  // Commands the instance before did not carry out (it threw in between).
  if (!s_->waiting) drain();
}

void SessionActor::add_work(nlohmann::json& j) const {
  // What an operator who joins now needs to catch up: the tasks and how they stand, the latest
  // plan and execution of each, the requests still open.
  const auto& p = s_->policy;
  const auto states = p.states();
  nlohmann::json tasks = nlohmann::json::array();
  for (const auto& t : p.deduced()) {
    const auto it = states.find(t.seq);
    tasks.push_back({{"task", t.seq},
                     {"action", t.action},
                     {"objects", t.objects},
                     {"operator", t.operator_id},
                     {"state", it == states.end() ? "waiting" : to_string(it->second)}});
  }
  std::map<std::uint64_t, std::size_t> latest;
  for (std::size_t i = 0; i < p.runs().size(); ++i) latest[p.runs()[i].task.seq] = i;
  nlohmann::json plans = nlohmann::json::array();
  nlohmann::json executions = nlohmann::json::array();
  for (const auto& [task, i] : latest) {
    plans.push_back(plan_message(p.runs()[i], task));
    if (p.runs()[i].execution) executions.push_back(execution_message(p.runs()[i], task));
  }
  nlohmann::json requests = nlohmann::json::array();
  for (const auto& q : p.requests()) {
    if (q.open) requests.push_back(request_json(q));
  }
  j["tasks"] = std::move(tasks);
  j["plans"] = std::move(plans);
  j["executions"] = std::move(executions);
  j["open_requests"] = std::move(requests);
  nlohmann::json in_nets = nlohmann::json::array();
  for (const auto& [id, st] : s_->task_states) {
    auto m = object_state_message(st);
    m.erase("type");
    m.erase("gone");
    in_nets.push_back(std::move(m));
  }
  j["object_states"] = std::move(in_nets);
}

void SessionActor::on(FromOperator m) {
  std::visit([&](auto& msg) { take(std::move(msg)); }, m.message);
}

void SessionActor::take(Hello msg) {
  if (msg.approval) s_->policy.set_approval(msg.operator_id, *msg.approval);
  const auto look = ++s_->next_look;
  s_->looking.emplace(look, std::move(msg));
  ask_snapshot(look);
}

void SessionActor::take(StateQuery msg) {
  const auto look = ++s_->next_look;
  s_->looking.emplace(look, std::move(msg));
  ask_snapshot(look);
}

void SessionActor::take(MoveByHand msg) {
  if (!w_->world->object_pose(msg.object)) {
    ++s_->operator_errors;
    emit(reply_message(CommandReply{msg.ref, "move_by_hand", false,
                                    "the workcell has no object '" + msg.object + "'", ""}));
    return;
  }
  spdlog::warn("t={:.1f}s {}: {} was moved by hand", now_s(), msg.operator_id, msg.object);
  w_->sim.send(sim::MoveByHand{msg.object, msg.position});
  emit(reply_message(
      CommandReply{msg.ref, "move_by_hand", true, "", msg.object + " moved by hand"}));
}

void SessionActor::take(OperatorEvent msg) {
  s_->pending.push_back(std::move(msg));
  next_event();
  update_idle();
}

void SessionActor::take(core::OperatorCommand msg) { command(msg); }

void SessionActor::ask_snapshot(std::uint64_t look) {
  request(w_->sim, sim::ReadCell{}, actors::Duration{10min},
          [this, look](actors::Reply<sim::ReadCell::Reply> r) {
            const auto it = s_->looking.find(look);
            if (it == s_->looking.end()) return;
            const auto what = std::move(it->second);
            s_->looking.erase(it);
            const auto snapshot = r ? *r : sim::ReadCell::Reply{};
            if (const auto* hello = std::get_if<Hello>(&what)) {
              auto j = scene_message(*w_->scenario, snapshot, now_s(), "welcome");
              add_work(j);
              j["operator"] = hello->operator_id;
              j["approval"] = s_->policy.approval_for(hello->operator_id);
              if (!hello->ref.empty()) j["ref"] = hello->ref;
              emit(j);
              return;
            }
            auto j = scene_message(*w_->scenario, snapshot, now_s(), "scene");
            if (const auto& ref = std::get<StateQuery>(what).ref; !ref.empty()) j["ref"] = ref;
            add_work(j);
            emit(j);
          });
}

void SessionActor::command(const core::OperatorCommand& c) {
  if (std::holds_alternative<core::command::Reload>(c.action)) {
    reload(c);
    return;
  }
  perform(s_->policy.command(c, now_s()));
}

void SessionActor::reload(const core::OperatorCommand& c) {
  auto fail = [&](const std::string& why) {
    ++s_->operator_errors;
    spdlog::warn("reload refused; the task nets and patterns in force stay: {}", why);
    emit(reply_message(CommandReply{c.ref, "reload", false,
                                    "the task nets and patterns in force stay: " + why, ""}));
  };
  auto rules = config::reload_rules(*w_->scenario);
  if (!rules) return fail(rules.error().to_string());
  std::vector<std::shared_ptr<const deduction::CompiledTaskNet>> nets;
  for (const auto& n : rules->task_nets) {
    auto compiled = deduction::CompiledTaskNet::build(n);
    if (!compiled) return fail("task net " + n.name + ": " + compiled.error().to_string());
    nets.push_back(*compiled);
  }
  if (auto db = deduction::TaskDBase::build(nets); !db) return fail(db.error().to_string());
  const auto id = ++s_->reloads_checked;
  s_->reloads.emplace(id, std::move(*rules));
  spdlog::info("reload {}: task nets and patterns read; in force from the next plan", id);
  perform(s_->policy.reload_checked(c.operator_id, c.ref, now_s()));
}

void SessionActor::perform(Commands cmds) {
  for (auto& c : cmds) s_->todo.push_back(std::move(c));
  drain();
}

void SessionActor::drain() {
  while (!s_->waiting) {
    if (!s_->todo.empty()) {
      Command cmd = std::move(s_->todo.front());
      s_->todo.pop_front();
      carry_out(cmd);
      continue;
    }
    if (s_->answers.empty()) break;
    // Answers the script gives at the moment a request opens: now, before time goes on.
    const auto a = std::move(s_->answers.front());
    s_->answers.pop_front();
    spdlog::info("t={:.1f}s {} answers request {}: {}", now_s(), a.operator_id, a.request,
                 core::to_string(a.kind()));
    command(a);
  }
  if (!s_->waiting && s_->todo.empty() && s_->answers.empty()) flush();
  update_idle();
}

void SessionActor::carry_out(Command& cmd) {
  std::visit([&](auto& c) { apply(std::move(c)); }, cmd);
}

void SessionActor::apply(PlanCmd c) {
  // Simulated time stands still while the plan is made, from the description on.
  const auto seq = c.task.seq;
  s_->describing.insert_or_assign(seq, std::move(c));
  ask_description(seq, true);
}

void SessionActor::apply(ExecuteCmd c) {
  // A plan just made gives its planning pause back as its first steps start.
  w_->sim.send(sim::ExecutePlan{planner::executable(c.plan.steps), c.id, c.ends_planning, true});
}

void SessionActor::apply(EndPlanningCmd) { ++s_->give_back_planning; }

void SessionActor::apply(AnnounceCmd c) { w_->detector.send(std::move(c.created)); }

void SessionActor::apply(SetAvailableCmd c) {
  w_->sim.send(sim::SetAvailable{c.robot, c.available, c.driver});
  s_->waiting = true;
  ask_available_synced();
}

void SessionActor::apply(InterruptCmd c) { w_->sim.send(sim::Interrupt{c.plan}); }

void SessionActor::apply(ApplyReloadCmd c) {
  auto it = s_->reloads.find(c.reload);
  if (it == s_->reloads.end()) return;
  w_->patterns->replace(it->second.patterns);
  std::vector<std::shared_ptr<const deduction::CompiledTaskNet>> nets;
  for (const auto& n : it->second.task_nets) {
    if (auto compiled = deduction::CompiledTaskNet::build(n)) nets.push_back(*compiled);
  }
  if (auto db = deduction::TaskDBase::build(nets)) w_->manager.send(deduction::UseNets{*db});
  s_->reloads.erase(it);
  spdlog::info("reload {} in force at t={:.1f}s", c.reload, now_s());
  emit({{"type", "reloaded"}, {"reload", c.reload}, {"time_s", now_s()}});
}

void SessionActor::apply(TaskNotice c) {
  // A task that ended frees its objects: each may be a weld partner again.
  if (is_final(c.state)) w_->manager.send(deduction::TaskEnded{c.task});
  emit(task_message(c, now_s()));
}

void SessionActor::apply(PlanNotice c) { emit(plan_message(s_->policy.runs()[c.run], c.task)); }

void SessionActor::apply(ExecutionNotice c) {
  emit(execution_message(s_->policy.runs()[c.run], c.task));
}

void SessionActor::apply(RequestOpened c) {
  emit(request_opened_message(*s_->policy.request(c.id)));
  auto [a, b] = s_->on_request.equal_range(c.id);
  for (auto it = a; it != b; ++it) s_->answers.push_back(it->second);
  s_->on_request.erase(a, b);
}

void SessionActor::apply(RequestClosed c) { emit(request_closed_message(c, now_s())); }

void SessionActor::apply(CommandReply c) {
  if (!c.ok) ++s_->operator_errors;
  emit(reply_message(c));
}

void SessionActor::ask_available_synced() {
  request(w_->sim, sim::Sync{}, actors::Duration{10min}, [this](actors::Reply<double>) {
    s_->waiting = false;
    drain();
  });
}

void SessionActor::ask_description(std::uint64_t seq, bool planning) {
  request(w_->sim, sim::Describe{.planning = planning}, actors::Duration{10min},
          [this, seq](actors::Reply<core::WorkcellModel> m) { described(seq, std::move(m)); });
}

void SessionActor::described(std::uint64_t seq, actors::Reply<core::WorkcellModel> m) {
  const auto it = s_->describing.find(seq);
  if (it == s_->describing.end()) return;
  PlanCmd c = std::move(it->second);
  s_->describing.erase(it);
  if (!m) {
    planner::Plan failed;
    failed.action = c.task.action;
    failed.failure = "the workcell could not be described: " + m.error().message;
    perform(s_->policy.plan_ready(std::move(c.task), std::move(failed), now_s(), wall_s()));
    return;
  }
  if (!s_->policy.described(c.task.seq, *m, now_s())) {
    ++s_->give_back_planning;
    drain();
    return;
  }
  w_->planner.send(planner::PlanTask{
      std::move(c.task), std::make_shared<const core::WorkcellModel>(std::move(*m)),
      std::move(c.bypass), std::move(c.bypassed_by), std::move(c.keep_apart)});
}

void SessionActor::flush() {
  sim::Gate g;
  g = g.plus(sim::Pause::kPlanning, -std::exchange(s_->give_back_planning, 0));
  g = g.plus(sim::Pause::kReportUnread, -std::exchange(s_->give_back_reports, 0));
  if (g.delta != sim::Gate{}.delta) w_->sim.send(g);
}

void SessionActor::next_event() {
  while (!s_->busy && !s_->pending.empty()) {
    OperatorEvent e = std::move(s_->pending.front());
    s_->pending.pop_front();
    const auto& ev = e.event;
    if (ev.kind == core::PhysicalEvent::Kind::kDrag) {
      sim::Drag d{ev.object, ev.location, ev.position.value_or(Eigen::Vector3d::Zero()),
                  ev.offset_m, ev.yaw_rad};
      if (ev.position) {
        d.location.clear();
      } else if (!w_->scenario->model.location(ev.location)) {
        ++s_->operator_errors;
        if (e.admitted) w_->admission->leave();  // it never reaches deduction
        emit(error_message(ProtocolError{"unknown location '" + ev.location + "'", e.ref}));
        continue;
      }
      locate(std::move(d), std::move(e));
      return;
    }
    if (auto it = s_->wireframe.find(ev.object); it != s_->wireframe.end()) {
      send_event(e, it->second);
      continue;
    }
    sim::WireframeOf ask{ev.object};  // before e is moved: ev refers into it
    locate(std::move(ask), std::move(e));
    return;
  }
}

void SessionActor::locate(Locate ask, OperatorEvent e) {
  // Events wait behind this one until the simulation says where its wireframe is.
  s_->busy = true;
  s_->locating.emplace(std::move(ask), std::move(e));
  ask_location();
}

void SessionActor::ask_location() {
  const auto on_reply = [this](actors::Reply<core::Result<Eigen::Isometry3d>> r) {
    if (!s_->locating) return;
    const OperatorEvent e = std::move(s_->locating->second);
    s_->locating.reset();
    s_->busy = false;
    Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
    if (r && *r) {
      at = **r;
      s_->wireframe[e.event.object] = at;
    }
    send_event(e, at);
    next_event();
    update_idle();
  };
  std::visit([&](const auto& ask) { request(w_->sim, ask, actors::Duration{10min}, on_reply); },
             s_->locating->first);
}

void SessionActor::send_event(const OperatorEvent& e, const Eigen::Isometry3d& box) {
  const auto& ev = e.event;
  core::PhysicalEvent pe;
  pe.seq = ++s_->next_event_seq;
  pe.time_s = ev.time_s >= 0 ? ev.time_s : now_s();
  pe.operator_id = ev.operator_id;
  pe.kind = ev.kind;
  pe.object = ev.object;
  pe.position = box.translation();
  pe.orientation = Eigen::Quaterniond(box.linear());
  // The world as it is now: the drags before this event are in it, none after it.
  pe.world = w_->world->current();
  spdlog::info("t={:.1f}s {} {}s {}", pe.time_s, pe.operator_id, core::to_string(pe.kind),
               pe.object);
  s_->event_sent_wall_s.push_back(wall_s());
  pe.admitted = e.admitted;
  const double time_s = pe.time_s;
  emit(event_message(pe, e.ref));
  if (w_->detector.send(std::move(pe)) == actors::SendStatus::kOk) {
    ++s_->events_sent;
    return;
  }
  if (e.admitted) w_->admission->leave();
  if (s_->events_refused++ == 0) {
    spdlog::warn("t={:.1f}s deduction is full (its mailbox): events are refused", time_s);
  }
  emit(error_message(ProtocolError{"deduction is full: the event was refused", e.ref}));
}

}  // namespace mrs::session
