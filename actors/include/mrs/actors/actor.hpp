#pragma once

/// The actor model of MRS: typed protocols, typed addresses, actors, and the runtime interface the
/// two schedulers (`ThreadPoolRuntime`, `DeterministicRuntime`) implement.
///
/// An actor is a class deriving from `Actor<Protocol>`, where `Protocol` is a `std::variant` of
/// message types, with one `on(...)` overload per message type. A message type that declares
/// `using Reply = R;` is a request: its handler returns an `R` (or takes a `Promise<R>` as a second
/// argument to answer later). A missing handler is a compile error, so adding a message to a
/// protocol breaks the build wherever it is not handled.
///
/// This header is what actor code uses: actors, addresses, promises and the runtime's interface.
/// The cells that carry them (mailboxes, supervision, timers) are in `detail/cell.hpp`, which it
/// includes at its end. Neither includes Asio: only the runtimes' sources do.

#include <atomic>
#include <cassert>
#include <concepts>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/actors/detail/envelope.hpp"
#include "mrs/actors/detail/unique_function.hpp"
#include "mrs/actors/fwd.hpp"
#include "mrs/actors/types.hpp"

namespace mrs::actors {

/// The instance part of an actor that the runtime sees without knowing its protocol: the
/// lifecycle hooks. User code derives from `Actor<P>`, not from this.
class ActorBase {
 public:
  ActorBase() = default;
  ActorBase(const ActorBase&) = delete;
  ActorBase& operator=(const ActorBase&) = delete;
  virtual ~ActorBase() = default;

  /// Runs first on the actor's strand, after spawn and after each restart.
  virtual void on_start() {}
  /// Runs last, when the actor stops or this instance is replaced by a restart.
  virtual void on_stop() {}
  /// A monitored actor stopped.
  virtual void on_down(ActorId /*who*/, const std::string& /*reason*/) {}
  /// A child of this actor failed; called before its policy is applied.
  virtual void on_child_failed(ActorId /*child*/, const std::string& /*what*/) {}
  /// The mailbox has just run empty after handling messages: the moment to flush work an actor
  /// batches up (one message downstream for many upstream), without adding latency when idle.
  virtual void on_drained() {}

 private:
  friend class CellBase;
  CellBase* cell_ = nullptr;

 protected:
  [[nodiscard]] CellBase& cell() const noexcept { return *cell_; }
};

/// Untyped handle on an actor: enough to stop it, monitor it, or read its metrics. Holding one
/// keeps the actor's cell (not its instance) alive, so it is always safe to use.
class ActorRef {
 public:
  ActorRef() = default;
  explicit ActorRef(std::shared_ptr<CellBase> cell) : cell_(std::move(cell)) {}

  [[nodiscard]] ActorId id() const noexcept;
  [[nodiscard]] bool valid() const noexcept { return cell_ != nullptr; }
  /// Asks the actor to stop; queued messages are dropped, queued requests get an error reply.
  void stop(std::string reason = "stopped by request") const;
  [[nodiscard]] ActorMetrics metrics() const;
  [[nodiscard]] const std::shared_ptr<CellBase>& cell() const noexcept { return cell_; }

 private:
  std::shared_ptr<CellBase> cell_;
};

template <typename P>
class Address {
 public:
  using Protocol = P;

  Address() = default;
  explicit Address(std::shared_ptr<ProtocolCell<P>> cell) : cell_(std::move(cell)) {}

  [[nodiscard]] ActorId id() const noexcept { return cell_ ? cell_->id() : ActorId{}; }
  [[nodiscard]] bool valid() const noexcept { return cell_ != nullptr; }
  [[nodiscard]] ActorRef ref() const { return ActorRef{cell_}; }

  /// Fire-and-forget. The sender is the actor whose handler is running on this thread, if any.
  template <typename M>
  requires detail::IsAlternative<std::decay_t<M>, P>::value SendStatus send(M&& msg)
  const {
    assert(cell_ && "send on an empty Address");
    return cell_->enqueue(detail::Envelope<P>{current_sender(), P{std::forward<M>(msg)}, {}});
  }

