#pragma once

#include <atomic>
#include <thread>

namespace mrs::actors::detail {

/// Guards a mailbox's queues, whose critical sections are a few pointer moves. Measured on the
/// 2-core machine, a pthread mutex pair cost a third of a same-thread ping-pong; this costs one
/// exchange and one store. A waiter spins briefly, then yields its core, so a holder preempted
/// on the other core is not starved. Satisfies Lockable (`std::lock_guard`, `std::unique_lock`).
class SpinLock {
 public:
  void lock() noexcept {
    while (flag_.exchange(true, std::memory_order_acquire)) {
      int spins = 0;
      while (flag_.load(std::memory_order_relaxed)) {
        if (++spins < 64) {
#if defined(__x86_64__)
          __builtin_ia32_pause();
#endif
        } else {
          std::this_thread::yield();
        }
      }
    }
  }
  bool try_lock() noexcept {
    return !flag_.load(std::memory_order_relaxed) &&
           !flag_.exchange(true, std::memory_order_acquire);
  }
  void unlock() noexcept { flag_.store(false, std::memory_order_release); }

 private:
  std::atomic<bool> flag_{false};
};

}  // namespace mrs::actors::detail
