#pragma once

#include <chrono>
#include <cstddef>
#include <memory>

#include "mrs/actors/actor.hpp"

namespace mrs::actors {

/// Runs actors on a pool of `threads` threads over one Asio `io_context`; each actor's handlers
/// run on its own `boost::asio::strand<any_io_executor>`, so an actor never runs on two threads
/// at once while different actors run in parallel.
///
/// An idle actor sent a message from inside a handler is drained next on the sending thread,
/// once the running drain is done (up to 32 drains in a row, then it goes to the back of the
/// queue): a pipeline's event passes through every stage before the thread turns to older work,
/// and a conversation between two actors pays no cross-thread wake-up per hop. Of two actors a
/// handler wakes, the last runs next and the other is queued as a continuation (`asio::defer`).
/// Messages from outside the pool are posted and wake an idle thread.
class ThreadPoolRuntime final : public Runtime {
 public:
  struct ShutdownOptions {
    bool drain = true;  ///< Let queued messages be handled first (bounded by `drain_timeout`).
    std::chrono::milliseconds drain_timeout{5000};
  };

  explicit ThreadPoolRuntime(std::size_t threads);
  ~ThreadPoolRuntime() override;

  [[nodiscard]] Duration now() const override;
  [[nodiscard]] std::size_t threads() const noexcept;

  /// Blocks until no actor has a message queued or being handled (armed timers do not count),
  /// or until `timeout` of wall time. Returns true if the system went idle. Call from outside
  /// the pool.
  bool wait_idle(std::chrono::milliseconds timeout);

  /// Orderly shutdown: refuse outside messages, drain (or not), stop actors in reverse spawn
  /// order, join the threads. Idempotent; the destructor calls it. Call from outside the pool.
  void shutdown(ShutdownOptions options);
  void shutdown() { shutdown(ShutdownOptions{}); }

  void schedule(CellBase& cell) override;
  void resume(CellBase& cell) override;
  void on_idle(CellBase& cell) override;
  detail::TimerToken arm_timer(CellBase& cell, std::uint64_t timer_id, Duration after) override;
  void disarm_timer(CellBase& cell, detail::TimerToken& token) override;
  void on_cell_stopped(CellBase& cell) override;

 private:
  void prepare_cell(CellBase& cell) override;
  void run_drains(CellBase& first);
  void defer_drains(CellBase& cell);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrs::actors