  [[nodiscard]] const std::shared_ptr<ProtocolCell<P>>& cell() const noexcept { return cell_; }

  friend bool operator==(const Address& a, const Address& b) noexcept { return a.cell_ == b.cell_; }

 private:
  static ActorId current_sender() noexcept;

  std::shared_ptr<ProtocolCell<P>> cell_;
};

/// A request's answer, to be given later (from this actor, another actor, or any thread).
/// If it is destroyed unanswered, the requester gets a `kDropped` error, so nothing waits forever.
template <typename R>
class Promise {
 public:
  Promise(detail::ReplyTo to, ActorId responder)
      : to_(std::move(to)), responder_(responder), unwinding_at_(std::uncaught_exceptions()) {}
  Promise(Promise&& other) noexcept
      : to_(std::exchange(other.to_, std::nullopt)),
        responder_(other.responder_),
        unwinding_at_(other.unwinding_at_) {}
  Promise& operator=(Promise&& other) noexcept {
    if (this != &other) {
      abandon();
      to_ = std::exchange(other.to_, std::nullopt);
      responder_ = other.responder_;
      unwinding_at_ = other.unwinding_at_;
    }
    return *this;
  }
  Promise(const Promise&) = delete;
  Promise& operator=(const Promise&) = delete;
  ~Promise() { abandon(); }

  [[nodiscard]] bool pending() const noexcept { return to_.has_value(); }

  /// Answers the request (once; later calls do nothing).
  void deliver(R value);
  /// Answers the request with an error (once).
  void fail(ActorError error);

 private:
  void abandon() {
    // Destroyed by an exception out of the handler: the runtime answers kHandlerFailed instead.
    if (std::uncaught_exceptions() > unwinding_at_) return;
    if (to_) fail(ActorError{ErrorCode::kDropped, "the request was never answered"});
  }

  std::optional<detail::ReplyTo> to_;
  ActorId responder_;
  int unwinding_at_ = 0;
};

template <typename M>
concept RequestMessage = requires {
  typename M::Reply;
};

/// Base of every actor with protocol `P` (a `std::variant` of message types).
///
/// State lives in the derived class and is touched only from handlers, which the runtime runs one
/// at a time on the actor's strand: no locks in actor code. The constructor must not send; use
/// `on_start`, which runs on the strand.
template <typename P>
class Actor : public ActorBase {
 public:
  using Protocol = P;

 protected:
  [[nodiscard]] Address<P> self() const;
  [[nodiscard]] ActorId id() const noexcept;
  [[nodiscard]] Duration now() const;
  [[nodiscard]] Runtime& runtime() const noexcept;

  /// Sends `msg` to `to` and calls `on_reply(Reply<M::Reply>)` on this actor's strand exactly once:
  /// with the reply, or with an error (timeout, receiver stopped, mailbox full, handler failed).
  /// A reply that arrives after the timeout is discarded and counted as a late reply.
  template <typename Q, typename M, typename F>
  requires RequestMessage<std::decay_t<M>> && detail::IsAlternative<std::decay_t<M>, Q>::value &&
      std::invocable<F&, Reply<typename std::decay_t<M>::Reply>>
  void request(const Address<Q>& to, M&& msg, Duration timeout, F&& on_reply);

  /// Runs `fn` on this actor's strand after `delay` (virtual time on the deterministic runtime).
  std::uint64_t after(Duration delay, detail::UniqueFunction<void()> fn);
  void cancel_timer(std::uint64_t timer_id);

  /// Asks to be told (`on_down`) when `target` stops; at once if it already has.
  void monitor(const ActorRef& target);
  template <typename Q>
  void monitor(const Address<Q>& target) {
    monitor(target.ref());
  }

  /// Stops this actor when the current handler returns.
  void stop() noexcept;

