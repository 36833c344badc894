#include "mrs/actors/thread_pool_runtime.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <thread>
#include <vector>

#include "asio.hpp"
#include "timer_queue.hpp"

namespace asio = boost::asio;

namespace mrs::actors {
namespace {

/// Messages one drain handles before yielding its thread to other actors.
constexpr std::size_t kBatch = 64;

struct PoolSlot final : detail::RuntimeSlot {
  explicit PoolSlot(asio::strand<asio::any_io_executor> s) : strand(std::move(s)) {}
  asio::strand<asio::any_io_executor> strand;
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

void ThreadPoolRuntime::schedule(CellBase& cell) {
  impl_->busy.fetch_add(1, std::memory_order_relaxed);
  auto& strand = cell.slot<PoolSlot>().strand;
  auto drain = [c = &cell] { c->drain(kBatch); };
  // Sent from a handler on this pool: a continuation of the running handler, kept on this
  // thread's private queue instead of waking another thread.
  if (detail::tl_current_cell != nullptr && &detail::tl_current_cell->runtime() == this) {
    asio::defer(strand, std::move(drain));
  } else {
    asio::post(strand, std::move(drain));
  }
}

void ThreadPoolRuntime::resume(CellBase& cell) {
  asio::post(cell.slot<PoolSlot>().strand, [c = &cell] { c->drain(kBatch); });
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
