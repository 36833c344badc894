// The threads that expand a breadth-first round's slices beside the explorer's own. Internal to
// mrs_deduction (the reachability explorer).
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mrs::deduction::reach {

// Helper threads, started once per exploration, that take slices of each round as they come. A
// slice goes to whichever thread claims it first, the caller included, and the caller waits only
// for slices being expanded: a helper the scheduler starts late (a busy machine) costs the round
// nothing, where a thread started per round had to be waited for (rounds of 4,096 states made
// that a third of SwimmingPool-PT-02's time at a load of 8). What a slice gives does not depend
// on the thread expanding it.
class RoundThreads {
 public:
  explicit RoundThreads(unsigned helpers) {
    threads_.reserve(helpers);
    for (unsigned i = 0; i < helpers; ++i) threads_.emplace_back([this] { serve(); });
  }
  RoundThreads(const RoundThreads&) = delete;
  RoundThreads& operator=(const RoundThreads&) = delete;
  ~RoundThreads() {
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

  /// Calls slice(i) once for each i in [0, slices), on this thread and the helpers; returns
  /// when all have returned.
  void run(unsigned slices, const std::function<void(unsigned)>& slice) {
    {
      const std::lock_guard lock(mutex_);
      job_ = &slice;
      slices_ = slices;
      next_ = 0;
      done_ = 0;
    }
    if (slices > 1) wake_.notify_all();
    std::unique_lock lock(mutex_);
    while (next_ < slices_) {
      const unsigned i = next_++;
      lock.unlock();
      slice(i);
      lock.lock();
      ++done_;
    }
    finished_.wait(lock, [this] { return done_ == slices_; });
    job_ = nullptr;
  }

 private:
  void serve() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || next_ < slices_; });
      if (stop_) return;
      const unsigned i = next_++;
      // job_ stays until done_ reaches slices_, which waits for this slice.
      const auto* job = job_;
      lock.unlock();
      (*job)(i);
      lock.lock();
      if (++done_ == slices_) finished_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;      // a round has slices to claim, or stop
  std::condition_variable finished_;  // the round's last slice is done
  const std::function<void(unsigned)>* job_ = nullptr;
  unsigned slices_ = 0;
  unsigned next_ = 0;  // the next slice to claim
  unsigned done_ = 0;  // slices expanded
  bool stop_ = false;
  std::vector<std::thread> threads_;  // last: started after, and joined before, the rest goes
};

}  // namespace mrs::deduction::reach
