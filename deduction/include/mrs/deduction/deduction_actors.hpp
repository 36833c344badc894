#pragma once

/// The Task Deduction Component's units as actors (thesis chapter 3, docs/architecture.md
/// sections 2.1 and 4):
///
///   PhysicalEvent -> UserActionDetector -> Messenger -> TaskManager -> TaskInterpreter
///                        |                                  |              |-> TaskDescription
///                        '-> RejectedEvent                  '-> (TaskDBase)  '-> RejectedEvent
///
/// Each is a thin adapter; the tracing itself is `CompiledTaskNet::on_event`.

#include <atomic>
#include <deque>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/sink.hpp"
#include "mrs/core/events.hpp"
#include "mrs/core/world_query.hpp"
#include "mrs/deduction/task_net.hpp"

namespace mrs::deduction {

/// A logical event (thesis: GRASP/RELEASE with the object's tag).
struct LogicalMessage {
  LogicalEvent event = LogicalEvent::kGrasp;
  std::string object;
  std::string operator_id;
  Eigen::Vector3d wireframe = Eigen::Vector3d::Zero();  ///< Where it was let go (RELEASE).
  double time_s = 0;
  std::uint64_t event_seq = 0;
  bool admitted = false;                          ///< the physical event's (see Admission)
  std::shared_ptr<const core::WorldQuery> world;  ///< the physical event's (see PhysicalEvent)
};

/// Admission control for physical events. A sender calls `try_enter()` before it sends one
/// and, if it answers false, does not send it (the event is refused, counted, and the sender
/// may tell the operator); an admitted event is sent with `admitted = true`, and the pipeline
/// calls `leave()` once the event is handled or rejected. So at most `limit` events are
/// anywhere in the pipeline (mailboxes, the Messenger's buffer) however fast they are offered.
/// Limit 0: every event is admitted (and counted).
class Admission {
 public:
  explicit Admission(std::uint64_t limit = 0) : limit_(limit) {}
  [[nodiscard]] bool try_enter() noexcept {
    if (in_.fetch_add(1, std::memory_order_acq_rel) < limit_ || limit_ == 0) return true;
    in_.fetch_sub(1, std::memory_order_acq_rel);
    refused_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  void leave() noexcept { in_.fetch_sub(1, std::memory_order_acq_rel); }
  [[nodiscard]] std::uint64_t in_flight() const noexcept { return in_.load(); }
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_.load(); }
  [[nodiscard]] std::uint64_t limit() const noexcept { return limit_; }

 private:
  const std::uint64_t limit_;
  std::atomic<std::uint64_t> in_{0}, refused_{0};
};

/// What flows through the Messenger, in order: logical events and new objects.
using MessengerItem = std::variant<LogicalMessage, core::ObjectCreated>;

/// All task nets, keyed by object kind. Immutable once built; a reload builds a new one and
/// swaps it in whole.
class TaskDBase {
 public:
  /// Fails if two nets claim the same object kind.
  static core::Result<std::shared_ptr<const TaskDBase>, core::Diagnostics> build(
      std::vector<std::shared_ptr<const CompiledTaskNet>> nets);
  [[nodiscard]] std::shared_ptr<const CompiledTaskNet> net_for(const std::string& kind) const;

 private:
  std::unordered_map<std::string, std::shared_ptr<const CompiledTaskNet>> by_kind_;
};

// ---- TaskInterpreter

/// Trace `message` through the net loaded for its object.
struct Interpret {
  LogicalMessage message;
};
/// Load `net` for an object and start tracking it in the net's initial state (a composite: in
/// the composite state). The net stays loaded for the object's later events, so an event does
/// not carry (and reference-count across threads) the net again.
struct Track {
  std::shared_ptr<const CompiledTaskNet> net;
  core::ObjectCreated created;
};
/// A task reached its end (done, cancelled, failed): its objects are free again, so each may
/// be a weld partner (docs/architecture.md section 2.1). Sent by the session to the
/// TaskManager, which passes it on in order with the events.
struct TaskEnded {
  std::uint64_t task = 0;
};
/// Several of the above, in order (what the TaskManager sends after each batch it takes).
struct InterpretBatch {
  std::vector<std::variant<Interpret, Track, TaskEnded>> items;
};

/// The most items a stage gathers before it passes them on, even while its mailbox still has
/// work: a burst of events then flows through the stages a batch at a time, each stage working
/// on one batch while the next works on the one before, instead of every event of the burst
/// waiting until the whole burst has passed each stage in turn.
inline constexpr std::size_t kMaxStageBatch = 32;
using InterpreterProtocol = std::variant<Interpret, Track, TaskEnded, InterpretBatch>;

/// Traces task nets, keeping each object's state across tasks, and emits task descriptions.
/// Position conditions are asked of the world, each at most once per event.
class TaskInterpreterActor : public actors::Actor<InterpreterProtocol> {
 public:
  struct ObjectState {
    std::shared_ptr<const CompiledTaskNet> net;
    CompiledTaskNet::StateId state;
  };
  /// What the interpreter knows, kept by whoever spawns it so that a restarted instance (after
  /// a handler threw) carries on where the last one stopped.
  struct State {
    std::unordered_map<std::string, ObjectState> objects;
    /// Objects in a task that has not ended, and the task: no weld partner while they are.
    std::unordered_map<std::string, std::uint64_t> engaged;
    std::uint64_t next_task_seq = 1;
    std::size_t batch_done = 0;  // items of the batch in hand already traced
    /// Logical events a net took (read by others once the runtime is idle).
    std::atomic<std::uint64_t> traced{0};
    std::shared_ptr<Admission> admission;  ///< given back each admitted event traced or rejected
    /// Told where each object is in its net, whenever that changes (unconnected: nobody).
    actors::Sink<core::ObjectTaskState> states;
  };
  TaskInterpreterActor(std::shared_ptr<const core::WorldQuery> world,
                       actors::Sink<core::TaskDescription> tasks,
                       actors::Sink<core::RejectedEvent> rejected,
                       std::shared_ptr<State> state = std::make_shared<State>());
  void on(Interpret m);
  void on(Track m);
  void on(TaskEnded m);
  void on(InterpretBatch m);

