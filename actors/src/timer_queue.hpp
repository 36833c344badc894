#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mrs/actors/actor.hpp"

namespace mrs::actors::detail {

/// Armed timers ordered by (due time, arming order), with removal by key. Not thread-safe: the
/// deterministic runtime uses it from its one thread, the thread-pool runtime under a mutex.
///
/// Request timeouts arm and disarm a timer per request, so this must be cheap: a map insert and
/// erase, never a system call (an Asio timer per request costs a timerfd update each time).
class TimerQueue {
 public:
  struct Due {
    CellBase* cell;
    std::uint64_t timer_id;
  };

  /// Returns the key to disarm with.
  std::uint64_t arm(Duration due, CellBase* cell, std::uint64_t timer_id) {
    const auto key = ++seq_;
    timers_.emplace(std::make_pair(due, key), Due{cell, timer_id});
    due_.emplace(key, due);
    return key;
  }

  void disarm(std::uint64_t key) {
    auto it = due_.find(key);
    if (it == due_.end()) return;
    timers_.erase(std::make_pair(it->second, key));
    due_.erase(it);
  }

  [[nodiscard]] std::optional<Duration> next_due() const {
    if (timers_.empty()) return std::nullopt;
    return timers_.begin()->first.first;
  }
  /// Order key of the earliest timer, to interleave with other time-ordered events.
  [[nodiscard]] std::pair<Duration, std::uint64_t> next_key() const {
    return timers_.begin()->first;
  }

  /// Removes the earliest timer.
  Due pop() {
    auto node = timers_.extract(timers_.begin());
    due_.erase(node.key().second);
    return node.mapped();
  }

  /// Moves every timer due at or before `now` to `out`, in order.
  void pop_due(Duration now, std::vector<Due>& out) {
    while (!timers_.empty() && timers_.begin()->first.first <= now) out.push_back(pop());
  }

  /// Allocates an order key, for events kept elsewhere that must interleave with timers.
  std::uint64_t next_seq() noexcept { return ++seq_; }

  void clear() {
    timers_.clear();
    due_.clear();
  }

 private:
  std::uint64_t seq_ = 0;
  std::map<std::pair<Duration, std::uint64_t>, Due> timers_;
  std::unordered_map<std::uint64_t, Duration> due_;
};

}  // namespace mrs::actors::detail
