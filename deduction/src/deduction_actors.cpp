#include "mrs/deduction/deduction_actors.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <functional>
#include <utility>

namespace mrs::deduction {
namespace {

/// The thesis's position conditions for one release, asked of the world. Records the other
/// object a holding condition refers to (the partner of a weld), which joins the task. Only
/// objects `weldable` accepts are in welding position (an obstacle standing on the welding
/// location is no partner: "any other object that metal part 1 can be welded with"), and of
/// those only the ones `free` accepts (in no task that has not ended) are partners: a weld
/// names exactly two objects, and a part released beside a pair is not alone there either, so
/// it is a move.
class WorldConditions final : public ConditionEvaluator {
 public:
  WorldConditions(const core::WorldQuery& world, const std::string& object,
                  const Eigen::Vector3d& point, std::function<bool(const std::string&)> weldable,
                  std::function<bool(const std::string&)> free)
      : world_(world),
        object_(object),
        point_(point),
        weldable_(std::move(weldable)),
        free_(std::move(free)) {}

  bool holds(const std::string& condition) override {
    if (condition == "TwoObjectsInWeldingPosition") return pair();
    if (condition == "OneObjectInWeldingPosition") {
      return welding_location() && others_at_welding().empty();
    }
    if (condition == "InsideWorkspace") return world_.inside_any_workspace(point_);
    if (condition == "AnyOtherPosition") return !world_.inside_any_workspace(point_);
    spdlog::warn("task net asks for unknown position condition '{}'; taken as false", condition);
    return false;
  }

  [[nodiscard]] const std::vector<std::string>& related() const noexcept { return related_; }

 private:
  /// The free partner whose welding spots come nearest to the object's (both at their
  /// wireframes), else whose wireframe is nearest; none if no other object there is free.
  bool pair() {
    const std::string* best = nullptr;
    std::pair<double, double> best_d;  // (welding gap, distance)
    for (const auto& o : others_at_welding()) {
      if (!free_(o)) continue;
      const auto at = world_.wireframe_pose(o);
      const std::pair<double, double> d{world_.welding_gap(object_, o).value_or(1e9),
                                        at ? (at->translation() - point_).norm() : 0};
      if (!best || d < best_d) best = &o, best_d = d;
    }
    if (!best) return false;
    related_ = {*best};
    return true;
  }
  const std::optional<std::string>& welding_location() {
    if (!location_looked_up_) {
      location_ = world_.welding_location_at(point_);
      location_looked_up_ = true;
    }
    return location_;
  }
  const std::vector<std::string>& others_at_welding() {
    if (!others_looked_up_) {
      others_looked_up_ = true;
      if (welding_location()) {
        for (auto& o : world_.wireframes_at(*location_)) {
          if (o != object_ && weldable_(o)) others_.push_back(std::move(o));
        }
      }
    }
    return others_;
  }

