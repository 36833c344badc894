#pragma once

/// The cells of the actor runtime: an actor's mailbox, lifecycle, supervision, timers, pending
/// requests and metrics (`CellBase`), its typed mailbox (`ProtocolCell<P>`) and the exhaustive
/// visit of its handlers (`Cell<D>`); then the definitions of actor.hpp's templates. Included at
/// the end of actor.hpp; include that, not this.

#include <atomic>
#include <cassert>
#include <concepts>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/detail/block_queue.hpp"
#include "mrs/actors/detail/cycle_clock.hpp"
#include "mrs/actors/detail/envelope.hpp"
#include "mrs/actors/detail/spin_lock.hpp"
#include "mrs/actors/detail/type_name.hpp"
#include "mrs/actors/detail/unique_function.hpp"

namespace mrs::actors {

/// The part of an actor's cell that does not depend on its protocol: system messages, lifecycle,
/// supervision, timers, pending requests, metrics. Everything except the mailbox queues and the
/// counters is touched only from the cell's strand (or the deterministic runtime's one thread).
class CellBase : public std::enable_shared_from_this<CellBase> {
 public:
  /// kStarting until the first instance exists: user messages queue but are not delivered.
  enum class State { kStarting, kRunning, kSuspended, kStopped };

  CellBase(Runtime& rt, ActorId id, SpawnOptions options, std::shared_ptr<CellBase> supervisor);
  CellBase(const CellBase&) = delete;
  CellBase& operator=(const CellBase&) = delete;
  virtual ~CellBase();

  [[nodiscard]] ActorId id() const noexcept { return id_; }
  [[nodiscard]] const std::string& name() const noexcept { return options_.name; }
  [[nodiscard]] Runtime& runtime() const noexcept { return *runtime_; }
  [[nodiscard]] const SpawnOptions& options() const noexcept { return options_; }

  // ---- Any thread.

  /// Queues a system message; false if the cell has stopped (the message is then discarded).
  bool enqueue_system(detail::SystemEnvelope env);
  [[nodiscard]] bool stopped() const;
  [[nodiscard]] ActorMetrics metrics() const;

  // ---- Runtimes only.

  /// Handles up to `max_batch` queued messages, system messages first (thread-pool runtime).
  virtual void drain(std::size_t max_batch) = 0;
  /// Deterministic runtime: true if a system message is queued.
  [[nodiscard]] bool has_system();
  /// Deterministic runtime: handles the oldest system message.
  void deliver_one_system();
  /// Deterministic runtime: distinct senders of deliverable user messages, in queue order.
  virtual void user_senders(std::vector<ActorId>& out) = 0;
  /// Deterministic runtime: removes the oldest user message from `sender`.
  virtual std::unique_ptr<detail::ErasedEnvelope> extract_user_from(ActorId sender) = 0;
  /// Deterministic runtime: handles an extracted message; `inject_crash` makes the handler fail.
  virtual void deliver_extracted(detail::ErasedEnvelope& env, bool inject_crash) = 0;
  /// Deterministic runtime: puts a held-back message at the back of the mailbox.
  virtual void requeue(std::unique_ptr<detail::ErasedEnvelope> env) = 0;
  /// Deterministic runtime: re-arms scheduling when nothing is deliverable. Returns true if the
  /// cell still has something deliverable (and stays scheduled).
  bool settle_idle();
  /// Calls the instance's `on_drained` if nothing is queued any more (the runtimes call this
  /// after deliveries). Returns true if the hook queued new work for this actor.
  bool notify_if_drained();

  template <typename Slot>
  Slot& slot() noexcept {
    return static_cast<Slot&>(*slot_);
  }
  void set_slot(std::unique_ptr<detail::RuntimeSlot> s) { slot_ = std::move(s); }

  // ---- The running instance (its strand only).