  /// Spawns an actor supervised by this one.
  template <typename D, typename... Args>
  Address<typename D::Protocol> spawn_child(SpawnOptions options, Args&&... args);
};

/// What every runtime provides to cells and to the code that builds an actor system. The two
/// implementations differ only in how deliveries are scheduled and how time passes.
class Runtime {
 public:
  Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
  virtual ~Runtime();

  /// Creates actor `D` (constructed from copies of `args`, again on each restart) under the root
  /// supervisor. Safe from any thread and from handlers.
  template <typename D, typename... Args>
  Address<typename D::Protocol> spawn(SpawnOptions options, Args&&... args) {
    return spawn_under<D>(nullptr, std::move(options), std::forward<Args>(args)...);
  }

  /// Time since the runtime started (virtual on the deterministic runtime).
  [[nodiscard]] virtual Duration now() const = 0;

  /// Installs the delivery trace hook. Call before spawning; not thread-safe against deliveries.
  void set_trace_hook(TraceHook hook) {
    trace_hook_ = std::move(hook);
    tracing_ = tracing_ || static_cast<bool>(trace_hook_);
  }
  /// True if deliveries are reported to `record` (a hook is set, or the runtime digests traces).
  [[nodiscard]] bool tracing() const noexcept { return tracing_; }
  /// Reports one delivery: to the hook, and to the runtime's own digest where it keeps one.
  virtual void record(const TraceEvent& event);

  /// Snapshot of every actor's counters, in spawn order. Safe from any thread.
  [[nodiscard]] std::vector<ActorMetrics> metrics() const;
  /// Failures that reached the root supervisor with an escalate policy (or too many restarts).
  [[nodiscard]] std::uint64_t escalations() const noexcept { return escalations_.load(); }
  /// False once shutdown has begun: sends from outside any actor are then refused.
  [[nodiscard]] bool accepting() const noexcept { return accepting_.load(); }

  // ---- For cells.
  /// A cell went from idle to having work.
  virtual void schedule(CellBase& cell) = 0;
  /// A cell used up its batch with work left (thread-pool runtime).
  virtual void resume(CellBase& cell) = 0;
  /// A cell ran out of deliverable work (thread-pool runtime).
  virtual void on_idle(CellBase& cell) = 0;
  virtual detail::TimerToken arm_timer(CellBase& cell, std::uint64_t timer_id, Duration after) = 0;
  virtual void disarm_timer(CellBase& cell, detail::TimerToken& token) = 0;
  virtual void on_cell_stopped(CellBase& cell);
  void root_supervise(CellBase& child, const std::string& what);

 protected:
  template <typename D, typename... Args>
  Address<typename D::Protocol> spawn_under(std::shared_ptr<CellBase> supervisor,
                                            SpawnOptions options, Args&&... args);
  /// Cells in spawn order (copy of the list; cells stay alive until the runtime is destroyed).
  [[nodiscard]] std::vector<std::shared_ptr<CellBase>> cells() const;
  /// Lets a runtime give a new cell its scheduling data before it can receive anything.
  virtual void prepare_cell(CellBase& cell) = 0;
  void stop_accepting() noexcept { accepting_.store(false); }
  void enable_tracing() noexcept { tracing_ = true; }

 private:
  void register_cell(std::shared_ptr<CellBase> cell);

  TraceHook trace_hook_;
  bool tracing_ = false;
  mutable std::mutex registry_mu_;
  std::vector<std::shared_ptr<CellBase>> cells_;
  std::unordered_map<ActorId, std::vector<Duration>> root_restarts_;
  std::atomic<std::uint32_t> next_id_{0};
  std::atomic<std::uint64_t> escalations_{0};
  std::atomic<bool> accepting_{true};

  template <typename Q>
  friend class Actor;
};

}  // namespace mrs::actors

// The cells behind the addresses, and the definitions of the templates above.
#include "mrs/actors/detail/cell.hpp"  // IWYU pragma: export