  const core::WorldQuery& world_;
  const std::string& object_;
  const Eigen::Vector3d& point_;
  std::function<bool(const std::string&)> weldable_;
  std::function<bool(const std::string&)> free_;
  bool location_looked_up_ = false;
  std::optional<std::string> location_;
  bool others_looked_up_ = false;
  std::vector<std::string> others_;
  std::vector<std::string> related_;
};

core::RejectedEvent rejection(const LogicalMessage& m, std::string reason) {
  const char* event = m.event == LogicalEvent::kGrasp ? "GRASP" : "RELEASE";
  spdlog::warn("rejected {} of {} by operator {} at t={:.3f} s: {}", event, m.object, m.operator_id,
               m.time_s, reason);
  return core::RejectedEvent{m.event_seq, m.time_s, m.operator_id,
                             event,       m.object, std::move(reason)};
}

// Whether a stage holding `items` passes its batch on now, before its mailbox runs empty
// (`max_batch` 0: only then).
bool batch_full(std::size_t items, std::size_t max_batch) {
  return max_batch != 0 && items >= max_batch;
}

}  // namespace

// ---- TaskDBase

core::Result<std::shared_ptr<const TaskDBase>, core::Diagnostics> TaskDBase::build(
    std::vector<std::shared_ptr<const CompiledTaskNet>> nets) {
  auto db = std::make_shared<TaskDBase>();
  core::Diagnostics diags;
  for (auto& n : nets) {
    for (const auto& kind : n->net().object_kinds) {
      if (!db->by_kind_.emplace(kind, n).second) {
        diags.add(n->net().name, 0, 0,
                  "object kind '" + kind + "' already has task net '" +
                      db->by_kind_[kind]->net().name + "'");
      }
    }
  }
  if (!diags.empty()) return core::Failure{std::move(diags)};
  return std::shared_ptr<const TaskDBase>(std::move(db));
}

std::shared_ptr<const CompiledTaskNet> TaskDBase::net_for(const std::string& kind) const {
  const auto it = by_kind_.find(kind);
  return it == by_kind_.end() ? nullptr : it->second;
}

// ---- TaskInterpreter

TaskInterpreterActor::TaskInterpreterActor(std::shared_ptr<const core::WorldQuery> world,
                                           actors::Sink<core::TaskDescription> tasks,
                                           actors::Sink<core::RejectedEvent> rejected,
                                           std::shared_ptr<State> state)
    : world_(std::move(world)),
      tasks_(std::move(tasks)),
      rejected_(std::move(rejected)),
      state_(std::move(state)) {}

void TaskInterpreterActor::on(Track m) {
  for (const auto& part : m.created.parts) {
    objects_.erase(part);
    state_->engaged.erase(part);
  }
  const auto& net = m.net->net();
  const auto state = m.created.composite && !net.composite_initial_state.empty()
                         ? *m.net->state(net.composite_initial_state)
                         : m.net->initial_state();
  state_->states.send(core::ObjectTaskState{m.created.object, net.name, m.net->state_name(state),
                                            std::nullopt, m.created.parts});
  objects_[m.created.object] = ObjectState{std::move(m.net), state};
}

void TaskInterpreterActor::on(TaskEnded m) {
  std::erase_if(state_->engaged, [&](const auto& kv) { return kv.second == m.task; });
}

void TaskInterpreterActor::on(InterpretBatch m) {
  // A batch that failed comes again to the restarted instance: skip what was finished.
  for (std::size_t i = state_->batch_done; i < m.items.size(); ++i) {
    std::visit([this](auto& x) { on(std::move(x)); }, m.items[i]);
    state_->batch_done = i + 1;
  }
  state_->batch_done = 0;
}

void TaskInterpreterActor::on(Interpret m) {
  const LogicalMessage& msg = m.message;
  // However it ends (not by a throw: the message comes again), the event's place in the
  // pipeline is given back.
  const auto leave = [&] {
    if (msg.admitted && state_->admission) state_->admission->leave();
  };
  auto it = objects_.find(msg.object);
  if (it == objects_.end()) {
    rejected_.send(rejection(msg, "the object has no task state (never created, or welded)"));
    leave();
    return;
  }
  ObjectState& obj = it->second;
  // Partners of a weld: objects traced with the same task net, and in no task now.
  WorldConditions conditions(
      msg.world ? *msg.world : *world_, msg.object, msg.wireframe,
      [this, net = obj.net.get()](const std::string& o) {
        auto p = objects_.find(o);
        return p != objects_.end() && p->second.net.get() == net;
      },
      [this](const std::string& o) { return !state_->engaged.count(o); });
  const auto trace = obj.net->on_event(obj.state, msg.event, conditions);
  if (!trace.accepted) {
    rejected_.send(rejection(msg, std::string("task net '") + obj.net->net().name + "' takes no " +
                                      to_string(msg.event) + " in state '" +
                                      obj.net->state_name(obj.state) + "'"));
    leave();
    return;
  }
  spdlog::debug("{}: {} -> {}", msg.object, obj.net->state_name(obj.state),
                obj.net->state_name(trace.state));
  obj.state = trace.state;
  state_->states.send(core::ObjectTaskState{
      msg.object, obj.net->net().name, obj.net->state_name(obj.state), msg.time_s, {}});
  state_->traced.fetch_add(1, std::memory_order_relaxed);
  leave();
  for (std::uint8_t i = 0; i < trace.action_count; ++i) {
    core::TaskDescription task;
    task.seq = next_task_seq_++;
    task.action = obj.net->action_of(trace.actions[i]);
    task.objects = conditions.related();
    task.objects.push_back(msg.object);
    for (const auto& o : task.objects) state_->engaged[o] = task.seq;
    if (msg.event == LogicalEvent::kRelease) task.goal = msg.wireframe;
    task.time_s = msg.time_s;
    task.operator_id = msg.operator_id;
    task.event_seq = msg.event_seq;
    spdlog::debug("deduced {} of {} at t={:.3f} s", task.action, fmt::join(task.objects, ", "),
                  task.time_s);
    tasks_.send(std::move(task));
  }
}

// ---- Messenger

MessengerActor::MessengerActor(std::shared_ptr<State> state) : state_(std::move(state)) {}

void MessengerActor::on(Put m) {
  for (std::size_t i = state_->put_done; i < m.items.size(); ++i) {  // see InterpretBatch
    buffer_.push_back(std::move(m.items[i]));
    state_->put_done = i + 1;
  }
  state_->put_done = 0;
  flush();
}

void MessengerActor::on(Demand m) {
  credit_ += m.n;
  manager_ = std::move(m.to);
  flush();
}

void MessengerActor::flush() {
  if (credit_ == 0 || buffer_.empty() || !manager_.valid()) return;
  const std::size_t n = std::min(credit_, buffer_.size());
  Batch batch;
  batch.items.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    batch.items.push_back(std::move(buffer_.front()));
    buffer_.pop_front();
  }
  credit_ -= n;
  manager_.send(std::move(batch));
}