  /// Sends a request on behalf of this actor; `on_reply` runs on this actor's strand.
  void register_request(std::uint64_t id, Duration timeout,
                        detail::UniqueFunction<void(detail::SysReply&)> on_reply);
  [[nodiscard]] std::uint64_t next_request_id() noexcept { return ++request_seq_; }
  std::uint64_t start_timer(Duration after, detail::UniqueFunction<void()> fn);
  void cancel_timer(std::uint64_t timer_id);
  void monitor(const std::shared_ptr<CellBase>& target);
  void request_stop() noexcept { stop_requested_ = true; }
  void adopt_child(std::shared_ptr<CellBase> child);

  /// Sends a reply (or error) to a requester; safe from any thread.
  static void send_reply(const detail::ReplyTo& to, ActorId from,
                         std::unique_ptr<detail::Box> value, std::optional<ActorError> error);

 protected:
  using Factory = detail::UniqueFunction<std::unique_ptr<ActorBase>()>;

  void set_factory(Factory f) { factory_ = std::move(f); }
  [[nodiscard]] ActorBase* instance() const noexcept { return instance_.get(); }

  void handle_system(detail::SystemEnvelope& env);
  /// Runs a user handler with failure handling, metrics and tracing around it.
  /// False if the handler failed.
  template <typename F>
  bool run_user_handler(ActorId sender, std::string_view type,
                        const std::optional<detail::ReplyTo>& reply_to, bool inject_crash, F&& fn);
  /// Called with the mailbox lock held, after a state change to stopped: the typed part drops its
  /// queued user messages and returns their reply addresses.
  virtual std::size_t take_all_user_locked(std::vector<detail::ReplyTo>& requests) = 0;
  [[nodiscard]] virtual std::size_t user_size_locked() const = 0;
  /// Marks the cell scheduled; returns true if the caller must ask the runtime to schedule it.
  bool mark_scheduled_locked() noexcept {
    if (scheduled_) return false;
    scheduled_ = true;
    return true;
  }
  void schedule();
  void note_enqueued_locked(std::size_t user_size) noexcept;
  void trace(ActorId sender, std::string_view type, bool system, Duration start, Duration duration);

  mutable detail::SpinLock mu_;  // guards the two queues, state_ and scheduled_
  std::deque<detail::SystemEnvelope> sys_;
  State state_ = State::kStarting;
  bool scheduled_ = false;

  std::atomic<std::uint64_t> handled_{0};
  std::atomic<std::uint64_t> system_handled_{0};
  std::atomic<std::size_t> high_water_{0};
  std::atomic<std::uint64_t> handler_cycles_{0};  // ticks of detail::cycle_now()
  std::atomic<std::uint64_t> rejected_full_{0};
  std::atomic<std::uint64_t> dropped_oldest_{0};
  std::atomic<std::uint64_t> dropped_on_stop_{0};
  std::atomic<std::uint64_t> late_replies_{0};
  std::atomic<std::uint64_t> timeouts_{0};
  std::atomic<std::uint64_t> failures_{0};
  std::atomic<std::uint64_t> restarts_{0};

 private:
  struct PendingRequest {
    detail::UniqueFunction<void(detail::SysReply&)> on_reply;
    std::uint64_t timer_id = 0;
  };
  struct Timer {
    detail::UniqueFunction<void()> fn;
    detail::TimerToken token;
  };

  void handle_failure(const std::string& what);
  void do_start();
  void do_restart();
  void do_stop(const std::string& reason);
  void on_child_failed(ActorId child, const std::string& what);
  void retire_instance();
  void call_hook(const char* hook, detail::UniqueFunction<void()> fn);
  void finish_handler();

  Runtime* runtime_;
  ActorId id_;
  SpawnOptions options_;
  std::weak_ptr<CellBase> supervisor_;
  std::unique_ptr<detail::RuntimeSlot> slot_;

