#pragma once

/// Why simulated time stands still: the one mechanism that pauses it.
///
/// Simulated time is the `Workcell`'s clock and only the `SimulationActor` advances it. It runs
/// while the gate below is open and the horizon (`RunUntil`, set by the session loop) is
/// ahead. Each reason to stand still is a count with one writer that takes it and one that
/// gives it back:
///
/// - `kPlanning`: taken by the session with the `Describe` it plans from; given back by the
///   session, with the plan's `ExecutePlan`, or in a `Gate` when the plan is not executed.
/// - `kReportUnread`: taken by the simulation as it sends a plan's report; given back by the
///   session, in a `Gate`, once it has acted on the report.
///
/// So the world stands still while a plan is made, and the session decides what follows a plan
/// (a repair, the next task, an operator request) before time goes on. Between an outcome and
/// the steps it releases nothing waits: the simulation owns the schedule and starts them in the
/// same handler (execution.hpp). A pause is given back after it was taken (the session's
/// messages to the simulation arrive in the order sent; the simulation takes a report's pause
/// before the report leaves), so no count goes below zero. docs/architecture.md section 3.2
/// walks through a plan.

#include <array>
#include <string>

namespace mrs::sim {

enum class Pause { kPlanning, kReportUnread };
inline constexpr std::size_t kPauseReasons = 2;

[[nodiscard]] const char* to_string(Pause p) noexcept;

class TimeGate {
 public:
  void add(Pause why, int n) noexcept { counts_[static_cast<std::size_t>(why)] += n; }
  [[nodiscard]] int count(Pause why) const noexcept {
    return counts_[static_cast<std::size_t>(why)];
  }
  [[nodiscard]] bool open() const noexcept {
    return count(Pause::kPlanning) <= 0 && count(Pause::kReportUnread) <= 0;
  }
  /// "planning 1, reports unread 2", or "open".
  [[nodiscard]] std::string why() const;

 private:
  std::array<int, kPauseReasons> counts_{};
};

/// A change of the gate's counts, sent to the simulation as one message (the pauses a handler of
/// the session gives back, together).
struct Gate {
  std::array<int, kPauseReasons> delta{};
  [[nodiscard]] static Gate of(Pause why, int n) { return Gate{}.plus(why, n); }
  [[nodiscard]] Gate plus(Pause why, int n) const {
    Gate g = *this;
    g.delta[static_cast<std::size_t>(why)] += n;
    return g;
  }
};

}  // namespace mrs::sim
