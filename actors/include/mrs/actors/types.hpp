#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "mrs/core/result.hpp"
#include "mrs/core/strong_id.hpp"

namespace mrs::actors {

struct ActorTag;
/// Identifies an actor within one runtime. Assigned 1, 2, 3... in spawn order, so ids (and traces
/// that mention them) are the same in every run that spawns in the same order.
using ActorId = core::Id<ActorTag>;

/// Time since the runtime started: virtual time on the deterministic runtime, the steady clock on
/// the thread-pool runtime. Actor code reads it through `now()` and never from a clock of its own.
using Duration = std::chrono::nanoseconds;

/// Why a request got no normal reply, or why a message was not delivered.
enum class ErrorCode {
  kTimeout,        ///< No reply within the request's timeout.
  kActorStopped,   ///< The receiver has stopped (or stopped before it handled the request).
  kMailboxFull,    ///< The receiver's bounded mailbox rejected the message.
  kDropped,        ///< The message was dropped (drop-oldest overflow, or an unanswered promise).
  kHandlerFailed,  ///< The receiver's handler threw while handling the request.
};

[[nodiscard]] std::string_view to_string(ErrorCode code) noexcept;

/// An error reply: what happened, and a message a person can read.
struct ActorError {
  ErrorCode code;
  std::string message;
};

/// What a request's reply callback receives: the reply value or the reason there is none.
template <typename T>
using Reply = core::Result<T, ActorError>;

/// Outcome of a fire-and-forget send, known at once to the sender.
enum class SendStatus {
  kOk,           ///< Queued for delivery.
  kMailboxFull,  ///< Rejected by a bounded mailbox with the reject policy.
  kStopped,      ///< The receiver has stopped, or the runtime no longer accepts outside messages.
};

/// What a bounded mailbox does with a message that does not fit. System messages (replies,
/// timers, stop, supervision) never count against the bound and are never dropped.
enum class OverflowPolicy {
  kReject,  ///< Refuse the new message: the sender sees `kMailboxFull`, a request gets an error.
  kDropOldest,  ///< Drop the oldest queued message (a dropped request gets a `kDropped` error).
};

struct MailboxOptions {
  std::size_t capacity = 0;  ///< Maximum queued user messages; 0 means unbounded.
  OverflowPolicy overflow = OverflowPolicy::kReject;
};

/// What an actor's supervisor does when one of the actor's handlers throws.
enum class FailurePolicy {
  kRestart,   ///< Replace the actor with a fresh instance; its mailbox and address are kept.
  kStop,      ///< Stop the actor; monitors are told.
  kEscalate,  ///< Stop the actor and fail the supervisor in turn.
};

struct SupervisionOptions {
  FailurePolicy policy = FailurePolicy::kRestart;
  /// More restarts than this within `window` turn a restart into an escalation.
  int max_restarts = 3;
  Duration window = std::chrono::seconds(10);
  /// With kRestart: the message whose handler threw is delivered again, first, to the fresh
  /// instance (at least once instead of at most once). Only for messages without a reply
  /// address (a failed request is answered with the error) and copyable protocols (the handler
  /// may have taken the message apart). A message that fails every time uses up `max_restarts`
  /// and escalates. State the actor must keep across a restart belongs in an object its spawn
  /// arguments share with every instance.
  bool redeliver_failed = false;
};

struct SpawnOptions {
  std::string name;  ///< For logs, metrics and traces; need not be unique.
  MailboxOptions mailbox;
  SupervisionOptions supervision;
};

/// A snapshot of one actor's counters, readable from any thread while the runtime runs.
struct ActorMetrics {
  ActorId id;
  std::string name;
  bool stopped = false;
  std::uint64_t handled = 0;         ///< User messages handled.
  std::uint64_t system_handled = 0;  ///< Replies, timers, supervision messages handled.
  std::size_t mailbox_size = 0;
  std::size_t mailbox_high_water = 0;
  Duration handler_time{0};  ///< Wall time spent in this actor's handlers.
  std::uint64_t rejected_full = 0;
  std::uint64_t dropped_oldest = 0;
  std::uint64_t dropped_on_stop = 0;
  std::uint64_t late_replies = 0;  ///< Replies that arrived after their request had timed out.
  std::uint64_t timeouts = 0;
  std::uint64_t failures = 0;
  std::uint64_t restarts = 0;
};

/// One delivery, as seen by the trace hook: who sent what to whom, when, and for how long the
/// receiver's handler ran. `type` is the message type's name, or `sys:<kind>` for system messages.
struct TraceEvent {
  Duration time{0};
  Duration duration{0};
  ActorId sender;
  ActorId receiver;
  std::string_view type;
  bool system = false;
};

/// Called once per delivery, on the thread that delivered it; with the thread-pool runtime it is
/// called from several threads at once and must be thread-safe.
using TraceHook = std::function<void(const TraceEvent&)>;

}  // namespace mrs::actors
