#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/trace.hpp"

namespace mrs::actors {
namespace detail {
class TimerQueue;
}  // namespace detail

/// Runs actors on the calling thread, one delivery at a time, in an order chosen by a seeded
/// generator: the same seed gives the same schedule and the same trace digest, bit for bit;
/// different seeds explore different interleavings.
///
/// At each step it picks, uniformly among all deliverable channels, one channel and delivers its
/// oldest message. A channel is a (sender, receiver) pair of user messages, which keeps FIFO order
/// per pair as real actors guarantee, or a receiver's system lane (replies, timers, supervision).
/// Time is virtual: it stands still while messages are delivered and moves only in `advance`,
/// which fires due timers in time order.
///
/// Single-threaded: spawn, send and step from one thread.
class DeterministicRuntime final : public Runtime {
 public:
  /// Selects user messages for a fault. Unset fields match anything; `type` matches the message
  /// type's full name or its last components (`"Ping"` matches `mrs::tests::Ping`).
  struct MessageMatch {
    std::optional<ActorId> from;
    std::optional<ActorId> to;
    std::string type;
    std::uint64_t nth = 1;  ///< Apply to the nth matching delivery (1-based).
  };

  explicit DeterministicRuntime(std::uint64_t seed);
  ~DeterministicRuntime() override;

  [[nodiscard]] Duration now() const override { return now_; }

  /// Delivers one message. False if nothing is deliverable at the current virtual time.
  bool step();
  /// Steps until nothing is deliverable or `max_steps` deliveries; returns the number made.
  std::size_t run_until_idle(std::size_t max_steps = 100'000'000);
  /// Runs until idle, then moves virtual time forward by `by`, firing each due timer (and
  /// releasing each delayed message) at its own time and running until idle after each.
  void advance(Duration by);

  /// FNV-1a digest of every delivery so far (sender, receiver, type, virtual time) in order.
  [[nodiscard]] std::uint64_t trace_digest() const noexcept { return digest_.value(); }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] std::uint64_t seed() const noexcept { return seed_; }

  // ---- Fault injection.
  /// Drops the matching message (it is never delivered; a request's sender sees a timeout).
  void drop_message(MessageMatch match);
  /// Holds the matching message back for `by` of virtual time, then re-queues it at the back of
  /// the receiver's mailbox.
  void delay_message(MessageMatch match, Duration by);
  /// Makes `actor`'s handler throw on the nth user message delivered to it (1-based).
  void crash_actor(ActorId actor, std::uint64_t nth_message);
  /// Faults that have taken effect.
  [[nodiscard]] std::uint64_t faults_applied() const noexcept { return faults_applied_; }

  /// Orderly shutdown: refuse outside messages, run until idle (if `drain`), stop actors in
  /// reverse spawn order. Idempotent; the destructor calls it without draining.
  void shutdown(bool drain = true);

  void schedule(CellBase& cell) override;
  void resume(CellBase& cell) override;
  void on_idle(CellBase& cell) override;
  detail::TimerToken arm_timer(CellBase& cell, std::uint64_t timer_id, Duration after) override;
  void disarm_timer(CellBase& cell, detail::TimerToken& token) override;
  void record(const TraceEvent& event) override;

 private:
  enum class FaultKind { kDrop, kDelay };
  struct Fault {
    MessageMatch match;
    FaultKind kind;
    Duration delay{0};
    std::uint64_t seen = 0;
  };
  struct Held {
    std::shared_ptr<CellBase> cell;
    std::unique_ptr<detail::ErasedEnvelope> env;
  };

  void prepare_cell(CellBase& cell) override;
  Fault* match_fault(ActorId from, ActorId to, std::string_view type);

  std::uint64_t seed_;
  std::mt19937_64 rng_;
  Duration now_{0};
  std::uint64_t steps_ = 0;
  TraceDigest digest_;
  bool shut_down_ = false;

  std::vector<CellBase*> ready_;  // cells that may have something deliverable
  // Armed timers and held-back messages, by (due time, arming order).
  std::unique_ptr<detail::TimerQueue> timers_;
  std::map<std::pair<Duration, std::uint64_t>, Held> held_;

  std::vector<Fault> faults_;
  std::unordered_map<ActorId, std::uint64_t> crash_at_;
  std::unordered_map<ActorId, std::uint64_t> delivered_to_;
  std::uint64_t faults_applied_ = 0;
};

}  // namespace mrs::actors