// ---- TaskManager

TaskManagerActor::TaskManagerActor(std::shared_ptr<const TaskDBase> db,
                                   actors::Address<MessengerProtocol> messenger,
                                   actors::Address<InterpreterProtocol> interpreter,
                                   actors::Sink<core::RejectedEvent> rejected,
                                   std::shared_ptr<State> state)
    : messenger_(std::move(messenger)),
      interpreter_(std::move(interpreter)),
      rejected_(std::move(rejected)),
      state_(std::move(state)) {
  if (!state_->db) state_->db = std::move(db);
}

void TaskManagerActor::on(UseNets u) {
  if (u.db) state_->db = std::move(u.db);
}

void TaskManagerActor::on(TaskEnded m) { pending_.items.emplace_back(m); }

void TaskManagerActor::on_start() {
  // A restarted manager still has the credit its predecessor asked for.
  if (std::exchange(state_->demanded, true)) return;
  messenger_.send(Demand{kWindow, self()});
}

void TaskManagerActor::on(Batch b) {
  for (std::size_t i = std::exchange(state_->batch_done, 0); i < b.items.size();
       state_->batch_done = ++i) {  // see InterpretBatch
    auto& item = b.items[i];
    if (auto* created = std::get_if<core::ObjectCreated>(&item)) {
      auto net = state_->db->net_for(created->kind);
      for (const auto& p : created->parts) traced_.erase(p);
      if (net) {
        traced_.insert(created->object);
      } else {
        traced_.erase(created->object);
      }
      if (!net) {
        spdlog::info("no task net for object kind '{}' ({}): its moves deduce nothing",
                     created->kind, created->object);
        continue;
      }
      pending_.items.emplace_back(Track{std::move(net), std::move(*created)});
      continue;
    }
    auto& msg = std::get<LogicalMessage>(item);
    if (!traced_.count(msg.object)) {
      rejected_.send(rejection(msg, "no task net for this object's kind"));
      if (msg.admitted && state_->admission) state_->admission->leave();
      continue;
    }
    pending_.items.emplace_back(Interpret{std::move(msg)});
    if (batch_full(pending_.items.size(), state_->max_batch)) on_drained();
  }
  state_->batch_done = 0;
  messenger_.send(Demand{b.items.size(), self()});
}

void TaskManagerActor::on_drained() {
  if (pending_.items.empty()) return;
  interpreter_.send(std::exchange(pending_, InterpretBatch{}));
}

// ---- UserActionDetector

UserActionDetectorActor::UserActionDetectorActor(actors::Address<MessengerProtocol> messenger,
                                                 actors::Sink<core::RejectedEvent> rejected,
                                                 std::shared_ptr<State> state)
    : messenger_(std::move(messenger)), rejected_(std::move(rejected)), state_(std::move(state)) {}

void UserActionDetectorActor::reject(const core::PhysicalEvent& e, std::string reason) {
  spdlog::warn("rejected {} of {} by operator {} at t={:.3f} s: {}", core::to_string(e.kind),
               e.object, e.operator_id, e.time_s, reason);
  rejected_.send(core::RejectedEvent{e.seq, e.time_s, e.operator_id, core::to_string(e.kind),
                                     e.object, std::move(reason)});
  if (e.admitted && state_->admission) state_->admission->leave();
}

void UserActionDetectorActor::on(core::ObjectCreated c) {
  for (const auto& p : c.parts) {
    held_by_.erase(p);
    state_->part_of[p] = c.object;
  }
  held_by_[c.object] = "";
  pending_.items.emplace_back(std::move(c));
}