 private:
  std::shared_ptr<const core::WorldQuery> world_;
  actors::Sink<core::TaskDescription> tasks_;
  actors::Sink<core::RejectedEvent> rejected_;
  std::shared_ptr<State> state_;
  std::unordered_map<std::string, ObjectState>& objects_ = state_->objects;
  std::uint64_t& next_task_seq_ = state_->next_task_seq;
};

// ---- TaskManager

/// A batch taken from the Messenger.
struct Batch {
  std::vector<MessengerItem> items;
};
/// Task nets read again (the session's `reload`): objects that appear from now on (a
/// composite, a new part) get their net from `db`; objects already traced keep theirs.
struct UseNets {
  std::shared_ptr<const TaskDBase> db;
};
using ManagerProtocol = std::variant<Batch, UseNets, TaskEnded>;

// ---- Messenger

/// Put items at the back of the buffer, in order.
struct Put {
  std::vector<MessengerItem> items;
};
/// The TaskManager can take `n` more items; they go to `to`.
struct Demand {
  std::size_t n = 0;
  actors::Address<ManagerProtocol> to;
};
using MessengerProtocol = std::variant<Put, Demand>;

/// The FIFO buffer between the detector and the TaskManager. It grows and shrinks; only the
/// TaskManager takes from it, as much as it has asked for (credit), so nothing is lost and the
/// manager is never flooded.
class MessengerActor : public actors::Actor<MessengerProtocol> {
 public:
  /// The buffer and the credit, kept across restarts (see TaskInterpreterActor::State).
  struct State {
    std::deque<MessengerItem> buffer;
    std::size_t credit = 0;
    actors::Address<ManagerProtocol> manager;
    std::size_t put_done = 0;  // items of the Put in hand already buffered
  };
  explicit MessengerActor(std::shared_ptr<State> state = std::make_shared<State>());
  void on(Put m);
  void on(Demand m);

 private:
  void flush();
  std::shared_ptr<State> state_;
  std::deque<MessengerItem>& buffer_ = state_->buffer;
  std::size_t& credit_ = state_->credit;
  actors::Address<ManagerProtocol>& manager_ = state_->manager;
};

/// Takes messages from the Messenger, finds each object's net in the TaskDBase (by the object's
/// kind), and loads it into the TaskInterpreter with the event. The only path to the TaskDBase
/// and the Messenger.
class TaskManagerActor : public actors::Actor<ManagerProtocol> {
 public:
  /// How many items the manager asks the Messenger for at a time.
  static constexpr std::size_t kWindow = 256;

  /// Kept across restarts (see TaskInterpreterActor::State).
  struct State {
    bool demanded = false;       // the first window was asked for
    std::size_t batch_done = 0;  // items of the Batch in hand already passed on
    InterpretBatch pending;
    // Objects whose net, found in the TaskDBase by kind when they appeared, the interpreter has.
    std::unordered_set<std::string> traced;
    std::shared_ptr<Admission> admission;    ///< given back each admitted event it rejects
    std::size_t max_batch = kMaxStageBatch;  ///< see kMaxStageBatch; 0: until drained
    std::shared_ptr<const TaskDBase> db;     ///< the nets in force (the constructor's, or UseNets')
  };
  TaskManagerActor(std::shared_ptr<const TaskDBase> db,
                   actors::Address<MessengerProtocol> messenger,
                   actors::Address<InterpreterProtocol> interpreter,
                   actors::Sink<core::RejectedEvent> rejected,
                   std::shared_ptr<State> state = std::make_shared<State>());
  void on_start() override;
  void on(Batch b);
  void on(UseNets u);
  void on(TaskEnded m);
  void on_drained() override;