  // Strand-only state.
  Factory factory_;
  std::unique_ptr<ActorBase> instance_;
  bool stop_requested_ = false;
  std::uint64_t request_seq_ = 0;
  std::uint64_t timer_seq_ = 0;
  std::unordered_map<std::uint64_t, PendingRequest> pending_;
  std::unordered_map<std::uint64_t, Timer> timers_;
  std::vector<std::weak_ptr<CellBase>> watchers_;
  std::vector<std::shared_ptr<CellBase>> children_;
  std::unordered_map<ActorId, std::vector<Duration>> child_restarts_;

  friend class Runtime;
  friend class ActorBase;
};

/// Typed address of an actor with protocol `P`: it accepts exactly the alternatives of `P`.
/// Copyable and cheap; keeps the actor's cell alive (never its instance). Sending to a stopped
/// actor is safe and reports `kStopped`.

/// The typed half of a cell: the user mailbox of protocol `P`.
template <typename P>
class ProtocolCell : public CellBase {
 public:
  using CellBase::CellBase;

  SendStatus enqueue(detail::Envelope<P>&& env);

  void drain(std::size_t max_batch) override;
  void user_senders(std::vector<ActorId>& out) override;
  std::unique_ptr<detail::ErasedEnvelope> extract_user_from(ActorId sender) override;
  void deliver_extracted(detail::ErasedEnvelope& env, bool inject_crash) override;
  void requeue(std::unique_ptr<detail::ErasedEnvelope> env) override;

 protected:
  /// Runs the handler for `env.msg` (exhaustive visit in `Cell<D>`).
  virtual void dispatch(detail::Envelope<P>& env) = 0;
  std::size_t take_all_user_locked(std::vector<detail::ReplyTo>& requests) override;
  [[nodiscard]] std::size_t user_size_locked() const override { return user_.size(); }

 private:
  void handle_user(detail::Envelope<P>& env, bool inject_crash);
  SendStatus reject(detail::Envelope<P>& env, ErrorCode code, const char* why);

  detail::BlockQueue<detail::Envelope<P>> user_;
};

/// The concrete cell of actor type `D`: knows `D` statically, so the visit over the protocol calls
/// `D::on` directly (no virtual call per message type).
template <typename D>
class Cell final : public ProtocolCell<typename D::Protocol> {
  using P = typename D::Protocol;

 public:
  template <typename... Args>
  Cell(Runtime& rt, ActorId id, SpawnOptions options, std::shared_ptr<CellBase> supervisor,
       Args&&... args)
      : ProtocolCell<P>(rt, id, std::move(options), std::move(supervisor)) {
    // Restart builds a fresh instance from copies of the spawn arguments.
    this->set_factory([... a = args]() mutable -> std::unique_ptr<ActorBase> {
      return std::make_unique<D>(a...);
    });
  }

 private:
  void dispatch(detail::Envelope<P>& env) override {
    D& actor = static_cast<D&>(*this->instance());
    std::visit([&](auto& msg) { invoke(actor, msg, env); }, env.msg);
  }