void UserActionDetectorActor::on_drained() {
  if (pending_.items.empty()) return;
  messenger_.send(std::exchange(pending_, Put{}));
}

void UserActionDetectorActor::on(core::PhysicalEvent e) {
  state_->received.fetch_add(1, std::memory_order_relaxed);
  auto it = held_by_.find(e.object);
  if (it == held_by_.end()) {
    // A part welded into a composite (maybe into one welded again): the one to drag.
    std::string outer = e.object;
    for (auto p = state_->part_of.find(outer); p != state_->part_of.end();
         p = state_->part_of.find(outer))
      outer = p->second;
    if (outer != e.object && held_by_.count(outer) != 0) {
      reject(e, fmt::format("unknown object: {} is now part of {}; drag {} to move it", e.object,
                            outer, outer));
    } else {
      reject(e, "unknown object");
    }
    return;
  }
  std::string& holder = it->second;
  switch (e.kind) {
    case core::PhysicalEvent::Kind::kSelect:
      if (!holder.empty()) {
        reject(e, "GRASP while the object is already held by operator " + holder);
        return;
      }
      holder = e.operator_id;
      pending_.items.emplace_back(LogicalMessage{LogicalEvent::kGrasp, std::move(e.object),
                                                 std::move(e.operator_id), e.position, e.time_s,
                                                 e.seq, e.admitted});
      if (batch_full(pending_.items.size(), state_->max_batch)) on_drained();
      return;
    case core::PhysicalEvent::Kind::kDrag:
      // Dragging moves the wireframe (the world shows it); it is no logical event.
      if (holder != e.operator_id) {
        reject(e, holder.empty() ? "drag of an object that is not held"
                                 : "drag of an object held by operator " + holder);
        return;
      }
      state_->drags.fetch_add(1, std::memory_order_relaxed);
      if (e.admitted && state_->admission) state_->admission->leave();
      return;
    case core::PhysicalEvent::Kind::kRelease:
      if (holder.empty()) {
        reject(e, "RELEASE of an object that is not held");
        return;
      }
      if (holder != e.operator_id) {
        reject(e, "RELEASE of an object held by operator " + holder);
        return;
      }
      holder.clear();
      pending_.items.emplace_back(LogicalMessage{LogicalEvent::kRelease, std::move(e.object),
                                                 std::move(e.operator_id), e.position, e.time_s,
                                                 e.seq, e.admitted, std::move(e.world)});
      if (batch_full(pending_.items.size(), state_->max_batch)) on_drained();
      return;
  }
}

DeductionPipeline spawn_deduction(actors::Runtime& rt, std::shared_ptr<const TaskDBase> db,
                                  std::shared_ptr<const core::WorldQuery> world,
                                  actors::Sink<core::TaskDescription> tasks,
                                  actors::Sink<core::RejectedEvent> rejected,
                                  std::size_t detector_mailbox, std::uint64_t max_in_flight,
                                  actors::Sink<core::ObjectTaskState> states,
                                  std::size_t max_batch) {
  DeductionPipeline p;
  p.admission = std::make_shared<Admission>(max_in_flight);
  const actors::SupervisionOptions restart{.redeliver_failed = true};
  auto interpreter_state = std::make_shared<TaskInterpreterActor::State>();
  auto detector_state = std::make_shared<UserActionDetectorActor::State>();
  auto manager_state = std::make_shared<TaskManagerActor::State>();
  interpreter_state->admission = detector_state->admission = manager_state->admission = p.admission;
  interpreter_state->states = std::move(states);
  detector_state->max_batch = manager_state->max_batch = max_batch;
  p.interpreter_state = interpreter_state;
  p.detector_state = detector_state;
  p.interpreter = rt.spawn<TaskInterpreterActor>(
      {.name = "task_interpreter", .supervision = restart}, std::move(world), std::move(tasks),
      rejected, std::move(interpreter_state));
  p.messenger = rt.spawn<MessengerActor>({.name = "messenger", .supervision = restart},
                                         std::make_shared<MessengerActor::State>());
  p.manager =
      rt.spawn<TaskManagerActor>({.name = "task_manager", .supervision = restart}, std::move(db),
                                 p.messenger, p.interpreter, rejected, std::move(manager_state));
  p.detector = rt.spawn<UserActionDetectorActor>({.name = "user_action_detector",
                                                  .mailbox = {.capacity = detector_mailbox},
                                                  .supervision = restart},
                                                 p.messenger, std::move(rejected),
                                                 std::move(detector_state));
  return p;
}

}  // namespace mrs::deduction
