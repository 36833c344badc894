#include "mrs/actors/thread_pool_runtime.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <thread>
#include <utility>
#include <vector>

#include "asio.hpp"
#include "timer_queue.hpp"

namespace asio = boost::asio;

namespace mrs::actors {
namespace {

/// Messages one drain handles before yielding its thread to other actors.
constexpr std::size_t kBatch = 64;
/// Drains one executor handler runs at most: the first, then each next cell in turn. Then the
/// next cell goes to the back of the executor's queue, so two actors that keep sending to each
/// other do not hold a thread from the rest.
constexpr int kChain = 32;

struct PoolSlot final : detail::RuntimeSlot {
  explicit PoolSlot(asio::strand<asio::any_io_executor> s) : strand(std::move(s)) {}
  asio::strand<asio::any_io_executor> strand;
};

// The pool whose drains run on this thread now, and the cell whose drain runs next here: the
// last one a handler here sent to that was idle.
thread_local const ThreadPoolRuntime* tl_pool = nullptr;
thread_local CellBase* tl_next = nullptr;

struct PoolScope {
  explicit PoolScope(const ThreadPoolRuntime* pool) : outer(std::exchange(tl_pool, pool)) {}
  PoolScope(const PoolScope&) = delete;
  PoolScope& operator=(const PoolScope&) = delete;
  ~PoolScope() { tl_pool = outer; }
  const ThreadPoolRuntime* outer;
};

}  // namespace

struct ThreadPoolRuntime::Impl {
  explicit Impl(std::size_t n)
      : io(static_cast<int>(n)), work(asio::make_work_guard(io)), thread_count(n) {}

  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work;
  std::size_t thread_count;
  std::vector<std::thread> threads;
  std::chrono::steady_clock::time_point epoch = std::chrono::steady_clock::now();

  // Cells with work queued or running. Zero means idle.
  std::atomic<std::int64_t> busy{0};
  std::mutex idle_mu;
  std::condition_variable idle_cv;

  std::mutex stop_mu;
  std::condition_variable stop_cv;
  bool shut_down = false;

  // One thread fires every actor timer: arming is a map insert under a mutex, and the thread is
  // woken only when a new timer is due before all others.
  std::mutex timer_mu;
  std::condition_variable timer_cv;
  detail::TimerQueue timers;
  bool timers_stop = false;
  std::thread timer_thread;

  void run_timers() {
    std::vector<detail::TimerQueue::Due> due;
    std::unique_lock lock(timer_mu);
    while (!timers_stop) {
      const auto next = timers.next_due();
      const auto now = std::chrono::steady_clock::now() - epoch;
      if (next && *next <= now) {
        timers.pop_due(std::chrono::duration_cast<Duration>(now), due);
        lock.unlock();
        for (const auto& d : due) {
          d.cell->enqueue_system(detail::SystemEnvelope{ActorId{}, detail::SysTimer{d.timer_id}});
        }
        due.clear();
        lock.lock();
      } else if (next) {
        timer_cv.wait_until(lock, epoch + *next);
      } else {
        timer_cv.wait(lock);
      }
    }
  }
};

ThreadPoolRuntime::ThreadPoolRuntime(std::size_t threads)
    : impl_(std::make_unique<Impl>(threads == 0 ? 1 : threads)) {
  // spdlog makes its registry and default logger on first use. Made here, before the threads
  // start, so that two actors' first log lines on two threads do not race to make them (TSan
  // saw one actor's thread read the logger the other's was making: libspdlog is not
  // instrumented, so the guard of its function-local static is invisible to TSan).
  (void)spdlog::default_logger_raw();
  for (std::size_t i = 0; i < impl_->thread_count; ++i) {
    impl_->threads.emplace_back([this] { impl_->io.run(); });
  }
  impl_->timer_thread = std::thread([this] { impl_->run_timers(); });
}

ThreadPoolRuntime::~ThreadPoolRuntime() {
  shutdown();
  // Strands and timers belong to the io_context: release them before it goes.
  for (const auto& c : cells()) c->set_slot(nullptr);
}

Duration ThreadPoolRuntime::now() const {
  return std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now() - impl_->epoch);
}

std::size_t ThreadPoolRuntime::threads() const noexcept { return impl_->thread_count; }

void ThreadPoolRuntime::prepare_cell(CellBase& cell) {
  cell.set_slot(std::make_unique<PoolSlot>(
      asio::strand<asio::any_io_executor>(asio::any_io_executor(impl_->io.get_executor()))));
}