  template <typename M>
  void invoke(D& actor, M& msg, detail::Envelope<P>& env) {
    if constexpr (RequestMessage<M>) {
      using R = typename M::Reply;
      if constexpr (requires { actor.on(std::move(msg), std::declval<Promise<R>>()); }) {
        if (env.reply_to) {
          actor.on(std::move(msg), Promise<R>{*env.reply_to, this->id()});
        } else {
          actor.on(std::move(msg), Promise<R>{detail::ReplyTo{}, this->id()});
        }
      } else {
        static_assert(
            requires {
              { actor.on(std::move(msg)) } -> std::convertible_to<R>;
            },
            "actor has no handler for this request: define `Reply on(Msg)` or "
            "`void on(Msg, Promise<Reply>)`");
        R reply = actor.on(std::move(msg));
        if (env.reply_to) {
          CellBase::send_reply(*env.reply_to, this->id(),
                               std::make_unique<detail::TypedBox<R>>(std::move(reply)),
                               std::nullopt);
        }
      }
    } else {
      static_assert(
          requires { actor.on(std::move(msg)); },
          "actor has no handler for this message type: define `void on(Msg)`");
      actor.on(std::move(msg));
    }
  }
};

// ---------------------------------------------------------------------------------------------
// Template definitions.

template <typename R>
void Promise<R>::deliver(R value) {
  if (!to_) return;
  CellBase::send_reply(*to_, responder_, std::make_unique<detail::TypedBox<R>>(std::move(value)),
                       std::nullopt);
  to_.reset();
}

template <typename R>
void Promise<R>::fail(ActorError error) {
  if (!to_) return;
  CellBase::send_reply(*to_, responder_, nullptr, std::move(error));
  to_.reset();
}

template <typename P>
Address<P> Actor<P>::self() const {
  return Address<P>{std::static_pointer_cast<ProtocolCell<P>>(cell().shared_from_this())};
}

template <typename P>
ActorId Actor<P>::id() const noexcept {
  return cell().id();
}

template <typename P>
Runtime& Actor<P>::runtime() const noexcept {
  return cell().runtime();
}

template <typename P>
template <typename Q, typename M, typename F>
requires RequestMessage<std::decay_t<M>> && detail::IsAlternative<std::decay_t<M>, Q>::value &&
    std::invocable<F&, Reply<typename std::decay_t<M>::Reply>>
void Actor<P>::request(const Address<Q>& to, M&& msg, Duration timeout, F&& on_reply) {
  using R = typename std::decay_t<M>::Reply;
  CellBase& me = cell();
  const auto rid = me.next_request_id();
  me.register_request(rid, timeout, [f = std::forward<F>(on_reply)](detail::SysReply& r) mutable {
    if (r.error) {
      f(Reply<R>{core::Failure{std::move(*r.error)}});
    } else {
      auto& box = static_cast<detail::TypedBox<R>&>(*r.payload);
      f(Reply<R>{std::move(box.value)});
    }
  });
  to.cell()->enqueue(detail::Envelope<Q>{me.id(), Q{std::forward<M>(msg)},
                                         detail::ReplyTo{me.shared_from_this(), rid}});
}

template <typename P>
std::uint64_t Actor<P>::after(Duration delay, detail::UniqueFunction<void()> fn) {
  return cell().start_timer(delay, std::move(fn));
}

template <typename P>
void Actor<P>::cancel_timer(std::uint64_t timer_id) {
  cell().cancel_timer(timer_id);
}

template <typename P>
void Actor<P>::monitor(const ActorRef& target) {
  cell().monitor(target.cell());
}

template <typename P>
void Actor<P>::stop() noexcept {
  cell().request_stop();
}

template <typename P>
ActorId Address<P>::current_sender() noexcept {
  return detail::tl_current_cell != nullptr ? detail::tl_current_cell->id() : ActorId{};
}

template <typename P>
Duration Actor<P>::now() const {
  return cell().runtime().now();
}

template <typename P>
template <typename D, typename... Args>
Address<typename D::Protocol> Actor<P>::spawn_child(SpawnOptions options, Args&&... args) {
  auto addr = cell().runtime().template spawn_under<D>(
      cell().shared_from_this(), std::move(options), std::forward<Args>(args)...);
  cell().adopt_child(addr.cell());
  return addr;
}

template <typename D, typename... Args>
Address<typename D::Protocol> Runtime::spawn_under(std::shared_ptr<CellBase> supervisor,
                                                   SpawnOptions options, Args&&... args) {
  static_assert(std::is_base_of_v<Actor<typename D::Protocol>, D>,
                "an actor derives from mrs::actors::Actor<Protocol>");
  const ActorId id{next_id_.fetch_add(1) + 1};
  auto cell = std::make_shared<Cell<D>>(*this, id, std::move(options), std::move(supervisor),
                                        std::forward<Args>(args)...);
  prepare_cell(*cell);
  register_cell(cell);
  cell->enqueue_system(detail::SystemEnvelope{ActorId{}, detail::SysStart{}});
  return Address<typename D::Protocol>{std::move(cell)};
}

template <typename F>
bool CellBase::run_user_handler(ActorId sender, std::string_view type,
                                const std::optional<detail::ReplyTo>& reply_to, bool inject_crash,
                                F&& fn) {
  bool ok = true;
  const bool tracing = runtime_->tracing();
  const auto t0 = detail::cycle_now();
  const Duration start = tracing ? runtime_->now() : Duration{0};
  {
    detail::CurrentCellScope scope(this);
    try {
      if (inject_crash) throw std::runtime_error("injected fault");
      fn();
    } catch (const std::exception& e) {
      ok = false;
      if (reply_to) {
        send_reply(*reply_to, id_, nullptr,
                   ActorError{ErrorCode::kHandlerFailed,
                              std::string("handler of ") + name() + " failed: " + e.what()});
      }
      handle_failure(std::string(type) + ": " + e.what());
    } catch (...) {
      ok = false;
      if (reply_to) {
        send_reply(*reply_to, id_, nullptr,
                   ActorError{ErrorCode::kHandlerFailed, "handler of " + name() + " failed"});
      }
      handle_failure(std::string(type) + ": unknown exception");
    }
  }
  handled_.store(handled_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  handler_cycles_.store(
      handler_cycles_.load(std::memory_order_relaxed) + (detail::cycle_now() - t0),
      std::memory_order_relaxed);
  if (tracing) trace(sender, type, false, start, runtime_->now() - start);
  finish_handler();
  return ok;
}

template <typename P>
SendStatus ProtocolCell<P>::reject(detail::Envelope<P>& env, ErrorCode code, const char* why) {
  if (env.reply_to) {
    send_reply(*env.reply_to, this->id(), nullptr, ActorError{code, this->name() + ": " + why});
  }
  return code == ErrorCode::kMailboxFull ? SendStatus::kMailboxFull : SendStatus::kStopped;
}

template <typename P>
SendStatus ProtocolCell<P>::enqueue(detail::Envelope<P>&& env) {
  std::optional<detail::Envelope<P>> dropped;
  bool must_schedule = false;
  {
    std::unique_lock lock(this->mu_);
    if (this->state_ == State::kStopped || (!env.sender.valid() && !this->runtime().accepting())) {
      lock.unlock();
      return reject(env, ErrorCode::kActorStopped, "actor has stopped");
    }
    const auto& mb = this->options().mailbox;
    if (mb.capacity != 0 && user_.size() >= mb.capacity) {
      if (mb.overflow == OverflowPolicy::kReject) {
        this->rejected_full_.fetch_add(1, std::memory_order_relaxed);
        lock.unlock();
        return reject(env, ErrorCode::kMailboxFull, "mailbox is full");
      }
      dropped.emplace(std::move(user_.front()));
      user_.pop_front();
      this->dropped_oldest_.fetch_add(1, std::memory_order_relaxed);
    }
    user_.push_back(std::move(env));
    this->note_enqueued_locked(user_.size());
    must_schedule = this->state_ == State::kRunning && this->mark_scheduled_locked();
  }
  if (dropped && dropped->reply_to) {
    send_reply(*dropped->reply_to, this->id(), nullptr,
               ActorError{ErrorCode::kDropped, this->name() + ": dropped by a full mailbox"});
  }
  if (must_schedule) this->schedule();
  return SendStatus::kOk;
}

template <typename P>
void ProtocolCell<P>::handle_user(detail::Envelope<P>& env, bool inject_crash) {
  const std::string_view type = std::visit(
      [](const auto& m) { return detail::type_name<std::decay_t<decltype(m)>>(); }, env.msg);
  if constexpr (std::is_copy_constructible_v<P>) {
    const auto& supervision = this->options().supervision;
    if (supervision.redeliver_failed && supervision.policy == FailurePolicy::kRestart &&
        !env.reply_to) {
      P copy = env.msg;  // the handler may take the message apart
      if (!this->run_user_handler(env.sender, type, env.reply_to, inject_crash,
                                  [&] { dispatch(env); })) {
        // Suspended until the supervisor's restart: the fresh instance gets it first.
        std::lock_guard lock(this->mu_);
        if (this->state_ == State::kSuspended) {
          user_.push_front(detail::Envelope<P>{env.sender, std::move(copy), std::nullopt});
        }
      }
      return;
    }
  }
  this->run_user_handler(env.sender, type, env.reply_to, inject_crash, [&] { dispatch(env); });
}

template <typename P>
void ProtocolCell<P>::drain(std::size_t max_batch) {
  bool drained_notified = false;
  for (std::size_t i = 0; i < max_batch; ++i) {
    std::unique_lock lock(this->mu_);
    if (!this->sys_.empty()) {
      detail::SystemEnvelope s = std::move(this->sys_.front());
      this->sys_.pop_front();
      lock.unlock();
      this->handle_system(s);
      drained_notified = false;
      continue;
    }
    if (this->state_ == State::kRunning && !user_.empty()) {
      detail::Envelope<P> e = std::move(user_.front());
      user_.pop_front();
      lock.unlock();
      handle_user(e, false);
      // What this message batched is flushed at the next empty mailbox, even when a message
      // came while on_drained ran (it is this one): without this, it waited for another.
      drained_notified = false;
      continue;
    }
    lock.unlock();
    // Give the actor its chance to flush what it batched; that may queue more work for it.
    if (!drained_notified && this->notify_if_drained()) {
      drained_notified = true;
      continue;
    }
    lock.lock();
    if (!this->sys_.empty() || (this->state_ == State::kRunning && !user_.empty())) continue;
    this->scheduled_ = false;
    lock.unlock();
    this->runtime().on_idle(*this);
    return;
  }
  // Batch used up with work left: go to the back of the executor's queue, for fairness.
  this->runtime().resume(*this);
}

template <typename P>
void ProtocolCell<P>::user_senders(std::vector<ActorId>& out) {
  std::lock_guard lock(this->mu_);
  if (this->state_ != State::kRunning) return;
  for (const auto& e : user_) {
    bool seen = false;
    for (const auto s : out) seen = seen || s == e.sender;
    if (!seen) out.push_back(e.sender);
  }
}

template <typename P>
std::unique_ptr<detail::ErasedEnvelope> ProtocolCell<P>::extract_user_from(ActorId sender) {
  std::lock_guard lock(this->mu_);
  for (auto it = user_.begin(); it != user_.end(); ++it) {
    if (it->sender == sender) {
      auto out = std::make_unique<detail::TypedErasedEnvelope<P>>(std::move(*it));
      user_.erase(it);
      return out;
    }
  }
  return nullptr;
}

template <typename P>
void ProtocolCell<P>::deliver_extracted(detail::ErasedEnvelope& env, bool inject_crash) {
  handle_user(static_cast<detail::TypedErasedEnvelope<P>&>(env).env, inject_crash);
}

template <typename P>
void ProtocolCell<P>::requeue(std::unique_ptr<detail::ErasedEnvelope> env) {
  auto& typed = static_cast<detail::TypedErasedEnvelope<P>&>(*env);
  bool must_schedule = false;
  {
    std::lock_guard lock(this->mu_);
    if (this->state_ == State::kStopped) {
      this->dropped_on_stop_.fetch_add(1, std::memory_order_relaxed);
    } else {
      user_.push_back(std::move(typed.env));
      this->note_enqueued_locked(user_.size());
      must_schedule = this->state_ == State::kRunning && this->mark_scheduled_locked();
    }
  }
  if (must_schedule) this->schedule();
}

template <typename P>
std::size_t ProtocolCell<P>::take_all_user_locked(std::vector<detail::ReplyTo>& requests) {
  const std::size_t n = user_.size();
  for (auto& e : user_) {
    if (e.reply_to) requests.push_back(std::move(*e.reply_to));
  }
  user_.clear();
  return n;
}

}  // namespace mrs::actors