 private:
  actors::Address<MessengerProtocol> messenger_;
  actors::Address<InterpreterProtocol> interpreter_;
  actors::Sink<core::RejectedEvent> rejected_;
  std::shared_ptr<State> state_;
  InterpretBatch& pending_ = state_->pending;
  std::unordered_set<std::string>& traced_ = state_->traced;
};

// ---- UserActionDetector

using DetectorProtocol = std::variant<core::PhysicalEvent, core::ObjectCreated>;

/// Turns physical events (select, drag, release from an operator) into GRASP/RELEASE for the
/// Messenger, and rejects invalid sequences with a reason: GRASP of an object already held,
/// RELEASE of an object not held (or held by someone else), any event on an unknown object (a
/// part welded into a composite is named with the composite to drag instead).
class UserActionDetectorActor : public actors::Actor<DetectorProtocol> {
 public:
  /// Kept across restarts (see TaskInterpreterActor::State).
  struct State {
    Put pending;
    std::unordered_map<std::string, std::string> held_by;  // object -> operator ("" = free)
    std::unordered_map<std::string, std::string> part_of;  // a welded part -> its composite
    /// Physical events handled, and the drags among them (which end here: they only move the
    /// wireframe). Read by others once the runtime is idle.
    std::atomic<std::uint64_t> received{0}, drags{0};
    std::shared_ptr<Admission> admission;    ///< given back each admitted drag or rejection
    std::size_t max_batch = kMaxStageBatch;  ///< see kMaxStageBatch; 0: until drained
  };
  UserActionDetectorActor(actors::Address<MessengerProtocol> messenger,
                          actors::Sink<core::RejectedEvent> rejected,
                          std::shared_ptr<State> state = std::make_shared<State>());
  void on(core::PhysicalEvent e);
  void on(core::ObjectCreated c);
  /// Hands everything accepted since the last flush to the Messenger in one message.
  void on_drained() override;

 private:
  void reject(const core::PhysicalEvent& e, std::string reason);

  actors::Address<MessengerProtocol> messenger_;
  actors::Sink<core::RejectedEvent> rejected_;
  std::shared_ptr<State> state_;
  Put& pending_ = state_->pending;
  std::unordered_map<std::string, std::string>& held_by_ = state_->held_by;
};

/// The four units wired together, for the runner and for tests.
struct DeductionPipeline {
  actors::Address<DetectorProtocol> detector;
  actors::Address<MessengerProtocol> messenger;
  actors::Address<ManagerProtocol> manager;
  actors::Address<InterpreterProtocol> interpreter;
  std::shared_ptr<const UserActionDetectorActor::State> detector_state;
  std::shared_ptr<const TaskInterpreterActor::State> interpreter_state;
  /// Senders of physical events go through it (see Admission).
  std::shared_ptr<Admission> admission;

  /// What became of the physical events handled so far: each one the detector took is a drag
  /// (it only moves the wireframe), a logical event a net took, or a rejection with a reason
  /// (counted by whoever receives them). Read when the runtime is idle.
  struct Accounting {
    std::uint64_t received = 0, drags = 0, traced = 0;
  };
  [[nodiscard]] Accounting accounting() const {
    return {detector_state->received.load(), detector_state->drags.load(),
            interpreter_state->traced.load()};
  }
};

/// Spawns detector, messenger, manager and interpreter on `rt`; tasks and rejections go to the
/// given sinks, and each object's state in its task net to `states` (if connected).
/// `detector_mailbox` bounds the detector's mailbox (0: unbounded);
/// `max_in_flight` is the admission limit (see Admission; 0: none); `max_batch` the most events
/// the detector and the manager gather before passing them on (kMaxStageBatch; 0: as many as
/// come before their mailbox runs empty, which bench_deduction measures against). Each unit keeps
/// its state in an object of its own, and a message whose handler throws is handed again to the
/// instance its supervisor starts in place of the failed one: a unit that fails and restarts loses
/// nothing.
DeductionPipeline spawn_deduction(actors::Runtime& rt, std::shared_ptr<const TaskDBase> db,
                                  std::shared_ptr<const core::WorldQuery> world,
                                  actors::Sink<core::TaskDescription> tasks,
                                  actors::Sink<core::RejectedEvent> rejected,
                                  std::size_t detector_mailbox = 0, std::uint64_t max_in_flight = 0,
                                  actors::Sink<core::ObjectTaskState> states = {},
                                  std::size_t max_batch = kMaxStageBatch);

}  // namespace mrs::deduction