// A cell has at most one drain queued or running (it is scheduled again only once a drain has
// found it idle, under the cell's lock), so a drain run here, outside the cell's strand, still
// runs alone; the cell's lock orders it after the cell's drain before, on whatever thread.
void ThreadPoolRuntime::run_drains(CellBase& first) {
  {
    PoolScope scope(this);
    first.drain(kBatch);
    for (int n = 1; n < kChain && tl_next != nullptr; ++n) {
      std::exchange(tl_next, nullptr)->drain(kBatch);
    }
  }
  if (CellBase* next = std::exchange(tl_next, nullptr)) defer_drains(*next);
}

void ThreadPoolRuntime::defer_drains(CellBase& cell) {
  // A continuation of the running handler: on this thread's private queue until the handler
  // returns, then at the back of the executor's, without waking another thread for it.
  asio::defer(cell.slot<PoolSlot>().strand, [this, c = &cell] { run_drains(*c); });
}

void ThreadPoolRuntime::schedule(CellBase& cell) {
  impl_->busy.fetch_add(1, std::memory_order_relaxed);
  if (tl_pool == this) {
    // Sent from a handler on this pool: the receiver runs next on this thread, once the running
    // drain is done, as the next stage of a pipeline should (an event goes through every stage
    // before the thread turns to older work). The cell that was to run next goes to the queue.
    if (CellBase* older = std::exchange(tl_next, &cell)) defer_drains(*older);
    return;
  }
  asio::post(cell.slot<PoolSlot>().strand, [this, c = &cell] { run_drains(*c); });
}

void ThreadPoolRuntime::resume(CellBase& cell) {
  asio::post(cell.slot<PoolSlot>().strand, [this, c = &cell] { run_drains(*c); });
}

void ThreadPoolRuntime::on_idle(CellBase& /*cell*/) {
  if (impl_->busy.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    std::lock_guard lock(impl_->idle_mu);
    impl_->idle_cv.notify_all();
  }
}

detail::TimerToken ThreadPoolRuntime::arm_timer(CellBase& cell, std::uint64_t timer_id,
                                                Duration after) {
  const Duration due = now() + std::max(after, Duration{0});
  std::uint64_t key = 0;
  bool earliest = false;
  {
    std::lock_guard lock(impl_->timer_mu);
    const auto before = impl_->timers.next_due();
    key = impl_->timers.arm(due, &cell, timer_id);
    earliest = !before || due < *before;
  }
  if (earliest) impl_->timer_cv.notify_one();
  return detail::TimerToken{nullptr, key};
}

void ThreadPoolRuntime::disarm_timer(CellBase& /*cell*/, detail::TimerToken& token) {
  std::lock_guard lock(impl_->timer_mu);
  impl_->timers.disarm(token.key);
}

void ThreadPoolRuntime::on_cell_stopped(CellBase& /*cell*/) {
  std::lock_guard lock(impl_->stop_mu);
  impl_->stop_cv.notify_all();
}

namespace {

// Waiting for the pool from one of its own handlers would wait for itself.
void require_outside(const ThreadPoolRuntime& rt, const char* what) {
  if (detail::tl_current_cell != nullptr && &detail::tl_current_cell->runtime() == &rt) {
    spdlog::critical("ThreadPoolRuntime::{} called from a handler on its own pool", what);
    std::abort();
  }
}

}  // namespace

bool ThreadPoolRuntime::wait_idle(std::chrono::milliseconds timeout) {
  require_outside(*this, "wait_idle");
  std::unique_lock lock(impl_->idle_mu);
  return impl_->idle_cv.wait_for(lock, timeout,
                                 [&] { return impl_->busy.load(std::memory_order_acquire) == 0; });
}

void ThreadPoolRuntime::shutdown(ShutdownOptions options) {
  require_outside(*this, "shutdown");
  {
    std::lock_guard lock(impl_->stop_mu);
    if (impl_->shut_down) return;
    impl_->shut_down = true;
  }
  stop_accepting();
  if (options.drain && !wait_idle(options.drain_timeout)) {
    spdlog::warn("shutdown: actors still busy after {} ms; stopping them anyway",
                 options.drain_timeout.count());
  }
  // Reverse spawn order: an actor is stopped before the actors it was built on.
  auto all = cells();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    CellBase& cell = **it;
    cell.enqueue_system(detail::SystemEnvelope{ActorId{}, detail::SysStop{"runtime shutdown"}});
    std::unique_lock lock(impl_->stop_mu);
    if (!impl_->stop_cv.wait_for(lock, options.drain_timeout, [&] { return cell.stopped(); })) {
      spdlog::error("shutdown: actor {} ({}) did not stop within {} ms", cell.id().value(),
                    cell.name(), options.drain_timeout.count());
    }
  }
  {
    std::lock_guard lock(impl_->timer_mu);
    impl_->timers_stop = true;
  }
  impl_->timer_cv.notify_one();
  impl_->timer_thread.join();
  impl_->work.reset();
  impl_->io.stop();
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
}

}  // namespace mrs::actors
